// Statistics of the initialization over many simulated windows (not a test): acceptance rate and
// error distribution of the vision-only SfM + visual-inertial alignment, its run time, and the
// extrinsic rotation calibration. Scenarios: hand-held excitation, a third of it, and windows
// that must be refused: constant velocity, rotation only, an IMU one frame (100 ms) ahead of the
// camera. Usage: vins_estimator_benchmark_initialization [windows=50]
#include "simulated_window.h"
#include "vins_estimator/initial/initial_extrinsic_rotation.h"
#include "vins_estimator/initial/initial_sfm.h"
#include "vins_estimator/initial/visual_inertial_alignment.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

namespace {

using namespace vins_estimator;
using namespace vins_estimator::testing;

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, static_cast<size_t>(p * (values.size() - 1) + 0.5))];
}

SimulationOptions realistic(unsigned seed) {
  SimulationOptions o;
  o.pixel_noise = 0.5;
  o.gyr_noise = 2.4e-3;
  o.acc_noise = 2.8e-2;
  o.gyr_bias = Eigen::Vector3d(-0.00224703, 0.0215352, 0.0770299);  // EuRoC V1_01_easy start
  o.acc_bias = Eigen::Vector3d(-0.0180115, 0.0659796, 0.0309774);
  o.seed = seed;
  return o;
}

struct Stats {
  int windows = 0, sfm_ok = 0, accepted = 0;
  std::vector<double> scale_error, gravity_deg, bias_error, sfm_ms, align_ms, sfm_cpu_ms;
  std::vector<double> residual_rms;  // whitened alignment residual, every aligned window
};

enum class Scenario { kMotion, kConstantVelocity, kRotationOnly, kImuFrameAhead };

void runScenario(const char* name, Scenario scenario, double amplitude_factor, int windows) {
  Stats s;
  for (int i = 0; i < windows; ++i) {
    SimulationOptions o = realistic(1000 + i);
    o.translation_amplitude *= amplitude_factor;
    if (scenario == Scenario::kConstantVelocity) o.drift_velocity = Eigen::Vector3d(0.2, 0.8, 0.3);
    if (scenario == Scenario::kRotationOnly) {
      o.drift_velocity.setZero();
      o.rotation_amplitude_deg = 15.0;
    }
    const SimulatedWindow w = simulateWindow(o);
    FeatureManager features;
    for (int k = 0; k < o.num_frames; ++k) features.addFeaturesCheckParallax(k, w.frames[k].features, 0.0);
    ++s.windows;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    const SfmResult sfm = InitialSfM().reconstruct(o.num_frames, sfmFeaturesFrom(features));
    const std::clock_t c1 = std::clock();
    const auto t1 = std::chrono::steady_clock::now();
    s.sfm_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    s.sfm_cpu_ms.push_back(1000.0 * (c1 - c0) / CLOCKS_PER_SEC);
    if (!sfm.success) continue;
    ++s.sfm_ok;
    std::vector<AlignmentFrame> frames;
    // kImuFrameAhead: every interval gets the IMU of the next one (the last frame is dropped).
    const int ahead = scenario == Scenario::kImuFrameAhead ? 1 : 0;
    for (int k = 0; k + ahead < o.num_frames; ++k) {
      frames.push_back({sfm.R_lc[k] * w.R_bc.transpose(), sfm.p_lc[k],
                        k > 0 ? w.preintegrations[k + ahead].get() : nullptr});
    }
    AlignmentOptions options;
    options.g_norm = o.g_norm;
    const auto t2 = std::chrono::steady_clock::now();
    const AlignmentResult a = alignVisualInertial(frames, w.t_bc, options);
    const auto t3 = std::chrono::steady_clock::now();
    s.align_ms.push_back(std::chrono::duration<double, std::milli>(t3 - t2).count());
    if (a.residual_rms > 0.0) s.residual_rms.push_back(a.residual_rms);
    if (!a.success) continue;
    ++s.accepted;
    const CameraPose ref = w.camera(sfm.reference_frame);
    const CameraPose newest = w.camera(o.num_frames - 1);
    const double true_scale = (newest.p_wc - ref.p_wc).norm() / sfm.p_lc.back().norm();
    const Eigen::Vector3d g_true = ref.R_wc.transpose() * w.gravity();
    s.scale_error.push_back(100.0 * std::abs(a.scale - true_scale) / true_scale);
    s.gravity_deg.push_back(std::acos(std::min(1.0, a.gravity_c0.normalized().dot(g_true.normalized()))) *
                            180.0 / M_PI);
    s.bias_error.push_back(100.0 * (a.gyro_bias - o.gyr_bias).norm() / o.gyr_bias.norm());
  }
  std::printf("| %s | %d | %d | %d | %.2f / %.2f | %.3f / %.3f | %.1f / %.1f | %.2f / %.2f | %.1f (%.1f CPU) | %.2f |\n",
              name, s.windows, s.sfm_ok, s.accepted, percentile(s.scale_error, 0.5),
              percentile(s.scale_error, 1.0), percentile(s.gravity_deg, 0.5),
              percentile(s.gravity_deg, 1.0), percentile(s.bias_error, 0.5),
              percentile(s.bias_error, 1.0), percentile(s.residual_rms, 0.5),
              percentile(s.residual_rms, 1.0), percentile(s.sfm_ms, 0.5),
              percentile(s.sfm_cpu_ms, 0.5), percentile(s.align_ms, 0.5));
}

