// FeatureManager: keyframe decision, correspondences, triangulation, inverse depths, shifts.
#include "simulated_window.h"
#include "vins_estimator/feature_manager.h"
#include "vins_estimator/triangulation.h"

#include <camera_model/kannala_brandt_camera.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <random>
#include <vector>

namespace vins_estimator {
namespace {

using testing::SimulatedWindow;
using testing::SimulationOptions;
using testing::simulateWindow;

constexpr double kFocal = 460.0;

// `count` features on a grid, all displaced by `shift_px` pixels along x.
std::vector<FeaturePoint> gridFeatures(int count, double shift_px) {
  std::vector<FeaturePoint> features;
  for (int i = 0; i < count; ++i) {
    FeaturePoint m;
    m.id = i;
    m.normalized =
        Eigen::Vector3d(-0.5 + 0.1 * (i % 10) + shift_px / kFocal, -0.3 + 0.1 * (i / 10), 1.0);
    features.push_back(m);
  }
  return features;
}

// Adds frames 0..last of the simulation to a manager.
FeatureManager managerWith(const SimulatedWindow& window, int last) {
  FeatureManager manager;
  manager.setExtrinsicRotation(window.R_bc);
  for (int k = 0; k <= last; ++k) manager.addFeaturesCheckParallax(k, window.frames[k].features, 0.0);
  return manager;
}

TEST(FeatureManager, FirstFramesAndWeakTrackingAreKeyframes) {
  FeatureManager manager;
  EXPECT_TRUE(manager.addFeaturesCheckParallax(0, gridFeatures(50, 0.0), 0.0));
  EXPECT_TRUE(manager.addFeaturesCheckParallax(1, gridFeatures(50, 0.0), 0.0));
  EXPECT_FALSE(manager.addFeaturesCheckParallax(2, gridFeatures(50, 0.0), 0.0));  // static
  // Only 10 of the new frame's features continue a track: tracking degenerates -> keyframe.
  std::vector<FeaturePoint> mostly_new = gridFeatures(10, 0.0);
  for (int i = 100; i < 150; ++i) {
    mostly_new.push_back(gridFeatures(1, 0.0).at(0));
    mostly_new.back().id = i;
  }
  EXPECT_TRUE(manager.addFeaturesCheckParallax(3, mostly_new, 0.0));
  std::printf("  figure: tracked features in the weak frame = %d (threshold %d)\n",
              manager.lastTrackedCount(), manager.options().min_tracked_features);
  EXPECT_EQ(manager.lastTrackedCount(), 10);
}

TEST(FeatureManager, PointsEnterInIdOrderAndARepeatedIdCountsOnce) {
  std::vector<FeaturePoint> points = gridFeatures(6, 0.0);
  std::reverse(points.begin(), points.end());  // ids 5, 4, ..., 0
  FeaturePoint repeated = points[2];           // id 3 again, 1 px further right: this one counts
  repeated.normalized.x() += 1.0 / kFocal;
  points.push_back(repeated);
  FeatureManager manager;
  manager.addFeaturesCheckParallax(0, points, 0.0);
  std::vector<int> ids;
  for (const FeatureTrack& track : manager.tracks()) ids.push_back(track.id);
  const FeatureTrack& track3 = *std::next(manager.tracks().begin(), 3);
  const double kept_shift_px = (track3.observations[0].normalized.x() - (-0.2)) * kFocal;
  std::printf("  figure: track count = %d (expected 6), id 3 kept at +%.3f px (expected +1)\n",
              manager.trackCount(), kept_shift_px);
  EXPECT_EQ(ids, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(track3.id, 3);
  EXPECT_NEAR(kept_shift_px, 1.0, 1e-9);
  EXPECT_EQ(manager.skippedMeasurementCount(), 0);
}

// With per-ray weights each observation keeps the lens' Jacobian at its ray, computed once.
TEST(FeatureManager, ObservationsKeepTheLensJacobianWhenWeightingPerRay) {
  camera_model::KannalaBrandtParameters kb;
  kb.image_width = kb.image_height = 512;
  kb.mu = kb.mv = 191.0;
  kb.u0 = kb.v0 = 256.0;
  FeatureManagerOptions options;
  options.lens = std::make_shared<const LensResolution>(
      std::make_shared<camera_model::KannalaBrandtCamera>(kb));
  FeatureManager weighted(options);
  std::vector<FeaturePoint> points = gridFeatures(5, 0.0);
  points[1].normalized *= 2.0;  // (x, y, 1) scaled: the manager publishes it on z = 1
  weighted.addFeaturesCheckParallax(0, points, 0.0);
  int kept = 0;
  for (const FeatureTrack& track : weighted.tracks()) {
    const FeatureObservation& o = track.observations.front();
    kept += o.lens_jacobian.has_value() ? 1 : 0;
    ASSERT_TRUE(o.lens_jacobian.has_value()) << "track " << track.id;
    EXPECT_LT((*o.lens_jacobian - options.lens->unitRayJacobian(o.normalized)).norm(), 1e-15);
  }
  std::printf("  figure: observations keeping the lens Jacobian = %d of %zu (expected all)\n",
              kept, points.size());
  FeatureManager uniform;
  uniform.addFeaturesCheckParallax(0, points, 0.0);
  for (const FeatureTrack& track : uniform.tracks()) {
    EXPECT_FALSE(track.observations.front().lens_jacobian.has_value());
  }
}

TEST(FeatureManager, KeyframeDecisionFollowsSyntheticParallax) {
  // Parallax is measured between the 3rd and 2nd newest frames: frames 0 and 1 when adding 2.
  for (const double shift_px : {0.0, 5.0, 9.0, 11.0, 20.0}) {
    FeatureManager manager;  // keyframe_parallax 10 px at focal 460
    manager.addFeaturesCheckParallax(0, gridFeatures(50, 0.0), 0.0);
    manager.addFeaturesCheckParallax(1, gridFeatures(50, shift_px), 0.0);
    const bool keyframe = manager.addFeaturesCheckParallax(2, gridFeatures(50, shift_px), 0.0);
    ASSERT_TRUE(manager.lastMeanParallax().has_value());
    const double parallax_px = *manager.lastMeanParallax() * kFocal;
    std::printf("  figure: shift %.0f px -> mean parallax = %.3f px, keyframe = %d (threshold 10 px)\n",
                shift_px, parallax_px, keyframe);
    EXPECT_NEAR(parallax_px, shift_px, 1e-9);
    EXPECT_EQ(keyframe, shift_px >= 10.0);
  }
}

TEST(FeatureManager, GyroCompensationRemovesRotationParallax) {
  // Pure rotation: large image motion but no baseline.
  SimulationOptions options = SimulationOptions::stationary();
  options.rotation_amplitude_deg = 20.0;
  const SimulatedWindow window = simulateWindow(options);

  FeatureManager raw;
  FeatureManager compensated;
  compensated.setExtrinsicRotation(window.R_bc);
  bool raw_keyframe = false, compensated_keyframe = false;
  for (int k = 0; k <= 2; ++k) {
    raw_keyframe = raw.addFeaturesCheckParallax(k, window.frames[k].features, 0.0);
    // Gyro rotation of the interval 0 -> 1, as the estimator gets it from the preintegration.
    const auto gyro = k == 2 ? std::optional<Eigen::Quaterniond>(window.preintegrations[1]->deltaQ())
                             : std::nullopt;
    compensated_keyframe = compensated.addFeaturesCheckParallax(k, window.frames[k].features, 0.0, gyro);
  }
  ASSERT_TRUE(raw.lastMeanParallax() && compensated.lastMeanParallax());
  const double raw_px = *raw.lastMeanParallax() * kFocal;
  const double compensated_px = *compensated.lastMeanParallax() * kFocal;
  std::printf("  figure: pure rotation parallax raw = %.2f px, gyro-compensated = %.4f px "
              "(thresholds: raw > 10 px, compensated < 1 px)\n", raw_px, compensated_px);
  EXPECT_GT(raw_px, 10.0);
  EXPECT_TRUE(raw_keyframe);
  // What remains is real parallax: the camera sits 6.8 cm off the rotating IMU, so it translates
  // ~7 mm per frame (~0.6 px at 5 m).
  EXPECT_LT(compensated_px, 1.0);
  EXPECT_FALSE(compensated_keyframe);
}

TEST(FeatureManager, CorrespondencesMatchTheTracks) {
  const SimulatedWindow window = simulateWindow(SimulationOptions());
  const FeatureManager manager = managerWith(window, kWindowSize);
  for (const auto& [a, b] : {std::pair<int, int>{0, kWindowSize}, {4, 5}, {2, 9}}) {
    const auto pairs = manager.getCorresponding(a, b);
    const auto expected = window.correspondences(a, b);
    std::printf("  figure: correspondences %d-%d = %zu (expected %zu)\n", a, b, pairs.size(),
                expected.size());
    ASSERT_EQ(pairs.size(), expected.size());
    for (size_t i = 0; i < pairs.size(); ++i) {
      EXPECT_EQ(pairs[i].first, expected[i].first);
      EXPECT_EQ(pairs[i].second, expected[i].second);
    }
  }
}

TEST(FeatureManager, TriangulationRecoversTrueDepthsNoiseFree) {
  const SimulatedWindow window = simulateWindow(SimulationOptions());
  FeatureManager manager = managerWith(window, kWindowSize);
  manager.triangulate(window.cameras());
  double max_relative_error = 0.0;
  int triangulated = 0;
  for (const FeatureTrack& track : manager.tracks()) {
    if (!FeatureManager::isOptimizable(track)) {
      EXPECT_EQ(track.depth_status, DepthStatus::kUnknown);
      continue;
    }
    ASSERT_EQ(track.depth_status, DepthStatus::kOk);
    const double truth = window.trueDepth(track.id, track.start_frame);
    max_relative_error = std::max(max_relative_error, std::abs(track.depth - truth) / truth);
    ++triangulated;
  }
  std::printf("  figure: triangulated features = %d (threshold > 100)\n", triangulated);
  std::printf("  figure: max relative depth error = %.2e (threshold 1e-6)\n", max_relative_error);
  EXPECT_GT(triangulated, 100);
  EXPECT_EQ(triangulated, manager.optimizableFeatureCount());
  EXPECT_LT(max_relative_error, 1e-6);
}

TEST(FeatureManager, ParallaxGateLeavesFeaturesWithoutBaselineUnknown) {
  const SimulatedWindow window = simulateWindow(SimulationOptions());
  // Every camera at the first camera's position: the rays meet at no finite point.
  std::vector<CameraPose> still = window.cameras();
  for (CameraPose& camera : still) camera.p_wc = still.front().p_wc;
  FeatureManager gated = managerWith(window, kWindowSize);
  gated.triangulate(still, 1.5 * M_PI / 180.0);
  int optimizable = 0;
  for (const FeatureTrack& track : gated.tracks()) {
    if (!FeatureManager::isOptimizable(track)) continue;
    ++optimizable;
    EXPECT_EQ(track.depth_status, DepthStatus::kUnknown) << "feature " << track.id;
  }
  EXPECT_GT(optimizable, 100);
  // The moving window passes the same gate with the true depths, as without it.
  FeatureManager moving = managerWith(window, kWindowSize);
  moving.triangulate(window.cameras(), 1e-3);
  int kept = 0;
  for (const FeatureTrack& track : moving.tracks()) {
    if (!FeatureManager::isOptimizable(track) || track.depth_status != DepthStatus::kOk) continue;
    ++kept;
    const double truth = window.trueDepth(track.id, track.start_frame);
    EXPECT_LT(std::abs(track.depth - truth) / truth, 1e-6);
  }
  std::printf("  figure: features past a 1 mrad gate = %d of %d (threshold > 90 %%)\n", kept,
              moving.optimizableFeatureCount());
  EXPECT_GT(kept, 0.9 * moving.optimizableFeatureCount());
}

TEST(FeatureManager, InverseDepthsRoundTripAndFailuresAreRemoved) {
  const SimulatedWindow window = simulateWindow(SimulationOptions());
  FeatureManager manager = managerWith(window, kWindowSize);
  manager.triangulate(window.cameras());
  Eigen::VectorXd inverse = manager.inverseDepths();
  ASSERT_EQ(inverse.size(), manager.optimizableFeatureCount());
  manager.setInverseDepths(inverse);
  EXPECT_LT((manager.inverseDepths() - inverse).cwiseAbs().maxCoeff(), 1e-15);

  // The optimizer pushes every 5th feature behind the camera and one to infinity.
  for (int i = 0; i < inverse.size(); i += 5) inverse(i) = -inverse(i);
  inverse(1) = 0.0;
  const int expected_failures = (static_cast<int>(inverse.size()) + 4) / 5 + 1;
  const int before = manager.trackCount();
  manager.setInverseDepths(inverse);
  manager.removeFailures();
  std::printf("  figure: removed failures = %d (expected %d)\n", before - manager.trackCount(),
              expected_failures);
  EXPECT_EQ(before - manager.trackCount(), expected_failures);
  for (const FeatureTrack& track : manager.tracks()) EXPECT_NE(track.depth_status, DepthStatus::kFailed);

  EXPECT_THROW(manager.setInverseDepths(Eigen::VectorXd::Ones(3)), std::invalid_argument);

  const int id = manager.tracks().front().id;
  manager.removeOutliers({id, 123456});
  EXPECT_EQ(manager.findTrack(id), nullptr);
}

TEST(FeatureManager, MarginalizingTheOldestFrameKeepsDepthsConsistent) {
  SimulationOptions options;
  options.num_frames = kWindowFrames + 1;  // one more frame to add after the shift
  const SimulatedWindow window = simulateWindow(options);
  FeatureManager manager = managerWith(window, kWindowSize);
  std::vector<CameraPose> cameras = window.cameras();
  manager.triangulate(cameras);

  manager.removeOldestFrameShiftDepths(cameras[0], cameras[1]);
  // Window frame k is now simulation frame k + 1.
  double max_relative_error = 0.0;
  int checked = 0;
  for (const FeatureTrack& track : manager.tracks()) {
    EXPECT_GE(track.observations.size(), 1u);
    for (int k = track.start_frame; k <= track.endFrame(); ++k) {
      ASSERT_EQ(track.observationIn(k).normalized, window.frames[k + 1].find(track.id)->normalized);
    }
    if (track.depth_status != DepthStatus::kOk) continue;
    const double truth = window.trueDepth(track.id, track.start_frame + 1);
    max_relative_error = std::max(max_relative_error, std::abs(track.depth - truth) / truth);
    ++checked;
  }
  std::printf("  figure: depths checked after the shift = %d (threshold > 100)\n", checked);
  std::printf("  figure: max relative depth error after the shift = %.2e (threshold 1e-6)\n",
              max_relative_error);
  EXPECT_GT(checked, 100);
  EXPECT_LT(max_relative_error, 1e-6);

  // The window goes on: the next frame is added at the last index.
  manager.addFeaturesCheckParallax(kWindowSize, window.frames[kWindowSize + 1].features, 0.0);
  EXPECT_EQ(manager.skippedMeasurementCount(), 0);
}

TEST(FeatureManager, DroppingTheSecondNewestFrameShiftsTheNewest) {
  const SimulatedWindow window = simulateWindow(SimulationOptions());
  FeatureManager manager = managerWith(window, kWindowSize);
  const int before = manager.trackCount();
  manager.removeSecondNewestFrame(kWindowSize);
  int only_in_dropped = 0;
  for (const FeaturePoint& m : window.frames[kWindowSize - 1].features) {
    bool elsewhere = false;
    for (int k = 0; k <= kWindowSize; ++k) {
      if (k != kWindowSize - 1 && window.frames[k].find(m.id)) elsewhere = true;
    }
    only_in_dropped += elsewhere ? 0 : 1;
  }
  EXPECT_EQ(before - manager.trackCount(), only_in_dropped);
  // Window frames 0..8 are unchanged, window frame 9 is simulation frame 10.
  for (const FeatureTrack& track : manager.tracks()) {
    for (int k = track.start_frame; k <= track.endFrame(); ++k) {
      const int sim = k < kWindowSize - 1 ? k : kWindowSize;
      ASSERT_EQ(track.observationIn(k).normalized, window.frames[sim].find(track.id)->normalized)
          << "feature " << track.id << " window frame " << k;
    }
    EXPECT_LE(track.endFrame(), kWindowSize - 1);
  }
  std::printf("  figure: tracks removed with the dropped frame = %d (expected %d)\n",
              before - manager.trackCount(), only_in_dropped);
  EXPECT_THROW(manager.removeSecondNewestFrame(0), std::invalid_argument);
}

TEST(FeatureManager, BadInputIsRejectedClearly) {
  FeatureManager manager;
  EXPECT_THROW(manager.addFeaturesCheckParallax(-1, {}, 0.0), std::invalid_argument);
  EXPECT_THROW(manager.addFeaturesCheckParallax(kWindowSize + 1, {}, 0.0), std::invalid_argument);
  std::vector<FeaturePoint> features = gridFeatures(30, 0.0);
  features[1].normalized.x() = std::numeric_limits<double>::quiet_NaN();
  features[2].normalized.z() = -1.0;
  manager.addFeaturesCheckParallax(0, features, 0.0);
  EXPECT_EQ(manager.skippedMeasurementCount(), 2);
  EXPECT_EQ(manager.trackCount(), 28);
  // Frame 1 is skipped by the caller: the known ids cannot continue their tracks in frame 2.
  manager.addFeaturesCheckParallax(2, gridFeatures(30, 0.0), 0.0);
  EXPECT_EQ(manager.skippedMeasurementCount(), 28);
  EXPECT_THROW(FeatureManager(FeatureManagerOptions{-1.0, 20, 5.0, 0.1}), std::invalid_argument);

  // Triangulation needs a pose for every observing frame.
  const SimulatedWindow window = simulateWindow(SimulationOptions());
  FeatureManager full = managerWith(window, kWindowSize);
  std::vector<CameraPose> cameras = window.cameras();
  cameras.resize(3);
  EXPECT_THROW(full.triangulate(cameras), std::invalid_argument);
  EXPECT_THROW(full.scaleDepths(-2.0), std::invalid_argument);
}

TEST(Triangulation, DltIsExactAndRefusesParallelRays) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double max_error = 0.0;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d X(u(rng), u(rng), 4.0 + u(rng));
    std::vector<TriangulationView> views;
    for (int v = 0; v < 4; ++v) {
      TriangulationView view;
      view.R_cw = Eigen::AngleAxisd(0.1 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized())
                      .toRotationMatrix();
      view.t_cw = Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 0.1 * u(rng));
      view.ray = (view.R_cw * X + view.t_cw) * (1.0 + v);  // any ray length
      views.push_back(view);
    }
    const auto solved = triangulateDlt(views);
    ASSERT_TRUE(solved.has_value());
    max_error = std::max(max_error, (*solved - X).norm());
  }
  std::printf("  figure: DLT max point error = %.2e m (threshold 1e-9)\n", max_error);
  EXPECT_LT(max_error, 1e-9);

  TriangulationView a, b;
  a.ray = b.ray = Eigen::Vector3d(0.1, 0.2, 1.0);
  EXPECT_FALSE(triangulateDlt({a, b}).has_value());  // same centre: depth undetermined
  b.t_cw = Eigen::Vector3d(0.5, 0.0, 0.0);
  EXPECT_FALSE(triangulateDlt({a, b}).has_value());  // parallel rays: point at infinity
  EXPECT_FALSE(triangulateDlt({a}).has_value());
  b.ray = Eigen::Vector3d::Zero();
  EXPECT_FALSE(triangulateDlt({a, b}).has_value());
}

}  // namespace
}  // namespace vins_estimator
