#include "vins_estimator/estimator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include "vins_estimator/bias_instability.h"
#include "vins_estimator/feature_manager.h"
#include "vins_estimator/initial/gravity_aligned_world.h"
#include "vins_estimator/initial/initial_extrinsic_rotation.h"
#include "vins_estimator/initial/rest_start_pose.h"
#include "vins_estimator/initial/standstill.h"
#include "vins_estimator/sliding_window.h"
#include "vins_estimator/window_initializer.h"
#include "vins_estimator/window_optimizer.h"

namespace vins_estimator {

const char* toString(FrameOutcome outcome) {
  switch (outcome) {
    case FrameOutcome::kInitializing: return "initializing";
    case FrameOutcome::kInitialized: return "initialized";
    case FrameOutcome::kTracking: return "tracking";
    case FrameOutcome::kFailureReset: return "failure reset";
  }
  return "unknown";
}

namespace {

// Failure detection (paper VI-G): beyond these the estimate is not trusted and the estimator
// starts over. Generous, since a false alarm costs a re-initialization.
constexpr double kMaxAccBiasNorm = 2.5;    // m/s^2
constexpr double kMaxGyroBiasNorm = 1.0;   // rad/s
constexpr double kMaxFramePositionJump = 5.0;  // m between consecutive frames
constexpr double kMaxFrameHeightJump = 1.0;    // m
constexpr double kMaxFrameRotationJumpDeg = 50.0;
// The jump limits above hold for frames this far apart (s) or closer; a longer interval (an image
// gap) widens them in proportion, since the vehicle moves on meanwhile.
constexpr double kJumpLimitInterval = 0.1;
// After a reset the last trusted state is dead-reckoned with the IMU for at most this long (s);
// then it holds its position: a longer IMU-only prediction drifts further than the vehicle moves
// while it re-initializes.
constexpr double kMaxDeadReckoning = 5.0;
// Dead-reckoned poses kept for the frames after a reset (more than a window).
constexpr size_t kAnchorPoses = 64;
// A frame with fewer features than this is not a keyframe (see process()).
constexpr size_t kMinKeyframeFeatures = 5;
// Time between two initialization attempts (s): the SfM is costly and the window changes little.
constexpr double kInitializationRetryInterval = 0.1;
// A feature whose mean reprojection error in the window exceeds this (px) is an outlier.
constexpr double kOutlierReprojectionPx = 3.0;
// An initialization is refused when the first window solve (all visual and IMU factors) moves
// the window's scale or gravity direction further than this from the alignment's: the linear
// alignment's assumptions (accelerometer bias near zero, exact vision-only poses) did not hold.
constexpr double kMaxInitializationScaleChange = 0.1;
constexpr double kMaxInitializationGravityChangeDeg = 3.0;
// A static initialization needs this many frames at rest in the window (two IMU intervals).
constexpr int kMinStaticInitializationFrames = 3;
// After a start at rest, vision initializes 0.5-2 s after the platform starts to move when the
// images are good. When it has not this long (s) after the rest ended (blur, dark or bare
// images keep the visual alignment refusing), the window started at rest alongside
// (Impl::started_at_rest_, a static initialization) takes over; without one (it needs the
// camera-IMU rotation), the window starts from the rest pose's dead reckoning, whose position
// is still good to centimetres (RestStartPose). Waiting longer would leave the published rest
// pose and the later trajectory in two unrelated frames.
constexpr double kRestPoseVisionWait = 2.5;
// The window started at rest is published after the rest, and takes over, only while its own
// vision holds it: this many features with a depth (a platform still at rest, or a scene vision
// cannot resolve, leaves it on the IMU alone, which is published for RestStartPose's
// max_dead_reckoning at most).
constexpr int kMinStartedAtRestFeatures = 20;
// A visual initialization after a start at rest is placed in the rest pose's frame; there the
// window started at rest, which has tracked the motion since the rest with a known zero velocity
// at its start, agrees with it to a few millimetres when both are right (EuRoC-like bags: 0.3-4
// mm after 0.14-0.44 m). One further away than the output may step (the 5 cm) got the
// scale or gravity wrong: it is refused and a later window retries.
constexpr double kMaxStartedAtRestDisagreement = 0.05;
// While frames at rest are in the window, a feature enters the optimization only once its
// observing cameras subtend this angle at it (~12 px of parallax at a 460 px focal length, the
// keyframe parallax): before that its depth is unobservable.
constexpr double kRestMinParallaxAngle = 1.5 * M_PI / 180.0;

// How the first window solve changed an initialized window: the relative change of its path
// length, and the largest change of a frame's tilt (the world's up direction in the body frame).
struct InitializationChange {
  double scale = 0.0;
  double gravity_deg = 0.0;
};

InitializationChange initializationChange(const std::vector<BodyState>& aligned,
                                          const SlidingWindow& solved) {
  InitializationChange change;
  double aligned_length = 0.0, solved_length = 0.0;
  for (size_t k = 0; k < aligned.size(); ++k) {
    const BodyState& after = solved.frame(static_cast<int>(k));
    if (k > 0) {
      aligned_length += (aligned[k].p - aligned[k - 1].p).norm();
      solved_length += (after.p - solved.frame(static_cast<int>(k) - 1).p).norm();
    }
    const Eigen::Vector3d up_before = aligned[k].R.transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d up_after = after.R.transpose() * Eigen::Vector3d::UnitZ();
    const double angle = std::atan2(up_before.cross(up_after).norm(), up_before.dot(up_after));
    change.gravity_deg = std::max(change.gravity_deg, angle * 180.0 / M_PI);
  }
  if (aligned_length > 0.0) change.scale = solved_length / aligned_length - 1.0;
  return change;
}

// The distance prior of a start whose scale came partly from frames before the window
// (InitializationResult::scale_std_before_window): from frame 0 to the keyframe farthest from
// it, the longest lever on the scale. None when the window has barely moved.
std::optional<DistancePrior> distancePriorFor(const SlidingWindow& window, double relative_sigma) {
  constexpr double kMinDistance = 1e-3;  // m
  DistancePrior prior;
  prior.relative_sigma = relative_sigma;
  for (int k = 1; k <= std::min(kWindowSize - 2, window.newest()); ++k) {
    const double distance = (window.frame(k).p - window.frame(0).p).norm();
    if (distance > prior.distance) {
      prior.distance = distance;
      prior.frame = k;
    }
  }
  if (prior.distance < kMinDistance) return std::nullopt;
  return prior;
}

// Some interval of `imu` lies in a gap of the stream, bridged by interpolation.
bool bridgesImuGap(const std::vector<ImuSample>& imu) {
  return std::any_of(imu.begin(), imu.end(),
                     [](const ImuSample& sample) { return sample.bridged_gap > 0.0; });
}

double rotationAngleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / M_PI;
}

// `covariance` (error-state order) after the world frame turned by R: the position and velocity
// parts turn; the rotation (body frame) and the biases do not.
StateCovariance withWorldRotated(const StateCovariance& covariance, const Eigen::Matrix3d& R) {
  StateCovariance J = StateCovariance::Identity();
  J.block<3, 3>(kOffsetP, kOffsetP) = R;
  J.block<3, 3>(kOffsetV, kOffsetV) = R;
  return J * covariance * J.transpose();
}

struct AnchorPrediction {
  double timestamp = 0.0;  // of a window frame
  BodyState state;         // predicted there
  double weight = 1.0;     // in the placement of the initialized window (0: not used)
};

// Continuity across a reset: the last trusted state, carried forward through the frames that
// follow until the estimator is initialized again, with the pose it predicts for each frame.
// The pose published from a start at rest hands its predictions over the same way.
struct ContinuityAnchor {
  BodyState state;        // carried forward to state.timestamp
  double reset_time = 0.0;  // when the carried state was last trusted
  std::deque<AnchorPrediction> at_frames;
  // What the initialization continues, for the log.
  const char* continues = "the trajectory from before the reset";
};

}  // namespace

