// The node's message conversion and keyframe pairing, without roscore.
#include "node/message_conversion.h"

#include <gtest/gtest.h>
#include <sensor_msgs/image_encodings.h>

#include <cmath>
#include <iostream>

#include "node/keyframe_matcher.h"

namespace pose_graph {
namespace ros_io {
namespace {

nav_msgs::Odometry odometry(double x, const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  nav_msgs::Odometry msg;
  msg.header.stamp = fromNanoseconds(1403715273262142976LL);
  msg.pose.pose.position.x = x;
  msg.pose.pose.orientation.w = q.w();
  msg.pose.pose.orientation.x = q.x();
  msg.pose.pose.orientation.y = q.y();
  msg.pose.pose.orientation.z = q.z();
  return msg;
}

sensor_msgs::PointCloud keyframePoints(int n) {
  sensor_msgs::PointCloud msg;
  for (int i = 0; i < n; ++i) {
    geometry_msgs::Point32 p;
    p.x = i;
    p.y = 2.0f;
    p.z = 3.0f;
    msg.points.push_back(p);
    sensor_msgs::ChannelFloat32 c;
    c.values = {0.1f * i, -0.2f, 100.0f + i, 200.0f, static_cast<float>(40 + i)};
    msg.channels.push_back(c);
  }
  return msg;
}

sensor_msgs::Image image(const std::string& encoding = sensor_msgs::image_encodings::MONO8) {
  sensor_msgs::Image msg;
  msg.encoding = encoding;
  msg.width = 8;
  msg.height = 4;
  msg.step = 8;
  msg.data.assign(32, 7);
  return msg;
}

TEST(MessageConversion, NanosecondsRoundTrip) {
  const int64_t stamp = 1403715273262142976LL;
  EXPECT_EQ(toNanoseconds(fromNanoseconds(stamp)), stamp);
}

TEST(MessageConversion, KeyframeFromMessages) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  KeyframeInput input;
  std::string error;
  ASSERT_TRUE(keyframeInputFromMsgs(odometry(1.5, q), keyframePoints(3), image(), &input, &error))
      << error;
  EXPECT_EQ(input.p_vio, Eigen::Vector3d(1.5, 0.0, 0.0));
  EXPECT_LT(input.q_vio.angularDistance(q), 1e-9);
  ASSERT_EQ(input.points.size(), 3u);
  EXPECT_EQ(input.points[2].feature_id, 42);
  EXPECT_EQ(input.points[2].world, Eigen::Vector3d(2.0, 2.0, 3.0));
  EXPECT_NEAR(input.points[2].normalized.x(), 0.2, 1e-6);
  EXPECT_NEAR(input.points[2].pixel.x(), 102.0, 1e-6);
  EXPECT_EQ(input.image.type(), CV_8UC1);
  EXPECT_EQ(input.image.cols, 8);
  EXPECT_EQ(input.image.at<uint8_t>(3, 7), 7);
}

TEST(MessageConversion, KeyframeImageLabelled8UC1IsGrey) {
  // Some camera drivers label grey images 8UC1; cv_bridge refuses to convert those to mono8.
  KeyframeInput input;
  std::string error;
  ASSERT_TRUE(keyframeInputFromMsgs(odometry(1.0), keyframePoints(3),
                                    image(sensor_msgs::image_encodings::TYPE_8UC1), &input, &error))
      << error;
  EXPECT_EQ(input.image.type(), CV_8UC1);
  EXPECT_EQ(input.image.at<uint8_t>(1, 2), 7);
}

TEST(MessageConversion, BadKeyframesAreRefusedWithAReason) {
  KeyframeInput input;
  std::string error;
  EXPECT_FALSE(keyframeInputFromMsgs(odometry(1.5), keyframePoints(3),
                                     image(sensor_msgs::image_encodings::BGR8), &input, &error));
  EXPECT_NE(error.find("encoding 'bgr8'"), std::string::npos) << error;
  EXPECT_FALSE(keyframeInputFromMsgs(odometry(std::nan("")), keyframePoints(3), image(), &input,
                                     &error));
  EXPECT_NE(error.find("non-finite"), std::string::npos) << error;
  sensor_msgs::PointCloud points = keyframePoints(3);
  points.channels.pop_back();
  EXPECT_FALSE(keyframeInputFromMsgs(odometry(1.0), points, image(), &input, &error));
  EXPECT_NE(error.find("channels"), std::string::npos) << error;
  points = keyframePoints(3);
  points.channels[1].values.resize(2);
  EXPECT_FALSE(keyframeInputFromMsgs(odometry(1.0), points, image(), &input, &error));
  points = keyframePoints(3);
  points.points[0].x = std::nanf("");
  EXPECT_FALSE(keyframeInputFromMsgs(odometry(1.0), points, image(), &input, &error));
  sensor_msgs::Image truncated = image();
  truncated.data.resize(10);
  EXPECT_FALSE(keyframeInputFromMsgs(odometry(1.0), keyframePoints(3), truncated, &input, &error));
  nav_msgs::Odometry bad_q = odometry(1.0);
  bad_q.pose.pose.orientation.w = 2.0;
  EXPECT_FALSE(keyframeInputFromMsgs(bad_q, keyframePoints(3), image(), &input, &error));
  EXPECT_NE(error.find("norm"), std::string::npos) << error;
}

TEST(MessageConversion, ReloRelativePose) {
  nav_msgs::Odometry msg = odometry(0.5);
  msg.twist.twist.linear.x = 0.1;
  msg.twist.twist.linear.y = 17.0;
  LoopUpdate update;
  std::string error;
  ASSERT_TRUE(loopUpdateFromMsg(msg, &update, &error)) << error;
  EXPECT_EQ(update.index, 17);
  EXPECT_DOUBLE_EQ(update.relative_yaw, 0.1);
  EXPECT_EQ(update.relative_t.x(), 0.5);
  msg.twist.twist.linear.y = -1.0;
  EXPECT_FALSE(loopUpdateFromMsg(msg, &update, &error));
}

TEST(MessageConversion, CorrectedOdometryTurnsVelocityAndCovariance) {
  nav_msgs::Odometry vio = odometry(1.0);
  vio.twist.twist.linear.x = 1.0;
  vio.pose.covariance[0] = 4.0;        // x variance
  vio.pose.covariance[5 * 6 + 5] = 9.0;  // yaw variance
  vio.twist.covariance[0] = 0.25;      // vx variance
  const Eigen::Quaterniond q(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  const nav_msgs::Odometry out = correctedOdometry(vio, Eigen::Vector3d(5, 6, 7), q,
                                                   Eigen::Quaterniond::Identity(), "map", false);
  EXPECT_EQ(out.header.stamp, vio.header.stamp);
  EXPECT_EQ(out.header.frame_id, "map");
  EXPECT_DOUBLE_EQ(out.pose.pose.position.y, 6.0);
  EXPECT_NEAR(out.twist.twist.linear.x, 0.0, 1e-12);
  EXPECT_NEAR(out.twist.twist.linear.y, 1.0, 1e-12);
  // The x variance is now the y variance; yaw stays yaw.
  EXPECT_NEAR(out.pose.covariance[0], 0.0, 1e-12);
  EXPECT_NEAR(out.pose.covariance[1 * 6 + 1], 4.0, 1e-12);
  EXPECT_NEAR(out.pose.covariance[5 * 6 + 5], 9.0, 1e-12);
  EXPECT_NEAR(out.twist.covariance[1 * 6 + 1], 0.25, 1e-12);

  // A twist in the child (body) frame does not depend on the world's yaw.
  const nav_msgs::Odometry body = correctedOdometry(vio, Eigen::Vector3d(5, 6, 7), q,
                                                    Eigen::Quaterniond::Identity(), "map", true);
  EXPECT_EQ(body.twist.twist.linear.x, 1.0);
  EXPECT_EQ(body.twist.covariance, vio.twist.covariance);
}

TEST(MessageConversion, MatchPointsLayout) {
  LoopConstraint loop;
  loop.old_normalized = {Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(-0.3, 0.4)};
  loop.current_feature_ids = {11, 12};
  GraphKeyframe current, old;
  current.stamp_ns = 2000000000LL;
  current.index = 9;
  old.index = 4;
  old.p = Eigen::Vector3d(1, 2, 3);
  const sensor_msgs::PointCloud msg = matchPointsMsg(loop, current, old, "world");
  EXPECT_EQ(toNanoseconds(msg.header.stamp), current.stamp_ns);
  ASSERT_EQ(msg.points.size(), 2u);
  EXPECT_FLOAT_EQ(msg.points[1].x, -0.3f);
  EXPECT_FLOAT_EQ(msg.points[1].z, 12.0f);
  ASSERT_EQ(msg.channels.size(), 1u);
  ASSERT_EQ(msg.channels[0].values.size(), 8u);
  EXPECT_FLOAT_EQ(msg.channels[0].values[2], 3.0f);
  EXPECT_FLOAT_EQ(msg.channels[0].values[3], 1.0f);
  // The current keyframe's index: the estimator echoes it in relo_relative_pose, whose reader
  // (updateLoop) wants the keyframe that owns the loop.
  EXPECT_FLOAT_EQ(msg.channels[0].values[7], 9.0f);
}

TEST(MessageConversion, LoopEdgeMarkers) {
  std::vector<GraphKeyframe> kfs(3);
  for (int i = 0; i < 3; ++i) {
    kfs[i].index = i;
    kfs[i].p = Eigen::Vector3d(i, 0, 0);
  }
  kfs[2].has_loop = true;
  kfs[2].loop.old_index = 0;
  const auto markers = loopEdgeMarkers(kfs, Eigen::Vector3d(0, 10, 0), "world");
  ASSERT_EQ(markers.markers.size(), 1u);
  ASSERT_EQ(markers.markers[0].points.size(), 2u);
  EXPECT_EQ(markers.markers[0].points[1].x, 2.0);
  EXPECT_EQ(markers.markers[0].points[1].y, 10.0);
}

TEST(KeyframeMatcher, PairsByStampAndDropsWhatCannotMatch) {
  KeyframeMatcher<int, int, int> matcher(5);
  KeyframeMatcher<int, int, int>::Match match;
  std::vector<std::string> problems;
  for (int t = 0; t < 10; ++t) matcher.addImage(t, 100 + t);  // keeps the newest 5: 5..9
  EXPECT_EQ(matcher.bufferedImages(), 5u);
  matcher.addPose(3, 3);   // its image is gone
  matcher.addPoints(3, 30);
  matcher.addPose(6, 6);
  EXPECT_FALSE(matcher.next(&match, &problems));  // the points of 6 are still on the way
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("no image"), std::string::npos) << problems[0];
  matcher.addPoints(6, 60);
  ASSERT_TRUE(matcher.next(&match, &problems));
  EXPECT_EQ(match.stamp_ns, 6);
  EXPECT_EQ(match.pose, 6);
  EXPECT_EQ(match.points, 60);
  EXPECT_EQ(match.image, 106);
  // Points of a later keyframe arrived first: the one without points is dropped.
  matcher.addPose(7, 7);
  matcher.addPoints(8, 80);
  matcher.addPose(8, 8);
  problems.clear();
  ASSERT_TRUE(matcher.next(&match, &problems));
  EXPECT_EQ(match.stamp_ns, 8);
  EXPECT_EQ(match.image, 108);
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_NE(problems[0].find("no keyframe points"), std::string::npos);
  EXPECT_EQ(matcher.pendingPoses(), 0u);
}

// loop_closure 0: a pose is a complete keyframe, in arrival order, with nothing else buffered.
TEST(KeyframeMatcher, PosesOnlyNeedNoPointsOrImages) {
  KeyframeMatcher<int, int, int> matcher(5, /*poses_only=*/true);
  KeyframeMatcher<int, int, int>::Match match;
  std::vector<std::string> problems;
  EXPECT_FALSE(matcher.next(&match, &problems));
  matcher.addPose(4, 40);
  matcher.addPose(7, 70);
  ASSERT_TRUE(matcher.next(&match, &problems));
  EXPECT_EQ(match.stamp_ns, 4);
  EXPECT_EQ(match.pose, 40);
  ASSERT_TRUE(matcher.next(&match, &problems));
  EXPECT_EQ(match.stamp_ns, 7);
  EXPECT_FALSE(matcher.next(&match, &problems));
  EXPECT_TRUE(problems.empty());
  std::cout << "  figure: poses-only matcher: 2 keyframes from 2 poses, "
            << matcher.bufferedImages() << " images buffered\n";
}

}  // namespace
}  // namespace ros_io
}  // namespace pose_graph
