// Test helper: a simulated sliding window for the feature manager and initialization tests.
//
// A smooth analytic trajectory (sinusoidal translation + constant drift, sinusoidal rotation
// about all three axes around a nominal EuRoC-like attitude: IMU x up, camera looking along the
// world x axis), the real EuRoC cam0 extrinsic (read from config/euroc/euroc_config.yaml),
// landmarks sampled in the frustum of every frame, normalized observations (optionally with
// pixel noise at the virtual focal length 460), and 200 Hz IMU samples (exact specific force and
// body rate, optionally with constant biases and white noise) preintegrated per frame interval.
// Header-only: every test binary is built from its single source file.
#pragma once

#include "vins_estimator/feature_manager.h"
#include "vins_estimator/imu_preintegration.h"
#include "vins_estimator/so3.h"
#include "vins_estimator/window_size.h"

#include <camera_model/config_file.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace vins_estimator {
namespace testing {

struct SimulationOptions {
  int num_frames = kWindowFrames;
  double frame_interval = 0.1;  // s
  int imu_samples_per_frame = 20;  // 200 Hz at 10 Hz frames

  // Motion. Translation amplitudes (m) per world axis, frequencies (Hz), constant drift (m/s).
  Eigen::Vector3d translation_amplitude = Eigen::Vector3d(0.15, 0.3, 0.25);
  Eigen::Vector3d translation_frequency = Eigen::Vector3d(0.7, 0.5, 0.9);
  Eigen::Vector3d drift_velocity = Eigen::Vector3d(0.1, 0.3, 0.1);
  double rotation_amplitude_deg = 10.0;  // per axis of the rotation vector
  Eigen::Vector3d rotation_frequency = Eigen::Vector3d(0.6, 0.4, 0.5);

  // Scene.
  int landmarks_per_frame = 40;
  double min_depth = 3.0, max_depth = 8.0;

  // Noise (per sample / per observation).
  double pixel_noise = 0.0;  // px at focal length 460
  double acc_noise = 0.0;    // m/s^2
  double gyr_noise = 0.0;    // rad/s
  Eigen::Vector3d acc_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyr_bias = Eigen::Vector3d::Zero();
  double g_norm = 9.81;
  unsigned seed = 1;

  // A window with no motion at all (for refusal tests).
  static SimulationOptions stationary();
};

struct SimulatedFrame {
  double time = 0.0;
  Eigen::Matrix3d R_wb = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_wb = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_wb = Eigen::Vector3d::Zero();
  std::vector<FeaturePoint> features;  // sorted by id

  const FeaturePoint* find(int feature_id) const {
    const auto it = std::lower_bound(
        features.begin(), features.end(), feature_id,
        [](const FeaturePoint& p, int id) { return p.id < id; });
    return it != features.end() && it->id == feature_id ? &*it : nullptr;
  }
};

struct SimulatedWindow {
  SimulationOptions options;
  Eigen::Matrix3d R_bc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_bc = Eigen::Vector3d::Zero();
  std::vector<SimulatedFrame> frames;
  // preintegrations[k] integrates frame k-1 -> k (linearized at zero biases); [0] is empty.
  std::vector<std::unique_ptr<ImuPreintegration>> preintegrations;
  std::map<int, Eigen::Vector3d> landmarks;  // feature id -> world position