class Estimator::Impl {
 public:
  explicit Impl(const EstimatorParams& params);

  FrameReport process(const SynchronizedMeasurement& m);
  void reset();

  // Feature `track` in the world frame (its depth must be known).
  Eigen::Vector3d worldPoint(const FeatureTrack& track) const;

  EstimatorParams params_;
  SlidingWindow window_;
  FeatureManager features_;
  WindowOptimizer optimizer_;
  WindowInitializer initializer_;
  InitialExtrinsicRotation extrinsic_calibration_;
  StandstillDetector standstill_;
  RestStartPose rest_pose_;  // before the first initialization (publish_rest_pose)
  // bias_instability_adaptation: how fast the estimated biases wander, which sets the walk of
  // the preintegrations started from now on (window_.noise(); the config's in params_).
  BiasInstabilityMonitor bias_instability_;
  double bias_walk_checked_at_ = -std::numeric_limits<double>::infinity();
  // Feeds the newest solved biases to bias_instability_ and, every few seconds, sets the walk
  // of the new preintegrations; returns a note when it changed the walk ("" otherwise).
  std::string adaptBiasWalk();

  Eigen::Matrix3d R_bc_;
  Eigen::Vector3d t_bc_;
  double td_;
  bool extrinsic_rotation_known_;

  bool initialized_ = false;
  double last_initialization_attempt_ = -std::numeric_limits<double>::infinity();
  // The newest frame's state after the last frame that passed failure detection.
  std::optional<BodyState> last_trusted_;
  // The deciding alignment of the initialization attempt of the last process(), if any.
  std::optional<AlignmentCandidate> last_alignment_candidate_;
  std::optional<ContinuityAnchor> anchor_;  // set by a reset of an initialized estimator

  std::optional<KeyframeOutput> new_keyframe_;
  std::vector<Eigen::Vector3d> marginalized_points_;
  std::optional<RelocalizationRequest> pending_relocalization_;
  std::optional<RelocalizationResult> relocalization_result_;
  std::optional<StateCovariance> latest_covariance_;
  SolvedCallback on_solved_;

  // With publish_rest_pose: a second window fed the same measurements that initializes at rest
  // (static initialization) and never visually. The visual initialization stays the first
  // choice; when it has not succeeded kRestPoseVisionWait after the rest ended (blur, dark or bare
  // images), this window, which has tracked the motion since the rest with its own vision and
  // IMU, takes over (Estimator::process) instead of a window started from the dead reckoning.
  // Dropped once this estimator initializes.
  std::unique_ptr<Impl> started_at_rest_;
  bool visual_initialization_ = true;  // false in started_at_rest_

  // started_at_rest_ is initialized and vision is late (see above) for a frame at IMU time t.
  bool startedAtRestTakesOver(double t) const;
  // Features with a depth in the window.
  int featuresWithDepth() const;
  // Why the freshly initialized window, placed in the rest pose's frame, is not credible beside
  // the window started at rest (empty if it is, or there is no such window held by vision).
  std::string disagreementWithStartedAtRest() const;

  // What is published before this window initializes: the pose at rest, and once the platform
  // moves the newest state of the window started at rest (its own vision and IMU since the rest),
  // or while that has not initialized the rest pose's dead reckoning.
  struct PoseBeforeInitialization {
    BodyState state;
    std::optional<StateCovariance> covariance;
  };
  std::optional<PoseBeforeInitialization> poseBeforeInitialization() const;

 private:
  // The solve's relocalization target for the pending request (consumed), if its keyframe is in
  // the window.
  std::optional<RelocalizationTarget> takeRelocalizationTarget();
  std::string detectFailure() const;
  // Carries the anchor through the IMU of `m` (up to the window timestamp t).
  void carryAnchor(const SynchronizedMeasurement& m, double t);
  // Moves the freshly initialized window into the world frame of the anchor (yaw and
  // translation; gravity fixes the rest). Returns a description for the log, empty if none.
  std::string applyAnchor();
  void markTrusted() { last_trusted_ = window_.frame(window_.newest()); }
  // The pose from a start at rest is kept up to date while nothing else gives one.
  bool restPoseActive() const {
    return params_.publish_rest_pose && !params_.static_initialization && !initialized_ &&
           !anchor_;
  }
  // Places an initialization in the frame of the pose published from the rest (the anchor), and
  // says how far that moved the output from `published` (what this frame would have published
  // before). Does not consume the rest pose (the initialization may still be refused). Empty
  // when there was no such pose.
  std::string continueRestPose(const std::optional<BodyState>& published);
  // Vision is late after a start at rest (kRestPoseVisionWait) and the rest pose predicts every
  // window frame.
  bool restPoseInitializationReady(double t) const;
  // Sets the window from the rest pose's predictions (pose, velocity, biases); returns the
  // description for the log.
  std::string initializeFromRestPose();
  // Flags the window's frames at rest from the standstill detector.
  void updateRestFlags(const SynchronizedMeasurement& m, double t);
  bool staticInitializationReady() const;
  // Sets the window from the IMU at rest (velocity zero, tilt from the mean specific force, gyro
  // bias from the mean rate, accelerometer bias zero under the optimizer's prior). Returns the
  // description for the log.
  std::string initializeAtRest();
  // Triangulation of the features without depth, with the parallax gate while at rest.
  void triangulateFeatures();
  void rejectOutliers();
  // Removes the oldest frame (keyframe) or the second newest (non-keyframe) of a full window,
  // marginalizing it first when the window is initialized.
  void slideWindow(bool marginalize_oldest);
  void collectKeyframe();
};

