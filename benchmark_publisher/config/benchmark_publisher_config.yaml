%YAML:1.0

# How the ground truth is brought into the estimator's world frame.
# 0: yaw + translation (the estimator's world is gravity aligned, so roll/pitch errors stay
#    visible); 1: full 6-DOF rotation + translation.
align_full_6dof: 0
# Matched poses (estimate, ground truth) averaged into the alignment before publishing starts.
alignment_pose_count: 10
# Max. distance in s from an odometry stamp to the nearest ground-truth sample (EuRoC: 200 Hz).
time_tolerance: 0.05
