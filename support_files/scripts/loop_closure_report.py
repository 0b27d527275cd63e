#!/usr/bin/env python3
"""Loop closure per sequence: runs pose_graph_offline on each bag (map saved next to the CSVs) and
reports loops accepted, wrong loops (relative pose of the two keyframes against the ground truth's:
> 0.3 m or > 3 deg), ATE of the VIO (vins_result_no_loop.csv) against the loop-closed keyframes
(vins_result_loop.csv), and the pose graph's CPU (loop detection + optimizations) per bag-second.

    .venv/bin/python support_files/scripts/loop_closure_report.py \
        --runner .ws/devel/lib/pose_graph/pose_graph_offline --config config/euroc/euroc_config.yaml \
        --work /tmp/loops /work/bags/MH_01_easy /work/bags/V1_01_easy ...

Each sequence folder holds <folder name>.bag and groundtruth.tum (simulate_euroc.py's layout).
--reuse scores existing outputs in --work without running again. Prints a markdown table and one
JSON line per sequence.
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from evaluation.pose_graph_runs import (PoseGraphRunError, ate, check_loops,  # noqa: E402
                                        parse_run_summary, read_map_keyframes,
                                        run_pose_graph_offline)
from evaluation.trajectory_io import read_trajectory  # noqa: E402


def score_sequence(args, folder):
    name = os.path.basename(os.path.normpath(folder))
    bag = os.path.join(folder, name + ".bag")
    ground_truth = read_trajectory(os.path.join(folder, "groundtruth.tum"))
    output = os.path.join(args.work, name)
    map_folder = os.path.join(output, "map")
    log_path = os.path.join(output, "pose_graph_offline.log")
    if args.reuse and os.path.exists(log_path):
        with open(log_path) as log:
            stdout = log.read()
    else:
        os.makedirs(output, exist_ok=True)
        stdout, _ = run_pose_graph_offline(args.runner, args.config, bag, output,
                                           save_map=map_folder)
    summary = parse_run_summary(stdout)
    keyframes = read_map_keyframes(map_folder)
    checks = check_loops(keyframes, [ground_truth])
    vio_se3, vio_4dof, _ = ate(ground_truth,
                               read_trajectory(os.path.join(output, "vins_result_no_loop.csv")))
    loop_se3, loop_4dof, matched = ate(ground_truth,
                                       read_trajectory(os.path.join(output,
                                                                    "vins_result_loop.csv")))
    errors = [c.translation_error for c in checks]
    return {
        "sequence": name,
        "keyframes": len(keyframes),
        "candidates": summary["candidates"],
        "loops": len(checks),
        "wrong_loops": sum(c.wrong for c in checks),
        "loop_error_median_m": float(np.median(errors)) if errors else None,
        "loop_error_max_m": float(np.max(errors)) if errors else None,
        "ate_vio_se3": vio_se3, "ate_vio_4dof": vio_4dof,
        "ate_loop_se3": loop_se3, "ate_loop_4dof": loop_4dof, "loop_poses": matched,
        "pose_graph_cpu_per_bag_s": summary["pose_graph_cpu_s"] / summary["bag_s"],
        "total_cpu_per_bag_s": summary["cpu_s"] / summary["bag_s"],
        "wrong": [vars(c) for c in checks if c.wrong],
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runner", required=True, help="pose_graph_offline executable")
    parser.add_argument("--config", required=True)
    parser.add_argument("--work", required=True, help="output folder (one subfolder per bag)")
    parser.add_argument("--reuse", action="store_true", help="score existing outputs")
    parser.add_argument("sequences", nargs="+", help="folders with <name>.bag + groundtruth.tum")
    args = parser.parse_args()
    rows = []
    for folder in args.sequences:
        try:
            rows.append(score_sequence(args, folder))
        except PoseGraphRunError as error:
            print(f"loop_closure_report: {error}", file=sys.stderr)
            return 1
        print(json.dumps(rows[-1]), flush=True)
    print("| sequence | keyframes | loops (wrong) | loop error median / max (m) | ATE VIO SE3 / "
          "4-DOF (m) | ATE loop SE3 / 4-DOF (m) | pose graph CPU-s per bag-s | all CPU-s per bag-s |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        errors = ("-" if r["loop_error_median_m"] is None else
                  f"{r['loop_error_median_m']:.3f} / {r['loop_error_max_m']:.3f}")
        print(f"| {r['sequence']} | {r['keyframes']} | {r['loops']} ({r['wrong_loops']}) | "
              f"{errors} | {r['ate_vio_se3']:.3f} / {r['ate_vio_4dof']:.3f} | "
              f"{r['ate_loop_se3']:.3f} / {r['ate_loop_4dof']:.3f} | "
              f"{r['pose_graph_cpu_per_bag_s']:.3f} | {r['total_cpu_per_bag_s']:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
