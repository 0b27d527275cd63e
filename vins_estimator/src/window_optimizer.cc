#include "vins_estimator/window_optimizer.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <unordered_map>

#include "vins_estimator/factor/distance_prior_factor.h"
#include "vins_estimator/factor/imu_factor.h"
#include "vins_estimator/factor/marginalization_factor.h"
#include "vins_estimator/factor/projection_factor.h"
#include "vins_estimator/factor/projection_td_factor.h"
#include "vins_estimator/factor/standstill_factor.h"
#include "window_problem.h"

namespace vins_estimator {

namespace {

TimedObservation timedObservation(const FeatureObservation& obs, double rolling_shutter_tr,
                                  int image_height) {
  TimedObservation t;
  t.ray = obs.normalized;
  t.velocity = Eigen::Vector3d(obs.velocity.x(), obs.velocity.y(), 0.0);
  t.td = obs.td;
  // Rows are read out top to bottom; the frame's stamp is taken as the middle row's time.
  t.row_time = rolling_shutter_tr * (obs.pixel.y() - 0.5 * image_height) / image_height;
  t.lens_jacobian = obs.lens_jacobian;
  return t;
}

// (ba - mean) / sigma on a speed-bias block [v, ba, bg].
class AccelBiasPrior : public ceres::SizedCostFunction<3, kSpeedBiasSize> {
 public:
  AccelBiasPrior(const Eigen::Vector3d& mean, double sigma) : mean_(mean), sigma_(sigma) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> ba(parameters[0] + 3);
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = (ba - mean_) / sigma_;
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 3, kSpeedBiasSize, Eigen::RowMajor>> J(jacobians[0]);
      J.setZero();
      J.block<3, 3>(0, 3).diagonal().setConstant(1.0 / sigma_);
    }
    return true;
  }

 private:
  Eigen::Vector3d mean_;
  double sigma_;
};

}  // namespace

WindowOptimizer::WindowOptimizer(const WindowOptimizerOptions& options)
    : options_(options), visual_loss_shared_(std::make_shared<ceres::HuberLoss>(options.visual_huber)) {
  options_.projection.validate();
  if (options_.max_iterations < 1) {
    throw std::invalid_argument("WindowOptimizer: max_iterations must be >= 1");
  }
}

WindowOptimizer::~WindowOptimizer() = default;

void WindowOptimizer::clearPrior() {
  prior_.reset();
  prior_blocks_.clear();
  accel_bias_prior_.reset();
  distance_prior_.reset();
  anchor_ = GaugeAnchor();
  next_anchor_.reset();
}

void WindowOptimizer::setDistancePrior(const DistancePrior& prior) {
  if (prior_) {
    throw std::logic_error("WindowOptimizer::setDistancePrior: a marginalization prior exists");
  }
  if (prior.frame < 1 || prior.frame > kWindowSize - 2) {
    throw std::invalid_argument("WindowOptimizer::setDistancePrior: frame must be in [1, " +
                                std::to_string(kWindowSize - 2) + "], got " +
                                std::to_string(prior.frame));
  }
  if (!std::isfinite(prior.relative_sigma) || prior.relative_sigma <= 0.0) {
    throw std::invalid_argument(
        "WindowOptimizer::setDistancePrior: relative_sigma must be finite and > 0");
  }
  distance_prior_ = std::make_shared<DistancePriorFactor>(prior.distance,
                                                          prior.relative_sigma * prior.distance);
  distance_prior_frame_ = prior.frame;
}

namespace {
Eigen::Matrix3d poseRotation(const double* pose) {
  return Eigen::Quaterniond(pose[6], pose[3], pose[4], pose[5]).normalized().toRotationMatrix();
}
}  // namespace

