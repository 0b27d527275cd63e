#!/usr/bin/env python3
"""Writes a bag's camera images as an EuRoC ASL cam0 folder (data.csv + data/<ns>.png), the input
of feature_tracker_stats:  bag_to_asl_images.py BAG OUT_DIR [--topic /cam0/image_raw] [--max N]"""
import argparse
import os

import cv2
import numpy as np
import rosbag


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag")
    parser.add_argument("out_dir")
    parser.add_argument("--topic", default="/cam0/image_raw")
    parser.add_argument("--max", type=int, help="at most this many images")
    args = parser.parse_args()
    os.makedirs(os.path.join(args.out_dir, "data"), exist_ok=True)
    count = 0
    with rosbag.Bag(args.bag) as bag, open(os.path.join(args.out_dir, "data.csv"), "w") as csv:
        csv.write("#timestamp [ns],filename\n")
        for _, message, _ in bag.read_messages(topics=[args.topic]):
            if message.encoding != "mono8":
                raise SystemExit(f"{args.bag}: image encoding {message.encoding}, need mono8")
            image = np.frombuffer(message.data, np.uint8).reshape(message.height, message.step)
            stamp = message.header.stamp.to_nsec()
            cv2.imwrite(os.path.join(args.out_dir, "data", f"{stamp}.png"),
                        image[:, :message.width])
            csv.write(f"{stamp},{stamp}.png\n")
            count += 1
            if args.max and count >= args.max:
                break
    print(f"{count} images -> {args.out_dir}")


if __name__ == "__main__":
    main()
