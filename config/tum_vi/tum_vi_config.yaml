%YAML:1.0

# --- topics and output ---
imu_topic: "/imu0"
image_topic: "/cam0/image_raw"
output_path: "/tmp/vins_output/"  # created when missing; vins_result_no_loop.csv etc. go here

# --- camera: TUM VI cam0 (512x512, 20 Hz, ~190 deg fisheye), equidistant (Kannala-Brandt) model
# from the published TUM VI calibration (camchain cam0: intrinsics fu fv cu cv, equidistant
# distortion k1..k4 = projection_parameters k2..k5 below).
model_type: KANNALA_BRANDT
camera_name: camera
image_width: 512
image_height: 512
projection_parameters:
   k2: 0.0034823894022493434
   k3: 0.0007150348452162257
   k4: -0.0020532361418706202
   k5: 0.00020293673591811182
   mu: 190.97847715128717
   mv: 190.9733070521226
   u0: 254.93170605935475
   v0: 256.8974428996504

# --- camera-IMU extrinsic ---
# estimate_extrinsic: 0 = the values below are exact and kept fixed;
#                     1 = the values below are an initial guess, refined online;
#                     2 = unknown: the rotation is calibrated at start-up (rotate the sensor), the
#                         matrices below are then ignored.
estimate_extrinsic: 0
# R_bc: rotation from the camera frame to the IMU (body) frame, imu^R_cam (TUM VI T_i_c0)
extrinsicRotation: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [-0.9995250378696743, 0.029615343885863205, -0.008522328211654736,
          0.0075019185074052044, -0.03439736061393144, -0.9993800792498829,
          -0.02989013031643309, -0.998969345370175, 0.03415885127385616]
# t_bc: camera origin in the IMU (body) frame, imu^T_cam
extrinsicTranslation: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [0.04727988224914392, -0.047443232143367084, -0.0681999605066297]

# --- feature tracker ---
max_cnt: 150            # most features tracked per image
min_dist: 25            # least distance between two features (px)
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
# acc_n / gyr_n are each mid-point endpoint's noise, i.e. densities times sqrt(2 * 200 Hz);
# acc_w / gyr_w bias random walks times sqrt(200 Hz) (see config/euroc/euroc_config.yaml). TUM
# VI's Bosch BMI160 (imu0 calibration): accelerometer 0.0028 m/s^2/sqrt(Hz), gyroscope 0.00016
# rad/s/sqrt(Hz), bias random walks 0.00086 m/s^3/sqrt(Hz) and 0.000022 rad/s^2/sqrt(Hz): 0.056,
# 0.0032, 0.012, 3.1e-4; the white noise inflated 1.4x / 1.2x for unmodelled effects as for EuRoC.
acc_n: 0.08          # accelerometer white noise, per mid-point endpoint (m/s^2)
gyr_n: 0.004         # gyroscope white noise, per mid-point endpoint (rad/s)
acc_w: 0.012         # accelerometer bias random walk (m/s^3, see above)
gyr_w: 3.1e-4        # gyroscope bias random walk (rad/s^2, see above)
g_norm: 9.80766      # local gravity magnitude in Munich (m/s^2)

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
