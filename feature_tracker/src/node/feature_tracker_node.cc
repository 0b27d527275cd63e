// ROS node: camera images in, /feature_tracker/feature (sensor_msgs/PointCloud),
// /feature_tracker/feature_img and /feature_tracker/restart out. Only converts messages;
// the tracking is feature_tracker::FeatureTracker, on a worker thread fed through a one-image
// mailbox: when tracking cannot keep up, the newest image wins and the stale one is dropped
// (counted on /diagnostics) instead of queueing up latency.
#include <camera_model/config_file.h>
#include <cv_bridge/cv_bridge.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <image_transport/image_transport.h>
#include <opencv2/core.hpp>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud.h>
#include <sensor_msgs/image_encodings.h>
#include <std_msgs/Bool.h>

#include <condition_variable>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "feature_tracker/feature_tracker.h"
#include "feature_tracker/image_stream_health.h"
#include "feature_tracker/track_drawing.h"

namespace feature_tracker {
namespace {

namespace enc = sensor_msgs::image_encodings;

bool isSupportedEncoding(const std::string& encoding) {
  return encoding == enc::MONO8 || encoding == enc::TYPE_8UC1 || encoding == enc::BGR8 ||
         encoding == enc::RGB8 || encoding == enc::BGRA8 || encoding == enc::RGBA8;
}

// Empty if the message's size fields agree with its data (cv_bridge trusts them).
std::string layoutProblem(const sensor_msgs::Image& msg) {
  const size_t bytes_per_pixel =
      static_cast<size_t>(enc::numChannels(msg.encoding) * enc::bitDepth(msg.encoding) / 8);
  if (msg.width == 0 || msg.height == 0) return "empty image";
  if (msg.step < msg.width * bytes_per_pixel) return "row step shorter than a row";
  if (msg.data.size() < static_cast<size_t>(msg.step) * msg.height) {
    return "data holds " + std::to_string(msg.data.size()) + " bytes, step x height needs " +
           std::to_string(static_cast<size_t>(msg.step) * msg.height);
  }
  return "";
}

class TrackerNode {
 public:
  TrackerNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const TrackerParams& params)
      : tracker_(params), image_transport_(nh), private_transport_(private_nh) {
    feature_pub_ = private_nh.advertise<sensor_msgs::PointCloud>("feature", 1000);
    restart_pub_ = private_nh.advertise<std_msgs::Bool>("restart", 1000);
    track_image_pub_ = private_transport_.advertise("feature_img", 1000);
    image_sub_ = image_transport_.subscribe(params.image_topic, 10, &TrackerNode::onImage, this);
    ROS_INFO("feature_tracker: listening on %s (max_cnt %d, min_dist %d, freq %.1f Hz)",
             params.image_topic.c_str(), params.max_cnt, params.min_dist, params.freq);
    if (params.fisheye) ROS_INFO("feature_tracker: %s", params.fisheye_mask_origin.c_str());
    // /diagnostics "feature_tracker: image stream", once a second (same thread as onImage).
    diagnostics_.setHardwareID("feature_tracker");
    diagnostics_.add("image stream", [this](diagnostic_updater::DiagnosticStatusWrapper& stat) {
      ImageStreamHealth::Report r;
      {
        std::lock_guard<std::mutex> lock(health_mutex_);
        r = health_.report(ros::Time::now().toSec());
      }
      stat.summary(r.level == ImageStreamHealth::Level::kOk     ? stat.OK
                   : r.level == ImageStreamHealth::Level::kWarn ? stat.WARN
                                                                : stat.ERROR,
                   r.message);
      for (const auto& [key, value] : r.values) stat.add(key, value);
    });
    diagnostics_timer_ = nh.createTimer(
        ros::Duration(1.0), [this](const ros::TimerEvent&) { diagnostics_.force_update(); });
    worker_ = std::thread(&TrackerNode::work, this);
  }

  ~TrackerNode() {
    {
      std::lock_guard<std::mutex> lock(mailbox_mutex_);
      stopping_ = true;
    }
    mailbox_cv_.notify_one();
    worker_.join();
  }

