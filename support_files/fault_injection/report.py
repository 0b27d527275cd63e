"""Scores an estimator run on a faulty bag against the ground truth and the clean run.

Figures per fault (all in the ground truth's clock: a clock jump is undone first, `faults.unshift`):
- `finite`: every output pose is finite;
- `max_step_excess_m`: the largest step between consecutive outputs beyond the ground truth's own
  motion over the same interval, |d p_est - d p_gt| with the estimate aligned (yaw + translation)
  on its poses before the fault: a reset to a new origin or a teleport shows here;
- `output_pause_s`: the longest time without output from the fault's start on (what a user waits);
- `post_fault_ate_m`: RMSE of the poses from the fault's start on, after one 4-DOF alignment of
  the whole run (so two disjoint pieces cannot each be aligned on their own);
- `clean_post_fault_ate_m` and `ate_ratio`: the same on the clean run, and faulty / clean.
"""
import math

import numpy as np

from evaluation.alignment import AlignmentError, align_yaw_translation
from fault_injection.faults import unshift

# Estimates further than this from a ground-truth sample are not scored (s).
MAX_ASSOCIATION_GAP = 0.02
# The ATE of a short post-fault piece is dominated by noise below this; the ratio uses it as a
# floor for the clean run's figure (m).
ATE_FLOOR = 0.01


def read_vins_csv(path):
    """vins_result_no_loop.csv -> (stamps s, positions Nx3)."""
    stamps, positions = [], []
    with open(path) as stream:
        for line in stream:
            fields = [f for f in line.strip().split(",") if f]
            if len(fields) < 4:
                continue
            stamps.append(int(fields[0]) * 1e-9)
            positions.append([float(v) for v in fields[1:4]])
    return np.array(stamps), np.array(positions).reshape(-1, 3)


def read_tum_positions(path):
    data = np.loadtxt(path, comments="#")
    return data[:, 0], data[:, 1:4]


def _ground_truth_at(gt_stamps, gt_positions, stamps):
    """Linearly interpolated ground truth at `stamps`; NaN where no sample is near."""
    out = np.full((len(stamps), 3), np.nan)
    index = np.searchsorted(gt_stamps, stamps)
    for k, (t, i) in enumerate(zip(stamps, index)):
        if i <= 0 or i >= len(gt_stamps):
            continue
        t0, t1 = gt_stamps[i - 1], gt_stamps[i]
        if t1 - t0 > 2 * MAX_ASSOCIATION_GAP and min(t - t0, t1 - t) > MAX_ASSOCIATION_GAP:
            continue
        w = (t - t0) / (t1 - t0)
        out[k] = (1 - w) * gt_positions[i - 1] + w * gt_positions[i]
    return out


def _post_fault_ate(stamps, positions, gt, start):
    valid = np.all(np.isfinite(gt), axis=1) & np.all(np.isfinite(positions), axis=1)
    if np.count_nonzero(valid) < 3:
        return math.nan
    rotation, translation, _ = align_yaw_translation(positions[valid], gt[valid])
    aligned = positions @ rotation.T + translation
    after = valid & (stamps >= start)
    if not np.any(after):
        return math.nan
    return float(np.sqrt(np.mean(np.sum((aligned[after] - gt[after]) ** 2, axis=1))))


def score(fault, estimate_csv, gt_tum, clean_csv=None):
    """Figures of one faulty run (dict); `clean_csv` adds the clean run's post-fault ATE."""
    stamps, positions = read_vins_csv(estimate_csv)
    result = {"fault": fault["name"], "poses": int(len(stamps))}
    if len(stamps) == 0:
        result.update(finite=True, max_step_excess_m=math.nan, output_pause_s=math.inf,
                      post_fault_ate_m=math.nan)
        return result
    stamps = np.array([unshift(t, fault) for t in stamps])
    order = np.argsort(stamps, kind="stable")
    stamps, positions = stamps[order], positions[order]
    gt_stamps, gt_positions = read_tum_positions(gt_tum)
    gt = _ground_truth_at(gt_stamps, gt_positions, stamps)
    start = fault["start"]
    result["finite"] = bool(np.all(np.isfinite(positions)))

    # Steps, with the estimate aligned on what it output before the fault.
    before = (stamps < start) & np.all(np.isfinite(gt), axis=1)
    try:
        rotation, translation, _ = align_yaw_translation(positions[before], gt[before])
    except AlignmentError:
        rotation, translation = np.eye(3), np.zeros(3)
    aligned = positions @ rotation.T + translation
    steps = np.diff(aligned, axis=0) - np.diff(gt, axis=0)
    excess = np.linalg.norm(steps, axis=1)
    scored = np.isfinite(excess) & (stamps[1:] >= start)
    result["max_step_excess_m"] = float(np.max(excess[scored])) if np.any(scored) else 0.0
    if np.any(scored):
        worst = np.flatnonzero(scored)[np.argmax(excess[scored])]
        result["max_step_at_s"] = float(stamps[worst + 1] - fault["bag_start"])

    # The longest wait for output from the fault on (the last pose before it counts as a start).
    first = max(int(np.searchsorted(stamps, start)) - 1, 0)
    gaps = np.diff(stamps[first:])
    result["output_pause_s"] = float(np.max(gaps)) if gaps.size else math.inf
    result["post_fault_ate_m"] = _post_fault_ate(stamps, positions, gt, start)
    if clean_csv:
        clean_stamps, clean_positions = read_vins_csv(clean_csv)
        clean_gt = _ground_truth_at(gt_stamps, gt_positions, clean_stamps)
        clean = _post_fault_ate(clean_stamps, clean_positions, clean_gt, start)
        result["clean_post_fault_ate_m"] = clean
        result["ate_ratio"] = result["post_fault_ate_m"] / max(clean, ATE_FLOOR)
    return result


def format_table(rows):
    header = ("%-24s %6s %7s %9s %9s %9s %9s %7s" %
              ("fault", "resets", "finite", "max step", "pause s", "ATE post", "clean", "ratio"))
    lines = [header, "-" * len(header)]
    for r in rows:
        lines.append("%-24s %6s %7s %9.3f %9.2f %9.4f %9.4f %7.2f" % (
            r["fault"], r.get("resets", "?"), "yes" if r.get("finite") else "NO",
            r.get("max_step_excess_m", math.nan), r.get("output_pause_s", math.nan),
            r.get("post_fault_ate_m", math.nan), r.get("clean_post_fault_ate_m", math.nan),
            r.get("ate_ratio", math.nan)))
    return "\n".join(lines)
