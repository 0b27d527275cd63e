"""Loops of a pose graph map against ground truth, and ATE under a fixed (map-frame) alignment."""
import math

import numpy as np
import pytest
from conftest import synthetic_ground_truth, transformed_copy
from scipy.spatial.transform import Rotation

from evaluation.pose_graph_runs import (PoseGraphRunError, ate_with_fixed_alignment,
                                        check_loops, loops_into_map, parse_run_summary,
                                        read_map_keyframes, se3_alignment)


def _map_line(index, stamp_ns, position, loop=None):
    """One keyframe line of pose_graph.txt (28 fields); loop = (old index, relative t, yaw)."""
    fields = [index, stamp_ns, 1, *position, 1, 0, 0, 0, *position, 1, 0, 0, 0]
    if loop is None:
        fields += [0, -1, 0, 0, 0, 1, 0, 0, 0, 0.0, 0]
    else:
        old_index, relative_t, relative_yaw = loop
        fields += [1, old_index, *relative_t, 1, 0, 0, 0, relative_yaw, 40]
    return " ".join(str(v) for v in fields)


def _truth_relative(ground_truth, i, j):
    """Relative position of pose j in pose i's frame and yaw(j) - yaw(i), from the truth."""
    q = ground_truth.orientations_quat_wxyz
    r_i = Rotation.from_quat(q[i][[1, 2, 3, 0]])
    r_j = Rotation.from_quat(q[j][[1, 2, 3, 0]])
    p = ground_truth.positions_xyz
    yaw = r_j.as_euler("ZYX")[0] - r_i.as_euler("ZYX")[0]
    return r_i.inv().apply(p[j] - p[i]), (yaw + math.pi) % (2 * math.pi) - math.pi


def test_right_and_wrong_loops_are_told_apart(tmp_path, figure):
    ground_truth = synthetic_ground_truth()
    stamps_ns = np.round(ground_truth.timestamps * 1e9).astype(np.int64)
    relative_t, relative_yaw = _truth_relative(ground_truth, 100, 900)
    lines = [_map_line(0, stamps_ns[100], ground_truth.positions_xyz[100]),
             _map_line(1, stamps_ns[900], ground_truth.positions_xyz[900],
                       (0, relative_t + np.array([0.02, 0.0, 0.0]), relative_yaw)),
             _map_line(2, stamps_ns[950], ground_truth.positions_xyz[950],
                       (0, relative_t + np.array([0.5, 0.0, 0.0]), relative_yaw)),
             _map_line(3, stamps_ns[1000], ground_truth.positions_xyz[1000],
                       (0, relative_t, relative_yaw + math.radians(10.0)))]
    (tmp_path / "pose_graph.txt").write_text(
        "vins_pose_graph_format 2\nvocabulary x\n# comment\nkeyframes 4\n" + "\n".join(lines) +
        "\nchecksum 0\n")
    keyframes = read_map_keyframes(str(tmp_path))
    checks = check_loops(keyframes, [ground_truth])
    by_index = {c.current_index: c for c in checks}
    figure("right loop translation error", by_index[1].translation_error, "0.02 m")
    assert len(keyframes) == 4 and len(checks) == 3
    assert by_index[1].translation_error == pytest.approx(0.02, abs=1e-6)
    assert not by_index[1].wrong
    assert by_index[2].wrong  # 0.5 m off (and the truth moved on: 50 frames later)
    assert by_index[3].wrong and abs(by_index[3].yaw_error_deg) > 3.0

    (tmp_path / "pose_graph.txt").write_text("keyframes 2\n" + lines[0] + "\n")
    with pytest.raises(PoseGraphRunError, match="pose_graph.txt"):
        read_map_keyframes(str(tmp_path))


def test_map_frame_ate_uses_the_other_sessions_alignment(figure):
    ground_truth = synthetic_ground_truth()
    rotation = Rotation.from_euler("z", 40.0, degrees=True)
    session1 = transformed_copy(ground_truth, rotation, (1.0, -2.0, 0.5), position_noise=0.005)
    R, t = se3_alignment(ground_truth, session1)
    # Session 2 in the same (estimator) frame, with its own small error: the fixed alignment
    # recovers it; a session left in another frame does not.
    session2 = transformed_copy(ground_truth, rotation, (1.0, -2.0, 0.5), position_noise=0.01,
                                seed=3)
    in_map, _ = ate_with_fixed_alignment(ground_truth, session2, R, t)
    elsewhere = transformed_copy(ground_truth, rotation, (1.5, -2.0, 0.5))
    off, _ = ate_with_fixed_alignment(ground_truth, elsewhere, R, t)
    figure("map-frame ATE of a session in the map frame", in_map, "0.02 m")
    assert in_map < 0.02
    assert off == pytest.approx(0.5, abs=0.02)


def test_summary_and_loops_into_the_map_are_parsed():
    stdout = ("  bag: 83.11 s; wall: 60.45 s; real-time factor: 1.37x; CPU: 24.29 s\n"
              "  loops: 618 candidates, 208 verified, 208 accepted; 208 optimizations\n"
              "  detection per keyframe CPU ms: mean 16.00, median 15.99, p95 17.75, max 37.6 (600)\n"
              "  optimization CPU ms: mean 10.00, median 12.63, p95 22.38, max 27.05 (200)\n")
    summary = parse_run_summary(stdout)
    assert summary["bag_s"] == pytest.approx(83.11) and summary["accepted"] == 208
    assert summary["pose_graph_cpu_s"] == pytest.approx(16.0 * 0.6 + 10.0 * 0.2)
    log = "[pose_graph_offline] loop 597 -> 454 (31 inliers)\n[x] loop 700 -> 650 (30 inliers)\n"
    assert loops_into_map(log, 597) == [(597, 454)]
