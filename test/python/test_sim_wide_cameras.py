"""Simulator through the wide-angle models (KANNALA_BRANDT, MEI): projections against OpenCV's
independent implementations (cv2.fisheye, cv2.omnidir), pixel -> ray -> pixel round trips over
the whole image including rays beyond 90 deg, rendered checkerboard corners on their projections,
the tile test against brute-force casting for rays behind the image plane, config loading."""
import os

import cv2
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from conftest import REPO_DIR, checkerboard_renderer, figure
from vins_sim.renderer import Renderer, RenderSettings
from vins_sim.scene import Box, Scene
from vins_sim.sensor_config import SensorConfigError, load_camera_rig, load_imu_noise
from vins_sim.textures import MipAtlas
from vins_sim.wide_camera_models import KannalaBrandtCamera, MeiCamera

TUM_VI_CONFIG = os.path.join(REPO_DIR, "config", "tum_vi", "tum_vi_config.yaml")
MEI_CONFIG = os.path.join(REPO_DIR, "config", "mei", "mei_config.yaml")


@pytest.fixture(scope="module", params=["KANNALA_BRANDT", "MEI"])
def wide_rig(request):
    return load_camera_rig(TUM_VI_CONFIG if request.param == "KANNALA_BRANDT" else MEI_CONFIG)


def _image_grid(camera, step=7):
    cols, rows = np.meshgrid(np.arange(0, camera.width, step, dtype=float),
                             np.arange(0, camera.height, step, dtype=float))
    return np.stack([cols.ravel(), rows.ravel()], axis=-1)


def test_configs_load_the_wide_models():
    kb = load_camera_rig(TUM_VI_CONFIG).camera
    mei = load_camera_rig(MEI_CONFIG).camera
    assert isinstance(kb, KannalaBrandtCamera) and (kb.width, kb.height) == (512, 512)
    assert kb.mu == pytest.approx(190.97847715128717) and kb.k5 == pytest.approx(2.0293673e-4)
    assert isinstance(mei, MeiCamera) and mei.xi == 1.0 and mei.gamma2 == 400.5
    noise = load_imu_noise(TUM_VI_CONFIG)
    # What the estimator's model assumes: per-sample acc_n / sqrt(2), walk steps acc_w * dt.
    assert noise.accelerometer_noise_density * np.sqrt(400.0) == pytest.approx(0.08)
    assert noise.gyroscope_random_walk * np.sqrt(200.0) == pytest.approx(3.1e-4)


def test_unknown_model_is_an_error_naming_the_key(tmp_path):
    text = open(TUM_VI_CONFIG).read().replace("KANNALA_BRANDT", "SCARAMUZZA_X")
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(SensorConfigError, match="model_type"):
        load_camera_rig(str(path))


def test_kannala_brandt_matches_cv2_fisheye():
    camera = load_camera_rig(TUM_VI_CONFIG).camera
    rng = np.random.default_rng(0)
    # Rays up to 85 deg off the axis (cv2.fisheye takes points in front of the camera only).
    theta = rng.uniform(0.0, np.radians(85.0), 3000)
    phi = rng.uniform(-np.pi, np.pi, 3000)
    points = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)],
                      -1) * rng.uniform(0.5, 5.0, (3000, 1))
    K = np.array([[camera.mu, 0, camera.u0], [0, camera.mv, camera.v0], [0, 0, 1]])
    D = np.array([camera.k2, camera.k3, camera.k4, camera.k5])
    reference, _ = cv2.fisheye.projectPoints(points[:, None, :], np.zeros(3), np.zeros(3), K, D)
    error = np.abs(camera.project(points) - reference[:, 0]).max()
    figure("KANNALA_BRANDT projection vs cv2.fisheye.projectPoints", f"{error:.1e} px", "1e-6 px")
    assert error < 1e-6
    # Closed form on the x axis: theta = 60 deg lands at u0 + mu * theta_d(60 deg).
    t = np.radians(60.0)
    theta_d = t + camera.k2 * t ** 3 + camera.k3 * t ** 5 + camera.k4 * t ** 7 + camera.k5 * t ** 9
    u = camera.project(np.array([np.sin(t), 0.0, np.cos(t)]))[0]
    assert u == pytest.approx(camera.u0 + camera.mu * theta_d, abs=1e-9)


def test_mei_matches_cv2_omnidir():
    camera = load_camera_rig(MEI_CONFIG).camera
    rng = np.random.default_rng(1)
    theta = rng.uniform(0.0, np.radians(100.0), 3000)  # beyond 90 deg: xi = 1 reaches it
    phi = rng.uniform(-np.pi, np.pi, 3000)
    points = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)],
                      -1) * rng.uniform(0.5, 5.0, (3000, 1))
    K = np.array([[camera.gamma1, 0, camera.u0], [0, camera.gamma2, camera.v0], [0, 0, 1]])
    D = np.array([[camera.k1, camera.k2, camera.p1, camera.p2]])
    reference, _ = cv2.omnidir.projectPoints(points[:, None, :], np.zeros(3), np.zeros(3), K,
                                             camera.xi, D)
    error = np.abs(camera.project(points) - reference[:, 0]).max()
    figure("MEI projection vs cv2.omnidir.projectPoints (rays to 100 deg)", f"{error:.1e} px",
           "1e-6 px")
    assert error < 1e-6