std::optional<Eigen::Matrix<double, kImuStateSize, kImuStateSize>>
WindowOptimizer::newestCovariance(WindowProblem& problem, int newest) {
  next_anchor_.reset();
  // The gauge prior on frame 0: its position, and its yaw, i.e. the rotation about the world's
  // z axis, which in the body-frame tangent (R Exp(dtheta)) is the direction R^T z.
  const Eigen::Vector3d yaw_axis_0 = poseRotation(pose_blocks_[0]).transpose().col(2);
  TangentInformation gauge{pose_blocks_[0], Eigen::MatrixXd::Zero(kPoseTangentSize, kPoseTangentSize)};
  gauge.information.topLeftCorner<3, 3>() = anchor_.position_covariance.inverse();
  gauge.information.bottomRightCorner<3, 3>() =
      yaw_axis_0 * yaw_axis_0.transpose() / anchor_.yaw_variance;
  std::vector<const double*> blocks = {pose_blocks_[newest], speed_bias_blocks_[newest]};
  const bool with_next_oldest = newest >= 2;
  if (with_next_oldest) blocks.push_back(pose_blocks_[1]);
  Eigen::MatrixXd covariance;
  if (!problem.marginalCovariance(blocks, {gauge}, &covariance) ||
      covariance.rows() != kImuStateSize + (with_next_oldest ? kPoseTangentSize : 0)) {
    return std::nullopt;
  }
  if (with_next_oldest) {
    const Eigen::Vector3d yaw_axis_1 = poseRotation(pose_blocks_[1]).transpose().col(2);
    GaugeAnchor next;
    next.position_covariance = covariance.block<3, 3>(kImuStateSize, kImuStateSize);
    next.yaw_variance =
        yaw_axis_1.dot(covariance.block<3, 3>(kImuStateSize + 3, kImuStateSize + 3) * yaw_axis_1);
    if (next.yaw_variance > 0.0 && next.position_covariance.allFinite()) next_anchor_ = next;
  }
  return covariance.topLeftCorner<kImuStateSize, kImuStateSize>();
}

std::shared_ptr<ceres::CostFunction> WindowOptimizer::makeVisualFactor(
    const FeatureObservation& obs_i, const FeatureObservation& obs_j) const {
  if (usesTimeOffsetFactor()) {
    const double tr = options_.rolling_shutter ? options_.rolling_shutter_tr : 0.0;
    return std::make_shared<ProjectionTdFactor>(
        timedObservation(obs_i, tr, options_.image_height),
        timedObservation(obs_j, tr, options_.image_height), options_.projection);
  }
  return std::make_shared<ProjectionFactor>(
      obs_i.normalized, obs_j.normalized, options_.projection,
      obs_j.lens_jacobian ? &*obs_j.lens_jacobian : nullptr);
}

std::shared_ptr<ceres::CostFunction> WindowOptimizer::zeroMotionFactor(const SlidingWindow& window,
                                                                      int j) const {
  const double dt = std::abs(window.frame(j).timestamp - window.frame(j - 1).timestamp);
  return std::make_shared<ZeroMotionFactor>(
      options_.standstill_position_sigma_floor + options_.standstill_position_sigma_rate * dt,
      options_.standstill_rotation_sigma_floor + options_.standstill_rotation_sigma_rate * dt);
}

void WindowOptimizer::writeExtrinsicAndTd(const Eigen::Matrix3d& R_bc,
                                          const Eigen::Vector3d& t_bc, double td) {
  const Eigen::Quaterniond q(R_bc);
  extrinsic_block_[0] = t_bc.x();
  extrinsic_block_[1] = t_bc.y();
  extrinsic_block_[2] = t_bc.z();
  extrinsic_block_[3] = q.x();
  extrinsic_block_[4] = q.y();
  extrinsic_block_[5] = q.z();
  extrinsic_block_[6] = q.w();
  td_block_[0] = td;
}

