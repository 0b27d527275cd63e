"""IMU measurements: synthesized from a smooth trajectory, or read from a real EuRoC imu0 csv.

Model (body = IMU frame, world z up, g_w = (0, 0, -g)):
    gyro  = omega_b + b_g + n_g,               n_g ~ N(0, (gyroscope_noise_density / sqrt(dt))^2)
    accel = R_wb^T (a_w - g_w) + b_a + n_a,    n_a ~ N(0, (accelerometer_noise_density / sqrt(dt))^2)
    b_{k+1} = b_k + w_k,                       w_k ~ N(0, (random_walk * sqrt(dt))^2)
"""
from dataclasses import dataclass
from typing import Optional

import numpy as np

IMU_CSV_HEADER = ("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
                  "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]")
DEFAULT_GRAVITY = 9.81


@dataclass
class ImuMeasurements:
    stamps_ns: np.ndarray
    gyro: np.ndarray  # rad/s, body frame
    accel: np.ndarray  # m/s^2, body frame (specific force)
    gyro_bias: Optional[np.ndarray] = None  # true biases, known when synthesized
    accel_bias: Optional[np.ndarray] = None

    def __post_init__(self):
        self.stamps_ns = np.asarray(self.stamps_ns, dtype=np.int64)
        count = len(self.stamps_ns)
        for name in ("gyro", "accel", "gyro_bias", "accel_bias"):
            value = getattr(self, name)
            if value is not None and np.asarray(value).shape != (count, 3):
                raise ValueError(f"ImuMeasurements: {name} must have shape ({count}, 3)")
        if count > 1 and np.any(np.diff(self.stamps_ns) <= 0):
            raise ValueError("ImuMeasurements: timestamps must be strictly increasing")

    def __len__(self):
        return len(self.stamps_ns)

    def select(self, mask):
        pick = (lambda a: None if a is None else a[mask])
        return ImuMeasurements(self.stamps_ns[mask], self.gyro[mask], self.accel[mask],
                               pick(self.gyro_bias), pick(self.accel_bias))


def random_walk(initial, step_sigma, count, rng):
    """count samples of a 3-D random walk starting at `initial` (the first sample is `initial`)."""
    steps = rng.standard_normal((count, 3)) * step_sigma
    steps[0] = 0.0
    return np.asarray(initial, dtype=float)[None, :] + np.cumsum(steps, axis=0)


def ideal_imu(sample, gravity=DEFAULT_GRAVITY):
    """Noise- and bias-free (gyro, accel) of a trajectory_sample (smooth_trajectory)."""
    gravity_world = np.array([0.0, 0.0, -gravity])
    specific_force_world = sample.accelerations - gravity_world[None, :]
    accel = sample.rotations.inv().apply(specific_force_world)
    return sample.angular_velocities.copy(), accel


def synthesize_imu(trajectory, stamps_ns, noise, rng, gravity=DEFAULT_GRAVITY,
                   initial_gyro_bias=(0.0, 0.0, 0.0), initial_accel_bias=(0.0, 0.0, 0.0)):
    """trajectory: SmoothTrajectory; noise: sensor_config.ImuNoise; rng: numpy Generator."""
    stamps_ns = np.asarray(stamps_ns, dtype=np.int64)
    if len(stamps_ns) < 2:
        raise ValueError("synthesize_imu needs at least two timestamps")
    dt = 1.0 / noise.rate_hz
    gyro_true, accel_true = ideal_imu(trajectory.evaluate_ns(stamps_ns), gravity)
    count = len(stamps_ns)
    # Independent draws in a fixed order keep outputs identical for a given seed.
    gyro_bias = random_walk(initial_gyro_bias, noise.gyroscope_random_walk * np.sqrt(dt), count,
                            rng)
    accel_bias = random_walk(initial_accel_bias, noise.accelerometer_random_walk * np.sqrt(dt),
                             count, rng)
    gyro_noise = rng.standard_normal((count, 3)) * (noise.gyroscope_noise_density / np.sqrt(dt))
    accel_noise = rng.standard_normal((count, 3)) * (
        noise.accelerometer_noise_density / np.sqrt(dt))
    return ImuMeasurements(stamps_ns, gyro_true + gyro_bias + gyro_noise,
                           accel_true + accel_bias + accel_noise, gyro_bias, accel_bias)


def real_noise_on_trajectory(trajectory, real, cutoff_hz, gyro_bias, accel_bias,
                             gravity=DEFAULT_GRAVITY):
    """A real stream's noise on the trajectory's own motion: the ideal IMU of `trajectory` at the
    real stamps, plus the part of (real - ideal) above cutoff_hz (rotor vibration, white noise),
    plus the given biases (N x 3, e.g. the ground truth's estimate). What the real stream says
    about the motion below cutoff_hz, where it disagrees with a ground truth (the truth's own
    errors and timing), is replaced by the trajectory's: images rendered along the trajectory
    then agree with the IMU's motion, and the IMU keeps its real noise. The filter takes the
    stream as evenly sampled at its median rate (EuRoC imu0 is, to within jitter); a stream with
    gaps should be cut at them first."""
    from scipy.signal import butter, sosfiltfilt  # only this hybrid needs the filter

    stamps = real.stamps_ns
    rate_hz = 1e9 / np.median(np.diff(stamps))
    if not 0.0 < cutoff_hz < 0.5 * rate_hz:
        raise ValueError(f"cutoff {cutoff_hz} Hz must lie between 0 and the stream's Nyquist "
                         f"frequency ({0.5 * rate_hz:.1f} Hz)")
    gyro_ideal, accel_ideal = ideal_imu(trajectory.evaluate_ns(stamps), gravity)
    # Zero-phase high-pass: the kept noise is not delayed against the motion.
    high_pass = butter(4, cutoff_hz, btype="highpass", fs=rate_hz, output="sos")
    gyro_noise = sosfiltfilt(high_pass, real.gyro - gyro_ideal, axis=0)
    accel_noise = sosfiltfilt(high_pass, real.accel - accel_ideal, axis=0)
    gyro_bias = np.asarray(gyro_bias, dtype=float)
    accel_bias = np.asarray(accel_bias, dtype=float)
    return ImuMeasurements(stamps, gyro_ideal + gyro_bias + gyro_noise,
                           accel_ideal + accel_bias + accel_noise, gyro_bias, accel_bias)


def read_imu_csv(path):
    """EuRoC imu0/data.csv: ns, w_x, w_y, w_z, a_x, a_y, a_z."""
    stamps, values = [], []
    try:
        with open(path, "r") as handle:
            for number, line in enumerate(handle, start=1):
                line = line.strip()
                if not line or line.startswith("#"):
                    continue
                fields = line.split(",")
                if len(fields) != 7:
                    raise ValueError(f"{path}:{number}: IMU rows have 7 columns, got {len(fields)}")
                try:
                    stamps.append(int(fields[0]))
                    values.append([float(field) for field in fields[1:]])
                except ValueError as error:
                    raise ValueError(f"{path}:{number}: {error}") from error
    except OSError as error:
        raise ValueError(f"cannot read IMU file '{path}': {error}") from error
    if len(stamps) < 2:
        raise ValueError(f"IMU file '{path}' has {len(stamps)} samples, needs >= 2")
    values = np.array(values)
    if not np.all(np.isfinite(values)):
        raise ValueError(f"IMU file '{path}' has non-finite values")
    stamps = np.array(stamps, dtype=np.int64)
    if np.any(np.diff(stamps) <= 0):
        raise ValueError(f"IMU file '{path}': timestamps are not strictly increasing")
    return ImuMeasurements(stamps, values[:, 0:3], values[:, 3:6])
