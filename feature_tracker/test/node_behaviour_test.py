#!/usr/bin/python3
"""rostest: plays a bag of the real EuRoC images (with a time jump and bad messages) to the
feature_tracker node and checks its output: rate, message layout, restart, survival."""
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import rosnode
import rospy
import rostest
from sensor_msgs.msg import Image, PointCloud
from std_msgs.msg import Bool

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import make_test_bag  # noqa: E402

CHANNELS = ["id_of_point", "u_of_point", "v_of_point", "velocity_x_of_point",
            "velocity_y_of_point"]
FREQ = 10.0  # config/euroc/euroc_config.yaml


def figure(what, value, threshold):
    print("  figure: %s = %s (threshold %s)" % (what, value, threshold))
    sys.stdout.flush()


class NodeBehaviour(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("feature_tracker_node_test", anonymous=True)
        cls.lock = threading.Lock()
        cls.clouds, cls.restarts, cls.track_images = [], [], []
        rospy.Subscriber("/feature_tracker/feature", PointCloud, cls.on_cloud, queue_size=1000)
        rospy.Subscriber("/feature_tracker/restart", Bool, cls.on_restart, queue_size=100)
        rospy.Subscriber("/feature_tracker/feature_img", Image, cls.on_track_image,
                         queue_size=1000)
        cls.workdir = tempfile.mkdtemp(prefix="feature_tracker_rostest_")
        cam0 = make_test_bag.default_cam0_dir()
        cls.info = None
        if os.path.isfile(os.path.join(cam0, "data.csv")):
            cls.bag = os.path.join(cls.workdir, "feature_tracker_test.bag")
            cls.info = make_test_bag.write_test_bag(cls.bag, cam0)
            cls.play()

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.workdir, ignore_errors=True)

    @classmethod
    def on_cloud(cls, msg):
        with cls.lock:
            cls.clouds.append((rospy.get_time(), msg))

    @classmethod
    def on_restart(cls, msg):
        with cls.lock:
            cls.restarts.append((rospy.get_time(), msg.data))

    @classmethod
    def on_track_image(cls, msg):
        with cls.lock:
            cls.track_images.append(msg)

    @classmethod
    def play(cls):
        # Start playing once the node listens to the image topic and our subscribers are wired.
        deadline = time.time() + 20.0
        while time.time() < deadline:
            master_topics = dict(rospy.get_published_topics())
            if "/feature_tracker/feature" in master_topics and \
                    "/feature_tracker/feature_img" in master_topics:
                break
            time.sleep(0.2)
        time.sleep(1.0)
        subprocess.run(["rosbag", "play", "--quiet", cls.bag], check=True, timeout=40,
                       stdout=subprocess.DEVNULL)
        # Let the node finish the queue.
        time.sleep(1.5)

    def setUp(self):
        if self.info is None:
            self.skipTest("EuRoC images missing: " + make_test_bag.default_cam0_dir())

    def stamps(self):
        with self.lock:
            return [m.header.stamp.to_sec() for _, m in self.clouds]

    def test_publishes_at_freq(self):
        stamps = self.stamps()
        jump_time = self.info["stamps"][self.info["jump_index"]]
        for segment, (lo, hi) in (("before the jump", (self.info["stamps"][0], jump_time)),
                                  ("after the jump", (jump_time, self.info["stamps"][-1] + 1))):
            inside = [s for s in stamps if lo <= s < hi]
            self.assertGreater(len(inside), 5, segment)
            # Published frames over the stamps they span (first..last published, inclusive).
            rate = (len(inside) - 1) / (inside[-1] - inside[0])
            figure("feature message rate %s" % segment, "%.2f Hz" % rate, "10 +- 10%")
            self.assertAlmostEqual(rate, FREQ, delta=0.1 * FREQ)
        total = len(stamps)
        figure("feature messages", total, ">= 40")
        self.assertGreaterEqual(total, 40)
        self.assertEqual(sorted(stamps), stamps, "stamps out of order")

    def test_message_layout(self):
        with self.lock:
            clouds = [m for _, m in self.clouds]
        self.assertTrue(clouds)
        for m in clouds:
            self.assertEqual(m.header.frame_id, "world")
            self.assertEqual([c.name for c in m.channels], CHANNELS)
            for c in m.channels:
                self.assertEqual(len(c.values), len(m.points))
            for p in m.points:
                self.assertEqual(p.z, 1.0)
            ids = m.channels[0].values
            self.assertEqual(len(set(ids)), len(ids), "duplicate ids in a message")
            for u, v in zip(m.channels[1].values, m.channels[2].values):
                self.assertTrue(0 <= u < 752 and 0 <= v < 480)
        mean = sum(len(m.points) for m in clouds) / len(clouds)
        figure("mean points per feature message", "%.1f" % mean, ">= 100")
        self.assertGreaterEqual(mean, 100)
        with self.lock:
            images = list(self.track_images)
        figure("feature_img messages", len(images), "== feature messages %d" % len(clouds))
        self.assertEqual(len(images), len(clouds))
        self.assertEqual(images[0].encoding, "bgr8")

    def test_tracks_restart_after_time_gap(self):
        # A forward jump of the stamps is a gap in the same stream: the tracks restart, but no
        # restart request goes to the estimator (it bridges the gap with the IMU); only stamps
        # going back in time are a new stream.
        with self.lock:
            restarts = list(self.restarts)
            clouds = list(self.clouds)
        figure("restart messages after a forward gap", len(restarts), "0")
        self.assertEqual(len(restarts), 0)
        jump_time = self.info["stamps"][self.info["jump_index"]]
        before = [(t, m) for t, m in clouds if m.header.stamp.to_sec() < jump_time]
        after = [(t, m) for t, m in clouds if m.header.stamp.to_sec() >= jump_time]
        self.assertTrue(before and after)
        # New tracks: no id from before the gap comes back.
        old_ids = set(v for _, m in before for v in m.channels[0].values)
        new_ids = set(v for _, m in after for v in m.channels[0].values)
        figure("ids shared across the gap", len(old_ids & new_ids), "0")
        self.assertFalse(old_ids & new_ids)

    def test_tracks_8uc1_images(self):
        stamps = self.stamps()
        first = self.info["stamps"][make_test_bag.UC1_FIRST_INDEX]
        last = self.info["stamps"][make_test_bag.UC1_LAST_INDEX - 1]
        inside = [s for s in stamps if first <= s <= last]
        # 10 images at 20 Hz, published at 10 Hz: ~5 messages.
        figure("feature messages from the 8UC1 images", len(inside), ">= 3")
        self.assertGreaterEqual(len(inside), 3)

    def test_survives_bad_messages(self):
        # Bad images come at indices 20, 30 and 40; features must keep flowing after them.
        stamps = self.stamps()
        after_bad = [s for s in stamps if s > self.info["stamps"][make_test_bag.TRUNCATED_INDEX]]
        figure("feature messages after the bad images", len(after_bad), ">= 20")
        self.assertGreaterEqual(len(after_bad), 20)
        alive = rosnode.rosnode_ping("/feature_tracker", max_count=1)
        self.assertTrue(alive, "feature_tracker node died")


if __name__ == "__main__":
    rostest.rosrun("feature_tracker", "node_behaviour", NodeBehaviour)
