// ROS node `vins_estimator`: IMU and tracked features in, the estimator's state out.
// Callbacks only convert messages and queue them; one worker thread feeds the queue, in arrival
// order, to an EstimationLoop (the same loop the offline runner uses) and publishes after each
// frame. A frame's odometry goes out as soon as its window solve ends, before the bookkeeping.
// When the worker falls behind, a queued feature frame with a newer one behind it is dropped
// (the newest frame wins; IMU samples are never dropped), and the drops show on /diagnostics.
// The IMU callback also advances the IMU-rate propagation (imu_propagate), so that output does
// not wait for the optimization; before the first initialization it carries the IMU-only
// attitude (ImuAttitudeFilter), its position and yaw marked unknown.
#include <camera_model/config_file.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <ros/ros.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud.h>
#include <std_msgs/Bool.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>

#include "node/estimator_publisher.h"
#include "vins_estimator/ros_io/message_conversion.h"
#include "vins_estimator/estimator_params.h"
#include "vins_estimator/heap_retention.h"
#include "vins_estimator/estimation_loop.h"
#include "vins_estimator/health_monitor.h"
#include "vins_estimator/imu_attitude_filter.h"
#include "vins_estimator/imu_propagator.h"
#include "vins_estimator/simd.h"

namespace vins_estimator {
namespace {

// At most one warning per second for each kind of input problem: a flood of one kind must not
// spam the log, nor hide a different kind that follows it (ROS_WARN_THROTTLE throttles per call
// site, and one call site reports several kinds).
class PerKindThrottle {
 public:
  bool allow(InputStatus status) {
    const auto now = std::chrono::steady_clock::now();
    const auto [it, first] = last_warning_.try_emplace(status, now);
    if (first) return true;
    if (now - it->second < std::chrono::seconds(1)) return false;
    it->second = now;
    return true;
  }

 private:
  std::map<InputStatus, std::chrono::steady_clock::time_point> last_warning_;
};

// Inputs carry their arrival time (receipt, ROS time): a clock jump shows as stamps running
// ahead of it on both streams at once (ClockJumpDetector).
struct ImuInput {
  ImuSample sample;
  double arrival = 0.0;
};
struct FrameInput {
  FeatureFrame frame;
  int64_t stamp_ns = 0;
  double arrival = 0.0;
};
struct RestartInput {};
using Input = std::variant<ImuInput, FrameInput, RestartInput, RelocalizationRequest>;

class EstimatorNode {
 public:
  EstimatorNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const EstimatorParams& params)
      : params_(params),
        publisher_(private_nh, params),
        loop_(params, [this](const ProcessedFrame& frame, const Estimator&) { onFrame(frame); },
              [this](int64_t stamp_ns, const BodyState& newest,
                     const std::optional<StateCovariance>& covariance) {
                onSolved(stamp_ns, newest, covariance);
              }),
        propagator_(Eigen::Vector3d(0.0, 0.0, params.g_norm), ImuPropagator::kDefaultMaxStep,
                    ImuPropagator::kDefaultHistory,
                    params.imuNoise()),
        attitude_filter_(params.g_norm),
        health_(params) {
    health_.setAttitudeOnly(true);  // until the first initialization
    setUpDiagnostics(nh);
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    imu_sub_ = nh.subscribe(params.imu_topic, 2000, &EstimatorNode::onImu, this, hints);
    feature_sub_ =
        nh.subscribe("/feature_tracker/feature", 2000, &EstimatorNode::onFeatures, this, hints);
    restart_sub_ =
        nh.subscribe("/feature_tracker/restart", 2000, &EstimatorNode::onRestart, this, hints);
    match_sub_ =
        nh.subscribe("/pose_graph/match_points", 2000, &EstimatorNode::onMatchPoints, this, hints);
    worker_ = std::thread(&EstimatorNode::work, this);
    ROS_INFO("vins_estimator: IMU on %s, features on /feature_tracker/feature; writing %s; "
             "solver kernels: %s",
             params.imu_topic.c_str(), params.result_csv.c_str(), simd::kernelBuildName());
    ROS_INFO("vins_estimator: %s", visualWeightingDescription(params).c_str());
  }

  ~EstimatorNode() {
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      stopping_ = true;
    }
    queue_cv_.notify_one();
    worker_.join();
  }

