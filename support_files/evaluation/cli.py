"""Command line of support_files/scripts/evaluate_trajectory.py."""
import argparse
import json
import math
import sys

from .metrics import EvaluationError, EvaluationOptions, evaluate
from .trajectory_io import FORMATS, TrajectoryReadError, read_trajectory

EXIT_OK = 0
EXIT_EVALUATION_FAILED = 1
EXIT_BAD_INPUT = 2


def build_parser():
    parser = argparse.ArgumentParser(
        description="Score an estimated trajectory against ground truth: ATE after SE3 and 4-DOF "
                    "(yaw + translation) alignment, optional Sim3, RPE, coverage. The last line of "
                    "the output is one JSON object with all figures.")
    parser.add_argument("--gt", required=True, help="ground truth file (or bag.bag:/topic)")
    parser.add_argument("--est", required=True,
                        help="estimate file, e.g. vins_result_no_loop.csv or run.bag:/vins_estimator/odometry")
    parser.add_argument("--format", choices=FORMATS, default=None,
                        help="format of both inputs (default: detect from extension and content)")
    parser.add_argument("--gt-format", choices=FORMATS, default=None)
    parser.add_argument("--est-format", choices=FORMATS, default=None)
    parser.add_argument("--max-diff", type=float, default=0.01,
                        help="max. time difference for associating poses, s (default 0.01)")
    parser.add_argument("--time-offset", type=float, default=0.0,
                        help="added to the estimate's timestamps before association, s")
    parser.add_argument("--sim3", action="store_true", help="also report ATE after Sim3 alignment")
    parser.add_argument("--rpe-delta", type=float, default=1.0, help="RPE delta (default 1)")
    parser.add_argument("--rpe-unit", choices=("m", "frames"), default="m",
                        help="RPE delta unit: path length in m or a number of poses (default m)")
    parser.add_argument("--coverage-gap", type=float, default=1.0,
                        help="gaps between matched poses longer than this (s) are not covered")
    parser.add_argument("--plot", help="write a PNG: top view + ATE over time")
    parser.add_argument("--json", help="also write the JSON figures to this file")
    return parser


def _json_safe(report):
    """NaN/inf are not JSON: report them as null."""
    return {key: (None if isinstance(value, float) and not math.isfinite(value) else value)
            for key, value in report.items()}


def format_summary(report):
    def metres(key):
        value = report.get(key)
        return "n/a" if value is None else f"{value:.4f} m"

    rpe_unit = "m" if report["rpe_unit"] == "m" else "poses"
    lines = [
        f"matched poses   : {report['matched']} (ground truth {report['gt_poses']}, "
        f"estimate {report['est_poses']})",
        f"duration        : {report['duration']:.2f} s of {report['gt_duration']:.2f} s ground "
        f"truth, coverage {100.0 * report['coverage']:.1f} %",
        f"ATE SE3   RMSE  : {metres('ate_se3_rmse')}",
        f"ATE SE3 first {report['first_seconds']:g} s / rest: {metres('ate_se3_first_rmse')} / "
        f"{metres('ate_se3_rest_rmse')}",
        f"ATE SE3 first / last {report['first_seconds']:g} s / between: "
        f"{metres('ate_se3_first_rmse')} / {metres('ate_se3_last_rmse')} / "
        f"{metres('ate_se3_between_rmse')}",
        f"ATE 4-DOF RMSE  : {metres('ate_4dof_rmse')} (yaw {report['alignment_4dof_yaw_deg']:.2f} deg)",
    ]
    if report.get("ate_sim3_rmse") is not None:
        lines.append(f"ATE Sim3  RMSE  : {metres('ate_sim3_rmse')} (scale {report['sim3_scale']:.5f})")
    rot = report.get("rpe_rot_rmse_deg")
    lines.append(f"RPE per {report['rpe_delta']:g} {rpe_unit}: translation {metres('rpe_trans_rmse')}, "
                 f"rotation {'n/a' if rot is None else f'{rot:.3f} deg'} "
                 f"({report['rpe_pairs']} pairs)")
    return "\n".join(lines)


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        ground_truth = read_trajectory(args.gt, args.gt_format or args.format)
        estimate = read_trajectory(args.est, args.est_format or args.format)
    except TrajectoryReadError as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    for warning in ground_truth.meta["warnings"] + estimate.meta["warnings"]:
        print(f"warning: {warning}", file=sys.stderr)

    options = EvaluationOptions(max_time_difference=args.max_diff,
                                estimate_time_offset=args.time_offset, with_sim3=args.sim3,
                                rpe_delta=args.rpe_delta, rpe_unit=args.rpe_unit,
                                coverage_max_gap=args.coverage_gap)
    try:
        result = evaluate(ground_truth, estimate, options)
    except EvaluationError as error:
        print(f"error: cannot compare {args.est} with {args.gt}: {error}", file=sys.stderr)
        return EXIT_EVALUATION_FAILED

    report = _json_safe(result.report)
    report["gt"] = args.gt
    report["est"] = args.est
    print(format_summary(report))
    if args.plot:
        from .plotting import plot_evaluation  # matplotlib only when a plot is asked for
        try:
            plot_evaluation(result, args.plot, title=f"{args.est} vs {args.gt}")
        except OSError as error:
            print(f"error: cannot write plot {args.plot}: {error}", file=sys.stderr)
            return EXIT_BAD_INPUT
        print(f"plot written to {args.plot}")
    encoded = json.dumps(report, sort_keys=True)
    if args.json:
        try:
            with open(args.json, "w", encoding="utf-8") as stream:
                stream.write(encoded + "\n")
        except OSError as error:
            print(f"error: cannot write {args.json}: {error}", file=sys.stderr)
            return EXIT_BAD_INPUT
    print(encoded)
    return EXIT_OK