namespace {

// The per-ray weights' lens (null: uniform weights), shared by the feature manager, which keeps
// each observation's Jacobian, and the optimizer.
std::shared_ptr<const LensResolution> lensResolution(const EstimatorParams& p) {
  if (p.weighting_lens == nullptr) return nullptr;
  return std::make_shared<const LensResolution>(p.weighting_lens);
}

FeatureManagerOptions featureManagerOptions(const EstimatorParams& p) {
  FeatureManagerOptions o;
  o.min_parallax = p.minParallaxNormalized();
  o.lens = lensResolution(p);
  return o;
}

WindowOptimizerOptions optimizerOptions(const EstimatorParams& p) {
  WindowOptimizerOptions o;
  o.max_iterations = p.max_num_iterations;
  o.max_solver_time = p.use_solver_time_limit ? p.max_solver_time : 0.0;
  o.num_threads = p.solver_threads;
  o.compute_covariance = p.publish_covariance;
  o.solver = p.window_solver;
  o.projection.focal_length = p.focal_length;
  o.projection.lens = lensResolution(p);
  o.estimate_extrinsic = p.extrinsic_mode != ExtrinsicMode::kFixed;
  o.estimate_td = p.estimate_td;
  o.rolling_shutter = p.rolling_shutter;
  o.rolling_shutter_tr = p.rolling_shutter_tr;
  o.image_height = p.image_height;
  return o;
}

SfmOptions sfmOptions(const EstimatorParams& p) {
  SfmOptions o;
  o.focal_length = p.focal_length;
  return o;
}

RestStartPoseOptions restStartPoseOptions(const EstimatorParams& p) {
  RestStartPoseOptions o;
  o.min_rest_duration = p.static_initialization_duration;
  return o;
}

SfmTrailOptions sfmTrailOptions(const EstimatorParams& p) {
  SfmTrailOptions o;
  o.max_span_before_window = p.initialization_trail_span;
  return o;
}

AlignmentOptions alignmentOptions(const EstimatorParams& p) {
  AlignmentOptions o;
  o.g_norm = p.g_norm;
  return o;
}

}  // namespace

Estimator::Impl::Impl(const EstimatorParams& params)
    : params_(params),
      window_(params.imuNoise(), params.g_norm),
      features_(featureManagerOptions(params)),
      optimizer_(optimizerOptions(params)),
      initializer_(sfmOptions(params), alignmentOptions(params), sfmTrailOptions(params)),
      rest_pose_(window_.gravity(), params.imuNoise(), restStartPoseOptions(params)),
      R_bc_(params.R_bc),
      t_bc_(params.t_bc),
      td_(params.td),
      extrinsic_rotation_known_(params.extrinsic_mode != ExtrinsicMode::kCalibrate) {
  if (!extrinsic_rotation_known_) {
    R_bc_.setIdentity();
    t_bc_.setZero();
  }
  features_.setExtrinsicRotation(R_bc_);
  if (params.publish_rest_pose && !params.static_initialization) {
    EstimatorParams at_rest = params;
    at_rest.static_initialization = true;
    at_rest.publish_rest_pose = false;
    // The measurements are cut at this estimator's td (held until it initializes), so the window
    // started at rest holds td too until it takes over.
    at_rest.estimate_td = false;
    started_at_rest_ = std::make_unique<Impl>(at_rest);
    started_at_rest_->visual_initialization_ = false;
  }
}

void Estimator::Impl::reset() {
  // Keep an anchor already being carried (a reset during re-initialization): it is older but
  // still the last trusted state.
  if (initialized_ && last_trusted_ && !anchor_) {
    anchor_ = ContinuityAnchor{*last_trusted_, last_trusted_->timestamp, {}};
  }
  // Before the first initialization the pose from the rest is the IMU's alone: it carries on.
  if (initialized_) rest_pose_.reset();
  window_.clear();
  features_.clear();
  optimizer_.clearPrior();
  standstill_.reset();
  initialized_ = false;
  last_initialization_attempt_ = -std::numeric_limits<double>::infinity();
  initializer_.reset();
  new_keyframe_.reset();
  marginalized_points_.clear();
  pending_relocalization_.reset();
  relocalization_result_.reset();
  latest_covariance_.reset();
  if (!extrinsic_rotation_known_) extrinsic_calibration_.reset();
  if (started_at_rest_) started_at_rest_->reset();
  // The biases of a new initialization start over: no lag may pair them with the old ones (the
  // walk found so far is the sensor's and stays).
  bias_instability_.clear();
}

std::string Estimator::Impl::adaptBiasWalk() {
  // How often the walk is measured again: the measure moves slowly (lags of 5-20 s).
  constexpr double kCheckInterval = 5.0;  // s
  // A change smaller than this keeps the walk (no churn from the measure's own noise).
  constexpr double kMinChange = 0.1;
  const BodyState& newest = window_.frame(window_.newest());
  bias_instability_.add(newest.timestamp, newest.ba, newest.bg);
  if (newest.timestamp - bias_walk_checked_at_ < kCheckInterval) return "";
  bias_walk_checked_at_ = newest.timestamp;
  const std::optional<BiasInstabilityEstimate> estimate = bias_instability_.estimate();
  const ImuPreintegration* newest_preintegration = window_.preintegration(window_.newest());
  if (!estimate || !newest_preintegration || newest_preintegration->samples().empty()) return "";
  // The configured walk's variance rate: a step of dt adds (w dt)^2 (imu_noise.h).
  const double step = newest_preintegration->sumDt() /
                      static_cast<double>(newest_preintegration->samples().size());
  const ImuNoise configured = params_.imuNoise();
  const double accel_scale = bias_instability_.walkScale(
      estimate->accel_variance_rate, configured.acc_w * configured.acc_w * step);
  const double gyro_scale = bias_instability_.walkScale(
      estimate->gyro_variance_rate, configured.gyr_w * configured.gyr_w * step);
  const double accel_now = window_.noise().acc_w / configured.acc_w;
  const double gyro_now = window_.noise().gyr_w / configured.gyr_w;
  if (std::abs(accel_scale - accel_now) < kMinChange * accel_now &&
      std::abs(gyro_scale - gyro_now) < kMinChange * gyro_now) {
    return "";
  }
  ImuNoise noise = configured;
  noise.acc_w *= accel_scale;
  noise.gyr_w *= gyro_scale;
  window_.setNoise(noise);
  std::ostringstream note;
  note << "bias random walk set to " << accel_scale << "x acc_w, " << gyro_scale
       << "x gyr_w: the estimated biases wander that fast (over the last " << estimate->span
       << " s)";
  return note.str();
}

