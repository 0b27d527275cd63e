#include "vins_estimator/health_monitor.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace vins_estimator {

namespace {

constexpr double kRateWindow = 2.0;  // s

std::string fixed(double value, int digits) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << value;
  return out.str();
}

void trim(std::deque<double>& arrivals, double now) {
  while (!arrivals.empty() && arrivals.front() < now - kRateWindow) arrivals.pop_front();
}

double rate(const std::deque<double>& arrivals, double now) {
  size_t n = 0;
  for (auto it = arrivals.rbegin(); it != arrivals.rend() && *it >= now - kRateWindow; ++it) ++n;
  return n / kRateWindow;
}

HealthLevel worst(HealthLevel a, HealthLevel b) { return std::max(a, b); }

// Event names: one per fault kind of the input streams.
const char* eventOf(InputStatus status) {
  switch (status) {
    case InputStatus::kAcceptedBridged: return "IMU gaps bridged";
    case InputStatus::kAcceptedAfterGap: return "IMU gaps too long (reset)";
    case InputStatus::kAcceptedNewStream: return "streams restarted (time went back)";
    case InputStatus::kDroppedNonFinite: return "non-finite samples dropped";
    case InputStatus::kDroppedOutOfRange: return "out-of-range IMU samples dropped";
    case InputStatus::kDroppedSpike: return "IMU spikes dropped";
    case InputStatus::kDroppedDuplicate: return "duplicated stamps dropped";
    case InputStatus::kDroppedOutOfOrder: return "out-of-order stamps dropped";
    case InputStatus::kDroppedBeforeImu: return "frames before any IMU dropped";
    case InputStatus::kAccepted: break;
  }
  return nullptr;
}

}  // namespace

const char* toString(HealthLevel level) {
  switch (level) {
    case HealthLevel::kOk: return "OK";
    case HealthLevel::kWarn: return "WARN";
    case HealthLevel::kError: return "ERROR";
  }
  return "?";
}

void HealthMonitor::note(double time, const std::string& what, bool input, HealthLevel level) {
  auto kind = std::find_if(kinds_.begin(), kinds_.end(),
                           [&](const EventKind& k) { return k.what == what; });
  if (kind == kinds_.end()) {
    kinds_.push_back(EventKind{what, input, level, 1});
  } else {
    ++kind->total;
  }
  events_.push_back(Event{time, what});
  while (!events_.empty() && events_.front().time < time - kRecentWindow) events_.pop_front();
}

size_t HealthMonitor::recentCount(double now, const std::string& what) const {
  return std::count_if(events_.begin(), events_.end(), [&](const Event& e) {
    return e.what == what && e.time >= now - kRecentWindow;
  });
}

size_t HealthMonitor::totalCount(const std::string& what) const {
  const auto kind = std::find_if(kinds_.begin(), kinds_.end(),
                                 [&](const EventKind& k) { return k.what == what; });
  return kind == kinds_.end() ? 0 : kind->total;
}

void HealthMonitor::noteFramesBeforeImu(double arrival, const InputOutcome& outcome) {
  for (size_t k = 0; k < outcome.frames_before_imu_dropped; ++k) {
    note(arrival, eventOf(InputStatus::kDroppedBeforeImu));
  }
}

void HealthMonitor::onImu(double arrival, const InputOutcome& outcome) {
  if (!initialized_ && !std::isfinite(uninitialized_since_)) uninitialized_since_ = arrival;
  imu_arrivals_.push_back(arrival);
  trim(imu_arrivals_, arrival);
  if (const char* what = eventOf(outcome.status)) {
    const bool reset = outcome.status == InputStatus::kAcceptedAfterGap ||
                       outcome.status == InputStatus::kAcceptedNewStream;
    note(arrival, what, true, reset ? HealthLevel::kError : HealthLevel::kWarn);
  }
  for (size_t k = 0; k < outcome.spikes_dropped; ++k) note(arrival, "IMU spikes dropped");
  noteFramesBeforeImu(arrival, outcome);
  if (outcome.imu_gap > 0.0) last_imu_gap_ = outcome.imu_gap;
  if (outcome.clock_jump > 0.0) {
    last_clock_jump_ = outcome.clock_jump;
    note(arrival, "clock jumps");
  }
}

void HealthMonitor::onFrame(double arrival, const InputOutcome& outcome, size_t points) {
  if (!initialized_ && !std::isfinite(uninitialized_since_)) uninitialized_since_ = arrival;
  if (!frame_arrivals_.empty() && arrival - frame_arrivals_.back() > kFrameGap) {
    note(arrival, "gaps in the feature frames");
  }
  frame_points_ = points;
  if (points < static_cast<size_t>(kLostFeatures)) note(arrival, "frames with few features");
  noteFramesBeforeImu(arrival, outcome);
  frame_arrivals_.push_back(arrival);
  trim(frame_arrivals_, arrival);
  if (const char* what = eventOf(outcome.status)) {
    note(arrival, what, true,
         outcome.status == InputStatus::kAcceptedNewStream ? HealthLevel::kError
                                                           : HealthLevel::kWarn);
  }
  if (outcome.clock_jump > 0.0) {
    last_clock_jump_ = outcome.clock_jump;
    note(arrival, "clock jumps");
  }
}

