"""Harder images of the simulator (support_files/vins_sim/hard_imaging.py): the motion blur's
edge spread against the exposure, the rolling shutter's row-time offset of a moving edge against
the read-out time, the auto-exposure's lag after a brightness step, shot + read noise variance
against the model, clipping, lighting maps against the exact field, weak texture contrast, and
the command line (preset, rolling_shutter_tr from the config)."""
import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from conftest import figure
from vins_sim import cli, hard_imaging
from vins_sim.hard_imaging import (HardFrames, HardImaging, SceneLighting,
                                   auto_exposure_factors, sensor_image, surface_points,
                                   weaken_textures)
from vins_sim.renderer import TILE, Renderer, RenderSettings
from vins_sim.scene import Box, Scene
from vins_sim.sensor_config import load_camera_rig
from vins_sim.textures import MipAtlas

# The camera looks along +x at the x = 3 m wall from x = 1.5 m (1.5 m away) and slides along +y.
WALL_DISTANCE = 1.5
ROTATION_WC = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@pytest.fixture(scope="module")
def camera():
    return load_camera_rig().camera


def _edge_renderer(camera, texel=0.002):
    """Room 6 x 6 x 3 m; its +x wall is dark (60) for y < 0 and bright (200) for y > 0, a
    vertical step edge; every other surface flat grey. No noise, no vignetting."""
    scene = Scene(np.array([-3.0, -3.0, 0.0]), np.array([3.0, 3.0, 3.0]))
    images = []
    for surface in scene.surfaces:
        if surface.name == "wall_x_max":
            cols, rows = int(round(surface.width / texel)), int(round(surface.height / texel))
            u = (np.arange(cols) + 0.5) * texel  # u = y + 3 m
            images.append(np.repeat(np.where(u < 3.0, 60, 200).astype(np.uint8)[None, :], rows,
                                    axis=0))
        else:
            images.append(np.full((4, 4), 128, np.uint8))
    atlas = MipAtlas(images, [(s.width, s.height) for s in scene.surfaces])
    return Renderer(camera, scene, atlas, RenderSettings(0.0, 0.0, 3))


def _sliding_frames(renderer, camera, settings, speed):
    """HardFrames of one frame at t = 0, the camera sliding along +y at `speed` m/s."""
    def poses(stamps_ns):
        t = np.asarray(stamps_ns, float) * 1e-9
        positions = np.stack([np.full_like(t, 3.0 - WALL_DISTANCE), speed * t,
                              np.full_like(t, 1.5)], axis=1)
        return np.repeat(ROTATION_WC[None], len(t), axis=0), positions
    simulation = SimpleNamespace(
        renderer=renderer, trajectory=SimpleNamespace(origin_ns=0, first_time=-1.0,
                                                      last_time=1.0),
        camera_stamps_ns=np.array([0], np.int64), rig=SimpleNamespace(camera=camera),
        options=SimpleNamespace(pixel_noise_sigma=0.0, seed=0),
        camera_rotations=ROTATION_WC[None], camera_positions=poses([0])[1])
    return HardFrames(simulation, settings, poses, log=lambda message: None)


def _edge_spread(image, rows):
    """Variance (px^2) of the edge's derivative profile, averaged over `rows`."""
    profile = image[rows].mean(axis=0)
    derivative = np.abs(np.diff(profile))
    centre = np.argmax(derivative)
    window = slice(centre - 20, centre + 21)
    weights = derivative[window]
    x = np.arange(window.start, window.stop) + 0.5
    mean = np.sum(weights * x) / np.sum(weights)
    return np.sum(weights * (x - mean) ** 2) / np.sum(weights)


def test_motion_blur_spreads_an_edge_by_the_exposure(camera):
    renderer = _edge_renderer(camera)
    speed, exposure = 2.0, 0.008
    blurred = _sliding_frames(renderer, camera, HardImaging(exposure_s=exposure, blur_step_px=0.3,
                                                            max_blur_samples=40), speed)
    sharp = _sliding_frames(renderer, camera, HardImaging(read_noise=1.0), speed)
    rows = slice(int(camera.cy) - 20, int(camera.cy) + 20)  # near the centre: little distortion
    sharp_spread = _edge_spread(sharp.clean_image(0), rows)
    blurred_image = blurred.clean_image(0)
    samples = blurred.sample_counts[0]
    length = camera.fx * speed * exposure / WALL_DISTANCE  # blur length in pixels
    # n evenly spaced samples spread the edge by length^2 (1 - 1/n^2) / 12 on top of its own.
    expected = length ** 2 * (1.0 - 1.0 / samples ** 2) / 12.0 + sharp_spread
    measured = _edge_spread(blurred_image, rows)
    gradient_ratio = (np.sum(np.diff(blurred_image[rows], axis=1) ** 2)
                      / np.sum(np.diff(sharp.clean_image(0)[rows], axis=1) ** 2))
    figure("motion blur: edge spread (variance) measured / expected",
           f"{measured:.3f} / {expected:.3f} px^2 (blur {length:.2f} px, {samples} samples, sharp "
           f"{sharp_spread:.3f})", "within 5 %")
    figure("motion blur: gradient energy blurred / sharp", f"{gradient_ratio:.3f}",
           "< 0.4 for a 4.9 px blur")
    assert samples >= 16
    assert abs(measured - expected) < 0.05 * expected
    assert gradient_ratio < 0.4