Eigen::Vector3d Estimator::Impl::worldPoint(const FeatureTrack& track) const {
  const BodyState& f = window_.frame(track.start_frame);
  const Eigen::Vector3d in_camera = track.observations.front().normalized * track.depth;
  return f.R * (R_bc_ * in_camera + t_bc_) + f.p;
}

FrameReport Estimator::Impl::process(const SynchronizedMeasurement& m) {
  const auto start = std::chrono::steady_clock::now();
  FrameReport report;
  new_keyframe_.reset();
  last_alignment_candidate_.reset();
  marginalized_points_.clear();
  relocalization_result_.reset();

  const double t = m.frame.timestamp + td_;
  if (started_at_rest_ && bridgesImuGap(m.imu)) {
    // A gap in the IMU, bridged by interpolation, moves a window with nothing else to hold it
    // (at rest no feature has parallax): the rest pose holds its position, this window goes.
    started_at_rest_.reset();
  }
  if (started_at_rest_) started_at_rest_->process(m);
  if (!initialized_ && anchor_) carryAnchor(m, t);
  if (window_.newest() < 0) {
    window_.startFirstFrame(t);
  } else {
    window_.addFrame(t, m.imu);
  }
  const int slot = window_.newest();
  std::optional<Eigen::Quaterniond> gyro_rotation;
  if (slot >= 2 && window_.preintegration(slot - 1)) {
    gyro_rotation = window_.preintegration(slot - 1)->deltaQ();
  }
  // A frame with (almost) nothing to see (a black or washed-out image) is never a keyframe: it
  // replaces the second newest frame, so the keyframes before it keep their features and the
  // IMU interval simply grows, as across an image gap.
  bool keyframe =
      features_.addFeaturesCheckParallax(slot, m.frame.points, td_, gyro_rotation) &&
      m.frame.points.size() >= kMinKeyframeFeatures;
  if (params_.static_initialization) {
    updateRestFlags(m, t);
    // The first frame in motion keeps the last one at rest in the window: the rest's end is then
    // known, instead of the IMU bridging back to an earlier rest frame.
    if (slot >= 1 && window_.atRest(slot - 1) && !window_.atRest(slot)) keyframe = true;
  } else if (restPoseActive()) {
    standstill_.addFrame(t, m.imu, m.frame.points);
    rest_pose_.addFrame(t, m.imu, standstill_);
  }
  report.keyframe = keyframe;

  if (!extrinsic_rotation_known_ && slot > 0 && window_.preintegration(slot)) {
    const ExtrinsicRotationEstimate estimate = extrinsic_calibration_.addFramePair(
        features_.getCorresponding(slot - 1, slot), window_.preintegration(slot)->deltaQ());
    if (estimate.converged) {
      R_bc_ = estimate.R_bc;
      extrinsic_rotation_known_ = true;
      features_.setExtrinsicRotation(R_bc_);
      report.message = "camera-IMU rotation calibrated from " +
                       std::to_string(estimate.pair_count) + " frame pairs";
    }
  }

  bool initialized_without_vision = false;
  if (!initialized_ && staticInitializationReady()) {
    report.message = "initialized at rest: " + initializeAtRest();
    initialized_without_vision = true;
  } else if (!initialized_ && restPoseActive() && restPoseInitializationReady(t)) {
    report.message = "initialized from the pose at rest: " + initializeFromRestPose();
    initialized_without_vision = true;
  }

  if (!initialized_) {
    report.outcome = FrameOutcome::kInitializing;
    if (window_.full()) {
      if (!extrinsic_rotation_known_) {
        report.message = "waiting for the camera-IMU rotation calibration (rotate the sensor)";
      } else if (visual_initialization_ &&
                 t - last_initialization_attempt_ >= kInitializationRetryInterval) {
        last_initialization_attempt_ = t;
        std::optional<BodyState> published_before;
        if (const auto pose = poseBeforeInitialization()) published_before = pose->state;
        const InitializationResult init = initializer_.initialize(window_, features_, R_bc_, t_bc_);
        last_alignment_candidate_ = init.alignment_candidate;
        if (init.success) {
          initialized_ = true;
          const std::vector<BodyState> aligned(&window_.frame(0),
                                                &window_.frame(0) + window_.newest() + 1);
          const Eigen::Matrix3d R_bc_before = R_bc_;
          const Eigen::Vector3d t_bc_before = t_bc_;
          const double td_before = td_;
          features_.triangulate(window_.cameraPoses(R_bc_, t_bc_));
          const SolveSummary solve = optimizer_.optimize(window_, features_, R_bc_, t_bc_, td_);
          report.solve_ms = solve.solve_ms;
          report.solve = solve;
          const InitializationChange change = initializationChange(aligned, window_);
          std::ostringstream msg;
          msg.precision(4);
          msg << "scale " << init.scale << ", gyro bias " << init.gyro_bias.transpose()
              << ", accel bias " << init.accel_bias.transpose() << ", SfM RMS " << init.sfm_rms_px
              << " px, alignment residual " << init.alignment_residual_rms << ", gravity std "
              << init.gravity_std_deg << " deg";
          if (init.frames_before_window > 0) {
            msg << ", aligned over " << init.span_before_window << " s ("
                << init.frames_before_window << " frames) before the window too";
          }
          msg << "; the first window solve moved the scale by "
              << 100.0 * change.scale << " %, gravity by " << change.gravity_deg << " deg";
          // A later window retries.
          const auto refuse = [&](const std::string& why) {
            initialized_ = false;
            optimizer_.clearPrior();
            features_.clearDepths();
            R_bc_ = R_bc_before;
            t_bc_ = t_bc_before;
            td_ = td_before;
            report.message = why + msg.str();
          };
          const Eigen::Matrix3d R_before_anchor = window_.frame(window_.newest()).R;
          // Vision and IMU disagree beyond what the alignment assumed when the solve moved it far.
          const bool solve_agrees = std::abs(change.scale) <= kMaxInitializationScaleChange &&
                                    change.gravity_deg <= kMaxInitializationGravityChangeDeg;
          // The scale the frames before the window observed, held at the first solve's (the
          // linear alignment's comes out low under weak acceleration, docs/benchmarks.md): the
          // window's own information alone would let it wander until the first marginalization.
          const std::optional<DistancePrior> distance_prior =
              solve_agrees && init.scale_std_before_window > 0.0
                  ? distancePriorFor(window_, init.scale_std_before_window)
                  : std::nullopt;
          if (distance_prior) {
            optimizer_.setDistancePrior(*distance_prior);
            msg << "; the frames before the window hold its scale to "
                << 100.0 * distance_prior->relative_sigma << " % until the first marginalization";
          }
          std::string anchored = solve_agrees ? continueRestPose(published_before) : "";
          const std::string disagreement = solve_agrees ? disagreementWithStartedAtRest() : "";
          if (!solve_agrees) {
            refuse("refused after the first window solve: ");
          } else if (!disagreement.empty()) {
            msg << "; " << anchored << "; " << disagreement;
            refuse("refused, the window started at rest disagrees: ");
          } else {
            report.outcome = FrameOutcome::kInitialized;
            initializer_.reset();
            if (rest_pose_.started()) {
              rest_pose_.reset();
              standstill_.reset();
            }
            if (anchored.empty()) anchored = applyAnchor();
            if (!anchored.empty()) msg << "; " << anchored;
            report.message = "initialized: " + msg.str();
            latest_covariance_ = solve.newest_covariance;
            if (latest_covariance_) {
              // applyAnchor turned the window by a yaw: the world-frame parts turn with it.
              *latest_covariance_ = withWorldRotated(
                  *latest_covariance_,
                  window_.frame(window_.newest()).R * R_before_anchor.transpose());
            }
            if (on_solved_) on_solved_(window_.frame(window_.newest()), latest_covariance_);
          }
        } else {
          report.message = init.reason;
        }
      }
      slideWindow(keyframe);
      if (initialized_) {
        features_.removeFailures();
        markTrusted();
      }
    }
    if (on_solved_) {
      if (const std::optional<PoseBeforeInitialization> pose = poseBeforeInitialization()) {
        on_solved_(pose->state, pose->covariance);
      }
    }
  } else {
    triangulateFeatures();
    const std::optional<RelocalizationTarget> relocalization = takeRelocalizationTarget();
    const SolveSummary solve = optimizer_.optimize(window_, features_, R_bc_, t_bc_, td_,
                                                   relocalization ? &*relocalization : nullptr);
    report.solve_ms = solve.solve_ms;
    report.solve = solve;
    if (solve.relocalization) {
      const BodyState& f = window_.frame(relocalization->frame);
      relocalization_result_ = relocalizationResult(
          *pending_relocalization_, f.p, Eigen::Quaterniond(f.R), solve.relocalization->old_p,
          solve.relocalization->old_q, solve.relocalization->matches_used);
    }
    pending_relocalization_.reset();
    const std::string failure = detectFailure();
    if (!failure.empty()) {
      reset();
      report.outcome = FrameOutcome::kFailureReset;
      report.message = "failure detected (" + failure + "): estimator reset";
    } else {
      report.outcome =
          initialized_without_vision ? FrameOutcome::kInitialized : FrameOutcome::kTracking;
      latest_covariance_ = solve.newest_covariance;
      if (on_solved_) on_solved_(window_.frame(window_.newest()), latest_covariance_);
      if (params_.bias_instability_adaptation) {
        const std::string note = adaptBiasWalk();
        if (!note.empty()) report.message += (report.message.empty() ? "" : "; ") + note;
      }
      rejectOutliers();
      slideWindow(keyframe);
      features_.removeFailures();
      markTrusted();
    }
  }

  if (initialized_) started_at_rest_.reset();
  report.features_in_window = featuresWithDepth();
  report.total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return report;
}

