"""Static initialization end to end: a 10 s bag rendered along the real V2_01_easy ground truth,
which rests for ~3 s before it moves, run through vins_offline with static_initialization 0 and 1.
The visual start has to wait for the motion; the static one starts at rest, holds still while
at rest and stays as accurate. Measured (AMD EPYC VM): first pose 4.2 s / 0.5 s after the bag
start, SE3 ATE 0.0042 / 0.0051 m, the rest estimate within 1.1 mm over its first 1.5 s."""
import os
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO_DIR, figure, shared_data
from evaluation.metrics import evaluate
from evaluation.trajectory_io import read_trajectory
from test_configs import find_built_executable

SCRIPT = os.path.join(REPO_DIR, "support_files", "scripts", "simulate_euroc.py")
MIN_VISUAL_START_S = 3.0   # the bag rests until ~3 s: no visual start before the motion
MAX_STATIC_START_S = 0.6   # 0.3 s of rest are needed, frames at 10 Hz
MAX_REST_MOTION_M = 0.003  # over the first 1.5 s of output, while the ground truth rests
MAX_STATIC_ATE_M = 0.012   # ~2.4x the measured 0.0051 m


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    out = tmp_path_factory.mktemp("static_init")
    trajectory = shared_data("euroc_gt/V2_01_easy.csv")
    result = subprocess.run([sys.executable, SCRIPT, "--out", str(out), "--bag-name", "bag.bag",
                             "--trajectory", trajectory, "--duration", "10", "--seed", "7",
                             "--no-asl", "--workers", "2"],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    return out


def run_offline(bag, tmp_path, static):
    text = open(os.path.join(REPO_DIR, "config", "euroc", "euroc_config.yaml")).read()
    text = re.sub(r'output_path: *"[^"]*"', f'output_path: "{tmp_path}/out/"', text)
    text = re.sub(r'pose_graph_save_path: *"[^"]*"',
                  f'pose_graph_save_path: "{tmp_path}/out/pose_graph/"', text)
    config = tmp_path / f"static_{static}.yaml"
    config.write_text(text + f"\nstatic_initialization: {static}\n")
    output = tmp_path / f"out_{static}"
    result = subprocess.run([find_built_executable("vins_estimator", "vins_offline"), str(config),
                             str(bag / "bag.bag"), "--output-dir", str(output), "--progress", "0",
                             "--vins-folder", REPO_DIR], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr
    start = re.search(r"initialized at: ([0-9.]+) s after the bag start", result.stdout)
    assert start, result.stdout
    return float(start.group(1)), str(output / "vins_result_no_loop.csv")


def test_a_start_at_rest_is_immediate_still_and_accurate(bag, tmp_path):
    visual_start, visual_csv = run_offline(bag, tmp_path, 0)
    static_start, static_csv = run_offline(bag, tmp_path, 1)
    figure("first pose after the bag start, visual start, s", visual_start,
           f">= {MIN_VISUAL_START_S}")
    figure("first pose after the bag start, static start, s", static_start,
           f"<= {MAX_STATIC_START_S}")
    assert visual_start >= MIN_VISUAL_START_S
    assert static_start <= MAX_STATIC_START_S

    rows = np.loadtxt(static_csv, delimiter=",", usecols=range(4))
    t = (rows[:, 0] - rows[0, 0]) * 1e-9
    rest = rows[t <= 1.5, 1:4]
    motion = float(np.max(np.linalg.norm(rest - rest[0], axis=1)))
    figure("static start: largest move over the first 1.5 s at rest, m", f"{motion:.5f}",
           MAX_REST_MOTION_M)
    assert motion <= MAX_REST_MOTION_M

    ground_truth = read_trajectory(str(bag / "groundtruth.tum"), "tum")
    ates = {name: evaluate(ground_truth, read_trajectory(csv, "vins")).report["ate_se3_rmse"]
            for name, csv in (("visual", visual_csv), ("static", static_csv))}
    figure("SE3 ATE visual / static start, m", f"{ates['visual']:.4f} / {ates['static']:.4f}",
           f"static <= {MAX_STATIC_ATE_M}")
    assert ates["static"] <= MAX_STATIC_ATE_M
