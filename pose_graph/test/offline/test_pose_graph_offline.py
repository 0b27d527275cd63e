"""pose_graph_offline on the estimator's short simulated bag (20 s,
support_files/test_utils/short_bag.py): two runs give byte-identical vins_result_loop.csv and
vins_result_no_loop.csv; the loop CSV has the original's format, one line per graph keyframe, and
scores against the ground truth; with loop_closure 0 it is the VIO keyframe poses; a bad config
and a missing vocabulary fail clearly.
Both runs save identical maps (--save-map); the map loaded into a third run (--load-map) is its
fixed base session, which the new session closes loops into; a corrupt map fails clearly.
On a 42 s bag that revisits its start (short_bag.py "loop"), loops are found and, with
fast_relocalization 1, refined by the estimator; two such runs are identical and the loop-closed
keyframes score better than the VIO.

Settings (paths of the build) come from the JSON file named by POSE_GRAPH_OFFLINE_TEST_SETTINGS
(written by pose_graph/CMakeLists.txt)."""
import filecmp
import json
import os
import re
import shutil
import subprocess
import sys

import pytest

SETTINGS = json.load(open(os.environ["POSE_GRAPH_OFFLINE_TEST_SETTINGS"]))
WORK_DIR = SETTINGS["work_dir"]
REPO_DIR = SETTINGS["repo_dir"]
sys.path.insert(0, os.path.join(REPO_DIR, "support_files", "test_utils"))
sys.path.insert(0, os.path.join(REPO_DIR, "support_files"))
from short_bag import ensure_short_bag  # noqa: E402
from evaluation.trajectory_io import read_trajectory  # noqa: E402

LOOP_CONFIG = os.path.join(WORK_DIR, "loop_config.yaml")
NO_LOOP_CONFIG = os.path.join(WORK_DIR, "no_loop_config.yaml")
CSV_LINE = re.compile(r"^\d+(,-?\d+\.\d{5}){7},$")
# Measured: 104 keyframes in the graph (the first 10 skipped), 52 candidates, 0 loops, 4-DOF ATE
# 0.005 m (docs/benchmarks.md, whole pipeline with loop closure).
MIN_KEYFRAMES = 60
MAX_ATE_4DOF_M = 0.05
MAX_KEYFRAME_REFINEMENT_M = 0.01
# Loop bag, measured (docs/benchmarks.md): 13 loops accepted, all 13 refined by relocalization,
# keyframes 0.011 m 4-DOF against 0.014 m for the VIO.
MIN_LOOPS_ON_LOOP_BAG = 5
MAX_LOOP_BAG_ATE_4DOF_M = 0.025
# The first run's map loaded into a second run on the same bag, measured: 102 keyframes loaded,
# 77 loops into the map, keyframes at most 0.015 m from the map's at the same stamp.
FIRST_MAP = os.path.join(WORK_DIR, "map_first")
SECOND_MAP = os.path.join(WORK_DIR, "map_second")
MIN_LOOPS_INTO_MAP = 10
MAX_DISTANCE_TO_MAP_M = 0.05


def figure(what, value, threshold):
    print("  figure: %s = %s (threshold %s)" % (what, value, threshold))


def run(config, output, extra=(), check=True, bag=None):
    shutil.rmtree(output, ignore_errors=True)
    command = [SETTINGS["exe"], config, bag or BAG, "--output-dir", output, "--progress", "0",
               "--vins-folder", REPO_DIR] + list(extra)
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            universal_newlines=True)
    print(result.stdout)
    if check:
        assert result.returncode == 0, "pose_graph_offline failed:\n" + result.stdout
    return result


@pytest.fixture(scope="module", autouse=True)
def short_bag():
    global BAG, GROUND_TRUTH
    BAG, GROUND_TRUTH = ensure_short_bag(SETTINGS["bag_dir"], REPO_DIR, SETTINGS["python"])


def lines(path):
    with open(path) as stream:
        return [line.rstrip("\n") for line in stream if line.strip()]


