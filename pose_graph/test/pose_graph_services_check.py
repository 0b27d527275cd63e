#!/usr/bin/python3
"""rostest checker of the pose_graph node's map services in pose_graph_launch.test (rostest
starts the nodes afresh for each test): after the short bag at 2x, the autosave (every 2 s in
this config) has written a valid map into pose_graph_save_path, ~save_map writes a valid map (format tag, checksum, one line per keyframe of the path), ~reset drops the session,
~load_map brings the saved map back as the base session, and a corrupt map is refused through
~load_map with the file and the reason while the node stays alive and its graph unchanged."""
import os
import shutil
import sys
import unittest

import rospy
import rostest
from std_srvs.srv import Trigger

from pose_graph.srv import LoadMap, SaveMap

TEST_UTILS_DIR = os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..",
                              "support_files", "test_utils")
sys.path.insert(0, os.path.realpath(TEST_UTILS_DIR))
from rostest_support import figure, play_through_pipeline, private_param  # noqa: E402
from short_bag import ensure_short_bag  # noqa: E402

MIN_KEYFRAMES = 10  # as pose_graph_launch_check.py: a few dozen keyframes on the 20 s bag
PLAY_RATE = 2.0
SERVICE_TIMEOUT_S = 30.0


def fnv1a64(data):
    value = 1469598103934665603
    for byte in data:
        value = ((value ^ byte) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
    return value


def check_map(folder):
    """The keyframe count of a valid map folder; raises AssertionError otherwise."""
    with open(os.path.join(folder, "pose_graph.txt"), "rb") as stream:
        data = stream.read()
    assert data.startswith(b"vins_pose_graph_format 2\n"), data[:40]
    body, _, last = data.rstrip(b"\n").rpartition(b"\n")
    assert last.startswith(b"checksum "), last
    assert int(last.split()[1], 16) == fnv1a64(body + b"\n"), "checksum mismatch"
    lines = body.decode().split("\n")
    header = {line.split(" ", 1)[0]: line.split(" ", 1)[1] for line in lines[1:5]}
    assert header["vocabulary"].startswith("brief_k10L4.bin "), header
    assert header["camera"].startswith("PINHOLE 752 480 "), header
    name, size, _ = header["place_data"].split()
    assert os.path.getsize(os.path.join(folder, name)) == int(size)
    count = int(next(line for line in lines if line.startswith("keyframes ")).split()[1])
    keyframe_lines = [line for line in lines[5:] if line and not line.startswith(("#", "keyframes"))]
    assert len(keyframe_lines) == count
    return count


class PoseGraphServices(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("pose_graph_services_check", anonymous=True)
        cls.work_dir = private_param("work_dir")
        bag, _ = ensure_short_bag(private_param("bag_dir"), private_param("repo_dir"),
                                  private_param("python"))
        for name in ("save_map", "load_map", "reset"):
            rospy.wait_for_service("/pose_graph/" + name, timeout=SERVICE_TIMEOUT_S)
        cls.save = rospy.ServiceProxy("/pose_graph/save_map", SaveMap)
        cls.load = rospy.ServiceProxy("/pose_graph/load_map", LoadMap)
        cls.reset = rospy.ServiceProxy("/pose_graph/reset", Trigger)
        # What the previous test's nodes saved at their shutdown must not pass for an autosave.
        cls.autosave_folder = os.path.join(cls.work_dir, "launch_output", "pose_graph")
        shutil.rmtree(cls.autosave_folder, ignore_errors=True)
        play_through_pipeline(bag, PLAY_RATE)

    def test_autosave_wrote_a_map(self):
        self.assertTrue(os.path.isdir(self.autosave_folder), "no autosave in " + self.autosave_folder)
        count = check_map(self.autosave_folder)
        figure("keyframes in the autosaved map", count, ">= %d" % MIN_KEYFRAMES)
        self.assertGreaterEqual(count, MIN_KEYFRAMES)

    def test_save_reset_load_and_a_corrupt_map(self):
        folder = os.path.join(self.work_dir, "service_map")
        shutil.rmtree(folder, ignore_errors=True)
        saved = self.save(folder)
        figure("~save_map", "%s, %d keyframes: %s" % (saved.success, saved.keyframes,
                                                     saved.message), ">= %d" % MIN_KEYFRAMES)
        self.assertTrue(saved.success, saved.message)
        self.assertGreaterEqual(saved.keyframes, MIN_KEYFRAMES)
        self.assertEqual(check_map(folder), saved.keyframes)

        reset = self.reset()
        figure("~reset", reset.message, "0 keyframes kept")
        self.assertTrue(reset.success)
        self.assertIn(" 0 keyframes", reset.message)
        self.assertEqual(self.save(os.path.join(self.work_dir, "after_reset")).keyframes, 0)

        loaded = self.load(folder)
        figure("~load_map", "%s, %d keyframes: %s" % (loaded.success, loaded.keyframes,
                                                     loaded.message), saved.keyframes)
        self.assertTrue(loaded.success, loaded.message)
        self.assertEqual(loaded.keyframes, saved.keyframes)

        corrupt = os.path.join(self.work_dir, "corrupt_map")
        shutil.rmtree(corrupt, ignore_errors=True)
        shutil.copytree(folder, corrupt)
        graph_file = os.path.join(corrupt, "pose_graph.txt")
        with open(graph_file, "rb") as stream:
            data = bytearray(stream.read())
        data[len(data) // 2] ^= 0x01
        with open(graph_file, "wb") as stream:
            stream.write(bytes(data))
        refused = self.load(corrupt)
        figure("~load_map of a corrupt map", "%s: %s" % (refused.success, refused.message),
               "False, naming the file")
        self.assertFalse(refused.success)
        self.assertIn(graph_file, refused.message)
        self.assertIn("checksum mismatch", refused.message)
        missing = self.load(os.path.join(self.work_dir, "no_such_map"))
        self.assertFalse(missing.success)
        self.assertIn("missing", missing.message)

        # Alive, and the map loaded before the refusals is still there.
        again = self.save(os.path.join(self.work_dir, "after_refusal"))
        figure("keyframes after the refused loads", again.keyframes, saved.keyframes)
        self.assertTrue(again.success, again.message)
        self.assertEqual(again.keyframes, saved.keyframes)


if __name__ == "__main__":
    rostest.rosrun("pose_graph", "pose_graph_services", PoseGraphServices)