def test_pixel_ray_pixel_round_trip_covers_the_image(wide_rig):
    camera = wide_rig.camera
    pixels = _image_grid(camera, step=3)
    rays = camera.pixel_to_ray(pixels)
    valid = np.all(np.isfinite(rays), axis=1)
    round_trip = np.abs(camera.project(rays[valid]) - pixels[valid]).max()
    widest = np.degrees(np.arccos(rays[valid, 2].min()))
    figure(f"{camera.model_type} pixel -> ray -> pixel round trip", f"{round_trip:.1e} px "
           f"({valid.mean() * 100:.2f}% of the pixels have a ray, widest {widest:.1f} deg)",
           "1e-6 px")
    assert round_trip < 1e-6
    assert valid.mean() > 0.999  # both configs: every pixel sees the scene
    assert widest > 95.0  # the corners look beyond the image plane
    assert np.allclose(np.linalg.norm(rays[valid], axis=1), 1.0)


def test_mei_pixels_outside_the_image_disc_have_no_ray():
    # xi > 1: the model's image is a disc of radius gamma / sqrt(xi^2 - 1).
    camera = MeiCamera(160, 160, 2.0, 0.0, 0.0, 0.0, 0.0, 100.0, 100.0, 80.0, 80.0)
    rays = camera.pixel_to_ray(np.array([[80.0, 80.0], [80.0 + 50.0, 80.0], [80.0 + 60.0, 80.0]]))
    assert np.all(np.isfinite(rays[:2])) and np.all(np.isnan(rays[2]))


def test_checkerboard_corners_land_on_their_projections(wide_rig):
    camera = wide_rig.camera
    renderer = checkerboard_renderer(camera)
    rotation_wc = (Rotation.from_euler("zyx", [0.25, -0.12, 0.3])
                   * Rotation.from_matrix([[0, 0, 1], [-1, 0, 0], [0, -1, 0]])).as_matrix()
    position_wc = np.array([2.1, 0.2, 1.5])  # 0.9 m from the board: big squares far out
    image, _ = renderer.render(rotation_wc, position_wc, np.random.default_rng(3))
    ys, zs = np.meshgrid(np.arange(-2.9, 3.0, 0.1), np.arange(0.1, 3.0, 0.1))
    corners = np.stack([np.full(ys.size, 3.0), ys.ravel(), zs.ravel()], axis=1)
    in_camera = (corners - position_wc) @ rotation_wc
    angle = np.degrees(np.arccos(in_camera[:, 2] / np.linalg.norm(in_camera, axis=1)))
    projected = camera.project(in_camera)
    # Image size of the square's sides at each corner: the 9 x 9 px refinement window needs
    # squares of >= 10 px (far off the axis and at grazing view they shrink below that).
    side = np.min([np.linalg.norm(camera.project(in_camera + np.array(step) @ rotation_wc)
                                  - projected, axis=1)
                   for step in ([0, 0.1, 0], [0, 0, 0.1], [0, -0.1, 0], [0, 0, -0.1])], axis=0)
    margin = 12
    usable = ((angle < 80.0) & (side >= 10.0) & (projected[:, 0] > margin) &
              (projected[:, 0] < camera.width - 1 - margin) & (projected[:, 1] > margin) &
              (projected[:, 1] < camera.height - 1 - margin))
    projected, angle = projected[usable], angle[usable]
    assert len(projected) > 100, "the board must fill the view"
    start = projected + np.random.default_rng(4).uniform(-1.0, 1.0, projected.shape)
    refined = cv2.cornerSubPix(image, start.astype(np.float32).reshape(-1, 1, 2), (4, 4),
                               (-1, -1), (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_COUNT, 50,
                                          1e-4)).reshape(-1, 2)
    errors = np.linalg.norm(refined - projected, axis=1)
    figure(f"{camera.model_type} checkerboard corners: rendered vs projected, median",
           f"{np.median(errors):.3f} px ({len(errors)} corners, {(angle > 45).sum()} beyond 45 "
           f"deg)", "0.1 px")
    figure(f"{camera.model_type} checkerboard corners, 95th percentile",
           f"{np.percentile(errors, 95):.3f} px", "0.5 px")
    assert (angle > 45).sum() > 20
    assert np.median(errors) < 0.1 and np.percentile(errors, 95) < 0.5


