#!/usr/bin/env python3
"""Simulate a EuRoC-format dataset: see support_files/vins_sim/README.md.

Run with Debian's python3 or the project venv (.venv/bin/python): both see rosbag and cv2.
"""
import os
import sys

# One BLAS thread per process: the renderer forks workers and needs no threaded BLAS.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from vins_sim.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
