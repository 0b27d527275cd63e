"""A start in flight that accelerates little, end to end: 20 s of hard images rendered along the
real V1_02_medium ground truth from 20 s in (seed 4: ~1.3 m/s, the camera moving from the bag's
first frame), through vins_offline with the default config and with initialization_trail_span 0.
With the window alone the alignment refuses its scale for seconds (5.7 s measured); aligned over
the frames earlier attempts reconstructed (SfmTrail, whose SfMs the RANSAC PnP fallback
rescues), the default starts within issue 24's 3 s of the motion onset, as accurately over the
rows both publish and without a jump: the scale those earlier frames observed holds the
window's solves (a distance prior) until the first marginalization (without it this bag's
output stepped 6.4 cm after the start).
Measured (AMD EPYC VM): first pose 1.9 s (5.7 s with the window alone); SE3 ATE over the rows
both publish 0.0090 / 0.0133 m; whole run 0.0139 m; largest step beyond the truth 0.016 m."""
import pytest

from conftest import figure, shared_data
from evaluation.metrics import evaluate
from evaluation.trajectory_io import read_trajectory
from offline_runs import largest_step_beyond_truth, render_bag, run_offline

MAX_FIRST_POSE_S = 3.0     # issue 24: within 3 s of the motion onset on hard images
MAX_ATE_M = 0.03           # whole run, ~2.2x the measured 0.0139 m
MAX_COMMON_ATE_RATIO = 1.2  # over the rows both publish, against the window alone (0.68 measured)
MAX_OUTPUT_STEP_M = 0.05   # the continuity bound


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    return render_bag(tmp_path_factory.mktemp("trail"), shared_data("euroc_gt/V1_02_medium.txt"),
                      "--start", "20", "--duration", "20", "--seed", "4", "--hard")


def test_a_weakly_accelerated_start_in_flight_is_aligned_over_earlier_attempts(bag, tmp_path):
    init_log = tmp_path / "init.log"
    start, initialized, csv = run_offline(bag, tmp_path, "default", {},
                                          ["--initialization-log", str(init_log)])
    window_start, _, window_csv = run_offline(bag, tmp_path, "window_alone",
                                              {"initialization_trail_span": 0})
    figure("first pose after the bag start (the motion onset), default / window alone, s",
           f"{start:.1f} / {window_start:.1f}", f"default <= {MAX_FIRST_POSE_S}")
    assert start <= MAX_FIRST_POSE_S
    assert initialized == start
    accepted = [line for line in open(init_log)
                if line.startswith("attempt,") and ",accepted," in line]
    assert accepted and "before the window too" in accepted[0], accepted
    assert "hold its scale to" in accepted[0], accepted

    truth = read_trajectory(str(bag / "groundtruth.tum"), "tum")
    default, window_alone = read_trajectory(csv, "vins"), read_trajectory(window_csv, "vins")
    whole = evaluate(truth, default).report["ate_se3_rmse"]
    figure("default: SE3 ATE of the whole run, m", f"{whole:.4f}", f"<= {MAX_ATE_M}")
    assert whole <= MAX_ATE_M
    # Over the rows both publish: from the window alone's first pose on.
    default.reduce_to_time_range(window_alone.timestamps[0])
    assert default.num_poses > 100
    ours = evaluate(truth, default).report["ate_se3_rmse"]
    theirs = evaluate(truth, window_alone).report["ate_se3_rmse"]
    figure("SE3 ATE over the rows both publish, default / window alone, m",
           f"{ours:.4f} / {theirs:.4f}", f"ratio <= {MAX_COMMON_ATE_RATIO}")
    assert ours <= MAX_COMMON_ATE_RATIO * theirs
    step = largest_step_beyond_truth(csv, str(bag / "groundtruth.tum"))
    figure("default: largest output step beyond the true motion, m", f"{step:.4f}",
           f"<= {MAX_OUTPUT_STEP_M}")
    assert step <= MAX_OUTPUT_STEP_M
