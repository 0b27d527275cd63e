"""Simulator: one scene for several trajectories (--scene-from): bags of different trajectories
see the same room, boxes and textures; a trajectory outside the shared scene is refused."""
import numpy as np
import pytest

from conftest import figure
from vins_sim import builtin_trajectory
from vins_sim.simulation import SimulationError, SimulationOptions, prepare
from vins_sim.trajectory_io import TimedPoses, write_tum

SMALL_TEXTURES = 4e6  # texels: the test compares scenes, not image quality


@pytest.fixture(scope="module")
def two_trajectories(tmp_path_factory):
    """Two overlapping pieces of the builtin trajectory (0-6 s and 4-10 s), as TUM files."""
    folder = tmp_path_factory.mktemp("shared_scene")
    poses = builtin_trajectory.builtin_poses(10.0)
    seconds = (poses.stamps_ns - poses.stamps_ns[0]) * 1e-9
    paths = []
    for name, (begin, end) in (("first", (0.0, 6.0)), ("second", (4.0, 10.0))):
        keep = (seconds >= begin) & (seconds <= end)
        path = str(folder / f"{name}.tum")
        write_tum(path, poses.stamps_ns[keep], poses.positions[keep], poses.rotations[keep])
        paths.append(path)
    return folder, paths


def _prepare(folder, trajectory, seed, scene_from=(), scene_seed=None):
    options = SimulationOptions(output_dir=str(folder / "out"), trajectory_path=trajectory,
                                seed=seed, texel_budget=SMALL_TEXTURES,
                                scene_trajectory_paths=tuple(scene_from), scene_seed=scene_seed)
    return prepare(options, log=lambda message: None)


def _render(simulation, rotation, position):
    return simulation.renderer.render(rotation, position, np.random.default_rng(0))[0]


def test_both_trajectories_see_one_scene(two_trajectories):
    folder, (first, second) = two_trajectories
    a = _prepare(folder, first, seed=1, scene_from=[first, second], scene_seed=7)
    b = _prepare(folder, second, seed=2, scene_from=[first, second], scene_seed=7)
    same_boxes = len(a.scene.boxes) == len(b.scene.boxes) and all(
        np.array_equal(p.center, q.center) and np.array_equal(p.half_extents, q.half_extents)
        and p.yaw == q.yaw for p, q in zip(a.scene.boxes, b.scene.boxes))
    # The same view through both renderers: same geometry and texture bytes.
    rotation, position = a.camera_rotations[0], a.camera_positions[0]
    difference = np.abs(_render(a, rotation, position).astype(int) -
                        _render(b, rotation, position).astype(int)).max()
    figure("shared scene: boxes", f"{len(a.scene.boxes)} / {len(b.scene.boxes)}", "equal")
    figure("shared scene: largest grey-level difference of one view", difference, "0")
    assert np.array_equal(a.scene.room_min, b.scene.room_min)
    assert np.array_equal(a.scene.room_max, b.scene.room_max)
    assert same_boxes and np.array_equal(a.renderer.atlas.buffer, b.renderer.atlas.buffer)
    assert difference == 0
    # Different noise streams: the seeds still differ where the scene does not.
    assert not np.array_equal(a.imu.gyro[:10], b.imu.gyro[:10])

    # Without the option each trajectory has its own scene (the test above can fail).
    own = _prepare(folder, second, seed=2)
    figure("own scene of the second trajectory: room size",
           np.round(own.scene.room_max - own.scene.room_min, 2).tolist(), "differs")
    assert not np.array_equal(own.scene.room_min, a.scene.room_min)


def test_a_trajectory_outside_the_shared_scene_is_refused(two_trajectories):
    folder, (first, second) = two_trajectories
    poses = builtin_trajectory.builtin_poses(6.0)
    far = str(folder / "far.tum")
    write_tum(far, poses.stamps_ns, poses.positions + np.array([30.0, 0.0, 0.0]), poses.rotations)
    with pytest.raises(SimulationError, match="--scene-from"):
        _prepare(folder, far, seed=1, scene_from=[first, second])
    with pytest.raises(SimulationError, match="missing.tum"):
        _prepare(folder, first, seed=1, scene_from=[first, str(folder / "missing.tum")])
