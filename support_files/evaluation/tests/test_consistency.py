"""NEES of the body velocity and tilt (evaluation/consistency.py): errors drawn from the stated
covariance give a mean NEES per dof near 1, a covariance 4x too small gives about 4, and the
result does not depend on the estimator's world yaw or origin."""
import numpy as np
from scipy.spatial.transform import Rotation

from evaluation.consistency import consistency, errors_and_covariances

FRAMES = 400


def synthetic_run(seed, stated_scale=1.0, world_yaw=0.0, first_ns=10**9):
    rng = np.random.default_rng(seed)
    truth, result, covariances = [], [], {}
    yaw = Rotation.from_euler("z", world_yaw)
    for k in range(FRAMES):
        t_ns = first_ns + k * 10**8
        R_true = Rotation.from_euler("xyz", [0.3 * np.sin(0.1 * k), 0.2, 0.05 * k])
        v_true = np.array([np.cos(0.1 * k), np.sin(0.1 * k), 0.2])
        A = rng.normal(size=(15, 15)) * 0.01
        covariance = A.dot(A.T) + 1e-6 * np.eye(15)
        # The estimate: truth moved by an error drawn from the covariance (first order).
        d = np.linalg.cholesky(covariance).dot(rng.normal(size=15))
        R = R_true * Rotation.from_rotvec(-d[3:6])   # R_true = R Exp(dtheta)
        v = v_true - d[6:9]
        truth.append([t_ns, 0, 0, 0, *np.roll(R_true.as_quat(), 1), *v_true])
        result.append([t_ns, 0, 0, 0, *np.roll((yaw * R).as_quat(), 1), *yaw.apply(v)])
        # A turned world turns the world-frame blocks (dp, dv) of the covariance too.
        turn = np.eye(15)
        turn[0:3, 0:3] = turn[6:9, 6:9] = yaw.as_matrix()
        covariances[t_ns] = turn.dot(covariance).dot(turn.T) / stated_scale
    # The truth 5 ms ahead and behind each frame, so that interpolation is exercised.
    dense = []
    for row in truth:
        for dt in (-5_000_000, 0, 5_000_000):
            dense.append([row[0] + dt] + row[1:])
    return np.array(result, float), covariances, np.array(dense, float)


def test_consistent_covariance_gives_nees_one_per_dof():
    for seed in (1, 2, 3):
        report = consistency(*synthetic_run(seed))
        print("  figure: seed %d: velocity NEES/dof %.2f, tilt %.2f (expected 1, threshold "
              "0.8..1.25)" % (seed, report["velocity_body"]["mean_nees_per_dof"],
                              report["tilt"]["mean_nees_per_dof"]))
        for name in ("velocity_body", "tilt"):
            assert report[name]["frames"] == FRAMES
            assert 0.8 < report[name]["mean_nees_per_dof"] < 1.25


def test_overconfident_covariance_is_seen():
    report = consistency(*synthetic_run(4, stated_scale=4.0))
    print("  figure: covariance stated 4x too small: velocity NEES/dof %.2f, tilt %.2f (threshold "
          "3..5)" % (report["velocity_body"]["mean_nees_per_dof"],
                     report["tilt"]["mean_nees_per_dof"]))
    assert 3.0 < report["velocity_body"]["mean_nees_per_dof"] < 5.0
    assert 3.0 < report["tilt"]["mean_nees_per_dof"] < 5.0


def test_independent_of_the_world_yaw():
    plain = consistency(*synthetic_run(5))
    turned = consistency(*synthetic_run(5, world_yaw=1.2))
    for name in ("velocity_body", "tilt"):
        assert abs(plain[name]["mean_nees_per_dof"] - turned[name]["mean_nees_per_dof"]) < 1e-6


def test_tilt_error_is_the_up_direction_change():
    R_true = np.eye(3)
    R = Rotation.from_rotvec([0.01, 0.0, 0.0]).as_matrix()  # rolled by 0.01 rad
    _, _, tilt_error, _ = errors_and_covariances(R, np.zeros(3), np.eye(15), R_true, np.zeros(3))
    assert abs(np.linalg.norm(tilt_error) - 0.01) < 1e-4


def test_matches_stamps_that_went_through_float64():
    # EuRoC stamps (1.4e18 ns, odd ns) are not exact in float64: the result's rows still find
    # their covariance.
    result, covariances, truth = synthetic_run(6, first_ns=1413393213680760001)
    assert any(int(round(float(t))) != t for t in covariances)
    report = consistency(result, covariances, truth)
    print("  figure: float64-rounded EuRoC stamps: frames matched %d of %d (threshold %d)"
          % (report["tilt"]["frames"], FRAMES, FRAMES))
    assert report["tilt"]["frames"] == FRAMES
