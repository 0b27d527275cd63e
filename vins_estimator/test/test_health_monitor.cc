// The health statuses the node publishes on /diagnostics: each fault kind shows on its concern
// while it lasts (and HealthMonitor::kRecentWindow after), then the status returns to OK.
#include "vins_estimator/health_monitor.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "vins_estimator/estimator.h"

namespace vins_estimator {
namespace {

HealthStatus find(const std::vector<HealthStatus>& report, const std::string& concern) {
  for (const HealthStatus& s : report) {
    if (s.name.find(concern) != std::string::npos) return s;
  }
  throw std::runtime_error("no status " + concern);
}

// A healthy stream: IMU at 200 Hz, features at 10 Hz, arriving in real time from `t0`.
void feedHealthy(HealthMonitor& monitor, double t0, double duration) {
  for (int k = 0; k < duration * 200; ++k) {
    monitor.onImu(t0 + k * 0.005, InputOutcome{});
    if (k % 20 == 0) monitor.onFrame(t0 + k * 0.005, InputOutcome{}, 150);
  }
}

TEST(HealthMonitor, ReportsEachInputFaultWhileItLasts) {
  HealthMonitor monitor{EstimatorParams()};
  feedHealthy(monitor, 0.0, 3.0);
  std::vector<HealthStatus> report = monitor.report(3.0);
  ASSERT_EQ(report.size(), 5u);
  for (const HealthStatus& s : report) std::printf("  %s %s: %s\n", toString(s.level), s.name.c_str(), s.message.c_str());
  EXPECT_EQ(find(report, "input").level, HealthLevel::kOk) << find(report, "input").message;
  EXPECT_EQ(find(report, "initialization").level, HealthLevel::kWarn);  // never initialized

  struct Case {
    InputStatus status;
    HealthLevel level;
    const char* reported;
  };
  const Case cases[] = {
      {InputStatus::kAcceptedBridged, HealthLevel::kWarn, "IMU gaps bridged"},
      {InputStatus::kDroppedNonFinite, HealthLevel::kWarn, "non-finite"},
      {InputStatus::kDroppedOutOfRange, HealthLevel::kWarn, "out-of-range"},
      {InputStatus::kDroppedOutOfOrder, HealthLevel::kWarn, "out-of-order"},
      {InputStatus::kDroppedDuplicate, HealthLevel::kWarn, "duplicated"},
      {InputStatus::kAcceptedAfterGap, HealthLevel::kError, "too long"},
      {InputStatus::kAcceptedNewStream, HealthLevel::kError, "restarted"},
  };
  double t = 3.0;
  int reported = 0;
  for (const Case& c : cases) {
    InputOutcome fault;
    fault.status = c.status;
    monitor.onImu(t, fault);
    feedHealthy(monitor, t + 0.005, 1.0);
    const HealthStatus during = find(monitor.report(t + 1.0), "input");
    std::printf("  %s: %s\n", toString(during.level), during.message.c_str());
    EXPECT_EQ(during.level, c.level) << c.reported;
    EXPECT_NE(during.message.find(c.reported), std::string::npos) << during.message;
    reported += during.level == c.level ? 1 : 0;
    // Past the window the stream is healthy again.
    feedHealthy(monitor, t + 1.0, HealthMonitor::kRecentWindow + 0.5);
    t += 1.0 + HealthMonitor::kRecentWindow + 0.5;
    EXPECT_EQ(find(monitor.report(t), "input").level, HealthLevel::kOk) << c.reported;
  }
  std::printf("  figure: input fault kinds reported = %d/%zu (threshold %zu)\n", reported,
              std::size(cases), std::size(cases));

  // Spikes and clock jumps ride on accepted samples.
  InputOutcome spike;
  spike.spikes_dropped = 2;
  monitor.onImu(t, spike);
  InputOutcome jump;
  jump.clock_jump = 10.0;
  monitor.onFrame(t, jump, 150);
  monitor.onFrame(t + 0.45, InputOutcome{}, 0);  // a gap, then a black image
  const HealthStatus input = find(monitor.report(t + 0.5), "input");
  EXPECT_NE(input.message.find("2 IMU spikes"), std::string::npos) << input.message;
  EXPECT_NE(input.message.find("clock jumps"), std::string::npos) << input.message;
  EXPECT_NE(input.message.find("gaps in the feature frames"), std::string::npos) << input.message;
  EXPECT_NE(input.message.find("few features"), std::string::npos) << input.message;

  // A silent stream is an error.
  const HealthStatus silent = find(monitor.report(t + 2.0), "input");
  EXPECT_EQ(silent.level, HealthLevel::kError);
  EXPECT_NE(silent.message.find("no IMU for"), std::string::npos) << silent.message;
}

TEST(HealthMonitor, ReportsTrackingAndSolver) {
  EstimatorParams params;
  params.max_solver_time = 0.04;
  HealthMonitor monitor(params);
  Estimator estimator(params);  // uninitialized
  ProcessedFrame frame;
  frame.report.features_in_window = 5;
  frame.report.solve_ms = 200.0;
  frame.report.solve.iterations = 8;
  monitor.onProcessedFrame(1.0, frame, estimator);
  const std::vector<HealthStatus> report = monitor.report(1.0);
  EXPECT_EQ(find(report, "tracking").level, HealthLevel::kWarn);  // not initialized
  EXPECT_EQ(find(report, "solver").level, HealthLevel::kWarn);
  EXPECT_NE(find(report, "solver").message.find("200"), std::string::npos);
  EXPECT_EQ(find(report, "extrinsic").level, HealthLevel::kOk);
}

TEST(HealthMonitor, ReportsFailedWindowSolvesWhileRecent) {
  EstimatorParams params;
  HealthMonitor monitor(params);
  Estimator estimator(params);
  ProcessedFrame frame;
  frame.report.solve_ms = 5.0;
  frame.report.solve.iterations = 3;
  monitor.onProcessedFrame(1.0, frame, estimator);
  EXPECT_EQ(find(monitor.report(1.0), "solver").level, HealthLevel::kOk);

  frame.report.solve.failure = "linear solver failure: the linearized system is singular";
  monitor.onProcessedFrame(1.1, frame, estimator);
  HealthStatus solver = find(monitor.report(1.1), "solver");
  EXPECT_EQ(solver.level, HealthLevel::kWarn);
  EXPECT_NE(solver.message.find("1 failed window solves"), std::string::npos) << solver.message;
  EXPECT_NE(solver.message.find("singular"), std::string::npos) << solver.message;

  // Healthy solves after it: back to OK once the failure is no longer recent; the total stays.
  frame.report.solve.failure.clear();
  const double later = 1.1 + HealthMonitor::kRecentWindow + 0.5;
  monitor.onProcessedFrame(later, frame, estimator);
  solver = find(monitor.report(later), "solver");
  EXPECT_EQ(solver.level, HealthLevel::kOk) << solver.message;
  bool total_shown = false;
  for (const auto& [key, value] : solver.values) {
    if (key == "failed window solves (total)") total_shown = value == "1";
  }
  EXPECT_TRUE(total_shown);
}

// A platform at rest before vision initializes: the estimator has a pose (publish_rest_pose),
// and /diagnostics says where it comes from.
TEST(HealthMonitor, NamesThePoseFromTheRest) {
  EstimatorParams params;
  HealthMonitor monitor(params);
  Estimator estimator(params);
  const Eigen::Vector3d specific_force(9.7, 0.5, -1.2);  // tilted, at rest
  std::vector<FeaturePoint> points;
  for (int i = 0; i < 60; ++i) {
    FeaturePoint p;
    p.id = i;
    p.pixel = Eigen::Vector2d(12.0 * (i % 10) + 100.0, 20.0 * (i / 10) + 100.0);
    p.normalized =
        Eigen::Vector3d((p.pixel.x() - 376.0) / 460.0, (p.pixel.y() - 240.0) / 460.0, 1.0);
    points.push_back(p);
  }
  // Frame f at 10 Hz with the IMU since the previous one (200 Hz), nothing moving.
  const auto atRest = [&](int f) {
    SynchronizedMeasurement m;
    m.frame.timestamp = 0.1 * f;
    m.frame.points = points;
    for (int k = 0; k <= 20 && f > 0; ++k) {
      ImuSample s;
      s.t = 0.1 * (f - 1) + 0.005 * k;
      s.acc = specific_force;
      s.gyr = Eigen::Vector3d(0.002, -0.001, 0.003);
      m.imu.push_back(s);
    }
    return m;
  };
  double first_pose = -1.0;
  for (int f = 0; f <= 6; ++f) {
    const SynchronizedMeasurement m = atRest(f);
    ProcessedFrame frame;
    frame.stamp = m.frame.timestamp;
    frame.report = estimator.process(m);
    monitor.onProcessedFrame(frame.stamp, frame, estimator);
    if (first_pose < 0.0 && estimator.hasPose()) first_pose = frame.stamp;
  }
  std::printf("pose from the rest after %.1f s of frames\n", first_pose);
  ASSERT_TRUE(estimator.hasPose());
  EXPECT_FALSE(estimator.initialized());
  EXPECT_LE(first_pose, 0.5);
  const BodyState pose = estimator.latestState();
  EXPECT_LT(pose.p.norm(), 1e-9);
  EXPECT_LT((pose.R * specific_force).normalized().head<2>().norm(), 1e-9) << "level";
  ASSERT_TRUE(estimator.latestCovariance());
  const HealthStatus init = find(monitor.report(0.6), "initialization");
  EXPECT_NE(init.message.find("pose from the rest"), std::string::npos) << init.message;
  bool output_named = false;
  for (const auto& [key, value] : init.values) {
    if (key == "output") output_named = value.find("pose from the rest") != std::string::npos;
  }
  EXPECT_TRUE(output_named);

  // Switched off: nothing before initialization, as the original.
  params.publish_rest_pose = false;
  Estimator silent(params);
  for (int f = 0; f <= 6; ++f) silent.process(atRest(f));
  EXPECT_FALSE(silent.hasPose());
}

// Frames the estimator skipped because it fell behind show on the input status (they arrived:
// no gap in the stream); the attitude-only output before initialization is named.
TEST(HealthMonitor, ReportsStaleFramesAndTheAttitudeOnlyOutput) {
  HealthMonitor monitor{EstimatorParams()};
  monitor.setAttitudeOnly(true);
  feedHealthy(monitor, 0.0, 2.0);
  monitor.onStaleFrameDropped(2.0);
  monitor.onStaleFrameDropped(2.05);
  feedHealthy(monitor, 2.1, 0.5);
  const std::vector<HealthStatus> report = monitor.report(2.6);
  const HealthStatus input = find(report, "input");
  EXPECT_EQ(input.level, HealthLevel::kWarn) << input.message;
  EXPECT_NE(input.message.find("stale frames dropped"), std::string::npos) << input.message;
  EXPECT_EQ(input.message.find("no features"), std::string::npos) << input.message;
  const HealthStatus init = find(report, "initialization");
  EXPECT_NE(init.message.find("attitude only"), std::string::npos) << init.message;
  bool output_named = false;
  for (const auto& [key, value] : init.values) {
    if (key == "output") output_named = value.find("attitude only") != std::string::npos;
  }
  EXPECT_TRUE(output_named);

  // Long after: the drops are no longer recent.
  const double later = 2.6 + HealthMonitor::kRecentWindow + 1.0;
  feedHealthy(monitor, 2.6, later - 2.6);
  EXPECT_EQ(find(monitor.report(later), "input").level, HealthLevel::kOk)
      << find(monitor.report(later), "input").message;
}

}  // namespace
}  // namespace vins_estimator