  CameraPose camera(int k) const {
    return CameraPose::fromBody(frames[k].R_wb, frames[k].p_wb, R_bc, t_bc);
  }
  std::vector<CameraPose> cameras() const;
  // True depth of a landmark in camera k (z of its camera coordinates).
  double trueDepth(int feature_id, int k) const;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> correspondences(int a, int b) const;
  // Gravity in the world of the simulation (paper sign: up).
  Eigen::Vector3d gravity() const { return Eigen::Vector3d(0.0, 0.0, options.g_norm); }
};

namespace detail {

constexpr double kFocal = 460.0;
constexpr double kHalfWidth = 376.0 / kFocal;   // 752 x 480 image at the virtual focal length
constexpr double kHalfHeight = 240.0 / kFocal;

// IMU x up, IMU y towards -y of the world, IMU z (~ the camera axis) along world x.
inline Eigen::Matrix3d nominalAttitude() {
  Eigen::Matrix3d R;
  R << 0.0, 0.0, 1.0,  //
      0.0, -1.0, 0.0,  //
      1.0, 0.0, 0.0;
  return R;
}

struct TrajectoryState {
  Eigen::Matrix3d R_wb;
  Eigen::Vector3d p, v, a;  // world
  Eigen::Vector3d omega_b;  // body rate
};

inline TrajectoryState trajectoryAt(const SimulationOptions& o, double t) {
  TrajectoryState s;
  const Eigen::Vector3d phase_p(0.0, 1.0, 2.0);
  for (int i = 0; i < 3; ++i) {
    const double w = 2.0 * M_PI * o.translation_frequency(i);
    const double A = o.translation_amplitude(i);
    s.p(i) = A * std::sin(w * t + phase_p(i)) + o.drift_velocity(i) * t;
    s.v(i) = A * w * std::cos(w * t + phase_p(i)) + o.drift_velocity(i);
    s.a(i) = -A * w * w * std::sin(w * t + phase_p(i));
  }
  // R = R_nominal Exp(theta(t)), whose body rate is Jr(theta) theta'.
  const Eigen::Vector3d phase_r(0.5, 1.5, 2.5);
  const double A_r = o.rotation_amplitude_deg * M_PI / 180.0;
  Eigen::Vector3d theta, theta_dot;
  for (int i = 0; i < 3; ++i) {
    const double w = 2.0 * M_PI * o.rotation_frequency(i);
    theta(i) = A_r * std::sin(w * t + phase_r(i));
    theta_dot(i) = A_r * w * std::cos(w * t + phase_r(i));
  }
  s.R_wb = nominalAttitude() * expQuaternion(theta).toRotationMatrix();
  s.omega_b = rightJacobianSO3(theta) * theta_dot;
  return s;
}

}  // namespace detail

inline SimulationOptions SimulationOptions::stationary() {
  SimulationOptions o;
  o.translation_amplitude.setZero();
  o.drift_velocity.setZero();
  o.rotation_amplitude_deg = 0.0;
  return o;
}

// The real EuRoC cam0 -> body extrinsic from config/euroc/euroc_config.yaml (found through
// VINS_REPO_DIR in tests, relative to this header elsewhere, e.g. in benchmarks).
inline void eurocExtrinsic(Eigen::Matrix3d* R_bc, Eigen::Vector3d* t_bc) {
#ifdef VINS_REPO_DIR
  const std::string repo = VINS_REPO_DIR;
#else
  const std::string header = __FILE__;
  const std::string repo = header.substr(0, header.find_last_of('/')) + "/../..";
#endif
  const camera_model::ConfigFile cfg(repo + "/config/euroc/euroc_config.yaml");
  *R_bc = Eigen::Quaterniond(Eigen::Matrix3d(cfg.getMatrix("extrinsicRotation", 3, 3)))
              .normalized()
              .toRotationMatrix();
  *t_bc = cfg.getMatrix("extrinsicTranslation", 3, 1);
}

// Rotation angle between two rotations, degrees.
inline double rotationErrorDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / M_PI;
}

inline std::vector<CameraPose> SimulatedWindow::cameras() const {
  std::vector<CameraPose> out;
  for (size_t k = 0; k < frames.size(); ++k) out.push_back(camera(static_cast<int>(k)));
  return out;
}

inline double SimulatedWindow::trueDepth(int feature_id, int k) const {
  const CameraPose c = camera(k);
  return (c.R_wc.transpose() * (landmarks.at(feature_id) - c.p_wc)).z();
}

inline std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> SimulatedWindow::correspondences(
    int a, int b) const {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pairs;
  for (const FeaturePoint& m : frames[a].features) {
    const FeaturePoint* other = frames[b].find(m.id);
    if (other) pairs.emplace_back(m.normalized, other->normalized);
  }
  return pairs;
}

