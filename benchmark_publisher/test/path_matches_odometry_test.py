#!/usr/bin/env python3
"""rostest: a fake estimator replays a ground-truth segment moved by a known yaw + translation
(plus small noise) on /vins_estimator/odometry; /benchmark_publisher/path must reproduce it."""
import math
import os
import sys
import unittest

import numpy as np
import rospy
import rostest
from nav_msgs.msg import Odometry, Path
from scipy.spatial.transform import Rotation

# The estimate's world frame, as euroc_rep105.launch names it: the ground truth must follow it.
ESTIMATE_FRAME = "odom"
POSITION_THRESHOLD = 0.01   # m
ANGLE_THRESHOLD_DEG = 0.5


def read_tum(path):
    data = np.loadtxt(path, comments="#")
    return data[:, 0], data[:, 1:4], Rotation.from_quat(data[:, 4:8])  # qx qy qz qw


class PathMatchesOdometry(unittest.TestCase):
    def setUp(self):
        rospy.init_node("path_matches_odometry_test", anonymous=True)
        self.ground_truth_file = rospy.get_param("~ground_truth_file")
        self.latest_path = None
        self.odometry_messages = []
        rospy.Subscriber("/benchmark_publisher/path", Path, self._on_path)
        rospy.Subscriber("/benchmark_publisher/odometry", Odometry, self.odometry_messages.append)
        self.publisher = rospy.Publisher("/vins_estimator/odometry", Odometry, queue_size=1000)

    def _on_path(self, message):
        self.latest_path = message

    def _fake_estimates(self):
        stamps, positions, rotations = read_tum(self.ground_truth_file)
        start = stamps[0] + rospy.get_param("~segment_start")
        duration = rospy.get_param("~segment_duration")
        rate = rospy.get_param("~odometry_rate")
        # Every ground-truth sample closest to the odometry rate's ticks.
        ticks = start + np.arange(0.0, duration, 1.0 / rate)
        ids = np.unique(np.searchsorted(stamps, ticks))
        offset = Rotation.from_euler("z", rospy.get_param("~yaw_deg"), degrees=True)
        translation = np.array(rospy.get_param("~translation"), dtype=float)
        rng = np.random.default_rng(5)
        noise = rospy.get_param("~position_noise")
        angle_noise = math.radians(rospy.get_param("~angle_noise_deg"))
        estimates = []
        for i in ids:
            position = offset.apply(positions[i]) + translation + rng.normal(0.0, noise, 3)
            orientation = Rotation.from_rotvec(rng.normal(0.0, angle_noise, 3)) * offset * rotations[i]
            estimates.append((stamps[i], position, orientation))
        return estimates

    def _wait_for(self, condition, timeout):
        deadline = rospy.Time.now() + rospy.Duration(timeout)
        while not rospy.is_shutdown() and not condition() and rospy.Time.now() < deadline:
            rospy.sleep(0.05)
        return condition()

    def test_path_matches_fake_odometry(self):
        if not os.path.exists(self.ground_truth_file):
            self.skipTest(f"real ground truth not found: {self.ground_truth_file}")
        estimates = self._fake_estimates()
        self.assertGreater(len(estimates), 50)
        self.assertTrue(self._wait_for(lambda: self.publisher.get_num_connections() > 0, 15.0),
                        "benchmark_publisher did not subscribe to /vins_estimator/odometry")
        for stamp, position, orientation in estimates:
            message = Odometry()
            message.header.stamp = rospy.Time.from_sec(stamp)
            message.header.frame_id = ESTIMATE_FRAME
            message.pose.pose.position.x, message.pose.pose.position.y, \
                message.pose.pose.position.z = position
            qx, qy, qz, qw = orientation.as_quat()
            o = message.pose.pose.orientation
            o.x, o.y, o.z, o.w = qx, qy, qz, qw
            self.publisher.publish(message)
            rospy.sleep(0.01)
        self.assertTrue(
            self._wait_for(lambda: self.latest_path is not None
                           and len(self.latest_path.poses) == len(estimates), 10.0),
            f"path has {0 if self.latest_path is None else len(self.latest_path.poses)} poses, "
            f"expected {len(estimates)}")

        path = self.latest_path
        self.assertEqual(path.header.frame_id, ESTIMATE_FRAME)
        self.assertTrue(all(pose.header.frame_id == ESTIMATE_FRAME for pose in path.poses))
        by_stamp = {round(stamp, 4): (position, orientation)
                    for stamp, position, orientation in estimates}
        max_position, max_angle = 0.0, 0.0
        for pose in path.poses:
            key = round(pose.header.stamp.to_sec(), 4)
            self.assertIn(key, by_stamp, f"path pose at {key} is not at an odometry stamp")
            position, orientation = by_stamp[key]
            p, o = pose.pose.position, pose.pose.orientation
            max_position = max(max_position, float(np.linalg.norm(np.array([p.x, p.y, p.z]) - position)))
            difference = Rotation.from_quat([o.x, o.y, o.z, o.w]) * orientation.inv()
            max_angle = max(max_angle, math.degrees(difference.magnitude()))
        print(f"  figure: path vs fake odometry max position error = {max_position:.2e} m "
              f"(threshold {POSITION_THRESHOLD})")
        print(f"  figure: path vs fake odometry max orientation error = {max_angle:.2e} deg "
              f"(threshold {ANGLE_THRESHOLD_DEG})")
        self.assertLess(max_position, POSITION_THRESHOLD)
        self.assertLess(max_angle, ANGLE_THRESHOLD_DEG)
        self.assertTrue(self._wait_for(lambda: len(self.odometry_messages) > 0, 2.0))
        self.assertTrue(all(m.header.frame_id == ESTIMATE_FRAME for m in self.odometry_messages))


if __name__ == "__main__":
    rostest.rosrun("benchmark_publisher", "path_matches_odometry", PathMatchesOdometry, sys.argv)