def ate_4dof(path, ground_truth=None):
    command = [SETTINGS["python"], os.path.join(REPO_DIR, "support_files", "scripts",
                                                "evaluate_trajectory.py"),
               "--gt", ground_truth or GROUND_TRUTH, "--gt-format", "tum", "--est", path, "--est-format", "vins",
               "--json", path + ".json"]
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            universal_newlines=True)
    print(result.stdout)
    assert result.returncode == 0, result.stdout
    with open(path + ".json") as stream:
        return json.load(stream)["ate_4dof_rmse"]


def test_two_runs_identical_and_scored():
    first = os.path.join(WORK_DIR, "run_first")
    second = os.path.join(WORK_DIR, "run_second")
    for folder in (FIRST_MAP, SECOND_MAP):
        shutil.rmtree(folder, ignore_errors=True)
    output = run(LOOP_CONFIG, first, ["--save-map", FIRST_MAP]).stdout
    run(LOOP_CONFIG, second, ["--save-map", SECOND_MAP])
    for name in ("vins_result_loop.csv", "vins_result_no_loop.csv"):
        identical = filecmp.cmp(os.path.join(first, name), os.path.join(second, name),
                                shallow=False)
        figure("two runs give identical " + name, int(identical), 1)
        assert identical, name + " differs between two runs"
    for name in ("pose_graph.txt", "place_keyframes.bin"):
        identical = filecmp.cmp(os.path.join(FIRST_MAP, name), os.path.join(SECOND_MAP, name),
                                shallow=False)
        figure("two runs save identical map files " + name, int(identical), 1)
        assert identical, name + " differs between two runs"
    assert re.search(r"loops: \d+ candidates, \d+ verified, \d+ accepted; \d+ optimizations",
                     output), "no loop summary printed"

    loop_lines = lines(os.path.join(first, "vins_result_loop.csv"))
    figure("keyframes in vins_result_loop.csv", len(loop_lines), MIN_KEYFRAMES)
    assert len(loop_lines) >= MIN_KEYFRAMES
    for line in loop_lines:
        assert CSV_LINE.match(line), "not the original's format: " + line
    stamps = [int(line.split(",")[0]) for line in loop_lines]
    assert stamps == sorted(set(stamps)), "keyframe stamps not strictly increasing"
    # Every keyframe is a frame of the VIO trajectory.
    vio_stamps = {int(line.split(",")[0])
                  for line in lines(os.path.join(first, "vins_result_no_loop.csv"))}
    assert set(stamps) <= vio_stamps
    ate = ate_4dof(os.path.join(first, "vins_result_loop.csv"))
    figure("loop CSV 4-DOF ATE RMSE, m", "%.4f" % ate, MAX_ATE_4DOF_M)
    assert ate <= MAX_ATE_4DOF_M


def map_keyframe_count(folder):
    with open(os.path.join(folder, "pose_graph.txt")) as stream:
        header = stream.read().split("\nkeyframes ", 1)[1]
    return int(header.split("\n", 1)[0])