SolveSummary WindowOptimizer::optimize(SlidingWindow& window, FeatureManager& features,
                                       Eigen::Matrix3d& R_bc, Eigen::Vector3d& t_bc, double& td,
                                       const RelocalizationTarget* relocalization) {
  const auto start = std::chrono::steady_clock::now();
  const int newest = window.newest();
  window.writeParameterBlocks();
  writeExtrinsicAndTd(R_bc, t_bc, td);
  pose_blocks_.assign(newest + 1, nullptr);
  speed_bias_blocks_.assign(newest + 1, nullptr);

  std::unique_ptr<WindowProblem> problem = makeWindowProblem(options_);
  std::vector<std::shared_ptr<ceres::CostFunction>> factors;  // alive for the solve

  for (int i = 0; i <= newest; ++i) {
    pose_blocks_[i] = window.poseBlock(i);
    speed_bias_blocks_[i] = window.speedBiasBlock(i);
    problem->addBlock(pose_blocks_[i], kPoseSize, &pose_manifold_);
    problem->addBlock(speed_bias_blocks_[i], kSpeedBiasSize, nullptr);
  }
  problem->addBlock(extrinsic_block_, kPoseSize, &pose_manifold_);
  if (!options_.estimate_extrinsic) problem->setConstant(extrinsic_block_);
  if (usesTimeOffsetFactor()) {
    problem->addBlock(td_block_, kTimeOffsetSize, nullptr);
    if (!options_.estimate_td) problem->setConstant(td_block_);
  }

  if (prior_) {
    auto prior = std::make_shared<MarginalizationFactor>(*prior_);
    factors.push_back(prior);
    problem->addResidual(prior.get(), nullptr, prior_blocks_);
  } else if (options_.accel_bias_prior_sigma > 0.0) {
    if (!accel_bias_prior_) {
      accel_bias_prior_ = std::make_shared<AccelBiasPrior>(window.frame(0).ba,
                                                           options_.accel_bias_prior_sigma);
    }
    factors.push_back(accel_bias_prior_);
    problem->addResidual(accel_bias_prior_.get(), nullptr, {speed_bias_blocks_[0]});
  }
  if (!prior_ && distance_prior_ && distance_prior_frame_ <= newest) {
    factors.push_back(distance_prior_);
    problem->addResidual(distance_prior_.get(), nullptr,
                         {pose_blocks_[0], pose_blocks_[distance_prior_frame_]});
  }

  for (int j = 1; j <= newest; ++j) {
    const ImuPreintegration* preintegration = window.preintegration(j);
    if (!preintegration || preintegration->sumDt() <= 0.0 ||
        preintegration->sumDt() > options_.max_imu_interval) {
      continue;
    }
    auto imu = std::make_shared<ImuFactor>(*preintegration);
    factors.push_back(imu);
    problem->addResidual(imu.get(), nullptr,
                         {pose_blocks_[j - 1], speed_bias_blocks_[j - 1], pose_blocks_[j],
                          speed_bias_blocks_[j]});
  }

  for (int j = 0; j <= newest; ++j) {
    if (!window.atRest(j)) continue;
    auto zero_velocity = std::make_shared<ZeroVelocityFactor>(options_.standstill_velocity_sigma);
    factors.push_back(zero_velocity);
    problem->addResidual(zero_velocity.get(), nullptr, {speed_bias_blocks_[j]});
    if (j > 0 && window.atRest(j - 1)) {
      auto zero_motion = zeroMotionFactor(window, j);
      factors.push_back(zero_motion);
      problem->addResidual(zero_motion.get(), nullptr, {pose_blocks_[j - 1], pose_blocks_[j]});
    }
  }

  const Eigen::VectorXd initial_inverse_depths = features.inverseDepths();
  inverse_depths_.assign(initial_inverse_depths.data(),
                         initial_inverse_depths.data() + initial_inverse_depths.size());
  // Relocalization: the matched features that the window optimizes (first seen at or before the
  // matched frame, as their depth is anchored there).
  std::unordered_map<int, Eigen::Vector2d> relocalization_matches;
  if (relocalization && relocalization->frame >= 0 && relocalization->frame <= newest) {
    for (const RelocalizationMatch& m : relocalization->matches) {
      if (m.old_normalized.allFinite()) relocalization_matches[m.feature_id] = m.old_normalized;
    }
  }
  struct RelocalizationObservation {
    const FeatureTrack* track;
    double* inverse_depth;
    Eigen::Vector2d old_normalized;
  };
  std::vector<RelocalizationObservation> relocalization_observations;

  int visual_residuals = 0;
  int feature_index = -1;
  std::vector<double*> visual_blocks;
  for (const FeatureTrack& track : features.tracks()) {
    if (!FeatureManager::isOptimizable(track)) continue;
    ++feature_index;
    // Not triangulated: no baseline yet (at rest), so its depth is unobservable.
    if (track.start_frame > newest || track.depth_status == DepthStatus::kUnknown) continue;
    double* inverse_depth = &inverse_depths_[feature_index];
    const FeatureObservation& obs_i = track.observations.front();
    for (size_t k = 1; k < track.observations.size(); ++k) {
      const int j = track.start_frame + static_cast<int>(k);
      if (j > newest) break;
      if (k == 1) problem->addInverseDepth(inverse_depth);
      auto factor = makeVisualFactor(obs_i, track.observations[k]);
      factors.push_back(factor);
      // One list refilled per residual (a braced list would allocate a vector for each).
      visual_blocks.assign({pose_blocks_[track.start_frame], pose_blocks_[j], extrinsic_block_,
                            inverse_depth});
      if (usesTimeOffsetFactor()) visual_blocks.push_back(td_block_);
      problem->addResidual(factor.get(), visual_loss_shared_.get(), visual_blocks);
      ++visual_residuals;
    }
    if (!relocalization_matches.empty() && track.start_frame <= relocalization->frame &&
        problem->hasBlock(inverse_depth)) {
      const auto match = relocalization_matches.find(track.id);
      if (match != relocalization_matches.end()) {
        relocalization_observations.push_back({&track, inverse_depth, match->second});
      }
    }
  }

  const bool relocalizing =
      static_cast<int>(relocalization_observations.size()) >= kMinRelocalizationMatches;
  if (relocalizing) {
    // Started at the matched frame's pose, as the loop's two keyframes see the same place.
    std::copy(pose_blocks_[relocalization->frame], pose_blocks_[relocalization->frame] + kPoseSize,
              relocalization_pose_block_);
    problem->addBlock(relocalization_pose_block_, kPoseSize, &pose_manifold_);
    for (const RelocalizationObservation& o : relocalization_observations) {
      const Eigen::Vector3d old_ray(o.old_normalized.x(), o.old_normalized.y(), 1.0);
      auto factor = std::make_shared<ProjectionFactor>(o.track->observations.front().normalized,
                                                       old_ray,
                                                       options_.projection);
      factors.push_back(factor);
      problem->addResidual(factor.get(), visual_loss_shared_.get(),
                           {pose_blocks_[o.track->start_frame], relocalization_pose_block_,
                            extrinsic_block_, o.inverse_depth});
    }
  }

  SolveSummary result;
  static_cast<SolveOutcome&>(result) = problem->solve(options_);
  result.visual_residuals = visual_residuals;
  if (result.usable) {
    if (options_.compute_covariance) result.newest_covariance = newestCovariance(*problem, newest);
    // The old keyframe relative to the matched frame, before the gauge fix moves the window.
    Eigen::Isometry3d old_in_frame = Eigen::Isometry3d::Identity();
    if (relocalizing) {
      const auto pose = [](const double* b) {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = Eigen::Quaterniond(b[6], b[3], b[4], b[5]).normalized().toRotationMatrix();
        T.translation() = Eigen::Vector3d(b[0], b[1], b[2]);
        return T;
      };
      old_in_frame = pose(pose_blocks_[relocalization->frame]).inverse() *
                     pose(relocalization_pose_block_);
    }
    window.readParameterBlocks(/*keep_first_frame_gauge=*/true);
    if (relocalizing) {
      const BodyState& f = window.frame(relocalization->frame);
      Eigen::Isometry3d frame_pose = Eigen::Isometry3d::Identity();
      frame_pose.linear() = f.R;
      frame_pose.translation() = f.p;
      const Eigen::Isometry3d old_pose = frame_pose * old_in_frame;
      RelocalizationSolve solve;
      solve.matches_used = static_cast<int>(relocalization_observations.size());
      solve.old_p = old_pose.translation();
      solve.old_q = Eigen::Quaterniond(old_pose.linear()).normalized();
      result.relocalization = solve;
    }
    features.setInverseDepths(
        Eigen::Map<const Eigen::VectorXd>(inverse_depths_.data(), inverse_depths_.size()));
    t_bc = Eigen::Vector3d(extrinsic_block_[0], extrinsic_block_[1], extrinsic_block_[2]);
    R_bc = Eigen::Quaterniond(extrinsic_block_[6], extrinsic_block_[3], extrinsic_block_[4],
                              extrinsic_block_[5])
               .normalized()
               .toRotationMatrix();
    td = td_block_[0];
  }
  result.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void WindowOptimizer::marginalizeOldest(SlidingWindow& window, const FeatureManager& features) {
  if (!window.full() || pose_blocks_.size() != static_cast<size_t>(kWindowFrames)) {
    throw std::logic_error("WindowOptimizer::marginalizeOldest needs a full, optimized window");
  }
  // Linearize at the states as they are now (after the gauge fix of the last solve).
  window.writeParameterBlocks();
  // Frame 1 becomes the oldest: the uncertainty it had is now the anchor's.
  if (next_anchor_) anchor_ = *next_anchor_;
  next_anchor_.reset();
  auto info = std::make_unique<MarginalizationInfo>(options_.num_threads);
  double* pose0 = pose_blocks_[0];
  double* speed_bias0 = speed_bias_blocks_[0];

  if (prior_) {
    std::vector<int> drop;
    for (size_t k = 0; k < prior_blocks_.size(); ++k) {
      if (prior_blocks_[k] == pose0 || prior_blocks_[k] == speed_bias0) drop.push_back(int(k));
    }
    info->addResidualBlock(std::make_shared<MarginalizationFactor>(*prior_), nullptr,
                           prior_blocks_, drop);
  }
  if (!prior_ && accel_bias_prior_) {
    info->addResidualBlock(accel_bias_prior_, nullptr, {speed_bias0}, {0});
  }
  accel_bias_prior_.reset();
  if (!prior_ && distance_prior_) {
    info->addResidualBlock(distance_prior_, nullptr,
                           {pose0, pose_blocks_[distance_prior_frame_]}, {0});
  }
  distance_prior_.reset();

  const ImuPreintegration* preintegration = window.preintegration(1);
  if (preintegration && preintegration->sumDt() > 0.0 &&
      preintegration->sumDt() <= options_.max_imu_interval) {
    info->addResidualBlock(std::make_shared<ImuFactor>(*preintegration), nullptr,
                           {pose0, speed_bias0, pose_blocks_[1], speed_bias_blocks_[1]}, {0, 1});
  }

  if (window.atRest(0)) {
    info->addResidualBlock(
        std::make_shared<ZeroVelocityFactor>(options_.standstill_velocity_sigma), nullptr,
        {speed_bias0}, {0});
    if (window.atRest(1)) {
      info->addResidualBlock(zeroMotionFactor(window, 1), nullptr, {pose0, pose_blocks_[1]}, {0});
    }
  }

  int feature_index = -1;
  for (const FeatureTrack& track : features.tracks()) {
    if (!FeatureManager::isOptimizable(track)) continue;
    ++feature_index;
    if (track.start_frame != 0 || track.depth_status == DepthStatus::kUnknown) continue;
    double* inverse_depth = &inverse_depths_[feature_index];
    // A feature the solve pushed behind the camera cannot be linearized: it is removed anyway.
    if (!(*inverse_depth > 0.0)) continue;
    const FeatureObservation& obs_i = track.observations.front();
    for (size_t k = 1; k < track.observations.size(); ++k) {
      const int j = static_cast<int>(k);
      auto factor = makeVisualFactor(obs_i, track.observations[k]);
      if (usesTimeOffsetFactor()) {
        info->addResidualBlock(factor, visual_loss_shared_,
                               {pose0, pose_blocks_[j], extrinsic_block_, inverse_depth, td_block_},
                               {0, 3});
      } else {
        info->addResidualBlock(factor, visual_loss_shared_,
                               {pose0, pose_blocks_[j], extrinsic_block_, inverse_depth}, {0, 3});
      }
    }
  }

  if (info->numResidualBlocks() == 0) {
    clearPrior();
    return;
  }
  info->marginalize();
  // After the slide, the state of frame i lives in the blocks of frame i - 1.
  MarginalizationInfo::AddressShift shift;
  for (int i = 1; i <= kWindowSize; ++i) {
    shift[pose_blocks_[i]] = pose_blocks_[i - 1];
    shift[speed_bias_blocks_[i]] = speed_bias_blocks_[i - 1];
  }
  shift[extrinsic_block_] = extrinsic_block_;
  shift[td_block_] = td_block_;
  prior_blocks_ = info->keptParameterBlocks(shift);
  prior_ = std::move(info);
}

void WindowOptimizer::marginalizeSecondNewest(SlidingWindow& window) {
  if (!prior_ || pose_blocks_.size() != static_cast<size_t>(kWindowFrames)) return;
  window.writeParameterBlocks();
  double* dropped_pose = pose_blocks_[kWindowSize - 1];
  double* dropped_speed_bias = speed_bias_blocks_[kWindowSize - 1];
  const bool involves_dropped =
      std::find(prior_blocks_.begin(), prior_blocks_.end(), dropped_pose) != prior_blocks_.end();
  if (!involves_dropped) return;  // the prior is untouched by dropping this frame

  auto info = std::make_unique<MarginalizationInfo>(options_.num_threads);
  std::vector<int> drop;
  for (size_t k = 0; k < prior_blocks_.size(); ++k) {
    if (prior_blocks_[k] == dropped_pose || prior_blocks_[k] == dropped_speed_bias) {
      drop.push_back(static_cast<int>(k));
    }
  }
  info->addResidualBlock(std::make_shared<MarginalizationFactor>(*prior_), nullptr, prior_blocks_,
                         drop);
  info->marginalize();
  // The newest frame moves into the dropped frame's slot; all others stay.
  MarginalizationInfo::AddressShift shift;
  for (int i = 0; i <= kWindowSize; ++i) {
    if (i == kWindowSize - 1) continue;
    const int target = i == kWindowSize ? kWindowSize - 1 : i;
    shift[pose_blocks_[i]] = pose_blocks_[target];
    shift[speed_bias_blocks_[i]] = speed_bias_blocks_[target];
  }
  shift[extrinsic_block_] = extrinsic_block_;
  shift[td_block_] = td_block_;
  prior_blocks_ = info->keptParameterBlocks(shift);
  prior_ = std::move(info);
}

}  // namespace vins_estimator
