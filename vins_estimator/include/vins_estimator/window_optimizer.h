// The nonlinear optimization of the sliding window (paper VI): IMU factors between consecutive
// frames, visual factors of every optimizable feature, the marginalization prior, solved with
// a Schur-complement dogleg (or Ceres' DENSE_SCHUR), inverse depths eliminated
// first; and the marginalization (VI-D, Fig. 7) that turns the terms of a frame leaving the
// window into the prior for the next solve.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vins_estimator/estimator_params.h"
#include "vins_estimator/factor/pose_manifold.h"
#include "vins_estimator/factor/projection_options.h"
#include "vins_estimator/feature_manager.h"
#include "vins_estimator/marginalization.h"
#include "vins_estimator/relocalization.h"
#include "vins_estimator/sliding_window.h"
#include "vins_estimator/solve_outcome.h"
#include "vins_estimator/state_layout.h"

namespace ceres {
class CostFunction;
class LossFunction;
}  // namespace ceres

namespace vins_estimator {

struct WindowOptimizerOptions {
  WindowSolver solver = WindowSolver::kSchurDogleg;
  int max_iterations = 8;
  double max_solver_time = 0.04;  // s; <= 0: no time limit (deterministic offline runs)
  // Schur dogleg only: converged once the Gauss-Newton step predicts a cost (chi^2 / 2) decrease
  // below this, i.e. the window is within 0.1 standard deviation of its optimum (0 = off).
  double min_model_decrease = 0.005;
  int num_threads = 1;
  bool compute_covariance = true;  // SolveSummary::newest_covariance
  ProjectionOptions projection;
  double visual_huber = 1.0;      // Huber threshold on the whitened visual residual
  bool estimate_extrinsic = false;
  bool estimate_td = false;
  bool rolling_shutter = false;
  double rolling_shutter_tr = 0.0;  // s
  int image_height = 480;
  // Preintegration intervals longer than this (s) carry too little information to be trusted.
  double max_imu_interval = 10.0;
  // Until the first marginalization (no prior yet) the accelerometer bias is tied to the tilt
  // only by the rotation within one short window: the solves then hold it near its current value
  // (the initialization's) with this standard deviation (m/s^2; 0 = no such prior). The
  // marginalization carries the prior's information on.
  double accel_bias_prior_sigma = 0.1;
  // Frames at rest (SlidingWindow::atRest): velocity sigma, and the pose change between two
  // consecutive rest frames dt apart (the newest rest frame replaces the one before it, so dt
  // grows with the rest): position sigma floor + rate * dt, rotation sigma floor + rate * dt
  // (1e-3 rad is ~0.5 px at a 460 px focal length). A platform "at rest" creeps: the images
  // allow ~1 px per rest span, and the simulated EuRoC rests move ~0.5 mm and ~0.5 mrad per s.
  double standstill_velocity_sigma = 0.01;               // m/s
  double standstill_position_sigma_floor = 2e-3;         // m
  double standstill_position_sigma_rate = 1e-3;          // m/s
  double standstill_rotation_sigma_floor = 1e-3;         // rad
  double standstill_rotation_sigma_rate = 1e-3;          // rad/s
};

// Relocalization measurements for one solve: window frame `frame` is a keyframe that the pose
// graph matched to an old keyframe (relocalization.h).
struct RelocalizationTarget {
  int frame = -1;
  std::vector<RelocalizationMatch> matches;
};

// Where the solve placed the old keyframe, in the window's world frame (after the gauge fix).
struct RelocalizationSolve {
  int matches_used = 0;
  Eigen::Vector3d old_p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond old_q = Eigen::Quaterniond::Identity();
};

struct SolveSummary : SolveOutcome {
  double solve_ms = 0.0;  // building and solving the window, covariance included
  int visual_residuals = 0;
  std::optional<RelocalizationSolve> relocalization;  // set when the target's matches were used
  // Marginal covariance of the newest frame's state at the solution, in the IMU error-state
  // order [dp, dtheta, dv, dba, dbg] (dtheta right-multiplied, in the body frame; the rest in the
  // world frame), everything else in the window marginalized out. Unset when it could not be
  // computed. Taken before the gauge fix, which turns the window by a tiny yaw at most.
  // Position and yaw are unobservable (no residual fixes them): the oldest frame's are anchored
  // with the variance they gathered since the initialization (WindowOptimizer::GaugeAnchor), so
  // that theirs grow along the run like a random walk instead of being undefined.
  std::optional<Eigen::Matrix<double, kImuStateSize, kImuStateSize>> newest_covariance;
};

// The scale an initialization observed beyond its window (SfmTrail): the distance from frame 0
// to frame `frame` (1 .. kWindowSize - 2: a keyframe that only leaves the window as the oldest),
// with the standard deviation of the information the window's own factors do not repeat.
struct DistancePrior {
  int frame = 0;
  double distance = 0.0;        // m
  double relative_sigma = 0.0;  // of the distance
};

class WindowProblem;  // window_problem.h (private to the library)

class WindowOptimizer {
 public:
  explicit WindowOptimizer(const WindowOptimizerOptions& options);
  ~WindowOptimizer();

