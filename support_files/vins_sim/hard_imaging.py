"""Harder images: motion blur over the exposure, rolling shutter, auto-exposure with a
lagged gain, lighting that varies across the scene, photon (shot) and read noise amplified by the
gain, clipping, and weak low-contrast textures. Every effect is off by default; with all of them
off the simulator takes its old code path and writes the same bytes.

Image formation with the effects on, per frame k stamped at t_k (the middle of the exposure and,
with a rolling shutter, the read-out time of the middle row, as the estimator's row_time assumes):
  radiance  = texture * lighting(surface point)      (lighting: dim zones, bright pools)
  clean     = mean over sub-frame samples i of radiance seen from the pose at
              t_k + exposure_k ((i + 1/2) / n - 1/2) + tr (row - H / 2) / H
  signal    = clean * vignetting * exposure_k / exposure_min     (grey levels at unit gain)
  image     = clip(gain_k (signal + shot + read) + pixel noise, 0, 255)
with shot ~ N(0, signal / electrons_per_level), read ~ N(0, read_noise^2). The auto-exposure's
total factor X_k = gain_k exposure_k / exposure_min follows the metered brightness one frame late.
"""
from dataclasses import dataclass
from typing import Tuple

import cv2
import numpy as np

from .renderer import TILE

# Random streams of the hard-image effects, apart from the simulator's own (so switching an
# effect on leaves every other stream as it was).
STREAM_LIGHTING, STREAM_WEAK_TEXTURES, STREAM_SENSOR_NOISE = 101, 102, 103
# Nearest surface distance assumed when choosing the number of blur samples: the scene keeps
# boxes >= 1 m and the floor >= 0.8 m from the path.
NEAR_DEPTH_M = 0.8
METERING_STEP_PX = 8  # the auto-exposure meters every 8th pixel of every 8th row
LIGHT_MAP_SPACING_M = 0.1  # lighting varies over metres: sampled every 10 cm on each surface


@dataclass(frozen=True)
class HardImaging:
    exposure_s: float = 0.0  # motion blur: (shortest) exposure time; 0 = instantaneous
    max_exposure_s: float = 0.0  # auto-exposure lengthens the exposure up to this (0 = fixed)
    blur_step_px: float = 1.5  # sub-frame samples at most this image motion apart
    max_blur_samples: int = 6
    rolling_shutter_tr: float = 0.0  # read-out time of a frame (s); 0 = global shutter
    auto_exposure: bool = False
    exposure_target: float = 110.0  # mean grey level the auto-exposure aims at
    exposure_rate: float = 0.3  # share of the log-brightness error corrected per frame
    gain_range: Tuple[float, float] = (0.25, 8.0)  # limits of the total exposure factor
    dim_zones: float = 0.0  # dim zones per 10 m^2 of floor
    bright_pools: float = 0.0  # bright pools of light per 10 m^2 of floor
    electrons_per_level: float = 0.0  # photo-electrons per grey level at unit gain; 0 = no shot noise
    read_noise: float = 0.0  # grey levels (at unit gain, amplified by the gain)
    weak_texture_fraction: float = 0.0  # share of the surfaces with weak texture
    weak_texture_contrast: float = 0.15  # their contrast relative to the original

    def validate(self):
        checks = [
            (self.exposure_s >= 0, "exposure must be >= 0"),
            (self.max_exposure_s == 0 or self.max_exposure_s >= self.exposure_s,
             "max exposure must be 0 or >= the exposure"),
            (self.blur_step_px > 0, "blur step must be > 0"),
            (int(self.max_blur_samples) == self.max_blur_samples and self.max_blur_samples >= 1,
             "max blur samples must be an integer >= 1"),
            (0 <= self.rolling_shutter_tr < 0.2, "rolling-shutter read-out must be in [0, 0.2) s"),
            (0 < self.exposure_target < 255, "exposure target must be in (0, 255)"),
            (0 < self.exposure_rate <= 1, "exposure rate must be in (0, 1]"),
            (0 < self.gain_range[0] <= self.gain_range[1], "gain range must be 0 < low <= high"),
            (self.dim_zones >= 0 and self.bright_pools >= 0, "zone densities must be >= 0"),
            (self.electrons_per_level >= 0, "electrons per level must be >= 0"),
            (self.read_noise >= 0, "read noise must be >= 0"),
            (0 <= self.weak_texture_fraction <= 1, "weak texture fraction must be in [0, 1]"),
            (0 < self.weak_texture_contrast <= 1, "weak texture contrast must be in (0, 1]"),
        ]
        for ok, message in checks:
            if not ok:
                raise ValueError(f"hard imaging: {message}")

    @property
    def varies_lighting(self):
        return self.dim_zones > 0 or self.bright_pools > 0

    @property
    def changes_frames(self):
        """Whether frames need the hard-image path (textures and lighting act in prepare)."""
        return (self.exposure_s > 0 or self.rolling_shutter_tr > 0 or self.auto_exposure
                or self.electrons_per_level > 0 or self.read_noise > 0)

    @property
    def enabled(self):
        return self.changes_frames or self.varies_lighting or self.weak_texture_fraction > 0


