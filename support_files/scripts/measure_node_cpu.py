#!/usr/bin/env python3
"""CPU cost of the ROS pipeline at real time: starts `roslaunch vins_estimator euroc.launch`, plays
a bag with `rosbag play` (1x by default), and reads each node's CPU time (utime + stime from
/proc/<pid>/stat) over the playback. Prints CPU-seconds per bag-second per node and in total, and
whether the estimator kept up: odometry messages received vs feature frames published, and the
lag of the last odometry behind the last feature frame when the bag ends.

    .venv/bin/python support_files/scripts/measure_node_cpu.py --bag data/MH_01_easy/MH_01_easy.bag
        [--config config/euroc/euroc_config.yaml] [--rate 1.0] [--no-pose-graph] [--output-dir D]

Run it on an otherwise idle machine: CPU time inflates when the cores are shared.
"""
import argparse
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

import rospy
from nav_msgs.msg import Odometry
from sensor_msgs.msg import PointCloud

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
NODE_EXECUTABLES = {"feature_tracker": "/feature_tracker/feature_tracker",
                    "vins_estimator": "/vins_estimator/vins_estimator",
                    "pose_graph": "/pose_graph/pose_graph_node"}
CLOCK_TICKS = os.sysconf("SC_CLK_TCK")


def find_node_pids():
    """Node name -> pid, from the executables' paths in /proc/*/cmdline."""
    pids = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open("/proc/%s/cmdline" % entry, "rb") as stream:
                executable = stream.read().split(b"\0")[0].decode(errors="replace")
        except OSError:
            continue
        for name, suffix in NODE_EXECUTABLES.items():
            if executable.endswith(suffix):
                pids[name] = int(entry)
    return pids


def cpu_seconds(pid):
    with open("/proc/%d/stat" % pid) as stream:
        fields = stream.read().rsplit(")", 1)[1].split()
    # After the command name: state is field 3; utime and stime are fields 14 and 15 (1-based).
    return (int(fields[11]) + int(fields[12])) / CLOCK_TICKS


def bag_duration(bag):
    info = subprocess.run(["rosbag", "info", "--yaml", "--key=duration", bag], check=True,
                          capture_output=True, text=True).stdout
    return float(info.strip())


def redirected_config(config, output_dir):
    """The config with output_path / pose_graph_save_path moved into output_dir."""
    with open(config) as stream:
        text = stream.read()
    text = re.sub(r'output_path: *"[^"]*"', 'output_path: "%s/"' % output_dir, text)
    text = re.sub(r'pose_graph_save_path: *"[^"]*"',
                  'pose_graph_save_path: "%s/pose_graph/"' % output_dir, text)
    path = os.path.join(output_dir, "config.yaml")
    with open(path, "w") as stream:
        stream.write(text)
    return path


class TopicCounter:
    def __init__(self):
        self.odometry = 0
        self.features = 0
        self.last_odometry_stamp = None
        self.last_feature_stamp = None
        rospy.Subscriber("/vins_estimator/odometry", Odometry, self.on_odometry, queue_size=1000)
        rospy.Subscriber("/feature_tracker/feature", PointCloud, self.on_feature, queue_size=1000)

    def on_odometry(self, msg):
        self.odometry += 1
        self.last_odometry_stamp = msg.header.stamp.to_sec()

    def on_feature(self, msg):
        self.features += 1
        self.last_feature_stamp = msg.header.stamp.to_sec()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bag", required=True)
    parser.add_argument("--config", default=os.path.join(REPO, "config/euroc/euroc_config.yaml"))
    parser.add_argument("--rate", type=float, default=1.0)
    parser.add_argument("--no-pose-graph", action="store_true",
                        help="tracker + estimator only (the original's VIO pipeline)")
    parser.add_argument("--output-dir",
                        help="where the nodes write their results (vins_result_no_loop.csv, ...; "
                             "default: a new temporary folder); printed at the end")
    args = parser.parse_args()

    if args.output_dir:
        output_dir = os.path.abspath(args.output_dir)
        os.makedirs(output_dir, exist_ok=True)
    else:
        output_dir = tempfile.mkdtemp(prefix="vins_cpu_")
    config = redirected_config(os.path.abspath(args.config), output_dir)
    env = dict(os.environ, ROS_HOME=os.path.join(output_dir, "ros_home"))
    launch = subprocess.Popen(
        ["roslaunch", "vins_estimator", "euroc.launch",
         "config_path:=" + config, "pose_graph:=" + ("false" if args.no_pose_graph else "true")],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        expected = {"feature_tracker", "vins_estimator"} | (
            set() if args.no_pose_graph else {"pose_graph"})
        deadline = time.time() + 60.0
        pids = {}
        while time.time() < deadline and set(pids) != expected:
            time.sleep(0.5)
            pids = {k: v for k, v in find_node_pids().items() if k in expected}
        if set(pids) != expected:
            sys.exit("nodes did not start: found %s of %s" % (sorted(pids), sorted(expected)))
        rospy.init_node("measure_node_cpu", anonymous=True, disable_signals=True)
        counter = TopicCounter()
        time.sleep(3.0)  # subscriptions connect, nodes finish loading (vocabulary etc.)
        start = {name: cpu_seconds(pid) for name, pid in pids.items()}
        wall_start = time.time()
        subprocess.run(["rosbag", "play", "--quiet", "--rate", str(args.rate), args.bag], env=env,
                       check=True)
        play_wall = time.time() - wall_start
        end = {name: cpu_seconds(pid) for name, pid in pids.items()}
        lag = None
        if counter.last_feature_stamp is not None and counter.last_odometry_stamp is not None:
            lag = counter.last_feature_stamp - counter.last_odometry_stamp
        time.sleep(2.0)
    finally:
        os.killpg(launch.pid, signal.SIGINT)
        try:
            launch.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)

    duration = bag_duration(args.bag)
    print("bag: %s (%.1f s) at %.1fx, played in %.1f s wall" % (args.bag, duration, args.rate,
                                                                play_wall))
    total = 0.0
    for name in sorted(pids):
        used = end[name] - start[name]
        total += used
        print("  figure: %s CPU = %.3f CPU-s per bag-s (%.1f s)" % (name, used / duration, used))
    vio = sum(end[n] - start[n] for n in ("feature_tracker", "vins_estimator"))
    print("  figure: tracker + estimator CPU = %.3f CPU-s per bag-s (target 0.25)" % (vio / duration))
    print("  figure: all nodes CPU = %.3f CPU-s per bag-s" % (total / duration))
    print("  figure: odometry messages = %d for %d feature frames" % (counter.odometry,
                                                                   counter.features))
    if lag is not None:
        print("  figure: last odometry behind the last feature frame at bag end = %.3f s" % lag)
    print("results written to %s" % output_dir)


if __name__ == "__main__":
    main()
