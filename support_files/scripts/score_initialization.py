#!/usr/bin/env python3
"""Scores the initialization of a vins_offline run against ground truth.

Reads the run's `--initialization-log` CSV (attempts and the accepted windows' states), the
ground truth (TUM: t x y z qx qy qz qw, body = IMU frame, world z up) and optionally the run's
vins_result_no_loop.csv, and prints one line per accepted initialization:

- time to first pose (bag start -> the accepted frame) and the motion onset from the ground
  truth (first time the body is 5 cm or 5 deg away from its start pose): the lag between them
  is what the initializer could still gain;
- refused attempts before it, grouped by reason;
- scale error: similarity (Umeyama) fit of the window's positions onto the ground truth
  (|s - 1|), with the window's true travel;
- gravity error: angle between the estimated and the true "up" direction in the body frame
  (roll/pitch error), the largest over the window's frames;
- with --est: the same two figures over the first --after seconds of output poses (after the
  first window optimizations);
- every attempt that reached the visual-inertial alignment (accepted or refused, "alignment" and
  "candidate" rows; the alignment over earlier attempts' frames when it was tried): its true
  scale error (the window's positions fitted onto the truth) against the relative std it
  reported, i.e. whether the scale check refused the right windows. A ratio error / std far
  above 1 means the std was overconfident.

Usage: score_initialization.py --gt GT.tum --log init.csv [--est vins_result_no_loop.csv]
       [--name NAME] [--after 3] [--json OUT]
"""
import argparse
import collections
import csv
import json
import os
import re
import sys

import numpy as np
from evo.core.geometry import umeyama_alignment
from scipy.spatial.transform import Rotation, Slerp

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from evaluation.trajectory_io import read_trajectory  # noqa: E402

ONSET_DISTANCE_M = 0.05
ONSET_ANGLE_DEG = 5.0


class GroundTruth:
    def __init__(self, path):
        trajectory = read_trajectory(path)
        self.t = trajectory.timestamps
        self.p = trajectory.positions_xyz
        self.R = Rotation.from_quat(trajectory.orientations_quat_wxyz[:, [1, 2, 3, 0]])
        self.slerp = Slerp(self.t, self.R)

    def at(self, stamps):
        stamps = np.asarray(stamps)
        inside = (stamps >= self.t[0]) & (stamps <= self.t[-1])
        stamps = stamps[inside]
        p = np.column_stack([np.interp(stamps, self.t, self.p[:, i]) for i in range(3)])
        return inside, p, self.slerp(stamps)

    def motion_onset(self):
        """First time the body is ONSET_DISTANCE_M or ONSET_ANGLE_DEG from its start pose."""
        distance = np.linalg.norm(self.p - self.p[0], axis=1)
        angle = np.degrees((self.R[0].inv() * self.R).magnitude())
        moved = np.nonzero((distance > ONSET_DISTANCE_M) | (angle > ONSET_ANGLE_DEG))[0]
        return self.t[moved[0]] if len(moved) else float("nan")


def umeyama_scale(est, gt):
    """Scale s of the similarity gt ~ s R est + t (least squares, evo's Umeyama)."""
    _, _, scale = umeyama_alignment(np.asarray(est).T, np.asarray(gt).T, with_scale=True)
    return float(scale)


def up_error_deg(R_est, R_gt):
    """Angle between the world up direction seen in the estimated and in the true body frame."""
    up = np.array([0.0, 0.0, 1.0])
    a = R_est.inv().apply(up)
    b = R_gt.inv().apply(up)
    cos = np.clip(np.sum(a * b, axis=1), -1.0, 1.0)
    return np.degrees(np.arccos(cos))


def score_poses(gt, stamps, positions, quats_wxyz):
    inside, p_gt, R_gt = gt.at(stamps)
    p = np.asarray(positions)[inside]
    q = np.asarray(quats_wxyz)[inside]
    R = Rotation.from_quat(q[:, [1, 2, 3, 0]])
    travel = float(np.max(np.linalg.norm(p_gt - p_gt[0], axis=1))) if len(p_gt) else 0.0
    scale = umeyama_scale(p, p_gt) if len(p) >= 3 and travel > 1e-3 else float("nan")
    gravity = up_error_deg(R, R_gt)
    return {
        "scale_error_pct": 100.0 * abs(scale - 1.0),
        "gravity_error_deg_max": float(np.max(gravity)),
        "gravity_error_deg_mean": float(np.mean(gravity)),
        "true_travel_m": travel,
        "poses": int(len(p)),
    }


def score_alignments(gt, alignments, candidates):
    """Per alignment: bag time, reported relative std, signed true scale error (estimate - truth)
    / estimate, the std's own normalization, from a similarity fit of its positions onto the
    truth (negative: the estimate is too small)."""
    scored = []
    for bag_t, (_, relative_std, _) in sorted(alignments.items()):
        rows = np.array(candidates.get(bag_t, []))
        if len(rows) < 3:
            continue
        inside, p_gt, _ = gt.at(rows[:, 0])
        if inside.sum() < 3 or np.ptp(p_gt, axis=0).max() < 1e-3:
            continue
        truth_over_estimate = umeyama_scale(rows[inside, 1:4], p_gt)
        scored.append({"bag_s": bag_t, "relative_std": relative_std,
                       "scale_error": 1.0 - truth_over_estimate})
    return scored


