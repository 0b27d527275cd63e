#include "vins_estimator/estimator_params.h"

#include <camera_model/camera.h>
#include <camera_model/config_file.h>

#include <filesystem>
#include <fstream>
#include <system_error>

namespace vins_estimator {

namespace {

// Makes sure `folder` exists and a file can be created in it.
void prepareOutputFolder(const camera_model::ConfigFile& cfg, const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec || !fs::is_directory(folder)) {
    cfg.fail("output_path", "cannot create folder '" + folder + "' (" + ec.message() + ")");
  }
  const fs::path probe = fs::path(folder) / ".vins_write_test";
  {
    std::ofstream out(probe);
    if (!out.good()) cfg.fail("output_path", "folder '" + folder + "' is not writable");
  }
  fs::remove(probe, ec);
}

Eigen::Matrix3d orthonormalized(const Eigen::Matrix3d& R) {
  return Eigen::Quaterniond(R).normalized().toRotationMatrix();
}

}  // namespace

EstimatorParams loadEstimatorParams(const std::string& config_file) {
  const camera_model::ConfigFile cfg(config_file);
  EstimatorParams p;
  p.config_file = config_file;

  p.imu_topic = cfg.getString("imu_topic");
  if (p.imu_topic.empty()) cfg.fail("imu_topic", "must not be empty");
  p.output_path = cfg.getString("output_path");
  if (p.output_path.empty()) cfg.fail("output_path", "must not be empty");
  if (p.output_path.back() != '/') p.output_path += '/';
  prepareOutputFolder(cfg, p.output_path);
  p.result_csv = p.output_path + "vins_result_no_loop.csv";
  p.extrinsic_csv = p.output_path + "extrinsic_parameter.csv";

  p.image_width = cfg.getIntInRange("image_width", 1, 100000);
  p.image_height = cfg.getIntInRange("image_height", 1, 100000);
  // Not a key of the original. A pinhole's image is the normalized plane up to its distortion,
  // and the uniform weight measured as accurate (docs/benchmarks.md): only wide lenses get the
  // per-ray weight by default.
  {
    camera_model::CameraPtr lens = camera_model::loadCameraFromYaml(config_file);
    const bool pinhole = lens->modelType() == camera_model::ModelType::kPinhole;
    if (cfg.getBool("lens_weighting", !pinhole)) p.weighting_lens = std::move(lens);
  }

  p.extrinsic_mode = static_cast<ExtrinsicMode>(cfg.getIntInRange("estimate_extrinsic", 0, 2));
  if (p.extrinsic_mode != ExtrinsicMode::kCalibrate) {
    const Eigen::Matrix3d R = cfg.getMatrix("extrinsicRotation", 3, 3);
    const double orthogonality_error = (R * R.transpose() - Eigen::Matrix3d::Identity()).norm();
    if (orthogonality_error > 1e-3 || R.determinant() < 0.0) {
      cfg.fail("extrinsicRotation", "not a rotation matrix (|R R^T - I| = " +
                                        std::to_string(orthogonality_error) + ")");
    }
    p.R_bc = orthonormalized(R);
    p.t_bc = cfg.getMatrix("extrinsicTranslation", 3, 1);
  }

  p.max_solver_time = cfg.getDoubleInRange("max_solver_time", 1e-4, 10.0);
  p.max_num_iterations = cfg.getIntInRange("max_num_iterations", 1, 1000);
  // Not a key of the original: which minimizer solves the window (the same dogleg either way).
  const std::string solver = cfg.getString("window_solver", "schur_dogleg");
  if (solver == "schur_dogleg") {
    p.window_solver = WindowSolver::kSchurDogleg;
  } else if (solver == "ceres") {
    p.window_solver = WindowSolver::kCeresDogleg;
  } else {
    cfg.fail("window_solver", "must be \"schur_dogleg\" or \"ceres\", not \"" + solver + "\"");
  }
  p.keyframe_parallax_px = cfg.getDoubleInRange("keyframe_parallax", 0.1, 1000.0);

  p.acc_n = cfg.getDoubleInRange("acc_n", 1e-9, 100.0);
  p.gyr_n = cfg.getDoubleInRange("gyr_n", 1e-9, 100.0);
  p.acc_w = cfg.getDoubleInRange("acc_w", 1e-12, 100.0);
  p.gyr_w = cfg.getDoubleInRange("gyr_w", 1e-12, 100.0);
  p.g_norm = cfg.getDoubleInRange("g_norm", 9.0, 10.5);
  // Optional (not in the original): the IMU's measurement range per axis. The defaults (16 g,
  // 2000 deg/s) are the largest ranges common MEMS IMUs offer, so no real sample is refused.
  p.imu_limits.acc_range = cfg.getDouble("imu_acc_range", p.imu_limits.acc_range);
  if (!(p.imu_limits.acc_range >= 2.0 * p.g_norm && p.imu_limits.acc_range <= 1e4)) {
    cfg.fail("imu_acc_range", "must be between 2 g_norm and 1e4 m/s^2");
  }
  p.imu_limits.gyr_range = cfg.getDouble("imu_gyr_range", p.imu_limits.gyr_range);
  if (!(p.imu_limits.gyr_range >= 1.0 && p.imu_limits.gyr_range <= 1e3)) {
    cfg.fail("imu_gyr_range", "must be between 1 and 1e3 rad/s");
  }

  p.estimate_td = cfg.getBool("estimate_td");
  p.td = cfg.getDoubleInRange("td", -1.0, 1.0);
  p.rolling_shutter = cfg.getBool("rolling_shutter");
  p.rolling_shutter_tr = p.rolling_shutter ? cfg.getDoubleInRange("rolling_shutter_tr", 0.0, 1.0)
                                           : cfg.getDouble("rolling_shutter_tr", 0.0);

  p.static_initialization = cfg.getBool("static_initialization", p.static_initialization);
  p.static_initialization_duration = cfg.getDouble("static_initialization_duration",
                                                   p.static_initialization_duration);
  if (!(p.static_initialization_duration >= 0.1 && p.static_initialization_duration <= 10.0)) {
    cfg.fail("static_initialization_duration", "must be between 0.1 and 10 s");
  }
  p.publish_rest_pose = cfg.getBool("publish_rest_pose", p.publish_rest_pose);
  p.initialization_trail_span =
      cfg.getDouble("initialization_trail_span", p.initialization_trail_span);
  if (!(p.initialization_trail_span >= 0.0 && p.initialization_trail_span <= 10.0)) {
    cfg.fail("initialization_trail_span", "must be between 0 and 10 s");
  }
  p.bias_instability_adaptation =
      cfg.getBool("bias_instability_adaptation", p.bias_instability_adaptation);

  p.frames.world = cfg.getFrameId("world_frame_id", p.frames.world);
  p.frames.body = cfg.getFrameId("body_frame_id", p.frames.body);
  p.frames.camera = cfg.getFrameId("camera_frame_id", p.frames.camera);
  p.frames.odometry_child = cfg.getFrameId("odometry_child_frame_id", p.frames.body);
  if (p.frames.world == p.frames.body || p.frames.world == p.frames.camera ||
      p.frames.body == p.frames.camera) {
    cfg.fail("world_frame_id", "world_frame_id, body_frame_id and camera_frame_id must differ");
  }
  p.frames.twist_in_child_frame = cfg.getBool("odometry_twist_in_child_frame", false);
  p.publish_covariance = cfg.getBool("publish_covariance", true);

  p.visualize_camera_size = cfg.getDoubleInRange("visualize_camera_size", 0.0, 100.0);
  return p;
}

std::string visualWeightingDescription(const EstimatorParams& params) {
  if (params.weighting_lens == nullptr) {
    return "visual residuals weighted uniformly at the " +
           std::to_string(static_cast<int>(params.focal_length)) +
           " px virtual focal length (lens_weighting: 0)";
  }
  return "visual residuals weighted per ray through the " +
         camera_model::modelTypeToString(params.weighting_lens->modelType()) +
         " lens (lens_weighting: 1)";
}

}  // namespace vins_estimator