// The simulated window (deterministic for a given options.seed).
inline SimulatedWindow simulateWindow(const SimulationOptions& o) {
  SimulatedWindow window;
  window.options = o;
  eurocExtrinsic(&window.R_bc, &window.t_bc);
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  for (int k = 0; k < o.num_frames; ++k) {
    SimulatedFrame frame;
    frame.time = k * o.frame_interval;
    const detail::TrajectoryState s = detail::trajectoryAt(o, frame.time);
    frame.R_wb = s.R_wb;
    frame.p_wb = s.p;
    frame.v_wb = s.v;
    window.frames.push_back(frame);
  }

  // Landmarks in every frame's frustum, so the whole sequence stays well covered.
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < o.num_frames; ++k) {
    const CameraPose c = window.camera(k);
    for (int i = 0; i < o.landmarks_per_frame; ++i) {
      const double x = (2.0 * uniform(rng) - 1.0) * 0.85 * detail::kHalfWidth;
      const double y = (2.0 * uniform(rng) - 1.0) * 0.85 * detail::kHalfHeight;
      const double depth = o.min_depth + (o.max_depth - o.min_depth) * uniform(rng);
      points.push_back(c.R_wc * (depth * Eigen::Vector3d(x, y, 1.0)) + c.p_wc);
    }
  }

  // Tracks: one feature id per contiguous run of frames in which a landmark is visible.
  std::vector<int> current_id(points.size(), -1);
  int next_id = 0;
  const double sigma = o.pixel_noise / detail::kFocal;
  for (int k = 0; k < o.num_frames; ++k) {
    const CameraPose c = window.camera(k);
    for (size_t j = 0; j < points.size(); ++j) {
      const Eigen::Vector3d X_c = c.R_wc.transpose() * (points[j] - c.p_wc);
      const bool visible = X_c.z() > 0.3 && std::abs(X_c.x() / X_c.z()) < detail::kHalfWidth &&
                           std::abs(X_c.y() / X_c.z()) < detail::kHalfHeight;
      if (!visible) {
        current_id[j] = -1;
        continue;
      }
      const bool is_new = current_id[j] < 0;
      if (is_new) {
        current_id[j] = next_id++;
        window.landmarks[current_id[j]] = points[j];
      }
      FeaturePoint m;
      m.id = current_id[j];
      m.normalized = Eigen::Vector3d(X_c.x() / X_c.z() + sigma * normal(rng),
                                X_c.y() / X_c.z() + sigma * normal(rng), 1.0);
      m.pixel = Eigen::Vector2d(detail::kFocal * m.normalized.x() + 376.0,
                                detail::kFocal * m.normalized.y() + 240.0);
      if (!is_new) {
        const FeaturePoint& previous = *window.frames[k - 1].find(m.id);
        m.velocity = (m.normalized - previous.normalized).head<2>() / o.frame_interval;
      }
      window.frames[k].features.push_back(m);
    }
    std::vector<FeaturePoint>& features = window.frames[k].features;
    std::sort(features.begin(), features.end(),
              [](const FeaturePoint& a, const FeaturePoint& b) { return a.id < b.id; });
  }

  // IMU: exact specific force and rate at each sample, plus bias and white noise.
  const double dt = o.frame_interval / o.imu_samples_per_frame;
  const Eigen::Vector3d g_w = window.gravity();
  auto sampleAt = [&](double t, Eigen::Vector3d* acc, Eigen::Vector3d* gyr) {
    const detail::TrajectoryState s = detail::trajectoryAt(o, t);
    const Eigen::Vector3d n_a(normal(rng), normal(rng), normal(rng));
    const Eigen::Vector3d n_g(normal(rng), normal(rng), normal(rng));
    *acc = s.R_wb.transpose() * (s.a + g_w) + o.acc_bias + o.acc_noise * n_a;
    *gyr = s.omega_b + o.gyr_bias + o.gyr_noise * n_g;
  };
  ImuNoise noise;  // covariance magnitudes only matter to the optimizer, not to these tests
  window.preintegrations.resize(o.num_frames);
  Eigen::Vector3d acc, gyr;
  sampleAt(0.0, &acc, &gyr);
  for (int k = 1; k < o.num_frames; ++k) {
    auto pre = std::make_unique<ImuPreintegration>(acc, gyr, Eigen::Vector3d::Zero(),
                                                   Eigen::Vector3d::Zero(), noise, g_w);
    for (int i = 1; i <= o.imu_samples_per_frame; ++i) {
      const int sample = (k - 1) * o.imu_samples_per_frame + i;
      sampleAt(sample * dt, &acc, &gyr);
      pre->push(dt, acc, gyr);
    }
    window.preintegrations[k] = std::move(pre);
  }
  return window;
}

}  // namespace testing
}  // namespace vins_estimator
