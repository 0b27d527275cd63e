#!/usr/bin/python3
"""rostest checker of vins_estimator/launch/euroc.launch (feature_tracker + vins_estimator) on the
short simulated bag, played with `rosbag play` at 1x (real time): the estimator initializes within a few
seconds, keeps publishing at the feature rate, and its trajectory's 4-DOF ATE against the bag's
ground truth stays under a threshold. Then the offline runner on the same bag: two runs give
byte-identical CSVs, with an ATE close to the node's. Relocalization wiring: one keyframe's own
observations are sent back on /pose_graph/match_points as a loop to itself, and the estimator must
answer on relo_relative_pose with the echoed index and a near-identity relative pose."""
import filecmp
import math
import os
import shutil
import subprocess
import sys
import threading
import time
import unittest

import rosbag
import rospy
import rostest
from nav_msgs.msg import Odometry
from geometry_msgs.msg import Point32
from sensor_msgs.msg import ChannelFloat32, PointCloud

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..",
                                "support_files", "test_utils"))
from rostest_support import (check_initialization, check_publishing, count_lines,  # noqa: E402
                             evaluate, figure, play_through_pipeline, private_param, write_tum)
from short_bag import ensure_short_bag  # noqa: E402

# Thresholds, from measured runs with margin (docs/benchmarks.md, section vins_estimator node):
# the 20 s bag initializes at 1.1-1.5 s with a 4-DOF ATE of 0.007-0.008 m at 1x (0.005 m
# offline, |offline - node| 0.002-0.003 m); about 2.5x, as the node runs at 1x on a loaded CI.
MAX_INITIALIZATION_S = 5.0     # first odometry after the bag start
MIN_ODOMETRY_FRACTION = 0.8    # of the 10 Hz feature frames after initialization
MAX_ODOMETRY_GAP_S = 0.5
MAX_ATE_4DOF_M = 0.02
MIN_COVERAGE = 0.85
MAX_NODE_OFFLINE_ATE_DIFFERENCE_M = 0.008
# The solver kernels' baseline build (VINS_CPU_BASELINE=1, what a CPU without AVX2 + FMA runs)
# against the build this CPU picks: the same algebra, rounded differently.
MAX_BASELINE_BUILD_ATE_DIFFERENCE_M = 0.003
FEATURE_RATE_HZ = 10.0         # freq of config/euroc/euroc_config.yaml
PLAY_RATE = 1.0                # real time, as users play bags: tracker + estimator + pose graph keep up
RELOCALIZATION_AFTER_KEYFRAMES = 5   # the loop to itself is sent for a later keyframe
RELOCALIZATION_INDEX = 777           # a pose graph index, echoed in relo_relative_pose
MAX_RELOCALIZATION_TRANSLATION_M = 0.05
MAX_RELOCALIZATION_ROTATION_DEG = 1.0


UNKNOWN_VARIANCE = 1e6  # vins_estimator/odometry_covariance.h: kUnknownVariance


