#!/usr/bin/python3
"""rostest checker of vins_estimator/launch/tum_vi.launch (fisheye: 1, KANNALA_BRANDT 512x512, the
fisheye mask generated from the camera model as the repository ships none) on the short
simulated fisheye bag (short_bag.py, variant "fisheye"), played with `rosbag play` at 1x: the
estimator initializes, keeps publishing odometry at the feature rate, and its trajectory's ATE
(4-DOF and SE3 aligned) against the bag's ground truth stays under thresholds."""
import os
import sys
import threading
import unittest

import rosbag
import rospy
import rostest
from nav_msgs.msg import Odometry

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..",
                                "support_files", "test_utils"))
from rostest_support import (check_initialization, check_publishing, evaluate,  # noqa: E402
                             figure, play_through_pipeline, private_param, write_tum)
from short_bag import ensure_short_bag  # noqa: E402

# Thresholds from measured runs with margin (docs/benchmarks.md, section "Fisheye and
# omnidirectional cameras"): the node at 1x initializes at 1.1 s with a 4-DOF ATE of 0.010 m
# (SE3 0.008 m) on this bag.
MAX_INITIALIZATION_S = 5.0     # first odometry after the bag start
MIN_ODOMETRY_FRACTION = 0.8    # of the 10 Hz feature frames after initialization
MAX_ODOMETRY_GAP_S = 0.5
MAX_ATE_4DOF_M = 0.03
MAX_ATE_SE3_M = 0.03
MIN_COVERAGE = 0.8
FEATURE_RATE_HZ = 10.0         # freq of config/tum_vi/tum_vi_config.yaml
PLAY_RATE = 1.0


class TumViLaunch(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("tum_vi_launch_check", anonymous=True)
        cls.work_dir = private_param("work_dir")
        cls.repo_dir = private_param("repo_dir")
        cls.python = private_param("python")
        cls.lock = threading.Lock()
        cls.odometry = []
        rospy.Subscriber("/vins_estimator/odometry", Odometry, cls.on_odometry, queue_size=5000)
        cls.bag, cls.ground_truth = ensure_short_bag(os.path.join(cls.work_dir, "data"),
                                                     cls.repo_dir, cls.python, "fisheye")
        with rosbag.Bag(cls.bag) as bag:
            cls.bag_start, cls.bag_end = bag.get_start_time(), bag.get_end_time()
        cls.play_wall_s = play_through_pipeline(
            cls.bag, PLAY_RATE, " (did the tracker start with fisheye: 1?)")

    @classmethod
    def on_odometry(cls, msg):
        with cls.lock:
            cls.odometry.append(msg)

    def stamps(self):
        with self.lock:
            return [m.header.stamp.to_sec() for m in self.odometry]

    def test_1_initializes_and_keeps_publishing(self):
        stamps = self.stamps()
        check_initialization(self, stamps, self.bag_start, MAX_INITIALIZATION_S, "fisheye ")
        check_publishing(self, stamps, self.bag_end, FEATURE_RATE_HZ, MIN_ODOMETRY_FRACTION,
                         MAX_ODOMETRY_GAP_S, "fisheye ")

    def test_2_ate(self):
        with self.lock:
            odometry = list(self.odometry)
        self.assertTrue(odometry)
        tum = os.path.join(self.work_dir, "tum_vi_launch_odometry.tum")
        write_tum(tum, odometry)
        report = evaluate(self.python, self.repo_dir, self.ground_truth, tum, "tum")
        figure("fisheye node 4-DOF ATE RMSE, m", "%.4f" % report["ate_4dof_rmse"], MAX_ATE_4DOF_M)
        figure("fisheye node SE3 ATE RMSE, m", "%.4f" % report["ate_se3_rmse"], MAX_ATE_SE3_M)
        figure("fisheye node trajectory coverage", "%.3f" % report["coverage"], MIN_COVERAGE)
        self.assertLessEqual(report["ate_4dof_rmse"], MAX_ATE_4DOF_M)
        self.assertLessEqual(report["ate_se3_rmse"], MAX_ATE_SE3_M)
        self.assertGreaterEqual(report["coverage"], MIN_COVERAGE)


if __name__ == "__main__":
    rostest.rosrun("vins_estimator", "tum_vi_launch", TumViLaunch)
