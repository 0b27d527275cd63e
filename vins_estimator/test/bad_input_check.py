#!/usr/bin/python3
"""rostest: bad input to the vins_estimator node (with the feature tracker, as in euroc.launch).
Plays the short simulated bag itself at 2x and injects: a feature frame before any IMU and a
malformed feature message, a duplicated and a backwards IMU stamp, an IMU sample with NaNs, and
a 1 s IMU gap. The node must stay up, say what happened in its log, and ride through all of it
without a reset: odometry goes on, frames inside the IMU gap included (bridged). The fault
classes in full, with the pose jumps scored, are in fault_suite_check.py."""
import copy
import math
import os
import sys
import threading
import time
import unittest

import rosbag
import rosnode
import rospy
import rostest
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import ChannelFloat32, Image, Imu, PointCloud
from geometry_msgs.msg import Point32

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..",
                                "support_files", "test_utils"))
from rostest_support import figure, private_param, wait_for_subscribers  # noqa: E402
from short_bag import ensure_short_bag  # noqa: E402

PLAY_RATE = 2.0
# Injection times, s of bag time after the bag start.
DUPLICATE_AT = 2.5
BACKWARDS_AT = 5.0  # the node throttles warnings to 1 Hz per kind, so this one must show too
NAN_AT = 6.0
GAP_FROM, GAP_TO = 8.0, 9.0
MAX_ODOMETRY_PAUSE_S = 0.5   # stamps, after initialization (10 Hz frames)
MIN_ODOMETRY_AFTER_GAP = 30   # messages

# What the node must have logged (substrings of its messages on /rosout).
EXPECTED_LOG = {
    "frame before IMU": "arrived before any IMU sample",
    "malformed features": "malformed feature message",
    "duplicated IMU": "duplicated timestamp",
    "backwards IMU": "older than the previous one",
    "NaN IMU": "non-finite value: dropped",
    "IMU gap": "IMU gap of",
}

CHANNELS = ["id_of_point", "u_of_point", "v_of_point", "velocity_x_of_point",
            "velocity_y_of_point"]


def feature_message(stamp, channels=5):
    msg = PointCloud()
    msg.header.stamp = stamp
    msg.header.frame_id = "world"
    for i in range(10):
        msg.points.append(Point32(x=0.01 * i, y=-0.02 * i, z=1.0))
    for name in CHANNELS[:channels]:
        msg.channels.append(ChannelFloat32(name=name, values=[float(i) for i in range(10)]))
    return msg


