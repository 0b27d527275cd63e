#!/usr/bin/env python3
"""NEES of the estimator's covariance against ground truth (body velocity, tilt):

  .venv/bin/python support_files/scripts/measure_covariance_consistency.py \
      --result out/vins_result_no_loop.csv --covariance out/covariance.csv \
      --ground-truth bag_folder/mav0/state_groundtruth_estimate0/data.csv [--skip-s 2] [--json F]

The result and covariance come from `vins_offline <config> <bag> --output-dir out
--covariance-log out/covariance.csv`. A consistent covariance gives a mean NEES per dof of 1
(support_files/evaluation/consistency.py)."""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from evaluation.consistency import consistency, read_covariance_log, read_states  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--result", required=True, help="vins_result_no_loop.csv")
    parser.add_argument("--covariance", required=True, help="the runner's --covariance-log")
    parser.add_argument("--ground-truth", required=True, help="EuRoC state ground truth csv")
    parser.add_argument("--skip-s", type=float, default=0.0,
                        help="seconds of output skipped after the first pose")
    parser.add_argument("--json", help="write the summary there too")
    args = parser.parse_args(argv)
    report = consistency(read_states(args.result), read_covariance_log(args.covariance),
                         read_states(args.ground_truth), args.skip_s)
    for name, s in report.items():
        print("%-14s frames %4d  mean NEES/dof %.2f  median %.2f  in 95%% interval %.0f %%"
              % (name, s["frames"], s["mean_nees_per_dof"], s["median_nees_per_dof"],
                 100 * s["fraction_in_95_interval"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(report, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