# The `--hard` preset: 5-8 ms exposure (longer when the auto-exposure needs light), auto-exposure
# with dim zones and bright pools, shot and read noise, weak texture on a quarter of the surfaces.
HARD_PRESET = HardImaging(exposure_s=0.005, max_exposure_s=0.008, auto_exposure=True,
                          dim_zones=0.15, bright_pools=0.2, electrons_per_level=10.0,
                          read_noise=1.5, weak_texture_fraction=0.25)


def rolling_shutter_readout(config_path):
    """rolling_shutter_tr of an estimator config (0 when rolling_shutter is 0 or the key is
    missing, e.g. in an EuRoC sensor.yaml)."""
    storage = cv2.FileStorage(config_path, cv2.FILE_STORAGE_READ)
    try:
        enabled = storage.getNode("rolling_shutter")
        readout = storage.getNode("rolling_shutter_tr")
        if enabled.empty() or readout.empty() or int(enabled.real()) == 0:
            return 0.0
        return float(readout.real())
    finally:
        storage.release()


def weaken_textures(images, fraction, contrast, rng):
    """Low-contrast versions of round(fraction * count) randomly chosen surface textures: grey
    values pulled towards their mean by `contrast`. Returns (images, chosen surface indices)."""
    count = int(round(fraction * len(images)))
    chosen = np.sort(rng.choice(len(images), size=count, replace=False))
    images = list(images)
    for index in chosen:
        image = images[index].astype(np.float32)
        mean = float(image.mean())
        images[index] = np.clip(np.rint(mean + contrast * (image - mean)), 0, 255).astype(np.uint8)
    return images, chosen


def surface_points(scene, surface, u, v):
    """World points (N, 3) at texture coordinates (u, v) m of surface `surface` (the inverse of
    Scene.cast's (u, v) of room and box faces)."""
    u, v = np.asarray(u, float), np.asarray(v, float)
    if surface < 6:
        axis, side = divmod(surface, 2)
        lower, upper = scene.room_min, scene.room_max
        point = np.empty((len(u), 3))
        point[:, axis] = (upper if side else lower)[axis]
        if axis == 0:  # u along y, v down from the ceiling
            point[:, 1], point[:, 2] = lower[1] + u, upper[2] - v
        elif axis == 1:  # u along x, v down
            point[:, 0], point[:, 2] = lower[0] + u, upper[2] - v
        else:  # floor / ceiling: u along x, v along y
            point[:, 0], point[:, 1] = lower[0] + u, lower[1] + v
        return point
    box_index, face = divmod(surface - 6, 6)
    axis, side = divmod(face, 2)
    box = scene.boxes[box_index]
    half = box.half_extents
    local = np.empty((len(u), 3))
    local[:, axis] = half[axis] if side else -half[axis]
    if axis == 0:
        local[:, 1], local[:, 2] = u - half[1], half[2] - v
    elif axis == 1:
        local[:, 0], local[:, 2] = u - half[0], half[2] - v
    else:
        local[:, 0], local[:, 1] = u - half[0], v - half[1]
    return box.center + local @ box.rotation.T


