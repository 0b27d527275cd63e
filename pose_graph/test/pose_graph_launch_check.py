#!/usr/bin/python3
"""rostest checker of the pose graph in vins_estimator/launch/euroc.launch on the short simulated
bag (played at 2x): the pose_graph node subscribes, publishes /pose_graph/pose_graph_path with
one pose per keyframe and the corrected odometry, keeps vins_result_loop.csv in step with the
path (the original's format), and its keyframe trajectory scores against the ground truth."""
import os
import re
import subprocess
import sys
import threading
import time
import unittest

import rosbag
import rospy
import rostest
from nav_msgs.msg import Odometry, Path

TEST_UTILS_DIR = os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..",
                              "support_files", "test_utils")
sys.path.insert(0, os.path.realpath(TEST_UTILS_DIR))
from rostest_support import (count_lines, evaluate, figure, private_param,  # noqa: E402
                             wait_for_subscribers)
from short_bag import ensure_short_bag  # noqa: E402

PLAY_RATE = 2.0
MIN_KEYFRAMES = 10               # the 20 s bag gives a few dozen keyframes after the first 10
MIN_RECT_FRACTION = 0.8          # odometry_rect messages / estimator odometry messages
MAX_ATE_4DOF_M = 0.05            # keyframe trajectory (no loop expected in 20 s)
CSV_LINE = re.compile(r"^\d+(,-?\d+\.\d{5}){7},$")


class PoseGraphLaunch(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("pose_graph_launch_check", anonymous=True)
        cls.work_dir = private_param("work_dir")
        cls.repo_dir = private_param("repo_dir")
        cls.python = private_param("python")
        cls.output_dir = private_param("output_dir")
        cls.lock = threading.Lock()
        cls.paths, cls.rect, cls.odometry = [], 0, 0
        rospy.Subscriber("/pose_graph/pose_graph_path", Path, cls.on_path, queue_size=1000)
        rospy.Subscriber("/pose_graph/odometry_rect", Odometry, cls.on_rect, queue_size=5000)
        rospy.Subscriber("/vins_estimator/odometry", Odometry, cls.on_odometry, queue_size=5000)
        cls.bag, cls.ground_truth = ensure_short_bag(private_param("bag_dir"), cls.repo_dir,
                                                     cls.python)
        with rosbag.Bag(cls.bag) as bag:
            cls.bag_start, cls.bag_end = bag.get_start_time(), bag.get_end_time()
        missing = wait_for_subscribers({
            "/vins_estimator/keyframe_pose": ["/pose_graph"],
            "/vins_estimator/keyframe_point": ["/pose_graph"],
            "/vins_estimator/odometry": ["/pose_graph"],
            "/cam0/image_raw": ["/pose_graph", "/feature_tracker"],
            "/imu0": ["/vins_estimator"]}, timeout=60.0)
        if missing:
            raise RuntimeError("nodes not subscribed: %s" % missing)
        rospy.sleep(1.0)
        start = time.time()
        subprocess.run(["rosbag", "play", "--quiet", "--rate", str(PLAY_RATE), cls.bag], check=True)
        cls.play_wall_s = time.time() - start
        rospy.sleep(3.0)

    @classmethod
    def on_path(cls, msg):
        with cls.lock:
            cls.paths.append(msg)

    @classmethod
    def on_rect(cls, msg):
        with cls.lock:
            cls.rect += 1

    @classmethod
    def on_odometry(cls, msg):
        with cls.lock:
            cls.odometry += 1

    def last_path(self):
        with self.lock:
            self.assertTrue(self.paths, "no /pose_graph/pose_graph_path at all")
            return self.paths[-1]

    def test_1_publishes_the_keyframe_path(self):
        path = self.last_path()
        stamps = [p.header.stamp.to_sec() for p in path.poses]
        figure("keyframes in pose_graph_path", len(stamps), MIN_KEYFRAMES)
        self.assertGreaterEqual(len(stamps), MIN_KEYFRAMES)
        self.assertEqual(path.header.frame_id, "world")
        self.assertTrue(all(b > a for a, b in zip(stamps, stamps[1:])), "stamps not increasing")
        self.assertTrue(all(self.bag_start <= t <= self.bag_end for t in stamps))
        with self.lock:
            figure("pose_graph_path messages", len(self.paths), "(info)")

    def test_2_corrected_odometry(self):
        with self.lock:
            rect, odometry = self.rect, self.odometry
        self.assertGreater(odometry, 0)
        fraction = rect / float(odometry)
        figure("odometry_rect / estimator odometry", "%.2f" % fraction, MIN_RECT_FRACTION)
        self.assertGreaterEqual(fraction, MIN_RECT_FRACTION)

    def test_3_writes_vins_result_loop(self):
        csv = os.path.join(self.output_dir, "vins_result_loop.csv")
        self.assertTrue(os.path.isfile(csv), csv + " missing")
        with open(csv) as stream:
            lines = [line.rstrip("\n") for line in stream if line.strip()]
        path = self.last_path()
        figure("vins_result_loop.csv lines - path poses", len(lines) - len(path.poses), 0)
        self.assertEqual(len(lines), len(path.poses))
        for line in lines:
            self.assertRegex(line, CSV_LINE)
        stamps_ns = [int(line.split(",")[0]) for line in lines]
        path_ns = [p.header.stamp.to_nsec() for p in path.poses]
        self.assertEqual(stamps_ns, path_ns)
        report = evaluate(self.python, self.repo_dir, self.ground_truth, csv, "vins")
        figure("pose graph keyframes 4-DOF ATE RMSE, m", "%.4f" % report["ate_4dof_rmse"],
               MAX_ATE_4DOF_M)
        self.assertLessEqual(report["ate_4dof_rmse"], MAX_ATE_4DOF_M)

    def test_4_node_is_alive(self):
        result = subprocess.run(["rosnode", "ping", "-c", "1", "/pose_graph"],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                universal_newlines=True)
        self.assertEqual(result.returncode, 0, result.stdout)


if __name__ == "__main__":
    rostest.rosrun("pose_graph", "pose_graph_launch", PoseGraphLaunch)
