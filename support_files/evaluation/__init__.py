"""Trajectory evaluation for the VINS-Mono reimplementation.

Reads estimator output and ground truth in the formats the project produces or consumes
(vins_result CSV, TUM text, EuRoC state_groundtruth CSV, rosbag Odometry topics), associates them
by timestamp and scores them with evo's metrics. The one alignment evo lacks, the 4-DOF
(yaw + translation) alignment that suits visual-inertial odometry, lives in `alignment`.
"""