void Estimator::Impl::updateRestFlags(const SynchronizedMeasurement& m, double t) {
  standstill_.addFrame(t, m.imu, m.frame.points);
  if (!standstill_.atRest()) return;
  constexpr double kStampTolerance = 1e-6;
  for (int i = 0; i <= window_.newest(); ++i) {
    if (window_.frame(i).timestamp >= standstill_.restStartTime() - kStampTolerance) {
      window_.setAtRest(i, true);
    }
  }
}

bool Estimator::Impl::staticInitializationReady() const {
  if (!params_.static_initialization || !extrinsic_rotation_known_ || !standstill_.atRest() ||
      standstill_.restDuration() < params_.static_initialization_duration ||
      window_.newest() + 1 < kMinStaticInitializationFrames) {
    return false;
  }
  for (int i = 0; i <= window_.newest(); ++i) {
    if (!window_.atRest(i)) return false;
  }
  return true;
}

std::string Estimator::Impl::initializeAtRest() {
  const Eigen::Vector3d accel = standstill_.meanAccel();
  const Eigen::Vector3d gyro_bias = standstill_.meanGyro();
  const Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
  // At rest the accelerometer measures R^T g^w: the body's up direction.
  const Eigen::Matrix3d R0 = gravityAlignedRotation(accel, Eigen::Matrix3d::Identity());
  for (int k = 0; k <= window_.newest(); ++k) {
    BodyState& f = window_.frame(k);
    if (k == 0) {
      f.R = R0;
    } else {
      ImuPreintegration* preintegration = window_.preintegration(k);
      preintegration->repropagate(accel_bias, gyro_bias);
      f.R = window_.frame(k - 1).R * preintegration->deltaQ().toRotationMatrix();
    }
    f.p.setZero();
    f.v.setZero();
    f.ba = accel_bias;
    f.bg = gyro_bias;
  }
  features_.clearDepths();
  initialized_ = true;
  std::ostringstream msg;
  msg.precision(4);
  msg << standstill_.restDuration() << " s at rest, gyro bias " << gyro_bias.transpose()
      << ", specific force " << accel.norm() << " m/s^2";
  const std::string anchored = applyAnchor();
  if (!anchored.empty()) msg << "; " << anchored;
  markTrusted();
  return msg.str();
}

