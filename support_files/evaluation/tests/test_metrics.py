"""ATE / RPE / coverage on synthetic trajectories with known errors."""
import copy

import numpy as np
import pytest
from conftest import make_trajectory, synthetic_ground_truth, transformed_copy
from evo.core.trajectory import PoseTrajectory3D
from scipy.spatial.transform import Rotation

from evaluation.metrics import EvaluationError, EvaluationOptions, covered_time, evaluate

NOISE = 0.01  # m per axis: the expected position ATE is NOISE * sqrt(3)


@pytest.fixture(scope="module")
def ground_truth():
    return synthetic_ground_truth()


def test_ground_truth_against_itself_scores_zero(ground_truth, figure):
    report = evaluate(ground_truth, copy.deepcopy(ground_truth),
                      EvaluationOptions(with_sim3=True)).report
    worst = max(report["ate_se3_rmse"], report["ate_4dof_rmse"], report["ate_sim3_rmse"],
                report["rpe_trans_rmse"])
    figure("self ATE/RPE max", worst, 1e-9)
    assert worst < 1e-9
    assert report["matched"] == ground_truth.num_poses
    assert report["coverage"] == pytest.approx(1.0)


def test_rigid_offset_with_roll_pitch_and_noise(ground_truth, figure):
    offset = Rotation.from_euler("ZYX", [40.0, -3.0, 5.0], degrees=True)
    estimate = transformed_copy(ground_truth, offset, (1.0, -2.0, 0.5), position_noise=NOISE)
    report = evaluate(ground_truth, estimate).report
    expected = NOISE * np.sqrt(3.0)
    figure("SE3 ATE with roll/pitch offset", report["ate_se3_rmse"], f"{expected:.4f} +-10%")
    figure("4-DOF ATE with roll/pitch offset", report["ate_4dof_rmse"], f"> {5 * expected:.3f}")
    assert report["ate_se3_rmse"] == pytest.approx(expected, rel=0.1)
    # 4-DOF alignment cannot undo the 5 deg roll / 3 deg pitch: over the +-3 m flight that
    # leaves decimetres of error, far above the noise.
    assert report["ate_4dof_rmse"] > 5.0 * expected


def test_yaw_only_offset_with_noise(ground_truth, figure):
    offset = Rotation.from_euler("z", -120.0, degrees=True)
    estimate = transformed_copy(ground_truth, offset, (-3.0, 4.0, -1.0), position_noise=NOISE)
    report = evaluate(ground_truth, estimate).report
    expected = NOISE * np.sqrt(3.0)
    figure("4-DOF ATE with yaw-only offset", report["ate_4dof_rmse"], f"{expected:.4f} +-10%")
    assert report["ate_4dof_rmse"] == pytest.approx(expected, rel=0.1)
    assert report["ate_se3_rmse"] == pytest.approx(expected, rel=0.1)
    # The estimate's world is the ground truth's rotated by -120 deg: aligning back is +120.
    assert report["alignment_4dof_yaw_deg"] == pytest.approx(120.0, abs=0.1)


def test_scale_error_shows_in_se3_but_not_in_sim3(ground_truth, figure):
    offset = Rotation.from_euler("z", 30.0, degrees=True)
    estimate = transformed_copy(ground_truth, offset, (0.5, 0.5, 0.0), scale=1.2)
    report = evaluate(ground_truth, estimate, EvaluationOptions(with_sim3=True)).report
    figure("SE3 ATE of a 1.2x scaled copy", report["ate_se3_rmse"], "> 0.1")
    figure("Sim3 ATE of a 1.2x scaled copy", report["ate_sim3_rmse"], 1e-9)
    assert report["ate_se3_rmse"] > 0.1
    assert report["ate_sim3_rmse"] < 1e-9
    assert report["sim3_scale"] == pytest.approx(1.0 / 1.2, rel=1e-9)


def test_rpe_measures_a_known_drift(ground_truth, figure):
    # Constant world-frame drift 0.01 m/s: every 1 s (20 poses) the relative motion is 1 cm off.
    drifted = copy.deepcopy(ground_truth)
    elapsed = ground_truth.timestamps - ground_truth.timestamps[0]
    positions = ground_truth.positions_xyz + np.outer(elapsed, [0.01, 0.0, 0.0])
    drifted = PoseTrajectory3D(positions_xyz=positions,
                               orientations_quat_wxyz=ground_truth.orientations_quat_wxyz,
                               timestamps=ground_truth.timestamps)
    report = evaluate(ground_truth, drifted,
                      EvaluationOptions(rpe_delta=20, rpe_unit="frames")).report
    figure("RPE per 20 frames with 1 cm/s drift", report["rpe_trans_rmse"], "0.01 +-1e-6")
    assert report["rpe_trans_rmse"] == pytest.approx(0.01, abs=1e-6)
    assert report["rpe_rot_rmse_deg"] < 1e-6


