%YAML:1.0
# VINS config for an omnidirectional (fisheye) camera with the SCARAMUZZA / OCamCalib model: the
# same keys as config/euroc/euroc_config.yaml; the camera block and `fisheye` differ. Features are
# tracked within 70 deg of the axis (the fisheye mask; the normalized plane (x/z, y/z) that carries
# them to the estimator ends at 90 deg); the estimator and pose graph weigh reprojection errors at
# their virtual focal length of 460 px, as for every camera model (neither reads a focal length of
# the camera).

# --- topics and output ---
imu_topic: "/imu0"
image_topic: "/cam0/image_raw"
output_path: "/tmp/vins_output/"  # created when missing; vins_result_no_loop.csv etc. go here

# --- camera: SCARAMUZZA (OCamCalib) omnidirectional model, a 190 deg fisheye on 1280x960 ---
# Conventions (camera_model/include/camera_model/scaramuzza_camera.h): pixels are (u, v) = (column,
# row); (x, y) = [ac ad; ae 1]^-1 (u - cx, v - cy); the ray is (x, y, -f(|(x, y)|)) with
# f(rho) = p0 + p1 rho + ... + p4 rho^4 of poly_parameters (p0 < 0); points project through the
# inverse polynomial rho = sum p_i theta^i of inv_poly_parameters (up to 20 coefficients; list as
# many as the toolbox wrote), theta = atan2(-z, |(x, y)|). From OCamCalib's calib_results.txt:
# cx = its yc (column), cy = its xc (row), ac, ad, ae = its c, d, e.
model_type: SCARAMUZZA
camera_name: camera
image_width: 1280
image_height: 960
poly_parameters:
   p0: -2.9029497e+02
   p1: 0.0
   p2: 1.2528045e-03
   p3: -7.3795056e-07
   p4: 2.3313972e-09
inv_poly_parameters:
   p0: 4.5533499220e+02
   p1: 2.9145727158e+02
   p2: 1.5576103063e+01
   p3: 3.3266393439e+01
   p4: 2.3822554939e+01
   p5: 4.2692206597e+00
   p6: 5.2005657768e+00
   p7: 1.0141100013e+01
   p8: 5.5995169257e+00
   p9: 9.8927526986e-01
affine_parameters:
   ac: 1.0012
   ad: 6.0e-04
   ae: -4.5e-04
   cx: 641.2
   cy: 479.6

# --- camera-IMU extrinsic (EuRoC cam0's as a placeholder: put your rig's calibration here, or use
# estimate_extrinsic: 2) ---
# estimate_extrinsic: 0 = the values below are exact and kept fixed;
#                     1 = the values below are an initial guess, refined online;
#                     2 = unknown: the rotation is calibrated at start-up (rotate the sensor), the
#                         matrices below are then ignored.
estimate_extrinsic: 0
# R_bc: rotation from the camera frame to the IMU (body) frame, imu^R_cam (T_BS of cam0)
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
track_every_image: 0    # 0 = images not published are skipped while the motion is slow (< 40 px
                        # per published interval); 1 = track every image (the original's way)
F_threshold: 1.0        # fundamental-matrix RANSAC threshold (px at a virtual focal length)
show_track: 1           # publish /feature_tracker/feature_img with the tracks drawn
equalize: 1             # CLAHE histogram equalization (helps dark or washed-out images)
fisheye: 1              # 1 = mask the rim: <vins_folder>/config/fisheye_mask.jpg if present, else a
                        # mask generated from the camera model (rays within fisheye_mask_angle, default 70 deg, of the axis; the
                        # dark corners outside the lens' image circle are masked with it)

# --- sliding-window optimization ---
max_solver_time: 0.04   # time budget of one window solve (s)
max_num_iterations: 8   # iteration budget of one window solve
window_solver: "schur_dogleg"  # "ceres" = Ceres DENSE_SCHUR + DOGLEG (the original's; slower)
keyframe_parallax: 10.0 # mean rotation-compensated parallax (px) that makes a keyframe

# --- IMU noise, in the original VINS-Mono's convention (vins_estimator/include/vins_estimator/imu_noise.h):
# acc_n / gyr_n are the noise standard deviations of each of a mid-point step's two samples, which
# matches a sample stream of acc_n / sqrt(2) per sample (ADIS16448 datasheet density *
# sqrt(2 * 200 Hz) = 0.040 m/s^2 / 0.0034 rad/s, inflated ~2x / 1.2x for unmodelled effects); the biases take a
# random-walk step of standard deviation acc_w * dt / gyr_w * dt per sample, so a datasheet bias
# random walk sigma (m/s^3/sqrt(Hz)) is acc_w = sigma * sqrt(IMU rate). EuRoC imu0/sensor.yaml:
# 3.0e-3 * sqrt(200) = 0.042 and 1.9393e-5 * sqrt(200) = 2.7e-4 (the original's 4e-5 / 2e-6 hold
# the biases nearly constant; with them a slowly wandering accelerometer bias shows as drift:
# MH_01_easy 0.088 m against 0.055 m, docs/benchmarks.md).
acc_n: 0.08          # accelerometer white noise, per mid-point endpoint (m/s^2)
gyr_n: 0.004         # gyroscope white noise, per mid-point endpoint (rad/s)
acc_w: 0.042         # accelerometer bias random walk (m/s^3, see above)
gyr_w: 2.7e-4        # gyroscope bias random walk (rad/s^2, see above)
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
