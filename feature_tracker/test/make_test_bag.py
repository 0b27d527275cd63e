#!/usr/bin/python3
"""Writes the feature_tracker rostest bag from the real EuRoC V1_01 cam0 images.

The bag plays the images at their 20 Hz rate; header stamps jump forward by JUMP_S at image
JUMP_INDEX (the record time does not, so playback has no pause), and a few bad messages are mixed
in: a 16-bit image (unsupported encoding), a wrong-size image and a truncated image. Images
UC1_FIRST_INDEX .. UC1_LAST_INDEX - 1 are labelled 8UC1 (as some camera drivers do) instead of
mono8: the tracker must treat them as grey images.
Usage: make_test_bag.py <output.bag> [<cam0 folder>]
"""
import csv
import os
import sys

import cv2
import rosbag
import rospy
from sensor_msgs.msg import Image

TOPIC = "/cam0/image_raw"
JUMP_INDEX = 60
JUMP_S = 3.0
BAD_ENCODING_INDEX = 20   # inserted before this image
WRONG_SIZE_INDEX = 30
TRUNCATED_INDEX = 40
UC1_FIRST_INDEX = 45
UC1_LAST_INDEX = 55


def default_cam0_dir():
    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
    data = os.environ.get("VINS_SHARED_DATA_DIR", os.path.join(os.path.dirname(repo), "shared", "data"))
    return os.path.join(data, "euroc_v101_micro", "mav0", "cam0")


def image_msg(array, stamp, encoding="mono8", seq=0):
    msg = Image()
    msg.header.stamp = stamp
    msg.header.seq = seq
    msg.header.frame_id = "cam0"
    msg.height, msg.width = array.shape[:2]
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = array.strides[0]
    msg.data = array.tobytes()
    return msg


def read_image_list(cam0_dir):
    with open(os.path.join(cam0_dir, "data.csv")) as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    return [(int(r[0]), os.path.join(cam0_dir, "data", r[1].strip())) for r in rows]


def write_test_bag(bag_path, cam0_dir):
    """Returns a dict describing what was written (stamps in s, for the test's checks)."""
    images = read_image_list(cam0_dir)
    if not images:
        raise RuntimeError("no images listed in " + cam0_dir)
    record_start = rospy.Time(100.0)
    period = 0.05
    info = {"stamps": [], "jump_index": JUMP_INDEX, "jump_s": JUMP_S, "count": len(images)}
    with rosbag.Bag(bag_path, "w") as bag:
        for k, (stamp_ns, path) in enumerate(images):
            grey = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
            if grey is None:
                raise RuntimeError("cannot read " + path)
            shift_ns = int(JUMP_S * 1e9) if k >= JUMP_INDEX else 0
            stamp = rospy.Time(nsecs=stamp_ns + shift_ns)
            record = record_start + rospy.Duration(period * k)
            half_step = rospy.Duration(period / 2)
            if k == BAD_ENCODING_INDEX:
                bad = image_msg((grey.astype("uint16") * 256), stamp - half_step, "mono16")
                bag.write(TOPIC, bad, record - half_step)
            if k == WRONG_SIZE_INDEX:
                small = cv2.resize(grey, (376, 240))
                bag.write(TOPIC, image_msg(small, stamp - half_step), record - half_step)
            if k == TRUNCATED_INDEX:
                truncated = image_msg(grey, stamp - half_step)
                truncated.data = truncated.data[:1000]
                bag.write(TOPIC, truncated, record - half_step)
            encoding = "8UC1" if UC1_FIRST_INDEX <= k < UC1_LAST_INDEX else "mono8"
            bag.write(TOPIC, image_msg(grey, stamp, encoding, seq=k), record)
            info["stamps"].append(stamp.to_sec())
    return info


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    written = write_test_bag(sys.argv[1], sys.argv[2] if len(sys.argv) > 2 else default_cam0_dir())
    print("wrote %d images to %s" % (written["count"], sys.argv[1]))
