#!/usr/bin/env python3
"""Latency of the ROS pipeline as a user sees it: starts `roslaunch vins_estimator euroc.launch`
(as measure_node_cpu.py does, through pipeline_launch.py), plays a bag with `rosbag play` and
records when each message arrives at this probe (time.monotonic() in the subscriber callback):
the images and IMU samples from the bag, /vins_estimator/odometry and
/vins_estimator/imu_propagate. Outputs are matched to their inputs by header stamp (integer ns;
the estimator stamps the odometry with its image's stamp and imu_propagate with its IMU sample's).
Prints p50 / p99 / max of odometry receipt - image receipt and of imu_propagate receipt - IMU
receipt, how many images after the first odometry got none ("not processed"), the CPU of tracker
+ estimator per bag-second and, with --ground-truth, the ATE of the run's vins_result_no_loop.csv
(support_files/evaluation).

    .venv/bin/python support_files/scripts/measure_latency.py --bag data/V2_01_easy/V2_01_easy.bag
        [--config config/euroc/euroc_config.yaml] [--rate 1.0] [--busy-loops N] [--no-pose-graph]
        [--output-dir D] [--ground-truth data/V2_01_easy/groundtruth.tum]

--busy-loops N runs N CPU-bound shell loops (`sh -c 'while :; do :; done'`) during the playback
(until the last outputs have arrived), to see the latency on a loaded machine. The probe subscribes
with rospy.AnyMsg and reads only the header's stamp from the raw bytes, so its own image
subscription costs little CPU (no deserialization); buff_size 2**24 so no image waits on a small
receive buffer.
"""
import argparse
import bisect
import os
import signal
import struct
import subprocess
import sys
import threading
import time

from pipeline_launch import (DEFAULT_CONFIG, REPO, bag_duration, cpu_snapshot, cpu_used,
                             launched_pipeline, output_folder, play_bag)

ODOMETRY_TOPIC = "/vins_estimator/odometry"
PROPAGATE_TOPIC = "/vins_estimator/imu_propagate"
FEATURE_TOPIC = "/feature_tracker/feature"
# imu_propagate's stamp goes through double seconds (~1e9 s: a few hundred ns of rounding); the
# IMU period is 5 ms and the camera's 50 ms, so 0.1 ms cannot pair the wrong messages.
DEFAULT_TOLERANCE_NS = 100000
BUSY_LOOP = ["sh", "-c", "while :; do :; done"]
_HEADER = struct.Struct("<III")  # std_msgs/Header: seq, stamp.secs, stamp.nsecs (little endian)


def header_stamp_ns(serialized):
    """header.stamp in integer ns of a serialized message that starts with a std_msgs/Header
    (sensor_msgs/Image, sensor_msgs/Imu, nav_msgs/Odometry, sensor_msgs/PointCloud)."""
    _, secs, nsecs = _HEADER.unpack_from(serialized, 0)
    return secs * 1000000000 + nsecs


def latency_statistics(arrivals_in, arrivals_out, tolerance_ns=DEFAULT_TOLERANCE_NS):
    """Latency of outputs behind the inputs with the same stamp.

    arrivals_in, arrivals_out: {stamp_ns: receipt time (s)}. An output is paired with the input
    whose stamp is nearest to its own, if within tolerance_ns (a second output for the same input
    is a duplicate: the earlier one counts). Inputs stamped before the first paired input are
    ignored (the pipeline had not started producing); of the rest, those without an output are
    "not processed". Returns a dict:
      inputs, outputs: all received; first_input_ns: stamp of the first paired input (None
      without pairs); considered: inputs from that one on;
      matched, unmatched (= not processed), fraction (matched / considered, None if none);
      unpaired_outputs (no input within tolerance), duplicate_outputs;
      p50_ms, p99_ms, max_ms, mean_ms (None without pairs; percentiles by linear interpolation);
      max_stamp_difference_ns (largest |stamp_out - stamp_in| among the pairs).
    """
    stamps_in = sorted(arrivals_in)
    paired = {}  # input stamp -> (output receipt, stamp difference)
    unpaired = duplicates = 0
    for stamp_out in sorted(arrivals_out):
        index = bisect.bisect_left(stamps_in, stamp_out)
        nearest = [stamps_in[i] for i in (index - 1, index) if 0 <= i < len(stamps_in)]
        if not nearest:
            unpaired += 1
            continue
        stamp_in = min(nearest, key=lambda s: abs(s - stamp_out))
        if abs(stamp_in - stamp_out) > tolerance_ns:
            unpaired += 1
            continue
        receipt = arrivals_out[stamp_out]
        if stamp_in in paired:
            duplicates += 1
            if receipt >= paired[stamp_in][0]:
                continue
        paired[stamp_in] = (receipt, abs(stamp_in - stamp_out))

    first = min(paired) if paired else None
    considered = 0 if first is None else len(stamps_in) - bisect.bisect_left(stamps_in, first)
    latencies_ms = sorted(1000.0 * (receipt - arrivals_in[stamp])
                          for stamp, (receipt, _) in paired.items())
    stats = {"inputs": len(arrivals_in), "outputs": len(arrivals_out), "considered": considered,
             "first_input_ns": first, "matched": len(paired),
             "unmatched": considered - len(paired),
             "fraction": len(paired) / considered if considered else None,
             "unpaired_outputs": unpaired, "duplicate_outputs": duplicates,
             "p50_ms": None, "p99_ms": None, "max_ms": None, "mean_ms": None,
             "max_stamp_difference_ns": max((d for _, d in paired.values()), default=None)}
    if latencies_ms:
        stats.update(p50_ms=_percentile(latencies_ms, 50.0), p99_ms=_percentile(latencies_ms, 99.0),
                     max_ms=latencies_ms[-1], mean_ms=sum(latencies_ms) / len(latencies_ms))
    return stats


