"""EuRoC-format visual-inertial data simulator.

Renders 752x480 mono images through the real EuRoC cam0 model (pinhole + radial-tangential) in a
textured, ray-cast room along a smoothed trajectory, synthesizes ADIS16448-like IMU data (or reuses a
real IMU stream), and writes a ROS 1 bag plus an ASL folder exactly like the EuRoC MAV dataset's.

Modules (one concept each):
  camera_model       pinhole + radtan projection / undistortion
  sensor_config      camera and IMU-noise parameters from the repo config or EuRoC sensor.yaml
  trajectory_io      EuRoC ground-truth csv / TUM reading and writing
  smooth_trajectory  C2 (position C4) spline trajectory: pose, velocity, acceleration, body rates
  builtin_trajectory procedural handheld/MAV-like path inside a room
  imu_synthesis      IMU measurement synthesis with white noise and random-walk biases; real IMU csv
  scene              room + boxes geometry and vectorized ray casting
  textures           photo + procedural textures, mip-mapped texture atlas
  renderer           per-pixel ray cache, area-sampled shading, edge supersampling, noise, vignetting
  outputs            ROS bag and ASL folder writers
  simulation         orchestration (timelines, parallel rendering, writing)
  cli                command line of support_files/scripts/simulate_euroc.py
"""

__all__ = [
    "camera_model",
    "sensor_config",
    "trajectory_io",
    "smooth_trajectory",
    "builtin_trajectory",
    "imu_synthesis",
    "scene",
    "textures",
    "renderer",
    "outputs",
    "simulation",
    "cli",
]
