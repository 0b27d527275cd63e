#!/usr/bin/python3
"""rostest: the fault-injection suite as a user meets it. For the clean 20 s CI bag and one faulty
bag per fault class (support_files/fault_injection/faults.py, faults 8 s in, after
initialization), `roslaunch vins_estimator euroc.launch` is started afresh and the bag is played
with `rosbag play` at 1x. Checked per fault:
- no node dies (feature_tracker, vins_estimator, pose_graph answer a ping after the bag);
- every pose of vins_result_no_loop.csv is finite;
- the largest output step beyond the ground truth's own motion stays under MAX_STEP_EXCESS_M;
- the post-fault ATE stays within MAX_ATE_RATIO of the clean run's (floor report.ATE_FLOOR);
- /diagnostics shows the fault: the estimator's input or tracking status or the tracker's image
  stream status leaves OK while it lasts (the clean run must stay OK there once what happened at
  its initialization has aged out of the statuses, so the check can fail; the streams' end after
  the bag is not counted).
A table of all figures is printed (figures of the offline runner: support_files/scripts/
fault_suite.py; both in docs/benchmarks.md)."""
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import unittest

import rosnode
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

HERE = os.path.dirname(os.path.realpath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "support_files", "test_utils"))
from rostest_support import figure, private_param, wait_for_subscribers  # noqa: E402
from short_bag import ensure_short_bag  # noqa: E402

FAULT_AT = 8.0             # s after the first image: the CI bag initializes at ~1.1 s
# Thresholds from measured runs (docs/benchmarks.md, "Faults"): the largest excess step was
# 0.05 m (2 s image gap) and the worst post-fault ATE ratio 0.95-1.37, at 1x through the launch
# files (load moves them): 2x the step, and the 1.5x bound the faults must keep.
MAX_STEP_EXCESS_M = 0.1
MAX_ATE_RATIO = 1.5
DIAGNOSTICS_AFTER_S = 5.0  # a fault shows this long after it ended (HealthMonitor::kRecentWindow)
NODES = ["/feature_tracker", "/vins_estimator", "/pose_graph"]
WATCHED = ("vins_estimator: input streams", "vins_estimator: tracking",
           "feature_tracker: image stream")
INITIALIZATION = "vins_estimator: initialization"