void HealthMonitor::onStaleFrameDropped(double arrival) {
  frame_arrivals_.push_back(arrival);  // it arrived: not a gap in the stream
  trim(frame_arrivals_, arrival);
  note(arrival, "stale frames dropped (estimator behind)");
}

void HealthMonitor::onRestart(double arrival) {
  note(arrival, "tracker restarts", /*input=*/false);
}

void HealthMonitor::onProcessedFrame(double arrival, const ProcessedFrame& frame,
                                     const Estimator& estimator) {
  const FrameReport& report = frame.report;
  if (report.outcome == FrameOutcome::kFailureReset) {
    note(arrival, "failure resets", /*input=*/false);
  }
  const bool initialized = estimator.initialized();
  if (initialized && !initialized_) {
    initialized_since_ = arrival;
    ++initializations_;
  } else if (!initialized && initialized_) {
    uninitialized_since_ = arrival;
  } else if (!initialized && !std::isfinite(uninitialized_since_)) {
    uninitialized_since_ = arrival;
  }
  initialized_ = initialized;
  rest_pose_ = !initialized && estimator.hasPose();
  // Why the initialization waits (a tracked frame's note, e.g. the bias walk, is not that).
  if (!report.message.empty() && report.outcome != FrameOutcome::kTracking) {
    init_message_ = report.message;
  }
  features_ = report.features_in_window;
  ++frames_;
  if (report.keyframe) ++keyframes_;
  if (!report.solve.failure.empty()) {
    note(arrival, "failed window solves", /*input=*/false);
    last_solve_failure_ = report.solve.failure;
  }
  if (report.solve.iterations > 0) {
    solve_ms_ = report.solve_ms;
    solve_ms_max_ = std::max(0.9 * solve_ms_max_, report.solve_ms);  // decays: recent peaks
    iterations_ = report.solve.iterations;
  }
  const Eigen::Matrix3d R = estimator.extrinsicRotation();
  rotation_drift_deg_ = Eigen::AngleAxisd(params_.R_bc.transpose() * R).angle() * 180.0 / M_PI;
  t_bc_ = estimator.extrinsicTranslation();
  translation_drift_ = (t_bc_ - params_.t_bc).norm();
  td_ = estimator.timeOffset();
}