def test_coverage_counts_only_the_estimated_time(ground_truth, figure):
    stamps = ground_truth.timestamps
    start = stamps[0]
    # Estimate for 0..20 s and 30..60 s of the 60 s ground truth: 50 s covered of ~60 s.
    keep = np.flatnonzero((stamps - start < 20.0) | (stamps - start >= 30.0))
    partial = copy.deepcopy(ground_truth)
    partial.reduce_to_ids(keep)
    report = evaluate(ground_truth, partial).report
    expected = (stamps[keep[-1]] - stamps[keep[0]] - 10.05) / (stamps[-1] - stamps[0])
    figure("coverage with a 10 s gap", report["coverage"], f"{expected:.4f} +-1e-6")
    assert report["coverage"] == pytest.approx(expected, abs=1e-6)
    assert report["matched"] == keep.size


def test_covered_time_ignores_long_gaps():
    assert covered_time([0.0, 0.1, 0.2, 5.0, 5.1], max_gap=1.0) == pytest.approx(0.3)


def test_time_offset_is_applied_before_association(ground_truth):
    # Half a sample period (20 Hz) late: every stamp is 25 ms from the nearest ground truth.
    late = copy.deepcopy(ground_truth)
    late.timestamps = late.timestamps + 0.025
    with pytest.raises(EvaluationError, match="no common timestamps"):
        evaluate(ground_truth, late)
    report = evaluate(ground_truth, late, EvaluationOptions(estimate_time_offset=-0.025)).report
    assert report["matched"] == ground_truth.num_poses
    assert report["ate_se3_rmse"] < 1e-9


def test_stationary_estimate_is_rejected(ground_truth):
    stamps = ground_truth.timestamps
    static = make_trajectory(stamps, np.zeros((stamps.size, 3)),
                             Rotation.identity(stamps.size))
    with pytest.raises(EvaluationError):
        evaluate(ground_truth, static)


def test_too_few_matches_are_rejected(ground_truth):
    short = copy.deepcopy(ground_truth)
    short.reduce_to_ids([0, 1])
    with pytest.raises(EvaluationError, match="only 2 poses matched"):
        evaluate(ground_truth, short)


def test_start_up_error_is_reported_apart_from_the_rest(ground_truth, figure):
    # 5 cm of error in the first 10 s after the first pose (a bad initialization), 1 cm after.
    rng = np.random.default_rng(7)
    t = ground_truth.timestamps - ground_truth.timestamps[0]
    sigma = np.where(t < 10.0, 0.05, 0.01)[:, None] / np.sqrt(3.0)
    noisy = make_trajectory(ground_truth.timestamps,
                            ground_truth.positions_xyz + sigma * rng.standard_normal((t.size, 3)),
                            Rotation.from_quat(ground_truth.orientations_quat_wxyz[:, [1, 2, 3, 0]]))
    report = evaluate(ground_truth, noisy, EvaluationOptions(first_seconds=10.0)).report
    figure("start-up ATE", report["ate_se3_first_rmse"], "0.05 m +-15 %")
    figure("ATE after the start-up", report["ate_se3_rest_rmse"], "0.01 m +-15 %")
    assert report["ate_se3_first_rmse"] == pytest.approx(0.05, rel=0.15)
    assert report["ate_se3_rest_rmse"] == pytest.approx(0.01, rel=0.15)


def test_both_ends_are_reported_apart_from_the_run_between(ground_truth, figure):
    # 5 cm in the first 10 s, 3 cm in the last 10 s, 1 cm between: the end is the alignment
    # edge a drifting run has at both ends, the start adds what the start-up did.
    rng = np.random.default_rng(11)
    t = ground_truth.timestamps - ground_truth.timestamps[0]
    sigma = np.where(t < 10.0, 0.05, np.where(t[-1] - t < 10.0, 0.03, 0.01))[:, None] / np.sqrt(3.0)
    noisy = make_trajectory(ground_truth.timestamps,
                            ground_truth.positions_xyz + sigma * rng.standard_normal((t.size, 3)),
                            Rotation.from_quat(ground_truth.orientations_quat_wxyz[:, [1, 2, 3, 0]]))
    report = evaluate(ground_truth, noisy, EvaluationOptions(first_seconds=10.0)).report
    figure("ATE of the last 10 s", report["ate_se3_last_rmse"], "0.03 m +-15 %")
    figure("ATE between the first and the last 10 s", report["ate_se3_between_rmse"],
           "0.01 m +-15 %")
    assert report["ate_se3_first_rmse"] == pytest.approx(0.05, rel=0.15)
    assert report["ate_se3_last_rmse"] == pytest.approx(0.03, rel=0.15)
    assert report["ate_se3_between_rmse"] == pytest.approx(0.01, rel=0.15)
