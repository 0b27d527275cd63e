#!/usr/bin/env python3
"""How wrong a bridged IMU gap is: cuts gaps of several lengths into a real IMU stream (EuRoC
ASL imu0/data.csv), integrates the lost samples and, instead, the linear interpolation of the
gap's two end samples (what the estimator's MeasurementBuffer bridges with), and prints the RMS
and 95th percentile of the difference in rotation, velocity and position, with the per-axis
standard deviations of the estimator's model (bridgedGapError in imu_preintegration.cc: twice
the measured RMS per axis, rounded up into simple formulas).

    measure_imu_bridging_error.py ../shared/data/euroc_v101_micro/mav0/imu0/data.csv
"""
import argparse
import sys

import numpy as np
from scipy.spatial.transform import Rotation


def integrate(stamps, gyr, acc):
    """Mid-point integration of rotation, velocity and position in the start frame (no gravity
    term: it is the same for both integrations and cancels in their difference)."""
    R, v, p = np.eye(3), np.zeros(3), np.zeros(3)
    for k in range(1, len(stamps)):
        dt = stamps[k] - stamps[k - 1]
        R1 = R @ Rotation.from_rotvec(0.5 * (gyr[k] + gyr[k - 1]) * dt).as_matrix()
        f = 0.5 * (R @ acc[k - 1] + R1 @ acc[k])
        p, v, R = p + v * dt + 0.5 * f * dt * dt, v + f * dt, R1
    return R, v, p


def model(gap):
    """Per-axis standard deviations of the estimator's bridged-gap model."""
    return 0.2 * gap, 1.15 * (gap + gap * gap), 0.5 * gap * gap * (1.0 + gap)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("imu_csv")
    parser.add_argument("--gaps", type=float, nargs="+", default=[0.1, 0.2, 0.5, 1.0, 2.0, 3.0, 5.0])
    parser.add_argument("--samples", type=int, default=40, help="gaps per length")
    args = parser.parse_args(argv)
    data = np.loadtxt(args.imu_csv, delimiter=",", comments="#")
    stamps, gyr, acc = data[:, 0] * 1e-9, data[:, 1:4], data[:, 4:7]
    period = np.median(np.diff(stamps))
    rng = np.random.default_rng(0)
    print("gap s | rotation rad: rms p95 model | velocity m/s: rms p95 model | "
          "position m: rms p95 model   (rms/p95 of the error norm; model: per-axis sigma)")
    for gap in args.gaps:
        n = int(round(gap / period))
        errors = []
        for start in rng.integers(0, len(stamps) - n - 1, args.samples):
            s = slice(start, start + n + 1)
            R_true, v_true, p_true = integrate(stamps[s], gyr[s], acc[s])
            ends = [start, start + n]
            R_b, v_b, p_b = integrate(stamps[ends], gyr[ends], acc[ends])
            errors.append([np.linalg.norm(Rotation.from_matrix(R_true.T @ R_b).as_rotvec()),
                           np.linalg.norm(v_true - v_b), np.linalg.norm(p_true - p_b)])
        errors = np.array(errors)
        rms = np.sqrt(np.mean(errors ** 2, axis=0))
        p95 = np.percentile(errors, 95, axis=0)
        m = model(gap)
        print("%5.1f | %.4f %.4f %.4f | %.3f %.3f %.3f | %.3f %.3f %.3f" % (
            gap, rms[0], p95[0], m[0], rms[1], p95[1], m[1], rms[2], p95[2], m[2]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
