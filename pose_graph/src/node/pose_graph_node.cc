// ROS node `pose_graph` (executable pose_graph_node): the estimator's keyframes in, loop closure
// and the 4-DOF pose graph, corrected trajectory and odometry out. Callbacks convert and buffer;
// one thread pairs keyframe poses with their points and images and runs place recognition; the
// BackgroundOptimizer solves the graph after each loop (the original's two threads). The map
// services (~save_map, ~load_map, ~reset) and the optional autosave run on threads of their own,
// so a save never holds up odometry or keyframes.
#include <camera_model/config_file.h>
#include <cv_bridge/cv_bridge.h>
#include <pose_graph/LoadMap.h>
#include <pose_graph/SaveMap.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "node/keyframe_matcher.h"
#include "node/message_conversion.h"
#include "pose_graph/background_optimizer.h"
#include "pose_graph/bow_loop_source.h"
#include "pose_graph/loop_closure.h"
#include "pose_graph/pose_graph_files.h"
#include "pose_graph/pose_graph_params.h"
#include "vins_estimator/odometry_covariance.h"
#include "vins_estimator/ros_io/markers.h"

namespace pose_graph {
namespace {

using Matcher = ros_io::KeyframeMatcher<nav_msgs::OdometryConstPtr, sensor_msgs::PointCloudConstPtr,
                                        sensor_msgs::ImageConstPtr>;
constexpr int kMaxSequencePaths = 9;  // path_1 .. path_9, as the original
constexpr size_t kKeyOdometryCount = 10;
constexpr size_t kMaxBufferedImages = 400;  // 20 s of a 20 Hz camera

std::unique_ptr<LoopSource> makeLoopSource(const PoseGraphParams& params) {
  if (!params.loop_closure) return nullptr;
  return std::make_unique<BowLoopSource>(params);
}

class PoseGraphNode {
 public:
  PoseGraphNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const PoseGraphParams& params)
      : params_(params),
        shift_(params.visualization_shift_x, params.visualization_shift_y, 0.0),
        R_bc_(params.R_bc),
        t_bc_(params.t_bc),
        closure_(params, &graph_, makeLoopSource(params)),
        matcher_(kMaxBufferedImages, /*poses_only=*/!params.loop_closure) {
    if (params.load_previous_pose_graph) {
      try {
        closure_.loadPrevious();
        ROS_INFO("pose_graph: loaded a map of %zu keyframes from %s", graph_.size(),
                 params.pose_graph_save_path.c_str());
      } catch (const PoseGraphFileError& e) {
        ROS_ERROR("pose_graph: no map loaded, starting with an empty one: %s", e.what());
      }
    }
    optimizer_ = std::make_unique<BackgroundOptimizer>(
        &graph_, [this](const OptimizationReport& report) { onOptimized(report); });

    pg_path_pub_ = private_nh.advertise<nav_msgs::Path>("pose_graph_path", 1000);
    base_path_pub_ = private_nh.advertise<nav_msgs::Path>("base_path", 1000);
    no_loop_path_pub_ = private_nh.advertise<nav_msgs::Path>("no_loop_path", 1000);
    for (int i = 1; i <= kMaxSequencePaths; ++i) {
      path_pubs_.push_back(private_nh.advertise<nav_msgs::Path>("path_" + std::to_string(i), 1000));
    }
    match_points_pub_ = private_nh.advertise<sensor_msgs::PointCloud>("match_points", 100);
    match_image_pub_ = private_nh.advertise<sensor_msgs::Image>("match_image", 10);
    graph_markers_pub_ = private_nh.advertise<visualization_msgs::MarkerArray>("pose_graph", 100);
    camera_pub_ = private_nh.advertise<visualization_msgs::MarkerArray>("camera_pose_visual", 100);
    key_odometry_pub_ = private_nh.advertise<visualization_msgs::Marker>("key_odometrys", 100);
    odometry_pub_ = private_nh.advertise<nav_msgs::Odometry>("odometry_rect", 1000);

    subs_.push_back(nh.subscribe("/vins_estimator/keyframe_pose", 2000, &PoseGraphNode::onPose, this));
    // Without loop closure the graph is the keyframe poses alone: not receiving the images
    // (20 Hz, 360 kB each) and points is most of what makes the idle node cheap.
    if (params.loop_closure) {
      subs_.push_back(
          nh.subscribe("/vins_estimator/keyframe_point", 2000, &PoseGraphNode::onPoints, this));
      subs_.push_back(nh.subscribe(params.image_topic, 2000, &PoseGraphNode::onImage, this));
    }
    subs_.push_back(nh.subscribe("/vins_estimator/odometry", 2000, &PoseGraphNode::onOdometry, this));
    if (params.visualize_imu_forward) {  // 200 Hz messages only their camera marker needs
      subs_.push_back(
          nh.subscribe("/vins_estimator/imu_propagate", 2000, &PoseGraphNode::onPropagated, this));
    }
    subs_.push_back(
        nh.subscribe("/vins_estimator/extrinsic", 2000, &PoseGraphNode::onExtrinsic, this));
    subs_.push_back(nh.subscribe("/vins_estimator/relo_relative_pose", 2000,
                                 &PoseGraphNode::onReloRelativePose, this));
    worker_ = std::thread(&PoseGraphNode::work, this);

    // The services have their own queue and thread: a save or load takes its time there.
    ros::NodeHandle service_nh(private_nh);
    service_nh.setCallbackQueue(&service_queue_);
    services_.push_back(service_nh.advertiseService("save_map", &PoseGraphNode::onSaveMap, this));
    services_.push_back(service_nh.advertiseService("load_map", &PoseGraphNode::onLoadMap, this));
    services_.push_back(service_nh.advertiseService("reset", &PoseGraphNode::onReset, this));
    service_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &service_queue_);
    service_spinner_->start();
    if (params.autosave_period > 0.0) {
      autosaver_ = std::thread(&PoseGraphNode::autosave, this);
      ROS_INFO("pose_graph: saving the map to %s every %.0f s", params.pose_graph_save_path.c_str(),
               params.autosave_period);
    }
    ROS_INFO("pose_graph: loop closure %s, images on %s; writing %s",
             params.loop_closure ? "on" : "off", params.image_topic.c_str(),
             params.result_csv.c_str());
  }