def test_saved_map_loads_into_a_second_session(tmp_path):
    """The map of the first run as the fixed base session of a run on the same bag: the new
    session finds loops into it and lies on it."""
    if not os.path.exists(os.path.join(FIRST_MAP, "pose_graph.txt")):
        run(LOOP_CONFIG, os.path.join(WORK_DIR, "run_first"), ["--save-map", FIRST_MAP])
    with open(os.path.join(FIRST_MAP, "pose_graph.txt")) as stream:
        head = stream.read(600)
    assert head.startswith("vins_pose_graph_format 2\nvocabulary brief_k10L4.bin ")
    assert "\ncamera PINHOLE 752 480 " in head and "\nplace_data place_keyframes.bin " in head
    base = map_keyframe_count(FIRST_MAP)
    output_dir = str(tmp_path / "second_session")
    merged_map = str(tmp_path / "merged_map")
    output = run(LOOP_CONFIG, output_dir, ["--load-map", FIRST_MAP, "--save-map", merged_map]).stdout
    loaded = int(re.search(r"loaded a map of (\d+) keyframes", output).group(1))
    figure("keyframes loaded from the map", loaded, base)
    assert loaded == base
    into_map = [int(m.group(1)) for m in re.finditer(r"loop (\d+) -> (\d+) ", output)
                if int(m.group(2)) < base]
    figure("loops from the second session into the map", len(into_map), MIN_LOOPS_INTO_MAP)
    assert len(into_map) >= MIN_LOOPS_INTO_MAP
    figure("keyframes of the second session before its first loop into the map",
           min(into_map) - base, "-")
    rows = lines(os.path.join(output_dir, "vins_result_loop.csv"))
    session = rows[base:]
    assert len(session) >= MIN_KEYFRAMES
    assert map_keyframe_count(merged_map) == len(rows)
    # The same bag again: every keyframe of the new session lies on the map's at the same stamp.
    position = {line.split(",")[0]: [float(v) for v in line.split(",")[1:4]] for line in rows[:base]}
    worst = max(max(abs(a - b) for a, b in zip(position[line.split(",")[0]],
                                               [float(v) for v in line.split(",")[1:4]]))
                for line in session if line.split(",")[0] in position)
    figure("largest distance of a second-session keyframe to the map's at its stamp, m",
           "%.4f" % worst, MAX_DISTANCE_TO_MAP_M)
    assert worst <= MAX_DISTANCE_TO_MAP_M