class SceneLighting:
    """Illumination that varies across the scene: Gaussian dim zones (the light drops by 60-85 %
    at their centre, 1-2.5 m wide) and bright pools (+80-200 %, 0.3-0.8 m wide) placed at random
    in the room, evaluated on a 10 cm light map per surface and looked up bilinearly per hit."""

    def __init__(self, scene, settings, rng):
        size = scene.room_max - scene.room_min
        floor_area = size[0] * size[1]
        dim_count = rng.poisson(settings.dim_zones * floor_area / 10.0)
        pool_count = rng.poisson(settings.bright_pools * floor_area / 10.0)
        self.dim_centres = scene.room_min + rng.random((dim_count, 3)) * size
        self.dim_sigmas = rng.uniform(1.0, 2.5, dim_count)
        self.dim_depths = rng.uniform(0.6, 0.85, dim_count)
        self.pool_centres = scene.room_min + rng.random((pool_count, 3)) * size
        self.pool_sigmas = rng.uniform(0.3, 0.8, pool_count)
        self.pool_gains = rng.uniform(0.8, 2.0, pool_count)
        maps, self.offsets, self.columns, self.rows = [], [], [], []
        offset = 0
        for index, surface in enumerate(scene.surfaces):
            cols = int(np.ceil(surface.width / LIGHT_MAP_SPACING_M)) + 2
            rows = int(np.ceil(surface.height / LIGHT_MAP_SPACING_M)) + 2
            u, v = np.meshgrid(np.arange(cols) * LIGHT_MAP_SPACING_M,
                               np.arange(rows) * LIGHT_MAP_SPACING_M)
            maps.append(self.illumination(surface_points(scene, index, u.ravel(), v.ravel())))
            self.offsets.append(offset)
            self.columns.append(cols)
            self.rows.append(rows)
            offset += rows * cols
        self.buffer = np.concatenate(maps).astype(np.float32)
        self.offsets = np.array(self.offsets, np.int64)
        self.columns = np.array(self.columns, np.int64)
        self.rows = np.array(self.rows, np.int64)

    def illumination(self, points):
        """Illumination factor at world points (N, 3): 1 = the scene's even light."""
        light = np.ones(len(points))
        for centre, sigma, depth in zip(self.dim_centres, self.dim_sigmas, self.dim_depths):
            distance_sq = np.sum((points - centre) ** 2, axis=1)
            light *= 1.0 - depth * np.exp(-0.5 * distance_sq / sigma ** 2)
        for centre, sigma, gain in zip(self.pool_centres, self.pool_sigmas, self.pool_gains):
            distance_sq = np.sum((points - centre) ** 2, axis=1)
            light += gain * np.exp(-0.5 * distance_sq / sigma ** 2)
        return light

    def __call__(self, hits):
        surface = hits.surface
        columns = self.columns[surface]
        x = np.maximum(hits.u, 0.0) / LIGHT_MAP_SPACING_M
        y = np.maximum(hits.v, 0.0) / LIGHT_MAP_SPACING_M
        x0 = np.minimum(x.astype(np.int64), columns - 2)
        y0 = np.minimum(y.astype(np.int64), self.rows[surface] - 2)
        fx = (x - x0).astype(np.float32)
        fy = (y - y0).astype(np.float32)
        index = self.offsets[surface] + y0 * columns + x0
        buffer = self.buffer
        top = buffer[index] + fx * (buffer[index + 1] - buffer[index])
        bottom = buffer[index + columns] + fx * (buffer[index + columns + 1]
                                                 - buffer[index + columns])
        return top + fy * (bottom - top)