  ~PoseGraphNode() {
    service_spinner_->stop();
    {
      std::lock_guard<std::mutex> lock(matcher_mutex_);
      stopping_ = true;
    }
    matcher_cv_.notify_one();
    worker_.join();
    {
      std::lock_guard<std::mutex> lock(autosave_mutex_);
      autosave_stopping_ = true;
    }
    autosave_cv_.notify_one();
    if (autosaver_.joinable()) autosaver_.join();
    optimizer_->waitUntilIdle();
    optimizer_.reset();
    publishGraph();
    if (graph_.size() > 0) {
      std::string message;
      saveMap(params_.pose_graph_save_path, &message);
    }
  }

 private:
  // ---- map services and autosave (their own threads) ----
  // One save at a time; logs and returns what happened.
  bool saveMap(const std::string& folder, std::string* message, size_t* keyframes = nullptr) {
    std::lock_guard<std::mutex> lock(save_mutex_);
    try {
      const size_t saved = closure_.saveMap(folder);
      if (keyframes) *keyframes = saved;
      *message = "saved a map of " + std::to_string(saved) + " keyframes to " + folder;
      ROS_INFO("pose_graph: %s", message->c_str());
      return true;
    } catch (const std::exception& e) {
      *message = std::string("saving the map failed: ") + e.what();
      ROS_ERROR("pose_graph: %s", message->c_str());
      return false;
    }
  }

  bool onSaveMap(pose_graph::SaveMap::Request& request, pose_graph::SaveMap::Response& response) {
    size_t keyframes = 0;
    response.success = saveMap(request.path.empty() ? params_.pose_graph_save_path : request.path,
                               &response.message, &keyframes);
    response.keyframes = static_cast<uint32_t>(keyframes);
    return true;
  }

