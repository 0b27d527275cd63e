"""The install space, as a user gets it from `catkin_make install`, runs the whole system, and
rviz shows it.

The workspace's install rules are run (the copy step of `catkin_make install`, with DESTDIR so the
install goes into this test's folder in the build tree) and the install space's local_setup.bash
is sourced in an environment without the devel space, so every package, launch file, config,
vocabulary, node and shared library must come from the install space. Then, on a private roscore
and an Xvfb display: `roslaunch vins_estimator euroc.launch` with its default config_path and
vins_path (the installed config, its output_path redirected into this test's folder),
`roslaunch vins_estimator vins_rviz.launch`, and the short simulated CI bag played at 1x.

Settings (paths of the build) come from the JSON file named by VINS_INSTALL_SPACE_TEST_SETTINGS
(written by test/CMakeLists.txt)."""
import json
import math
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
import xmlrpc.client

import numpy as np
import pytest
import rosbag
from PIL import ImageGrab

SETTINGS = json.load(open(os.environ["VINS_INSTALL_SPACE_TEST_SETTINGS"]))
WORK_DIR = SETTINGS["work_dir"]
REPO_DIR = SETTINGS["repo_dir"]
sys.path.insert(0, os.path.join(REPO_DIR, "support_files", "test_utils"))
from short_bag import ensure_short_bag  # noqa: E402
from rostest_support import evaluate  # noqa: E402

PACKAGES = ["vins_mono", "camera_model", "feature_tracker", "vins_estimator", "pose_graph",
            "benchmark_publisher"]
NODES = ["feature_tracker", "vins_estimator", "pose_graph_node"]  # euroc.launch's executables
# The project's shared libraries: the nodes must load them from <install>/lib.
PROJECT_LIBRARY = re.compile(r"/lib(camera_model|feature_tracker_core|vins_estimator_\w+|"
                             r"pose_graph_\w+)\.so$")
FEATURE_RATE_HZ = 10.0          # freq of config/euroc/euroc_config.yaml
SCREEN = (1400, 900)            # config/vins_rviz_config.rviz: a 1400x860 window
RVIZ_BACKGROUND = (40, 40, 40)  # its Background Color
CHANGED_LEVEL = 30              # a pixel changed: some channel differs by more than this

# Thresholds from measured runs with margin (2-core VM, this test's figures): odometry for 1.01
# of the frames after initialization, 4-DOF ATE 0.006 m (the estimator's rostest allows 0.03 m on
# this bag too); in rviz's 3-D view (1020x769 px) 2.7 % of the pixels changed, with 3366
# path-green and 10731 point-cloud (white + cyan) pixels, none of either before the bag.
MIN_ODOMETRY_FRACTION = 0.8
MAX_ATE_4DOF_M = 0.03
MIN_RESULT_LINES = 100
MIN_CHANGED_VIEW_FRACTION = 0.005
MIN_PATH_PIXELS = 500
MIN_CLOUD_PIXELS = 1000
MIN_VIEW_SIZE = (400, 300)      # the 3-D view is found at all (width, height in px)


def figure(what, value, threshold):
    print("  figure: %s = %s (threshold %s)" % (what, value, threshold))
    sys.stdout.flush()


def free_port():
    with socket.socket() as probe:
        probe.bind(("localhost", 0))
        return probe.getsockname()[1]


def process_stats():
    """(pid, the fields of /proc/<pid>/stat after the parenthesized command name) of every process:
    state, parent id, process group id, ..."""
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % entry) as stream:
                stat = stream.read()
        except OSError:
            continue
        yield int(entry), stat[stat.rindex(")") + 2:].split()


def children(pid):
    """Process ids whose parent is pid."""
    return [child for child, fields in process_stats() if int(fields[1]) == pid]


def cpu_seconds(pids):
    """User + system CPU time of the processes so far."""
    total = 0.0
    for pid in pids:
        try:
            with open("/proc/%d/stat" % pid) as stream:
                fields = stream.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    return total


def group_alive(pgid):
    """Whether a process of the process group is still running (zombies, which an init that does
    not reap would leave, do not count)."""
    return any(int(fields[2]) == pgid and fields[0] != "Z" for _, fields in process_stats())


