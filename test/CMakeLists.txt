# Whole-system tests of the repository's tools. Python tests run from the project venv
# (vins_add_pytest, support_files/cmake/vins_testing.cmake).

# EuRoC-format data simulator (support_files/vins_sim).
vins_add_pytest(sim_trajectory_imu python/test_sim_trajectory_imu.py)
vins_add_pytest(sim_rendering python/test_sim_rendering.py)
vins_add_pytest(sim_outputs python/test_sim_outputs.py)
vins_add_pytest(sim_wide_cameras python/test_sim_wide_cameras.py)

# The shipped configs and the launch files that name them.
vins_add_pytest(configs python/test_configs.py)
