"""Simulator: camera model, ray casting, image formation (projection accuracy, KLT consistency)."""
import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from conftest import checkerboard_renderer, figure
from vins_sim.renderer import Renderer, RenderSettings
from vins_sim.scene import Box, Scene
from vins_sim.sensor_config import load_camera_rig
from vins_sim.simulation import SimulationOptions, prepare
from vins_sim.textures import MipAtlas


@pytest.fixture(scope="module")
def rig():
    return load_camera_rig()


def test_camera_model_matches_opencv(rig):
    camera = rig.camera
    rng = np.random.default_rng(0)
    points = rng.uniform([-2.0, -1.5, 0.8], [2.0, 1.5, 3.0], (2000, 3))
    pixels = camera.project(points)
    reference, _ = cv2.projectPoints(points, np.zeros(3), np.zeros(3), camera.intrinsic_matrix,
                                     camera.distortion_coefficients)
    projection_error = np.abs(pixels - reference[:, 0]).max()
    grid = np.stack(np.meshgrid(np.linspace(0, 751, 40), np.linspace(0, 479, 30)), -1).reshape(-1, 2)
    round_trip = np.abs(camera.normalized_to_pixel(camera.pixel_to_normalized(grid)) - grid).max()
    xy = rng.uniform(-1.2, 1.2, (200, 2))
    step = 1e-6
    numeric = np.stack([(camera.distort(xy + step * e) - camera.distort(xy - step * e)) / (2 * step)
                        for e in np.eye(2)], axis=-1)
    jacobian_error = np.abs(numeric - camera.distortion_jacobian(xy)).max()
    figure("projection vs cv2.projectPoints", f"{projection_error:.1e} px", "1e-9 px")
    figure("pixel -> ray -> pixel round trip over the image", f"{round_trip:.1e} px", "1e-9 px")
    figure("distortion Jacobian vs numeric", f"{jacobian_error:.1e}", "1e-7")
    assert projection_error < 1e-9 and round_trip < 1e-9 and jacobian_error < 1e-7
    with pytest.raises(ValueError):
        camera.project(np.array([[0.0, 0.0, -1.0]]))


def test_checkerboard_corners_land_on_their_projections(rig):
    renderer = checkerboard_renderer(rig.camera)
    # Oblique view of the +x wall from 2.5 m: the board fills the image, corners included.
    rotation_wc = (Rotation.from_euler("zyx", [0.25, -0.12, 0.3])
                   * Rotation.from_matrix([[0, 0, 1], [-1, 0, 0], [0, -1, 0]])).as_matrix()
    position_wc = np.array([0.5, 0.2, 1.5])
    image, _ = renderer.render(rotation_wc, position_wc, np.random.default_rng(3))
    ys, zs = np.meshgrid(np.arange(-2.9, 3.0, 0.1), np.arange(0.1, 3.0, 0.1))
    corners = np.stack([np.full(ys.size, 3.0), ys.ravel(), zs.ravel()], axis=1)
    in_camera = (corners - position_wc) @ rotation_wc
    corners, in_camera = corners[in_camera[:, 2] > 0.1], in_camera[in_camera[:, 2] > 0.1]
    projected = rig.camera.project(in_camera)
    margin = 12
    visible = ((projected[:, 0] > margin) & (projected[:, 0] < 751 - margin) &
               (projected[:, 1] > margin) & (projected[:, 1] < 479 - margin))
    projected = projected[visible]
    assert len(projected) > 300, "the board must fill the view"
    # Start the refinement off by up to 1.5 px so it must find the rendered corner itself.
    start = projected + np.random.default_rng(4).uniform(-1.5, 1.5, projected.shape)
    refined = cv2.cornerSubPix(image, start.astype(np.float32).reshape(-1, 1, 2), (5, 5),
                               (-1, -1), (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 50,
                                          1e-4)).reshape(-1, 2)
    errors = np.linalg.norm(refined - projected, axis=1)
    radius = np.linalg.norm(projected - [rig.camera.cx, rig.camera.cy], axis=1)
    outer = radius > 300  # where the radial distortion moves points by tens of pixels
    figure("checkerboard corners: rendered vs projected, median", f"{np.median(errors):.3f} px",
           "0.1 px")
    figure("checkerboard corners: rendered vs projected, max", f"{errors.max():.3f} px "
           f"({len(errors)} corners, {outer.sum()} at r > 300 px)", "0.5 px")
    assert outer.sum() > 20
    assert np.median(errors) < 0.1 and errors.max() < 0.5


