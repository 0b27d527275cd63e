// Parameters of the pose graph, loaded and validated in one place (loadPoseGraphParams) from
// the VINS YAML config (e.g. config/euroc/euroc_config.yaml); the node-private parameters are
// validated by applyNodeParams.
#pragma once

#include <camera_model/camera.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>

namespace pose_graph {

struct PoseGraphParams {
  std::string config_file;  // where these came from (for messages)

  // Config keys.
  bool loop_closure = true;
  bool load_previous_pose_graph = false;
  bool fast_relocalization = false;
  std::string pose_graph_save_path;  // folder, always ends with '/'
  double autosave_period = 0.0;      // s; the node saves the map this often (optional; 0: off)
  std::string output_path;           // folder, created when missing, always ends with '/'
  std::string result_csv;            // output_path + "vins_result_loop.csv"
  bool save_image = true;            // keep keyframe images (for match images)
  bool visualize_imu_forward = false;
  double visualize_camera_size = 0.4;
  std::string image_topic;
  // Frames (optional keys, shared with the estimator's config; the defaults are the original's
  // single "world"). odom_frame_id is the estimator's world_frame_id: the frame of the odometry it
  // sends. map_frame_id is the loop-corrected frame of this node's outputs; when it differs from
  // odom_frame_id, the node broadcasts the map -> odom transform (the drift correction), as
  // REP 105 has a global localization source do.
  std::string odom_frame_id = "world";
  std::string map_frame_id = "world";
  bool twist_in_child_frame = false;  // odometry_twist_in_child_frame: the odometry's twist frame
  camera_model::CameraConstPtr camera;
  // Camera-IMU extrinsic (camera -> body); the node follows /vins_estimator/extrinsic later.
  Eigen::Matrix3d R_bc = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_bc = Eigen::Vector3d::Zero();

  // Node-private parameters (applyNodeParams).
  std::string vins_folder;         // the repository's config folder parent
  std::string support_files_path;  // vins_folder/support_files/ or vins_folder/../support_files/
  int skip_cnt = 0;                // use every (skip_cnt + 1)-th keyframe
  double skip_dis = 0.0;           // m: skip keyframes closer than this to the last one used
  double visualization_shift_x = 0.0;  // m: display offset of the paths
  double visualization_shift_y = 0.0;
};

// Reads and validates the pose graph's keys of `config_file`; creates output_path when missing.
// Throws camera_model::ConfigError naming the key and the file on any missing, malformed or
// out-of-range value, or when output_path cannot be created or written.
PoseGraphParams loadPoseGraphParams(const std::string& config_file);

// Validates and stores the node-private parameters. Throws camera_model::ConfigError naming the
// parameter (negative skip_cnt / skip_dis, non-finite shifts, a vins_folder without support_files).
void applyNodeParams(const std::string& vins_folder, int skip_cnt, double skip_dis,
                     double visualization_shift_x, double visualization_shift_y,
                     PoseGraphParams* params);

}  // namespace pose_graph
