"""Surface textures: real photos shipped with installed Python packages (scikit-image's and
matplotlib's sample images), mixed with multi-octave value noise, tiled materials and drawn
shapes so that no two surfaces look alike and corners are everywhere; plus the mip-mapped texture
atlas the renderer samples (area sampling: the mip level follows each pixel's footprint).
"""
import importlib.util
import os

import cv2
import numpy as np

# Natural photos (posters, pictures, labels) and material photos (tiled over floors and walls).
PHOTO_NAMES = ["astronaut.png", "camera.png", "chelsea.png", "coffee.png", "coins.png",
               "motorcycle_left.png", "motorcycle_right.png", "rocket.jpg", "page.png", "text.png",
               "hubble_deep_field.jpg", "ihc.png", "retina.jpg"]
MATERIAL_NAMES = ["brick.png", "gravel.png", "grass.png", "moon.png"]
MATPLOTLIB_PHOTOS = ["grace_hopper.jpg"]


def _package_dir(name):
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        return None
    return list(spec.submodule_search_locations)[0]


class TextureSources:
    """Grayscale float32 photos in [0, 1], found in the installed packages (none is required)."""

    def __init__(self, search_dirs=None):
        if search_dirs is None:
            search_dirs = []
            skimage_dir = _package_dir("skimage")
            if skimage_dir:
                search_dirs.append(os.path.join(skimage_dir, "data"))
            matplotlib_dir = _package_dir("matplotlib")
            if matplotlib_dir:
                search_dirs.append(os.path.join(matplotlib_dir, "mpl-data", "sample_data"))
            search_dirs.append("/usr/share/matplotlib/mpl-data/sample_data")  # Debian's layout
        self.photo_paths = self._find(search_dirs, PHOTO_NAMES + MATPLOTLIB_PHOTOS)
        self.material_paths = self._find(search_dirs, MATERIAL_NAMES)
        self._cache = {}

    @staticmethod
    def _find(search_dirs, names):
        found = []
        for name in names:
            for directory in search_dirs:
                path = os.path.join(directory, name)
                if os.path.isfile(path):
                    found.append(path)
                    break
        return found

    def describe(self):
        return {"photos": [os.path.basename(p) for p in self.photo_paths],
                "materials": [os.path.basename(p) for p in self.material_paths]}

    def load(self, path):
        if path not in self._cache:
            try:  # Pillow (a matplotlib dependency) reads these PNGs without libpng's ICC chatter
                from PIL import Image
                with Image.open(path) as source:
                    image = np.asarray(source.convert("L"))
            except ImportError:
                image = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
            except OSError as error:
                raise ValueError(f"texture source '{path}' is unreadable: {error}") from error
            if image is None:
                raise ValueError(f"texture source '{path}' is unreadable")
            self._cache[path] = image.astype(np.float32) / 255.0
        return self._cache[path]


def _standardized(image):
    std = float(image.std())
    return (image - float(image.mean())) / (std if std > 1e-6 else 1.0)


def fractal_noise(rng, rows, cols, texel, largest_wavelength=2.0, smallest_texels=2.0,
                  exponent=0.6):
    """Sum of value-noise octaves (bicubic-upsampled random grids), wavelengths halving from
    `largest_wavelength` m down to `smallest_texels` texels; amplitude ~ wavelength^exponent."""
    result = np.zeros((rows, cols), np.float32)
    wavelength = largest_wavelength
    while wavelength / texel >= smallest_texels:
        grid_step = wavelength / texel
        grid = rng.standard_normal((int(rows / grid_step) + 2, int(cols / grid_step) + 2))
        layer = cv2.resize(grid.astype(np.float32), (cols, rows), interpolation=cv2.INTER_CUBIC)
        result += layer * np.float32((wavelength / largest_wavelength) ** exponent)
        wavelength *= 0.5
    return _standardized(result)


def _photo_crop(rng, photo, aspect):
    """Random crop of `photo` with width/height = aspect, at least 48 px on its short side."""
    height, width = photo.shape
    crop_h = rng.uniform(min(48, height), height)
    crop_w = crop_h * aspect
    if crop_w > width:
        crop_w = width
        crop_h = crop_w / aspect
    y0 = int(rng.uniform(0, height - crop_h + 1))
    x0 = int(rng.uniform(0, width - crop_w + 1))
    # No mirroring: mirrored text and faces look unnatural.
    return photo[y0:y0 + max(2, int(crop_h)), x0:x0 + max(2, int(crop_w))]