def longest_run(mask):
    """(start, end) of the longest run of True in a 1-D boolean array."""
    best, start = (0, 0), None
    for index, value in enumerate(list(mask) + [False]):
        if value and start is None:
            start = index
        elif not value and start is not None:
            if index - start > best[1] - best[0]:
                best = (start, index)
            start = None
    return best


def render_view_box(screenshot):
    """(y0, y1, x0, x1) of rviz's 3-D view: the rows and columns mostly of its background colour
    (the grid's lines cross it). An empty box when rviz shows no rendered view."""
    background = np.all(screenshot == RVIZ_BACKGROUND, axis=2)
    rows = longest_run(background.mean(axis=1) > 0.5)
    columns = longest_run(background.mean(axis=0) > 0.5)
    return rows + columns


class Session:
    """Installs; starts Xvfb, a roscore, the launch files and rviz in the install space; plays
    the bag; records what the tests check; stops everything it started."""

    def __init__(self):
        self.processes = []  # (name, Popen), stopped in reverse order
        self.env = None

    # -- install ----------------------------------------------------------------------------
    def install(self):
        destdir = os.path.join(WORK_DIR, "destdir")
        shutil.rmtree(destdir, ignore_errors=True)
        start = time.time()
        result = subprocess.run(
            [SETTINGS["cmake"], "-P", os.path.join(SETTINGS["build_dir"], "cmake_install.cmake")],
            env=dict(os.environ, DESTDIR=destdir), stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT, universal_newlines=True)
        assert result.returncode == 0, "install failed:\n" + result.stdout[-3000:]
        figure("install (copy step of catkin_make install), s", "%.1f" % (time.time() - start),
               "(info)")
        # DESTDIR keeps the configured prefix below it; setup.bash locates its own folder.
        self.prefix = os.path.normpath(destdir + "/" + SETTINGS["install_prefix"])
        assert os.path.isfile(os.path.join(self.prefix, "setup.bash")), self.prefix

        # The installed config must write into this test's folder, not /tmp/vins_output.
        self.output_dir = os.path.join(WORK_DIR, "output")
        shutil.rmtree(self.output_dir, ignore_errors=True)
        config = os.path.join(self.prefix, "share/vins_mono/config/euroc/euroc_config.yaml")
        text = open(config).read()
        text, outputs = re.subn(r'output_path: *"[^"]*"', 'output_path: "%s/"' % self.output_dir,
                                text)
        text, saves = re.subn(r'pose_graph_save_path: *"[^"]*"',
                              'pose_graph_save_path: "%s/pose_graph/"' % self.output_dir, text)
        assert (outputs, saves) == (1, 1), "no output_path / pose_graph_save_path in " + config
        with open(config, "w") as stream:
            stream.write(text)

    # -- processes in the install space ------------------------------------------------------
    def in_install_space(self, command):
        """`command` (a list) run by bash after sourcing the install space's local_setup.bash:
        the install space alone. setup.bash would also chain the workspaces that were on
        CMAKE_PREFIX_PATH when CMake last ran, the devel space included once run_tests.sh has
        sourced it."""
        return ["bash", "-c", 'source "$0/local_setup.bash" && exec "$@"', self.prefix] + command

    def run(self, command, timeout=60):
        result = subprocess.run(self.in_install_space(command), env=self.env, timeout=timeout,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                universal_newlines=True)
        return result.returncode, result.stdout.strip()

    def start(self, name, command, env, **popen_args):
        log = open(os.path.join(WORK_DIR, name + ".log"), "w")
        process = subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT,
                                   start_new_session=True, **popen_args)
        self.processes.append((name, process))
        return process

    def start_display(self):
        """Xvfb (the server xvfb-run wraps) on the first free display number; returns ":N"."""
        read_end, write_end = os.pipe()
        self.start("xvfb", ["Xvfb", "-displayfd", str(write_end), "-screen", "0",
                            "%dx%dx24" % SCREEN, "-nolisten", "tcp"], dict(os.environ),
                   pass_fds=(write_end,))
        os.close(write_end)
        with os.fdopen(read_end) as stream:
            number = stream.readline().strip()
        assert number.isdigit(), "Xvfb did not start (see %s/xvfb.log)" % WORK_DIR
        return ":" + number

    def start_ros(self):
        port = free_port()
        # A fresh login shell plus ROS_HOME, the master and the display: no devel space and no
        # source tree on any path.
        self.env = {"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/bin:/bin",
                    "LANG": "C.UTF-8", "ROS_HOME": os.path.join(WORK_DIR, "ros_home"),
                    "ROS_MASTER_URI": "http://localhost:%d" % port, "DISPLAY": self.display,
                    # rviz on Mesa's software renderer, one thread: other tests share the CPU.
                    "LIBGL_ALWAYS_SOFTWARE": "1", "LP_NUM_THREADS": "1"}
        self.start("roscore", self.in_install_space(["roscore", "-p", str(port)]), self.env)
        self.wait_for(lambda: self.master().getSystemState("/install_space_test")[0] == 1, 30,
                      "the roscore")

    def master(self):
        return xmlrpc.client.ServerProxy(self.env["ROS_MASTER_URI"])

    def param(self, name):
        code, _, value = self.master().getParam("/install_space_test", name)
        return value if code == 1 else None

    def subscribed(self, topic_to_nodes):
        _, _, (_, subscribers, _) = self.master().getSystemState("/install_space_test")
        present = {topic: set(nodes) for topic, nodes in subscribers}
        return all(set(nodes) <= present.get(topic, set())
                   for topic, nodes in topic_to_nodes.items())

    @staticmethod
    def wait_for(condition, timeout, what):
        deadline = time.time() + timeout
        while time.time() < deadline:
            try:
                if condition():
                    return
            except (OSError, xmlrpc.client.Error):
                pass  # the master is not up yet
            time.sleep(0.3)
        raise AssertionError("timed out after %.0f s waiting for %s (logs in %s)"
                             % (timeout, what, WORK_DIR))

    def grab(self, name):
        image = ImageGrab.grab(xdisplay=self.display)
        image.save(os.path.join(WORK_DIR, name + ".png"))
        return np.asarray(image.convert("RGB")).astype(int)

    def node_binaries(self, launch_pid):
        """executable -> (process id, its path, the project's shared libraries it mapped) of the
        nodes roslaunch started."""
        binaries = {}
        for pid in children(launch_pid):
            try:
                exe = os.readlink("/proc/%d/exe" % pid)
                with open("/proc/%d/maps" % pid) as stream:
                    libraries = {line.split()[-1] for line in stream
                                 if PROJECT_LIBRARY.search(line.strip())}
            except OSError:
                continue
            binaries[os.path.basename(exe)] = (pid, exe, sorted(libraries))
        return binaries

    def stop_all(self):
        for _, process in reversed(self.processes):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
                try:
                    process.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    os.killpg(process.pid, signal.SIGKILL)
                    process.wait()
        self.processes = []

    # -- the whole run -------------------------------------------------------------------------
    def run_system(self):
        self.bag, self.ground_truth = ensure_short_bag(SETTINGS["bag_dir"], REPO_DIR,
                                                       SETTINGS["python"])
        with rosbag.Bag(self.bag) as bag:
            self.bag_start, self.bag_end = bag.get_start_time(), bag.get_end_time()
        self.install()
        self.display = self.start_display()
        self.start_ros()
        self.ros_package_path = self.run(["printenv", "ROS_PACKAGE_PATH"])[1]
        self.found = {package: self.run(["rospack", "find", package]) for package in PACKAGES}

        launch = self.start("euroc_launch",
                            self.in_install_space(["roslaunch", "vins_estimator", "euroc.launch"]),
                            self.env)
        # rviz at a lower priority: its software rendering must not slow the estimator down.
        rviz_launch = self.start("rviz_launch", self.in_install_space(
            ["nice", "-n", "10", "roslaunch", "vins_estimator", "vins_rviz.launch"]), self.env)
        self.wait_for(lambda: self.subscribed({
            "/imu0": ["/vins_estimator"], "/cam0/image_raw": ["/feature_tracker", "/pose_graph"],
            "/feature_tracker/feature": ["/vins_estimator"],
            "/vins_estimator/odometry": ["/pose_graph"],
            "/vins_estimator/path": ["/rvizvisualisation"],
            "/vins_estimator/point_cloud": ["/rvizvisualisation"]}), 60, "the nodes and rviz")
        self.params = {name: self.param("/vins_estimator/" + name)
                       for name in ["config_file", "vins_folder"]}

        # Odometry recorded by rosbag (also from the install space's environment).
        odometry_bag = os.path.join(WORK_DIR, "odometry.bag")
        if os.path.exists(odometry_bag):
            os.remove(odometry_bag)
        recorder = self.start("record", self.in_install_space(
            ["rosbag", "record", "--output-name", odometry_bag, "__name:=odometry_record",
             "/vins_estimator/odometry"]), self.env)
        self.wait_for(lambda: self.subscribed({"/vins_estimator/odometry": ["/odometry_record"]}),
                      30, "rosbag record")

        # rviz has drawn its first frames once its 3-D view shows the background colour.
        self.wait_for(lambda: self.view_found(self.grab("rviz_before")), 60,
                      "rviz's 3-D view (software OpenGL under Xvfb)")
        time.sleep(2.0)
        self.before = self.grab("rviz_before")

        self.binaries = self.node_binaries(launch.pid)
        rviz_cpu_before = cpu_seconds(children(rviz_launch.pid))
        start = time.time()
        code, output = self.run(["rosbag", "play", "--quiet", self.bag], timeout=180)
        assert code == 0, "rosbag play failed:\n" + output
        self.play_s = time.time() - start
        time.sleep(3.0)  # the pipeline drains, rviz redraws
        self.after = self.grab("rviz_after")
        self.rviz_cpu_s = cpu_seconds(children(rviz_launch.pid)) - rviz_cpu_before
        running = set(children(launch.pid))
        self.died = sorted(node for node, (pid, _, _) in self.binaries.items()
                           if pid not in running)
        self.alive_after_bag = {name: process.poll() is None for name, process in self.processes}

        # rosbag closes the bag on SIGINT (Ctrl-C). `rosbag record` is a Python wrapper that exits
        # at once on SIGINT, while its `record` child is still writing the index and renaming
        # odometry.bag.active: wait for the whole process group, not the wrapper.
        os.killpg(recorder.pid, signal.SIGINT)
        recorder.wait(timeout=20)
        self.wait_for(lambda: not group_alive(recorder.pid), 30, "rosbag record to close the bag")
        with rosbag.Bag(odometry_bag) as bag:
            self.odometry = [msg for _, msg, _ in bag.read_messages("/vins_estimator/odometry")]

    def view_found(self, screenshot):
        y0, y1, x0, x1 = render_view_box(screenshot)
        return x1 - x0 >= MIN_VIEW_SIZE[0] and y1 - y0 >= MIN_VIEW_SIZE[1]


