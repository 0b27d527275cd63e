// End-to-end test of the ROS-free estimator on a simulated sequence: a smooth trajectory with
// rotation and acceleration excitation in front of a wall of landmarks, noisy 200 Hz IMU with
// biases and noisy feature observations at 10 Hz, fed through the MeasurementBuffer exactly as
// the node does. Checks initialization time, accuracy (ATE after a rigid alignment), that no
// failure reset happens, that a reset in the middle recovers, and relocalization (paper VII).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "simulated_window.h"
#include "vins_estimator/estimator.h"
#include "vins_estimator/initial/gravity_aligned_world.h"
#include "vins_estimator/measurement_buffer.h"
#include "vins_estimator/window_optimizer.h"

namespace vins_estimator {
namespace {

using testing::SimulationOptions;

struct Sequence {
  std::vector<ImuSample> imu;
  std::vector<FeatureFrame> frames;
  std::vector<Eigen::Vector3d> true_positions;  // body, at frame times
  std::vector<Eigen::Matrix3d> true_rotations;  // R_wb, at frame times
  std::vector<Eigen::Vector3d> landmarks;       // world; feature id = index
};

using Trajectory = std::function<testing::detail::TrajectoryState(double)>;

// Where the landmarks are (world): x in front of the camera, y along the path, z up.
struct SceneBox {
  Eigen::Vector3d min, max;
  int landmarks = 300;
};
// 5-9 m in front (world +x), spread along the path: ~150 in view, like the tracker.
const SceneBox kNearScene{Eigen::Vector3d(5.0, -5.0, -4.0), Eigen::Vector3d(9.0, 12.0, 4.0)};

// The ADIS16448 datasheet's bias random walk, as config/euroc/euroc_config.yaml gives it.
struct DatasheetWalk {
  double acc_w, gyr_w;
};
constexpr DatasheetWalk kDatasheetWalk{0.042, 2.7e-4};

// `camera_delay`: image stamps lag the IMU clock by this much (s), i.e. the true td = -delay.
// `bias_wander`: the biases take random-walk steps of this many times the walk of
// kDatasheetWalk; 0 keeps them constant.
Sequence simulateSequence(double duration, unsigned seed, const Trajectory& trajectory,
                          const SceneBox& scene, double camera_delay = 0.0,
                          double bias_wander = 0.0) {
  Eigen::Matrix3d R_bc;
  Eigen::Vector3d t_bc;
  testing::eurocExtrinsic(&R_bc, &t_bc);
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);

  std::vector<Eigen::Vector3d> landmarks;
  std::uniform_real_distribution<double> depth(scene.min.x(), scene.max.x()),
      lateral(scene.min.y(), scene.max.y()), height(scene.min.z(), scene.max.z());
  for (int i = 0; i < scene.landmarks; ++i) {
    landmarks.emplace_back(depth(rng), lateral(rng), height(rng));
  }

