"""Pose graph runs against ground truth: pose_graph_offline's map folder (loops and their relative
poses), loop correctness, its summary (loops, CPU) and ATE with a fixed alignment (map frame).

Used by support_files/scripts/loop_closure_report.py and measure_relocalization.py.
"""
import copy
import math
import os
import re
import subprocess
from dataclasses import dataclass

import numpy as np
from evo.core import sync
from scipy.spatial.transform import Rotation

from .metrics import EvaluationOptions, evaluate

GRAPH_FILE = "pose_graph.txt"
# A loop is wrong when its relative pose is this far from the truth's (the loop-detection
# evaluation's bounds, docs/benchmarks.md "Place recognition").
WRONG_LOOP_METRES = 0.3
WRONG_LOOP_DEGREES = 3.0


class PoseGraphRunError(Exception):
    """A run failed or its outputs cannot be read; the message says which and why."""


@dataclass
class MapKeyframe:
    index: int
    stamp_ns: int
    sequence: int
    position: np.ndarray  # corrected (map frame)
    has_loop: bool
    old_index: int
    relative_t: np.ndarray  # current position in the old keyframe's body frame
    relative_yaw: float  # rad, yaw(current) - yaw(old)
    inliers: int


def read_map_keyframes(folder):
    """The keyframes of `folder`/pose_graph.txt (the map format of pose_graph/README.md)."""
    path = os.path.join(folder, GRAPH_FILE)
    try:
        with open(path) as stream:
            lines = stream.read().splitlines()
    except OSError as error:
        raise PoseGraphRunError(f"{path}: {error.strerror}") from None
    keyframes, expected = [], None
    for number, line in enumerate(lines, 1):
        fields = line.split()
        if expected is None:
            if len(fields) == 2 and fields[0] == "keyframes":
                expected = int(fields[1])
            continue
        if len(keyframes) == expected:
            break
        if len(fields) != 28:
            raise PoseGraphRunError(f"{path}:{number}: {len(fields)} fields, expected 28")
        values = [float(v) for v in fields]
        keyframes.append(MapKeyframe(
            index=int(fields[0]), stamp_ns=int(fields[1]), sequence=int(fields[2]),
            position=np.array(values[10:13]), has_loop=fields[17] != "0",
            old_index=int(fields[18]), relative_t=np.array(values[19:22]),
            relative_yaw=values[26], inliers=int(fields[27])))
    if expected is None or len(keyframes) != expected:
        raise PoseGraphRunError(f"{path}: expected a 'keyframes N' line and N keyframes")
    return keyframes


def _yaw(rotation):
    """Yaw of the ZYX Euler angles (the pose graph's convention)."""
    return rotation.as_euler("ZYX")[0]


def _wrap(angle):
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _truth_at(ground_truth, stamp_ns, tolerance_s=0.005):
    """Position and rotation of the ground-truth pose nearest to the stamp, None if too far."""
    stamps = ground_truth.timestamps
    t = stamp_ns * 1e-9
    i = int(np.clip(np.searchsorted(stamps, t), 1, len(stamps) - 1))
    i = i - 1 if abs(stamps[i - 1] - t) <= abs(stamps[i] - t) else i
    if abs(stamps[i] - t) > tolerance_s:
        return None
    w, x, y, z = ground_truth.orientations_quat_wxyz[i]
    return ground_truth.positions_xyz[i], Rotation.from_quat([x, y, z, w])


@dataclass
class LoopCheck:
    current_index: int
    old_index: int
    current_stamp_ns: int
    inliers: int
    translation_error: float  # m, loop relative position vs the truth's
    yaw_error_deg: float

    @property
    def wrong(self):
        return (self.translation_error > WRONG_LOOP_METRES or
                abs(self.yaw_error_deg) > WRONG_LOOP_DEGREES)


