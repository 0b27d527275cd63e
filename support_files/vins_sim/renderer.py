"""Ray-cast image formation through the camera model.

Every pixel's undistorted ray is computed once (cache), so images carry exactly the model's
distortion. Textures are area-sampled (mip level from the pixel's footprint on the surface), pixels
on geometric edges (neighbours see different surfaces) are supersampled n x n, then optional
vignetting and Gaussian pixel noise are applied and the result is rounded to mono8.
"""
from dataclasses import dataclass

import numpy as np

TILE = 16  # rays are stored tile-major so the box test can pick whole tiles
NEAR_PLANE = 1e-3  # boxes are clipped at this camera depth (m) before projecting their bounds


@dataclass(frozen=True)
class RenderSettings:
    pixel_noise_sigma: float = 2.0  # grey levels
    vignetting: float = 0.3  # relative darkening at the image corners (0 = none)
    edge_supersampling: int = 3  # n x n samples in pixels on geometric edges (1 = off)
    min_cos_incidence: float = 0.05  # caps the footprint at grazing angles

    def __post_init__(self):
        if not (np.isfinite(self.pixel_noise_sigma) and self.pixel_noise_sigma >= 0):
            raise ValueError(f"pixel noise sigma must be >= 0, got {self.pixel_noise_sigma}")
        if not (0.0 <= self.vignetting < 1.0):
            raise ValueError(f"vignetting must be in [0, 1), got {self.vignetting}")
        if int(self.edge_supersampling) != self.edge_supersampling or self.edge_supersampling < 1:
            raise ValueError(f"edge supersampling must be an integer >= 1, "
                             f"got {self.edge_supersampling}")


class PixelRayCache:
    """Undistorted normalized coordinates of every pixel centre (plus a 1-pixel border), the
    pixel areas on the z = 1 plane, and per-tile bounds of the normalized coordinates."""

    def __init__(self, camera):
        self.camera = camera
        width, height = camera.width, camera.height
        if width % TILE or height % TILE:
            raise ValueError(f"image size {width}x{height} must be a multiple of {TILE}")
        cols = np.arange(-1, width + 1, dtype=float)
        rows = np.arange(-1, height + 1, dtype=float)
        grid = np.stack(np.meshgrid(cols, rows), axis=-1)  # (H + 2, W + 2, 2) pixel coordinates
        self.padded = camera.pixel_to_normalized(grid)
        inner = self.padded[1:-1, 1:-1]
        d_du = 0.5 * (self.padded[1:-1, 2:] - self.padded[1:-1, :-2])
        d_dv = 0.5 * (self.padded[2:, 1:-1] - self.padded[:-2, 1:-1])
        area = np.abs(d_du[..., 0] * d_dv[..., 1] - d_du[..., 1] * d_dv[..., 0])
        # Tile-major order: tile k = ty * (W / TILE) + tx holds rays [k TILE^2, (k + 1) TILE^2).
        self.tiles_y, self.tiles_x = height // TILE, width // TILE
        self.normalized = np.ascontiguousarray(self.to_tile_major(inner).T)  # (2, N)
        self.areas = self.to_tile_major(area)
        self.ray_norms = np.sqrt(1.0 + self.normalized[0] ** 2 + self.normalized[1] ** 2)
        tiles = self.normalized.reshape(2, -1, TILE * TILE)
        self.tile_low = tiles.min(axis=2)  # (2, tiles)
        self.tile_high = tiles.max(axis=2)

    def to_tile_major(self, image):
        """(H, W, ...) -> (N, ...) in tile-major order."""
        rest = image.shape[2:]
        tiled = image.reshape((self.tiles_y, TILE, self.tiles_x, TILE) + rest)
        return tiled.swapaxes(1, 2).reshape((-1,) + rest)

    def from_tile_major(self, values):
        """(N, ...) in tile-major order -> (H, W, ...)."""
        rest = values.shape[1:]
        tiled = values.reshape((self.tiles_y, self.tiles_x, TILE, TILE) + rest)
        return tiled.swapaxes(1, 2).reshape((self.tiles_y * TILE, self.tiles_x * TILE) + rest)

    def interpolate(self, cols, rows):
        """Normalized coordinates (2, N) at sub-pixel positions, bilinear in the cache (the ray
        field is smooth: the interpolation error is ~1e-4 px)."""
        x = np.asarray(cols, dtype=float) + 1.0
        y = np.asarray(rows, dtype=float) + 1.0
        x0 = np.clip(np.floor(x).astype(np.int64), 0, self.padded.shape[1] - 2)
        y0 = np.clip(np.floor(y).astype(np.int64), 0, self.padded.shape[0] - 2)
        fx = (x - x0)[:, None]
        fy = (y - y0)[:, None]
        grid = self.padded
        top = grid[y0, x0] + fx * (grid[y0, x0 + 1] - grid[y0, x0])
        bottom = grid[y0 + 1, x0] + fx * (grid[y0 + 1, x0 + 1] - grid[y0 + 1, x0])
        return np.ascontiguousarray((top + fy * (bottom - top)).T)


