"""Simulator: trajectory files, smoothing spline and IMU synthesis."""
import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from conftest import figure, shared_data
from vins_sim import builtin_trajectory
from vins_sim.imu_synthesis import (ImuMeasurements, ideal_imu, read_imu_csv,
                                   real_noise_on_trajectory, synthesize_imu)
from vins_sim.sensor_config import ImuNoise
from vins_sim.simulation import SimulationError, SimulationOptions
from vins_sim.smooth_trajectory import SmoothTrajectory
from vins_sim.trajectory_io import (TimedPoses, TrajectoryFormatError, read_trajectory,
                                    seconds_text_to_ns, write_tum)

GRAVITY = 9.81


@pytest.fixture(scope="module")
def builtin_smooth():
    return SmoothTrajectory(builtin_trajectory.builtin_poses(14.0), knot_spacing=0.1)


def test_tum_seconds_parse_to_exact_nanoseconds():
    assert seconds_text_to_ns("1403715273.26214") == 1403715273262140000
    assert seconds_text_to_ns("1403715273.262142976") == 1403715273262142976
    assert seconds_text_to_ns("12") == 12_000_000_000
    with pytest.raises(ValueError):
        seconds_text_to_ns("12.3a")


def test_tum_round_trip_and_bad_files(tmp_path):
    poses = builtin_trajectory.builtin_poses(1.0)
    path = tmp_path / "poses.tum"
    write_tum(str(path), poses.stamps_ns, poses.positions, poses.rotations)
    again = read_trajectory(str(path))
    position_error = np.abs(again.positions - poses.positions).max()
    angle_error = (again.rotations.inv() * poses.rotations).magnitude().max()
    figure("TUM round-trip position error", f"{position_error:.1e} m", "1e-8 m")
    assert np.array_equal(again.stamps_ns, poses.stamps_ns)
    assert position_error < 1e-8 and angle_error < 1e-8
    bad = tmp_path / "bad.tum"
    rows = [f"{0.1 * i:.1f} 1 2 3 0 0 0 1" for i in range(6)]
    rows[1] = "0.1 1 2 3 0 0 0"  # 7 columns on line 3
    bad.write_text("# t x y z qx qy qz qw\n" + "\n".join(rows) + "\n")
    with pytest.raises(TrajectoryFormatError, match="bad.tum:3"):
        read_trajectory(str(bad))


def test_euroc_csv_and_tum_ground_truth_agree():
    csv_poses = read_trajectory(shared_data("euroc_gt/V1_01_easy.csv"))
    tum_poses = read_trajectory(shared_data("euroc_gt/V1_01_easy.txt"))
    assert len(csv_poses) == len(tum_poses) and csv_poses.has_biases()
    stamp_error = np.abs(csv_poses.stamps_ns - tum_poses.stamps_ns).max()
    position_error = np.abs(csv_poses.positions - tum_poses.positions).max()
    angle_error = (csv_poses.rotations.inv() * tum_poses.rotations).magnitude().max()
    figure("EuRoC csv vs TUM stamp difference", f"{stamp_error} ns", "10000 ns")
    figure("EuRoC csv vs TUM attitude difference", f"{np.degrees(angle_error):.1e} deg", "1e-3 deg")
    assert stamp_error <= 10_000 and position_error < 1e-5 and np.degrees(angle_error) < 1e-3


def test_spline_derivatives_match_finite_differences(builtin_smooth):
    times = np.linspace(2.0, 12.0, 101)
    step = 1e-4
    before, at, after = (builtin_smooth.evaluate(times + d) for d in (-step, 0.0, step))
    velocity = (after.positions - before.positions) / (2 * step)
    acceleration = (after.velocities - before.velocities) / (2 * step)
    # Body rate: R(t+h) = R(t-h) Exp(2 h omega_b(t)) + O(h^3)
    body_rate = (before.rotations.inv() * after.rotations).as_rotvec() / (2 * step)
    velocity_error = np.abs(velocity - at.velocities).max()
    acceleration_error = np.abs(acceleration - at.accelerations).max()
    rate_error = np.abs(body_rate - at.angular_velocities).max()
    figure("spline velocity vs finite difference", f"{velocity_error:.1e} m/s", "1e-6 m/s")
    figure("spline acceleration vs finite difference", f"{acceleration_error:.1e} m/s^2",
           "1e-5 m/s^2")
    figure("spline body rate vs finite difference", f"{rate_error:.1e} rad/s", "1e-6 rad/s")
    assert velocity_error < 1e-6 and acceleration_error < 1e-5 and rate_error < 1e-6