std::vector<HealthStatus> HealthMonitor::report(double now) const {
  std::vector<HealthStatus> out;

  // Input streams: rates, silence, and what was dropped, bridged or taken back recently.
  HealthStatus input;
  input.name = "input streams";
  const double imu_silence = imu_arrivals_.empty() ? INFINITY : now - imu_arrivals_.back();
  const double frame_silence = frame_arrivals_.empty() ? INFINITY : now - frame_arrivals_.back();
  std::vector<std::string> problems;
  if (imu_silence > kStreamTimeout) {
    input.level = HealthLevel::kError;
    problems.push_back(imu_arrivals_.empty() ? "no IMU yet"
                                             : "no IMU for " + fixed(imu_silence, 1) + " s");
  }
  if (frame_silence > kStreamTimeout) {
    input.level = HealthLevel::kError;
    problems.push_back(frame_arrivals_.empty() ? "no features yet"
                                               : "no features for " + fixed(frame_silence, 1) +
                                                     " s");
  }
  for (const EventKind& kind : kinds_) {
    if (!kind.input) continue;
    const size_t recent = recentCount(now, kind.what);
    if (recent > 0) {
      input.level = worst(input.level, kind.level);
      problems.push_back(std::to_string(recent) + " " + kind.what);
    }
    input.values.emplace_back(kind.what + " (total)", std::to_string(kind.total));
  }
  input.message = problems.empty() ? "ok" : "";
  for (size_t i = 0; i < problems.size(); ++i) input.message += (i ? "; " : "") + problems[i];
  input.values.insert(input.values.begin(),
                      {{"IMU rate (Hz)", fixed(rate(imu_arrivals_, now), 1)},
                       {"feature rate (Hz)", fixed(rate(frame_arrivals_, now), 1)},
                       {"last IMU gap (s)", fixed(last_imu_gap_, 3)},
                       {"last clock jump (s)", fixed(last_clock_jump_, 3)}});
  out.push_back(input);

  // Initialization.
  HealthStatus init;
  init.name = "initialization";
  const size_t recent_resets = recentCount(now, "failure resets");
  if (initialized_) {
    init.level = recent_resets > 0 ? HealthLevel::kWarn : HealthLevel::kOk;
    init.message = "initialized " + fixed(now - initialized_since_, 1) + " s ago" +
                   (recent_resets > 0 ? " (after a failure reset)" : "");
  } else {
    init.level = initializations_ > 0 ? HealthLevel::kError : HealthLevel::kWarn;
    init.message = std::string(initializations_ > 0 ? "re-initializing" : "initializing") +
                   " for " + fixed(now - uninitialized_since_, 1) + " s" +
                   (init_message_.empty() ? "" : ": " + init_message_);
    if (rest_pose_) {
      init.message +=
          "; publishing the pose from the rest (a window started at rest until vision initializes)";
    } else if (attitude_only_) {
      init.message += "; imu_propagate: attitude only (position and yaw unknown)";
    }
  }
  init.values = {{"initialized", initialized_ ? "yes" : "no"},
                 {"output", initialized_     ? "visual-inertial state"
                            : rest_pose_     ? "pose from the rest (vision not initialized)"
                            : attitude_only_ ? "attitude only (IMU; position and yaw unknown)"
                                             : "none"},
                 {"initializations", std::to_string(initializations_)},
                 {"last message", init_message_}};
  out.push_back(init);

  // Tracking quality.
  HealthStatus tracking;
  tracking.name = "tracking";
  const size_t restarts = recentCount(now, "tracker restarts");
  if (!initialized_) {
    tracking.level = HealthLevel::kWarn;
    tracking.message = "not initialized";
  } else if (features_ < kLostFeatures) {
    tracking.level = HealthLevel::kError;
    tracking.message = "lost: " + std::to_string(features_) + " features in the window";
  } else if (features_ < kWeakFeatures || restarts > 0) {
    tracking.level = HealthLevel::kWarn;
    tracking.message = restarts > 0 ? "the tracker restarted its tracks"
                                    : "weak: " + std::to_string(features_) + " features";
  } else {
    tracking.message = "ok";
  }
  tracking.values = {{"features in window", std::to_string(features_)},
                     {"features in the last frame", std::to_string(frame_points_)},
                     {"keyframe ratio", fixed(frames_ ? double(keyframes_) / frames_ : 0.0, 2)}};
  out.push_back(tracking);

  // Solver.
  HealthStatus solver;
  solver.name = "solver";
  const double budget_ms = 1000.0 * params_.max_solver_time;
  const size_t recent_failures = recentCount(now, "failed window solves");
  solver.level = solve_ms_max_ > 2.0 * budget_ms || recent_failures > 0 ? HealthLevel::kWarn
                                                                        : HealthLevel::kOk;
  std::vector<std::string> solver_problems;
  if (recent_failures > 0) {
    solver_problems.push_back(std::to_string(recent_failures) +
                              " failed window solves (last: " + last_solve_failure_ + ")");
  }
  if (solve_ms_max_ > 2.0 * budget_ms) {
    solver_problems.push_back("solves take up to " + fixed(solve_ms_max_, 1) + " ms (budget " +
                              fixed(budget_ms, 0) + " ms)");
  }
  solver.message = solver_problems.empty() ? "ok" : "";
  for (size_t i = 0; i < solver_problems.size(); ++i) {
    solver.message += (i ? "; " : "") + solver_problems[i];
  }
  solver.values = {{"last solve (ms)", fixed(solve_ms_, 2)},
                   {"recent max solve (ms)", fixed(solve_ms_max_, 2)},
                   {"iterations", std::to_string(iterations_)},
                   {"failed window solves (total)",
                    std::to_string(totalCount("failed window solves"))}};
  out.push_back(solver);

  // Calibration: how far the estimated extrinsic and td moved from the config.
  HealthStatus calibration;
  calibration.name = "extrinsic and td";
  const double td_drift = std::abs(td_ - params_.td);
  const bool drifted = rotation_drift_deg_ > kExtrinsicRotationDriftDeg ||
                       translation_drift_ > kExtrinsicTranslationDrift || td_drift > kTdDrift;
  calibration.level =
      drifted && params_.extrinsic_mode != ExtrinsicMode::kCalibrate ? HealthLevel::kWarn
                                                                     : HealthLevel::kOk;
  calibration.message = calibration.level == HealthLevel::kOk
                            ? "ok"
                            : "moved from the config: " + fixed(rotation_drift_deg_, 2) +
                                  " deg, " + fixed(translation_drift_, 3) + " m, td " +
                                  fixed(1000.0 * td_drift, 1) + " ms";
  calibration.values = {{"extrinsic rotation drift (deg)", fixed(rotation_drift_deg_, 3)},
                        {"extrinsic translation drift (m)", fixed(translation_drift_, 4)},
                        {"t_bc (m)", fixed(t_bc_.x(), 4) + " " + fixed(t_bc_.y(), 4) + " " +
                                         fixed(t_bc_.z(), 4)},
                        {"td (ms)", fixed(1000.0 * td_, 2)}};
  out.push_back(calibration);
  return out;
}

}  // namespace vins_estimator
