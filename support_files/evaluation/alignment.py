"""4-DOF (yaw + translation) alignment of a visual-inertial trajectory to a reference.

A visual-inertial estimator observes gravity, so its roll and pitch are absolute; only the yaw
about gravity and the position of its world frame are arbitrary. Aligning with full SE(3) would
hide roll/pitch errors, so the VIO convention aligns only those 4 degrees of freedom.
"""
import numpy as np


class AlignmentError(ValueError):
    """The point sets do not determine the requested alignment."""


def rotation_about_z(yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def align_yaw_translation(source_xyz, target_xyz):
    """Closed-form least squares of  target_i ~ Rz(yaw) * source_i + t  over yaw and t.

    Returns (rotation 3x3, translation 3, yaw in rad). The z offset decouples (Rz leaves z alone),
    so it is the difference of the mean heights; the yaw is the 2-D Procrustes solution on the
    centred x-y coordinates: maximising sum(q_i . R p_i) over the angle gives
    yaw = atan2(sum(p x q), sum(p . q)).
    """
    source = np.asarray(source_xyz, dtype=float)
    target = np.asarray(target_xyz, dtype=float)
    if source.ndim != 2 or source.shape[1] != 3 or source.shape != target.shape:
        raise AlignmentError(
            f"expected two Nx3 position arrays of equal shape, got {source.shape} and {target.shape}")
    if source.shape[0] < 2:
        raise AlignmentError(f"4-DOF alignment needs at least 2 positions, got {source.shape[0]}")
    if not (np.all(np.isfinite(source)) and np.all(np.isfinite(target))):
        raise AlignmentError("4-DOF alignment input contains NaN or infinite positions")

    source_mean = source.mean(axis=0)
    target_mean = target.mean(axis=0)
    p = source[:, :2] - source_mean[:2]
    q = target[:, :2] - target_mean[:2]
    dot_sum = np.sum(p[:, 0] * q[:, 0] + p[:, 1] * q[:, 1])
    cross_sum = np.sum(p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0])
    # Both sums vanish when either set has no horizontal extent: the yaw is then arbitrary.
    horizontal_extent = np.sqrt(np.sum(p ** 2) * np.sum(q ** 2))
    if horizontal_extent < 1e-12 or np.hypot(dot_sum, cross_sum) < 1e-9 * horizontal_extent:
        raise AlignmentError("4-DOF alignment is degenerate: the trajectories have no usable "
                             "horizontal extent to determine the yaw")
    yaw = float(np.arctan2(cross_sum, dot_sum))
    rotation = rotation_about_z(yaw)
    translation = target_mean - rotation @ source_mean
    return rotation, translation, yaw


def se3_matrix(rotation, translation):
    transform = np.eye(4)
    transform[:3, :3] = rotation
    transform[:3, 3] = translation
    return transform
