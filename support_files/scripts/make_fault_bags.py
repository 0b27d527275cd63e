#!/usr/bin/env python3
"""Writes one faulty bag per fault class from a clean EuRoC-format bag
(support_files/fault_injection/faults.py), plus faults.json describing each fault.

    make_fault_bags.py --bag data/ci/ci_20s.bag --out data/faults --fault-at 8 [--only NAME ...]
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import rosbag  # noqa: E402

from fault_injection import faults  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bag", required=True, help="clean EuRoC-format bag")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--fault-at", type=float, default=15.0,
                        help="fault start, s after the first image (default 15)")
    parser.add_argument("--only", nargs="*", help="fault names to write (default all)")
    parser.add_argument("--extended", action="store_true",
                        help="also the harder variants (faults.extended_faults)")
    args = parser.parse_args(argv)

    with rosbag.Bag(args.bag) as bag:
        messages = [(topic, msg, t) for topic, msg, t in bag.read_messages()]
    first_image = min(m[1].header.stamp.to_sec() for m in messages if m[0] == faults.IMAGE_TOPIC)
    t0 = first_image + args.fault_at
    os.makedirs(args.out, exist_ok=True)
    described = []
    classes = faults.all_faults(messages, t0)
    if args.extended:
        classes += faults.extended_faults(messages, t0)
    for faulty, fault in classes:
        if args.only and fault.name not in args.only:
            continue
        path = os.path.join(args.out, fault.name + ".bag")
        with rosbag.Bag(path + ".partial", "w") as out:
            for topic, msg, record_time in faulty:
                out.write(topic, msg, record_time)
        os.replace(path + ".partial", path)
        entry = fault.as_json()
        entry["bag"] = os.path.basename(path)
        entry["bag_start"] = first_image
        described.append(entry)
        print("%-26s %s" % (fault.name, fault.description))
    with open(os.path.join(args.out, "faults.json"), "w") as stream:
        json.dump({"clean_bag": os.path.abspath(args.bag), "faults": described}, stream, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