def test_bad_map_fails_clearly(tmp_path):
    if not os.path.exists(os.path.join(FIRST_MAP, "pose_graph.txt")):
        run(LOOP_CONFIG, os.path.join(WORK_DIR, "run_first"), ["--save-map", FIRST_MAP])
    corrupt = tmp_path / "corrupt_map"
    shutil.copytree(FIRST_MAP, str(corrupt))
    graph_file = corrupt / "pose_graph.txt"
    text = bytearray(graph_file.read_bytes())
    text[len(text) // 2] ^= 0x01
    graph_file.write_bytes(bytes(text))
    result = run(LOOP_CONFIG, str(tmp_path / "out"), ["--load-map", str(corrupt)], check=False)
    figure("exit code with a corrupt map", result.returncode, "!= 0")
    assert result.returncode != 0
    assert str(graph_file) in result.stdout and "checksum mismatch" in result.stdout
    result = run(LOOP_CONFIG, str(tmp_path / "out"), ["--load-map", str(tmp_path / "none")],
                 check=False)
    assert result.returncode != 0 and "missing" in result.stdout


def test_loop_closure_off_gives_the_vio_keyframe_poses():
    output_dir = os.path.join(WORK_DIR, "run_no_loop")
    output = run(NO_LOOP_CONFIG, output_dir).stdout
    assert "0 candidates, 0 verified, 0 accepted; 0 optimizations" in output
    loop = read_trajectory(os.path.join(output_dir, "vins_result_loop.csv"), "vins")
    vio = read_trajectory(os.path.join(output_dir, "vins_result_no_loop.csv"), "vins")
    assert len(loop.timestamps) >= MIN_KEYFRAMES
    index = {round(t * 1e6): i for i, t in enumerate(vio.timestamps)}
    worst = 0.0
    for t, p in zip(loop.timestamps, loop.positions_xyz):
        i = index.get(round(t * 1e6))
        assert i is not None, "keyframe %.6f is not a VIO frame" % t
        worst = max(worst, float(abs(p - vio.positions_xyz[i]).max()))
    # The keyframe pose is the window's estimate two frames later than the CSV's (when the
    # frame was the newest): equal up to that refinement, no loop correction in it.
    figure("largest |loop - VIO| keyframe coordinate, loop_closure 0, m", "%.4f" % worst,
           MAX_KEYFRAME_REFINEMENT_M)
    assert worst <= MAX_KEYFRAME_REFINEMENT_M


def test_bad_config_and_missing_vocabulary(tmp_path):
    broken = tmp_path / "broken.yaml"
    text = open(LOOP_CONFIG).read()
    broken.write_text(re.sub(r"\nloop_closure: *1[^\n]*", "\n", text))
    result = run(str(broken), str(tmp_path / "out"), check=False)
    assert result.returncode == 2
    assert "bad configuration" in result.stdout and "loop_closure" in result.stdout

    vins_folder = tmp_path / "vins"
    (vins_folder / "support_files").mkdir(parents=True)
    (vins_folder / "config").symlink_to(os.path.join(REPO_DIR, "config"))
    result = run(LOOP_CONFIG, str(tmp_path / "out"), ["--vins-folder", str(vins_folder)],
                 check=False)
    assert result.returncode == 2
    assert "vocabulary" in result.stdout and "brief_k10L4.bin" in result.stdout


def test_loops_and_relocalization_on_a_revisiting_bag(tmp_path):
    try:
        bag, ground_truth = ensure_short_bag(SETTINGS["bag_dir"], REPO_DIR, SETTINGS["python"],
                                             variant="loop")
    except FileNotFoundError as error:
        pytest.skip(str(error))
    config = tmp_path / "relocalization.yaml"
    text = open(LOOP_CONFIG).read()
    config.write_text(re.sub(r"\nfast_relocalization: *0", "\nfast_relocalization: 1", text))
    assert "fast_relocalization: 1" in config.read_text()
    first, second = str(tmp_path / "first"), str(tmp_path / "second")
    output = run(str(config), first, bag=bag).stdout
    run(str(config), second, bag=bag)
    for name in ("vins_result_loop.csv", "vins_result_no_loop.csv"):
        identical = filecmp.cmp(os.path.join(first, name), os.path.join(second, name),
                                shallow=False)
        figure("two relocalization runs give identical " + name, int(identical), 1)
        assert identical, name + " differs between two runs"

    accepted = int(re.search(r"loops: \d+ candidates, \d+ verified, (\d+) accepted", output).group(1))
    refined = int(re.search(r"relocalization: (\d+) loop edges refined", output).group(1))
    figure("loops accepted on the loop bag", accepted, MIN_LOOPS_ON_LOOP_BAG)
    figure("loops refined by relocalization", refined, "> 0")
    assert accepted >= MIN_LOOPS_ON_LOOP_BAG
    assert 0 < refined <= accepted
    loop_ate = ate_4dof(os.path.join(first, "vins_result_loop.csv"), ground_truth)
    vio_ate = ate_4dof(os.path.join(first, "vins_result_no_loop.csv"), ground_truth)
    figure("loop bag 4-DOF ATE RMSE: loop-closed keyframes / VIO, m",
           "%.4f / %.4f" % (loop_ate, vio_ate), MAX_LOOP_BAG_ATE_4DOF_M)
    assert loop_ate <= MAX_LOOP_BAG_ATE_4DOF_M
    assert loop_ate < vio_ate, "loop closure did not improve on the VIO"


def test_topics_missing_from_the_bag_or_nothing_processed_fail_clearly(tmp_path):
    """A config whose image topic the bag lacks names the key and lists the bag's topics; one
    whose image topic carries another type processes nothing: both exit 1, in both runners."""
    vins_offline = os.path.join(os.path.dirname(os.path.dirname(SETTINGS["exe"])),
                                "vins_estimator", "vins_offline")
    text = open(NO_LOOP_CONFIG).read()
    imu_topic = re.search(r'\nimu_topic: *"?([^"\s]+)', text).group(1)
    cases = {"missing": ('"/no/such/topic"', "has no messages on /no/such/topic (image_topic)"),
             "wrong_type": ('"%s"' % imu_topic, "no frame reached the estimator")}
    for name, (topic, expected) in cases.items():
        config = tmp_path / (name + ".yaml")
        config.write_text(re.sub(r"\nimage_topic: *[^\n]*", "\nimage_topic: " + topic, text))
        for exe in (SETTINGS["exe"], vins_offline):
            command = [exe, str(config), BAG, "--output-dir", str(tmp_path / "out"),
                       "--progress", "0", "--vins-folder", REPO_DIR]
            result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                    universal_newlines=True)
            print(result.stdout[-2000:])
            assert result.returncode == 1, (exe, name, result.stdout)
            assert expected in result.stdout, (exe, name)
            if name == "missing":
                assert imu_topic + "  sensor_msgs/Imu" in result.stdout  # the bag's listing