def _resized(image, cols, rows):
    shrinking = cols < image.shape[1] or rows < image.shape[0]
    return cv2.resize(np.ascontiguousarray(image), (cols, rows),
                      interpolation=cv2.INTER_AREA if shrinking else cv2.INTER_CUBIC)


def tiled_material(rng, material, rows, cols, texel, tile_size):
    """Material photo tiled with per-tile random flips, transposes and gains: no visible repeat."""
    tile_px = max(4, int(round(tile_size / texel)))
    base = _standardized(_resized(material, tile_px, tile_px))
    canvas = np.empty((rows, cols), np.float32)
    for y in range(0, rows, tile_px):
        for x in range(0, cols, tile_px):
            tile = base
            if rng.random() < 0.5:
                tile = tile[::-1]
            if rng.random() < 0.5:
                tile = tile[:, ::-1]
            if rng.random() < 0.5:
                tile = tile.T
            h, w = min(tile_px, rows - y), min(tile_px, cols - x)
            canvas[y:y + h, x:x + w] = tile[:h, :w] * rng.uniform(0.7, 1.3) + rng.normal(0, 0.3)
    return canvas


def paste_photos(rng, canvas, texel, photos, count, size_range):
    """Rectangular photo patches ("posters", labels) with sharp borders, some framed."""
    rows, cols = canvas.shape
    for _ in range(count):
        photo = photos[rng.integers(len(photos))]
        width_m = rng.uniform(*size_range)
        height_m = width_m * rng.uniform(0.5, 1.6)
        patch_cols = max(4, int(width_m / texel))
        patch_rows = max(4, int(height_m / texel))
        patch = _resized(_photo_crop(rng, photo, patch_cols / patch_rows), patch_cols, patch_rows)
        patch = _standardized(patch) * rng.uniform(0.7, 1.4) + rng.uniform(-0.8, 0.8)
        x0 = int(rng.uniform(-0.2 * patch_cols, cols - 0.8 * patch_cols))
        y0 = int(rng.uniform(-0.2 * patch_rows, rows - 0.8 * patch_rows))
        if rng.random() < 0.4:  # a frame: a strong closed outline with four corners
            border = max(1, int(rng.uniform(0.01, 0.04) / texel))
            framed = np.full((patch_rows + 2 * border, patch_cols + 2 * border),
                             rng.choice([-2.0, 2.0]) * rng.uniform(0.6, 1.0), np.float32)
            framed[border:-border, border:-border] = patch
            patch, x0, y0 = framed, x0 - border, y0 - border
        _blend(canvas, patch, x0, y0, 1.0 if rng.random() < 0.75 else rng.uniform(0.5, 0.8))


def _blend(canvas, patch, x0, y0, alpha):
    rows, cols = canvas.shape
    ys, xs = max(0, y0), max(0, x0)
    ye, xe = min(rows, y0 + patch.shape[0]), min(cols, x0 + patch.shape[1])
    if ye <= ys or xe <= xs:
        return
    region = patch[ys - y0:ye - y0, xs - x0:xe - x0]
    canvas[ys:ye, xs:xe] = (1.0 - alpha) * canvas[ys:ye, xs:xe] + alpha * region


def draw_shapes(rng, canvas, texel, count, size_range=(0.03, 0.4)):
    """Filled rectangles, disks and triangles of random grey: corners and blobs at many scales."""
    rows, cols = canvas.shape
    for _ in range(count):
        size = rng.uniform(*size_range) / texel
        cx, cy = rng.uniform(0, cols), rng.uniform(0, rows)
        value = float(rng.choice([-1.0, 1.0]) * rng.uniform(0.8, 2.2))
        kind = rng.integers(3)
        if kind == 0:
            half = np.array([size, size * rng.uniform(0.3, 1.5)]) / 2
            angle = rng.uniform(0, np.pi)
            c, s = np.cos(angle), np.sin(angle)
            corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * half
            polygon = corners @ np.array([[c, s], [-s, c]]) + [cx, cy]
            cv2.fillConvexPoly(canvas, np.round(polygon).astype(np.int32), value)
        elif kind == 1:
            cv2.circle(canvas, (int(cx), int(cy)), max(1, int(size / 2)), value, -1)
        else:
            polygon = rng.uniform(-size / 2, size / 2, (3, 2)) + [cx, cy]
            cv2.fillConvexPoly(canvas, np.round(polygon).astype(np.int32), value)