def world_directions(normalized, rotation_wc):
    """Rays (x, y, 1) of normalized coordinates (2, N) rotated into the world: (3, N)."""
    x, y = normalized
    return np.stack([rotation_wc[a, 0] * x + rotation_wc[a, 1] * y + rotation_wc[a, 2]
                     for a in range(3)])


def box_normalized_bounds(box, rotation_wc, position_wc):
    """Bounds (low (2,), high (2,)) of the box's projection on the normalized image plane, or
    None when it lies wholly behind the camera. The box is clipped at the near plane first, so the
    bounds are exact for the convex box: its projection is the hull of the clipped vertices."""
    corners = (box.corners() - position_wc) @ rotation_wc  # camera frame (8, 3)
    depth = corners[:, 2]
    front = depth > NEAR_PLANE
    if not np.any(front):
        return None
    points = [corners[front]]
    for i, j in box.EDGES:
        if front[i] != front[j]:
            fraction = (NEAR_PLANE - depth[i]) / (depth[j] - depth[i])
            points.append((corners[i] + fraction * (corners[j] - corners[i]))[None, :])
    points = np.concatenate(points)
    projected = points[:, :2] / points[:, 2:3]
    return projected.min(axis=0), projected.max(axis=0)


class Renderer:
    def __init__(self, camera, scene, atlas, settings=RenderSettings()):
        self.camera = camera
        self.scene = scene
        self.atlas = atlas
        self.settings = settings
        self.cache = PixelRayCache(camera)
        self.vignette = self._vignette_map(camera, settings.vignetting)
        n = int(settings.edge_supersampling)
        offsets = (np.arange(n) + 0.5) / n - 0.5
        self.subpixel_offsets = np.stack(np.meshgrid(offsets, offsets), axis=-1).reshape(-1, 2)
        self._tile_rays = np.arange(TILE * TILE)

    @staticmethod
    def _vignette_map(camera, strength):
        cols, rows = np.meshgrid(np.arange(camera.width), np.arange(camera.height))
        radius_sq = (cols - camera.cx) ** 2 + (rows - camera.cy) ** 2
        corner_sq = max((c - camera.cx) ** 2 + (r - camera.cy) ** 2
                        for c in (0, camera.width - 1) for r in (0, camera.height - 1))
        return (1.0 - strength * radius_sq / corner_sq).astype(np.float32)

    def _box_bounds(self, rotation_wc, position_wc):
        return [box_normalized_bounds(box, rotation_wc, position_wc) for box in self.scene.boxes]

    def _tile_candidates(self, bounds):
        """Candidate function for Scene.cast over the cached rays: rays of overlapping tiles."""
        cache = self.cache

        def candidates(index):
            if bounds[index] is None:
                return np.empty(0, np.int64)
            low, high = bounds[index]
            overlap = np.nonzero((cache.tile_high[0] >= low[0]) & (cache.tile_low[0] <= high[0]) &
                                 (cache.tile_high[1] >= low[1]) & (cache.tile_low[1] <= high[1]))[0]
            return (overlap[:, None] * (TILE * TILE) + self._tile_rays[None, :]).ravel()
        return candidates

    @staticmethod
    def _ray_candidates(bounds, normalized):
        def candidates(index):
            if bounds[index] is None:
                return np.empty(0, np.int64)
            low, high = bounds[index]
            x, y = normalized
            return np.nonzero((x >= low[0]) & (x <= high[0]) & (y >= low[1]) & (y <= high[1]))[0]
        return candidates

    def _shade(self, normalized, areas, ray_norms, rotation_wc, position_wc, candidates):
        directions = world_directions(normalized, rotation_wc)
        hits = self.scene.cast(position_wc, directions, ray_norms, candidates)
        cos_incidence = np.maximum(hits.cos_incidence, self.settings.min_cos_incidence)
        # Footprint area on the surface: pixel area on z=1 times depth^2 / (|ray| cos(incidence)).
        footprint = np.sqrt(areas * hits.depth ** 2 / (ray_norms * cos_incidence))
        return self.atlas.sample(hits.surface, hits.u, hits.v, footprint), hits

    def render_clean(self, rotation_wc, position_wc):
        """Noise-free float32 image (before vignetting), z-depth (m) and surface index maps."""
        rotation_wc = np.asarray(rotation_wc, dtype=float)
        position_wc = np.asarray(position_wc, dtype=float)
        cache = self.cache
        bounds = self._box_bounds(rotation_wc, position_wc)
        values, hits = self._shade(cache.normalized, cache.areas, cache.ray_norms, rotation_wc,
                                   position_wc, self._tile_candidates(bounds))
        image = cache.from_tile_major(values)
        depth = cache.from_tile_major(hits.depth).astype(np.float32)
        surface = cache.from_tile_major(hits.surface)
        if len(self.subpixel_offsets) > 1:
            self._supersample_edges(image, surface, rotation_wc, position_wc, bounds)
        return image, depth, surface

    def _supersample_edges(self, image, surface, rotation_wc, position_wc, bounds):
        edge = np.zeros(surface.shape, bool)
        horizontal = surface[:, 1:] != surface[:, :-1]
        vertical = surface[1:, :] != surface[:-1, :]
        edge[:, 1:] |= horizontal
        edge[:, :-1] |= horizontal
        edge[1:, :] |= vertical
        edge[:-1, :] |= vertical
        rows, cols = np.nonzero(edge)
        if len(rows) == 0:
            return
        samples = len(self.subpixel_offsets)
        sub_cols = (cols[:, None] + self.subpixel_offsets[None, :, 0]).ravel()
        sub_rows = (rows[:, None] + self.subpixel_offsets[None, :, 1]).ravel()
        normalized = self.cache.interpolate(sub_cols, sub_rows)
        ray_norms = np.sqrt(1.0 + normalized[0] ** 2 + normalized[1] ** 2)
        pixel_areas = self.cache.from_tile_major(self.cache.areas)[rows, cols]
        areas = np.repeat(pixel_areas / samples, samples)
        values, _ = self._shade(normalized, areas, ray_norms, rotation_wc, position_wc,
                                self._ray_candidates(bounds, normalized))
        image[rows, cols] = values.reshape(-1, samples).mean(axis=1)

    def finish(self, clean_image, rng):
        """Vignetting, pixel noise and rounding to mono8."""
        image = clean_image * self.vignette
        if self.settings.pixel_noise_sigma > 0:
            image = image + rng.standard_normal(image.shape, dtype=np.float32) * np.float32(
                self.settings.pixel_noise_sigma)
        return np.clip(np.rint(image), 0, 255).astype(np.uint8)

    def render(self, rotation_wc, position_wc, rng):
        """mono8 image and z-depth map (m) of the camera pose R_wc, p_wc."""
        clean, depth, _ = self.render_clean(rotation_wc, position_wc)
        return self.finish(clean, rng), depth

    def depth_at_pixels(self, rotation_wc, position_wc, pixels):
        """Exact z-depth and surface along the rays of arbitrary (sub-)pixels (N, 2)."""
        normalized = self.camera.pixel_to_normalized(np.asarray(pixels, dtype=float))
        directions = world_directions(np.ascontiguousarray(normalized.T),
                                      np.asarray(rotation_wc, float))
        hits = self.scene.cast(np.asarray(position_wc, float), directions)
        return hits.depth, hits.surface