int Estimator::Impl::featuresWithDepth() const {
  int count = 0;
  for (const FeatureTrack& track : features_.tracks()) {
    if (track.depth_status == DepthStatus::kOk) ++count;
  }
  return count;
}

std::string Estimator::Impl::disagreementWithStartedAtRest() const {
  if (!started_at_rest_ || !started_at_rest_->initialized_ ||
      started_at_rest_->featuresWithDepth() < kMinStartedAtRestFeatures) {
    return "";
  }
  const SlidingWindow& other = started_at_rest_->window_;
  const double distance =
      (window_.frame(window_.newest()).p - other.frame(other.newest()).p).norm();
  if (distance <= kMaxStartedAtRestDisagreement) return "";
  std::ostringstream msg;
  msg.precision(3);
  msg << "its newest position is " << distance << " m from the window started at rest ("
      << started_at_rest_->featuresWithDepth() << " features; limit "
      << kMaxStartedAtRestDisagreement << " m)";
  return msg.str();
}

std::optional<Estimator::Impl::PoseBeforeInitialization>
Estimator::Impl::poseBeforeInitialization() const {
  if (initialized_ || !rest_pose_.started() || window_.newest() < 0) return std::nullopt;
  const double since_rest = window_.frame(window_.newest()).timestamp - rest_pose_.restEnd();
  if (since_rest > 1e-6 && started_at_rest_ && started_at_rest_->initialized_ &&
      started_at_rest_->window_.newest() >= 0 &&
      (since_rest <= restStartPoseOptions(params_).max_dead_reckoning ||
       started_at_rest_->featuresWithDepth() >= kMinStartedAtRestFeatures)) {
    const SlidingWindow& window = started_at_rest_->window_;
    return PoseBeforeInitialization{window.frame(window.newest()),
                                    started_at_rest_->latest_covariance_};
  }
  if (!rest_pose_.pose()) return std::nullopt;
  return PoseBeforeInitialization{*rest_pose_.pose(), rest_pose_.covariance()};
}

bool Estimator::Impl::startedAtRestTakesOver(double t) const {
  return !initialized_ && started_at_rest_ && started_at_rest_->initialized_ &&
         rest_pose_.started() && t - rest_pose_.restEnd() >= kRestPoseVisionWait &&
         started_at_rest_->featuresWithDepth() >= kMinStartedAtRestFeatures;
}

bool Estimator::Impl::restPoseInitializationReady(double t) const {
  if (!rest_pose_.started() || t - rest_pose_.restEnd() < kRestPoseVisionWait ||
      !window_.full() || !extrinsic_rotation_known_) {
    return false;
  }
  for (int i = 0; i <= window_.newest(); ++i) {
    const RestStartPose::Prediction* p = rest_pose_.predictionAt(window_.frame(i).timestamp);
    if (!p || !std::isfinite(p->position_variance)) return false;
  }
  return true;
}

std::string Estimator::Impl::initializeFromRestPose() {
  for (int k = 0; k <= window_.newest(); ++k) {
    BodyState& f = window_.frame(k);
    if (const RestStartPose::Prediction* p = rest_pose_.predictionAt(f.timestamp)) {
      const double timestamp = f.timestamp;
      f = p->state;
      f.timestamp = timestamp;
    }
    if (k > 0) {
      const BodyState& previous = window_.frame(k - 1);
      window_.preintegration(k)->repropagate(previous.ba, previous.bg);
    }
  }
  std::ostringstream msg;
  msg.precision(3);
  msg << "vision did not initialize within " << kRestPoseVisionWait
      << " s of the rest's end: the window starts from the IMU dead reckoning since the rest ("
      << window_.frame(window_.newest()).timestamp - rest_pose_.restEnd() << " s)";
  features_.clearDepths();
  rest_pose_.reset();
  standstill_.reset();
  initialized_ = true;
  markTrusted();
  return msg.str();
}

void Estimator::Impl::triangulateFeatures() {
  features_.triangulate(window_.cameraPoses(R_bc_, t_bc_),
                        window_.anyAtRest() ? kRestMinParallaxAngle : 0.0);
}

std::optional<RelocalizationTarget> Estimator::Impl::takeRelocalizationTarget() {
  if (!pending_relocalization_) return std::nullopt;
  // The request carries the keyframe message's image stamp; window frames are on the IMU clock
  // (image stamp + td at insertion, and td may have moved a little since): nearest within 5 ms,
  // far below the frame spacing.
  constexpr double kStampTolerance = 5e-3;
  int best = -1;
  double best_gap = kStampTolerance;
  for (int i = 0; i <= window_.newest(); ++i) {
    const double gap =
        std::abs(window_.frame(i).timestamp - td_ - pending_relocalization_->timestamp);
    if (gap < best_gap) {
      best = i;
      best_gap = gap;
    }
  }
  if (best >= 0) return RelocalizationTarget{best, pending_relocalization_->matches};
  return std::nullopt;
}

void Estimator::Impl::carryAnchor(const SynchronizedMeasurement& m, double t) {
  BodyState& s = anchor_->state;
  if (t < s.timestamp - 1e-6) {
    anchor_.reset();  // time went back: a new stream, nothing to continue
    return;
  }
  const double dead_reckoning_end = anchor_->reset_time + kMaxDeadReckoning;
  if (!m.imu.empty() && m.imu.front().t > s.timestamp && s.timestamp < dead_reckoning_end) {
    // No IMU from the trusted state to this interval (a long IMU gap): constant velocity.
    s.p += s.v * (std::min(m.imu.front().t, dead_reckoning_end) - s.timestamp);
    s.timestamp = m.imu.front().t;
  }
  for (size_t k = 1; k < m.imu.size(); ++k) {
    if (m.imu[k].t <= s.timestamp) continue;
    if (s.timestamp >= dead_reckoning_end) {
      s.v.setZero();  // hold the position: see kMaxDeadReckoning
      s.timestamp = m.imu[k].t;
      continue;
    }
    ImuSample from = m.imu[k - 1];
    from.t = std::max(from.t, s.timestamp);
    propagateState(s, from, m.imu[k], window_.gravity());
  }
  s.timestamp = std::max(s.timestamp, t);
  anchor_->at_frames.push_back(AnchorPrediction{t, s, 1.0});
  if (anchor_->at_frames.size() > kAnchorPoses) anchor_->at_frames.pop_front();
}

