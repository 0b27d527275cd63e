#!/usr/bin/python3
"""rostest checker of vins_estimator/launch/euroc_rep105.launch on the short simulated bag at 1x:
the outputs fit a REP 105 tf tree. tf resolves map -> odom -> imu_link -> base_link and
imu_link -> vins_camera (the estimator sends odom -> imu_link, the launch's static transform
imu_link -> base_link, the pose graph map -> odom); the odometry is in odom with child imu_link,
its twist in imu_link (checked against the velocity the poses themselves show); the pose graph's
corrected outputs are in map and its uncorrected VIO path in odom."""
import math
import os
import sys
import threading
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from nav_msgs.msg import Odometry, Path

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..",
                                "support_files", "test_utils"))
from rostest_support import figure, play_through_pipeline, private_param  # noqa: E402
from short_bag import ensure_short_bag  # noqa: E402

ODOM, IMU, BASE, CAMERA, MAP = "odom", "imu_link", "base_link", "vins_camera", "map"
BASE_IN_IMU = np.array([0.1, 0.0, -0.05])  # rep105_launch.test's base_link_in_imu
# The child-frame twist against the velocity of the poses (central differences of 10 Hz poses
# on a smooth trajectory): m/s.
MAX_TWIST_DIFFERENCE_MPS = 0.1


def rotation(q):
    x, y, z, w = q.x, q.y, q.z, q.w
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


class Rep105Launch(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("rep105_launch_check", anonymous=True)
        work_dir = private_param("work_dir")
        cls.lock = threading.Lock()
        cls.odometry, cls.corrected, cls.paths = [], [], {}
        cls.tf_buffer = tf2_ros.Buffer(cache_time=rospy.Duration(120.0))
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        rospy.Subscriber("/vins_estimator/odometry", Odometry, cls.on_odometry, queue_size=5000)
        rospy.Subscriber("/pose_graph/odometry_rect", Odometry, cls.on_corrected, queue_size=5000)
        for name in ("pose_graph_path", "no_loop_path"):
            rospy.Subscriber("/pose_graph/" + name, Path, cls.on_path, name, queue_size=100)
        bag, _ = ensure_short_bag(os.path.join(work_dir, "data"), private_param("repo_dir"),
                                  private_param("python"))
        play_through_pipeline(bag, 1.0)

    @classmethod
    def on_odometry(cls, msg):
        with cls.lock:
            cls.odometry.append(msg)

    @classmethod
    def on_corrected(cls, msg):
        with cls.lock:
            cls.corrected.append(msg)

    @classmethod
    def on_path(cls, msg, name):
        with cls.lock:
            cls.paths[name] = msg

    def test_1_tf_tree(self):
        with self.lock:
            stamp = self.odometry[-1].header.stamp
        for parent, child in ((MAP, ODOM), (ODOM, IMU), (IMU, BASE), (IMU, CAMERA), (ODOM, BASE),
                              (MAP, BASE)):
            ok = self.tf_buffer.can_transform(parent, child, stamp, rospy.Duration(2.0))
            figure("tf %s -> %s at the last odometry" % (parent, child), ok, True)
            self.assertTrue(ok, "tf cannot resolve %s -> %s" % (parent, child))
        # odom -> base_link is the odometry's pose moved by the static offset.
        t = self.tf_buffer.lookup_transform(ODOM, BASE, stamp).transform.translation
        pose = self.odometry[-1].pose.pose
        p = pose.position
        expected = np.array([p.x, p.y, p.z]) + rotation(pose.orientation).dot(BASE_IN_IMU)
        error = float(np.linalg.norm(np.array([t.x, t.y, t.z]) - expected))
        figure("odom -> base_link vs odometry + static offset (m)", "%.2e" % error, 1e-6)
        self.assertLess(error, 1e-6)

    def test_2_odometry_frames_and_child_frame_twist(self):
        with self.lock:
            odometry = list(self.odometry)
        self.assertGreater(len(odometry), 50)
        for m in odometry:
            self.assertEqual(m.header.frame_id, ODOM)
            self.assertEqual(m.child_frame_id, IMU)
        worst = 0.0
        for before, m, after in zip(odometry, odometry[1:], odometry[2:]):
            dt = after.header.stamp.to_sec() - before.header.stamp.to_sec()
            if not 0.15 < dt < 0.25:  # two 10 Hz frames apart (no dropped frame between)
                continue
            a, b = before.pose.pose.position, after.pose.pose.position
            v_world = np.array([b.x - a.x, b.y - a.y, b.z - a.z]) / dt
            v_child = rotation(m.pose.pose.orientation).T.dot(v_world)
            twist = m.twist.twist.linear
            worst = max(worst, float(np.linalg.norm(v_child - [twist.x, twist.y, twist.z])))
        figure("child-frame twist - pose velocity, worst (m/s)", "%.3f" % worst,
               MAX_TWIST_DIFFERENCE_MPS)
        self.assertLess(worst, MAX_TWIST_DIFFERENCE_MPS)

    def test_3_pose_graph_frames(self):
        with self.lock:
            corrected, paths = list(self.corrected), dict(self.paths)
        self.assertTrue(corrected, "no /pose_graph/odometry_rect")
        for m in corrected:
            self.assertEqual(m.header.frame_id, MAP)
            self.assertEqual(m.child_frame_id, IMU)
        self.assertEqual(paths["pose_graph_path"].header.frame_id, MAP)
        self.assertEqual(paths["no_loop_path"].header.frame_id, ODOM)
        # Without a loop the correction is the identity: map -> odom is about the identity.
        tf = self.tf_buffer.lookup_transform(MAP, ODOM, rospy.Time(0)).transform
        offset = math.sqrt(tf.translation.x ** 2 + tf.translation.y ** 2 + tf.translation.z ** 2)
        figure("map -> odom translation without loops (m)", "%.3f" % offset, "< 1")
        self.assertLess(offset, 1.0)


if __name__ == "__main__":
    rostest.rosrun("vins_estimator", "rep105_launch", Rep105Launch)