  Sequence seq;
  const double imu_rate = 200.0, frame_rate = 10.0, g = 9.81;
  Eigen::Vector3d acc_bias(0.05, -0.04, 0.03), gyr_bias(0.01, -0.008, 0.005);
  const double acc_sigma = 2.0e-3 * std::sqrt(imu_rate), gyr_sigma = 1.7e-4 * std::sqrt(imu_rate);
  const double acc_step = bias_wander * kDatasheetWalk.acc_w / imu_rate;
  const double gyr_step = bias_wander * kDatasheetWalk.gyr_w / imu_rate;
  for (int k = 0; k <= static_cast<int>(duration * imu_rate); ++k) {
    const double t = k / imu_rate;
    for (int i = 0; i < 3 && bias_wander > 0.0; ++i) {
      acc_bias(i) += acc_step * unit(rng);
      gyr_bias(i) += gyr_step * unit(rng);
    }
    const auto s = trajectory(t);
    ImuSample sample;
    sample.t = 100.0 + t;
    sample.acc = s.R_wb.transpose() * (s.a + Eigen::Vector3d(0, 0, g)) + acc_bias;
    sample.gyr = s.omega_b + gyr_bias;
    for (int i = 0; i < 3; ++i) {
      sample.acc(i) += acc_sigma * unit(rng);
      sample.gyr(i) += gyr_sigma * unit(rng);
    }
    seq.imu.push_back(sample);
  }
  const double pixel_sigma = 0.5, focal = 460.0;
  std::vector<Eigen::Vector2d> previous(landmarks.size(), Eigen::Vector2d::Constant(NAN));
  for (int f = 0; f <= static_cast<int>(duration * frame_rate) - 1; ++f) {
    const double t = f / frame_rate + 0.0025;  // between IMU samples, as a real camera
    const auto s = trajectory(t);
    const Eigen::Matrix3d R_wc = s.R_wb * R_bc;
    const Eigen::Vector3d p_wc = s.p + s.R_wb * t_bc;
    FeatureFrame frame;
    frame.timestamp = 100.0 + t + camera_delay;
    for (size_t id = 0; id < landmarks.size(); ++id) {
      const Eigen::Vector3d c = R_wc.transpose() * (landmarks[id] - p_wc);
      Eigen::Vector2d xy(c.x() / c.z(), c.y() / c.z());
      if (c.z() < 0.5 || std::abs(xy.x()) > 376.0 / focal || std::abs(xy.y()) > 240.0 / focal) {
        previous[id].setConstant(NAN);
        continue;
      }
      xy += Eigen::Vector2d(unit(rng), unit(rng)) * pixel_sigma / focal;
      FeaturePoint p;
      p.id = static_cast<int>(id);
      p.normalized = Eigen::Vector3d(xy.x(), xy.y(), 1.0);
      p.pixel = Eigen::Vector2d(focal * xy.x() + 376.0, focal * xy.y() + 240.0);
      p.velocity = previous[id].allFinite() ? Eigen::Vector2d((xy - previous[id]) * frame_rate)
                                            : Eigen::Vector2d::Zero();
      previous[id] = xy;
      frame.points.push_back(p);
    }
    seq.frames.push_back(frame);
    seq.true_positions.push_back(s.p);
    seq.true_rotations.push_back(s.R_wb);
  }
  seq.landmarks = landmarks;
  return seq;
}

// The initialization tests' trajectory, run for longer, in front of the near scene.
Sequence simulateSequence(double duration, unsigned seed, double camera_delay = 0.0,
                          double rotation_amplitude_deg = 10.0) {
  SimulationOptions motion;
  motion.drift_velocity = Eigen::Vector3d(0.0, 0.25, 0.05);
  motion.rotation_amplitude_deg = rotation_amplitude_deg;
  return simulateSequence(
      duration, seed, [motion](double t) { return testing::detail::trajectoryAt(motion, t); },
      kNearScene, camera_delay);
}

// At rest until `rest`, then speeding up smoothly to a constant velocity within `ramp` seconds
// (along the path), turning slowly about the vertical.
testing::detail::TrajectoryState restThenCruise(double rest, double ramp, double t) {
  const double u = std::max(0.0, t - rest), V = 0.5;  // m/s
  const double s = std::min(u / ramp, 1.0);
  testing::detail::TrajectoryState state;
  const double along = u < ramp ? V * ramp * (s * s * s - 0.5 * s * s * s * s)
                                : V * ramp * 0.5 + V * (u - ramp);
  const double speed = V * (3.0 * s * s - 2.0 * s * s * s);
  const double accel = u < ramp ? V / ramp * (6.0 * s - 6.0 * s * s) : 0.0;
  state.p = Eigen::Vector3d(0.0, along, 0.0);
  state.v = Eigen::Vector3d(0.0, speed, 0.0);
  state.a = Eigen::Vector3d(0.0, accel, 0.0);
  const double w = 2.0 * M_PI * 0.3, yaw_amplitude = 0.05;
  const double yaw = yaw_amplitude * (1.0 - std::cos(w * u));
  const double yaw_rate = yaw_amplitude * w * std::sin(w * u);
  state.R_wb = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
               testing::detail::nominalAttitude();
  state.omega_b = state.R_wb.transpose() * Eigen::Vector3d(0.0, 0.0, yaw_rate);
  return state;
}

EstimatorParams simulationParams() {
  EstimatorParams p;
  testing::eurocExtrinsic(&p.R_bc, &p.t_bc);
  p.image_width = 752;
  p.image_height = 480;
  p.g_norm = 9.81;
  p.max_num_iterations = 8;
  p.use_solver_time_limit = false;  // deterministic
  return p;
}

double rigidAlignedRmse(const std::vector<Eigen::Vector3d>& estimate,
                        const std::vector<Eigen::Vector3d>& truth) {
  Eigen::Matrix3Xd est(3, estimate.size()), gt(3, truth.size());
  for (size_t i = 0; i < estimate.size(); ++i) {
    est.col(i) = estimate[i];
    gt.col(i) = truth[i];
  }
  const Eigen::Matrix4d T = Eigen::umeyama(est, gt, /*with_scaling=*/false);
  const Eigen::Matrix3Xd aligned = (T.topLeftCorner<3, 3>() * est).colwise() + T.topRightCorner<3, 1>();
  return std::sqrt((aligned - gt).colwise().squaredNorm().mean());
}

struct RunResult {
  Eigen::Matrix3d R_bc = Eigen::Matrix3d::Identity();
  double td = 0.0;
  int initialized_frame = -1;
  std::string initialization_message;
  std::vector<std::string> refusals;  // messages of the frames still initializing
  std::vector<std::string> tracking_notes;  // messages of tracked frames (e.g. the bias walk)
  int failure_resets = 0;
  std::vector<Eigen::Vector3d> estimate, truth;
  std::vector<size_t> frames;  // the frame index of each estimate
  double median_solve_ms = 0.0;
};

// `after_process`, if set, sees the estimator after each processed frame (index f).
RunResult run(const Sequence& seq, const EstimatorParams& params, int reset_at_frame = -1,
              const std::function<void(size_t, Estimator&)>& after_process = {}) {
  Estimator estimator(params);
  MeasurementBuffer buffer;
  RunResult result;
  std::vector<double> solve_ms;
  size_t imu_index = 0, popped = 0;
  for (size_t input = 0; input < seq.frames.size(); ++input) {
    // Deliver IMU up to a little past the frame, as it would arrive in real time.
    while (imu_index < seq.imu.size() &&
           seq.imu[imu_index].t <= seq.frames[input].timestamp + 0.01) {
      buffer.addImu(seq.imu[imu_index++]);
    }
    buffer.addFrame(seq.frames[input]);
    if (static_cast<int>(input) == reset_at_frame) {
      estimator.reset();
    }
    while (auto m = buffer.pop(estimator.timeOffset())) {
      // The buffer hands a frame out once the IMU past it has been checked for spikes, so the
      // popped frame may be an earlier one than f.
      while (seq.frames[popped].timestamp != m->frame.timestamp) ++popped;
      const size_t f = popped;
      const FrameReport report = estimator.process(*m);
      if (report.outcome == FrameOutcome::kFailureReset) ++result.failure_resets;
      if (report.outcome == FrameOutcome::kInitializing && !report.message.empty()) {
        result.refusals.push_back(report.message);
      }
      if (report.outcome == FrameOutcome::kInitialized && result.initialized_frame < 0) {
        result.initialized_frame = static_cast<int>(f);
        result.initialization_message = report.message;
        std::printf("  initialized at frame %zu: %s\n", f, report.message.c_str());
      }
      if (report.outcome == FrameOutcome::kTracking) {
        if (!report.message.empty()) result.tracking_notes.push_back(report.message);
        solve_ms.push_back(report.solve_ms);
        result.estimate.push_back(estimator.latestState().p);
        result.truth.push_back(seq.true_positions[f]);
        result.frames.push_back(f);
      }
      if (after_process) after_process(f, estimator);
    }
  }
  result.R_bc = estimator.extrinsicRotation();
  result.td = estimator.timeOffset();
  if (!solve_ms.empty()) {
    std::nth_element(solve_ms.begin(), solve_ms.begin() + solve_ms.size() / 2, solve_ms.end());
    result.median_solve_ms = solve_ms[solve_ms.size() / 2];
  }
  return result;
}

TEST(EstimatorSimulated, InitializesAndTracksAccurately) {
  const Sequence seq = simulateSequence(30.0, 3);
  const RunResult r = run(seq, simulationParams());
  ASSERT_GE(r.initialized_frame, 0) << "never initialized";
  const double ate = rigidAlignedRmse(r.estimate, r.truth);
  std::printf("  figure: initialized after %.1f s (threshold 3 s)\n", r.initialized_frame / 10.0);
  std::printf("  figure: ATE RMSE over %zu frames = %.4f m (threshold 0.05)\n", r.estimate.size(),
              ate);
  std::printf("  figure: failure resets = %d (threshold 0)\n", r.failure_resets);
  std::printf("  figure: median window solve = %.1f ms\n", r.median_solve_ms);
  EXPECT_LE(r.initialized_frame, 30);
  EXPECT_LT(ate, 0.05);
  EXPECT_EQ(r.failure_resets, 0);
  EXPECT_GT(r.estimate.size(), seq.frames.size() * 3 / 4);
}

// Each initialization attempt reports the alignment that decided it (what --initialization-log
// writes for score_initialization.py): the accepted one's positions are the truth's, to the
// scale error it reports, and frames without an attempt report none.
TEST(EstimatorSimulated, ReportsTheDecidingAlignmentOfEachAttempt) {
  const Sequence seq = simulateSequence(10.0, 3);
  std::map<double, Eigen::Vector3d> truth_at;
  for (size_t f = 0; f < seq.frames.size(); ++f) {
    truth_at[seq.frames[f].timestamp] = seq.true_positions[f];
  }
  std::optional<AlignmentCandidate> accepted;
  int candidates_after = 0;
  bool was_initialized = false;
  run(seq, simulationParams(), -1, [&](size_t, Estimator& estimator) {
    const std::optional<AlignmentCandidate>& candidate = estimator.lastAlignmentCandidate();
    if (was_initialized && candidate) ++candidates_after;
    if (!was_initialized && estimator.initialized()) accepted = candidate;
    was_initialized = estimator.initialized();
  });
  ASSERT_TRUE(accepted) << "the accepted attempt reported no alignment";
  ASSERT_EQ(accepted->stamps.size(), accepted->positions.size());
  ASSERT_GE(accepted->positions.size(), 4u);
  Eigen::Matrix3Xd estimate(3, accepted->positions.size()), truth(3, accepted->positions.size());
  for (size_t k = 0; k < accepted->positions.size(); ++k) {
    ASSERT_EQ(truth_at.count(accepted->stamps[k]), 1u) << "stamp of no frame";
    estimate.col(k) = accepted->positions[k];
    truth.col(k) = truth_at.at(accepted->stamps[k]);
  }
  // Similarity truth ~ c R estimate + t: the estimate's relative scale error is 1 - c.
  const Eigen::Matrix4d T = Eigen::umeyama(estimate, truth, /*with_scaling=*/true);
  const double scale_error = 1.0 - std::cbrt(T.topLeftCorner<3, 3>().determinant());
  const Eigen::Matrix3Xd fitted = (T.topLeftCorner<3, 3>() * estimate).colwise() +
                                  T.topRightCorner<3, 1>();
  const double fit_rms = std::sqrt((fitted - truth).colwise().squaredNorm().mean());
  std::printf("  figure: accepted alignment's scale error = %+.2f %% at a reported std of %.2f %% "
              "(threshold |error| < 3 std), shape RMS %.4f m (threshold 0.02)\n",
              100.0 * scale_error, 100.0 * accepted->scale_relative_std, fit_rms);
  EXPECT_GT(accepted->scale, 0.0);
  EXPECT_GT(accepted->scale_relative_std, 0.0);
  EXPECT_LE(accepted->scale_relative_std, 0.05);
  EXPECT_LT(std::abs(scale_error), 3.0 * accepted->scale_relative_std);
  EXPECT_LT(fit_rms, 0.02);
  EXPECT_EQ(candidates_after, 0) << "frames after the initialization reported an alignment";
}

// window_solver "ceres" (Ceres DENSE_SCHUR + DOGLEG) and the default specialized solver run the
// same algorithm on the same factors: equally accurate, nearly the same trajectory.
// bias_instability_adaptation: biases that wander 3x faster than the configured (datasheet) walk
// get a walk scaled up to that after 40 s of tracking; constant biases keep the configured walk.
TEST(EstimatorSimulated, ScalesTheBiasWalkToHowFastTheBiasesWander) {
  EstimatorParams params = simulationParams();
  params.acc_w = kDatasheetWalk.acc_w;
  params.gyr_w = kDatasheetWalk.gyr_w;
  SimulationOptions motion;
  motion.drift_velocity = Eigen::Vector3d(0.0, 0.25, 0.05);
  const Trajectory trajectory = [motion](double t) {
    return testing::detail::trajectoryAt(motion, t);
  };
  const auto lastAccelScale = [](const RunResult& r) {
    double scale = 1.0, gyro = 1.0;
    for (const std::string& note : r.tracking_notes) {
      std::sscanf(note.c_str(), "bias random walk set to %lfx acc_w, %lfx gyr_w", &scale, &gyro);
    }
    return scale;
  };
  // Slow drift along +y: 70 s stays within the near scene's 17 m.
  const RunResult steady = run(simulateSequence(70.0, 5, trajectory, kNearScene), params);
  const RunResult wandering =
      run(simulateSequence(70.0, 5, trajectory, kNearScene, 0.0, 3.0), params);
  ASSERT_GE(steady.initialized_frame, 0);
  ASSERT_GE(wandering.initialized_frame, 0);
  std::printf("  figure: accelerometer walk scaled %.2fx with constant biases (threshold < 1.5), "
              "%.2fx with biases wandering 3x (threshold 1.8 - 4)\n",
              lastAccelScale(steady), lastAccelScale(wandering));
  for (const std::string& note : wandering.tracking_notes) std::printf("    %s\n", note.c_str());
  EXPECT_LT(lastAccelScale(steady), 1.5);
  EXPECT_FALSE(wandering.tracking_notes.empty());
  EXPECT_GT(lastAccelScale(wandering), 1.8);
  EXPECT_LE(lastAccelScale(wandering), 4.0);
  EXPECT_EQ(steady.failure_resets, 0);
  EXPECT_EQ(wandering.failure_resets, 0);

  EstimatorParams off = params;
  off.bias_instability_adaptation = false;
  EXPECT_TRUE(run(simulateSequence(70.0, 5, trajectory, kNearScene, 0.0, 3.0), off)
                  .tracking_notes.empty());
}

TEST(EstimatorSimulated, CeresAndSchurDoglegSolversAgree) {
  const Sequence seq = simulateSequence(20.0, 3);
  EstimatorParams params = simulationParams();
  params.window_solver = WindowSolver::kSchurDogleg;
  const RunResult schur = run(seq, params);
  params.window_solver = WindowSolver::kCeresDogleg;
  const RunResult ceres = run(seq, params);
  ASSERT_GE(schur.initialized_frame, 0);
  ASSERT_EQ(schur.initialized_frame, ceres.initialized_frame);
  ASSERT_EQ(schur.estimate.size(), ceres.estimate.size());
  double max_difference = 0.0;
  for (size_t i = 0; i < schur.estimate.size(); ++i) {
    max_difference = std::max(max_difference, (schur.estimate[i] - ceres.estimate[i]).norm());
  }
  const double ate_schur = rigidAlignedRmse(schur.estimate, schur.truth);
  const double ate_ceres = rigidAlignedRmse(ceres.estimate, ceres.truth);
  std::printf("  figure: ATE schur_dogleg / ceres = %.4f / %.4f m (threshold 0.05)\n", ate_schur,
              ate_ceres);
  std::printf("  figure: max position difference between the solvers = %.4f m (threshold 0.01)\n",
              max_difference);
  std::printf("  figure: median window solve schur_dogleg / ceres = %.1f / %.1f ms\n",
              schur.median_solve_ms, ceres.median_solve_ms);
  EXPECT_LT(ate_schur, 0.05);
  EXPECT_LT(ate_ceres, 0.05);
  EXPECT_LT(max_difference, 0.01);
  EXPECT_EQ(schur.failure_resets, 0);
  EXPECT_EQ(ceres.failure_resets, 0);
}

// A reset (as after a failure) re-initializes, and the new trajectory continues the old one in
// the same world frame: no jump at the reset, and one rigid alignment fits the whole run.
TEST(EstimatorSimulated, ResetContinuesTheTrajectory) {
  const Sequence seq = simulateSequence(20.0, 5);
  const size_t reset_frame = 100;
  const RunResult r = run(seq, simulationParams(), static_cast<int>(reset_frame));
  ASSERT_GE(r.initialized_frame, 0);
  size_t last_before = r.frames.size(), first_after = r.frames.size();
  for (size_t i = 0; i < r.frames.size(); ++i) {
    if (r.frames[i] < reset_frame) last_before = i;
    if (r.frames[i] >= reset_frame && first_after == r.frames.size()) first_after = i;
  }
  ASSERT_LT(last_before, r.frames.size());
  ASSERT_LT(first_after, r.frames.size()) << "never re-initialized after the reset";
  const size_t untracked = r.frames[first_after] - reset_frame;
  // The estimator's world differs from the simulation's by a rigid motion: compare the steps
  // in the simulation's frame, aligned on the poses before the reset.
  Eigen::Matrix3Xd before_est(3, last_before + 1), before_truth(3, last_before + 1);
  for (size_t i = 0; i <= last_before; ++i) {
    before_est.col(i) = r.estimate[i];
    before_truth.col(i) = r.truth[i];
  }
  const Eigen::Matrix3d R_align =
      Eigen::umeyama(before_est, before_truth, /*with_scaling=*/false).topLeftCorner<3, 3>();
  const Eigen::Vector3d step = R_align * (r.estimate[first_after] - r.estimate[last_before]);
  const Eigen::Vector3d true_step = r.truth[first_after] - r.truth[last_before];
  const double excess = (step - true_step).norm();
  const double ate = rigidAlignedRmse(r.estimate, r.truth);
  std::printf("  figure: frames without output after the reset = %zu (threshold >= 5, <= 30)\n",
              untracked);
  std::printf("  figure: step across the reset beyond the true motion = %.4f m (threshold 0.1)\n",
              excess);
  std::printf("  figure: ATE RMSE, one alignment for the whole run = %.4f m (threshold 0.05)\n",
              ate);
  EXPECT_GE(untracked, 5u) << "the reset did not reset (no re-initialization)";
  EXPECT_LE(untracked, 30u);
  EXPECT_LT(excess, 0.1);
  EXPECT_LT(ate, 0.05);
}

// A start at rest where the visual initialization cannot get the scale: after 0.5 s of speeding
// up the platform cruises at a constant velocity, so the visual alignment sees too little
// acceleration; what it accepts is 14 % off in scale (0.14 m from the truth at its newest frame).
// The window started at rest (a static initialization run alongside, which knew the velocity
// was zero at rest) refuses it, is published from the motion's start, and once vision is 2.5 s
// late takes over, continuing the published trajectory.
TEST(EstimatorSimulated, WindowStartedAtRestTakesOverWhenVisionIsLate) {
  const double rest = 1.5;
  const Sequence seq = simulateSequence(
      7.0, 13, [rest](double t) { return restThenCruise(rest, 0.5, t); }, kNearScene);
  std::vector<Eigen::Vector3d> published, truth;
  int first_pose_frame = -1, last_pose_frame = -1, longest_pause = 0;
  const RunResult r = run(seq, simulationParams(), -1, [&](size_t f, Estimator& estimator) {
    if (!estimator.hasPose()) return;
    if (first_pose_frame < 0) first_pose_frame = static_cast<int>(f);
    if (last_pose_frame >= 0) {
      longest_pause = std::max(longest_pause, static_cast<int>(f) - last_pose_frame);
    }
    last_pose_frame = static_cast<int>(f);
    published.push_back(estimator.latestState().p);
    truth.push_back(seq.true_positions[f]);
  });
  ASSERT_GE(first_pose_frame, 0) << "no pose from the rest";
  ASSERT_GE(r.initialized_frame, 0) << "never initialized";
  const double takeover_after_rest = seq.frames[r.initialized_frame].timestamp - 100.0 - rest;
  // The estimator's world (origin and yaw at the rest) differs from the simulation's by a rigid
  // motion: the steps between published poses are compared in the simulation's frame.
  Eigen::Matrix3Xd est(3, published.size()), gt(3, truth.size());
  for (size_t i = 0; i < published.size(); ++i) {
    est.col(i) = published[i];
    gt.col(i) = truth[i];
  }
  const Eigen::Matrix3d R_align =
      Eigen::umeyama(est, gt, /*with_scaling=*/false).topLeftCorner<3, 3>();
  double largest_excess = 0.0;
  for (size_t i = 1; i < published.size(); ++i) {
    const Eigen::Vector3d step = R_align * (published[i] - published[i - 1]);
    largest_excess = std::max(largest_excess, (step - (truth[i] - truth[i - 1])).norm());
  }
  const double ate = rigidAlignedRmse(published, truth);
  std::printf("  figure: first pose after %.1f s (threshold 0.5)\n", first_pose_frame / 10.0);
  std::printf("  figure: window taken over %.2f s after the rest (threshold 2.5-2.8)\n",
              takeover_after_rest);
  std::printf("  figure: longest time between published poses = %.1f s (threshold 0.1)\n",
              longest_pause / 10.0);
  std::printf("  figure: largest step beyond the true motion = %.4f m (threshold 0.05)\n",
              largest_excess);
  std::printf("  figure: ATE RMSE of the %zu published poses = %.4f m (threshold 0.05)\n",
              published.size(), ate);
  int disagreements = 0;
  for (const std::string& message : r.refusals) {
    if (message.find("the window started at rest disagrees") != std::string::npos) {
      if (disagreements++ == 0) std::printf("  %s\n", message.c_str());
    }
  }
  std::printf("  figure: visual initializations refused beside the window started at rest = %d "
              "(threshold >= 1)\n", disagreements);
  EXPECT_GE(disagreements, 1);
  EXPECT_LE(first_pose_frame, 5);
  EXPECT_NE(r.initialization_message.find("window started at rest takes over"),
            std::string::npos)
      << r.initialization_message;
  EXPECT_GE(takeover_after_rest, 2.5 - 1e-6);
  EXPECT_LE(takeover_after_rest, 2.8);
  // Once moving, the window started at rest is published until it takes over: no pause.
  EXPECT_EQ(longest_pause, 1);
  EXPECT_LT(largest_excess, 0.05);
  EXPECT_LT(ate, 0.05);
  EXPECT_EQ(r.failure_resets, 0);
}

TEST(EstimatorSimulated, CalibratesExtrinsicRotation) {
  const Sequence seq = simulateSequence(20.0, 7, 0.0, /*rotation_amplitude_deg=*/20.0);
  EstimatorParams params = simulationParams();
  const Eigen::Matrix3d R_bc_true = params.R_bc;
  params.extrinsic_mode = ExtrinsicMode::kCalibrate;  // R_bc and t_bc unknown
  params.R_bc.setIdentity();
  params.t_bc.setZero();
  const RunResult r = run(seq, params);
  ASSERT_GE(r.initialized_frame, 0);
  const double error_deg = testing::rotationErrorDeg(r.R_bc, R_bc_true);
  std::printf("  figure: calibrated R_bc error = %.3f deg (threshold 1 deg)\n", error_deg);
  std::printf("  figure: initialized after %.1f s, failure resets = %d\n",
              r.initialized_frame / 10.0, r.failure_resets);
  EXPECT_LT(error_deg, 1.0);
  EXPECT_EQ(r.failure_resets, 0);
}

TEST(EstimatorSimulated, EstimatesCameraDelay) {
  const double delay = 0.010;  // image stamps 10 ms late: td = -10 ms
  const Sequence seq = simulateSequence(25.0, 9, delay);
  EstimatorParams params = simulationParams();
  params.estimate_td = true;
  params.td = 0.0;
  const RunResult r = run(seq, params);
  ASSERT_GE(r.initialized_frame, 0);
  const double error_ms = std::abs(r.td - (-delay)) * 1e3;
  std::printf("  figure: estimated td = %.2f ms, true -10 ms, error = %.2f ms (threshold 2 ms)\n",
              r.td * 1e3, error_ms);
  EXPECT_LT(error_ms, 2.0);
  EXPECT_EQ(r.failure_resets, 0);
}

Eigen::Isometry3d isometry(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = p;
  return T;
}

// The pose graph's side of a loop, simulated: the old keyframe is a camera 0.4 m and 6 deg away
// from a published keyframe, its pose given in a graph frame that differs from the truth by a
// yaw and a shift; its matches are the keyframe's features projected into it (0.5 px noise).
// The next solve must recover the loop's relative pose and the drift between the frames; a
// request for a keyframe that is no longer in the window is dropped.
TEST(EstimatorSimulated, RelocalizationRecoversLoopPoseAndDrift) {
  const Sequence seq = simulateSequence(12.0, 11);
  const EstimatorParams params = simulationParams();
  const Eigen::Isometry3d truth_to_graph =
      isometry(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
               Eigen::Vector3d(5.0, -3.0, 0.2));
  const Eigen::Isometry3d old_from_current =
      isometry(Eigen::AngleAxisd(6.0 * M_PI / 180.0, Eigen::Vector3d(0.2, 0.3, 1.0).normalized())
                   .toRotationMatrix(),
               Eigen::Vector3d(0.3, -0.2, 0.17));
  std::mt19937 rng(5);
  std::normal_distribution<double> pixel_noise(0.0, 0.5 / 460.0);

  int keyframes_after_init = 0;
  bool requested = false, stale_requested = false, stale_answered = false;
  Eigen::Isometry3d true_current, true_old;
  std::optional<RelocalizationResult> result;
  std::optional<Eigen::Quaterniond> q_current_estimate;  // the keyframe's, after the solve
  double drift_error = -1.0;
  auto hook = [&](size_t f, Estimator& estimator) {
    if (!estimator.initialized()) return;
    if (stale_requested && !stale_answered) {
      stale_answered = true;
      EXPECT_FALSE(estimator.relocalization()) << "a request for an unknown stamp was used";
      return;
    }
    if (requested && !result) {
      result = estimator.relocalization();
      ASSERT_TRUE(result) << "the next solve did not use the relocalization request";
      const Eigen::Vector3d graph_estimate =
          result->drift_q * estimator.latestState().p + result->drift_t;
      drift_error = (graph_estimate - truth_to_graph * seq.true_positions[f]).norm();
      for (const BodyState& state : estimator.windowStates()) {
        if (std::abs(state.timestamp - result->timestamp) < 1e-9) q_current_estimate = state.orientation();
      }
      RelocalizationRequest stale;
      stale.timestamp = 1.0;
      stale.matches = {RelocalizationMatch{}};
      estimator.setRelocalization(stale);
      stale_requested = true;
      return;
    }
    const std::optional<KeyframeOutput> keyframe = estimator.newKeyframe();
    if (requested || !keyframe || ++keyframes_after_init < 5) return;
    size_t k = 0;
    while (k < seq.frames.size() && std::abs(seq.frames[k].timestamp - keyframe->state.timestamp) > 1e-6) ++k;
    ASSERT_LT(k, seq.frames.size());
    true_current = isometry(seq.true_rotations[k], seq.true_positions[k]);
    true_old = true_current * old_from_current.inverse();
    Eigen::Matrix3d R_bc;
    Eigen::Vector3d t_bc;
    testing::eurocExtrinsic(&R_bc, &t_bc);
    const Eigen::Isometry3d old_camera = true_old * isometry(R_bc, t_bc);
    RelocalizationRequest request;
    request.timestamp = keyframe->state.timestamp;  // td = 0: image stamp = IMU-clock time
    request.keyframe_index = 42;
    const Eigen::Isometry3d old_in_graph = truth_to_graph * true_old;
    request.old_p = old_in_graph.translation();
    request.old_q = Eigen::Quaterniond(old_in_graph.linear());
    for (const KeyframePoint& point : keyframe->points) {
      const Eigen::Vector3d c = old_camera.inverse() * seq.landmarks[point.feature_id];
      if (c.z() < 0.5) continue;
      RelocalizationMatch m;
      m.feature_id = point.feature_id;
      m.old_normalized = c.head<2>() / c.z() + Eigen::Vector2d(pixel_noise(rng), pixel_noise(rng));
      request.matches.push_back(m);
    }
    estimator.setRelocalization(request);
    requested = true;
  };
  const RunResult r = run(seq, params, -1, hook);
  ASSERT_GE(r.initialized_frame, 0);
  ASSERT_TRUE(result);
  EXPECT_TRUE(stale_answered);
  const Eigen::Isometry3d true_relative = true_old.inverse() * true_current;
  const double t_error = (result->relative_t - true_relative.translation()).norm();
  const double q_error_deg =
      Eigen::AngleAxisd(result->relative_q.toRotationMatrix().transpose() * true_relative.linear())
          .angle() * 180.0 / M_PI;
  // Thresholds about 2x the measured 0.0115 m, 0.081 deg and 0.024 m (deterministic run).
  std::printf("  figure: relocalization with %d matches: relative pose error %.4f m, %.3f deg "
              "(thresholds 0.02 m, 0.16 deg); drift-corrected position error %.3f m "
              "(threshold 0.05)\n",
              result->matches_used, t_error, q_error_deg, drift_error);
  EXPECT_EQ(result->keyframe_index, 42);
  EXPECT_GE(result->matches_used, WindowOptimizer::kMinRelocalizationMatches);
  EXPECT_LT(t_error, 0.02);
  EXPECT_LT(q_error_deg, 0.16);
  // relative_yaw is not compared with the truth: with the IMU x axis up (as on the EuRoC MAV)
  // the z-y-x yaw sits at its singularity and differences of it are ill-conditioned; what the
  // pose graph needs is its consistency with relative_q in the estimator's frame.
  ASSERT_TRUE(q_current_estimate);
  const Eigen::Matrix3d R_old_estimate =
      (*q_current_estimate * result->relative_q.conjugate()).toRotationMatrix();
  EXPECT_NEAR(wrapAngle(yawOf(q_current_estimate->toRotationMatrix()) - yawOf(R_old_estimate) -
                        result->relative_yaw),
              0.0, 1e-9);
  EXPECT_LT(drift_error, 0.05);
  EXPECT_EQ(r.failure_resets, 0);
}

}  // namespace
}  // namespace vins_estimator
