#include "offline/keyframe_from_estimator.h"

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/image_encodings.h>

#include "node/message_conversion.h"
#include "vins_estimator/ros_io/message_conversion.h"

namespace pose_graph {
namespace offline {

bool keyframeInputFromEstimator(const vins_estimator::offline::KeyframeWithImage& keyframe,
                                KeyframeInput* input, std::string* error) {
  const ros::Time stamp = vins_estimator::ros_io::fromNanoseconds(keyframe.stamp_ns);
  const nav_msgs::Odometry pose =
      vins_estimator::ros_io::odometryMsg(keyframe.keyframe.state, stamp, "world", "body");
  const sensor_msgs::PointCloud points =
      vins_estimator::ros_io::keyframePointCloud(keyframe.keyframe, stamp);
  cv_bridge::CvImage image;
  image.header.stamp = stamp;
  image.encoding = sensor_msgs::image_encodings::MONO8;
  image.image = keyframe.image;
  return ros_io::keyframeInputFromMsgs(pose, points, *image.toImageMsg(), input, error);
}

}  // namespace offline
}  // namespace pose_graph