def _percentile(sorted_values, percent):
    """Linear interpolation between closest ranks (numpy's default 'linear' method)."""
    position = (len(sorted_values) - 1) * percent / 100.0
    lower = int(position)
    upper = min(lower + 1, len(sorted_values) - 1)
    return sorted_values[lower] + (sorted_values[upper] - sorted_values[lower]) * (position - lower)


def format_latency(what, stats, units, first_output, conditions):
    """One figure line, e.g. '  figure: odometry latency p50 / p99 / max = 22.1 / 34.0 / 51.2 ms
    (1815 of 1815 frames after the first odometry; 1x, 0 busy loops)'."""
    if stats["matched"] == 0:
        figures = "n/a (no %s matched its input)" % first_output
    else:
        figures = "%.1f / %.1f / %.1f ms" % (stats["p50_ms"], stats["p99_ms"], stats["max_ms"])
    return "  figure: %s latency p50 / p99 / max = %s (%d of %d %s after the first %s; %s)" % (
        what, figures, stats["matched"], stats["considered"], units, first_output, conditions)


def read_topics(config):
    """(image_topic, imu_topic) of an estimator config (OpenCV YAML)."""
    import cv2
    storage = cv2.FileStorage(config, cv2.FILE_STORAGE_READ)
    if not storage.isOpened():
        sys.exit("cannot read the config %s" % config)
    topics = []
    for key, default in (("image_topic", "/cam0/image_raw"), ("imu_topic", "/imu0")):
        node = storage.getNode(key)
        topics.append(default if node.empty() else node.string())
    storage.release()
    return tuple(topics)


class ArrivalRecorder:
    """Receipt time (time.monotonic()) of each message of the four probed topics (and the
    tracker's feature frames), keyed by header.stamp in ns; the first receipt of a stamp counts."""

    def __init__(self, image_topic, imu_topic):
        import rospy
        self.lock = threading.Lock()
        self.arrivals = {name: {} for name in ("image", "odometry", "imu", "propagate", "feature")}
        self.last_output = time.monotonic()
        for name, topic in (("image", image_topic), ("odometry", ODOMETRY_TOPIC),
                            ("imu", imu_topic), ("propagate", PROPAGATE_TOPIC),
                            ("feature", FEATURE_TOPIC)):
            rospy.Subscriber(topic, rospy.AnyMsg, self.on_message, callback_args=name,
                             queue_size=100000, buff_size=2 ** 24, tcp_nodelay=True)

    def on_message(self, message, name):
        now = time.monotonic()
        stamp = header_stamp_ns(message._buff)
        with self.lock:
            self.arrivals[name].setdefault(stamp, now)
            if name in ("odometry", "propagate"):
                self.last_output = now

    def wait_for_quiet(self, quiet=1.5, longest=30.0):
        """Returns once no output has come for `quiet` s (at most `longest` s)."""
        deadline = time.monotonic() + longest
        while time.monotonic() < deadline and time.monotonic() - self.last_output < quiet:
            time.sleep(0.1)

    def snapshot(self):
        with self.lock:
            return {name: dict(arrivals) for name, arrivals in self.arrivals.items()}


def start_busy_loops(count):
    return [subprocess.Popen(BUSY_LOOP, start_new_session=True) for _ in range(count)]


def stop_busy_loops(loops):
    for loop in loops:
        loop.send_signal(signal.SIGKILL)
    for loop in loops:
        loop.wait()