std::string Estimator::Impl::continueRestPose(const std::optional<BodyState>& published) {
  if (!rest_pose_.started() || anchor_) return "";
  const auto anchorFromRest = [&](bool weighted) {
    ContinuityAnchor anchor{rest_pose_.predictions().back().state, rest_pose_.restEnd(), {},
                            "the pose published from the rest"};
    for (const RestStartPose::Prediction& p : rest_pose_.predictions()) {
      const double weight = !weighted                            ? 1.0
                            : std::isfinite(p.position_variance) ? 1.0 / p.position_variance
                                                                 : 0.0;
      anchor.at_frames.push_back(AnchorPrediction{p.timestamp, p.state, weight});
    }
    return anchor;
  };
  // Weighted by the prediction's certainty: the frames at rest (known to a millimetre) place the
  // window, the dead reckoning after them counts less the longer it ran, a held position not at
  // all. When vision comes so late that only held positions are left, they place it as after a
  // reset: the output continues where it stopped instead of jumping to a new origin and yaw.
  anchor_ = anchorFromRest(true);
  std::string anchored = applyAnchor();
  if (anchored.empty()) {
    anchor_ = anchorFromRest(false);
    anchored = applyAnchor();
  }
  if (!anchored.empty() && published) {
    std::ostringstream msg;
    msg.precision(3);
    msg << anchored << ", which moved the output by "
        << (window_.frame(window_.newest()).p - published->p).norm() << " m";
    anchored = msg.str();
  }
  return anchored;
}