 private:
  struct Mail {
    sensor_msgs::ImageConstPtr image;
    double arrival = 0.0;
  };

  // Spinner thread: only posts the image; an image still waiting is stale and is replaced.
  void onImage(const sensor_msgs::ImageConstPtr& msg) {
    Mail stale;
    {
      std::lock_guard<std::mutex> lock(mailbox_mutex_);
      if (mailbox_.image) stale = mailbox_;
      mailbox_ = Mail{msg, ros::Time::now().toSec()};
    }
    mailbox_cv_.notify_one();
    if (stale.image) {
      ++stale_images_dropped_;
      {
        std::lock_guard<std::mutex> lock(health_mutex_);
        health_.onInputEvent(stale.arrival, "stale images dropped (tracking behind)");
      }
      ROS_WARN_THROTTLE(5.0, "feature_tracker: falling behind: image at t = %.3f dropped, a newer "
                             "one arrived (%zu dropped so far)",
                        stale.image->header.stamp.toSec(), stale_images_dropped_);
    }
  }

  void work() {
    for (;;) {
      Mail mail;
      {
        std::unique_lock<std::mutex> lock(mailbox_mutex_);
        mailbox_cv_.wait(lock, [this] { return stopping_ || mailbox_.image; });
        if (stopping_) return;
        std::swap(mail, mailbox_);
      }
      track(mail.image, mail.arrival);
    }
  }

  // Worker thread.
  void track(const sensor_msgs::ImageConstPtr& msg, double arrival) {
    cv_bridge::CvImageConstPtr grey;
    std::string refused;
    if (!toGrey(msg, grey, &refused)) {
      std::lock_guard<std::mutex> lock(health_mutex_);
      health_.onInputEvent(arrival, "images refused (" + refused + ")");
      return;
    }
    if (msg->encoding != enc::MONO8 && msg->encoding != enc::TYPE_8UC1) {
      std::lock_guard<std::mutex> lock(health_mutex_);
      health_.onInputEvent(arrival, "images converted from " + msg->encoding + " to grey");
    }
    FrameResult result;
    try {
      result = tracker_.processImage(grey->image, msg->header.stamp.toSec());
    } catch (const std::exception& e) {  // not expected: the core reports bad input by status
      ROS_ERROR_THROTTLE(1.0, "feature_tracker: image skipped, tracking failed: %s", e.what());
      return;
    }
    {
      std::lock_guard<std::mutex> lock(health_mutex_);
      health_.onImage(arrival, result);
    }
    if (result.tracks_reset) ROS_WARN("feature_tracker: %s", result.message.c_str());
    if (result.restarted) {
      ROS_WARN("feature_tracker: %s", result.message.c_str());
      std_msgs::Bool restart;
      restart.data = true;
      restart_pub_.publish(restart);
    }
    if (isRejected(result.status)) {
      ROS_WARN_THROTTLE(1.0, "feature_tracker: image skipped (%s)", result.message.c_str());
      return;
    }
    if (!isPublished(result.status)) return;
    publishFeatures(msg->header, result.features);
    if (tracker_.params().show_track && track_image_pub_.getNumSubscribers() > 0) {
      track_image_pub_.publish(
          cv_bridge::CvImage(msg->header, enc::BGR8, drawTracks(grey->image, result.features))
              .toImageMsg());
    }
  }

