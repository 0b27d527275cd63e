// InitialExtrinsicRotation: camera->IMU rotation from five-point camera rotations and gyro
// preintegrations of a rotating simulated sequence (EuRoC extrinsic).
#include "simulated_window.h"
#include "vins_estimator/initial/initial_extrinsic_rotation.h"

#include <gtest/gtest.h>

#include <cstdio>

namespace vins_estimator {
namespace {

using testing::SimulatedWindow;
using testing::SimulationOptions;
using testing::rotationErrorDeg;
using testing::simulateWindow;

// A hand-held start-up: the user rotates the sensor about all axes.
SimulationOptions rotatingSequence() {
  SimulationOptions o;
  o.num_frames = 25;
  o.rotation_amplitude_deg = 25.0;
  o.rotation_frequency = Eigen::Vector3d(0.7, 0.5, 0.6);
  o.pixel_noise = 0.5;
  o.gyr_noise = 2.4e-3;  // ADIS16448 density 1.7e-4 rad/s/sqrt(Hz) at 200 Hz
  o.acc_noise = 2.8e-2;
  o.seed = 7;
  return o;
}

TEST(InitialExtrinsicRotation, RecoversEurocRotationFromARotatingSequence) {
  const SimulatedWindow window = simulateWindow(rotatingSequence());
  InitialExtrinsicRotation calibration;
  ExtrinsicRotationEstimate estimate;
  int converged_at = -1;
  for (int k = 1; k < window.options.num_frames; ++k) {
    estimate = calibration.addFramePair(window.correspondences(k - 1, k),
                                        window.preintegrations[k]->deltaQ());
    if (estimate.converged && converged_at < 0) converged_at = estimate.pair_count;
  }
  ASSERT_TRUE(estimate.converged) << estimate.reason;
  const double error_deg = rotationErrorDeg(estimate.R_bc, window.R_bc);
  std::printf("  figure: pairs until converged = %d (threshold >= %d)\n", converged_at,
              kWindowSize);
  std::printf("  figure: second smallest singular value = %.3f (threshold 0.25)\n",
              estimate.second_singular_value);
  std::printf("  figure: R_bc error = %.3f deg (threshold 1 deg)\n", error_deg);
  EXPECT_GE(converged_at, kWindowSize);
  EXPECT_LT(error_deg, 1.0);
}

TEST(InitialExtrinsicRotation, GyroBiasDegradesGracefully) {
  // The calibration runs before the gyro bias is known; a realistic EuRoC-like bias must still
  // give a usable rotation.
  SimulationOptions o = rotatingSequence();
  o.gyr_bias = Eigen::Vector3d(-0.002, 0.025, 0.08);
  const SimulatedWindow window = simulateWindow(o);
  InitialExtrinsicRotation calibration;
  ExtrinsicRotationEstimate estimate;
  for (int k = 1; k < o.num_frames; ++k) {
    estimate = calibration.addFramePair(window.correspondences(k - 1, k),
                                        window.preintegrations[k]->deltaQ());
  }
  ASSERT_TRUE(estimate.converged) << estimate.reason;
  const double error_deg = rotationErrorDeg(estimate.R_bc, window.R_bc);
  std::printf("  figure: R_bc error with gyro bias |bg| = %.3f rad/s = %.3f deg (threshold 2 deg)\n",
              o.gyr_bias.norm(), error_deg);
  EXPECT_LT(error_deg, 2.0);
}

TEST(InitialExtrinsicRotation, ExactRotationsGiveExactResultAndOutliersAreDownWeighted) {
  const SimulatedWindow window = simulateWindow(rotatingSequence());
  InitialExtrinsicRotation exact;
  InitialExtrinsicRotation with_outliers;
  for (int k = 1; k < window.options.num_frames; ++k) {
    const Eigen::Matrix3d R_b = window.frames[k - 1].R_wb.transpose() * window.frames[k].R_wb;
    const Eigen::Quaterniond q_b(R_b);
    const Eigen::Quaterniond q_c(window.R_bc.transpose() * R_b * window.R_bc);
    exact.addRotationPair(q_c, q_b);
    // Every 6th camera rotation is wrong by 20 degrees (a bad essential matrix).
    const Eigen::Quaterniond bad =
        k % 6 == 0 ? q_c * Eigen::Quaterniond(Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitY()))
                   : q_c;
    with_outliers.addRotationPair(bad, q_b);
  }
  const double exact_error = rotationErrorDeg(exact.estimate().R_bc, window.R_bc);
  const double outlier_error = rotationErrorDeg(with_outliers.estimate().R_bc, window.R_bc);
  std::printf("  figure: R_bc error from exact rotations = %.2e deg (threshold 1e-6)\n",
              exact_error);
  std::printf("  figure: R_bc error with 1/6 outlier pairs = %.3f deg (threshold 1 deg)\n",
              outlier_error);
  EXPECT_TRUE(exact.estimate().converged);
  EXPECT_LT(exact_error, 1e-6);
  EXPECT_LT(outlier_error, 1.0);
}

TEST(InitialExtrinsicRotation, RefusesWeakExcitationAndBadInput) {
  // Rotation about a single axis leaves the rotation about that axis unobservable.
  InitialExtrinsicRotation calibration;
  Eigen::Matrix3d R_bc;
  Eigen::Vector3d t_bc;
  testing::eurocExtrinsic(&R_bc, &t_bc);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Quaterniond q_b(Eigen::AngleAxisd(0.1 + 0.01 * k, Eigen::Vector3d::UnitX()));
    const Eigen::Quaterniond q_c(R_bc.transpose() * q_b.toRotationMatrix() * R_bc);
    calibration.addRotationPair(q_c, q_b);
  }
  std::printf("  figure: single-axis second smallest singular value = %.2e (threshold 0.25)\n",
              calibration.estimate().second_singular_value);
  EXPECT_FALSE(calibration.estimate().converged);
  EXPECT_NE(calibration.estimate().reason.find("excitation"), std::string::npos)
      << calibration.estimate().reason;

  const ExtrinsicRotationEstimate skipped =
      calibration.addFramePair({}, Eigen::Quaterniond::Identity());
  EXPECT_FALSE(skipped.converged);
  EXPECT_NE(skipped.reason.find("skipped"), std::string::npos);
  EXPECT_EQ(skipped.pair_count, 20);
  const Eigen::Quaterniond nan(std::nan(""), 0.0, 0.0, 0.0);
  EXPECT_FALSE(calibration.addRotationPair(nan, Eigen::Quaterniond::Identity()).converged);
  EXPECT_EQ(calibration.estimate().pair_count, 20);

  ExtrinsicRotationOptions bad;
  bad.min_rotation_pairs = 1;
  EXPECT_THROW(InitialExtrinsicRotation{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace vins_estimator