def auto_exposure_factors(metered_frames, target, rate, limits):
    """Total exposure factor per frame of an auto-exposure that sees each frame's brightness
    after it is read out: X_{k+1} = X_k (target / b_k)^rate, b_k = mean(min(X_k s_k, 255)) of the
    metered unit-exposure grey values s_k. Starts settled on the first frame."""
    low, high = limits
    factors = []
    factor = None
    for samples in metered_frames:
        if factor is None:
            factor = float(np.clip(target / max(float(np.mean(samples)), 1e-3), low, high))
        factors.append(factor)
        brightness = float(np.mean(np.minimum(factor * samples, 255.0)))
        factor = float(np.clip(factor * (target / max(brightness, 1e-3)) ** rate, low, high))
    return np.array(factors)


def blur_sample_count(rotation_start, position_start, rotation_end, position_end, focal_length,
                      settings):
    """Sub-frame samples over an exposure: enough that neighbouring samples see the image move
    at most blur_step_px (rotation, plus translation at the nearest depth)."""
    relative = rotation_start.T @ rotation_end
    angle = np.arccos(np.clip(0.5 * (np.trace(relative) - 1.0), -1.0, 1.0))
    motion_px = focal_length * (angle + np.linalg.norm(position_end - position_start)
                                / NEAR_DEPTH_M)
    return int(np.clip(np.ceil(motion_px / settings.blur_step_px), 1, settings.max_blur_samples))


def sensor_image(signal, gain, settings, pixel_noise_sigma, rng):
    """mono8 image of the unit-gain signal (grey levels): shot and read noise, the gain, the
    pixel noise after it, rounding and clipping."""
    image = signal.astype(np.float32)
    if settings.electrons_per_level > 0 or settings.read_noise > 0:
        variance = np.maximum(image, 0.0) * np.float32(
            1.0 / settings.electrons_per_level if settings.electrons_per_level > 0 else 0.0)
        variance += np.float32(settings.read_noise ** 2)
        image = image + np.sqrt(variance) * rng.standard_normal(image.shape, dtype=np.float32)
    image *= np.float32(gain)
    if pixel_noise_sigma > 0:
        image += rng.standard_normal(image.shape, dtype=np.float32) * np.float32(pixel_noise_sigma)
    return np.clip(np.rint(image), 0, 255).astype(np.uint8)