def test_smoothing_keeps_a_smooth_trajectory(builtin_smooth):
    """The least-squares spline and rotation knots reproduce an already smooth input."""
    poses = builtin_trajectory.builtin_poses(14.0)
    inside = (poses.seconds > 1.0) & (poses.seconds < 14.0)
    sample = builtin_smooth.evaluate(poses.seconds[inside])
    position_error = np.linalg.norm(sample.positions - poses.positions[inside], axis=1).max()
    angle_error = np.degrees((sample.rotations.inv() * poses.rotations[inside]).magnitude().max())
    figure("smoothed vs input position", f"{position_error * 1e3:.3f} mm", "1 mm")
    figure("smoothed vs input attitude", f"{angle_error:.4f} deg", "0.05 deg")
    assert position_error < 1e-3 and angle_error < 0.05


def _integrate_imu(stamps_ns, gyro, accel, rotation0, velocity0, position0, substeps=2):
    """RK4 on (q, v, p) with the IMU samples interpolated by cubic splines (a fine integrator:
    its own error is far below the mm level over 10 s)."""
    t = (stamps_ns - stamps_ns[0]) * 1e-9
    gyro_fn, accel_fn = CubicSpline(t, gyro), CubicSpline(t, accel)
    gravity = np.array([0.0, 0.0, -GRAVITY])

    def derivative(time, q, v):
        rotation = Rotation.from_quat(q)
        w = gyro_fn(time)
        # q_dot = 0.5 q (x) (w, 0) in (x, y, z, w) order
        x, y, z, s = q
        q_dot = 0.5 * np.array([s * w[0] + y * w[2] - z * w[1],
                                s * w[1] + z * w[0] - x * w[2],
                                s * w[2] + x * w[1] - y * w[0],
                                -x * w[0] - y * w[1] - z * w[2]])
        return q_dot, rotation.apply(accel_fn(time)) + gravity

    q, v, p = rotation0.as_quat(), velocity0.copy(), position0.copy()
    positions, rotations = [p.copy()], [q.copy()]
    for k in range(len(t) - 1):
        h = (t[k + 1] - t[k]) / substeps
        for j in range(substeps):
            time = t[k] + j * h
            k1q, k1v = derivative(time, q, v)
            k2q, k2v = derivative(time + h / 2, q + h / 2 * k1q, v + h / 2 * k1v)
            k3q, k3v = derivative(time + h / 2, q + h / 2 * k2q, v + h / 2 * k2v)
            k4q, k4v = derivative(time + h, q + h * k3q, v + h * k3v)
            p = p + h * (v + h / 6 * (k1v + k2v + k3v))  # RK4 for p' = v, v' = f
            v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
            q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
            q /= np.linalg.norm(q)
        positions.append(p.copy())
        rotations.append(q.copy())
    return np.array(positions), Rotation.from_quat(np.array(rotations))


def test_noise_free_imu_integrates_to_the_truth(builtin_smooth):
    begin = builtin_smooth.origin_ns + 1_500_000_000
    stamps = begin + np.arange(2001, dtype=np.int64) * 5_000_000  # 10 s at 200 Hz
    imu = synthesize_imu(builtin_smooth, stamps, ImuNoise().scaled(0.0),
                         np.random.default_rng(0), GRAVITY)
    truth = builtin_smooth.evaluate_ns(stamps)
    positions, rotations = _integrate_imu(stamps, imu.gyro, imu.accel, truth.rotations[0],
                                          truth.velocities[0], truth.positions[0])
    position_error = np.linalg.norm(positions - truth.positions, axis=1).max()
    angle_error = np.degrees((rotations.inv() * truth.rotations).magnitude().max())
    path_length = np.linalg.norm(np.diff(truth.positions, axis=0), axis=1).sum()
    figure("noise-free IMU dead reckoning over 10 s, max position error",
           f"{position_error * 1e3:.1e} mm over a {path_length:.1f} m path", "3 mm")
    figure("noise-free IMU dead reckoning over 10 s, max attitude error",
           f"{angle_error:.2e} deg", "1e-3 deg")
    assert position_error < 3e-3 and angle_error < 1e-3