def draw_grid(rng, canvas, texel, spacing, line_width):
    """Tile or panel joints: a grid of darker/brighter lines, jittered per line."""
    rows, cols = canvas.shape
    step = max(3, int(spacing / texel))
    width = max(1, int(line_width / texel))
    value = float(rng.choice([-1.5, 1.5]))
    for x in range(int(rng.uniform(0, step)), cols, step):
        canvas[:, x:x + width] = value + rng.normal(0, 0.2)
    for y in range(int(rng.uniform(0, step)), rows, step):
        canvas[y:y + width, :] = value + rng.normal(0, 0.2)


def surface_texture(rng, sources, kind, width_m, height_m, texel):
    """uint8 texture (rows = height / texel, cols = width / texel) of a surface of `kind`
    ('wall', 'floor', 'ceiling' or 'box')."""
    cols = max(2, int(np.ceil(width_m / texel)))
    rows = max(2, int(np.ceil(height_m / texel)))
    area = width_m * height_m
    image = fractal_noise(rng, rows, cols, texel, largest_wavelength=min(2.0, max(width_m, height_m)),
                          exponent=rng.uniform(0.3, 0.8))
    materials = [sources.load(p) for p in sources.material_paths]
    photos = [sources.load(p) for p in sources.photo_paths] or None
    if materials and rng.random() < {"floor": 0.8, "wall": 0.4, "ceiling": 0.2, "box": 0.35}[kind]:
        material = materials[rng.integers(len(materials))]
        tiles = tiled_material(rng, material, rows, cols, texel, rng.uniform(0.3, 1.2))
        weight = rng.uniform(0.3, 0.75)
        image = weight * tiles + (1.0 - weight) * image
    if kind in ("floor", "ceiling") and rng.random() < 0.6:
        draw_grid(rng, image, texel, rng.uniform(0.3, 0.8), rng.uniform(0.004, 0.015))
    shape_density = {"floor": 1.0, "wall": 2.0, "ceiling": 1.0, "box": 4.0}[kind]
    draw_shapes(rng, image, texel, int(rng.poisson(area * shape_density)))
    if photos is None:  # no photo package installed: procedural "photos" keep the corners coming
        photos = [fractal_noise(rng, 256, 256, 1.0, 128.0, exponent=0.3) for _ in range(4)]
    poster_density = {"floor": 0.25, "wall": 0.9, "ceiling": 0.15, "box": 1.5}[kind]
    largest = max(0.2, min(1.2, 0.8 * min(width_m, height_m)))
    paste_photos(rng, image, texel, photos, int(rng.poisson(area * poster_density)),
                 (min(0.12, largest), largest))
    image = _standardized(image)
    mean, contrast = rng.uniform(95, 175), rng.uniform(30, 50)
    return np.clip(mean + contrast * image, 3, 252).astype(np.uint8)


def surface_kinds(scene):
    kinds = ["wall", "wall", "wall", "wall", "floor", "ceiling"]
    return kinds + ["box"] * (6 * len(scene.boxes))


def choose_texel_sizes(scene, path_points, focal_length, budget_texels=40e6, oversample=1.25,
                       smallest=1e-3, largest=0.02):
    """Texel size per surface: at the closest approach of the path a texel spans at most
    1/oversample pixel (sharp), coarsened uniformly if the total exceeds the budget."""
    distances = scene.surface_distances(path_points)
    texels = np.clip(distances / (focal_length * oversample), smallest, largest)
    areas = np.array([s.width * s.height for s in scene.surfaces])
    total = float(np.sum(areas / texels ** 2))
    if total > budget_texels:
        texels = texels * np.sqrt(total / budget_texels)
    return texels


def make_scene_textures(scene, texel_sizes, rng, sources):
    """Level-0 textures of all surfaces, stored mirrored where the surface's (u, v) frame is
    mirrored as seen by the camera, so photos and text read right-way-round."""
    images = []
    for surface, kind, texel, (mirror_u, mirror_v) in zip(
            scene.surfaces, surface_kinds(scene), texel_sizes, scene.texture_mirroring()):
        image = surface_texture(rng, sources, kind, surface.width, surface.height, texel)
        if mirror_u:
            image = image[:, ::-1]
        if mirror_v:
            image = image[::-1, :]
        images.append(np.ascontiguousarray(image))
    return images


