// SfmTrail: two overlapping windows' vision-only SfM chained into the newer one's frame. The
// chain must be the true trajectory up to one similarity, must observe the scale better than the
// window alone on a fast, weakly accelerated flight, and must refuse to chain what does not fit.
#include "simulated_window.h"
#include "vins_estimator/feature_manager.h"
#include "vins_estimator/initial/initial_sfm.h"
#include "vins_estimator/initial/sfm_trail.h"
#include "vins_estimator/initial/visual_inertial_alignment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace vins_estimator {
namespace {

using testing::SimulatedWindow;
using testing::SimulationOptions;
using testing::simulateWindow;

constexpr int kFrames = 10;  // one window

// 20 frames (2 s) of a fast flight that accelerates little: ~1 m/s, +-0.2 m/s^2.
SimulationOptions weaklyAcceleratedFlight(unsigned seed) {
  SimulationOptions o;
  o.num_frames = 2 * kFrames;
  o.translation_amplitude = Eigen::Vector3d(0.02, 0.03, 0.02);
  o.translation_frequency = Eigen::Vector3d(0.4, 0.35, 0.45);
  o.drift_velocity = Eigen::Vector3d(0.3, 0.9, 0.1);
  o.pixel_noise = 0.5;
  o.gyr_noise = 2.4e-3;
  o.acc_noise = 2.8e-2;
  o.seed = seed;
  return o;
}

// The SfM of window frames first .. first + kFrames - 1 of the simulation, as the estimator
// builds the alignment input from it.
struct WindowSfm {
  SfmResult sfm;
  std::vector<double> stamps;
  std::vector<AlignmentFrame> frames;

  WindowSfm(const SimulatedWindow& sim, int first) {
    FeatureManager features;
    for (int k = 0; k < kFrames; ++k) {
      features.addFeaturesCheckParallax(k, sim.frames[first + k].features, 0.0);
    }
    sfm = InitialSfM().reconstruct(kFrames, sfmFeaturesFrom(features));
    if (!sfm.success) return;
    for (int k = 0; k < kFrames; ++k) {
      AlignmentFrame f;
      f.R_c0_b = sfm.R_lc[k] * sim.R_bc.transpose();
      f.p_c0_c = sfm.p_lc[k];
      f.preintegration = sim.preintegrations[first + k].get();
      frames.push_back(f);
      stamps.push_back(sim.frames[first + k].time);
    }
  }
};

// Largest camera position error of `frames` (simulation frames first ..) against the truth,
// after the best similarity, relative to the positions' RMS spread.
double positionMisfit(const std::vector<AlignmentFrame>& frames, const SimulatedWindow& sim,
                      int first) {
  Eigen::Matrix3Xd estimated(3, frames.size()), truth(3, frames.size());
  for (size_t k = 0; k < frames.size(); ++k) {
    estimated.col(k) = frames[k].p_c0_c;
    truth.col(k) = sim.camera(first + static_cast<int>(k)).p_wc;
  }
  const Eigen::Matrix4d S = Eigen::umeyama(estimated, truth, true);
  const Eigen::Matrix3Xd moved =
      (S.topLeftCorner<3, 3>() * estimated).colwise() + S.topRightCorner<3, 1>();
  const double spread =
      std::sqrt((truth.colwise() - truth.rowwise().mean()).squaredNorm() / frames.size());
  return (moved - truth).colwise().norm().maxCoeff() / spread;
}

double trueScale(const SimulatedWindow& sim, const WindowSfm& w, int first) {
  return (sim.camera(first + kFrames - 1).p_wc - sim.camera(first).p_wc).norm() /
         (w.sfm.p_lc.back() - w.sfm.p_lc.front()).norm();
}

TEST(SfmTrail, ChainsTwoWindowsIntoTheNewerFrameAndObservesTheScaleBetter) {
  int better = 0, trials = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const SimulatedWindow sim = simulateWindow(weaklyAcceleratedFlight(seed));
    const WindowSfm older(sim, 0), newer(sim, kFrames);
    ASSERT_TRUE(older.sfm.success) << older.sfm.reason;
    ASSERT_TRUE(newer.sfm.success) << newer.sfm.reason;
    // A window 0.4 s after the older one shares 6 frames; the newest window shares none with the
    // older one but chains through the middle one.
    const WindowSfm middle(sim, 4);
    ASSERT_TRUE(middle.sfm.success) << middle.sfm.reason;

    SfmTrail trail;
    trail.record(older.stamps, older.frames);
    EXPECT_EQ(trail.framesBeforeWindow(), 0);
    trail.record(middle.stamps, middle.frames);
    ASSERT_EQ(trail.framesBeforeWindow(), 4) << trail.chainNote();
    trail.record(newer.stamps, newer.frames);
    ASSERT_EQ(trail.framesBeforeWindow(), kFrames) << trail.chainNote();
    EXPECT_NEAR(trail.spanBeforeWindow(), 1.0, 1e-9);

    std::vector<std::unique_ptr<ImuPreintegration>> storage;
    std::vector<AlignmentFrame> chain = trail.chain(&storage);
    ASSERT_EQ(chain.size(), 2u * kFrames);
    // The window's part is the newer SfM itself; the whole chain is the truth up to a similarity.
    for (int k = 0; k < kFrames; ++k) {
      EXPECT_LT((chain[kFrames + k].p_c0_c - newer.frames[k].p_c0_c).norm(), 1e-12);
    }
    const double misfit = positionMisfit(chain, sim, 0);
    EXPECT_LT(misfit, 0.02);

    std::vector<AlignmentFrame> window_frames = newer.frames;
    AlignmentOptions options;
    options.max_scale_relative_std = 1.0;  // compare the stds, do not refuse
    const AlignmentResult window_only = alignVisualInertial(window_frames, sim.t_bc, options);
    const AlignmentResult over_chain = alignVisualInertial(chain, sim.t_bc, options);
    ASSERT_TRUE(window_only.success) << window_only.reason;
    ASSERT_TRUE(over_chain.success) << over_chain.reason;
    const double truth = trueScale(sim, newer, kFrames);
    const double chain_error = std::abs(over_chain.scale - truth) / truth;
    std::printf("  figure: seed %u, chain misfit %.4f of the spread; scale relative std window "
                "%.4f, chain %.4f; scale error window %+.4f, chain %+.4f\n",
                seed, misfit, window_only.scale_relative_std, over_chain.scale_relative_std,
                (window_only.scale - truth) / truth, (over_chain.scale - truth) / truth);
    // Both come out low: the SfM positions' noise, a regressor of the scale, attenuates it as
    // much as it weighs against the acceleration's signal (none without pixel noise); the
    // chain's longer span carries more signal, so less of that bias.
    const double window_error = std::abs(window_only.scale - truth) / truth;
    EXPECT_LT(chain_error, window_error);
    EXPECT_LT(chain_error, 0.1);
    EXPECT_LT(over_chain.scale_relative_std, 0.5 * window_only.scale_relative_std);
    better += over_chain.scale_relative_std < 0.05 && window_only.scale_relative_std > 0.05;
    ++trials;
  }
  std::printf("  figure: %d of %d flights observable over the chain but not over the window\n",
              better, trials);
}