def _standstill_then_motion(tmp_path):
    """TUM file: 3 s standing still (tilted), then a smooth 1 m move."""
    t = np.arange(0.0, 6.0, 0.005)
    blend = np.clip((t - 3.0) / 2.0, 0.0, 1.0)
    smooth = blend ** 3 * (10 - 15 * blend + 6 * blend ** 2)  # C2 smoothstep
    positions = np.array([0.5, -0.2, 1.1]) + smooth[:, None] * np.array([0.8, 0.6, 0.0])
    rotations = Rotation.from_euler("zyx", [0.7, 0.2, -1.4]) * Rotation.from_euler(
        "z", 0.6 * smooth)
    stamps = 1_500_000_000_000_000_000 + np.round(t * 1e9).astype(np.int64)
    path = tmp_path / "standstill.tum"
    write_tum(str(path), stamps, positions, rotations)
    return read_trajectory(str(path))


def test_standstill_reads_gravity(tmp_path):
    trajectory = SmoothTrajectory(_standstill_then_motion(tmp_path), knot_spacing=0.1)
    stamps = trajectory.origin_ns + np.arange(int(0.5e9), int(2.5e9), 5_000_000, dtype=np.int64)
    gyro, accel = ideal_imu(trajectory.evaluate_ns(stamps), GRAVITY)
    clean_error = np.abs(np.linalg.norm(accel, axis=1) - GRAVITY).max()
    noisy = synthesize_imu(trajectory, stamps, ImuNoise(), np.random.default_rng(1), GRAVITY)
    noisy_norm = np.linalg.norm(noisy.accel, axis=1).mean()
    # Zero initial bias: the mean reads g within the white-noise and random-walk spread.
    tolerance = 4 * ImuNoise().accelerometer_noise_density / np.sqrt(0.005) / np.sqrt(len(stamps)) \
        + 4 * ImuNoise().accelerometer_random_walk * np.sqrt(2.0)
    figure("standstill |accel| - g, noise-free", f"{clean_error:.1e} m/s^2", "1e-6 m/s^2")
    figure("standstill mean |accel|, ADIS16448 noise", f"{noisy_norm:.4f} m/s^2",
           f"9.81 +- {tolerance:.4f}")
    figure("standstill |gyro|, noise-free", f"{np.abs(gyro).max():.1e} rad/s", "1e-5 rad/s")
    assert clean_error < 1e-6 and abs(noisy_norm - GRAVITY) < tolerance
    assert np.abs(gyro).max() < 1e-5


def test_imu_noise_matches_the_densities(tmp_path):
    trajectory = SmoothTrajectory(_standstill_then_motion(tmp_path), knot_spacing=0.1)
    stamps = trajectory.origin_ns + np.arange(int(0.5e9), int(5.5e9), 5_000_000, dtype=np.int64)
    noise = ImuNoise()
    ideal_gyro, ideal_accel = ideal_imu(trajectory.evaluate_ns(stamps), GRAVITY)
    imu = synthesize_imu(trajectory, stamps, noise.scaled(3.0), np.random.default_rng(2),
                         GRAVITY, (0.01, -0.02, 0.03), (0.1, 0.0, -0.1))
    dt = 0.005
    checks = [
        ("gyro white noise sigma", (imu.gyro - ideal_gyro - imu.gyro_bias).std(),
         3.0 * noise.gyroscope_noise_density / np.sqrt(dt)),
        ("accel white noise sigma", (imu.accel - ideal_accel - imu.accel_bias).std(),
         3.0 * noise.accelerometer_noise_density / np.sqrt(dt)),
        ("gyro bias step sigma", np.diff(imu.gyro_bias, axis=0).std(),
         3.0 * noise.gyroscope_random_walk * np.sqrt(dt)),
        ("accel bias step sigma", np.diff(imu.accel_bias, axis=0).std(),
         3.0 * noise.accelerometer_random_walk * np.sqrt(dt)),
    ]
    for name, measured, expected in checks:
        figure(f"{name} / expected", f"{measured / expected:.4f}", "1 +- 0.05")
        assert abs(measured / expected - 1.0) < 0.05
    assert np.allclose(imu.gyro_bias[0], (0.01, -0.02, 0.03))
    assert np.allclose(imu.accel_bias[0], (0.1, 0.0, -0.1))


