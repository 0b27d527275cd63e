// Parameters of the sliding-window estimator, loaded and validated in one place
// (loadEstimatorParams) from the VINS YAML config (e.g. config/euroc/euroc_config.yaml).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>

#include "vins_estimator/imu_noise.h"
#include "vins_estimator/measurement_buffer.h"

namespace camera_model {
class Camera;
}

namespace vins_estimator {

// Which minimizer solves the sliding window (config key `window_solver`). Both run the same
// trust-region dogleg with the inverse depths eliminated by the Schur complement.
enum class WindowSolver {
  kSchurDogleg,  // "schur_dogleg" (default): schur_dogleg_solver.h, specialized to the window
  kCeresDogleg,  // "ceres": Ceres DENSE_SCHUR + DOGLEG, the original's settings
};

enum class ExtrinsicMode {
  kFixed = 0,      // estimate_extrinsic: 0 — trust R_bc, t_bc
  kRefine = 1,     // estimate_extrinsic: 1 — optimize around the given R_bc, t_bc
  kCalibrate = 2,  // estimate_extrinsic: 2 — calibrate R_bc from rotations at start, t_bc = 0 guess
};

// Frame names of the outputs (optional keys, not in the original; the defaults are its names, so
// today's users see no change). With world_frame_id "odom" and a static body -> base_link
// transform the estimator is the odom -> base_link source of a REP 105 tf tree
// (vins_estimator/launch/euroc_rep105.launch).
struct OutputFrames {
  std::string world = "world";    // world_frame_id: header of every world-frame output, tf parent
  std::string body = "body";      // body_frame_id: the IMU, tf child of world
  std::string camera = "camera";  // camera_frame_id: tf child of body
  std::string odometry_child = "body";  // odometry_child_frame_id (default: body_frame_id)
  // odometry_twist_in_child_frame: 0 (default, the original's) gives the odometry's linear
  // velocity in the world frame; 1 in the child frame, as nav_msgs/Odometry defines the twist.
  bool twist_in_child_frame = false;
};

struct EstimatorParams {
  std::string config_file;  // where these came from (for messages)

  // Topics and output.
  std::string imu_topic;
  std::string output_path;  // folder; created when missing, always ends with '/'
  std::string result_csv;   // output_path + "vins_result_no_loop.csv"
  std::string extrinsic_csv;  // output_path + "extrinsic_parameter.csv"

  // Camera geometry needed by the estimator.
  int image_width = 0;
  int image_height = 0;
  double focal_length = 460.0;  // virtual focal length of the normalized-plane weighting (px)
  // lens_weighting (optional; default 1 for KANNALA_BRANDT, MEI and SCARAMUZZA, 0 for PINHOLE):
  // the visual residuals weighted per ray by how the lens resolves it (factor/lens_resolution.h)
  // instead of uniformly at focal_length. Set: the config's camera model; null: uniform.
  std::shared_ptr<const camera_model::Camera> weighting_lens;

  // Camera-IMU extrinsic (camera frame -> body frame).
  ExtrinsicMode extrinsic_mode = ExtrinsicMode::kFixed;
  Eigen::Matrix3d R_bc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_bc = Eigen::Vector3d::Zero();

  // Solver.
  double max_solver_time = 0.04;  // s
  int max_num_iterations = 8;
  WindowSolver window_solver = WindowSolver::kSchurDogleg;
  double keyframe_parallax_px = 10.0;  // in pixels at focal_length
  double minParallaxNormalized() const { return keyframe_parallax_px / focal_length; }

  // IMU noise.
  double acc_n = 0.08, gyr_n = 0.004, acc_w = 4e-5, gyr_w = 2e-6;
  ImuNoise imuNoise() const { return ImuNoise{acc_n, gyr_n, acc_w, gyr_w}; }
  double g_norm = 9.81;
  // IMU measurement range (optional keys imu_acc_range, imu_gyr_range, not in the original):
  // samples beyond it are dropped as faulty and bridged.
  ImuInputLimits imu_limits;

  // Time offset and rolling shutter.
  bool estimate_td = false;
  double td = 0.0;                 // s: image stamp + td = image time on the IMU clock
  bool rolling_shutter = false;
  double rolling_shutter_tr = 0.0;  // s, read-out time of a frame

  // static_initialization (optional, default 0): rest detection (initial/standstill.h). A start
  // at rest initializes from the IMU alone (velocity zero, tilt from gravity, gyro bias from the
  // mean rate) after static_initialization_duration seconds at rest, and frames at rest get
  // zero-velocity constraints. 0 waits for motion and the visual SfM, as the original. Off by
  // default until it is no less accurate than the SfM start (docs/benchmarks.md).
  bool static_initialization = false;
  double static_initialization_duration = 0.3;  // s
  // publish_rest_pose (optional, default 1; ignored with static_initialization): before the first
  // initialization a start at rest publishes its pose (world origin, yaw zero, tilt from gravity,
  // initial/rest_start_pose.h) from static_initialization_duration seconds at rest, then, once it
  // moves, the state of a window started at rest kept alongside; vision initializes at the motion
  // as with 0 and continues that trajectory (if it has not 2.5 s after the rest, the window
  // started at rest takes over). 0 publishes nothing before initialization, as the original.
  bool publish_rest_pose = true;
  // initialization_trail_span (optional, default 2 s; 0 = the window alone, as the original):
  // when one window leaves the scale poorly observable, the visual-inertial alignment is tried
  // again over the frames earlier attempts reconstructed up to this span before the window
  // (initial/sfm_trail.h).
  double initialization_trail_span = 2.0;
  // bias_instability_adaptation (optional, default 1; 0 = the configured walk throughout, as the
  // original): once 40 s of tracking are behind, the bias random walk (acc_w, gyr_w) is scaled
  // up to how fast the estimated biases actually wander (bias_instability.h), at most 4x.
  bool bias_instability_adaptation = true;

  OutputFrames frames;
  // publish_covariance (optional, default 1): the odometry's covariance, from the window after
  // each solve (~0.9 ms per frame on the development VM); 0 publishes it as unknown (1e6). The
  // offline runner computes it only for --covariance-log.
  bool publish_covariance = true;

  // Visualization (visualize_imu_forward is the pose graph's: pose_graph_params.h).
  double visualize_camera_size = 0.4;

  // Run-time options (not config keys). A wall-clock solver budget makes results depend on the
  // machine's load: offline runs turn it off so two runs give identical trajectories.
  bool use_solver_time_limit = true;
  int solver_threads = 1;
};

// Reads and validates every estimator key of `config_file`; creates output_path when missing.
// Throws camera_model::ConfigError naming the key and the file on any missing, malformed or
// out-of-range value, or when output_path cannot be created or written.
EstimatorParams loadEstimatorParams(const std::string& config_file);

// One line for the logs: how the visual residuals are weighted (lens_weighting).
std::string visualWeightingDescription(const EstimatorParams& params);

}  // namespace vins_estimator