std::string Estimator::Impl::applyAnchor() {
  if (!anchor_) return "";
  const ContinuityAnchor anchor = std::move(*anchor_);
  anchor_.reset();
  // Yaw and translation that best map the new window onto the poses the anchor predicts for its
  // frames: the weighted mean yaw difference, then the weighted mean position difference.
  struct Pair {
    const BodyState* estimated;
    const BodyState* predicted;
    double weight;
  };
  std::vector<Pair> pairs;
  double weight_sum = 0.0;
  for (int i = 0; i <= window_.newest(); ++i) {
    for (const AnchorPrediction& prediction : anchor.at_frames) {
      if (prediction.weight > 0.0 &&
          std::abs(prediction.timestamp - window_.frame(i).timestamp) <= 1e-6) {
        pairs.push_back(Pair{&window_.frame(i), &prediction.state, prediction.weight});
        weight_sum += prediction.weight;
      }
    }
  }
  if (pairs.empty()) return "";
  double sin_sum = 0.0, cos_sum = 0.0;
  for (const Pair& pair : pairs) {
    const Eigen::Matrix3d relative = pair.predicted->R * pair.estimated->R.transpose();
    const double yaw = std::atan2(relative(1, 0), relative(0, 0));
    sin_sum += pair.weight * std::sin(yaw);
    cos_sum += pair.weight * std::cos(yaw);
  }
  const Eigen::Matrix3d Rz =
      Eigen::AngleAxisd(std::atan2(sin_sum, cos_sum), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  for (const Pair& pair : pairs) {
    translation += pair.weight * (pair.predicted->p - Rz * pair.estimated->p);
  }
  translation /= weight_sum;
  for (int k = 0; k <= window_.newest(); ++k) {
    BodyState& f = window_.frame(k);
    f.p = Rz * f.p + translation;
    f.R = Rz * f.R;
    f.v = Rz * f.v;
  }
  std::ostringstream msg;
  msg.precision(3);
  msg << "continues " << anchor.continues << " (predicted over "
      << window_.frame(window_.newest()).timestamp - anchor.reset_time << " s)";
  return msg.str();
}

std::string Estimator::Impl::detectFailure() const {
  const BodyState& f = window_.frame(window_.newest());
  const BodyState& last = *last_trusted_;
  const double widen = std::max(1.0, (f.timestamp - last.timestamp) / kJumpLimitInterval);
  const Eigen::Vector3d& last_p_ = last.p;
  const Eigen::Matrix3d& last_R_ = last.R;
  std::ostringstream why;
  if (!f.p.allFinite() || !f.R.allFinite() || !f.v.allFinite() || !f.ba.allFinite() ||
      !f.bg.allFinite()) {
    why << "non-finite state";
  } else if (f.ba.norm() > kMaxAccBiasNorm) {
    why << "accelerometer bias " << f.ba.norm() << " m/s^2 > " << kMaxAccBiasNorm;
  } else if (f.bg.norm() > kMaxGyroBiasNorm) {
    why << "gyroscope bias " << f.bg.norm() << " rad/s > " << kMaxGyroBiasNorm;
  } else if ((f.p - last_p_).norm() > widen * kMaxFramePositionJump) {
    why << "position jump " << (f.p - last_p_).norm() << " m";
  } else if (std::abs(f.p.z() - last_p_.z()) > widen * kMaxFrameHeightJump) {
    why << "height jump " << std::abs(f.p.z() - last_p_.z()) << " m";
  } else if (rotationAngleDeg(last_R_, f.R) > widen * kMaxFrameRotationJumpDeg) {
    why << "rotation jump " << rotationAngleDeg(last_R_, f.R) << " deg";
  }
  return why.str();
}

void Estimator::Impl::rejectOutliers() {
  std::set<int> outliers;
  const std::vector<CameraPose> cameras = window_.cameraPoses(R_bc_, t_bc_);
  for (const FeatureTrack& track : features_.tracks()) {
    if (!FeatureManager::isOptimizable(track) || track.depth_status != DepthStatus::kOk) continue;
    const Eigen::Vector3d world = worldPoint(track);
    double error_sum = 0.0;
    int count = 0;
    for (size_t k = 1; k < track.observations.size(); ++k) {
      const int frame = track.start_frame + static_cast<int>(k);
      if (frame > window_.newest()) break;
      const CameraPose& cam = cameras[frame];
      const Eigen::Vector3d in_camera = cam.R_wc.transpose() * (world - cam.p_wc);
      if (in_camera.z() <= 0.0) {
        error_sum += 1e6;
      } else {
        const Eigen::Vector2d predicted = in_camera.head<2>() / in_camera.z();
        error_sum += (predicted - track.observations[k].normalized.head<2>()).norm() *
                     params_.focal_length;
      }
      ++count;
    }
    if (count > 0 && error_sum / count > kOutlierReprojectionPx) outliers.insert(track.id);
  }
  if (!outliers.empty()) features_.removeOutliers(outliers);
}

void Estimator::Impl::slideWindow(bool marginalize_oldest) {
  if (!window_.full()) return;
  if (marginalize_oldest) {
    if (initialized_) {
      optimizer_.marginalizeOldest(window_, features_);
      for (const FeatureTrack& track : features_.tracks()) {
        if (track.start_frame == 0 && track.depth_status == DepthStatus::kOk) {
          marginalized_points_.push_back(worldPoint(track));
        }
      }
      const std::vector<CameraPose> cameras = window_.cameraPoses(R_bc_, t_bc_);
      window_.removeOldest();
      features_.removeOldestFrameShiftDepths(cameras[0], cameras[1]);
      collectKeyframe();
    } else {
      window_.removeOldest();
      features_.removeOldestFrame();
    }
  } else {
    if (initialized_) optimizer_.marginalizeSecondNewest(window_);
    window_.removeSecondNewest();
    features_.removeSecondNewestFrame(kWindowSize);
  }
}

void Estimator::Impl::collectKeyframe() {
  // The frame two before the newest is final: no later solve will move it much.
  const int index = window_.newest() - 1;
  if (index < 0) return;
  KeyframeOutput keyframe;
  keyframe.state = window_.frame(index);
  for (const FeatureTrack& track : features_.tracks()) {
    if (track.depth_status != DepthStatus::kOk || track.start_frame >= index ||
        !track.observedIn(index)) {
      continue;
    }
    KeyframePoint point;
    point.feature_id = track.id;
    point.world = worldPoint(track);
    const FeatureObservation& obs = track.observationIn(index);
    point.normalized = obs.normalized.head<2>();
    point.pixel = obs.pixel;
    keyframe.points.push_back(point);
  }
  new_keyframe_ = std::move(keyframe);
}

// --- public interface -------------------------------------------------------------------

Estimator::Estimator(const EstimatorParams& params) : impl_(std::make_unique<Impl>(params)) {}
Estimator::~Estimator() = default;

FrameReport Estimator::process(const SynchronizedMeasurement& m) {
  const double t = m.frame.timestamp + impl_->td_;
  if (!impl_->startedAtRestTakesOver(t)) return impl_->process(m);
  // Vision is late: the window started at rest becomes this estimator, with its parameters.
  const double rest_end = impl_->rest_pose_.restEnd();
  std::unique_ptr<Impl> started_at_rest = std::move(impl_->started_at_rest_);
  started_at_rest->params_ = impl_->params_;
  started_at_rest->optimizer_.setEstimateTimeOffset(impl_->params_.estimate_td);
  started_at_rest->visual_initialization_ = true;
  started_at_rest->on_solved_ = std::move(impl_->on_solved_);
  started_at_rest->pending_relocalization_ = impl_->pending_relocalization_;
  impl_ = std::move(started_at_rest);
  FrameReport report = impl_->process(m);
  if (report.outcome == FrameOutcome::kTracking) {
    report.outcome = FrameOutcome::kInitialized;
    std::ostringstream msg;
    msg.precision(3);
    msg << "initialized at rest: vision did not initialize within " << kRestPoseVisionWait
        << " s of the rest's end, the window started at rest takes over ("
        << t - rest_end << " s after the rest)";
    report.message = msg.str();
  }
  return report;
}
void Estimator::setSolvedCallback(SolvedCallback callback) {
  impl_->on_solved_ = std::move(callback);
}
void Estimator::reset() { impl_->reset(); }

void Estimator::restartTracks() {
  if (!impl_->initialized_) {
    impl_->reset();
    return;
  }
  impl_->features_.clear();
  impl_->pending_relocalization_.reset();
}
bool Estimator::initialized() const { return impl_->initialized_; }

bool Estimator::hasPose() const {
  return impl_->initialized_ || impl_->poseBeforeInitialization().has_value();
}

BodyState Estimator::latestState() const {
  if (!impl_->initialized_) {
    if (const auto pose = impl_->poseBeforeInitialization()) return pose->state;
  }
  if (impl_->window_.newest() < 0) return BodyState();
  return impl_->window_.frame(impl_->window_.newest());
}

std::optional<StateCovariance> Estimator::latestCovariance() const {
  if (impl_->initialized_) return impl_->latest_covariance_;
  if (const auto pose = impl_->poseBeforeInitialization()) return pose->covariance;
  return std::nullopt;
}

std::vector<BodyState> Estimator::windowStates() const {
  std::vector<BodyState> states;
  for (int i = 0; i <= impl_->window_.newest(); ++i) {
    states.push_back(impl_->window_.frame(i));
  }
  return states;
}

std::vector<Eigen::Vector3d> Estimator::windowPoints() const {
  std::vector<Eigen::Vector3d> points;
  if (!impl_->initialized_) return points;
  for (const FeatureTrack& track : impl_->features_.tracks()) {
    if (FeatureManager::isOptimizable(track) && track.depth_status == DepthStatus::kOk &&
        track.start_frame <= impl_->window_.newest()) {
      points.push_back(impl_->worldPoint(track));
    }
  }
  return points;
}

std::vector<Eigen::Vector3d> Estimator::marginalizedPoints() const {
  return impl_->marginalized_points_;
}

std::optional<KeyframeOutput> Estimator::newKeyframe() const { return impl_->new_keyframe_; }

void Estimator::setRelocalization(const RelocalizationRequest& request) {
  impl_->pending_relocalization_ = request;
}

std::optional<RelocalizationResult> Estimator::relocalization() const {
  return impl_->relocalization_result_;
}
Eigen::Matrix3d Estimator::extrinsicRotation() const { return impl_->R_bc_; }
Eigen::Vector3d Estimator::extrinsicTranslation() const { return impl_->t_bc_; }
double Estimator::timeOffset() const { return impl_->td_; }
const std::optional<AlignmentCandidate>& Estimator::lastAlignmentCandidate() const {
  return impl_->last_alignment_candidate_;
}
const EstimatorParams& Estimator::params() const { return impl_->params_; }

}  // namespace vins_estimator
