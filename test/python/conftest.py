"""Shared setup of the simulator's tests: import path and the real-data folder."""
import os
import sys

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
