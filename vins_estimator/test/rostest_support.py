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
