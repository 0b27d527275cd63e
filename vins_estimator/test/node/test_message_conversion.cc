// ROS message <-> estimator type conversions: feature PointCloud round trip, malformed feature
// messages, IMU, stamps, odometry, the keyframe_point layout and the relocalization messages.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "vins_estimator/ros_io/message_conversion.h"

namespace vins_estimator {
namespace ros_io {
namespace {

FeatureFrame makeFrame(int count) {
  FeatureFrame frame;
  frame.timestamp = 1403715273.262142976;
  for (int i = 0; i < count; ++i) {
    FeaturePoint p;
    p.id = 1000 + 7 * i;
    p.normalized = Eigen::Vector3d(-0.6 + 0.01 * i, 0.4 - 0.007 * i, 1.0);
    p.pixel = Eigen::Vector2d(20.25 + 5.5 * i, 470.75 - 3.25 * i);
    p.velocity = Eigen::Vector2d(0.01 * i - 0.3, 0.2 - 0.003 * i);
    frame.points.push_back(p);
  }
  return frame;
}

ros::Time stampOf(const FeatureFrame&) {
  ros::Time t;
  t.sec = 1403715273;
  t.nsec = 262142976;
  return t;
}

TEST(MessageConversion, FeatureFrameRoundTrip) {
  const FeatureFrame frame = makeFrame(120);
  const sensor_msgs::PointCloud msg = cloudFromFeatureFrame(frame, stampOf(frame));
  ASSERT_EQ(msg.channels.size(), 5u);
  for (size_t c = 0; c < 5; ++c) EXPECT_EQ(msg.channels[c].name, kFeatureChannelNames[c]);

  FeatureFrame parsed;
  std::string error;
  ASSERT_TRUE(featureFrameFromCloud(msg, &parsed, &error)) << error;
  ASSERT_EQ(parsed.points.size(), frame.points.size());
  EXPECT_NEAR(parsed.timestamp, frame.timestamp, 1e-9);
  double max_error = 0.0;
  for (size_t i = 0; i < frame.points.size(); ++i) {
    const FeaturePoint& a = frame.points[i];
    const FeaturePoint& b = parsed.points[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(b.normalized.z(), 1.0);
    max_error = std::max({max_error, (a.normalized - b.normalized).cwiseAbs().maxCoeff(),
                          (a.velocity - b.velocity).cwiseAbs().maxCoeff(),
                          (a.pixel - b.pixel).cwiseAbs().maxCoeff() / 1000.0});
  }
  // float32 carries ~7 significant digits: pixels to ~3e-5 px, normalized values to ~6e-8.
  std::printf("  figure: feature round-trip max relative error = %.2e (threshold 1e-6)\n",
              max_error);
  EXPECT_LE(max_error, 1e-6);
}

TEST(MessageConversion, EmptyFrameIsValid) {
  const FeatureFrame frame = makeFrame(0);
  FeatureFrame parsed;
  std::string error;
  EXPECT_TRUE(featureFrameFromCloud(cloudFromFeatureFrame(frame, stampOf(frame)), &parsed,
                                    &error))
      << error;
  EXPECT_TRUE(parsed.points.empty());
}

// Each malformation must be refused with a message naming the problem.
struct Malformation {
  const char* name;
  void (*apply)(sensor_msgs::PointCloud&);
  const char* expected_in_error;
};

const Malformation kMalformations[] = {
    {"no channels", [](sensor_msgs::PointCloud& m) { m.channels.clear(); }, "expected 5 channels"},
    {"four channels", [](sensor_msgs::PointCloud& m) { m.channels.pop_back(); }, "got 4"},
    {"six channels",
     [](sensor_msgs::PointCloud& m) { m.channels.push_back(m.channels.back()); }, "got 6"},
    {"swapped channels",
     [](sensor_msgs::PointCloud& m) { std::swap(m.channels[1], m.channels[2]); }, "u_of_point"},
    {"short channel", [](sensor_msgs::PointCloud& m) { m.channels[3].values.pop_back(); },
     "velocity_x_of_point' has 9 values for 10 points"},
    {"extra point", [](sensor_msgs::PointCloud& m) { m.points.push_back(m.points.back()); },
     "for 11 points"},
    {"NaN coordinate",
     [](sensor_msgs::PointCloud& m) { m.points[4].x = std::numeric_limits<float>::quiet_NaN(); },
     "non-finite"},
    {"infinite velocity",
     [](sensor_msgs::PointCloud& m) {
       m.channels[4].values[2] = std::numeric_limits<float>::infinity();
     },
     "non-finite"},
    {"point off the z = 1 plane", [](sensor_msgs::PointCloud& m) { m.points[1].z = 2.0f; },
     "expected 1"},
    {"negative id", [](sensor_msgs::PointCloud& m) { m.channels[0].values[0] = -3.0f; },
     "non-negative integer"},
    {"fractional id", [](sensor_msgs::PointCloud& m) { m.channels[0].values[5] = 12.5f; },
     "non-negative integer"},
    {"repeated id",
     [](sensor_msgs::PointCloud& m) { m.channels[0].values[3] = m.channels[0].values[2]; },
     "appears twice"},
};

TEST(MessageConversion, MalformedFeatureMessagesAreRefused) {
  int refused = 0;
  for (const Malformation& malformation : kMalformations) {
    const FeatureFrame frame = makeFrame(10);
    sensor_msgs::PointCloud msg = cloudFromFeatureFrame(frame, stampOf(frame));
    malformation.apply(msg);
    FeatureFrame parsed;
    std::string error;
    const bool accepted = featureFrameFromCloud(msg, &parsed, &error);
    EXPECT_FALSE(accepted) << malformation.name;
    EXPECT_NE(error.find(malformation.expected_in_error), std::string::npos)
        << malformation.name << ": " << error;
    if (!accepted) ++refused;
  }
  const int total = static_cast<int>(sizeof(kMalformations) / sizeof(kMalformations[0]));
  std::printf("  figure: malformed feature messages refused = %d of %d (threshold %d)\n", refused,
              total, total);
  EXPECT_EQ(refused, total);
}

TEST(MessageConversion, ImuSample) {
  sensor_msgs::Imu msg;
  msg.header.stamp.sec = 1403715273;
  msg.header.stamp.nsec = 500000000;
  msg.linear_acceleration.x = 9.1;
  msg.linear_acceleration.y = -0.2;
  msg.linear_acceleration.z = 0.3;
  msg.angular_velocity.x = -0.01;
  msg.angular_velocity.y = 0.02;
  msg.angular_velocity.z = 0.5;
  const ImuSample s = imuSampleFromMsg(msg);
  EXPECT_DOUBLE_EQ(s.t, 1403715273.5);
  EXPECT_EQ(s.acc, Eigen::Vector3d(9.1, -0.2, 0.3));
  EXPECT_EQ(s.gyr, Eigen::Vector3d(-0.01, 0.02, 0.5));
}

TEST(MessageConversion, NanosecondStampsAreExact) {
  const int64_t ns = 1403715273262142976LL;
  const ros::Time t = fromNanoseconds(ns);
  EXPECT_EQ(t.sec, 1403715273u);
  EXPECT_EQ(t.nsec, 262142976u);
  EXPECT_EQ(toNanoseconds(t), ns);
  EXPECT_EQ(fromNanoseconds(-5), ros::Time());
  EXPECT_EQ(fromSeconds(std::numeric_limits<double>::quiet_NaN()), ros::Time());
  EXPECT_EQ(fromSeconds(-1.0), ros::Time());
  EXPECT_NEAR(fromSeconds(12.25).toSec(), 12.25, 1e-9);
}

TEST(MessageConversion, OdometryCarriesPoseAndVelocity) {
  BodyState s;
  s.p = Eigen::Vector3d(1, 2, 3);
  s.R = Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.v = Eigen::Vector3d(-1, 0.5, 0.25);
  const nav_msgs::Odometry o =
      odometryMsg(s, ros::Time(10.0), "world", "body", Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(o.header.frame_id, "world");
  EXPECT_EQ(o.child_frame_id, "body");
  EXPECT_DOUBLE_EQ(o.pose.pose.position.z, 3.0);
  EXPECT_NEAR(o.pose.pose.orientation.w, std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(o.pose.pose.orientation.z, std::sqrt(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(o.twist.twist.linear.x, -1.0);
  EXPECT_DOUBLE_EQ(o.twist.twist.angular.z, 0.3);
}

TEST(MessageConversion, KeyframePointLayout) {
  KeyframeOutput keyframe;
  for (int i = 0; i < 3; ++i) {
    KeyframePoint p;
    p.feature_id = 40 + i;
    p.world = Eigen::Vector3d(i, -i, 2.0 * i);
    p.normalized = Eigen::Vector2d(0.1 * i, -0.2 * i);
    p.pixel = Eigen::Vector2d(100.5 + i, 200.25 - i);
    keyframe.points.push_back(p);
  }
  const sensor_msgs::PointCloud msg = keyframePointCloud(keyframe, ros::Time(5.0));
  ASSERT_EQ(msg.points.size(), 3u);
  ASSERT_EQ(msg.channels.size(), 3u) << "one channel per point";
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(msg.channels[i].values.size(), 5u);
    EXPECT_FLOAT_EQ(msg.points[i].z, 2.0f * i);
    EXPECT_FLOAT_EQ(msg.channels[i].values[0], 0.1f * i);
    EXPECT_FLOAT_EQ(msg.channels[i].values[1], -0.2f * i);
    EXPECT_FLOAT_EQ(msg.channels[i].values[2], 100.5f + i);
    EXPECT_FLOAT_EQ(msg.channels[i].values[3], 200.25f - i);
    EXPECT_FLOAT_EQ(msg.channels[i].values[4], 40.0f + i);
  }
}

sensor_msgs::PointCloud matchPoints() {
  sensor_msgs::PointCloud msg;
  msg.header.stamp = stampOf(FeatureFrame());
  for (int i = 0; i < 3; ++i) {
    geometry_msgs::Point32 p;
    p.x = 0.1f * i;
    p.y = -0.2f * i;
    p.z = static_cast<float>(40 + i);
    msg.points.push_back(p);
  }
  sensor_msgs::ChannelFloat32 pose;
  pose.values = {1.0f, 2.0f, 3.0f, 0.0f, 0.0f, 0.0f, 1.0f, 17.0f};  // q = (w 0, z 1): yaw 180 deg
  msg.channels.push_back(pose);
  return msg;
}

TEST(MessageConversion, MatchPointsToRelocalizationRequest) {
  RelocalizationRequest r;
  std::string error;
  ASSERT_TRUE(relocalizationRequestFromMsg(matchPoints(), &r, &error)) << error;
  EXPECT_DOUBLE_EQ(r.timestamp, stampOf(FeatureFrame()).toSec());
  EXPECT_EQ(r.keyframe_index, 17);
  EXPECT_EQ(r.old_p, Eigen::Vector3d(1, 2, 3));
  EXPECT_NEAR(r.old_q.z(), 1.0, 1e-12);
  ASSERT_EQ(r.matches.size(), 3u);
  EXPECT_EQ(r.matches[2].feature_id, 42);
  EXPECT_NEAR(r.matches[2].old_normalized.y(), -0.4, 1e-6);
}

TEST(MessageConversion, MalformedMatchPointsAreRefused) {
  RelocalizationRequest r;
  std::string error;
  sensor_msgs::PointCloud no_pose = matchPoints();
  no_pose.channels.clear();
  EXPECT_FALSE(relocalizationRequestFromMsg(no_pose, &r, &error));
  EXPECT_NE(error.find("channel 0"), std::string::npos) << error;
  sensor_msgs::PointCloud nan_point = matchPoints();
  nan_point.points[1].x = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(relocalizationRequestFromMsg(nan_point, &r, &error));
  sensor_msgs::PointCloud zero_q = matchPoints();
  zero_q.channels[0].values[6] = 0.0f;
  EXPECT_FALSE(relocalizationRequestFromMsg(zero_q, &r, &error));
}

TEST(MessageConversion, ReloRelativePoseLayout) {
  RelocalizationResult result;
  result.keyframe_index = 23;
  result.relative_t = Eigen::Vector3d(0.5, -0.25, 0.125);
  result.relative_yaw = 0.3;
  const nav_msgs::Odometry msg = reloRelativePoseMsg(result, stampOf(FeatureFrame()));
  EXPECT_EQ(msg.header.stamp, stampOf(FeatureFrame()));
  EXPECT_DOUBLE_EQ(msg.pose.pose.position.y, -0.25);
  EXPECT_DOUBLE_EQ(msg.pose.pose.orientation.w, 1.0);
  EXPECT_DOUBLE_EQ(msg.twist.twist.linear.x, 0.3);
  EXPECT_DOUBLE_EQ(msg.twist.twist.linear.y, 23.0);
}

}  // namespace
}  // namespace ros_io
}  // namespace vins_estimator
