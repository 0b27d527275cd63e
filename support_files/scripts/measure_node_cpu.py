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
import time

import rospy
from nav_msgs.msg import Odometry
from sensor_msgs.msg import PointCloud

from pipeline_launch import (DEFAULT_CONFIG, bag_duration, cpu_snapshot, cpu_used,
                             launched_pipeline, output_folder, play_bag)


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
    parser.add_argument("--config", default=DEFAULT_CONFIG)
    parser.add_argument("--rate", type=float, default=1.0)
    parser.add_argument("--no-pose-graph", action="store_true",
                        help="tracker + estimator only (the original's VIO pipeline)")
    parser.add_argument("--output-dir",
                        help="where the nodes write their results (vins_result_no_loop.csv, ...; "
                             "default: a new temporary folder); printed at the end")
    args = parser.parse_args()

    output_dir = output_folder(args.output_dir, "vins_cpu_")
    with launched_pipeline(args.config, output_dir, not args.no_pose_graph) as (pids, env):
        rospy.init_node("measure_node_cpu", anonymous=True, disable_signals=True)
        counter = TopicCounter()
        time.sleep(3.0)  # subscriptions connect, nodes finish loading (vocabulary etc.)
        start = cpu_snapshot(pids)
        play_wall = play_bag(args.bag, args.rate, env)
        end = cpu_snapshot(pids)
        lag = None
        if counter.last_feature_stamp is not None and counter.last_odometry_stamp is not None:
            lag = counter.last_feature_stamp - counter.last_odometry_stamp
        time.sleep(2.0)

    duration = bag_duration(args.bag)
    print("bag: %s (%.1f s) at %.1fx, played in %.1f s wall" % (args.bag, duration, args.rate,
                                                                play_wall))
    total = 0.0
    for name in sorted(pids):
        used = end[name] - start[name]
        total += used
        print("  figure: %s CPU = %.3f CPU-s per bag-s (%.1f s)" % (name, used / duration, used))
    vio = cpu_used(start, end)
    print("  figure: tracker + estimator CPU = %.3f CPU-s per bag-s (target 0.25)" % (vio / duration))
    print("  figure: all nodes CPU = %.3f CPU-s per bag-s" % (total / duration))
    print("  figure: odometry messages = %d for %d feature frames" % (counter.odometry,
                                                                   counter.features))
    if lag is not None:
        print("  figure: last odometry behind the last feature frame at bag end = %.3f s" % lag)
    print("results written to %s" % output_dir)


if __name__ == "__main__":
    main()
