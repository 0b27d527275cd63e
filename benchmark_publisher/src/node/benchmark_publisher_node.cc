// ROS node: converts nav_msgs/Odometry of the estimator into calls of the ROS-free tracker and
// publishes the aligned ground truth as nav_msgs/Odometry and nav_msgs/Path in the estimate's
// frame.
#include <memory>
#include <string>

#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>

#include "benchmark_publisher/aligned_ground_truth_tracker.h"
#include "benchmark_publisher/benchmark_parameters.h"
#include "benchmark_publisher/ground_truth_loader.h"
#include "camera_model/config_file.h"

namespace benchmark_publisher {
namespace {

constexpr double kLogThrottlePeriod = 5.0;  // s, for per-message problems
const char* const kDefaultWorldFrame = "world";  // until the first estimate names its frame
const char* const kBodyFrame = "body";

geometry_msgs::Pose toPoseMessage(const GroundTruthSample& sample) {
  geometry_msgs::Pose pose;
  pose.position.x = sample.position.x();
  pose.position.y = sample.position.y();
  pose.position.z = sample.position.z();
  pose.orientation.w = sample.orientation.w();
  pose.orientation.x = sample.orientation.x();
  pose.orientation.y = sample.orientation.y();
  pose.orientation.z = sample.orientation.z();
  return pose;
}

class BenchmarkPublisherNode {
 public:
  explicit BenchmarkPublisherNode(ros::NodeHandle& node) {
    odometry_publisher_ = node.advertise<nav_msgs::Odometry>("odometry", 100);
    path_publisher_ = node.advertise<nav_msgs::Path>("path", 10, true);
    path_.header.frame_id = kDefaultWorldFrame;
  }

  // Loads the ground truth; on failure logs why and stays up (every odometry is then reported).
  void loadGroundTruth(const std::string& requested_path, const BenchmarkParameters& parameters) {
    try {
      const std::string path = resolveGroundTruthPath(requested_path);
      GroundTruthFile file = loadGroundTruthFile(path);
      for (const auto& message : file.skipped_line_messages) ROS_WARN("skipped %s", message.c_str());
      if (file.skipped_line_count > file.skipped_line_messages.size()) {
        ROS_WARN("... %zu ground-truth lines skipped in total", file.skipped_line_count);
      }
      GroundTruthTrajectory trajectory(std::move(file.samples), file.has_velocity);
      ROS_INFO("ground truth %s (%s): %zu samples, %.3f .. %.3f s; %s alignment from %d poses",
               path.c_str(), formatName(file.format), trajectory.samples().size(),
               trajectory.startTime(), trajectory.endTime(),
               parameters.alignment_mode == AlignmentMode::kFull6Dof ? "6-DOF" : "yaw + translation",
               parameters.alignment_pose_count);
      AlignedGroundTruthTracker::Options options;
      options.alignment_mode = parameters.alignment_mode;
      options.alignment_pose_count = parameters.alignment_pose_count;
      options.time_tolerance = parameters.time_tolerance;
      tracker_ = std::make_unique<AlignedGroundTruthTracker>(std::move(trajectory), options);
    } catch (const GroundTruthError& error) {
      load_error_ = error.what();
      ROS_ERROR("%s; nothing will be published", load_error_.c_str());
    }
  }

  void onOdometry(const nav_msgs::Odometry::ConstPtr& message) {
    if (!tracker_) {
      ROS_ERROR_THROTTLE(kLogThrottlePeriod, "no ground truth loaded (%s)", load_error_.c_str());
      return;
    }
    Pose estimate;
    const auto& p = message->pose.pose.position;
    const auto& q = message->pose.pose.orientation;
    estimate.position = Eigen::Vector3d(p.x, p.y, p.z);
    estimate.orientation = Eigen::Quaterniond(q.w, q.x, q.y, q.z);
    const TrackerUpdate update = tracker_->processEstimate(message->header.stamp.toSec(), estimate);

    if (update.path_reset) {
      ROS_WARN("odometry time went backwards: restarting the alignment and the path");
      path_.poses.clear();
    }
    // One throttled call site per kind of problem, so one kind never hides another.
    switch (update.status) {
      case TrackerStatus::kPublished:
        break;
      case TrackerStatus::kCollectingAlignment:
        ROS_DEBUG("%s", update.message.c_str());
        return;
      case TrackerStatus::kInvalidEstimate:
        ROS_WARN_THROTTLE(kLogThrottlePeriod, "%s", update.message.c_str());
        return;
      case TrackerStatus::kNoGroundTruth:
        ROS_WARN_THROTTLE(kLogThrottlePeriod, "%s", update.message.c_str());
        return;
    }

    // The ground truth is aligned to the estimate, so it lives in the estimate's world frame
    // (world_frame_id of the estimator's config: "world", or "odom" with euroc_rep105.launch).
    const std::string& world_frame =
        message->header.frame_id.empty() ? path_.header.frame_id : message->header.frame_id;
    if (world_frame != path_.header.frame_id) {
      path_.header.frame_id = world_frame;
      for (geometry_msgs::PoseStamped& pose : path_.poses) pose.header.frame_id = world_frame;
    }
    for (const GroundTruthSample& sample : update.new_path_samples) {
      geometry_msgs::PoseStamped pose;
      pose.header.frame_id = world_frame;
      pose.header.stamp.fromSec(sample.time);
      pose.pose = toPoseMessage(sample);
      path_.poses.push_back(pose);
    }
    path_.header.stamp = message->header.stamp;
    path_publisher_.publish(path_);

    nav_msgs::Odometry odometry;
    odometry.header.stamp = message->header.stamp;
    odometry.header.frame_id = world_frame;
    odometry.child_frame_id = kBodyFrame;
    odometry.pose.pose = toPoseMessage(update.odometry);
    // World-frame velocity, as the estimator publishes its own.
    odometry.twist.twist.linear.x = update.odometry.velocity.x();
    odometry.twist.twist.linear.y = update.odometry.velocity.y();
    odometry.twist.twist.linear.z = update.odometry.velocity.z();
    odometry_publisher_.publish(odometry);
  }

 private:
  ros::Publisher odometry_publisher_;
  ros::Publisher path_publisher_;
  nav_msgs::Path path_;
  std::unique_ptr<AlignedGroundTruthTracker> tracker_;
  std::string load_error_;
};

}  // namespace
}  // namespace benchmark_publisher

int main(int argc, char** argv) {
  ros::init(argc, argv, "benchmark_publisher");
  ros::NodeHandle node("~");

  std::string data_path;
  if (!node.getParam("data_path", data_path) || data_path.empty()) {
    ROS_ERROR("private parameter ~data_path (ground-truth file) is not set; nothing will be published");
  }
  benchmark_publisher::BenchmarkParameters parameters;
  std::string config_file;
  if (node.getParam("config_file", config_file) && !config_file.empty()) {
    try {
      parameters = benchmark_publisher::loadBenchmarkParameters(config_file);
    } catch (const camera_model::ConfigError& error) {
      ROS_FATAL("%s", error.what());
      return 1;
    }
  }

  benchmark_publisher::BenchmarkPublisherNode publisher(node);
  publisher.loadGroundTruth(data_path, parameters);  // reports a missing path itself
  const ros::Subscriber subscriber = node.subscribe(
      "estimated_odometry", 1000, &benchmark_publisher::BenchmarkPublisherNode::onOdometry,
      &publisher);
  ros::spin();
  return 0;
}