class FaultSuite(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("fault_suite_check", anonymous=True)
        work_dir = private_param("work_dir")
        cls.repo_dir = private_param("repo_dir")
        cls.python = private_param("python")
        cls.config_path = private_param("config_path")
        cls.output_dir = private_param("output_dir")
        sys.path.insert(0, os.path.join(cls.repo_dir, "support_files"))
        cls.bag, cls.ground_truth = ensure_short_bag(os.path.join(work_dir, "data"), cls.repo_dir,
                                                     cls.python)
        cls.bag_dir = os.path.join(work_dir, "fault_bags")
        shutil.rmtree(cls.bag_dir, ignore_errors=True)
        subprocess.run([cls.python, os.path.join(cls.repo_dir, "support_files", "scripts",
                                                 "make_fault_bags.py"),
                        "--bag", cls.bag, "--out", cls.bag_dir, "--fault-at", str(FAULT_AT)],
                       check=True, env=cls.environment())
        with open(os.path.join(cls.bag_dir, "faults.json")) as stream:
            cls.faults = json.load(stream)["faults"]
        cls.lock = threading.Lock()
        cls.diagnostics = []  # (wall time, name, level, message)
        cls.initialized_times = []  # wall times of /diagnostics saying "initialized"
        rospy.Subscriber("/diagnostics", DiagnosticArray, cls.on_diagnostics, queue_size=100)

        from fault_injection import report  # after the path is set
        cls.report = report
        cls.runs_dir = os.path.join(work_dir, "fault_suite_runs")
        shutil.rmtree(cls.runs_dir, ignore_errors=True)
        bag_start = cls.faults[0]["bag_start"]
        cls.clean = cls.run_launch("clean", cls.bag)
        # What happened at the initialization (e.g. a frame dropped behind its slow attempt on a
        # busy machine) is reported for DIAGNOSTICS_AFTER_S: the clean run must be OK after that.
        initialized = cls.clean["initialized_at"]
        if initialized is None:
            raise RuntimeError("the clean run never reported an initialization on /diagnostics")
        cls.clean_check_start = max(cls.clean["play_start"] + FAULT_AT - 2.0,
                                    initialized + DIAGNOSTICS_AFTER_S + 1.0)
        cls.clean_unhealthy = [d for d in cls.clean["diagnostics"]
                               if cls.clean_check_start <= d[0] <= cls.clean["play_end"]]
        cls.rows = []
        for fault in cls.faults:
            run = cls.run_launch(fault["name"], os.path.join(cls.bag_dir, fault["bag"]))
            row = report.score(fault, run["csv"], cls.ground_truth, cls.clean["csv"])
            row["dead"] = run["dead"]
            row["resets"] = run["resets"]
            window_start = run["play_start"] + fault["start"] - bag_start - 0.5
            window_end = min(run["play_end"], run["play_start"] + fault["end"] - bag_start
                             + DIAGNOSTICS_AFTER_S + 1.0)
            shown = sorted({"%s %s" % (name.split(": ")[1], level) for t, name, level, _
                            in run["diagnostics"] if window_start <= t <= window_end})
            row["diagnostics"] = ", ".join(shown) if shown else "none"
            cls.rows.append(row)
            print("[fault_suite] %s" % json.dumps(row), flush=True)
        print(report.format_table(cls.rows))
        for row in cls.rows:
            print("  %-24s dead: %s; diagnostics: %s" % (row["fault"], row["dead"] or "none",
                                                       row["diagnostics"]))
        sys.stdout.flush()

    @staticmethod
    def environment():
        env = dict(os.environ)
        env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
        return env

    @classmethod
    def on_diagnostics(cls, msg):
        now = time.time()
        with cls.lock:
            for status in msg.status:
                if status.name == INITIALIZATION and any(
                        v.key == "initialized" and v.value == "yes" for v in status.values):
                    cls.initialized_times.append(now)
                if status.name in WATCHED and status.level != DiagnosticStatus.OK:
                    level = {DiagnosticStatus.WARN: "WARN", DiagnosticStatus.ERROR: "ERROR"}.get(
                        status.level, "STALE")
                    cls.diagnostics.append((now, status.name, level, status.message))

    @classmethod
    def run_launch(cls, name, bag):
        """euroc.launch afresh, the bag at 1x; returns the CSV, dead nodes and diagnostics."""
        run_dir = os.path.join(cls.runs_dir, name)
        os.makedirs(run_dir)
        csv = os.path.join(cls.output_dir, "vins_result_no_loop.csv")
        if os.path.exists(csv):
            os.remove(csv)
        log_path = os.path.join(run_dir, "roslaunch.log")
        with open(log_path, "w") as log:
            launch = subprocess.Popen(["roslaunch", "vins_estimator", "euroc.launch",
                                       "config_path:=" + cls.config_path],
                                      stdout=log, stderr=subprocess.STDOUT, env=cls.environment())
            try:
                missing = wait_for_subscribers({"/imu0": ["/vins_estimator"],
                                                "/cam0/image_raw": ["/feature_tracker"]},
                                               timeout=60.0)
                if missing:
                    raise RuntimeError("%s: nodes not subscribed: %s" % (name, missing))
                with cls.lock:
                    first_diagnostic = len(cls.diagnostics)
                play_start = time.time()
                subprocess.run(["rosbag", "play", "--quiet", "--delay", "0", bag], check=True,
                               env=cls.environment(), stdout=subprocess.DEVNULL)
                # The streams end with the bag; statuses after that report the silence.
                play_end = time.time() - 0.5
                time.sleep(1.5)
                dead = [node for node in NODES
                        if not rosnode.rosnode_ping(node, max_count=1, verbose=False)]
                with cls.lock:
                    diagnostics = cls.diagnostics[first_diagnostic:]
                    initialized_at = next((t for t in cls.initialized_times if t >= play_start),
                                          None)
            finally:
                launch.send_signal(signal.SIGINT)
                try:
                    launch.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    launch.kill()
                    launch.wait()
        with open(log_path) as log:
            text = log.read()
        resets = text.count("estimator reset")
        if "process has died" in text:
            dead.append("died: see %s" % log_path)
        kept = os.path.join(run_dir, "vins_result_no_loop.csv")
        if os.path.exists(csv):
            shutil.copy(csv, kept)
        else:
            open(kept, "w").close()
        return {"csv": kept, "dead": dead, "diagnostics": diagnostics,
                "play_start": play_start, "play_end": play_end, "resets": resets,
                "initialized_at": initialized_at}

    def test_no_node_dies(self):
        dead = {r["fault"]: r["dead"] for r in self.rows if r["dead"]}
        figure("fault runs with a dead node", len(dead), 0)
        self.assertFalse(dead)

    def test_poses_finite(self):
        bad = [r["fault"] for r in self.rows if not r["finite"] or r["poses"] < 100]
        figure("fault runs with non-finite or too few poses", len(bad), 0)
        self.assertFalse(bad, "non-finite or missing output: %s" % bad)

    def test_no_teleport(self):
        worst = max(self.rows, key=lambda r: r["max_step_excess_m"])
        figure("largest output step beyond the true motion, m (%s)" % worst["fault"],
               "%.3f" % worst["max_step_excess_m"], MAX_STEP_EXCESS_M)
        over = [r["fault"] for r in self.rows if not r["max_step_excess_m"] <= MAX_STEP_EXCESS_M]
        self.assertFalse(over, "output jumped on: %s" % over)

    def test_post_fault_accuracy(self):
        worst = max(self.rows, key=lambda r: r["ate_ratio"])
        figure("worst post-fault ATE / clean (%s)" % worst["fault"], "%.2f" % worst["ate_ratio"],
               MAX_ATE_RATIO)
        over = [r["fault"] for r in self.rows if not r["ate_ratio"] <= MAX_ATE_RATIO]
        self.assertFalse(over, "post-fault ATE over %.1fx the clean run's: %s"
                         % (MAX_ATE_RATIO, over))

    def test_diagnostics_show_each_fault(self):
        figure("clean run: non-OK input/tracking statuses from %.1f s after the bag start "
               "(the initialization's own reports aged out)"
               % (self.clean_check_start - self.clean["play_start"]), len(self.clean_unhealthy), 0)
        self.assertFalse(self.clean_unhealthy, "the clean run is reported unhealthy")
        silent = [r["fault"] for r in self.rows if r["diagnostics"] == "none"]
        figure("faults /diagnostics did not show", len(silent), 0)
        self.assertFalse(silent, "/diagnostics stayed OK during: %s" % silent)


if __name__ == "__main__":
    rostest.rosrun("vins_estimator", "fault_suite", FaultSuite)
