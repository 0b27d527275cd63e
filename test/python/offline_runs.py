"""Helpers of the end-to-end tests that run vins_offline on a rendered bag: the rendering, the
run itself, with config keys added to the default config, and what the tests measure on its
trajectory CSV."""
import os
import re
import subprocess
import sys

import numpy as np

from conftest import REPO_DIR
from test_configs import find_built_executable


SIMULATOR = os.path.join(REPO_DIR, "support_files", "scripts", "simulate_euroc.py")


def render_bag(out, trajectory, *options, timeout=900):
    """simulate_euroc.py into out/bag.bag (no ASL folder, two workers) with `options`."""
    result = subprocess.run([sys.executable, SIMULATOR, "--out", str(out), "--bag-name", "bag.bag",
                             "--trajectory", trajectory, "--no-asl", "--workers", "2", *options],
                            capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, result.stderr
    return out


def run_offline(bag, tmp_path, name, keys, extra_args=()):
    """vins_offline on bag/bag.bag with the default config plus `keys`: (first pose,
    initialization) times after the bag start and the trajectory CSV."""
    text = open(os.path.join(REPO_DIR, "config", "euroc", "euroc_config.yaml")).read()
    text = re.sub(r'output_path: *"[^"]*"', f'output_path: "{tmp_path}/out/"', text)
    text = re.sub(r'pose_graph_save_path: *"[^"]*"',
                  f'pose_graph_save_path: "{tmp_path}/out/pose_graph/"', text)
    config = tmp_path / f"{name}.yaml"
    config.write_text(text + "".join(f"\n{key}: {value}" for key, value in keys.items()) + "\n")
    output = tmp_path / f"out_{name}"
    result = subprocess.run([find_built_executable("vins_estimator", "vins_offline"), str(config),
                             str(bag / "bag.bag"), "--output-dir", str(output), "--progress", "0",
                             "--vins-folder", REPO_DIR, *extra_args],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    first_pose = re.search(r"first pose at: ([0-9.]+) s after the bag start", result.stdout)
    initialized = re.search(r"initialized at: ([0-9.]+) s after the bag start", result.stdout)
    assert first_pose and initialized, result.stdout
    return (float(first_pose.group(1)), float(initialized.group(1)),
            str(output / "vins_result_no_loop.csv"))


def largest_step_beyond_truth(csv, ground_truth_tum):
    """Between consecutive output poses: how much further the estimate moved than the truth."""
    rows = np.loadtxt(csv, delimiter=",", usecols=range(4))
    truth = np.loadtxt(ground_truth_tum, usecols=range(4))
    t = rows[:, 0] * 1e-9
    truth_p = np.column_stack([np.interp(t, truth[:, 0], truth[:, k]) for k in (1, 2, 3)])
    est_step = np.linalg.norm(np.diff(rows[:, 1:4], axis=0), axis=1)
    true_step = np.linalg.norm(np.diff(truth_p, axis=0), axis=1)
    return float(np.max(est_step - true_step))
