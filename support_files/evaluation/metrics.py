"""Scoring an estimated trajectory against ground truth (evo's association, alignment, APE/RPE)."""
import copy
import math
from dataclasses import dataclass

import numpy as np
from evo.core import filters, geometry, metrics, sync
from evo.core.units import Unit

from .alignment import AlignmentError, align_yaw_translation, se3_matrix


class EvaluationError(Exception):
    """The two trajectories cannot be compared (no common time, degenerate motion...)."""


@dataclass
class EvaluationOptions:
    max_time_difference: float = 0.01   # s, association tolerance
    estimate_time_offset: float = 0.0   # s, added to the estimate's stamps before association
    with_sim3: bool = False
    rpe_delta: float = 1.0
    rpe_unit: str = "m"                 # "m" (path length) or "frames"
    coverage_max_gap: float = 1.0       # s, longer gaps between matched poses are not covered
    first_seconds: float = 10.0         # s after the first matched pose: the start-up's ATE


@dataclass
class EvaluationResult:
    report: dict                # the figures (JSON-serialisable)
    reference: object           # associated ground truth (PoseTrajectory3D)
    aligned: dict               # alignment name -> associated estimate after that alignment
    errors: dict                # alignment name -> per-pose position error (m)


MIN_MATCHED_POSES = 3


def _ate_translation_errors(reference, estimate):
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((reference, estimate))
    return ape


def _rmse(values):
    return float(np.sqrt(np.mean(np.square(values)))) if len(values) else float("nan")


def covered_time(stamps, max_gap):
    """Total length of the intervals between consecutive stamps that are at most max_gap long."""
    gaps = np.diff(np.sort(np.asarray(stamps, dtype=float)))
    return float(np.sum(gaps[gaps <= max_gap]))


def _relative_pose_error(reference, estimate, options):
    """Translation and rotation RPE; None values when the path is too short for the delta."""
    if options.rpe_unit == "m":
        delta, unit = float(options.rpe_delta), Unit.meters
    elif options.rpe_unit == "frames":
        delta, unit = int(options.rpe_delta), Unit.frames
    else:
        raise EvaluationError(f"unknown RPE unit '{options.rpe_unit}' (expected m or frames)")
    results = {}
    for relation, key in ((metrics.PoseRelation.translation_part, "rpe_trans_rmse"),
                          (metrics.PoseRelation.rotation_angle_deg, "rpe_rot_rmse_deg")):
        # Pairs chosen on the ground truth, so the delta means the same for every estimate.
        rpe = metrics.RPE(relation, delta=delta, delta_unit=unit, all_pairs=False,
                          pairs_from_reference=True)
        try:
            rpe.process_data((reference, estimate))
        except (filters.FilterException, metrics.MetricsException):
            results[key] = None
            results["rpe_pairs"] = 0
            continue
        results[key] = float(rpe.get_statistic(metrics.StatisticsType.rmse))
        results["rpe_pairs"] = int(len(rpe.error))
    return results


def evaluate(ground_truth, estimate, options=None):
    """Associates, aligns and scores; returns an EvaluationResult. Inputs are not modified."""
    options = options or EvaluationOptions()
    try:
        reference, associated = sync.associate_trajectories(
            ground_truth, estimate, max_diff=options.max_time_difference,
            offset_2=options.estimate_time_offset,
            first_name="ground truth", snd_name="estimate")
    except sync.SyncException as error:
        raise EvaluationError(
            f"no common timestamps: {error} (ground truth spans "
            f"{ground_truth.timestamps[0]:.3f}..{ground_truth.timestamps[-1]:.3f} s, estimate "
            f"{estimate.timestamps[0]:.3f}..{estimate.timestamps[-1]:.3f} s)") from None
    matched = reference.num_poses
    if matched < MIN_MATCHED_POSES:
        raise EvaluationError(f"only {matched} poses matched within "
                              f"{options.max_time_difference} s; need at least {MIN_MATCHED_POSES}")

    aligned, errors = {}, {}
    report = {"matched": int(matched), "gt_poses": int(ground_truth.num_poses),
              "est_poses": int(estimate.num_poses)}

    se3 = copy.deepcopy(associated)
    try:
        se3.align(reference, correct_scale=False)
    except geometry.GeometryException as error:
        raise EvaluationError(f"SE3 alignment failed: {error} (does the estimate move?)") from None
    aligned["se3"] = se3

    four_dof = copy.deepcopy(associated)
    try:
        rotation, translation, yaw = align_yaw_translation(associated.positions_xyz,
                                                           reference.positions_xyz)
    except AlignmentError as error:
        raise EvaluationError(str(error)) from None
    four_dof.transform(se3_matrix(rotation, translation))
    aligned["4dof"] = four_dof
    report["alignment_4dof_yaw_deg"] = math.degrees(yaw)

    if options.with_sim3:
        sim3 = copy.deepcopy(associated)
        try:
            _, _, scale = sim3.align(reference, correct_scale=True)
        except geometry.GeometryException as error:
            raise EvaluationError(f"Sim3 alignment failed: {error}") from None
        aligned["sim3"] = sim3
        report["sim3_scale"] = float(scale)

    for name in ("se3", "4dof", "sim3"):
        if name not in aligned:
            report[f"ate_{name}_rmse"] = None
            continue
        ape = _ate_translation_errors(reference, aligned[name])
        errors[name] = np.asarray(ape.error)
        report[f"ate_{name}_rmse"] = _rmse(ape.error)
        report[f"ate_{name}_max"] = float(np.max(ape.error))

    # The start-up against the rest, both under the whole run's SE3 alignment: an error made while
    # initializing (scale, gravity) stays in the trajectory, so it shows in both, but most here.
    # The alignment fits a drifting run best in its middle, so both of its ends carry the drift:
    # the last seconds, where the start plays no part, against the run between the two ends tell
    # that edge effect from the start-up's own error.
    stamps = reference.timestamps
    start_up = stamps - stamps[0] < options.first_seconds
    end = stamps[-1] - stamps < options.first_seconds
    report["first_seconds"] = options.first_seconds
    report["ate_se3_first_rmse"] = _rmse(errors["se3"][start_up])
    report["ate_se3_rest_rmse"] = _rmse(errors["se3"][~start_up])
    report["ate_se3_last_rmse"] = _rmse(errors["se3"][end])
    report["ate_se3_between_rmse"] = _rmse(errors["se3"][~start_up & ~end])

    # RPE is invariant to the rigid alignment; use the SE3-aligned copy for clarity.
    report.update(_relative_pose_error(reference, aligned["se3"], options))
    report["rpe_delta"] = options.rpe_delta
    report["rpe_unit"] = options.rpe_unit

    gt_duration = float(ground_truth.timestamps[-1] - ground_truth.timestamps[0])
    report["gt_duration"] = gt_duration
    report["duration"] = float(reference.timestamps[-1] - reference.timestamps[0])
    covered = covered_time(reference.timestamps, options.coverage_max_gap)
    report["coverage"] = min(1.0, covered / gt_duration) if gt_duration > 0 else 0.0
    return EvaluationResult(report=report, reference=reference, aligned=aligned, errors=errors)