def print_ate(ground_truth, estimate):
    """ATE (SE3 and 4-DOF) of the run by the project's evaluation (support_files/evaluation)."""
    sys.path.insert(0, os.path.join(REPO, "support_files"))
    from evaluation.metrics import EvaluationError, evaluate
    from evaluation.trajectory_io import TrajectoryReadError, read_trajectory
    try:
        report = evaluate(read_trajectory(ground_truth), read_trajectory(estimate)).report
    except (TrajectoryReadError, EvaluationError) as error:
        print("  ATE: cannot evaluate %s against %s: %s" % (estimate, ground_truth, error))
        return
    print("  figure: ATE SE3 / 4-DOF RMSE = %.4f / %.4f m (%d matched poses, coverage %.1f %%; "
          "%s vs %s)" % (report["ate_se3_rmse"], report["ate_4dof_rmse"], report["matched"],
                         100.0 * report["coverage"], estimate, ground_truth))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bag", required=True)
    parser.add_argument("--config", default=DEFAULT_CONFIG,
                        help="estimator config (its image_topic / imu_topic are probed)")
    parser.add_argument("--rate", type=float, default=1.0, help="rosbag play rate (default 1)")
    parser.add_argument("--busy-loops", type=int, default=0, metavar="N",
                        help="run N busy-loop processes during the playback (default 0)")
    parser.add_argument("--no-pose-graph", action="store_true",
                        help="tracker + estimator only (the original's VIO pipeline)")
    parser.add_argument("--output-dir",
                        help="where the nodes write their results (vins_result_no_loop.csv, ...; "
                             "default: a new temporary folder); printed at the end")
    parser.add_argument("--ground-truth",
                        help="also print the ATE of vins_result_no_loop.csv against this file "
                             "(groundtruth.tum, a EuRoC state csv, ...)")
    args = parser.parse_args()

    image_topic, imu_topic = read_topics(args.config)
    output_dir = output_folder(args.output_dir, "vins_latency_")
    loops = []
    with launched_pipeline(args.config, output_dir, not args.no_pose_graph) as (pids, env):
        import rospy
        rospy.init_node("measure_latency", anonymous=True, disable_signals=True)
        recorder = ArrivalRecorder(image_topic, imu_topic)
        time.sleep(3.0)  # subscriptions connect, nodes finish loading (vocabulary etc.)
        try:
            loops = start_busy_loops(args.busy_loops)
            start = cpu_snapshot(pids)
            play_wall = play_bag(args.bag, args.rate, env)
            end = cpu_snapshot(pids)
            recorder.wait_for_quiet()
        finally:
            stop_busy_loops(loops)
        arrivals = recorder.snapshot()

    duration = bag_duration(args.bag)
    conditions = "%gx, %d busy loops" % (args.rate, args.busy_loops)
    print("bag: %s (%.1f s) at %gx with %d busy loops, %s, played in %.1f s wall"
          % (args.bag, duration, args.rate, args.busy_loops,
             "VIO only" if args.no_pose_graph else "with pose graph", play_wall))
    odometry = latency_statistics(arrivals["image"], arrivals["odometry"])
    propagate = latency_statistics(arrivals["imu"], arrivals["propagate"])
    print(format_latency("odometry", odometry, "frames", "odometry", conditions))
    print(format_latency("imu_propagate", propagate, "IMU samples", "imu_propagate", conditions))
    features = latency_statistics(arrivals["image"], arrivals["feature"])
    if odometry["considered"]:
        published = sum(1 for s in arrivals["feature"] if s >= odometry["first_input_ns"])
        print("  figure: images not processed = %d of %d after the first odometry (%.1f %% got "
              "an odometry; the tracker published %d feature frames for them)"
              % (odometry["unmatched"], odometry["considered"], 100.0 * odometry["fraction"],
                 published))
    print("  figure: IMU samples without imu_propagate = %d of %d after the first one"
          % (propagate["unmatched"], propagate["considered"]))
    for name, stats in (("odometry", odometry), ("imu_propagate", propagate)):
        if stats["unpaired_outputs"] or stats["duplicate_outputs"]:
            print("  note: %d %s messages without an input of their stamp (within %d ns), %d "
                  "duplicates" % (stats["unpaired_outputs"], name, DEFAULT_TOLERANCE_NS,
                                  stats["duplicate_outputs"]))
    feature_p50 = float("nan") if features["p50_ms"] is None else features["p50_ms"]
    print("  received: %d images, %d feature frames (p50 %.1f ms after the image), %d odometry, "
          "%d IMU samples, %d imu_propagate"
          % (len(arrivals["image"]), len(arrivals["feature"]), feature_p50,
             len(arrivals["odometry"]), len(arrivals["imu"]), len(arrivals["propagate"])))
    print("  figure: tracker + estimator CPU = %.3f CPU-s per bag-s" % (cpu_used(start, end)
                                                                      / duration))
    if args.ground_truth:
        print_ate(args.ground_truth, os.path.join(output_dir, "vins_result_no_loop.csv"))
    print("results written to %s" % output_dir)


if __name__ == "__main__":
    main()
