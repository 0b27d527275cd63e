#!/usr/bin/env python3
"""Rewrites the /imu0 messages of a simulated bag with an IMU synthesized again from the same
trajectory, with other noise settings; images and everything else are copied unchanged. Used to
tell the IMU's share of an error from the images' (docs/benchmarks.md, MH_01_easy analysis).

    resynthesize_bag_imu.py --trajectory ../shared/data/euroc_gt/MH_01_easy.txt \\
        --bag data/MH_01_easy/MH_01_easy.bag --out /tmp/mh01_perfect.bag \\
        --white-scale 0 --gyro-walk-scale 0 --accel-walk-scale 0 --zero-bias

With all scales 1 and the bag's seed the output equals the input (same random streams).
Run with the project venv (.venv/bin/python) or Debian's python3: both see rosbag."""
import argparse
import dataclasses
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import numpy as np  # noqa: E402
import rosbag  # noqa: E402

from vins_sim import simulation  # noqa: E402
from vins_sim.imu_synthesis import synthesize_imu  # noqa: E402
from vins_sim.sensor_config import ImuNoise  # noqa: E402


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--trajectory", required=True, help="the ground truth the bag was made from")
    parser.add_argument("--bag", required=True, help="input bag (made by simulate_euroc.py)")
    parser.add_argument("--out", required=True, help="output bag")
    parser.add_argument("--seed", type=int, default=1, help="the bag's simulation seed")
    parser.add_argument("--imu-topic", default="/imu0")
    parser.add_argument("--white-scale", type=float, default=1.0,
                        help="scale of the white noise densities")
    parser.add_argument("--gyro-walk-scale", type=float, default=1.0)
    parser.add_argument("--accel-walk-scale", type=float, default=1.0)
    parser.add_argument("--zero-bias", action="store_true", help="start both biases at zero")
    return parser.parse_args()


def main():
    args = parse_args()
    options = simulation.SimulationOptions(output_dir=os.path.dirname(os.path.abspath(args.out)),
                                           trajectory_path=args.trajectory, seed=args.seed)
    _, trajectory, begin_ns, end_ns = simulation._poses_and_trajectory(options)
    noise = ImuNoise()
    imu_stamps, _ = simulation._synthetic_timelines(begin_ns, end_ns, noise.rate_hz, 20.0)
    noise = dataclasses.replace(
        noise,
        gyroscope_noise_density=noise.gyroscope_noise_density * args.white_scale,
        accelerometer_noise_density=noise.accelerometer_noise_density * args.white_scale,
        gyroscope_random_walk=noise.gyroscope_random_walk * args.gyro_walk_scale,
        accelerometer_random_walk=noise.accelerometer_random_walk * args.accel_walk_scale)
    # The simulator's random streams, drawn in its order: a zero scale still consumes its draws,
    # so the other noises stay the same as in the input bag.
    bias_rng = np.random.default_rng([args.seed, simulation.STREAM_BIAS])
    gyro_bias = bias_rng.normal(0.0, options.initial_gyro_bias_sigma, 3)
    accel_bias = bias_rng.normal(0.0, options.initial_accel_bias_sigma, 3)
    if args.zero_bias:
        gyro_bias, accel_bias = np.zeros(3), np.zeros(3)
    imu = synthesize_imu(trajectory, imu_stamps, noise,
                         np.random.default_rng([args.seed, simulation.STREAM_IMU]),
                         options.gravity, gyro_bias, accel_bias)
    index = {int(stamp): i for i, stamp in enumerate(imu.stamps_ns)}
    replaced = 0
    with rosbag.Bag(args.bag) as source, rosbag.Bag(args.out, "w") as target:
        for topic, msg, t in source.read_messages():
            if topic == args.imu_topic:
                i = index.get(msg.header.stamp.to_nsec())
                if i is None:
                    sys.exit("IMU stamp %d is not on the trajectory's 200 Hz timeline: was the bag "
                             "made from --trajectory with a synthesized IMU?" % msg.header.stamp.to_nsec())
                w, a = imu.gyro[i], imu.accel[i]
                msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = map(float, w)
                msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z = \
                    map(float, a)
                replaced += 1
            target.write(topic, msg, t)
    print("%s: %d IMU messages re-synthesized" % (args.out, replaced))


if __name__ == "__main__":
    main()