def check_loops(keyframes, ground_truths):
    """Every loop's relative pose against the truth's relative pose of its two keyframes.

    ground_truths: trajectories (evo) that together cover every keyframe stamp (one per session).
    Loops whose keyframes have no ground truth within 5 ms are left out.
    """
    checks = []
    by_index = {kf.index: kf for kf in keyframes}

    def truth(stamp_ns):
        for ground_truth in ground_truths:
            pose = _truth_at(ground_truth, stamp_ns)
            if pose is not None:
                return pose
        return None

    for kf in keyframes:
        if not kf.has_loop:
            continue
        old = by_index[kf.old_index]
        current_truth, old_truth = truth(kf.stamp_ns), truth(old.stamp_ns)
        if current_truth is None or old_truth is None:
            continue
        (p_cur, r_cur), (p_old, r_old) = current_truth, old_truth
        true_relative_t = r_old.inv().apply(p_cur - p_old)
        true_relative_yaw = _wrap(_yaw(r_cur) - _yaw(r_old))
        checks.append(LoopCheck(
            kf.index, kf.old_index, kf.stamp_ns, kf.inliers,
            float(np.linalg.norm(kf.relative_t - true_relative_t)),
            math.degrees(_wrap(kf.relative_yaw - true_relative_yaw))))
    return checks


def run_pose_graph_offline(runner, config, bag, output_dir, load_map=None, save_map=None,
                           extra=()):
    """Runs pose_graph_offline; returns (stdout, stderr). Raises PoseGraphRunError on failure."""
    command = [runner, config, bag, "--output-dir", output_dir, *extra]
    if load_map:
        command += ["--load-map", load_map]
    if save_map:
        command += ["--save-map", save_map]
    result = subprocess.run(command, capture_output=True, text=True)
    with open(os.path.join(output_dir, "pose_graph_offline.log"), "w") as log:
        log.write(result.stdout + result.stderr)
    if result.returncode != 0:
        raise PoseGraphRunError(f"{' '.join(command)} failed ({result.returncode}): "
                                f"{result.stderr.strip()[-500:]}")
    return result.stdout, result.stderr


def parse_run_summary(stdout):
    """Figures of the runner's summary: bag seconds, total CPU s, loops, pose graph CPU s."""
    def number(pattern, default=None):
        match = re.search(pattern, stdout)
        return float(match.group(1)) if match else default

    def cpu_total(name):
        match = re.search(name + r" CPU ms: mean ([\d.]+),.*\((\d+)\)", stdout)
        return float(match.group(1)) * int(match.group(2)) * 1e-3 if match else 0.0

    loops = re.search(r"loops: (\d+) candidates, (\d+) verified, (\d+) accepted", stdout)
    return {
        "bag_s": number(r"bag: ([\d.]+) s"),
        "cpu_s": number(r"CPU: ([\d.]+) s"),
        "candidates": int(loops.group(1)) if loops else None,
        "verified": int(loops.group(2)) if loops else None,
        "accepted": int(loops.group(3)) if loops else None,
        "pose_graph_cpu_s": cpu_total("detection per keyframe") + cpu_total("optimization"),
    }


def loops_into_map(log_text, map_size):
    """(current, old) graph indices of the accepted loops whose old keyframe is in the map."""
    pairs = [(int(a), int(b)) for a, b in re.findall(r"\] loop (\d+) -> (\d+)", log_text)]
    return [(a, b) for a, b in pairs if b < map_size]


def associate(ground_truth, estimate, max_difference=0.01):
    return sync.associate_trajectories(ground_truth, estimate, max_diff=max_difference)


def se3_alignment(ground_truth, estimate):
    """(R, t) of the SE3 (Umeyama) alignment of the estimate onto the ground truth."""
    reference, associated = associate(ground_truth, estimate)
    rotation, translation, _ = copy.deepcopy(associated).align(reference, correct_scale=False)
    return rotation, translation


def ate_with_fixed_alignment(ground_truth, estimate, rotation, translation):
    """ATE RMSE (m) of the estimate moved by p' = R p + t, with no alignment of its own."""
    reference, associated = associate(ground_truth, estimate)
    moved = copy.deepcopy(associated)
    transform = np.eye(4)
    transform[:3, :3], transform[:3, 3] = rotation, translation
    moved.transform(transform)
    errors = np.linalg.norm(moved.positions_xyz - reference.positions_xyz, axis=1)
    return float(np.sqrt(np.mean(errors ** 2))), int(len(errors))


def ate(ground_truth, estimate):
    """SE3- and 4-DOF-aligned ATE RMSE (m) and the number of matched poses."""
    report = evaluate(ground_truth, estimate, EvaluationOptions()).report
    return report["ate_se3_rmse"], report["ate_4dof_rmse"], report["matched"]
