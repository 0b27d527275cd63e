// Recognizes a forward jump of the sensor clock that the IMU and the camera streams share (a
// sensor re-synchronizing its clock), so the estimator can take the stamps back and carry on
// instead of treating the jump as a long loss of both streams.
//
// It compares each message's stamp with its arrival time (the node's receipt time, the offline
// runner's bag record time): a stamp that runs ahead of the arrival clock by more than
// kMinJump at once, on both streams within kConfirmWindow of arrival time, is a clock jump.
// A stream that jumps alone (a real gap replayed faster than real time, one driver's glitch)
// is not: its held messages are released unchanged. Without arrival times nothing is detected.
#pragma once

#include <array>
#include <optional>

namespace vins_estimator {

class ClockJumpDetector {
 public:
  enum class Stream { kImu = 0, kCamera = 1 };
  enum class Verdict {
    kPass,       // process the message (stamp - shift())
    kHold,       // hold the message until the other stream confirms or rejects a jump
    kConfirmed,  // a shared jump: shift() grew; process the held messages and this one
    kRejected,   // not a shared jump: process the held messages and this one unchanged
  };

  static constexpr double kMinJump = 1.0;        // s
  static constexpr double kConfirmWindow = 1.0;  // s of arrival time
  // The two streams' jumps, measured on their arrival clocks, agree within this (s).
  static constexpr double kAgreement = 0.3;

  Verdict observe(Stream stream, double stamp, double arrival);

  // Total shift (s) to subtract from the stamps of messages processed from now on.
  double shift() const { return shift_; }
  // The last confirmed jump (s), measured on the IMU stamps.
  double lastJump() const { return last_jump_; }
  size_t jumps() const { return jumps_; }
  bool holding() const { return pending_.has_value(); }
  void clear();

 private:
  struct StreamClock {
    std::optional<double> offset;  // stamp - arrival of the last message
    std::optional<double> stamp;   // the last message's stamp
    double period = 0.0;           // typical stamp spacing (s)
  };
  struct PendingJump {
    Stream stream;
    double jump;         // s, on the arrival clock
    double arrival;      // of the first jumped message
    double stamp_jump;   // s, from the stamps: the stamp step minus the stream's period
  };

  // The jump read from the stamps of `clock` to `stamp`.
  static double stampJump(const StreamClock& clock, double stamp);
  void track(StreamClock& clock, double stamp, double offset);

  std::array<StreamClock, 2> streams_;
  std::optional<PendingJump> pending_;
  double shift_ = 0.0;
  double last_jump_ = 0.0;
  size_t jumps_ = 0;
};

}  // namespace vins_estimator
