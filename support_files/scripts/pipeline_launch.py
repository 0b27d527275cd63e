"""The ROS pipeline as the measuring scripts run it (measure_node_cpu.py, measure_latency.py):
`roslaunch vins_estimator euroc.launch` on a config whose outputs are redirected into an output
folder, the nodes' pids and CPU times from /proc, `rosbag play`, and the teardown.

    with launched_pipeline(config, output_dir, pose_graph=True) as (pids, env):
        start = cpu_snapshot(pids)
        play_wall = play_bag(bag, rate, env)
        end = cpu_snapshot(pids)
"""
import contextlib
import os
import re
import signal
import subprocess
import sys
import tempfile
import time

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT_CONFIG = os.path.join(REPO, "config/euroc/euroc_config.yaml")
NODE_EXECUTABLES = {"feature_tracker": "/feature_tracker/feature_tracker",
                    "vins_estimator": "/vins_estimator/vins_estimator",
                    "pose_graph": "/pose_graph/pose_graph_node"}
VIO_NODES = ("feature_tracker", "vins_estimator")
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


def cpu_snapshot(pids):
    """Node name -> CPU seconds used so far, for the nodes in pids (name -> pid)."""
    return {name: cpu_seconds(pid) for name, pid in pids.items()}


def cpu_used(start, end, names=VIO_NODES):
    """CPU seconds the nodes `names` used between two cpu_snapshot()s."""
    return sum(end[name] - start[name] for name in names)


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


def output_folder(output_dir, prefix):
    """output_dir made absolute and created, or a new temporary folder named prefix* when None."""
    if output_dir:
        output_dir = os.path.abspath(output_dir)
        os.makedirs(output_dir, exist_ok=True)
        return output_dir
    return tempfile.mkdtemp(prefix=prefix)


@contextlib.contextmanager
def launched_pipeline(config, output_dir, pose_graph=True, startup_timeout=60.0):
    """Starts euroc.launch on `config` redirected into output_dir (ROS_HOME there too), waits for
    the nodes' processes and yields (pids: node name -> pid, env for rosbag play). Exits the
    program when the nodes do not start within startup_timeout s. At the end the launch gets
    SIGINT (SIGKILL after 20 s), so the nodes write their results."""
    config = redirected_config(os.path.abspath(config), output_dir)
    env = dict(os.environ, ROS_HOME=os.path.join(output_dir, "ros_home"))
    launch = subprocess.Popen(
        ["roslaunch", "vins_estimator", "euroc.launch",
         "config_path:=" + config, "pose_graph:=" + ("true" if pose_graph else "false")],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        expected = set(VIO_NODES) | ({"pose_graph"} if pose_graph else set())
        deadline = time.time() + startup_timeout
        pids = {}
        while time.time() < deadline and set(pids) != expected:
            time.sleep(0.5)
            pids = {k: v for k, v in find_node_pids().items() if k in expected}
        if set(pids) != expected:
            sys.exit("nodes did not start: found %s of %s" % (sorted(pids), sorted(expected)))
        yield pids, env
    finally:
        os.killpg(launch.pid, signal.SIGINT)
        try:
            launch.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)


# s rosbag play waits after advertising its topics before it publishes. Its default 0.2 s is too
# short on a busy 2-core machine: the nodes connected late and lost the bag's first ~0.15 s (the
# first pose at 0.65 s instead of the offline runner's 0.50 s on the rest-start bags).
PLAY_DELAY_S = 1.0


def play_bag(bag, rate, env):
    """`rosbag play --quiet --delay PLAY_DELAY_S --rate <rate> <bag>`; returns the wall time (s)
    of the playback itself (the delay excluded)."""
    wall_start = time.time() + PLAY_DELAY_S
    subprocess.run(["rosbag", "play", "--quiet", "--delay", str(PLAY_DELAY_S), "--rate", str(rate),
                    bag], env=env, check=True)
    return time.time() - wall_start
