"""score_initialization.py against a known answer: a ground truth that rests 2 s and then moves,
and an initialization log whose accepted window is the truth scaled by 1.05 and tilted by 1 deg;
its alignments: a refused one 0.8x the truth, the accepted one 1.05x, in rotated, shifted frames."""
import json
import os
import subprocess
import sys

import numpy as np
from scipy.spatial.transform import Rotation

from conftest import REPO_DIR, figure

SCORER = os.path.join(REPO_DIR, "support_files", "scripts", "score_initialization.py")
T0 = 1000.0  # bag start (s)


def pose(t):
    """Rest until T0 + 2, then a sinusoidal motion with some rotation."""
    moving = max(0.0, t - T0 - 2.0)
    p = np.array([0.3 * np.sin(1.5 * moving), 0.2 * (1 - np.cos(1.1 * moving)), 0.1 * moving])
    R = Rotation.from_rotvec([0.1 * np.sin(moving), 0.05 * moving, 0.2 * np.sin(0.7 * moving)])
    return p, R


def write_alignment(f, bag_t, scale, relative_std):
    """An alignment whose window positions are the truth's times `scale`, rotated and shifted."""
    f.write("alignment,%.3f,%.6f,%.6f,0.2,0\n" % (bag_t, 0.3, relative_std))
    frame = Rotation.from_rotvec([0.3, -1.2, 0.5])
    for k in range(11):
        t = T0 + bag_t - 1.0 + 0.1 * k
        p = frame.apply(scale * pose(t)[0]) + np.array([1.0, -2.0, 0.5])
        f.write("candidate,%.3f,%.9f,%.6f,%.6f,%.6f\n" % (bag_t, t, *p))


def write_inputs(tmp_path):
    with open(tmp_path / "gt.tum", "w") as f:
        for t in np.arange(T0, T0 + 8.0, 0.005):
            p, R = pose(t)
            f.write("%.6f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n" % (t, *p, *R.as_quat()))
    tilt = Rotation.from_rotvec(np.radians([1.0, 0.0, 0.0]))  # world frame tilted by 1 deg
    accepted_at = 3.5
    with open(tmp_path / "init.csv", "w") as f:
        f.write("# attempt,<bag s>,refused|accepted,<message>\n")
        f.write("attempt,2.100,refused,vision-only SfM: no reference frame with >= 30 "
                "correspondences: frame 0: parallax 3.5 px\n")
        f.write("attempt,2.200,refused,visual-inertial alignment: scale poorly observable "
                "(too little acceleration): relative std 0.2 > 0.05\n")
        f.write("attempt,2.300,refused,visual-inertial alignment: scale poorly observable "
                "(too little acceleration): relative std 0.1 > 0.05\n")
        write_alignment(f, 2.3, 0.8, 0.1)
        f.write("attempt,%.3f,accepted,initialized: scale 0.3\n" % accepted_at)
        write_alignment(f, accepted_at, 1.05, 0.04)
        for k in range(11):
            t = T0 + accepted_at - 1.0 + 0.1 * k
            p, R = pose(t)
            q = (tilt * R).as_quat()
            f.write("window,%.3f,%.9f,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f,0,0,0\n"
                    % (accepted_at, t, *(tilt.apply(1.05 * p)), q[3], q[0], q[1], q[2]))


def test_scores_a_known_initialization(tmp_path):
    write_inputs(tmp_path)
    out = tmp_path / "score.json"
    result = subprocess.run([sys.executable, SCORER, "--gt", str(tmp_path / "gt.tum"), "--log",
                             str(tmp_path / "init.csv"), "--name", "synthetic", "--json",
                             str(out)], capture_output=True, text=True)
    print(result.stdout, result.stderr)
    assert result.returncode == 0
    [score] = json.loads(out.read_text())
    at = score["at_acceptance"]
    figure("first pose (s)", score["first_pose_s"], "3.5")
    figure("motion onset (s)", round(score["motion_onset_s"], 3), "2.0-2.3")
    figure("refused before", score["refused_before"], "3")
    figure("scale error (%)", round(at["scale_error_pct"], 3), "4.76 (1 / 1.05) +- 0.01")
    figure("gravity error max (deg)", round(at["gravity_error_deg_max"], 4), "1 +- 0.001")
    assert score["first_pose_s"] == 3.5
    assert 2.0 < score["motion_onset_s"] < 2.3
    assert score["refused_before"] == 3
    assert len(score["refusal_reasons"]) == 2  # numbers stripped: the two scale refusals group
    assert abs(at["scale_error_pct"] - 100 * (1 - 1 / 1.05)) < 0.01
    assert abs(at["gravity_error_deg_max"] - 1.0) < 1e-3
    # Alignments: error relative to the estimate, (estimate - truth) / estimate.
    refused, accepted = score["alignments"]
    figure("refused alignment's scale error (%)", round(100 * refused["scale_error"], 3),
           "-25 (0.8x the truth)")
    figure("accepted alignment's scale error (%)", round(100 * accepted["scale_error"], 3),
           "+4.76 (1.05x)")
    assert abs(refused["scale_error"] + 0.25) < 1e-4 and refused["relative_std"] == 0.1
    assert abs(accepted["scale_error"] - 0.05 / 1.05) < 1e-4
    assert "2 alignments (1 refused)" in result.stdout
    assert "median 1.85" in result.stdout  # error / std: 2.5 and 1.19