def test_rays_behind_the_image_plane_find_boxes(wide_rig):
    """A box beside and slightly behind the camera is seen only by rays beyond 90 deg: the
    tile-accelerated cast must find it exactly as the brute-force cast does."""
    camera = wide_rig.camera
    rotation_wc = Rotation.from_matrix([[0, 0, 1], [-1, 0, 0], [0, -1, 0]]).as_matrix()
    position_wc = np.array([0.0, 0.0, 1.5])
    # The camera looks along +x; the box sits at x = -0.2 (behind), to the camera's left and up.
    scene = Scene(np.array([-5.0, -5.0, 0.0]), np.array([5.0, 5.0, 3.0]),
                  [Box(np.array([-0.2, 1.0, 2.2]), np.array([0.15, 0.15, 0.15]), 0.3)])
    atlas = MipAtlas([np.full((2, 2), 60 + 10 * i, np.uint8) for i in range(12)],
                     [(s.width, s.height) for s in scene.surfaces])
    renderer = Renderer(camera, scene, atlas, RenderSettings(0.0, 0.0, 1))
    _, depth, surface = renderer.render_clean(rotation_wc, position_wc)
    pixels = np.stack(np.meshgrid(np.arange(camera.width), np.arange(camera.height)),
                      -1).reshape(-1, 2)
    exact_depth, exact_surface = renderer.depth_at_pixels(rotation_wc, position_wc, pixels)
    valid = ~renderer.cache.invalid.ravel()
    mismatches = int((surface.ravel()[valid] != exact_surface[valid]).sum())
    box_pixels = surface >= 6
    behind = int((box_pixels & (depth < 0)).sum())
    figure(f"{camera.model_type} box behind the image plane: pixels seen, mismatches vs "
           f"brute force", f"{box_pixels.sum()} px ({behind} at negative z), {mismatches}", "0")
    assert behind > 20 and mismatches == 0
    assert np.allclose(depth.ravel()[valid], exact_depth[valid], atol=1e-5)


def _config_keys(path):
    storage = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    keys = set(storage.root().keys())
    model = storage.getNode("model_type").string()
    storage.release()
    return keys, model


def test_wide_configs_have_every_euroc_key():
    euroc, _ = _config_keys(os.path.join(REPO_DIR, "config", "euroc", "euroc_config.yaml"))
    # The camera blocks differ by model (KANNALA_BRANDT has projection_parameters only, MEI adds
    # mirror_parameters), as in the original's configs.
    blocks = {"distortion_parameters", "projection_parameters", "mirror_parameters"}
    for path, model, fisheye_launch in [(TUM_VI_CONFIG, "KANNALA_BRANDT", "tum_vi.launch"),
                                        (MEI_CONFIG, "MEI", "mei.launch")]:
        keys, found_model = _config_keys(path)
        missing, extra = (euroc - blocks) - keys, keys - blocks - euroc
        figure(f"{os.path.basename(path)} keys missing / extra vs euroc_config.yaml",
               f"{sorted(missing)} / {sorted(extra)}", "none")
        assert not missing and not extra and found_model == model
        launch = open(os.path.join(REPO_DIR, "vins_estimator", "launch", fisheye_launch)).read()
        assert os.path.relpath(path, REPO_DIR) in launch


def test_camera_rate_follows_the_configs_freq(tmp_path):
    assert load_camera_rig(TUM_VI_CONFIG).rate_hz == 20.0  # freq 10: the 20 Hz camera
    path = tmp_path / "fast.yaml"
    path.write_text(open(TUM_VI_CONFIG).read().replace("\nfreq: 10 ", "\nfreq: 40 "))
    rate = load_camera_rig(str(path)).rate_hz
    figure("camera rate of a config with freq: 40", f"{rate:g} Hz", "40 Hz")
    assert rate == 40.0


def test_asl_camera_yaml_names_the_wide_model(tmp_path, wide_rig):
    from vins_sim.outputs import AslWriter
    from vins_sim.sensor_config import ImuNoise
    writer = AslWriter(str(tmp_path))
    writer.write_sensor_yamls(wide_rig, ImuNoise(), "test")
    writer.close()
    storage = cv2.FileStorage(str(tmp_path / "mav0" / "cam0" / "sensor.yaml"),
                              cv2.FILE_STORAGE_READ)
    model = storage.getNode("camera_model").string()
    distortion = storage.getNode("distortion_model").string()
    intrinsics = [storage.getNode("intrinsics").at(i).real()
                  for i in range(storage.getNode("intrinsics").size())]
    storage.release()
    camera = wide_rig.camera
    figure(f"{camera.model_type} cam0/sensor.yaml", f"{model} / {distortion} {intrinsics}", "-")
    if camera.model_type == "KANNALA_BRANDT":
        assert (model, distortion) == ("pinhole", "equidistant")
        assert intrinsics == [camera.mu, camera.mv, camera.u0, camera.v0]
    else:
        assert (model, distortion) == ("omni", "radial-tangential")
        assert intrinsics == [camera.xi, camera.gamma1, camera.gamma2, camera.u0, camera.v0]