def test_real_imu_agrees_with_corrected_ground_truth_through_the_spline():
    """Conventions check on real data: the real V1_01_easy IMU against the corrected ground
    truth (20 Hz) through the interpolating spline, in 1 s means (vibration averages out)."""
    poses = read_trajectory(shared_data("euroc_gt/V1_01_easy.csv"))
    imu = read_imu_csv(shared_data("euroc_v101_micro/mav0/imu0/data.csv"))
    trajectory = SmoothTrajectory(poses, interpolate=True)
    inside = (imu.stamps_ns > poses.stamps_ns[0]) & (imu.stamps_ns < poses.stamps_ns[0] + 60e9)
    imu = imu.select(inside)
    gyro, accel = ideal_imu(trajectory.evaluate_ns(imu.stamps_ns), GRAVITY)
    t = trajectory.relative_seconds(imu.stamps_ns)
    gyro_bias = np.stack([np.interp(t, poses.seconds, poses.gyro_biases[:, a])
                          for a in range(3)], axis=1)
    accel_bias = np.stack([np.interp(t, poses.seconds, poses.accel_biases[:, a])
                           for a in range(3)], axis=1)
    windows = (t // 1.0).astype(int)
    accel_errors, gyro_errors = [], []
    for w in np.unique(windows):
        m = windows == w
        accel_errors.append(np.linalg.norm((imu.accel[m] - accel[m] - accel_bias[m]).mean(0)))
        gyro_errors.append(np.linalg.norm((imu.gyro[m] - gyro[m] - gyro_bias[m]).mean(0)))
    accel_error, gyro_error = np.median(accel_errors), np.median(gyro_errors)
    figure("real V1_01 accel vs ground truth + spline, median 1 s mean error",
           f"{accel_error:.3f} m/s^2", "0.25 m/s^2")
    figure("real V1_01 gyro vs ground truth + spline, median 1 s mean error",
           f"{gyro_error:.4f} rad/s", "0.01 rad/s")
    assert accel_error < 0.25 and gyro_error < 0.01


def test_real_noise_on_trajectory_keeps_the_noise_and_takes_the_motion(builtin_smooth):
    """A "real" stream = ideal IMU + a slow disagreement (0.5 Hz, what a ground truth's errors
    look like) + fast vibration (40 Hz) + a bias: the hybrid drops the slow part, keeps the
    vibration, and carries the given bias instead of the stream's."""
    begin = builtin_smooth.origin_ns + 1_500_000_000
    stamps = begin + np.arange(2001, dtype=np.int64) * 5_000_000  # 10 s at 200 Hz
    t = (stamps - begin) * 1e-9
    gyro, accel = ideal_imu(builtin_smooth.evaluate_ns(stamps), GRAVITY)
    slow = 0.1 * np.sin(2 * np.pi * 0.5 * t)[:, None] * np.array([1.0, -0.5, 0.3])
    fast = 0.5 * np.sin(2 * np.pi * 40.0 * t)[:, None] * np.array([0.2, 1.0, -0.6])
    recorded_bias, given_bias = np.array([0.05, -0.02, 0.08]), np.array([-0.03, 0.04, 0.01])
    real = ImuMeasurements(stamps, gyro + 0.02 * slow + 0.05 * fast,
                           accel + slow + fast + recorded_bias)
    hybrid = real_noise_on_trajectory(builtin_smooth, real, 10.0, np.zeros((len(t), 3)),
                                      np.tile(given_bias, (len(t), 1)), GRAVITY)
    middle = (t > 1.0) & (t < 9.0)  # away from the filter's edge transients
    accel_error = np.abs(hybrid.accel - (accel + fast + given_bias))[middle].max()
    gyro_error = np.abs(hybrid.gyro - (gyro + 0.05 * fast))[middle].max()
    figure("real-noise hybrid: max error against ideal + vibration + given bias",
           f"accel {accel_error:.1e} m/s^2, gyro {gyro_error:.1e} rad/s",
           "1e-3 m/s^2 (slow part 0.1), 1e-4 rad/s")
    assert accel_error < 1e-3 and gyro_error < 1e-4
    with pytest.raises(ValueError, match="Nyquist"):
        real_noise_on_trajectory(builtin_smooth, real, 150.0, np.zeros(3), np.zeros(3), GRAVITY)
    with pytest.raises(SimulationError, match="needs --real-imu"):
        SimulationOptions(output_dir="unused", trajectory_path="t.csv",
                          real_imu_noise_cutoff_hz=10.0).validate()


def test_bad_trajectories_are_rejected():
    rotations = Rotation.identity(10)
    stamps = np.arange(10, dtype=np.int64) * 10_000_000
    with pytest.raises(ValueError, match="strictly increasing"):
        TimedPoses(stamps[::-1], np.zeros((10, 3)), rotations)
    poses = TimedPoses(stamps * 100, np.zeros((10, 3)), rotations)  # 1 s gaps
    with pytest.raises(ValueError, match="gap"):
        SmoothTrajectory(poses, knot_spacing=0.1)
    trajectory = SmoothTrajectory(TimedPoses(stamps, np.zeros((10, 3)), rotations), 0.02)
    with pytest.raises(ValueError, match="outside"):
        trajectory.evaluate([5.0])
