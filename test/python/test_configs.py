"""The shipped configs: euroc_config_no_extrinsic.yaml (for euroc_no_extrinsic_param.launch) must
stay euroc_config.yaml with an unknown extrinsic, and euroc_rep105_config.yaml (for
euroc_rep105.launch) euroc_config.yaml with REP 105 frame names, so a change to one config cannot
silently miss the others; and every config a launch file names exists."""
import os
import re
import subprocess

import cv2
import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
CONFIG_DIR = os.path.join(REPO, "config", "euroc")
EXTRINSIC_KEYS = {"estimate_extrinsic", "extrinsicRotation", "extrinsicTranslation"}


def read_config(name, config_dir=CONFIG_DIR):
    storage = cv2.FileStorage(os.path.join(config_dir, name), cv2.FILE_STORAGE_READ)
    assert storage.isOpened(), name
    values = {}
    for key in storage.root().keys():
        node = storage.getNode(key)
        if node.isMap():  # distortion_parameters, projection_parameters
            values[key] = {k: node.getNode(k).real() for k in node.keys()}
        elif node.isString():
            values[key] = node.string()
        elif node.isReal() or node.isInt():
            values[key] = node.real()
        else:
            values[key] = np.asarray(node.mat()).tolist()
    return values


def test_no_extrinsic_config_differs_only_in_the_extrinsic():
    with_extrinsic = read_config("euroc_config.yaml")
    without = read_config("euroc_config_no_extrinsic.yaml")
    assert set(with_extrinsic) == set(without)
    differing = {k for k in with_extrinsic if with_extrinsic[k] != without[k]}
    assert differing <= EXTRINSIC_KEYS, "configs differ beyond the extrinsic: %s" % (
        sorted(differing - EXTRINSIC_KEYS))
    assert with_extrinsic["estimate_extrinsic"] == 0
    assert without["estimate_extrinsic"] == 2


FRAME_KEYS = {"world_frame_id", "body_frame_id", "camera_frame_id",
              "odometry_twist_in_child_frame", "map_frame_id"}


def test_rep105_config_differs_only_in_the_frames():
    plain = read_config("euroc_config.yaml")
    rep105 = read_config("euroc_rep105_config.yaml")
    assert set(rep105) - set(plain) == FRAME_KEYS
    differing = {k for k in plain if plain[k] != rep105[k]}
    assert not differing, "configs differ beyond the frames: %s" % sorted(differing)
    assert (rep105["world_frame_id"], rep105["body_frame_id"], rep105["map_frame_id"]) == (
        "odom", "imu_link", "map")


def test_launch_files_name_existing_configs():
    launch_dir = os.path.join(REPO, "vins_estimator", "launch")
    named = 0
    for name in sorted(os.listdir(launch_dir)):
        text = open(os.path.join(launch_dir, name)).read()
        for config in re.findall(r"config/euroc/([\w.]+\.yaml)", text):
            named += 1
            assert os.path.isfile(os.path.join(CONFIG_DIR, config)), "%s names %s" % (name, config)
    assert named >= 2


SCARAMUZZA_DIR = os.path.join(REPO, "config", "scaramuzza")
PINHOLE_BLOCKS = {"distortion_parameters", "projection_parameters"}
SCARAMUZZA_BLOCKS = {"poly_parameters", "inv_poly_parameters", "affine_parameters"}


def test_scaramuzza_config_has_every_euroc_key():
    euroc = read_config("euroc_config.yaml")
    scaramuzza = read_config("scaramuzza_config.yaml", SCARAMUZZA_DIR)
    missing = set(euroc) - PINHOLE_BLOCKS - set(scaramuzza)
    extra = set(scaramuzza) - SCARAMUZZA_BLOCKS - set(euroc)
    print(f"  figure: scaramuzza_config.yaml keys missing vs euroc = {sorted(missing)}, "
          f"extra = {sorted(extra)} (threshold none)")
    assert not missing and not extra
    assert scaramuzza["model_type"] == "SCARAMUZZA"
    assert set(scaramuzza["poly_parameters"]) == {"p%d" % i for i in range(5)}


def find_built_executable(package, name):
    # run_tests.sh sources devel/setup.bash: the devel space is on CMAKE_PREFIX_PATH.
    prefixes = os.environ.get("CMAKE_PREFIX_PATH", "").split(":")
    prefixes.append(os.path.join(REPO, ".ws", "devel"))
    for prefix in prefixes:
        path = os.path.join(prefix, "lib", package, name)
        if prefix and os.access(path, os.X_OK):
            return path
    raise AssertionError(f"{package}/{name} not built (source the workspace's devel/setup.bash)")


def run_offline_on_missing_bag(config_text, tmp_path):
    """pose_graph_offline loads the pose graph's, the tracker's and the estimator's parameters (the
    real loaders) before it opens the bag: a missing bag is the first error of a valid config."""
    text = re.sub(r'output_path: *"[^"]*"', f'output_path: "{tmp_path}/out/"', config_text)
    text = re.sub(r'pose_graph_save_path: *"[^"]*"',
                  f'pose_graph_save_path: "{tmp_path}/out/pose_graph/"', text)
    config = tmp_path / "config.yaml"
    config.write_text(text)
    exe = find_built_executable("pose_graph", "pose_graph_offline")
    return subprocess.run([exe, str(config), str(tmp_path / "missing.bag"), "--vins-folder", REPO],
                          capture_output=True, text=True, timeout=120)


def test_scaramuzza_config_loads_in_the_offline_runner(tmp_path):
    text = open(os.path.join(SCARAMUZZA_DIR, "scaramuzza_config.yaml")).read()
    result = run_offline_on_missing_bag(text, tmp_path)
    print(f"  figure: pose_graph_offline on scaramuzza_config.yaml exit code = {result.returncode} "
          f"(expected 1: the missing bag, after every parameter loaded); {result.stderr.strip()}")
    assert result.returncode == 1, result.stderr
    assert "cannot read the bag" in result.stderr and "bad configuration" not in result.stderr
    # The same run refuses a broken camera block by name (so the check above can fail).
    broken = run_offline_on_missing_bag(re.sub(r"\n   cy: [^\n]*", "", text), tmp_path)
    print(f"  error: {broken.stderr.strip()}")
    assert broken.returncode == 2 and "'affine_parameters.cy'" in broken.stderr, broken.stderr
