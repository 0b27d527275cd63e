"""The closed-form 4-DOF (yaw + translation) alignment."""
import numpy as np
import pytest

from evaluation.alignment import AlignmentError, align_yaw_translation, rotation_about_z


def _cost(source, target, yaw):
    rotation = rotation_about_z(yaw)
    moved = source @ rotation.T
    translation = target.mean(axis=0) - moved.mean(axis=0)
    return float(np.sum((moved + translation - target) ** 2))


def test_recovers_known_yaw_and_translation(figure):
    rng = np.random.default_rng(1)
    source = rng.uniform(-5.0, 5.0, (200, 3))
    true_yaw, true_translation = np.radians(-143.0), np.array([2.0, -1.5, 0.7])
    target = source @ rotation_about_z(true_yaw).T + true_translation
    rotation, translation, yaw = align_yaw_translation(source, target)
    error = max(abs(np.angle(np.exp(1j * (yaw - true_yaw)))),
                np.max(np.abs(translation - true_translation)),
                np.max(np.abs(rotation - rotation_about_z(true_yaw))))
    figure("4-DOF recovery max error (yaw rad / t m)", error, 1e-9)
    assert error < 1e-9


def test_closed_form_minimises_the_cost_over_yaw(figure):
    # A target with roll/pitch and noise: no exact yaw fits, the closed form must be the optimum.
    rng = np.random.default_rng(2)
    source = rng.uniform(-4.0, 4.0, (300, 3))
    tilt = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(0.2), -np.sin(0.2)],
                     [0.0, np.sin(0.2), np.cos(0.2)]])
    target = source @ (rotation_about_z(0.9) @ tilt).T + rng.normal(0.0, 0.05, source.shape)
    _, _, yaw = align_yaw_translation(source, target)
    grid = np.linspace(-np.pi, np.pi, 36001)  # 0.01 deg steps
    best_grid_cost = min(_cost(source, target, angle) for angle in grid)
    excess = _cost(source, target, yaw) - best_grid_cost
    figure("closed-form cost minus best grid cost (<= 0: optimal)", excess, 1e-9)
    assert excess <= 1e-9


def test_z_offset_is_the_mean_height_difference(figure):
    rng = np.random.default_rng(3)
    source = rng.uniform(-1.0, 1.0, (50, 3))
    target = source.copy()
    target[:, 2] += 0.25 + rng.normal(0.0, 0.01, 50)
    _, translation, _ = align_yaw_translation(source, target)
    error = abs(translation[2] - np.mean(target[:, 2] - source[:, 2]))
    figure("z offset error", error, 1e-12)
    assert error < 1e-12


@pytest.mark.parametrize("source, target, message", [
    (np.zeros((1, 3)), np.zeros((1, 3)), "at least 2"),
    (np.zeros((5, 3)), np.zeros((5, 2)), "equal shape"),
    (np.column_stack([np.zeros(5), np.zeros(5), np.arange(5.0)]),
     np.column_stack([np.zeros(5), np.zeros(5), np.arange(5.0)]), "degenerate"),
    (np.full((4, 3), np.nan), np.zeros((4, 3)), "NaN"),
])
def test_bad_input_raises_a_clear_error(source, target, message):
    with pytest.raises(AlignmentError, match=message):
        align_yaw_translation(source, target)