class EurocLaunch(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("euroc_launch_check", anonymous=True)
        cls.work_dir = private_param("work_dir")
        cls.repo_dir = private_param("repo_dir")
        cls.python = private_param("python")
        cls.offline_exe = private_param("offline_exe")
        cls.config_path = private_param("config_path")
        cls.node_output_dir = private_param("node_output_dir")
        cls.lock = threading.Lock()
        cls.odometry, cls.propagated, cls.keyframe_points = [], 0, []
        cls.attitude_only = []
        cls.keyframe_poses, cls.relocalization_sent, cls.relocalization_results = {}, None, []
        cls.match_points_pub = rospy.Publisher("/pose_graph/match_points", PointCloud,
                                               queue_size=10)
        rospy.Subscriber("/vins_estimator/odometry", Odometry, cls.on_odometry, queue_size=5000)
        rospy.Subscriber("/vins_estimator/imu_propagate", Odometry, cls.on_propagated,
                         queue_size=5000)
        rospy.Subscriber("/vins_estimator/keyframe_pose", Odometry, cls.on_keyframe_pose,
                         queue_size=1000)
        rospy.Subscriber("/vins_estimator/keyframe_point", PointCloud, cls.on_keyframe_point,
                         queue_size=1000)
        rospy.Subscriber("/vins_estimator/relo_relative_pose", Odometry, cls.on_relocalization,
                         queue_size=100)

        cls.bag, cls.ground_truth = ensure_short_bag(os.path.join(cls.work_dir, "data"),
                                                     cls.repo_dir, cls.python)
        with rosbag.Bag(cls.bag) as bag:
            cls.bag_start, cls.bag_end = bag.get_start_time(), bag.get_end_time()
        cls.play_wall_s = play_through_pipeline(cls.bag, PLAY_RATE)
        cls.offline_results = None

    @classmethod
    def on_odometry(cls, msg):
        with cls.lock:
            cls.odometry.append(msg)

    @classmethod
    def on_propagated(cls, msg):
        # Before the first initialization imu_propagate carries the IMU-only attitude, its
        # position and velocity marked unknown (variance 1e6); after it the velocity is known.
        with cls.lock:
            if msg.twist.covariance[0] >= UNKNOWN_VARIANCE:
                cls.attitude_only.append(msg)
            else:
                cls.propagated += 1

    @classmethod
    def on_keyframe_pose(cls, msg):
        with cls.lock:
            cls.keyframe_poses[msg.header.stamp] = msg.pose.pose

    @classmethod
    def on_keyframe_point(cls, msg):
        with cls.lock:
            cls.keyframe_points.append(msg)
            pose = cls.keyframe_poses.get(msg.header.stamp)
            if (cls.relocalization_sent is not None or pose is None or
                    len(cls.keyframe_points) < RELOCALIZATION_AFTER_KEYFRAMES):
                return
            cls.relocalization_sent = msg.header.stamp
        # The pose graph's match_points layout: (old x, y, current feature id) per point; channel
        # 0 = old pose [t, q(w x y z)] and the current keyframe's index. Old = the keyframe itself.
        matches = PointCloud()
        matches.header = msg.header
        for channel in msg.channels:
            x, y, _, _, feature_id = channel.values
            matches.points.append(Point32(x, y, feature_id))
        p, q = pose.position, pose.orientation
        matches.channels.append(ChannelFloat32(name="pose_and_index", values=[
            p.x, p.y, p.z, q.w, q.x, q.y, q.z, RELOCALIZATION_INDEX]))
        cls.match_points_pub.publish(matches)

    @classmethod
    def on_relocalization(cls, msg):
        with cls.lock:
            cls.relocalization_results.append(msg)

    def stamps(self):
        with self.lock:
            return [m.header.stamp.to_sec() for m in self.odometry]

    def test_1_initializes_quickly(self):
        check_initialization(self, self.stamps(), self.bag_start, MAX_INITIALIZATION_S)

    def test_2_keeps_publishing(self):
        stamps = self.stamps()
        check_publishing(self, stamps, self.bag_end, FEATURE_RATE_HZ, MIN_ODOMETRY_FRACTION,
                         MAX_ODOMETRY_GAP_S)
        # The node's CSV has one line per published odometry.
        csv = os.path.join(self.node_output_dir, "vins_result_no_loop.csv")
        lines = count_lines(csv)
        figure("node CSV lines - odometry messages", lines - len(stamps), "0 +- 2")
        self.assertLessEqual(abs(lines - len(stamps)), 2)
        # IMU-rate output: about 200 Hz once initialized.
        rate = self.propagated / (self.bag_end - stamps[0])  # per second of bag time
        figure("imu_propagate rate, Hz", "%.0f" % rate, 100)
        self.assertGreaterEqual(rate, 100.0)

    def test_2b_covariance_and_attitude_before_initialization(self):
        with self.lock:
            odometry, attitude_only = list(self.odometry), list(self.attitude_only)
        self.assertTrue(attitude_only, "no IMU-only attitude on imu_propagate before initialization")
        first_odometry = odometry[0].header.stamp.to_sec()
        figure("IMU-only attitude messages before the first odometry",
               sum(m.header.stamp.to_sec() < first_odometry for m in attitude_only), "> 0")
        for m in attitude_only[-5:]:
            q = m.pose.pose.orientation
            # Roll and pitch from gravity: the bag starts at rest, near level (EuRoC's IMU z is
            # not vertical: check only that the attitude is a unit quaternion with finite tilt).
            self.assertAlmostEqual(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, places=6)
            cov = m.pose.covariance
            self.assertGreaterEqual(cov[0], UNKNOWN_VARIANCE)    # x
            self.assertGreaterEqual(cov[35], UNKNOWN_VARIANCE)   # yaw
            self.assertLess(cov[21], 0.1)                        # roll known
        # The odometry's covariance is filled after initialization: positive, symmetric, with
        # position, tilt and velocity known (the angular rate is not in /odometry: unknown).
        filled = [m for m in odometry if m.twist.covariance[0] < UNKNOWN_VARIANCE]
        figure("odometry messages with a covariance", "%d of %d" % (len(filled), len(odometry)),
               "all but 2")
        self.assertGreaterEqual(len(filled), len(odometry) - 2)
        for m in filled[-10:]:
            for cov in (m.pose.covariance, m.twist.covariance):
                for i in range(6):
                    self.assertGreater(cov[7 * i], 0.0)
                    for j in range(6):
                        self.assertAlmostEqual(cov[6 * i + j], cov[6 * j + i], delta=1e-9)
            pose, twist = m.pose.covariance, m.twist.covariance
            for i in range(3):
                self.assertLess(pose[7 * i], 1.0)         # position within a metre
                self.assertLess(twist[7 * i], 0.1)        # velocity
                self.assertGreaterEqual(twist[7 * (i + 3)], UNKNOWN_VARIANCE)  # no rate here
            self.assertLess(pose[21], 1e-2)               # roll
            self.assertLess(pose[28], 1e-2)               # pitch

    def test_3_keyframe_point_layout(self):
        with self.lock:
            clouds = list(self.keyframe_points)
        self.assertTrue(clouds, "no /vins_estimator/keyframe_point")
        for cloud in clouds:
            self.assertEqual(len(cloud.channels), len(cloud.points))
            for channel in cloud.channels:
                self.assertEqual(len(channel.values), 5)  # x, y, u, v, id

    def test_4_node_ate(self):
        with self.lock:
            odometry = list(self.odometry)
        self.assertTrue(odometry)
        tum = os.path.join(self.work_dir, "euroc_launch_odometry.tum")
        write_tum(tum, odometry)
        report = evaluate(self.python, self.repo_dir, self.ground_truth, tum, "tum")
        type(self).node_ate = report["ate_4dof_rmse"]
        figure("node 4-DOF ATE RMSE, m", "%.4f" % report["ate_4dof_rmse"], MAX_ATE_4DOF_M)
        figure("node trajectory coverage", "%.3f" % report["coverage"], MIN_COVERAGE)
        self.assertLessEqual(report["ate_4dof_rmse"], MAX_ATE_4DOF_M)
        self.assertGreaterEqual(report["coverage"], MIN_COVERAGE)

    def test_6_relocalization_round_trip(self):
        with self.lock:
            sent, results = self.relocalization_sent, list(self.relocalization_results)
        self.assertIsNotNone(sent, "no keyframe with a known pose to send a loop for")
        figure("relo_relative_pose answers to one match_points", len(results), 1)
        self.assertEqual(len(results), 1)
        result = results[0]
        self.assertEqual(int(round(result.twist.twist.linear.y)), RELOCALIZATION_INDEX)
        t, q = result.pose.pose.position, result.pose.pose.orientation
        translation = math.sqrt(t.x ** 2 + t.y ** 2 + t.z ** 2)
        rotation_deg = math.degrees(2.0 * math.acos(min(1.0, abs(q.w))))
        figure("relocalization to itself: translation, m", "%.4f" % translation,
               MAX_RELOCALIZATION_TRANSLATION_M)
        figure("relocalization to itself: rotation, deg", "%.3f" % rotation_deg,
               MAX_RELOCALIZATION_ROTATION_DEG)
        self.assertLessEqual(translation, MAX_RELOCALIZATION_TRANSLATION_M)
        self.assertLessEqual(rotation_deg, MAX_RELOCALIZATION_ROTATION_DEG)

    def run_offline(self, name, env=None):
        output = os.path.join(self.work_dir, "offline_" + name)
        shutil.rmtree(output, ignore_errors=True)
        start = time.time()
        result = subprocess.run([self.offline_exe, self.config_path, self.bag, "--output-dir",
                                 output, "--progress", "0"], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, universal_newlines=True,
                                env=dict(os.environ, **(env or {})))
        print(result.stdout)
        sys.stdout.flush()
        self.last_offline_log = result.stdout
        self.assertEqual(result.returncode, 0, "vins_offline failed")
        return os.path.join(output, "vins_result_no_loop.csv"), time.time() - start

    def test_5_offline_is_deterministic_and_agrees(self):
        first, first_s = self.run_offline("first")
        second, second_s = self.run_offline("second")
        identical = filecmp.cmp(first, second, shallow=False)
        figure("offline runs with identical CSVs", int(identical), 1)
        figure("offline run wall time, s", "%.1f / %.1f" % (first_s, second_s), "(info)")
        self.assertTrue(identical, "two offline runs on the same bag differ")
        self.assertGreater(count_lines(first), 0)

        type(self).offline_ate = self.check_offline_ate(
            first, "offline", "node_ate", "node", "test_4", MAX_NODE_OFFLINE_ATE_DIFFERENCE_M)

    def test_7_baseline_kernel_build_agrees(self):
        csv, _ = self.run_offline("baseline_kernels", {"VINS_CPU_BASELINE": "1"})
        self.assertIn("solver kernels: baseline (VINS_CPU_BASELINE=1)", self.last_offline_log)
        self.assertGreater(count_lines(csv), 0)
        self.check_offline_ate(csv, "offline with the baseline kernels", "offline_ate",
                               "this CPU's build offline", "test_5",
                               MAX_BASELINE_BUILD_ATE_DIFFERENCE_M)

    def check_offline_ate(self, csv, label, reference_attribute, reference_label,
                          reference_test, max_difference):
        """The run's 4-DOF ATE: within MAX_ATE_4DOF_M, and within max_difference of the one an
        earlier test stored as reference_attribute. Returns it."""
        ate = evaluate(self.python, self.repo_dir, self.ground_truth, csv, "vins")["ate_4dof_rmse"]
        figure(label + " 4-DOF ATE RMSE, m", "%.4f" % ate, MAX_ATE_4DOF_M)
        self.assertLessEqual(ate, MAX_ATE_4DOF_M)
        reference = getattr(type(self), reference_attribute, None)
        self.assertIsNotNone(reference, "the %s ATE was not measured (%s failed)"
                             % (reference_label, reference_test))
        difference = abs(ate - reference)
        figure("|%s - %s| 4-DOF ATE, m" % (label, reference_label), "%.4f" % difference,
               max_difference)
        self.assertLessEqual(difference, max_difference)
        return ate


if __name__ == "__main__":
    rostest.rosrun("vins_estimator", "euroc_launch", EurocLaunch)