def test_rolling_shutter_offsets_rows_by_the_readout_time(camera):
    renderer = _edge_renderer(camera)
    speed, readout = 1.0, 0.03
    frames = _sliding_frames(renderer, camera, HardImaging(rolling_shutter_tr=readout), speed)
    image = frames.clean_image(0)
    # Edge column (midpoint crossing) at the two middle rows of every band of TILE rows.
    bands = np.arange(camera.height // TILE)
    rows = bands * TILE + TILE // 2
    profiles = 0.5 * (image[rows - 1] + image[rows])
    level = 0.5 * (60.0 + 200.0)
    columns = []
    for profile in profiles:  # bright (y > 0) on the left, dark on the right
        dark = np.nonzero(profile < level)[0][0]
        columns.append(dark - 1 + (profile[dark - 1] - level) / (profile[dark - 1]
                                                                  - profile[dark]))
    # Undistort the edge points; the edge sits at x = speed t / distance at row time t.
    normalized = camera.pixel_to_normalized(np.stack([columns, rows - 0.5], axis=1))
    row_times = normalized[:, 0] * WALL_DISTANCE / speed
    fraction = (rows - 0.5 - 0.5 * camera.height) / camera.height
    slope, offset = np.polyfit(fraction, row_times, 1)
    residual = np.max(np.abs(row_times - (slope * fraction + offset)))
    figure("rolling shutter: read-out time recovered from the moving edge",
           f"{slope * 1e3:.3f} ms (set {readout * 1e3:.1f} ms; middle-row time {offset * 1e3:.3f} "
           f"ms, worst band {residual * 1e3:.3f} ms off the line)", "within 1 %, middle row 0")
    assert abs(slope - readout) < 0.01 * readout
    assert abs(offset) < 0.02 * readout and residual < 0.03 * readout
    # A constant pose gives exactly the global-shutter image.
    still = np.repeat(ROTATION_WC[None], len(bands), axis=0)
    positions = np.repeat(np.array([[1.5, 0.2, 1.5]]), len(bands), axis=0)
    rolling, _ = renderer.render_clean_rolling(still, positions)
    global_shutter, _, _ = renderer.render_clean(ROTATION_WC, positions[0])
    assert np.array_equal(rolling, global_shutter)


def test_auto_exposure_gain_follows_a_brightness_step():
    target, rate = 110.0, 0.3
    metered = [np.full(100, 100.0)] * 10 + [np.full(100, 50.0)] * 30
    factors = auto_exposure_factors(metered, target, rate, (0.25, 8.0))
    settled_before, settled_after = target / 100.0, target / 50.0
    steps = np.arange(30)
    # First-order lag in log space, one frame late: log X_{10+n} = (1-r)^n log X_10 + ...
    expected = settled_after * (settled_before / settled_after) ** ((1.0 - rate) ** steps)
    error = np.max(np.abs(factors[10:] / expected - 1.0))
    within_5 = int(np.argmax(np.abs(factors[10:] / settled_after - 1.0) < 0.05))
    model_frames = int(np.ceil(np.log(np.log(1.05) / np.log(2)) / np.log(1 - rate)))
    figure("auto-exposure after a 2x darkening: frames to within 5 % of the settled gain",
           f"{within_5} (model {model_frames}), worst deviation from the lag model {error:.1e}",
           "model, 1e-9")
    assert np.allclose(factors[:11], settled_before)  # the step frame is still at the old gain
    assert error < 1e-9 and within_5 == model_frames
    clipped = auto_exposure_factors([np.full(100, 1.0)] * 50, target, rate, (0.25, 8.0))
    assert clipped.max() == 8.0  # a black scene pins the gain at its limit


def test_shot_and_read_noise_variance_follows_the_model():
    settings = HardImaging(electrons_per_level=10.0, read_noise=1.5)
    signal, gain, pixel_noise = 80.0, 2.0, 2.0
    image = sensor_image(np.full((480, 752), signal, np.float32), gain, settings, pixel_noise,
                         np.random.default_rng(7))
    expected = gain ** 2 * (signal / 10.0 + 1.5 ** 2) + pixel_noise ** 2 + 1.0 / 12.0
    measured = float(np.var(image.astype(float)))
    dark = sensor_image(np.full((480, 752), 20.0, np.float32), gain, settings, pixel_noise,
                        np.random.default_rng(8))
    dark_expected = gain ** 2 * (20.0 / 10.0 + 1.5 ** 2) + pixel_noise ** 2 + 1.0 / 12.0
    dark_measured = float(np.var(dark.astype(float)))
    figure("sensor noise variance measured / model (signal 80, gain 2)",
           f"{measured:.2f} / {expected:.2f}; signal 20: {dark_measured:.2f} / "
           f"{dark_expected:.2f}", "within 3 %")
    assert abs(measured - expected) < 0.03 * expected
    assert abs(dark_measured - dark_expected) < 0.03 * dark_expected
    assert abs(image.mean() - gain * signal) < 0.1
    bright = sensor_image(np.full((48, 75), 200.0, np.float32), gain, settings, 0.0,
                          np.random.default_rng(9))
    assert np.all(bright == 255)  # clipped


def test_lighting_maps_match_the_lighting_field():
    scene = Scene(np.array([-4.0, -3.0, 0.0]), np.array([5.0, 4.0, 3.0]),
                  [Box(np.array([1.0, 1.0, 0.6]), np.array([0.4, 0.3, 0.6]), 0.5),
                   Box(np.array([-2.0, -1.0, 2.2]), np.array([0.3, 0.5, 0.3]), -1.1)])
    lighting = SceneLighting(scene, HardImaging(dim_zones=1.0, bright_pools=1.0),
                             np.random.default_rng(3))
    rng = np.random.default_rng(4)
    origin = np.array([0.0, 0.0, 1.5])
    directions = rng.standard_normal((3, 20000))
    hits = scene.cast(origin, directions)
    points = origin + (directions * hits.depth).T
    exact = lighting.illumination(points)
    looked_up = lighting(hits)
    error = np.abs(looked_up - exact)
    on_boxes = hits.surface >= 6
    figure("lighting map vs exact field at ray hits: median / max abs error",
           f"{np.median(error):.4f} / {error.max():.4f} ({on_boxes.sum()} hits on boxes, "
           f"light {exact.min():.2f}-{exact.max():.2f})", "0.005 / 0.05")
    assert len(lighting.dim_centres) >= 3 and len(lighting.pool_centres) >= 3
    assert on_boxes.sum() > 200 and exact.min() < 0.6 and exact.max() > 1.5
    assert np.median(error) < 0.005 and error.max() < 0.05
    # surface_points inverts the cast's (u, v) on every surface it hit.
    for surface in np.unique(hits.surface):
        mask = hits.surface == surface
        assert np.allclose(surface_points(scene, surface, hits.u[mask], hits.v[mask]),
                           points[mask], atol=1e-9)


def test_weak_textures_lose_contrast_on_the_chosen_share():
    rng = np.random.default_rng(5)
    images = [np.clip(rng.normal(128, 40, (64, 64)), 0, 255).astype(np.uint8) for _ in range(30)]
    weakened, chosen = weaken_textures(images, 0.25, 0.15, np.random.default_rng(6))
    ratios = np.array([weakened[i].std() / images[i].std() for i in range(30)])
    figure("weak textures: surfaces chosen, contrast ratio (mean)",
           f"{len(chosen)} of 30, {ratios[chosen].mean():.3f}", "8 (round 7.5), 0.15 +- 0.02")
    assert len(chosen) == 8
    assert np.all(np.abs(ratios[chosen] - 0.15) < 0.02)
    others = np.setdiff1d(np.arange(30), chosen)
    assert all(weakened[i] is images[i] for i in others)


def test_command_line_preset_and_rolling_shutter_from_the_config(tmp_path):
    parse = cli.build_parser().parse_args
    assert cli.hard_imaging_from_args(parse(["--out", "x"])) == HardImaging()
    assert not HardImaging().enabled
    preset = cli.hard_imaging_from_args(parse(["--out", "x", "--hard", "--weak-texture", "0.5"]))
    assert preset == dataclasses.replace(hard_imaging.HARD_PRESET, weak_texture_fraction=0.5)
    assert 0.005 <= preset.exposure_s <= preset.max_exposure_s <= 0.008
    with pytest.raises(cli.SimulationError, match="rolling_shutter"):
        cli.hard_imaging_from_args(parse(["--out", "x", "--rolling-shutter"]))
    config = tmp_path / "rs.yaml"
    text = open(cli.DEFAULT_CAMERA_CONFIG).read()
    text = text.replace("rolling_shutter: 0 ", "rolling_shutter: 1 ").replace(
        "rolling_shutter_tr: 0 ", "rolling_shutter_tr: 0.025 ")
    config.write_text(text)
    settings = cli.hard_imaging_from_args(parse(["--out", "x", "--rolling-shutter",
                                                 "--camera-config", str(config)]))
    figure("rolling_shutter_tr taken from the config", f"{settings.rolling_shutter_tr} s", "0.025")
    assert settings.rolling_shutter_tr == 0.025