@pytest.fixture(scope="module")
def session():
    os.makedirs(WORK_DIR, exist_ok=True)
    run = Session()
    try:
        run.run_system()
        yield run
    finally:
        run.stop_all()


def under(path, folder):
    return os.path.realpath(path).startswith(os.path.realpath(folder) + os.sep)


def test_packages_resolve_into_the_install_space(session):
    # Only the install space and system folders: no devel space, no source tree.
    print("ROS_PACKAGE_PATH=" + session.ros_package_path)
    for entry in session.ros_package_path.split(":"):
        assert under(entry, session.prefix) or entry.startswith(("/usr/", "/opt/")), entry
    inside = 0
    for package, (code, path) in session.found.items():
        print("rospack find %s -> %s" % (package, path))
        assert code == 0, "rospack find %s failed: %s" % (package, path)
        inside += under(path, session.prefix)
    figure("packages found in the install space", "%d of %d" % (inside, len(PACKAGES)),
           len(PACKAGES))
    assert inside == len(PACKAGES)
    # euroc.launch's defaults name the installed config and support folder.
    for name, value in session.params.items():
        print("/vins_estimator/%s = %s" % (name, value))
        assert value is not None and under(value, session.prefix), name


def test_nodes_and_libraries_come_from_the_install_space(session):
    for node in NODES:
        assert node in session.binaries, "node %s not running: %s" % (node, session.binaries)
    from_install = 0
    for node in NODES:
        _, exe, libraries = session.binaries[node]
        print("%s: %s, %s" % (node, exe, libraries))
        assert libraries, "%s mapped none of the project's libraries" % node
        from_install += under(exe, session.prefix) and all(
            under(library, session.prefix) for library in libraries)
    figure("nodes whose binary and project libraries are installed ones",
           "%d of %d" % (from_install, len(NODES)), len(NODES))
    assert from_install == len(NODES)
    # The pose graph needs the vocabulary of vins_folder/support_files: it must still run.
    figure("nodes that died during the bag", session.died, [])
    assert not session.died, "nodes died during the bag (see %s/ros_home/log)" % WORK_DIR
    loop_csv = os.path.join(session.output_dir, "vins_result_loop.csv")
    assert os.path.isfile(loop_csv), "the pose graph wrote no " + loop_csv