  // False (with `refused` set to why) for an image that cannot be made grey.
  bool toGrey(const sensor_msgs::ImageConstPtr& msg, cv_bridge::CvImageConstPtr& grey,
              std::string* refused) {
    if (!isSupportedEncoding(msg->encoding)) {
      *refused = "encoding " + msg->encoding;
      // Once per encoding: a misconfigured camera would otherwise flood the log.
      if (reported_encodings_.insert(msg->encoding).second) {
        ROS_ERROR("feature_tracker: images on %s have encoding '%s'; expected mono8, 8UC1, bgr8, "
                  "rgb8, bgra8 or rgba8. These images are skipped.",
                  tracker_.params().image_topic.c_str(), msg->encoding.c_str());
      }
      return false;
    }
    const std::string problem = layoutProblem(*msg);
    if (!problem.empty()) {
      ROS_ERROR_THROTTLE(1.0, "feature_tracker: malformed image skipped (%s)", problem.c_str());
      *refused = problem;
      return false;
    }
    try {
      if (msg->encoding == enc::TYPE_8UC1) {
        // Some camera drivers label grey images 8UC1, which cv_bridge will not convert to mono8.
        cv_bridge::CvImagePtr copy = cv_bridge::toCvCopy(msg);
        copy->encoding = enc::MONO8;
        grey = copy;
      } else {
        grey = cv_bridge::toCvShare(msg, enc::MONO8);
      }
    } catch (const cv_bridge::Exception& e) {
      ROS_ERROR_THROTTLE(1.0, "feature_tracker: image conversion failed: %s", e.what());
      *refused = "conversion failed";
      return false;
    }
    return true;
  }

  void publishFeatures(const std_msgs::Header& image_header, const std::vector<Feature>& features) {
    sensor_msgs::PointCloud cloud;
    cloud.header = image_header;
    cloud.header.frame_id = "world";
    cloud.channels.resize(5);
    const char* names[5] = {"id_of_point", "u_of_point", "v_of_point", "velocity_x_of_point",
                            "velocity_y_of_point"};
    for (int c = 0; c < 5; ++c) {
      cloud.channels[c].name = names[c];
      cloud.channels[c].values.reserve(features.size());
    }
    cloud.points.reserve(features.size());
    for (const Feature& f : features) {
      geometry_msgs::Point32 p;
      p.x = static_cast<float>(f.normalized.x());
      p.y = static_cast<float>(f.normalized.y());
      p.z = 1.0f;
      cloud.points.push_back(p);
      cloud.channels[0].values.push_back(static_cast<float>(f.id));
      cloud.channels[1].values.push_back(f.pixel.x);
      cloud.channels[2].values.push_back(f.pixel.y);
      cloud.channels[3].values.push_back(static_cast<float>(f.velocity.x()));
      cloud.channels[4].values.push_back(static_cast<float>(f.velocity.y()));
    }
    feature_pub_.publish(cloud);
  }

  FeatureTracker tracker_;
  image_transport::ImageTransport image_transport_;
  image_transport::ImageTransport private_transport_;
  image_transport::Subscriber image_sub_;
  image_transport::Publisher track_image_pub_;
  ros::Publisher feature_pub_;
  ros::Publisher restart_pub_;
  std::set<std::string> reported_encodings_;  // worker thread
  std::mutex health_mutex_;
  ImageStreamHealth health_;  // worker (images) and spinner (mailbox drops, diagnostics timer)
  diagnostic_updater::Updater diagnostics_;
  ros::Timer diagnostics_timer_;

  std::mutex mailbox_mutex_;
  std::condition_variable mailbox_cv_;
  Mail mailbox_;  // the newest image not yet taken by the worker
  bool stopping_ = false;
  size_t stale_images_dropped_ = 0;  // spinner thread
  std::thread worker_;  // last: started once everything above exists
};

}  // namespace
}  // namespace feature_tracker

int main(int argc, char** argv) {
  ros::init(argc, argv, "feature_tracker");
  // The per-image OpenCV calls are small: a thread pool costs more CPU (its workers spin between
  // jobs) than it saves in latency.
  cv::setNumThreads(1);
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  std::string config_file, vins_folder;
  if (!private_nh.getParam("config_file", config_file)) {
    ROS_FATAL("feature_tracker: private parameter ~config_file (the VINS YAML config) is not set");
    return 1;
  }
  private_nh.param<std::string>("vins_folder", vins_folder, "");
  try {
    const feature_tracker::TrackerParams params =
        feature_tracker::loadTrackerParams(config_file, vins_folder);
    feature_tracker::TrackerNode node(nh, private_nh, params);
    ros::spin();
  } catch (const camera_model::ConfigError& e) {
    ROS_FATAL("feature_tracker: bad configuration: %s", e.what());
    return 1;
  }
  return 0;
}