class HardFrames:
    """Renders the frames of a prepared simulation with blur, rolling shutter, auto-exposure and
    sensor noise. The exposure plan (factor, exposure time, blur samples per frame) is computed
    once here, in frame order, because the auto-exposure depends on the frames before."""

    def __init__(self, simulation, settings, pose_function, log=print):
        self.settings = settings
        self.renderer = simulation.renderer
        self.pose_function = pose_function  # stamps_ns (M,) -> R_wc (M, 3, 3), p_wc (M, 3)
        self.trajectory = simulation.trajectory
        self.stamps_ns = simulation.camera_stamps_ns
        camera = simulation.rig.camera
        self.height = camera.height
        self.focal_length = camera.fx
        self.pixel_noise_sigma = simulation.options.pixel_noise_sigma
        self.seed = simulation.options.seed
        count = len(self.stamps_ns)
        if settings.auto_exposure:
            rows, cols = np.meshgrid(np.arange(METERING_STEP_PX // 2, camera.height,
                                               METERING_STEP_PX),
                                     np.arange(METERING_STEP_PX // 2, camera.width,
                                               METERING_STEP_PX), indexing="ij")
            rows, cols = rows.ravel(), cols.ravel()
            metered = (self.renderer.render_pixels(simulation.camera_rotations[k],
                                                   simulation.camera_positions[k], rows, cols)
                       for k in range(count))
            self.factors = auto_exposure_factors(metered, settings.exposure_target,
                                                 settings.exposure_rate, settings.gain_range)
        else:
            self.factors = np.ones(count)
        shortest = settings.exposure_s
        longest = max(settings.max_exposure_s, shortest)
        # Longer exposure first (more light, more blur), gain for the rest.
        self.exposures = np.clip(shortest * self.factors, shortest, longest)
        self.gains = self.factors * shortest / np.where(self.exposures > 0, self.exposures, 1.0)
        if shortest == 0:
            self.gains = self.factors
        self.sample_counts = np.ones(count, np.int64)
        if shortest > 0:
            half = np.round(0.5 * self.exposures * 1e9).astype(np.int64)
            start_r, start_p = self.pose_function(self._clamped(self.stamps_ns - half))
            end_r, end_p = self.pose_function(self._clamped(self.stamps_ns + half))
            self.sample_counts = np.array([
                blur_sample_count(start_r[k], start_p[k], end_r[k], end_p[k], self.focal_length,
                                  settings) for k in range(count)])
        log(f"[vins_sim] hard images: exposure factor {self.factors.min():.2f}-"
            f"{self.factors.max():.2f}, exposure {self.exposures.min() * 1e3:.1f}-"
            f"{self.exposures.max() * 1e3:.1f} ms, blur samples mean "
            f"{self.sample_counts.mean():.2f}, rolling-shutter read-out "
            f"{settings.rolling_shutter_tr * 1e3:.1f} ms")

    def _clamped(self, stamps_ns):
        """Sub-frame stamps kept on the spline (the first and last frames' exposures may reach
        a few ms beyond it)."""
        trajectory = self.trajectory
        low = trajectory.origin_ns + int(np.ceil(trajectory.first_time * 1e9))
        high = trajectory.origin_ns + int(np.floor(trajectory.last_time * 1e9))
        return np.clip(stamps_ns, low, high)

    def sample_offsets_ns(self, index):
        """Sub-frame sample times relative to the stamp (midpoint rule over the exposure)."""
        count = self.sample_counts[index]
        fractions = (np.arange(count) + 0.5) / count - 0.5
        return np.round(fractions * self.exposures[index] * 1e9).astype(np.int64)

    def row_offsets_ns(self):
        """Read-out delay of each band of TILE rows (its centre row) against the middle row."""
        centres = np.arange(self.height // TILE) * TILE + 0.5 * (TILE - 1)
        return np.round(self.settings.rolling_shutter_tr * (centres - 0.5 * self.height)
                        / self.height * 1e9).astype(np.int64)

    def clean_image(self, index):
        """Noise-free radiance image of frame `index`, integrated over its exposure."""
        stamp = self.stamps_ns[index]
        offsets = self.sample_offsets_ns(index)
        total = None
        for offset in offsets:
            if self.settings.rolling_shutter_tr > 0:
                rotations, positions = self.pose_function(
                    self._clamped(stamp + offset + self.row_offsets_ns()))
                image, _ = self.renderer.render_clean_rolling(rotations, positions)
            else:
                rotations, positions = self.pose_function(self._clamped(np.array([stamp + offset])))
                image, _, _ = self.renderer.render_clean(rotations[0], positions[0])
            total = image if total is None else total + image
        return total / np.float32(len(offsets))

    def render_frame(self, index):
        clean = self.clean_image(index)
        exposure_ratio = (self.exposures[index] / self.settings.exposure_s
                          if self.settings.exposure_s > 0 else 1.0)
        signal = clean * self.renderer.vignette * np.float32(exposure_ratio)
        rng = np.random.default_rng([self.seed, STREAM_SENSOR_NOISE, int(index)])
        image = sensor_image(signal, self.gains[index], self.settings, self.pixel_noise_sigma,
                             rng)
        if self.renderer.cache.invalid is not None:
            image[self.renderer.cache.invalid] = 0
        return image