class MipAtlas:
    """Every surface's mip pyramid in one flat uint8 buffer, sampled trilinearly.

    Each level is stored with one replicated extra column and row, so the bilinear neighbours of
    any clamped coordinate are in bounds without further clamping."""

    MAX_LEVELS = 16

    def __init__(self, images, surface_sizes):
        """images: level-0 uint8 textures; surface_sizes: (width_m, height_m) per image."""
        if len(images) != len(surface_sizes) or not images:
            raise ValueError("MipAtlas needs one texture per surface")
        count, levels = len(images), self.MAX_LEVELS
        self.offsets = np.zeros((count, levels), np.int64)
        self.widths = np.ones((count, levels), np.int64)
        self.heights = np.ones((count, levels), np.int64)
        self.texels_per_metre = np.ones((count, levels))
        self.level_counts = np.zeros(count, np.int64)
        chunks, offset = [], 0
        for s, (image, (width_m, _)) in enumerate(zip(images, surface_sizes)):
            image = np.ascontiguousarray(image, dtype=np.uint8)
            if image.ndim != 2 or min(image.shape) < 1:
                raise ValueError(f"texture {s} must be a non-empty 2-D uint8 image")
            if not width_m > 0:
                raise ValueError(f"surface {s} must have a positive width")
            texel = width_m / image.shape[1]  # square texels: v uses the same size
            level = 0
            while True:
                padded = cv2.copyMakeBorder(image, 0, 1, 0, 1, cv2.BORDER_REPLICATE)
                chunks.append(padded.ravel())
                self.offsets[s, level] = offset
                self.heights[s, level], self.widths[s, level] = image.shape
                self.texels_per_metre[s, level] = 1.0 / (texel * 2 ** level)
                offset += padded.size
                level += 1
                if level == levels or max(image.shape) == 1:
                    break
                image = self._half(image)
            self.level_counts[s] = level
            for rest in range(level, levels):  # pad the tables with the last level
                for table in (self.offsets, self.widths, self.heights, self.texels_per_metre):
                    table[s, rest] = table[s, level - 1]
        self.buffer = np.concatenate(chunks)
        self.offsets_flat = self.offsets.ravel()
        self.widths_flat = self.widths.ravel()
        self.heights_flat = self.heights.ravel()
        self.scale_flat = self.texels_per_metre.ravel()

    @staticmethod
    def _half(image):
        """Box-filtered half resolution; odd sizes are padded by edge replication first so
        level-l texel i covers level-0 texels [i 2^l, (i + 1) 2^l) exactly."""
        rows, cols = image.shape
        if rows % 2 or cols % 2:
            image = cv2.copyMakeBorder(image, 0, rows % 2, 0, cols % 2, cv2.BORDER_REPLICATE)
        return cv2.resize(image, (image.shape[1] // 2, image.shape[0] // 2),
                          interpolation=cv2.INTER_AREA)

    @property
    def texel_count(self):
        return int(self.buffer.size)

    def _bilinear(self, keys, u, v):
        scale = self.scale_flat[keys]
        width = self.widths_flat[keys]
        # Texel centres sit at (i + 0.5) / scale; clamping to [0, size - 1] = clamp-to-edge.
        x = np.clip(u * scale - 0.5, 0.0, width - 1)
        y = np.clip(v * scale - 0.5, 0.0, self.heights_flat[keys] - 1)
        x0 = x.astype(np.int64)  # x >= 0: truncation is floor
        y0 = y.astype(np.int64)
        fx = (x - x0).astype(np.float32)
        fy = (y - y0).astype(np.float32)
        stride = width + 1
        index = self.offsets_flat[keys] + y0 * stride + x0
        buffer = self.buffer
        top_left = buffer[index].astype(np.float32)
        top = top_left + fx * (buffer[index + 1] - top_left)
        index += stride
        bottom_left = buffer[index].astype(np.float32)
        bottom = bottom_left + fx * (buffer[index + 1] - bottom_left)
        return top + fy * (bottom - top)

    def sample(self, surface, u, v, footprint):
        """Grey values at (u, v) m on `surface`, filtered over `footprint` m (trilinear mip)."""
        surface = np.asarray(surface, np.int64)
        base_keys = surface * self.MAX_LEVELS
        top_level = self.level_counts[surface] - 1
        texels = np.maximum(footprint * self.scale_flat[base_keys], 1e-6)
        level = np.minimum(np.maximum(np.log2(texels), 0.0), top_level)
        low = level.astype(np.int64)
        fraction = (level - low).astype(np.float32)
        value = self._bilinear(base_keys + low, u, v)
        blend = np.nonzero(fraction > 0)[0]
        if len(blend):
            high = np.minimum(low[blend] + 1, top_level[blend])
            value_high = self._bilinear(base_keys[blend] + high, u[blend], v[blend])
            value[blend] += fraction[blend] * (value_high - value[blend])
        return value