def test_odometry_and_result_csv(session):
    stamps = [msg.header.stamp.to_sec() for msg in session.odometry]
    assert stamps, "no /vins_estimator/odometry recorded"
    fraction = len(stamps) / ((session.bag_end - stamps[0]) * FEATURE_RATE_HZ)
    figure("bag played, s", "%.1f" % session.play_s, "(info)")
    figure("odometry messages / feature frames after initialization", "%.2f" % fraction,
           MIN_ODOMETRY_FRACTION)
    assert fraction >= MIN_ODOMETRY_FRACTION

    csv = os.path.join(session.output_dir, "vins_result_no_loop.csv")
    rows = [line.rstrip(",\n").split(",") for line in open(csv) if line.strip()]
    finite = sum(len(row) == 11 and all(math.isfinite(float(value)) for value in row)
                 for row in rows)
    figure("result CSV lines with 11 finite values", "%d of %d" % (finite, len(rows)),
           ">= %d, all" % MIN_RESULT_LINES)
    assert finite == len(rows) and len(rows) >= MIN_RESULT_LINES
    report = evaluate(SETTINGS["python"], REPO_DIR, session.ground_truth, csv, "vins")
    figure("install-space 4-DOF ATE RMSE, m", "%.4f" % report["ate_4dof_rmse"], MAX_ATE_4DOF_M)
    assert report["ate_4dof_rmse"] <= MAX_ATE_4DOF_M


