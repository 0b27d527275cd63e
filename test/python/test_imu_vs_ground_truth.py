"""imu_vs_ground_truth.py against a known answer: a ground truth that rests, then accelerates
along a rotating body, and the IMU stream that motion produces (specific force with a constant
accelerometer bias); the IMU agrees with the truth (ratio 1), and an IMU whose motion part is
10 % stronger gives a ratio of 1.1."""
import os
import subprocess
import sys

import numpy as np
from scipy.spatial.transform import Rotation

from conftest import REPO_DIR, figure

SCRIPT = os.path.join(REPO_DIR, "support_files", "scripts", "imu_vs_ground_truth.py")
T0_NS = 1_000_000_000_000
BIAS = np.array([0.05, -0.08, 0.03])
GRAVITY = np.array([0.0, 0.0, -9.81])


def motion(t):
    """Rest for 1 s, then a smooth push along x and z; the body yaws and rolls slowly."""
    s = np.clip(t - 1.0, 0.0, None)
    acceleration = np.array([0.8 * np.sin(2.0 * s) ** 2, 0.0, 0.3 * np.sin(3.0 * s) ** 2]) * (t > 1)
    rotation = Rotation.from_rotvec([0.05 * s, 0.0, 0.2 * s])
    return acceleration, rotation


def write_inputs(folder, motion_gain):
    dt = 0.001
    times = np.arange(0.0, 3.0 + dt / 2, dt)
    p, v = np.zeros(3), np.zeros(3)
    truth_rows, imu_rows = [], []
    for k, t in enumerate(times):
        acceleration, rotation = motion(t)
        if k % 5 == 0:  # truth at 200 Hz, IMU at 200 Hz on the same stamps
            q = rotation.as_quat()  # x y z w
            truth_rows.append([T0_NS + int(round(t * 1e9)), *p, q[3], *q[:3], *v,
                               0.0, 0.0, 0.0, *BIAS])
            specific_force = rotation.inv().apply(motion_gain * acceleration - GRAVITY) + BIAS
            imu_rows.append([T0_NS + int(round(t * 1e9)), 0.0, 0.0, 0.0, *specific_force])
        p = p + v * dt + 0.5 * acceleration * dt * dt
        v = v + acceleration * dt
    gt, imu = folder / "gt.csv", folder / "imu.csv"
    np.savetxt(gt, truth_rows, delimiter=",", fmt="%.10g", header="t,p,q,v,bw,ba")
    np.savetxt(imu, imu_rows, delimiter=",", fmt="%.10g", header="t,w,a")
    return gt, imu


def ratios(gt, imu):
    result = subprocess.run([sys.executable, SCRIPT, "--gt", str(gt), "--imu", str(imu),
                             "--start", "0.5", "--duration", "2.0", "--step", "0.5"],
                            capture_output=True, text=True, check=True)
    rows = [line.split() for line in result.stdout.splitlines()[1:]]
    return [float(row[3]) for row in rows if float(row[2]) > 0.01]


def test_consistent_imu_agrees_and_a_stronger_one_does_not(tmp_path):
    consistent = ratios(*write_inputs(tmp_path, 1.0))
    figure("IMU / truth travel, consistent streams (worst)", max(abs(r - 1) for r in consistent),
           0.01)
    assert consistent and all(abs(r - 1.0) < 0.01 for r in consistent)
    stronger = ratios(*write_inputs(tmp_path, 1.1))
    figure("IMU / truth travel, IMU motion 10 % stronger (worst deviation from 1.1)",
           max(abs(r - 1.1) for r in stronger), 0.01)
    assert stronger and all(abs(r - 1.1) < 0.01 for r in stronger)


def test_interval_outside_the_files_is_an_error(tmp_path):
    gt, imu = write_inputs(tmp_path, 1.0)
    result = subprocess.run([sys.executable, SCRIPT, "--gt", str(gt), "--imu", str(imu),
                             "--start", "2.5", "--duration", "2.0"], capture_output=True, text=True)
    assert result.returncode != 0
    assert "not covered" in result.stderr
