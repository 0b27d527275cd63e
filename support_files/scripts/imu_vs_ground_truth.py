#!/usr/bin/env python3
"""How far a real IMU stream and its ground truth agree: dead reckoning from the truth's state.

Starts at the ground truth's position, velocity, orientation and accelerometer bias at --start
(seconds after the first ground-truth sample), integrates the IMU's specific force rotated by the
truth's own orientation (gravity 9.81 along -z) over --duration seconds, and prints, every --step
seconds, the distance travelled according to the IMU and according to the truth. Both use the
truth's orientation and biases, so a difference is a disagreement between the two recordings,
not an estimator error: it bounds how well the truth can score a scale over that stretch.

    support_files/scripts/imu_vs_ground_truth.py \\
        --gt ../shared/data/euroc_gt/V1_01_easy.csv \\
        --imu ../shared/data/euroc_v101_micro/mav0/imu0/data.csv --start 5.0 --duration 1.0

--gt: EuRoC state_groundtruth_estimate CSV (t ns, p, q wxyz, v, b_w, b_a); --imu: EuRoC imu0 CSV.
"""
import argparse
import sys

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

GRAVITY = np.array([0.0, 0.0, -9.81])


def load_csv(path, columns):
    try:
        data = np.loadtxt(path, delimiter=",", comments="#")
    except (OSError, ValueError) as error:
        sys.exit(f"imu_vs_ground_truth: {path}: {error}")
    if data.ndim != 2 or data.shape[1] < columns:
        sys.exit(f"imu_vs_ground_truth: {path}: expected at least {columns} columns")
    return data


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--gt", required=True)
    parser.add_argument("--imu", required=True)
    parser.add_argument("--start", type=float, required=True,
                        help="s after the first ground-truth sample")
    parser.add_argument("--duration", type=float, default=1.0)
    parser.add_argument("--step", type=float, default=0.2)
    args = parser.parse_args()

    truth = load_csv(args.gt, 17)
    imu = load_csv(args.imu, 7)
    t_truth = truth[:, 0] * 1e-9
    t_imu = imu[:, 0] * 1e-9
    t0 = t_truth[0] + args.start
    t_end = t0 + args.duration
    if not (t_truth[0] <= t0 and t_end <= t_truth[-1] and t_imu[0] <= t0 and t_end <= t_imu[-1]):
        sys.exit("imu_vs_ground_truth: the interval is not covered by both files")

    def truth_at(t, first_column):
        return np.array([np.interp(t, t_truth, truth[:, c])
                         for c in range(first_column, first_column + 3)])

    orientation = Slerp(t_truth, Rotation.from_quat(truth[:, [5, 6, 7, 4]]))
    accel_bias = truth_at(t0, 14)
    p_imu, v = truth_at(t0, 1), truth_at(t0, 8)
    p_start = p_imu.copy()
    next_report = t0 + args.step
    print("t (s)   IMU travel (m)   truth travel (m)   IMU / truth")

    def world_acceleration(k):
        return orientation([t_imu[k]])[0].apply(imu[k, 4:7] - accel_bias) + GRAVITY

    k = int(np.searchsorted(t_imu, t0, side="right")) - 1  # the last sample at or before t0
    t = t0
    while t < t_end - 1e-9 and k + 1 < len(t_imu):
        t_next = min(t_imu[k + 1], t_end)
        dt = t_next - t
        # Mean of the interval's two samples (trapezoid), each rotated by the truth at its stamp.
        acceleration = 0.5 * (world_acceleration(k) + world_acceleration(k + 1))
        p_imu = p_imu + v * dt + 0.5 * acceleration * dt * dt
        v = v + acceleration * dt
        t = t_next
        if t >= t_imu[k + 1]:
            k += 1
        if t >= next_report - 1e-9:
            imu_travel = np.linalg.norm(p_imu - p_start)
            truth_travel = np.linalg.norm(truth_at(t, 1) - truth_at(t0, 1))
            ratio = imu_travel / truth_travel if truth_travel > 0 else float("nan")
            print(f"{t - t_truth[0]:6.2f}   {imu_travel:14.4f}   {truth_travel:16.4f}   "
                  f"{ratio:11.3f}")
            next_report += args.step


if __name__ == "__main__":
    main()