  // Optimizes frames 0 .. window.newest() together with the feature inverse depths, the
  // extrinsic (R_bc, t_bc) and the time offset td (each fixed unless the options estimate it).
  // Reads the states from and writes them back to `window` and `features`. With a
  // `relocalization` target, the old keyframe's pose joins the solve as a free block observed by
  // the matched features (at least kMinRelocalizationMatches of the window's optimizable ones).
  SolveSummary optimize(SlidingWindow& window, FeatureManager& features, Eigen::Matrix3d& R_bc,
                        Eigen::Vector3d& t_bc, double& td,
                        const RelocalizationTarget* relocalization = nullptr);
  // Fewer matched features cannot pin the old keyframe's 6-DOF pose reliably.
  static constexpr int kMinRelocalizationMatches = 10;

  // Marginalization of a full window, at the values of the last optimize(), to be called right
  // before the matching SlidingWindow/FeatureManager removal.
  // Oldest frame: its IMU factor, the visual factors of the features it first observes and the
  // prior terms on it become the new prior.
  void marginalizeOldest(SlidingWindow& window, const FeatureManager& features);
  // Second newest frame (a non-keyframe): only its part of the prior is marginalized; its
  // visual measurements are simply dropped, as the paper does.
  void marginalizeSecondNewest(SlidingWindow& window);

  // Forgets the prior (estimator reset).
  void clearPrior();
  // Holds the window's scale with `prior` in the solves until the first marginalization of the
  // oldest frame folds it into the marginalization prior. Call right after an initialization
  // (no marginalization prior yet); throws std::invalid_argument on a bad frame or value, or
  // std::logic_error once a marginalization prior exists.
  void setDistancePrior(const DistancePrior& prior);
  // Starts or stops estimating td from the next solve on (a prior holds td only if it was
  // estimated when the prior was made).
  void setEstimateTimeOffset(bool estimate) { options_.estimate_td = estimate; }

 private:
  // The visual factor of feature observations i (first) and j, for the configured residual.
  // Between the rest frames j - 1 and j.
  std::shared_ptr<ceres::CostFunction> zeroMotionFactor(const SlidingWindow& window, int j) const;
  std::shared_ptr<ceres::CostFunction> makeVisualFactor(const FeatureObservation& obs_i,
                                                        const FeatureObservation& obs_j) const;
  void writeExtrinsicAndTd(const Eigen::Matrix3d& R_bc, const Eigen::Vector3d& t_bc, double td);
  bool usesTimeOffsetFactor() const { return options_.estimate_td || options_.rolling_shutter; }

  WindowOptimizerOptions options_;
  PoseManifold pose_manifold_;
  std::shared_ptr<ceres::LossFunction> visual_loss_shared_;

  // Parameter blocks owned here (stable addresses, seen by the prior across solves).
  double extrinsic_block_[7] = {0, 0, 0, 0, 0, 0, 1};
  double td_block_[1] = {0};
  double relocalization_pose_block_[7] = {0, 0, 0, 0, 0, 0, 1};  // the old keyframe (relocalization)
  std::vector<double> inverse_depths_;

  // Pointers into the window's blocks, refreshed by optimize().
  std::vector<double*> pose_blocks_, speed_bias_blocks_;

  std::unique_ptr<MarginalizationInfo> prior_;
  std::vector<double*> prior_blocks_;
  // The uncertainty of the oldest frame's position and yaw, for the covariance only: set at the
  // initialization (clearPrior), then taken over from the second oldest frame's each time the
  // oldest is marginalized.
  struct GaugeAnchor {
    static constexpr double kInitialVariance = 1e-6;  // m^2, rad^2: the world is defined there
    Eigen::Matrix3d position_covariance = kInitialVariance * Eigen::Matrix3d::Identity();
    double yaw_variance = kInitialVariance;
  };
  GaugeAnchor anchor_;
  std::optional<GaugeAnchor> next_anchor_;  // frame 1's, from the last solve
  std::optional<Eigen::Matrix<double, kImuStateSize, kImuStateSize>> newestCovariance(
      WindowProblem& problem, int newest);
  // The accelerometer bias prior of the solves before the first marginalization (see
  // WindowOptimizerOptions::accel_bias_prior_sigma), on frame 0's bias as the first solve found it.
  std::shared_ptr<ceres::CostFunction> accel_bias_prior_;
  // setDistancePrior's factor, on frame 0 and frame distance_prior_frame_, until folded.
  std::shared_ptr<ceres::CostFunction> distance_prior_;
  int distance_prior_frame_ = 0;
};

}  // namespace vins_estimator
