"""Procedural handheld/MAV-like trajectory, so the default bag needs no external data.

A smooth 3-D path (sums of sines) about 4 m x 3 m x 0.8 m with speeds ~0.5-1.5 m/s and 2-3 m/s^2
accelerations, the camera looking roughly horizontally outward while the heading sweeps round the
room; roll and pitch swing by tens of degrees and every axis turns from the very first second, so
visual-inertial initialization has excitation right away.

Body frame = EuRoC IMU frame: its x axis points up, its z axis (the camera's optical axis) forward.
"""
import numpy as np
from scipy.spatial.transform import Rotation

from .trajectory_io import TimedPoses

DEFAULT_START_NS = 1_600_000_000 * 1_000_000_000  # an arbitrary EuRoC-like epoch
SAMPLE_RATE_HZ = 200.0
PAD_SECONDS = 1.0  # sampled beyond [0, duration] so the smoothing spline's ends stay outside

# Body axes in the world at zero heading: x_b up, z_b (optical axis) along world x, y_b = z_b x x_b.
LEVEL_BODY_IN_WORLD = np.array([[0.0, 0.0, 1.0],
                                [0.0, -1.0, 0.0],
                                [1.0, 0.0, 0.0]])


def _sines(t, terms):
    """sum of amplitude * sin(2 pi frequency t + phase) over (amplitude, frequency, phase)."""
    return sum(a * np.sin(2.0 * np.pi * f * t + phase) for a, f, phase in terms)


def builtin_position(t):
    x = _sines(t, [(1.8, 1.0 / 24.0, 0.3), (0.15, 0.55, 0.0), (0.02, 1.3, 0.7)])
    y = _sines(t, [(1.4, 1.0 / 17.0, 1.9), (0.12, 0.7, 1.0), (0.015, 1.6, 2.1)])
    z = 1.3 + _sines(t, [(0.35, 1.0 / 9.0, 0.4), (0.05, 0.9, 2.5), (0.01, 1.9, 0.2)])
    return np.stack([x, y, z], axis=-1)


def builtin_rotation(t):
    heading = 0.35 * t + _sines(t, [(0.5, 0.13, 0.0), (0.12, 0.45, 1.2)])
    pitch = _sines(t, [(0.25, 0.21, 0.5), (0.10, 0.50, 2.0), (0.04, 1.1, 0.3)])
    roll = _sines(t, [(0.30, 0.17, 1.0), (0.08, 0.60, 0.0), (0.04, 1.3, 1.7)])
    world_heading = Rotation.from_euler("z", heading)
    level = Rotation.from_matrix(LEVEL_BODY_IN_WORLD)
    # Pitch about the lateral body y axis tilts the view up/down; roll turns about the view axis.
    return world_heading * level * Rotation.from_euler("y", pitch) * Rotation.from_euler("z", roll)


def builtin_poses(duration, start_ns=DEFAULT_START_NS):
    """Poses at 200 Hz over [start - pad, start + duration + pad]."""
    if not (np.isfinite(duration) and duration > 0):
        raise ValueError(f"builtin trajectory duration must be positive, got {duration}")
    step_ns = int(round(1e9 / SAMPLE_RATE_HZ))
    pad_steps = int(round(PAD_SECONDS * SAMPLE_RATE_HZ))
    count = int(np.ceil(duration * SAMPLE_RATE_HZ)) + 2 * pad_steps + 1
    offsets_ns = (np.arange(count, dtype=np.int64) - pad_steps) * step_ns
    t = offsets_ns * 1e-9
    return TimedPoses(start_ns + offsets_ns, builtin_position(t), builtin_rotation(t))
