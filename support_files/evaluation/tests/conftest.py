"""Shared fixtures: the evaluation package on sys.path, a synthetic ground truth, figure output."""
import os
import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

# realpath: the repository is usually reached through a workspace symlink (src/vins_mono), and
# ../shared must be taken next to the real checkout, not next to the symlink.
SUPPORT_FILES = os.path.realpath(os.path.join(os.path.dirname(__file__), "..", ".."))
REPO_DIR = os.path.dirname(SUPPORT_FILES)
if SUPPORT_FILES not in sys.path:
    sys.path.insert(0, SUPPORT_FILES)

from evo.core.trajectory import PoseTrajectory3D  # noqa: E402


def shared_data_dir():
    """Same folder as the C++ tests' VINS_SHARED_DATA_DIR (overridable by that variable)."""
    return os.environ.get("VINS_SHARED_DATA_DIR",
                          os.path.abspath(os.path.join(REPO_DIR, "..", "shared", "data")))


@pytest.fixture
def figure():
    """figure(what, value, threshold): prints the checked figure in the project's format."""
    def report(what, value, threshold):
        print(f"\n  figure: {what} = {value:.3e} (threshold {threshold})")
    return report


def make_trajectory(stamps, positions, rotations):
    quaternions_xyzw = rotations.as_quat()
    return PoseTrajectory3D(positions_xyz=np.asarray(positions),
                            orientations_quat_wxyz=quaternions_xyzw[:, [3, 0, 1, 2]],
                            timestamps=np.asarray(stamps))


def synthetic_ground_truth(duration=60.0, rate=20.0, start=1403715524.0):
    """A smooth 3-D Lissajous flight, heading along the velocity, with roll/pitch swings."""
    t = np.arange(0.0, duration, 1.0 / rate)
    positions = np.column_stack([3.0 * np.cos(0.21 * t), 2.0 * np.sin(0.33 * t),
                                 1.0 + 0.3 * np.sin(0.5 * t)])
    velocity = np.column_stack([-0.63 * np.sin(0.21 * t), 0.66 * np.cos(0.33 * t)])
    yaw = np.unwrap(np.arctan2(velocity[:, 1], velocity[:, 0]))
    roll = 0.15 * np.sin(0.7 * t)
    pitch = 0.1 * np.cos(0.4 * t)
    rotations = Rotation.from_euler("ZYX", np.column_stack([yaw, pitch, roll]))
    return make_trajectory(start + t, positions, rotations)


def transformed_copy(trajectory, rotation=None, translation=(0.0, 0.0, 0.0), scale=1.0,
                     position_noise=0.0, seed=7):
    """world' = s * R * world + t applied to every pose (orientation R * q), plus position noise."""
    rotation = rotation if rotation is not None else Rotation.identity()
    quaternions_wxyz = trajectory.orientations_quat_wxyz
    orientations = rotation * Rotation.from_quat(quaternions_wxyz[:, [1, 2, 3, 0]])
    positions = scale * rotation.apply(trajectory.positions_xyz) + np.asarray(translation)
    if position_noise > 0.0:
        positions = positions + np.random.default_rng(seed).normal(0.0, position_noise,
                                                                    positions.shape)
    return make_trajectory(trajectory.timestamps.copy(), positions, orientations)