@pytest.fixture(scope="module")
def builtin_simulation(tmp_path_factory):
    options = SimulationOptions(output_dir=str(tmp_path_factory.mktemp("klt")), duration=5.0,
                                seed=3, texel_budget=20e6)
    return prepare(options, log=lambda message: None)


def test_scene_keeps_clear_of_the_path_and_encloses_it(builtin_simulation):
    simulation = builtin_simulation
    path = np.concatenate([simulation.ground_truth.positions, simulation.camera_positions])
    scene = simulation.scene
    clearance = min(box.distance(path).min() for box in scene.boxes)
    wall_margin = min((path.min(axis=0) - scene.room_min)[:2].min(),
                      (scene.room_max - path.max(axis=0))[:2].min())
    figure("boxes: smallest distance to the path", f"{clearance:.2f} m", "1.0 m")
    figure("walls: smallest margin around the path", f"{wall_margin:.2f} m", "1.5 m")
    assert len(scene.boxes) >= 4 and clearance >= 1.0 and wall_margin >= 1.5


def _signed_box_distance(box, points):
    """max_k(|q_k| - h_k) in the box frame: 0 on the surface, < 0 inside."""
    return np.max(np.abs(box.to_local(points)) - box.half_extents, axis=1)


def test_ray_casting_hits_surfaces_where_they_are(builtin_simulation):
    """Independent check of the caster: hit points lie on the reported surface, inside its
    texture rectangle."""
    simulation = builtin_simulation
    scene = simulation.scene
    rng = np.random.default_rng(5)
    origin = simulation.camera_positions[10]
    directions = rng.normal(size=(3, 5000))
    hits = scene.cast(origin, directions)
    points = origin + (hits.depth * directions).T
    errors = []
    for surface in np.unique(hits.surface):
        chosen = points[hits.surface == surface]
        if surface < 6:
            axis, side = divmod(int(surface), 2)
            plane = (scene.room_max if side else scene.room_min)[axis]
            errors.append(np.abs(chosen[:, axis] - plane).max())
        else:
            box = scene.boxes[(surface - 6) // 6]
            errors.append(np.abs(_signed_box_distance(box, chosen)).max())
    sizes = np.array([(s.width, s.height) for s in scene.surfaces])[hits.surface]
    outside_rectangle = max(np.max(-hits.u), np.max(-hits.v), np.max(hits.u - sizes[:, 0]),
                            np.max(hits.v - sizes[:, 1]))
    figure("ray hits: distance to the surface hit", f"{max(errors):.1e} m", "1e-9 m")
    figure("ray hits: texture coordinates outside the surface", f"{outside_rectangle:.1e} m",
           "1e-9 m")
    assert max(errors) < 1e-9 and np.all(hits.depth > 0) and outside_rectangle < 1e-9
    assert (hits.surface >= 6).sum() > 50, "some rays must hit boxes"


def test_klt_tracks_follow_the_true_motion(builtin_simulation):
    simulation = builtin_simulation
    renderer, camera = simulation.renderer, simulation.rig.camera
    errors = []
    for k in (5, 25, 45, 65, 85):
        rotations, positions = simulation.camera_rotations, simulation.camera_positions
        first, depth_first = renderer.render(rotations[k], positions[k], np.random.default_rng(k))
        second, depth_second = renderer.render(rotations[k + 1], positions[k + 1],
                                               np.random.default_rng(k + 100))
        features = cv2.goodFeaturesToTrack(first, 200, 0.01, 20, blockSize=5).reshape(-1, 2)
        tracked, status, _ = cv2.calcOpticalFlowPyrLK(
            first, second, features.astype(np.float32).reshape(-1, 1, 2), None,
            winSize=(21, 21), maxLevel=3,
            criteria=(cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 30, 0.01))
        tracked, status = tracked.reshape(-1, 2), status.ravel() == 1
        # Truth: the scene point under each feature (exact ray cast), seen from the next pose.
        depth, _ = renderer.depth_at_pixels(rotations[k], positions[k], features)
        rays = np.concatenate([camera.pixel_to_normalized(features), np.ones((len(features), 1))],
                              axis=1)
        world = positions[k] + (rays * depth[:, None]) @ rotations[k].T
        in_second = (world - positions[k + 1]) @ rotations[k + 1]
        predicted = camera.project(in_second)
        # Keep features on smooth depth (not on an occluding edge) and visible in both frames.
        rows, cols = np.round(features[:, 1]).astype(int), np.round(features[:, 0]).astype(int)
        patch = np.stack([depth_first[np.clip(rows + dy, 0, 479), np.clip(cols + dx, 0, 751)]
                          for dy in (-3, 0, 3) for dx in (-3, 0, 3)])
        smooth = (patch.max(axis=0) - patch.min(axis=0)) < 0.05 * patch.min(axis=0)
        inside = ((predicted[:, 0] > 3) & (predicted[:, 0] < 748) & (predicted[:, 1] > 3)
                  & (predicted[:, 1] < 476))
        visible_depth, _ = renderer.depth_at_pixels(rotations[k + 1], positions[k + 1],
                                                    np.clip(predicted, 0, [751, 479]))
        unoccluded = np.abs(visible_depth - in_second[:, 2]) < 0.01 * in_second[:, 2]
        keep = status & smooth & inside & unoccluded
        errors.append(np.linalg.norm(tracked[keep] - predicted[keep], axis=1))
        motion = np.linalg.norm(predicted[keep] - features[keep], axis=1)
        assert np.median(motion) > 1.0, "consecutive frames must move for the test to mean much"
    errors = np.concatenate(errors)
    figure("KLT vs true motion, median", f"{np.median(errors):.3f} px ({len(errors)} tracks)",
           "0.3 px")
    figure("KLT vs true motion, 90th percentile", f"{np.percentile(errors, 90):.3f} px", "1 px")
    assert len(errors) > 300
    assert np.median(errors) < 0.3 and np.percentile(errors, 90) < 1.0


def test_rendering_is_deterministic_and_rejects_bad_poses(builtin_simulation):
    simulation = builtin_simulation
    first = simulation.render_frame(7)
    again = simulation.render_frame(7)
    assert np.array_equal(first, again)
    assert first.dtype == np.uint8 and first.shape == (480, 752)
    grey_spread = float(first.std())
    figure("rendered frame grey-level spread", f"{grey_spread:.1f}", "> 20")
    assert grey_spread > 20
    outside = simulation.scene.room_max + 1.0
    with pytest.raises(ValueError, match="outside the room"):
        simulation.renderer.render(np.eye(3), outside, np.random.default_rng(0))
    box = simulation.scene.boxes[0]
    with pytest.raises(ValueError, match="inside a box"):
        simulation.renderer.render(np.eye(3), box.center, np.random.default_rng(0))


def test_box_faces_are_found_by_the_tile_test(rig):
    """A small box seen at the image border: the projected-bounds shortcut must not lose it."""
    scene = Scene(np.array([-5.0, -5.0, 0.0]), np.array([5.0, 5.0, 3.0]),
                  [Box(np.array([2.0, 1.2, 1.5]), np.array([0.1, 0.1, 0.1]), 0.3)])
    atlas = MipAtlas([np.full((2, 2), 60 + 10 * i, np.uint8) for i in range(12)],
                     [(s.width, s.height) for s in scene.surfaces])
    renderer = Renderer(rig.camera, scene, atlas, RenderSettings(0.0, 0.0, 1))
    rotation_wc = Rotation.from_matrix([[0, 0, 1], [-1, 0, 0], [0, -1, 0]]).as_matrix()
    _, _, surface = renderer.render_clean(rotation_wc, np.array([0.0, 0.0, 1.5]))
    depth, exact_surface = renderer.depth_at_pixels(
        rotation_wc, np.array([0.0, 0.0, 1.5]),
        np.stack(np.meshgrid(np.arange(752), np.arange(480)), -1).reshape(-1, 2))
    mismatches = int((surface.ravel() != exact_surface).sum())
    figure("surface map: tile-accelerated vs brute-force ray cast mismatches",
           f"{mismatches} px", "0 px")
    assert (surface >= 6).sum() > 50 and mismatches == 0
