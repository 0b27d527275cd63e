// The offline path hands the pose graph what the node path does: pose in double, points rounded
// to float32 as keyframe_point carries them, the image stamp, a copy of the grey image.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "offline/keyframe_from_estimator.h"

namespace pose_graph {
namespace offline {
namespace {

vins_estimator::offline::KeyframeWithImage makeKeyframe() {
  vins_estimator::offline::KeyframeWithImage keyframe;
  keyframe.stamp_ns = 1403715273262142976LL;
  keyframe.keyframe.state.timestamp = 1403715273.262142976 + 0.0021;  // IMU clock: stamp + td
  keyframe.keyframe.state.p = Eigen::Vector3d(1.2345678901234, -2.5, 0.75);
  keyframe.keyframe.state.R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (int i = 0; i < 40; ++i) {
    vins_estimator::KeyframePoint point;
    point.feature_id = 1000 + 37 * i;
    point.world = Eigen::Vector3d(0.1 * i + 1.0 / 3.0, -0.7 + std::sqrt(2.0) * i, 4.0 + M_PI);
    point.normalized = Eigen::Vector2d(0.01 * i - 0.2 + 1e-9, 0.1 / 3.0);
    point.pixel = Eigen::Vector2d(12.345678 * i, 480.0 - 7.654321 * i);
    keyframe.keyframe.points.push_back(point);
  }
  keyframe.image = cv::Mat(480, 752, CV_8UC1);
  cv::randu(keyframe.image, 0, 255);
  return keyframe;
}

TEST(KeyframeFromEstimator, MatchesTheNodeMessagesExactly) {
  const vins_estimator::offline::KeyframeWithImage keyframe = makeKeyframe();
  KeyframeInput input;
  std::string error;
  ASSERT_TRUE(keyframeInputFromEstimator(keyframe, &input, &error)) << error;

  // Stamp: the image's (not the IMU-clock state time), as ros::Time::toSec gives it.
  EXPECT_DOUBLE_EQ(input.timestamp, 1403715273.262142976);
  EXPECT_NEAR(input.timestamp, 1403715273.262143, 1e-6);
  // Pose: doubles through the Odometry message, unchanged.
  EXPECT_EQ(input.p_vio, keyframe.keyframe.state.p);
  EXPECT_LT(input.q_vio.angularDistance(keyframe.keyframe.state.orientation()), 1e-12);

  ASSERT_EQ(input.points.size(), keyframe.keyframe.points.size());
  bool some_rounded = false;
  for (size_t i = 0; i < input.points.size(); ++i) {
    const vins_estimator::KeyframePoint& in = keyframe.keyframe.points[i];
    const KeyframePointObservation& out = input.points[i];
    EXPECT_EQ(out.feature_id, in.feature_id);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(out.world[k], static_cast<double>(static_cast<float>(in.world[k])));
    }
    for (int k = 0; k < 2; ++k) {
      EXPECT_EQ(out.normalized[k], static_cast<double>(static_cast<float>(in.normalized[k])));
      EXPECT_EQ(out.pixel[k], static_cast<double>(static_cast<float>(in.pixel[k])));
    }
    some_rounded = some_rounded || out.world != in.world;
  }
  EXPECT_TRUE(some_rounded) << "float32 rounding of keyframe_point not reproduced";

  // The image: same pixels, own memory (the bag message goes away after the callback).
  ASSERT_EQ(input.image.type(), CV_8UC1);
  ASSERT_EQ(input.image.size(), keyframe.image.size());
  EXPECT_EQ(cv::norm(input.image, keyframe.image, cv::NORM_INF), 0.0);
  EXPECT_NE(input.image.data, keyframe.image.data);
}

TEST(KeyframeFromEstimator, RefusesWhatTheNodeRefuses) {
  vins_estimator::offline::KeyframeWithImage keyframe = makeKeyframe();
  keyframe.keyframe.points[3].world.x() = std::nan("");
  KeyframeInput input;
  std::string error;
  EXPECT_FALSE(keyframeInputFromEstimator(keyframe, &input, &error));
  EXPECT_NE(error.find("non-finite"), std::string::npos) << error;

  keyframe = makeKeyframe();
  keyframe.keyframe.state.p.z() = std::numeric_limits<double>::infinity();
  error.clear();
  EXPECT_FALSE(keyframeInputFromEstimator(keyframe, &input, &error));
  EXPECT_NE(error.find("non-finite pose"), std::string::npos) << error;
}

}  // namespace
}  // namespace offline
}  // namespace pose_graph