TEST(SfmTrail, KeepsOnlyTheSpanAndStartsAgainWhenTheWindowsDoNotChain) {
  const SimulatedWindow sim = simulateWindow(weaklyAcceleratedFlight(7));
  const WindowSfm older(sim, 0), middle(sim, 4), far(sim, 8), newer(sim, kFrames);
  ASSERT_TRUE(older.sfm.success && middle.sfm.success && far.sfm.success && newer.sfm.success);

  SfmTrailOptions short_span;
  short_span.max_span_before_window = 0.25;
  SfmTrail trail(short_span);
  trail.record(older.stamps, older.frames);
  trail.record(middle.stamps, middle.frames);
  EXPECT_EQ(trail.framesBeforeWindow(), 2);  // frames 2, 3: 0.2 s before frame 4
  std::vector<std::unique_ptr<ImuPreintegration>> storage;
  const std::vector<AlignmentFrame> chain = trail.chain(&storage);
  ASSERT_EQ(chain.size(), 2u + kFrames);
  EXPECT_EQ(chain[0].preintegration, nullptr);  // it linked a frame no longer kept
  for (size_t k = 1; k < chain.size(); ++k) ASSERT_NE(chain[k].preintegration, nullptr);

  // Two shared frames (8, 9) are too few to fit a similarity.
  SfmTrail sparse;
  sparse.record(older.stamps, older.frames);
  sparse.record(far.stamps, far.frames);
  EXPECT_EQ(sparse.framesBeforeWindow(), 0);
  EXPECT_NE(sparse.chainNote().find("2 frames shared"), std::string::npos) << sparse.chainNote();
  // No overlap at all.
  sparse.record(older.stamps, older.frames);
  sparse.record(newer.stamps, newer.frames);
  EXPECT_EQ(sparse.framesBeforeWindow(), 0);
  EXPECT_NE(sparse.chainNote().find("first frame"), std::string::npos) << sparse.chainNote();

  // A reconstruction pulled out of shape (a mistracked window): not chained.
  WindowSfm bent = middle;
  const double extent = (bent.frames.back().p_c0_c - bent.frames.front().p_c0_c).norm();
  for (int k = 2; k < 6; ++k) bent.frames[k].p_c0_c += 0.1 * extent * Eigen::Vector3d::UnitZ();
  SfmTrail strict;
  strict.record(older.stamps, older.frames);
  strict.record(bent.stamps, bent.frames);
  EXPECT_EQ(strict.framesBeforeWindow(), 0);
  EXPECT_NE(strict.chainNote().find("does not fit"), std::string::npos) << strict.chainNote();

  // An IMU that does not link the frames (a gap): not chained.
  std::vector<double> shifted = middle.stamps;
  for (double& t : shifted) t += 0.05;
  std::vector<double> older_shifted = older.stamps;
  for (size_t k = 4; k < older_shifted.size(); ++k) older_shifted[k] += 0.05;
  SfmTrail gap;
  gap.record(older_shifted, older.frames);
  gap.record(shifted, middle.frames);
  EXPECT_EQ(gap.framesBeforeWindow(), 0);
  EXPECT_NE(gap.chainNote().find("IMU"), std::string::npos) << gap.chainNote();

  // Bad input.
  std::vector<double> unordered = older.stamps;
  std::swap(unordered[2], unordered[3]);
  EXPECT_THROW(trail.record(unordered, older.frames), std::invalid_argument);
  std::vector<double> short_stamps(older.stamps.begin(), older.stamps.end() - 1);
  EXPECT_THROW(trail.record(short_stamps, older.frames), std::invalid_argument);
  std::vector<AlignmentFrame> missing = older.frames;
  missing[3].preintegration = nullptr;
  EXPECT_THROW(trail.record(older.stamps, missing), std::invalid_argument);
  SfmTrailOptions bad;
  bad.min_shared_frames = 2;
  EXPECT_THROW(SfmTrail{bad}, std::invalid_argument);
  trail.clear();
  EXPECT_EQ(trail.framesBeforeWindow(), 0);
}

}  // namespace
}  // namespace vins_estimator
