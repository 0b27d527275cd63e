// IMU noise magnitudes as the VINS config gives them (acc_n, gyr_n, acc_w, gyr_w).
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

namespace vins_estimator {

// Used exactly as the original uses them: in each mid-point step both endpoint samples carry an
// independent noise of standard deviation acc_n / gyr_n, and the biases take a random-walk step
// of standard deviation acc_w * dt / gyr_w * dt (noise covariance diag(acc_n^2, gyr_n^2, acc_n^2,
// gyr_n^2, acc_w^2, gyr_w^2) with the step's noise Jacobian V). Note that a raw sample enters two
// consecutive steps, so this model matches a sample stream whose per-sample noise has standard
// deviation acc_n / sqrt(2) (see test_imu_preintegration.cc, CovarianceIsConsistent).
struct ImuNoise {
  double acc_n = 0.08;   // accelerometer measurement noise (m/s^2)
  double gyr_n = 0.004;  // gyroscope measurement noise (rad/s)
  double acc_w = 4e-5;   // accelerometer bias random walk (m/s^3)
  double gyr_w = 2e-6;   // gyroscope bias random walk (rad/s^2)

  // What one mid-point step of dt adds to the variance of the velocity (m/s)^2 and of the
  // attitude (rad^2) error, per axis, from the white noise: each endpoint's noise enters with
  // half weight, 2 * (0.5 acc_n dt)^2. The preintegration's covariance grows by this per step at
  // rest (test_imu_preintegration.cc); the IMU-rate propagation between solves adds the same.
  double velocityStepVariance(double dt) const { return 0.5 * acc_n * acc_n * dt * dt; }
  double attitudeStepVariance(double dt) const { return 0.5 * gyr_n * gyr_n * dt * dt; }

  // Throws std::invalid_argument unless every magnitude is finite and > 0 (a zero noise makes
  // the preintegrated covariance singular and the IMU factor's information infinite).
  void validate() const {
    const double values[] = {acc_n, gyr_n, acc_w, gyr_w};
    const char* names[] = {"acc_n", "gyr_n", "acc_w", "gyr_w"};
    for (int i = 0; i < 4; ++i) {
      if (!(values[i] > 0.0) || !std::isfinite(values[i])) {
        throw std::invalid_argument(std::string("ImuNoise: ") + names[i] +
                                    " must be finite and > 0, got " + std::to_string(values[i]));
      }
    }
  }
};

}  // namespace vins_estimator