void runExtrinsic(int sequences) {
  std::vector<double> errors, pairs;
  int converged = 0;
  for (int i = 0; i < sequences; ++i) {
    SimulationOptions o = realistic(2000 + i);
    o.num_frames = 25;
    o.rotation_amplitude_deg = 25.0;
    o.rotation_frequency = Eigen::Vector3d(0.7, 0.5, 0.6);
    const SimulatedWindow w = simulateWindow(o);
    InitialExtrinsicRotation calibration;
    int converged_at = -1;
    for (int k = 1; k < o.num_frames; ++k) {
      const ExtrinsicRotationEstimate e =
          calibration.addFramePair(w.correspondences(k - 1, k), w.preintegrations[k]->deltaQ());
      if (e.converged && converged_at < 0) converged_at = e.pair_count;
    }
    if (!calibration.estimate().converged) continue;
    ++converged;
    pairs.push_back(converged_at);
    errors.push_back(rotationErrorDeg(calibration.estimate().R_bc, w.R_bc));
  }
  std::printf("\nextrinsic rotation (24 pairs, gyro bias not yet known): converged %d / %d, "
              "pairs to converge median %.0f, R_bc error median %.3f deg, max %.3f deg\n",
              converged, sequences, percentile(pairs, 0.5), percentile(errors, 0.5),
              percentile(errors, 1.0));
}

}  // namespace

int main(int argc, char** argv) {
  const int windows = argc > 1 ? std::max(1, std::atoi(argv[1])) : 50;
  std::printf("| scenario | windows | SfM ok | accepted | scale error %% median / max | "
              "gravity deg median / max | gyro bias error %% median / max | alignment residual "
              "RMS median / max | SfM ms median | alignment ms median |\n"
              "|---|---|---|---|---|---|---|---|---|---|\n");
  runScenario("hand-held excitation", Scenario::kMotion, 1.0, windows);
  runScenario("1/3 of the excitation", Scenario::kMotion, 1.0 / 3.0, windows);
  runScenario("constant velocity (must be refused)", Scenario::kConstantVelocity, 0.0, windows);
  runScenario("rotation only (must be refused)", Scenario::kRotationOnly, 0.0, windows);
  runScenario("IMU 100 ms ahead of the camera (must be refused)", Scenario::kImuFrameAhead, 1.0,
              windows);
  runExtrinsic(windows);
  return 0;
}
