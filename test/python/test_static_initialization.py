"""Starts at rest end to end: a 10 s bag rendered along the real V2_01_easy ground truth, which
rests for ~3 s before it moves, run through vins_offline three ways: the visual start alone
(publish_rest_pose 0, the original's behaviour), the default (the pose from the rest published
until the visual start, which continues it) and static_initialization 1 (the window starts at
rest). The visual start has to wait for the motion; the other two publish from the rest, hold
still while at rest and stay as accurate; the default publishes without a pause and its
hand-over to vision is continuous.
Measured (AMD EPYC VM): first pose 4.2 / 0.4 / 0.4 s after the bag start; SE3 ATE figures are
printed by the test."""
import numpy as np
import pytest

from conftest import figure, shared_data
from evaluation.metrics import evaluate
from evaluation.trajectory_io import read_trajectory
from offline_runs import largest_step_beyond_truth, render_bag, run_offline

MIN_VISUAL_START_S = 3.0   # the bag rests until ~3 s: no visual start before the motion
MAX_STATIC_START_S = 0.5   # issue 24's bound; 0.3 s of rest are needed, frames at 10 Hz
MAX_REST_MOTION_M = 0.003  # over the first 1.5 s of output, while the ground truth rests
MAX_STATIC_ATE_M = 0.012   # ~2.4x the measured 0.0051 m
# Between two output poses, the estimate may move this much more than the ground truth did
# (the continuity bound for a hand-over to a refined state).
MAX_OUTPUT_STEP_M = 0.05
# Longest time between output poses from the first one on: frames come at 10 Hz; the window
# started at rest is published from the motion's start until vision initializes (no pause).
MAX_OUTPUT_PAUSE_S = 0.25


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    return render_bag(tmp_path_factory.mktemp("static_init"),
                      shared_data("euroc_gt/V2_01_easy.csv"), "--duration", "10", "--seed", "7")


def largest_move_at_rest(csv):
    rows = np.loadtxt(csv, delimiter=",", usecols=range(4))
    t = (rows[:, 0] - rows[0, 0]) * 1e-9
    rest = rows[t <= 1.5, 1:4]
    return float(np.max(np.linalg.norm(rest - rest[0], axis=1)))


def longest_pause(csv):
    t = np.loadtxt(csv, delimiter=",", usecols=(0,)) * 1e-9
    return float(np.max(np.diff(t)))


def test_a_start_at_rest_is_immediate_still_and_accurate(bag, tmp_path):
    runs = {name: run_offline(bag, tmp_path, name, keys) for name, keys in (
        ("visual", {"publish_rest_pose": 0}),
        ("default", {}),
        ("static", {"static_initialization": 1}))}
    visual_start, visual_init, _ = runs["visual"]
    figure("first pose after the bag start, visual start, s", visual_start,
           f">= {MIN_VISUAL_START_S}")
    assert visual_start >= MIN_VISUAL_START_S
    assert visual_init == visual_start
    for name in ("default", "static"):
        start, _, csv = runs[name]
        figure(f"first pose after the bag start, {name}, s", start, f"<= {MAX_STATIC_START_S}")
        assert start <= MAX_STATIC_START_S
        motion = largest_move_at_rest(csv)
        figure(f"{name}: largest move over the first 1.5 s at rest, m", f"{motion:.5f}",
               MAX_REST_MOTION_M)
        assert motion <= MAX_REST_MOTION_M
    # The default still initializes vision at the motion, as the visual start does.
    assert runs["default"][1] == visual_init
    step = largest_step_beyond_truth(runs["default"][2], str(bag / "groundtruth.tum"))
    figure("default: largest output step beyond the true motion, m", f"{step:.4f}",
           f"<= {MAX_OUTPUT_STEP_M}")
    assert step <= MAX_OUTPUT_STEP_M
    pause = longest_pause(runs["default"][2])
    figure("default: longest time between output poses, s", f"{pause:.2f}",
           f"<= {MAX_OUTPUT_PAUSE_S}")
    assert pause <= MAX_OUTPUT_PAUSE_S

    ground_truth = read_trajectory(str(bag / "groundtruth.tum"), "tum")
    ates = {name: evaluate(ground_truth, read_trajectory(run[2], "vins")).report["ate_se3_rmse"]
            for name, run in runs.items()}
    figure("SE3 ATE visual / default / static start, m",
           " / ".join(f"{ates[name]:.4f}" for name in ("visual", "default", "static")),
           f"default and static <= {MAX_STATIC_ATE_M}")
    assert ates["default"] <= MAX_STATIC_ATE_M
    assert ates["static"] <= MAX_STATIC_ATE_M