def summarize_alignments(scored, accepted_at):
    """One line: how the true scale errors of the alignments compare with their stds."""
    if not scored:
        return None
    ratio = np.array([abs(a["scale_error"]) / max(a["relative_std"], 1e-12) for a in scored])
    refused = [a for a in scored if a["bag_s"] not in accepted_at]
    accepted = [a for a in scored if a["bag_s"] in accepted_at]
    line = ("%d alignments (%d refused): true scale error / reported std median %.2f, 90th "
            "percentile %.2f" % (len(scored), len(refused), np.median(ratio),
                                 np.percentile(ratio, 90)))
    if refused:
        errors = np.abs([a["scale_error"] for a in refused])
        line += ("; refused windows' true scale error median %.1f %%, %d of %d within 5 %%"
                 % (100 * np.median(errors), int(np.sum(errors <= 0.05)), len(refused)))
    if accepted:
        line += "; accepted: %s" % ", ".join("%+.1f %%" % (100 * a["scale_error"])
                                            for a in accepted)
    return line


def reason_kind(message):
    """The reason without its numbers, so that refusals group by kind."""
    kind = re.sub(r"[-+]?\d[\d.e+-]*", "#", message)
    return kind.split(":")[0] + (":" + kind.split(":")[1] if kind.count(":") >= 1 else "")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gt", required=True)
    parser.add_argument("--log", required=True)
    parser.add_argument("--est")
    parser.add_argument("--name", default="")
    parser.add_argument("--after", type=float, default=3.0)
    parser.add_argument("--json")
    args = parser.parse_args()

    gt = GroundTruth(args.gt)
    attempts, windows = [], collections.defaultdict(list)
    alignments, candidates = {}, collections.defaultdict(list)
    with open(args.log) as f:
        for line in f:
            if line.startswith("#"):
                continue
            kind, rest = line.rstrip("\n").split(",", 1)
            if kind == "attempt":
                bag_t, outcome, message = rest.split(",", 2)
                attempts.append((float(bag_t), outcome, message))
            elif kind == "window":
                values = [float(v) for v in rest.split(",")]
                windows[values[0]].append(values[1:])
            elif kind == "alignment":
                values = [float(v) for v in rest.split(",")]
                alignments[values[0]] = tuple(values[1:4])
            elif kind == "candidate":
                values = [float(v) for v in rest.split(",")]
                candidates[values[0]].append(values[1:5])

    results = []
    refusals = collections.Counter()
    for bag_t, outcome, message in attempts:
        if outcome == "refused":
            refusals[reason_kind(message)] += 1
            continue
        window = np.array(windows[bag_t])
        bag_start = window[-1, 0] - bag_t
        result = {"name": args.name, "first_pose_s": bag_t,
                  "motion_onset_s": gt.motion_onset() - bag_start,
                  "refused_before": sum(refusals.values()),
                  "refusal_reasons": dict(refusals.most_common())}
        result["at_acceptance"] = score_poses(gt, window[:, 0], window[:, 1:4], window[:, 4:8])
        if args.est:
            with open(args.est) as f:
                rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
            est = np.array([[float(v) for v in r[:8]] for r in rows])
            est[:, 0] *= 1e-9
            t0 = window[-1, 0]
            mask = (est[:, 0] >= t0 - 1e-6) & (est[:, 0] <= t0 + args.after)
            if mask.sum() >= 3:
                result["first_seconds"] = score_poses(gt, est[mask, 0], est[mask, 1:4],
                                                      est[mask, 4:8])
        results.append(result)
        refusals = collections.Counter()

    for r in results:
        a = r["at_acceptance"]
        line = ("%s first pose %.2f s (motion onset %.2f s, lag %.2f s), %d refused before; "
                "at acceptance: scale error %.2f %%, gravity error max %.2f deg (travel %.2f m)"
                % (r["name"], r["first_pose_s"], r["motion_onset_s"],
                   r["first_pose_s"] - r["motion_onset_s"], r["refused_before"],
                   a["scale_error_pct"], a["gravity_error_deg_max"], a["true_travel_m"]))
        if "first_seconds" in r:
            b = r["first_seconds"]
            line += ("; first %.0f s of output: scale error %.2f %%, gravity error max %.2f deg"
                     % (args.after, b["scale_error_pct"], b["gravity_error_deg_max"]))
        print(line)
        for reason, count in r["refusal_reasons"].items():
            print("    %4d x %s" % (count, reason))
    if not results:
        print("%s never initialized (%d refused attempts)" % (args.name, len(attempts)))
    scored = score_alignments(gt, alignments, candidates)
    summary = summarize_alignments(scored, {r["first_pose_s"] for r in results})
    if summary:
        print("%s %s" % (args.name, summary))
    for r in results:
        r["alignments"] = [a for a in scored if a["bag_s"] <= r["first_pose_s"]]
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)
    return 0 if results else 1


if __name__ == "__main__":
    sys.exit(main())