class BadInput(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("bad_input_check", anonymous=True)
        work_dir = private_param("work_dir")
        cls.bag, _ = ensure_short_bag(os.path.join(work_dir, "data"), private_param("repo_dir"),
                                      private_param("python"))
        cls.lock = threading.Lock()
        cls.odometry_stamps, cls.log_lines = [], []
        rospy.Subscriber("/vins_estimator/odometry", Odometry, cls.on_odometry, queue_size=5000)
        # Every node publishes its log on /rosout (rosout aggregates it to /rosout_agg).
        rospy.Subscriber("/rosout", Log, cls.on_log, queue_size=5000)
        image_pub = rospy.Publisher("/cam0/image_raw", Image, queue_size=100)
        imu_pub = rospy.Publisher("/imu0", Imu, queue_size=2000)
        feature_pub = rospy.Publisher("/feature_tracker/feature", PointCloud, queue_size=10)
        missing = wait_for_subscribers({"/imu0": ["/vins_estimator"],
                                        "/feature_tracker/feature": ["/vins_estimator"],
                                        "/cam0/image_raw": ["/feature_tracker"]}, timeout=60.0)
        if missing:
            raise RuntimeError("nodes not subscribed: %s" % missing)
        deadline = time.time() + 10.0
        while time.time() < deadline and (imu_pub.get_num_connections() == 0 or
                                          image_pub.get_num_connections() == 0 or
                                          feature_pub.get_num_connections() == 0):
            time.sleep(0.1)
        rospy.sleep(1.0)

        with rosbag.Bag(cls.bag) as bag:
            messages = list(bag.read_messages(topics=["/cam0/image_raw", "/imu0"]))
        t0 = messages[0][2].to_sec()
        cls.bag_start = t0

        # Before any IMU: a valid frame (ignored) and a malformed one (refused).
        feature_pub.publish(feature_message(rospy.Time.from_sec(t0 - 0.5)))
        feature_pub.publish(feature_message(rospy.Time.from_sec(t0 - 0.4), channels=4))
        rospy.sleep(0.5)

        injected = set()
        previous_imu = []
        wall_start = time.time()
        for topic, msg, stamp in messages:
            offset = stamp.to_sec() - t0
            delay = wall_start + offset / PLAY_RATE - time.time()
            if delay > 0:
                time.sleep(delay)
            if rospy.is_shutdown():
                break
            if topic == "/cam0/image_raw":
                image_pub.publish(msg)
                continue
            if GAP_FROM <= offset < GAP_TO:
                continue  # the gap: images go on, IMU does not
            imu_pub.publish(msg)
            previous_imu.append(msg)
            if offset >= DUPLICATE_AT and "duplicate" not in injected:
                imu_pub.publish(msg)
                injected.add("duplicate")
            if offset >= BACKWARDS_AT and "backwards" not in injected:
                imu_pub.publish(previous_imu[-20])
                injected.add("backwards")
            if offset >= NAN_AT and "nan" not in injected:
                broken = copy.deepcopy(msg)
                broken.header.stamp = rospy.Time.from_sec(stamp.to_sec() + 0.001)
                broken.linear_acceleration.x = math.nan
                imu_pub.publish(broken)
                injected.add("nan")
            del previous_imu[:-50]
        rospy.sleep(3.0)

    @classmethod
    def on_odometry(cls, msg):
        with cls.lock:
            cls.odometry_stamps.append(msg.header.stamp.to_sec())

    @classmethod
    def on_log(cls, msg):
        if msg.name == "/vins_estimator":
            with cls.lock:
                cls.log_lines.append(msg.msg)

    def test_node_survived(self):
        alive = rosnode.rosnode_ping("/vins_estimator", max_count=1, verbose=False)
        figure("vins_estimator alive after bad input", int(alive), 1)
        self.assertTrue(alive)

    def test_rides_through_bad_input(self):
        with self.lock:
            stamps = sorted(t - self.bag_start for t in self.odometry_stamps)
        self.assertTrue(stamps, "no odometry at all")
        after_gap = [t for t in stamps if t > GAP_TO]
        in_gap = [t for t in stamps if GAP_FROM < t <= GAP_TO]
        pause = max(b - a for a, b in zip(stamps, stamps[1:])) if len(stamps) > 1 else 0.0
        figure("longest odometry pause after initialization, s", "%.2f" % pause,
               MAX_ODOMETRY_PAUSE_S)
        figure("odometry messages inside the 1 s IMU gap (bridged)", len(in_gap), ">= 5")
        figure("odometry messages after the gap", len(after_gap), MIN_ODOMETRY_AFTER_GAP)
        self.assertLessEqual(pause, MAX_ODOMETRY_PAUSE_S)
        self.assertGreaterEqual(len(in_gap), 5)
        self.assertGreaterEqual(len(after_gap), MIN_ODOMETRY_AFTER_GAP)

    def test_bad_input_is_logged(self):
        with self.lock:
            lines = list(self.log_lines)
        missing = [what for what, text in EXPECTED_LOG.items()
                   if not any(text in line for line in lines)]
        figure("bad-input kinds reported in the node's log", len(EXPECTED_LOG) - len(missing),
               len(EXPECTED_LOG))
        self.assertFalse(missing, "not reported: %s; log: %s" % (missing, lines[-40:]))


if __name__ == "__main__":
    rostest.rosrun("vins_estimator", "bad_input", BadInput)