  bool onLoadMap(pose_graph::LoadMap::Request& request, pose_graph::LoadMap::Response& response) {
    try {
      if (request.path.empty()) throw PoseGraphFileError("no map folder given");
      const size_t loaded = closure_.loadMap(request.path);
      response.success = true;
      response.keyframes = static_cast<uint32_t>(loaded);
      response.message = "loaded a map of " + std::to_string(loaded) + " keyframes from " +
                         request.path;
      ROS_INFO("pose_graph: %s", response.message.c_str());
    } catch (const std::exception& e) {
      response.success = false;
      response.message = std::string("map not loaded, the graph is unchanged: ") + e.what();
      ROS_ERROR("pose_graph: %s", response.message.c_str());
    }
    publishGraph();
    return true;
  }

  bool onReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
    closure_.resetSession();
    response.success = true;
    response.message = "session dropped; " + std::to_string(graph_.size()) +
                       " keyframes of the base map kept";
    ROS_INFO("pose_graph: %s", response.message.c_str());
    publishGraph();
    return true;
  }

  void autosave() {
    const auto period = std::chrono::duration<double>(params_.autosave_period);
    std::unique_lock<std::mutex> lock(autosave_mutex_);
    while (!autosave_cv_.wait_for(lock, period, [this] { return autosave_stopping_; })) {
      if (graph_.size() == 0) continue;
      std::string message;
      saveMap(params_.pose_graph_save_path, &message);
    }
  }

  // ---- callbacks (spinner thread): buffer ----
  void onPose(const nav_msgs::OdometryConstPtr& msg) {
    buffer([&](Matcher& m) { m.addPose(ros_io::toNanoseconds(msg->header.stamp), msg); });
  }
  void onPoints(const sensor_msgs::PointCloudConstPtr& msg) {
    buffer([&](Matcher& m) { m.addPoints(ros_io::toNanoseconds(msg->header.stamp), msg); });
  }
  void onImage(const sensor_msgs::ImageConstPtr& msg) {
    buffer([&](Matcher& m) { m.addImage(ros_io::toNanoseconds(msg->header.stamp), msg); });
  }
  template <typename F>
  void buffer(F&& add) {
    {
      std::lock_guard<std::mutex> lock(matcher_mutex_);
      add(matcher_);
    }
    matcher_cv_.notify_one();
  }

  void onOdometry(const nav_msgs::OdometryConstPtr& msg) {
    Eigen::Vector3d p_vio, p;
    Eigen::Quaterniond q_vio, q;
    std::string error;
    if (!ros_io::poseFromOdometry(*msg, &p_vio, &q_vio, &error)) {
      ROS_WARN_THROTTLE(1.0, "pose_graph: odometry skipped: %s", error.c_str());
      return;
    }
    graph_.correct(p_vio, q_vio, &p, &q);
    odometry_pub_.publish(ros_io::correctedOdometry(*msg, p, q, q_vio, params_.map_frame_id,
                                                    params_.twist_in_child_frame));
    if (params_.map_frame_id != params_.odom_frame_id) publishMapToOdom(p, q, p_vio, q_vio, *msg);
    const auto [p_cam, q_cam] = cameraPose(p, q);
    if (!params_.visualize_imu_forward) publishCamera(p_cam, q_cam, msg->header.stamp);
    key_odometry_.push_back(p_cam + shift_);
    if (key_odometry_.size() > kKeyOdometryCount) key_odometry_.pop_front();
    key_odometry_pub_.publish(vins_estimator::ros_io::sphereListMarker(
        std::vector<Eigen::Vector3d>(key_odometry_.begin(), key_odometry_.end()), "key_odometrys",
        0.1, msg->header.stamp, params_.map_frame_id));
  }

  // map -> odom: the correction taking the VIO pose to the corrected one (p = R p_vio + t).
  void publishMapToOdom(const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                        const Eigen::Vector3d& p_vio, const Eigen::Quaterniond& q_vio,
                        const nav_msgs::Odometry& msg) {
    const Eigen::Quaterniond rotation = (q * q_vio.conjugate()).normalized();
    tf_broadcaster_.sendTransform(
        vins_estimator::ros_io::transformMsg(p - rotation * p_vio, rotation, msg.header.stamp,
                                             params_.map_frame_id, params_.odom_frame_id));
  }

  void onPropagated(const nav_msgs::OdometryConstPtr& msg) {
    // Before initialization imu_propagate is attitude only: no position to draw.
    if (msg->pose.covariance[0] >= vins_estimator::kUnknownVariance) return;
    Eigen::Vector3d p_vio, p;
    Eigen::Quaterniond q_vio, q;
    std::string error;
    if (!ros_io::poseFromOdometry(*msg, &p_vio, &q_vio, &error)) return;
    graph_.correct(p_vio, q_vio, &p, &q);
    const auto [p_cam, q_cam] = cameraPose(p, q);
    publishCamera(p_cam, q_cam, msg->header.stamp);
  }

  // The loop-corrected camera (camera_pose_visual), orange to tell it from the estimator's.
  void publishCamera(const Eigen::Vector3d& p_cam, const Eigen::Quaterniond& q_cam,
                     const ros::Time& stamp) {
    vins_estimator::ros_io::FrustumStyle style;
    style.size = params_.visualize_camera_size;
    if (params_.camera && params_.camera->imageHeight() > 0) {
      style.aspect = static_cast<double>(params_.camera->imageWidth()) / params_.camera->imageHeight();
    }
    style.r = 1.0f;
    style.g = 0.6f;
    camera_pub_.publish(
        vins_estimator::ros_io::cameraFrustumMarkers(p_cam + shift_, q_cam, style, stamp,
                                                     params_.map_frame_id));
  }

  void onExtrinsic(const nav_msgs::OdometryConstPtr& msg) {
    Eigen::Vector3d t;
    Eigen::Quaterniond q;
    std::string error;
    if (!ros_io::poseFromOdometry(*msg, &t, &q, &error)) {
      ROS_WARN_THROTTLE(1.0, "pose_graph: extrinsic skipped: %s", error.c_str());
      return;
    }
    {
      std::lock_guard<std::mutex> lock(extrinsic_mutex_);
      R_bc_ = q.toRotationMatrix();
      t_bc_ = t;
    }
    closure_.setExtrinsic(q.toRotationMatrix(), t);
  }

  void onReloRelativePose(const nav_msgs::OdometryConstPtr& msg) {
    ros_io::LoopUpdate update;
    std::string error;
    if (!ros_io::loopUpdateFromMsg(*msg, &update, &error) ||
        !graph_.updateLoop(update.index, update.relative_t, update.relative_q,
                           update.relative_yaw, &error)) {
      ROS_WARN_THROTTLE(1.0, "pose_graph: relocalization result skipped: %s", error.c_str());
      return;
    }
    optimizer_->requestOptimization();
  }

  std::pair<Eigen::Vector3d, Eigen::Quaterniond> cameraPose(const Eigen::Vector3d& p,
                                                           const Eigen::Quaterniond& q) {
    std::lock_guard<std::mutex> lock(extrinsic_mutex_);
    return {p + q * t_bc_, (q * Eigen::Quaterniond(R_bc_)).normalized()};
  }

  // ---- worker thread: keyframes into the graph ----
  void work() {
    for (;;) {
      Matcher::Match match;
      std::vector<std::string> problems;
      bool have = false;
      {
        std::unique_lock<std::mutex> lock(matcher_mutex_);
        matcher_cv_.wait(lock, [&] {
          if (stopping_) return true;
          have = matcher_.next(&match, &problems);
          return have || !problems.empty();
        });
        if (stopping_) return;
      }
      for (const std::string& problem : problems) ROS_WARN("pose_graph: %s", problem.c_str());
      if (!have) continue;
      try {
        process(match);
      } catch (const std::exception& e) {
        ROS_ERROR("pose_graph: keyframe at %.3f s skipped: %s", match.stamp_ns * 1e-9, e.what());
      }
    }
  }

  void process(const Matcher::Match& match) {
    KeyframeInput input;
    std::string error;
    const bool converted =
        params_.loop_closure
            ? ros_io::keyframeInputFromMsgs(*match.pose, *match.points, *match.image, &input,
                                            &error)
            : ros_io::poseFromOdometry(*match.pose, &input.p_vio, &input.q_vio, &error);
    input.timestamp = match.pose->header.stamp.toSec();
    if (!converted) {
      ROS_WARN("pose_graph: keyframe at %.3f s skipped: %s", match.stamp_ns * 1e-9, error.c_str());
      return;
    }
    const KeyframeOutcome outcome = closure_.addKeyframe(match.stamp_ns, input);
    if (!outcome.added) return;
    if (!outcome.loop_refused.empty()) {
      ROS_INFO("pose_graph: loop of keyframe %d refused: %s", outcome.index,
               outcome.loop_refused.c_str());
    }
    if (outcome.loop) {
      const LoopConstraint& loop = *outcome.loop;
      ROS_INFO("pose_graph: loop %d -> %d (%d inliers)", loop.current_index, loop.old_index,
               loop.inliers);
      if (params_.fast_relocalization) {
        match_points_pub_.publish(ros_io::matchPointsMsg(loop, graph_.keyframe(loop.current_index),
                                                         graph_.keyframe(loop.old_index),
                                                         params_.map_frame_id));
      }
      publishMatchImage(loop, input, match.pose->header.stamp);
      optimizer_->requestOptimization();
    }
    publishGraph();
  }

  void onOptimized(const OptimizationReport& report) {
    ROS_INFO("pose_graph: optimized %d keyframes (%d loops) in %.1f ms", report.keyframes,
             report.loop_edges, report.solve_seconds * 1e3);
    publishGraph();
  }

  // Side by side: the current keyframe and the old one, inlier pairs joined.
  void publishMatchImage(const LoopConstraint& loop, const KeyframeInput& input,
                         const ros::Time& stamp) {
    if (match_image_pub_.getNumSubscribers() == 0 || !closure_.source()) return;
    const cv::Mat old_image = closure_.source()->keyframeImage(loop.old_index);
    if (old_image.empty() || input.image.empty()) return;
    cv::Mat grey;
    cv::hconcat(input.image, old_image, grey);
    cv_bridge::CvImage out;
    out.header.stamp = stamp;
    out.encoding = "bgr8";
    cv::cvtColor(grey, out.image, cv::COLOR_GRAY2BGR);
    const float offset = static_cast<float>(input.image.cols);
    for (size_t i = 0; i < loop.current_feature_ids.size() && i < loop.old_normalized.size();
         ++i) {
      for (const KeyframePointObservation& obs : input.points) {
        if (obs.feature_id != loop.current_feature_ids[i]) continue;
        Eigen::Vector2d old_pixel;
        params_.camera->undistToPlane(loop.old_normalized[i], old_pixel);
        const cv::Point2f a(obs.pixel.x(), obs.pixel.y());
        const cv::Point2f b(old_pixel.x() + offset, old_pixel.y());
        cv::circle(out.image, a, 3, cv::Scalar(0, 255, 0), -1);
        cv::circle(out.image, b, 3, cv::Scalar(0, 255, 0), -1);
        cv::line(out.image, a, b, cv::Scalar(0, 200, 255), 1);
        break;
      }
    }
    match_image_pub_.publish(out.toImageMsg());
  }

  // Paths (pose_graph_path = current sequence, path_N, base_path = the loaded map,
  // no_loop_path = VIO), loop edges, and vins_result_loop.csv.
  void publishGraph() {
    std::lock_guard<std::mutex> lock(publish_mutex_);
    const std::vector<GraphKeyframe> keyframes = graph_.keyframes();
    const int current_sequence = graph_.currentSequence();
    std::vector<nav_msgs::Path> paths(kMaxSequencePaths + 1);
    nav_msgs::Path no_loop;
    for (nav_msgs::Path& path : paths) path.header.frame_id = params_.map_frame_id;
    no_loop.header.frame_id = params_.odom_frame_id;  // the uncorrected VIO poses
    for (const GraphKeyframe& kf : keyframes) {
      const int sequence = std::min(kf.sequence, kMaxSequencePaths);
      paths[sequence].poses.push_back(ros_io::poseStamped(kf.p, kf.q, kf.stamp_ns, shift_,
                                                              params_.map_frame_id));
      if (kf.sequence == current_sequence) {
        no_loop.poses.push_back(ros_io::poseStamped(kf.p_vio, kf.q_vio, kf.stamp_ns, shift_,
                                                     params_.odom_frame_id));
      }
    }
    // An empty graph (after a reset) is published too, so the displays clear.
    const ros::Time stamp =
        keyframes.empty() ? ros::Time::now() : ros_io::fromNanoseconds(keyframes.back().stamp_ns);
    for (nav_msgs::Path& path : paths) path.header.stamp = stamp;
    no_loop.header.stamp = stamp;
    pg_path_pub_.publish(paths[std::min(current_sequence, kMaxSequencePaths)]);
    base_path_pub_.publish(paths[0]);
    for (int i = 1; i <= kMaxSequencePaths; ++i) {
      if (!paths[i].poses.empty()) path_pubs_[i - 1].publish(paths[i]);
    }
    no_loop_path_pub_.publish(no_loop);
    graph_markers_pub_.publish(ros_io::loopEdgeMarkers(keyframes, shift_, params_.map_frame_id));
    try {
      writeLoopResultCsv(params_.result_csv, keyframes);
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(5.0, "pose_graph: %s", e.what());
    }
  }

  const PoseGraphParams params_;
  const Eigen::Vector3d shift_;
  std::mutex extrinsic_mutex_;
  Eigen::Matrix3d R_bc_;
  Eigen::Vector3d t_bc_;
  PoseGraph graph_;
  LoopClosure closure_;  // thread-safe: keyframes (worker), services, autosave
  std::unique_ptr<BackgroundOptimizer> optimizer_;

  std::mutex matcher_mutex_;
  std::condition_variable matcher_cv_;
  Matcher matcher_;
  bool stopping_ = false;
  std::thread worker_;
  std::mutex publish_mutex_;
  std::deque<Eigen::Vector3d> key_odometry_;  // spinner thread only

  std::mutex save_mutex_;
  ros::CallbackQueue service_queue_;
  std::vector<ros::ServiceServer> services_;
  std::unique_ptr<ros::AsyncSpinner> service_spinner_;
  std::mutex autosave_mutex_;
  std::condition_variable autosave_cv_;
  bool autosave_stopping_ = false;
  std::thread autosaver_;

  std::vector<ros::Subscriber> subs_;
  ros::Publisher pg_path_pub_, base_path_pub_, no_loop_path_pub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;  // map -> odom, when the two frames differ
  std::vector<ros::Publisher> path_pubs_;
  ros::Publisher match_points_pub_, match_image_pub_, graph_markers_pub_, camera_pub_,
      key_odometry_pub_, odometry_pub_;
};

}  // namespace
}  // namespace pose_graph

