%YAML:1.0

# --- topics and output ---
imu_topic: "/imu0"
image_topic: "/cam0/image_raw"
output_path: "/tmp/vins_output/"  # created when missing; vins_result_no_loop.csv etc. go here

# --- camera: an omnidirectional (MEI unified model) camera, 752x480 at 20 Hz with xi = 1 (a
# wide-angle lens calibrated as in camodocal's omnidirectional model): ~170 deg across the
# image width, ~190 deg across the diagonal (rays beyond 90 deg reach the corners).
model_type: MEI
camera_name: camera
image_width: 752
image_height: 480
mirror_parameters:
   xi: 1.0
distortion_parameters:
   k1: -0.08
   k2: 0.015
   p1: 4.0e-04
   p2: -2.0e-04
projection_parameters:
   gamma1: 400.0
   gamma2: 400.5
   u0: 376.2
   v0: 240.4

# --- camera-IMU extrinsic ---
# estimate_extrinsic: 0 = the values below are exact and kept fixed;
#                     1 = the values below are an initial guess, refined online;
#                     2 = unknown: the rotation is calibrated at start-up (rotate the sensor), the
#                         matrices below are then ignored.
estimate_extrinsic: 0
# R_bc: rotation from the camera frame to the IMU (body) frame, imu^R_cam (mounted like EuRoC cam0)
extrinsicRotation: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [0.0148655429818, -0.999880929698, 0.00414029679422,
          0.999557249008, 0.0149672133247, 0.025715529948,
          -0.0257744366974, 0.00375618835797, 0.999660727178]
# t_bc: camera origin in the IMU (body) frame, imu^T_cam
extrinsicTranslation: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [-0.0216401454975, -0.064676986768, 0.00981073058949]

# --- feature tracker ---
max_cnt: 150            # most features tracked per image
min_dist: 30            # least distance between two features (px)
freq: 10                # rate (Hz) at which features are published; 0 = every image. Keep >= 10 Hz
                        # (the camera runs at 20 Hz)
track_every_image: 0    # 0 = images not published are skipped while the motion is slow (< 40 px
                        # per published interval); 1 = track every image (the original's way)
F_threshold: 1.0        # fundamental-matrix RANSAC threshold (px at a virtual focal length)
show_track: 1           # publish /feature_tracker/feature_img with the tracks drawn
equalize: 1             # CLAHE histogram equalization (helps dark or washed-out images)
fisheye: 1              # 1 = mask the rim: <vins_folder>/config/fisheye_mask.jpg if present, else a
                        # mask generated from the camera model (rays within 70 deg of the axis)

# --- sliding-window optimization ---
max_solver_time: 0.04   # time budget of one window solve (s)
max_num_iterations: 8   # iteration budget of one window solve
window_solver: "schur_dogleg"  # "ceres" = Ceres DENSE_SCHUR + DOGLEG (the original's; slower)
keyframe_parallax: 10.0 # mean rotation-compensated parallax (px at the virtual 460 px focal length)
                        # that makes a keyframe

# --- IMU noise, in the original VINS-Mono's convention (vins_estimator/include/vins_estimator/imu_noise.h):
# mid-point endpoint noise (densities times sqrt(2 * 200 Hz)) and bias random walks times
# sqrt(200 Hz); the EuRoC ADIS16448 figures of config/euroc/euroc_config.yaml (the camera is mounted like EuRoC cam0).
acc_n: 0.08          # accelerometer white noise, per mid-point endpoint (m/s^2)
gyr_n: 0.004         # gyroscope white noise, per mid-point endpoint (rad/s)
acc_w: 0.042         # accelerometer bias random walk (m/s^3)
gyr_w: 2.7e-4        # gyroscope bias random walk (rad/s^2)
g_norm: 9.81007      # local gravity magnitude (m/s^2)

# --- loop closure (pose_graph) ---
loop_closure: 1                    # 1 = detect loops and optimize the 4-DOF pose graph
load_previous_pose_graph: 0        # 1 = load the pose graph saved in pose_graph_save_path at start
fast_relocalization: 0             # 1 = feed loop matches back to the estimator (relocalization)
pose_graph_save_path: "/tmp/vins_output/pose_graph/" # where the pose graph is saved and loaded

# --- camera-IMU time offset ---
estimate_td: 0                      # 1 = estimate the time offset online
td: 0.0                             # initial offset (s): image stamp + td = image time on the IMU clock

# --- rolling shutter ---
rolling_shutter: 0                  # 0 = global shutter, 1 = rolling shutter
rolling_shutter_tr: 0               # read-out time of one frame (s), from the data sheet

# --- visualization ---
save_image: 1                   # keep keyframe images in the pose graph (for match images)
visualize_imu_forward: 0        # 1 = publish the IMU-rate propagated pose for low latency
visualize_camera_size: 0.4      # size of the camera marker in rviz
