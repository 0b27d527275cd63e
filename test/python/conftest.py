"""Shared setup of the simulator's tests: import path and the real-data folder."""
import os
import sys

import numpy as np
import pytest

# realpath: the workspace reaches the checkout through a symlink, shared/ sits beside the checkout.
REPO_DIR = os.path.realpath(os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", ".."))
sys.path.insert(0, os.path.join(REPO_DIR, "support_files"))
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

# Same default as the CMake cache variable VINS_SHARED_DATA_DIR (the repo's ../shared/data).
SHARED_DATA_DIR = os.environ.get("VINS_SHARED_DATA_DIR",
                                 os.path.join(REPO_DIR, "..", "shared", "data"))


def shared_data(relative_path):
    """Path inside the shared EuRoC data; skips the test when it is missing."""
    path = os.path.join(SHARED_DATA_DIR, relative_path)
    if not os.path.exists(path):
        pytest.skip(f"shared EuRoC data missing: {path}")
    return path


def figure(what, value, threshold):
    print(f"  figure: {what} = {value} (threshold {threshold})")


def checkerboard_renderer(camera, square=0.1, texel=0.0025):
    """Room 6 x 6 x 3 m whose +x wall is a checkerboard of `square` m (corners at multiples of
    `square` from the room's corner), every other surface flat grey, seen through `camera`."""
    from vins_sim.renderer import Renderer, RenderSettings
    from vins_sim.scene import Scene
    from vins_sim.textures import MipAtlas
    scene = Scene(np.array([-3.0, -3.0, 0.0]), np.array([3.0, 3.0, 3.0]))
    images = []
    for surface in scene.surfaces:
        if surface.name == "wall_x_max":
            cols, rows = int(round(surface.width / texel)), int(round(surface.height / texel))
            u = (np.arange(cols) + 0.5) * texel
            v = (np.arange(rows) + 0.5) * texel
            board = ((u[None, :] // square).astype(int) + (v[:, None] // square).astype(int)) % 2
            images.append((40 + 170 * board).astype(np.uint8))
        else:
            images.append(np.full((4, 4), 128, np.uint8))
    atlas = MipAtlas(images, [(s.width, s.height) for s in scene.surfaces])
    return Renderer(camera, scene, atlas, RenderSettings(pixel_noise_sigma=2.0))