int main(int argc, char** argv) {
  ros::init(argc, argv, "pose_graph");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  std::string config_file, vins_folder;
  int skip_cnt = 0;
  double skip_dis = 0.0, shift_x = 0.0, shift_y = 0.0;
  if (!private_nh.getParam("config_file", config_file)) {
    ROS_FATAL("pose_graph: private parameter ~config_file (the VINS YAML config) is not set");
    return 1;
  }
  private_nh.param<std::string>("vins_folder", vins_folder, "");
  private_nh.param("skip_cnt", skip_cnt, 0);
  private_nh.param("skip_dis", skip_dis, 0.0);
  private_nh.param("visualization_shift_x", shift_x, 0.0);
  private_nh.param("visualization_shift_y", shift_y, 0.0);
  std::unique_ptr<pose_graph::PoseGraphNode> node;
  try {
    pose_graph::PoseGraphParams params = pose_graph::loadPoseGraphParams(config_file);
    pose_graph::applyNodeParams(vins_folder, skip_cnt, skip_dis, shift_x, shift_y, &params);
    node = std::make_unique<pose_graph::PoseGraphNode>(nh, private_nh, params);
  } catch (const std::exception& e) {
    ROS_FATAL("pose_graph: %s", e.what());
    return 1;
  }
  ros::spin();
  node.reset();
  return 0;
}
