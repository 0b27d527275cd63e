#!/usr/bin/env python3
"""Keyframes with exact 3-D points for evaluating the pose graph's loop detection.

From a bag made by simulate_euroc.py (its folder holds sim_info.json), every STEP-th cam0 image
is written as <stamp_ns>.png next to <stamp_ns>.txt: the true body pose (R_wb row-major, p_wb,
point count) and per line one window point "u v X Y Z" (150 Shi-Tomasi corners, min distance
30 px, as the tracker; X from the simulator's exact depth). extrinsic.txt holds R_bc, t_bc.
Read by pose_graph_evaluate_loop_detection.

usage: make_loop_frames.py <bag folder> <output folder> [--step 10]
"""
import argparse
import json
import os
import sys

import cv2
import numpy as np
import rosbag

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from vins_sim.simulation import SimulationOptions, prepare  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bag_folder")
    parser.add_argument("output")
    parser.add_argument("--step", type=int, default=10, help="keep every STEP-th image")
    args = parser.parse_args()

    info = json.load(open(os.path.join(args.bag_folder, "sim_info.json")))
    options = dict(info["options"], output_dir=os.path.join(args.output, "unused"))
    simulation = prepare(SimulationOptions(**options), log=lambda *_: None)
    R_bc = simulation.rig.rotation_body_camera
    t_bc = simulation.rig.translation_body_camera
    os.makedirs(args.output, exist_ok=True)
    with open(os.path.join(args.output, "extrinsic.txt"), "w") as out:
        out.write(" ".join("%.12f" % v for v in list(R_bc.ravel()) + list(t_bc)) + "\n")

    bag_name = options.get("bag_name") or os.path.basename(os.path.normpath(args.bag_folder)) + ".bag"
    written = 0
    with rosbag.Bag(os.path.join(args.bag_folder, bag_name)) as bag:
        for count, (_, msg, _) in enumerate(bag.read_messages(topics=["/cam0/image_raw"])):
            if count % args.step:
                continue
            stamp = msg.header.stamp.to_nsec()
            index = int(np.argmin(np.abs(simulation.camera_stamps_ns - stamp)))
            if abs(int(simulation.camera_stamps_ns[index]) - stamp) > 1000000:
                raise SystemExit("image %d has no simulated camera pose" % stamp)
            image = np.frombuffer(msg.data, dtype=np.uint8).reshape(msg.height, msg.width)
            R_wc = simulation.camera_rotations[index]
            p_wc = simulation.camera_positions[index]
            corners = cv2.goodFeaturesToTrack(image, 150, 0.01, 30)
            corners = np.zeros((0, 2)) if corners is None else corners.reshape(-1, 2)
            depth, _ = simulation.renderer.depth_at_pixels(R_wc, p_wc, corners)
            normalized = simulation.rig.camera.pixel_to_normalized(corners)
            rows = []
            for (u, v), (x, y), z in zip(corners, normalized, depth):
                if np.isfinite(z) and z > 0:
                    X = R_wc @ np.array([x * z, y * z, z]) + p_wc
                    rows.append("%.3f %.3f %.6f %.6f %.6f" % (u, v, X[0], X[1], X[2]))
            R_wb = R_wc @ R_bc.T
            p_wb = p_wc - R_wb @ t_bc
            cv2.imwrite(os.path.join(args.output, "%d.png" % stamp), image)
            with open(os.path.join(args.output, "%d.txt" % stamp), "w") as out:
                out.write(" ".join("%.9f" % v for v in list(R_wb.ravel()) + list(p_wb)))
                out.write(" %d\n" % len(rows))
                out.write("".join(row + "\n" for row in rows))
            written += 1
    print("[make_loop_frames] %d keyframes written to %s" % (written, args.output))


if __name__ == "__main__":
    main()
