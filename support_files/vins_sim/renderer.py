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
# Wide models: rays with a smaller z (unit rays, i.e. beyond ~87 deg) skip the projected-bounds
# box test, which needs their point on the z = 1 plane.
MIN_PLANE_Z = 0.05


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
    pixel areas on the z = 1 plane, and per-tile bounds of the normalized coordinates.

    Wide models (cameras with pixel_to_ray: KANNALA_BRANDT, MEI) see rays at and beyond 90 deg,
    which have no point on z = 1: their cache holds unit rays (`rays`, (3, N)), the solid angle
    of each pixel as its area (ray_norms 1, so the footprint formula is the same), the pixels
    without a ray (`invalid`, rendered black) and the tiles holding rays within MIN_PLANE_Z of
    the image plane (`wide_tiles`), which every box test takes."""

    def __init__(self, camera):
        self.camera = camera
        width, height = camera.width, camera.height
        if width % TILE or height % TILE:
            raise ValueError(f"image size {width}x{height} must be a multiple of {TILE}")
        cols = np.arange(-1, width + 1, dtype=float)
        rows = np.arange(-1, height + 1, dtype=float)
        grid = np.stack(np.meshgrid(cols, rows), axis=-1)  # (H + 2, W + 2, 2) pixel coordinates
        # Tile-major order: tile k = ty * (W / TILE) + tx holds rays [k TILE^2, (k + 1) TILE^2).
        self.tiles_y, self.tiles_x = height // TILE, width // TILE
        self.wide = hasattr(camera, "pixel_to_ray")
        if self.wide:
            self._init_wide(camera.pixel_to_ray(grid))
            return
        self.rays = None
        self.invalid = None
        self.wide_tiles = np.empty(0, np.int64)
        self.padded = camera.pixel_to_normalized(grid)
        inner = self.padded[1:-1, 1:-1]
        d_du = 0.5 * (self.padded[1:-1, 2:] - self.padded[1:-1, :-2])
        d_dv = 0.5 * (self.padded[2:, 1:-1] - self.padded[:-2, 1:-1])
        area = np.abs(d_du[..., 0] * d_dv[..., 1] - d_du[..., 1] * d_dv[..., 0])
        self.normalized = np.ascontiguousarray(self.to_tile_major(inner).T)  # (2, N)
        self.areas = self.to_tile_major(area)
        self.ray_norms = np.sqrt(1.0 + self.normalized[0] ** 2 + self.normalized[1] ** 2)
        tiles = self.normalized.reshape(2, -1, TILE * TILE)
        self.tile_low = tiles.min(axis=2)  # (2, tiles)
        self.tile_high = tiles.max(axis=2)

    def _init_wide(self, padded_rays):
        invalid_padded = ~np.all(np.isfinite(padded_rays), axis=-1)
        # Any finite stand-in: these pixels are painted black, and no valid pixel's neighbourhood
        # is read through them (the edge supersampling skips pixels next to invalid ones).
        padded_rays = np.where(invalid_padded[..., None], [0.0, 0.0, 1.0], padded_rays)
        self.padded = padded_rays
        inner = padded_rays[1:-1, 1:-1]
        d_du = 0.5 * (padded_rays[1:-1, 2:] - padded_rays[1:-1, :-2])
        d_dv = 0.5 * (padded_rays[2:, 1:-1] - padded_rays[:-2, 1:-1])
        # Solid angle of the pixel on the unit sphere.
        area = np.linalg.norm(np.cross(d_du, d_dv), axis=-1)
        blocked = invalid_padded.copy()
        for dy in (-1, 0, 1):  # a pixel is "clean" when it and its 8 neighbours have rays
            for dx in (-1, 0, 1):
                blocked[1:-1, 1:-1] |= invalid_padded[1 + dy:invalid_padded.shape[0] - 1 + dy,
                                                      1 + dx:invalid_padded.shape[1] - 1 + dx]
        self.invalid = invalid_padded[1:-1, 1:-1]
        self.unclean = blocked[1:-1, 1:-1]
        self.rays = np.ascontiguousarray(self.to_tile_major(inner).T)  # (3, N), unit
        self.areas = self.to_tile_major(area)
        self.ray_norms = np.ones(self.rays.shape[1])
        z = self.rays[2]
        near_plane = z <= MIN_PLANE_Z
        with np.errstate(invalid="ignore", divide="ignore"):
            self.normalized = np.where(near_plane, 0.0, self.rays[:2] / z)  # (2, N)
        tiles = self.normalized.reshape(2, -1, TILE * TILE)
        self.tile_low = tiles.min(axis=2)
        self.tile_high = tiles.max(axis=2)
        wide = near_plane.reshape(-1, TILE * TILE).any(axis=1)
        self.tile_low[:, wide] = -np.inf
        self.tile_high[:, wide] = np.inf
        self.wide_tiles = np.nonzero(wide)[0]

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
        values = top + fy * (bottom - top)
        if self.wide:  # unit rays (3, N)
            values /= np.linalg.norm(values, axis=-1, keepdims=True)
        return np.ascontiguousarray(values.T)


def world_directions(normalized, rotation_wc):
    """Rays (x, y, 1) of normalized coordinates (2, N), or camera-frame rays (3, N), rotated into
    the world: (3, N)."""
    if len(normalized) == 3:
        x, y, z = normalized
        return np.stack([rotation_wc[a, 0] * x + rotation_wc[a, 1] * y + rotation_wc[a, 2] * z
                         for a in range(3)])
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
    def __init__(self, camera, scene, atlas, settings=RenderSettings(), lighting=None):
        """lighting: optional function RayHits -> illumination factor (N,) that scales the
        texture's grey value (scene lighting that varies in space; None = even)."""
        self.camera = camera
        self.scene = scene
        self.atlas = atlas
        self.settings = settings
        self.lighting = lighting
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

    def _tile_candidates(self, bounds, tiles=slice(None)):
        """Candidate function for Scene.cast over the cached rays of `tiles` (a slice of tile
        indices; the rays are numbered from its first tile): rays of overlapping tiles."""
        cache = self.cache
        first = tiles.start or 0
        tile_low, tile_high = cache.tile_low[:, tiles], cache.tile_high[:, tiles]
        wide_tiles = cache.wide_tiles[(cache.wide_tiles >= first) &
                                      (cache.wide_tiles < first + tile_low.shape[1])] - first

        def candidates(index):
            if bounds[index] is None:  # wholly behind the image plane: only wide rays reach it
                overlap = wide_tiles
            else:
                low, high = bounds[index]
                overlap = np.nonzero((tile_high[0] >= low[0]) & (tile_low[0] <= high[0])
                                     & (tile_high[1] >= low[1])
                                     & (tile_low[1] <= high[1]))[0]
            return (overlap[:, None] * (TILE * TILE) + self._tile_rays[None, :]).ravel()
        return candidates

    @staticmethod
    def _ray_candidates(bounds, normalized):
        """`normalized`: (2, N) plane points, or (3, N) unit rays of a wide model."""
        if len(normalized) == 3:
            near_plane = normalized[2] <= MIN_PLANE_Z
            with np.errstate(invalid="ignore", divide="ignore"):
                x, y = np.where(near_plane, 0.0, normalized[:2] / normalized[2])
        else:
            near_plane = None
            x, y = normalized

        def candidates(index):
            if bounds[index] is None:
                return (np.empty(0, np.int64) if near_plane is None
                        else np.nonzero(near_plane)[0])
            low, high = bounds[index]
            inside = (x >= low[0]) & (x <= high[0]) & (y >= low[1]) & (y <= high[1])
            if near_plane is not None:
                inside |= near_plane
            return np.nonzero(inside)[0]
        return candidates

    def _shade(self, normalized, areas, ray_norms, rotation_wc, position_wc, candidates):
        directions = world_directions(normalized, rotation_wc)
        hits = self.scene.cast(position_wc, directions, ray_norms, candidates)
        cos_incidence = np.maximum(hits.cos_incidence, self.settings.min_cos_incidence)
        # Footprint area on the surface: pixel area on z=1 times depth^2 / (|ray| cos(incidence)).
        footprint = np.sqrt(areas * hits.depth ** 2 / (ray_norms * cos_incidence))
        values = self.atlas.sample(hits.surface, hits.u, hits.v, footprint)
        if self.lighting is not None:
            values *= self.lighting(hits)
        return values, hits

    def render_clean(self, rotation_wc, position_wc):
        """Noise-free float32 image (before vignetting), z-depth (m) and surface index maps."""
        rotation_wc = np.asarray(rotation_wc, dtype=float)
        position_wc = np.asarray(position_wc, dtype=float)
        cache = self.cache
        bounds = self._box_bounds(rotation_wc, position_wc)
        rays = cache.normalized if cache.rays is None else cache.rays
        values, hits = self._shade(rays, cache.areas, cache.ray_norms, rotation_wc,
                                   position_wc, self._tile_candidates(bounds))
        image = cache.from_tile_major(values)
        # Wide models cast unit rays: the hit distance times the ray's z is the z-depth.
        z_depth = hits.depth if cache.rays is None else hits.depth * cache.rays[2]
        depth = cache.from_tile_major(z_depth).astype(np.float32)
        surface = cache.from_tile_major(hits.surface)
        if cache.invalid is not None:
            image[cache.invalid] = 0.0
            depth[cache.invalid] = np.nan
            surface[cache.invalid] = -1
        if len(self.subpixel_offsets) > 1:
            self._supersample_edges(image, surface, rotation_wc, position_wc, bounds)
        return image, depth, surface

    def render_clean_rolling(self, rotations_wc, positions_wc):
        """Rolling shutter: like render_clean, but each band of TILE image rows is seen from its
        own camera pose (rotations_wc (H / TILE, 3, 3), positions_wc (H / TILE, 3), top band
        first). Returns the image and the surface index map."""
        cache = self.cache
        if len(rotations_wc) != cache.tiles_y or len(positions_wc) != cache.tiles_y:
            raise ValueError(f"rolling shutter needs {cache.tiles_y} band poses")
        rays = cache.normalized if cache.rays is None else cache.rays
        band_rays = cache.tiles_x * TILE * TILE
        values = np.empty(rays.shape[1], np.float32)
        surfaces = np.empty(rays.shape[1], np.int32)
        band_bounds = []
        for band, (rotation_wc, position_wc) in enumerate(zip(rotations_wc, positions_wc)):
            bounds = self._box_bounds(rotation_wc, position_wc)
            band_bounds.append(bounds)
            rows = slice(band * band_rays, (band + 1) * band_rays)
            tiles = slice(band * cache.tiles_x, (band + 1) * cache.tiles_x)
            values[rows], hits = self._shade(rays[:, rows], cache.areas[rows],
                                             cache.ray_norms[rows], rotation_wc, position_wc,
                                             self._tile_candidates(bounds, tiles))
            surfaces[rows] = hits.surface
        image = cache.from_tile_major(values)
        surface = cache.from_tile_major(surfaces)
        if cache.invalid is not None:
            image[cache.invalid] = 0.0
            surface[cache.invalid] = -1
        if len(self.subpixel_offsets) > 1:
            rows, cols = self._edge_pixels(surface)
            for band, bounds in enumerate(band_bounds):
                in_band = (rows >= band * TILE) & (rows < (band + 1) * TILE)
                self._supersample_pixels(image, rows[in_band], cols[in_band],
                                         rotations_wc[band], positions_wc[band], bounds)
        return image, surface

    def render_pixels(self, rotation_wc, position_wc, rows, cols):
        """Noise-free grey values (after vignetting) at the centres of the pixels (rows, cols),
        without edge supersampling: a cheap sparse view of the image (exposure metering)."""
        cache = self.cache
        rays = cache.interpolate(np.asarray(cols, float), np.asarray(rows, float))
        if cache.rays is None:
            ray_norms = np.sqrt(1.0 + rays[0] ** 2 + rays[1] ** 2)
        else:
            ray_norms = np.ones(rays.shape[1])
        areas = cache.from_tile_major(cache.areas)[rows, cols]
        bounds = self._box_bounds(rotation_wc, position_wc)
        values, _ = self._shade(rays, areas, ray_norms, rotation_wc, position_wc,
                                self._ray_candidates(bounds, rays))
        values = values * self.vignette[rows, cols]
        if cache.invalid is not None:
            values[cache.invalid[rows, cols]] = 0.0
        return values

    def _supersample_edges(self, image, surface, rotation_wc, position_wc, bounds):
        rows, cols = self._edge_pixels(surface)
        self._supersample_pixels(image, rows, cols, rotation_wc, position_wc, bounds)

    def _edge_pixels(self, surface):
        """Pixels (rows, cols) whose neighbours see a different surface."""
        edge = np.zeros(surface.shape, bool)
        horizontal = surface[:, 1:] != surface[:, :-1]
        vertical = surface[1:, :] != surface[:-1, :]
        edge[:, 1:] |= horizontal
        edge[:, :-1] |= horizontal
        edge[1:, :] |= vertical
        edge[:-1, :] |= vertical
        if self.cache.invalid is not None:
            edge &= ~self.cache.unclean  # sub-pixel rays there would mix in stand-in rays
        return np.nonzero(edge)

    def _supersample_pixels(self, image, rows, cols, rotation_wc, position_wc, bounds):
        if len(rows) == 0:
            return
        samples = len(self.subpixel_offsets)
        sub_cols = (cols[:, None] + self.subpixel_offsets[None, :, 0]).ravel()
        sub_rows = (rows[:, None] + self.subpixel_offsets[None, :, 1]).ravel()
        normalized = self.cache.interpolate(sub_cols, sub_rows)
        if self.cache.rays is None:
            ray_norms = np.sqrt(1.0 + normalized[0] ** 2 + normalized[1] ** 2)
        else:
            ray_norms = np.ones(normalized.shape[1])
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
        image = np.clip(np.rint(image), 0, 255).astype(np.uint8)
        if self.cache.invalid is not None:
            image[self.cache.invalid] = 0  # no ray: black, like the dark rim of a fisheye image
        return image

    def render(self, rotation_wc, position_wc, rng):
        """mono8 image and z-depth map (m) of the camera pose R_wc, p_wc."""
        clean, depth, _ = self.render_clean(rotation_wc, position_wc)
        return self.finish(clean, rng), depth

    def depth_at_pixels(self, rotation_wc, position_wc, pixels):
        """Exact z-depth and surface along the rays of arbitrary (sub-)pixels (N, 2)."""
        if self.cache.rays is not None:
            rays = np.ascontiguousarray(self.camera.pixel_to_ray(np.asarray(pixels, float)).T)
            hits = self.scene.cast(np.asarray(position_wc, float),
                                   world_directions(rays, np.asarray(rotation_wc, float)))
            return hits.depth * rays[2], hits.surface
        normalized = self.camera.pixel_to_normalized(np.asarray(pixels, dtype=float))
        directions = world_directions(np.ascontiguousarray(normalized.T),
                                      np.asarray(rotation_wc, float))
        hits = self.scene.cast(np.asarray(position_wc, float), directions)
        return hits.depth, hits.surface