def test_rviz_shows_the_estimate(session):
    assert session.alive_after_bag["rviz_launch"], "rviz ended during the bag"
    figure("rviz CPU s per bag s (software OpenGL)", "%.2f" % (session.rviz_cpu_s / session.play_s),
           "(info)")
    y0, y1, x0, x1 = render_view_box(session.before)
    figure("rviz 3-D view, px", "%dx%d" % (x1 - x0, y1 - y0), "%dx%d" % MIN_VIEW_SIZE)
    before, after = session.before[y0:y1, x0:x1], session.after[y0:y1, x0:x1]
    changed = (np.abs(after - before).max(axis=2) > CHANGED_LEVEL).mean()
    figure("changed pixels of the 3-D view after the bag", "%.4f" % changed,
           MIN_CHANGED_VIEW_FRACTION)

    def count(image, colour):
        red, green, blue = image[..., 0], image[..., 1], image[..., 2]
        if colour == "path":   # vins_path and the camera frustum, 0 255 0 (shaded)
            return int(((green > 180) & (red < 100) & (blue < 100)).sum())
        # point_cloud 255 255 255 and history_cloud 0 200 255
        return int(((red > 200) & (green > 200) & (blue > 200)).sum() +
                   ((blue > 180) & (green > 120) & (red < 90)).sum())

    path = count(after, "path") - count(before, "path")
    cloud = count(after, "cloud") - count(before, "cloud")
    figure("path-green pixels added", path, MIN_PATH_PIXELS)
    figure("point-cloud pixels added", cloud, MIN_CLOUD_PIXELS)
    assert changed >= MIN_CHANGED_VIEW_FRACTION
    assert path >= MIN_PATH_PIXELS
    assert cloud >= MIN_CLOUD_PIXELS
