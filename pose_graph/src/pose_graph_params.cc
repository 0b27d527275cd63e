#include "pose_graph/pose_graph_params.h"

#include <camera_model/config_file.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace pose_graph {

namespace {

// Makes sure `folder` exists and a file can be created in it.
void prepareFolder(const camera_model::ConfigFile& cfg, const std::string& key,
                   const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec || !fs::is_directory(folder)) {
    cfg.fail(key, "cannot create folder '" + folder + "' (" + ec.message() + ")");
  }
  const fs::path probe = fs::path(folder) / ".vins_write_test";
  {
    std::ofstream out(probe);
    if (!out.good()) cfg.fail(key, "folder '" + folder + "' is not writable");
  }
  fs::remove(probe, ec);
}

std::string folderKey(const camera_model::ConfigFile& cfg, const std::string& key) {
  std::string folder = cfg.getString(key);
  if (folder.empty()) cfg.fail(key, "must not be empty");
  if (folder.back() != '/') folder += '/';
  return folder;
}

[[noreturn]] void failNodeParam(const std::string& name, const std::string& message) {
  throw camera_model::ConfigError("pose_graph node: private parameter '" + name + "': " +
                                  message);
}

}  // namespace

PoseGraphParams loadPoseGraphParams(const std::string& config_file) {
  const camera_model::ConfigFile cfg(config_file);
  PoseGraphParams p;
  p.config_file = config_file;

  p.loop_closure = cfg.getBool("loop_closure");
  p.load_previous_pose_graph = cfg.getBool("load_previous_pose_graph");
  p.fast_relocalization = cfg.getBool("fast_relocalization");
  p.pose_graph_save_path = folderKey(cfg, "pose_graph_save_path");
  if (p.load_previous_pose_graph && !std::filesystem::is_directory(p.pose_graph_save_path)) {
    cfg.fail("pose_graph_save_path", "folder '" + p.pose_graph_save_path +
                                         "' does not exist (load_previous_pose_graph is 1)");
  }
  // Optional (not in the original's configs): periodic map saves of the node.
  if (cfg.has("pose_graph_autosave_period")) {
    p.autosave_period = cfg.getDoubleInRange("pose_graph_autosave_period", 0.0, 86400.0);
  }
  p.output_path = folderKey(cfg, "output_path");
  prepareFolder(cfg, "output_path", p.output_path);
  p.result_csv = p.output_path + "vins_result_loop.csv";

  p.save_image = cfg.getBool("save_image");
  p.visualize_imu_forward = cfg.getBool("visualize_imu_forward", false);
  p.visualize_camera_size = cfg.getDoubleInRange("visualize_camera_size", 0.0, 100.0);
  p.image_topic = cfg.getString("image_topic");
  if (p.image_topic.empty()) cfg.fail("image_topic", "must not be empty");
  p.odom_frame_id = cfg.getFrameId("world_frame_id", p.odom_frame_id);
  p.map_frame_id = cfg.getFrameId("map_frame_id", p.odom_frame_id);
  p.twist_in_child_frame = cfg.getBool("odometry_twist_in_child_frame", false);

  p.camera = camera_model::loadCameraFromYaml(config_file);

  // estimate_extrinsic 2 calibrates the rotation online: the matrices are not needed then.
  const bool calibrating = cfg.getInt("estimate_extrinsic", 0) == 2;
  if (!calibrating || cfg.has("extrinsicRotation")) {
    const Eigen::Matrix3d R = cfg.getMatrix("extrinsicRotation", 3, 3);
    const double orthogonality_error = (R * R.transpose() - Eigen::Matrix3d::Identity()).norm();
    if (orthogonality_error > 1e-3 || R.determinant() < 0.0) {
      cfg.fail("extrinsicRotation", "not a rotation matrix (|R R^T - I| = " +
                                        std::to_string(orthogonality_error) + ")");
    }
    p.R_bc = Eigen::Quaterniond(R).normalized().toRotationMatrix();
    p.t_bc = cfg.getMatrix("extrinsicTranslation", 3, 1);
  }
  return p;
}

void applyNodeParams(const std::string& vins_folder, int skip_cnt, double skip_dis,
                     double visualization_shift_x, double visualization_shift_y,
                     PoseGraphParams* params) {
  if (vins_folder.empty()) failNodeParam("vins_folder", "must not be empty");
  if (skip_cnt < 0) failNodeParam("skip_cnt", "must be >= 0, got " + std::to_string(skip_cnt));
  if (!std::isfinite(skip_dis) || skip_dis < 0.0) {
    failNodeParam("skip_dis", "must be a finite distance >= 0, got " + std::to_string(skip_dis));
  }
  if (!std::isfinite(visualization_shift_x)) failNodeParam("visualization_shift_x", "not finite");
  if (!std::isfinite(visualization_shift_y)) failNodeParam("visualization_shift_y", "not finite");
  std::string folder = vins_folder;
  if (folder.back() != '/') folder += '/';
  // The launch files pass the repository root (config/..); the original's layout has
  // support_files next to the config folder's parent: accept both.
  params->support_files_path.clear();
  for (const std::string& candidate : {folder + "support_files/", folder + "../support_files/"}) {
    if (std::filesystem::is_directory(candidate)) {
      params->support_files_path = candidate;
      break;
    }
  }
  if (params->support_files_path.empty()) {
    failNodeParam("vins_folder", "no support_files folder in or next to '" + vins_folder + "'");
  }
  params->vins_folder = folder;
  params->skip_cnt = skip_cnt;
  params->skip_dis = skip_dis;
  params->visualization_shift_x = visualization_shift_x;
  params->visualization_shift_y = visualization_shift_y;
}

}  // namespace pose_graph
