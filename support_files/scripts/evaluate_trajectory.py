#!/usr/bin/env python3
"""Score an estimated trajectory against ground truth (ATE SE3 / 4-DOF / Sim3, RPE, coverage).

  /work/main/.venv/bin/python support_files/scripts/evaluate_trajectory.py \
      --gt ../shared/data/euroc_gt/V1_02_medium.csv --est output/vins_result_no_loop.csv \
      [--sim3] [--plot out.png] [--json out.json]

The logic lives in support_files/evaluation/ (importable); see its modules for the formats.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from evaluation.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
