"""Helpers shared by the estimator's rostest checkers: parameters, waiting for the graph, figures,
trajectory files and scoring with the project's evaluation tool (support_files/evaluation)."""
import json
import os
import subprocess
import sys
import tempfile
import time

import rosgraph
import rospy


def figure(what, value, threshold):
    print("  figure: %s = %s (threshold %s)" % (what, value, threshold))
    sys.stdout.flush()


def private_param(name):
    value = rospy.get_param("~" + name, None)
    if value is None:
        raise RuntimeError("private parameter ~%s is not set (see the .test file)" % name)
    return value


def wait_for_subscribers(topic_to_nodes, timeout):
    """Waits until every node of topic_to_nodes[topic] subscribes to topic; returns the missing
    (topic, node) pairs (empty when all are there)."""
    master = rosgraph.Master(rospy.get_name())
    deadline = time.time() + timeout
    while True:
        _, subscribers, _ = master.getSystemState()
        present = {topic: set(nodes) for topic, nodes in subscribers}
        missing = [(topic, node) for topic, nodes in topic_to_nodes.items() for node in nodes
                   if node not in present.get(topic, set())]
        if not missing or time.time() > deadline or rospy.is_shutdown():
            return missing
        time.sleep(0.2)


def write_tum(path, odometry_messages):
    """nav_msgs/Odometry messages -> TUM text (t x y z qx qy qz qw)."""
    with open(path, "w") as out:
        for msg in odometry_messages:
            p = msg.pose.pose.position
            q = msg.pose.pose.orientation
            out.write("%.9f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n" % (
                msg.header.stamp.to_sec(), p.x, p.y, p.z, q.x, q.y, q.z, q.w))


def evaluate(python, repo_dir, ground_truth, estimate, estimate_format):
    """Scores `estimate` with support_files/scripts/evaluate_trajectory.py; returns its JSON."""
    script = os.path.join(repo_dir, "support_files", "scripts", "evaluate_trajectory.py")
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as handle:
        json_path = handle.name
    try:
        command = [python, script, "--gt", ground_truth, "--gt-format", "tum", "--est", estimate,
                   "--est-format", estimate_format, "--json", json_path]
        env = dict(os.environ)
        env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
        result = subprocess.run(command, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, universal_newlines=True)
        print(result.stdout)
        sys.stdout.flush()
        if result.returncode != 0:
            raise RuntimeError("evaluate_trajectory.py failed (exit %d) on %s"
                               % (result.returncode, estimate))
        with open(json_path) as stream:
            return json.load(stream)
    finally:
        os.remove(json_path)


def count_lines(path):
    with open(path) as stream:
        return sum(1 for line in stream if line.strip())


# What the tracker and the estimator subscribe to (launch/euroc.launch and its variants).
PIPELINE_INPUTS = {"/imu0": ["/vins_estimator"],
                   "/feature_tracker/feature": ["/vins_estimator"],
                   "/cam0/image_raw": ["/feature_tracker"]}


def play_through_pipeline(bag, rate, why_not_subscribed=""):
    """Waits until the tracker and the estimator subscribe, plays `bag` with `rosbag play` at
    `rate` and lets the pipeline drain; returns the wall time of the play (s)."""
    missing = wait_for_subscribers(PIPELINE_INPUTS, timeout=60.0)
    if missing:
        raise RuntimeError("nodes not subscribed%s: %s" % (why_not_subscribed, missing))
    rospy.sleep(1.0)  # let the checker's subscribers connect to the estimator's publishers
    start = time.time()
    subprocess.run(["rosbag", "play", "--quiet", "--rate", str(rate), bag], check=True)
    play_wall_s = time.time() - start
    rospy.sleep(3.0)  # the pipeline drains
    return play_wall_s


def check_initialization(test, stamps, bag_start, max_delay_s, label=""):
    """The first odometry comes within max_delay_s of the bag's start."""
    test.assertTrue(stamps, "no /vins_estimator/odometry at all")
    delay = stamps[0] - bag_start
    figure(label + "node initialization, s after the bag start", "%.2f" % delay, max_delay_s)
    test.assertLessEqual(delay, max_delay_s)


def check_publishing(test, stamps, bag_end, feature_rate_hz, min_fraction, max_gap_s, label=""):
    """After initialization the odometry follows the feature frames to the bag's end: at least
    min_fraction of them, no gap over max_gap_s, increasing stamps."""
    test.assertGreater(len(stamps), 1, "fewer than two odometry messages")
    fraction = len(stamps) / ((bag_end - stamps[0]) * feature_rate_hz)
    gaps = [b - a for a, b in zip(stamps, stamps[1:])]
    figure(label + "odometry messages / feature frames after initialization", "%.2f" % fraction,
           min_fraction)
    figure(label + "largest odometry gap, s", "%.2f" % max(gaps), max_gap_s)
    test.assertGreaterEqual(fraction, min_fraction)
    test.assertLessEqual(max(gaps), max_gap_s)
    test.assertGreaterEqual(stamps[-1], bag_end - 1.0, "stopped before the bag's end")
    test.assertTrue(all(b > a for a, b in zip(stamps, stamps[1:])), "stamps not increasing")
