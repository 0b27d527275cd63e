#!/usr/bin/env python3
"""Runs the estimator offline (vins_offline, deterministic) on a clean bag and on one faulty bag
per fault class (make_fault_bags.py), and prints one line per fault: resets, finite poses, the
largest output step beyond the true motion, the longest output pause, and the post-fault ATE
against the clean run's (support_files/fault_injection/report.py).

    fault_suite.py --bag data/ci/ci_20s.bag --gt data/ci/groundtruth.tum --work /tmp/faults \
        [--fault-at 8] [--only NAME ...] [--extended] [--json out.json]
The launch-file version of the same suite is the rostest vins_estimator/test/fault_suite.test.
"""
import argparse
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "support_files"))

from fault_injection import report  # noqa: E402

RESETS = re.compile(r"failure resets: (\d+); input resets \([^)]*\): (\d+)")


def run_offline(exe, config, bag, out_dir):
    os.makedirs(out_dir, exist_ok=True)
    result = subprocess.run([exe, config, bag, "--output-dir", out_dir, "--progress", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            universal_newlines=True)
    with open(os.path.join(out_dir, "vins_offline.log"), "w") as log:
        log.write(result.stdout)
    match = RESETS.search(result.stdout)
    resets = int(match.group(1)) + int(match.group(2)) if match else None
    return result.returncode, resets, os.path.join(out_dir, "vins_result_no_loop.csv")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bag", required=True)
    parser.add_argument("--gt", required=True, help="ground truth (TUM) of the clean bag")
    parser.add_argument("--work", required=True, help="folder for faulty bags and outputs")
    parser.add_argument("--fault-at", type=float, default=15.0)
    parser.add_argument("--config", default=os.path.join(REPO, "config/euroc/euroc_config.yaml"))
    parser.add_argument("--exe", default=os.path.join(REPO, ".ws/devel/lib/vins_estimator/vins_offline"))
    parser.add_argument("--only", nargs="*")
    parser.add_argument("--extended", action="store_true", help="also the harder variants")
    parser.add_argument("--json")
    args = parser.parse_args(argv)

    bag_dir = os.path.join(args.work, "bags")
    if not os.path.isfile(os.path.join(bag_dir, "faults.json")):
        subprocess.run([sys.executable, os.path.join(HERE, "make_fault_bags.py"), "--bag", args.bag,
                        "--out", bag_dir, "--fault-at", str(args.fault_at)]
                       + (["--extended"] if args.extended else []), check=True)
    with open(os.path.join(bag_dir, "faults.json")) as stream:
        described = json.load(stream)["faults"]
    _, clean_resets, clean_csv = run_offline(args.exe, args.config, args.bag,
                                             os.path.join(args.work, "out", "clean"))
    rows = []
    for fault in described:
        if args.only and fault["name"] not in args.only:
            continue
        code, resets, csv = run_offline(args.exe, args.config, os.path.join(bag_dir, fault["bag"]),
                                        os.path.join(args.work, "out", fault["name"]))
        row = report.score(fault, csv, args.gt, clean_csv)
        row["resets"] = resets if code == 0 else "exit %d" % code
        rows.append(row)
        print(report.format_table([row]).splitlines()[-1], flush=True)
    print()
    print("clean run: %s resets" % clean_resets)
    print(report.format_table(rows))
    if args.json:
        with open(args.json, "w") as stream:
            json.dump(rows, stream, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