 private:
  // ---- /diagnostics: one status per concern (HealthMonitor), published once a second ----
  void setUpDiagnostics(ros::NodeHandle& nh) {
    updater_.setHardwareID("vins_estimator");
    report_ = health_.report(ros::Time::now().toSec());
    for (size_t i = 0; i < report_.size(); ++i) {
      updater_.add(report_[i].name, [this, i](diagnostic_updater::DiagnosticStatusWrapper& stat) {
        const HealthStatus& status = report_[i];  // updated just before update(), same thread
        const unsigned char level = status.level == HealthLevel::kOk ? stat.OK
                                    : status.level == HealthLevel::kWarn ? stat.WARN
                                                                          : stat.ERROR;
        stat.summary(level, status.message);
        for (const auto& [key, value] : status.values) stat.add(key, value);
      });
    }
    diagnostics_timer_ = nh.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) {
      {
        std::lock_guard<std::mutex> lock(health_mutex_);
        report_ = health_.report(ros::Time::now().toSec());
      }
      updater_.force_update();
    });
  }

  // ---- callbacks (spinner thread): convert, queue ----
  void onImu(const sensor_msgs::ImuConstPtr& msg) {
    const ImuSample sample = ros_io::imuSampleFromMsg(*msg);
    enqueue(ImuInput{sample, ros::Time::now().toSec()}, /*always_wake=*/false);
    // The propagation runs on the estimator's clock (jumps taken out) and skips samples beyond
    // the sensor's range; spikes within it last until the next state (one frame).
    if (!withinRange(sample, params_.imu_limits)) return;
    const double shift = clock_shift_.load();
    ImuSample on_estimator_clock = sample;
    on_estimator_clock.t -= shift;
    std::lock_guard<std::mutex> lock(propagator_mutex_);
    if (propagator_.addImu(on_estimator_clock)) {
      BodyState state = propagator_.state();
      state.timestamp += shift;  // published with the input's stamps
      publisher_.publishPropagated(state, propagator_.angularVelocity(), propagator_.covariance());
      return;
    }
    // No visual-inertial state to propagate: the IMU-only attitude, marked as such.
    if (propagator_.hasState() || !attitude_filter_.addImu(sample)) return;
    publisher_.publishAttitudeOnly(sample.t, attitude_filter_.orientation(),
                                   attitude_filter_.angularVelocity(),
                                   attitude_filter_.tiltSigma());
    if (!attitude_only_published_.exchange(true)) {
      ROS_INFO("vins_estimator: not initialized yet: imu_propagate carries the IMU-only attitude "
               "(roll and pitch from gravity, yaw from the gyro; position and yaw unknown)");
    }
  }

  void onFeatures(const sensor_msgs::PointCloudConstPtr& msg) {
    FrameInput input;
    std::string error;
    if (!ros_io::featureFrameFromCloud(*msg, &input.frame, &error)) {
      ROS_ERROR_THROTTLE(1.0, "vins_estimator: malformed feature message at t = %.3f skipped: %s",
                         msg->header.stamp.toSec(), error.c_str());
      return;
    }
    input.stamp_ns = ros_io::toNanoseconds(msg->header.stamp);
    input.arrival = ros::Time::now().toSec();
    enqueue(std::move(input));
  }

  void onRestart(const std_msgs::BoolConstPtr& msg) {
    if (msg->data) enqueue(RestartInput{});
  }

  void onMatchPoints(const sensor_msgs::PointCloudConstPtr& msg) {
    RelocalizationRequest request;
    std::string error;
    if (!ros_io::relocalizationRequestFromMsg(*msg, &request, &error)) {
      ROS_WARN_THROTTLE(1.0, "vins_estimator: malformed match_points at t = %.3f skipped: %s",
                        msg->header.stamp.toSec(), error.c_str());
      return;
    }
    enqueue(std::move(request));
  }

  // IMU samples (always_wake false) wake the worker only while a frame waits for them, or once
  // kMaxUnhandledImu of them are queued: 200 wake-ups a second cost more than the samples.
  void enqueue(Input input, bool always_wake = true) {
    bool wake = always_wake;
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      if (std::holds_alternative<FrameInput>(input)) queued_frames_ += 1;
      queue_.push_back(std::move(input));
      wake = wake || worker_waits_for_imu_ || queue_.size() >= kMaxUnhandledImu;
    }
    if (wake) queue_cv_.notify_one();
  }

  // ---- worker thread: the estimation loop ----
  void work() {
    for (;;) {
      Input input;
      bool stale = false;
      const bool waits_for_imu = loop_.waitingForImu();
      {
        std::unique_lock<std::mutex> lock(queue_mutex_);
        worker_waits_for_imu_ = waits_for_imu;
        queue_cv_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
        if (stopping_) return;
        input = std::move(queue_.front());
        queue_.pop_front();
        if (std::holds_alternative<FrameInput>(input)) {
          queued_frames_ -= 1;
          stale = queued_frames_ > 0;
        }
      }
      if (stale) {
        dropStaleFrame(std::get<FrameInput>(input));
        continue;
      }
      try {
        std::visit([this](auto& value) { handle(value); }, input);
      } catch (const std::exception& e) {
        // Never let one bad frame take the node down: start over.
        ROS_ERROR("vins_estimator: %s; resetting the estimator", e.what());
        loop_.restart();
        resetPropagator();
      }
    }
  }

  void handle(const ImuInput& input) {
    const ImuSample& sample = input.sample;
    const InputOutcome outcome = loop_.addImu(sample, input.arrival);
    {
      std::lock_guard<std::mutex> lock(health_mutex_);
      health_.onImu(input.arrival, outcome);
    }
    reportClockJump(outcome, sample.t);
    reportFramesBeforeImu(outcome);
    if (outcome.spikes_dropped > 0 && spike_throttle_.allow(InputStatus::kDroppedSpike)) {
      ROS_WARN("vins_estimator: IMU spike near t = %.3f dropped (off its neighbours by more than "
               "%.0f m/s^2 or %.0f rad/s); the hole is bridged", sample.t,
               MeasurementBuffer::kSpikeAcc, MeasurementBuffer::kSpikeGyr);
    }
    const double limit = params_.imu_limits.max_bridged_gap;
    switch (outcome.status) {
      case InputStatus::kAccepted:
        break;
      case InputStatus::kAcceptedBridged:
        if (warning_throttle_.allow(outcome.status)) {
          ROS_WARN("vins_estimator: IMU gap of %.3f s at t = %.3f bridged (interpolated, its "
                   "uncertainty widened)", outcome.imu_gap, sample.t);
        }
        break;
      case InputStatus::kAcceptedAfterGap:
        ROS_WARN("vins_estimator: IMU gap of %.1f s at t = %.3f is longer than %.0f s: estimator "
                 "reset; the trajectory will continue from the last trusted pose",
                 outcome.imu_gap, sample.t, limit);
        break;
      case InputStatus::kAcceptedNewStream:
        ROS_WARN("vins_estimator: IMU stamps went back in time (t = %.3f): a new stream, "
                 "estimator reset", sample.t);
        break;
      case InputStatus::kDroppedNonFinite:
        if (warning_throttle_.allow(outcome.status)) {
          ROS_WARN("vins_estimator: IMU sample at t = %.3f has a non-finite value: dropped, the "
                   "hole is bridged", sample.t);
        }
        break;
      case InputStatus::kDroppedOutOfRange:
        if (warning_throttle_.allow(outcome.status)) {
          ROS_WARN("vins_estimator: IMU sample at t = %.3f is beyond the sensor's range "
                   "(imu_acc_range %.0f m/s^2, imu_gyr_range %.0f rad/s): dropped, bridged",
                   sample.t, params_.imu_limits.acc_range, params_.imu_limits.gyr_range);
        }
        break;
      default:
        if (warning_throttle_.allow(outcome.status)) {
          ROS_WARN("vins_estimator: IMU sample at t = %.6f %s", sample.t, toString(outcome.status));
        }
        break;
    }
    if (outcome.estimator_reset) resetPropagator();
  }

  void handle(const FrameInput& input) {
    const InputOutcome outcome = loop_.addFrame(input.frame, input.stamp_ns, input.arrival);
    {
      std::lock_guard<std::mutex> lock(health_mutex_);
      health_.onFrame(input.arrival, outcome, input.frame.points.size());
    }
    reportClockJump(outcome, input.frame.timestamp);
    reportFramesBeforeImu(outcome);
    if (outcome.status == InputStatus::kDroppedBeforeImu) {
      ROS_WARN_THROTTLE(1.0, "vins_estimator: feature frame at t = %.3f arrived before any IMU "
                             "sample: ignored", input.frame.timestamp);
    } else if (outcome.status == InputStatus::kAcceptedNewStream) {
      ROS_WARN("vins_estimator: feature stamps went back in time (t = %.3f): a new stream, "
               "estimator reset", input.frame.timestamp);
    } else if (outcome.status != InputStatus::kAccepted &&
               warning_throttle_.allow(outcome.status)) {
      ROS_WARN("vins_estimator: feature frame at t = %.6f %s", input.frame.timestamp,
               toString(outcome.status));
    }
    if (outcome.estimator_reset) resetPropagator();
  }

  // A newer frame is queued behind this one: processing this one would only make every later
  // output later. Its IMU samples stay (they are queued separately), so the next frame's
  // preintegration spans the gap.
  void dropStaleFrame(const FrameInput& input) {
    ++stale_frames_dropped_;
    {
      std::lock_guard<std::mutex> lock(health_mutex_);
      health_.onStaleFrameDropped(input.arrival);
    }
    ROS_WARN_THROTTLE(5.0, "vins_estimator: falling behind: feature frame at t = %.3f dropped, a "
                           "newer one is queued (%zu dropped so far)",
                      input.frame.timestamp, stale_frames_dropped_);
  }

  // Frames that waited for the IMU stream and were taken before its first sample.
  static void reportFramesBeforeImu(const InputOutcome& outcome) {
    if (outcome.frames_before_imu_dropped == 0) return;
    ROS_WARN("vins_estimator: %zu feature frame(s) arrived before any IMU sample and were taken "
             "before the IMU stream's first sample: ignored", outcome.frames_before_imu_dropped);
  }

  void reportClockJump(const InputOutcome& outcome, double stamp) {
    if (outcome.clock_jump <= 0.0) return;
    clock_shift_.store(loop_.clockShift());
    ROS_WARN("vins_estimator: the sensor clock jumped %.3f s forward on both streams at t = %.3f: "
             "stamps taken back, the estimator carries on", outcome.clock_jump, stamp);
    // The IMU-rate output restarts from the next state on the corrected clock.
    resetPropagator();
  }

  void handle(const RelocalizationRequest& request) { loop_.setRelocalization(request); }

  void handle(const RestartInput&) {
    {
      std::lock_guard<std::mutex> lock(health_mutex_);
      health_.onRestart(ros::Time::now().toSec());
    }
    ROS_WARN("vins_estimator: the feature tracker restarted its tracks: %s",
             loop_.estimator().initialized()
                 ? "the window's features are dropped, the estimator carries on with the IMU"
                 : "estimator reset");
    loop_.restart();
    resetPropagator();
  }

  // Called by the loop as soon as a frame's window solve ends (inside Estimator::process).
  void onSolved(int64_t stamp_ns, const BodyState& newest,
                const std::optional<StateCovariance>& covariance) {
    const Estimator& estimator = loop_.estimator();
    publisher_.publishOdometry(stamp_ns, newest, covariance, estimator.extrinsicRotation(),
                               estimator.extrinsicTranslation());
  }

  // Called by the loop right after each processed frame.
  void onFrame(const ProcessedFrame& frame) {
    const Estimator& estimator = loop_.estimator();
    {
      std::lock_guard<std::mutex> lock(health_mutex_);
      health_.onProcessedFrame(ros::Time::now().toSec(), frame, estimator);
    }
    switch (frame.report.outcome) {
      case FrameOutcome::kInitialized:
        ROS_INFO("vins_estimator: initialized at t = %.3f", frame.stamp);
        break;
      case FrameOutcome::kFailureReset:
        ROS_WARN("vins_estimator: failure detected at t = %.3f (%s); estimator reset",
                 frame.stamp, frame.report.message.c_str());
        break;
      case FrameOutcome::kInitializing:
        if (!frame.report.message.empty()) {
          ROS_INFO_THROTTLE(2.0, "vins_estimator: initializing: %s", frame.report.message.c_str());
        }
        break;
      case FrameOutcome::kTracking:
        if (!frame.report.message.empty()) {  // e.g. the bias walk adapted
          ROS_INFO("vins_estimator: %s", frame.report.message.c_str());
        }
        break;
    }
    if (!frame.report.solve.failure.empty()) {
      ++solve_failures_;
      ROS_WARN_THROTTLE(1.0,
                        "vins_estimator: window solve failed at t = %.3f: %s; the window keeps its "
                        "last good state (%zu failed solves so far)",
                        frame.stamp, frame.report.solve.failure.c_str(), solve_failures_);
    }
    if (loop_.writeFailures() > reported_write_failures_) {
      reported_write_failures_ = loop_.writeFailures();
      ROS_ERROR_THROTTLE(5.0, "vins_estimator: writing %s failed (%zu lines lost)",
                         params_.result_csv.c_str(), reported_write_failures_);
    }
    if (!estimator.hasPose()) {
      resetPropagator();
      return;
    }
    publisher_.publishFrame(frame, loop_);
    {
      std::lock_guard<std::mutex> lock(health_mutex_);
      health_.setAttitudeOnly(false);
    }
    std::lock_guard<std::mutex> lock(propagator_mutex_);
    propagator_.rebase(estimator.latestState(), estimator.latestCovariance());
  }

  // Without a state to propagate, imu_propagate falls back to the IMU-only attitude.
  void resetPropagator() {
    {
      std::lock_guard<std::mutex> lock(propagator_mutex_);
      propagator_.reset();
    }
    std::lock_guard<std::mutex> lock(health_mutex_);
    health_.setAttitudeOnly(true);
  }

  EstimatorParams params_;
  ros_io::EstimatorPublisher publisher_;
  EstimationLoop loop_;  // worker thread only

  std::mutex propagator_mutex_;
  ImuPropagator propagator_;
  ImuAttitudeFilter attitude_filter_;   // IMU callback only
  std::atomic<bool> attitude_only_published_{false};
  std::atomic<double> clock_shift_{0.0};  // the loop's clockShift(), for the IMU callback

  std::mutex health_mutex_;
  HealthMonitor health_;                  // fed by the worker, read by the diagnostics timer
  diagnostic_updater::Updater updater_;   // diagnostics timer (spinner thread) only
  std::vector<HealthStatus> report_;      // diagnostics timer only
  ros::Timer diagnostics_timer_;

  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Input> queue_;
  bool stopping_ = false;
  bool worker_waits_for_imu_ = false;  // set by the worker, under queue_mutex_
  size_t queued_frames_ = 0;           // FrameInputs in queue_, under queue_mutex_
  static constexpr size_t kMaxUnhandledImu = 100;  // 0.5 s at 200 Hz

  size_t reported_write_failures_ = 0;   // worker thread
  size_t solve_failures_ = 0;            // worker thread
  size_t stale_frames_dropped_ = 0;      // worker thread
  PerKindThrottle warning_throttle_;     // worker thread
  PerKindThrottle spike_throttle_;       // worker thread

  ros::Subscriber imu_sub_, feature_sub_, restart_sub_, match_sub_;
  std::thread worker_;  // last: started once everything above exists
};

}  // namespace
}  // namespace vins_estimator

int main(int argc, char** argv) {
  vins_estimator::retainFreedHeapMemory();
  ros::init(argc, argv, "vins_estimator");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  std::string config_file, vins_folder;
  if (!private_nh.getParam("config_file", config_file)) {
    ROS_FATAL("vins_estimator: private parameter ~config_file (the VINS YAML config) is not set");
    return 1;
  }
  // The estimator needs no support files; vins_folder is accepted for launch-file compatibility.
  private_nh.param<std::string>("vins_folder", vins_folder, "");
  try {
    const vins_estimator::EstimatorParams params =
        vins_estimator::loadEstimatorParams(config_file);
    vins_estimator::EstimatorNode node(nh, private_nh, params);
    ros::spin();
  } catch (const camera_model::ConfigError& e) {
    ROS_FATAL("vins_estimator: bad configuration: %s", e.what());
    return 1;
  } catch (const std::exception& e) {
    ROS_FATAL("vins_estimator: %s", e.what());
    return 1;
  }
  return 0;
}
