"""Writers of the simulator's outputs in the EuRoC layouts: the ROS 1 bag and the ASL folder.

Bag: /cam0/image_raw (sensor_msgs/Image mono8, frame_id cam0), /imu0 (sensor_msgs/Imu, frame_id
imu4, orientation unknown: orientation_covariance[0] = -1) and the ground truth as
/vicon/firefly_sbx/firefly_sbx (geometry_msgs/TransformStamped, V-style, 100 Hz) or
/leica/position (geometry_msgs/PointStamped, MH-style, 20 Hz); record time = header stamp.
The simulated ground truth is the body (IMU) pose itself, not a marker or prism offset from it.
"""
import os

import numpy as np

from .imu_synthesis import IMU_CSV_HEADER
from .trajectory_io import write_euroc_state, write_tum

IMAGE_TOPIC = "/cam0/image_raw"
IMU_TOPIC = "/imu0"
VICON_TOPIC = "/vicon/firefly_sbx/firefly_sbx"
LEICA_TOPIC = "/leica/position"
GROUND_TRUTH_TOPICS = {"vicon": VICON_TOPIC, "leica": LEICA_TOPIC}
GROUND_TRUTH_RATES_HZ = {"vicon": 100.0, "leica": 20.0}


def _ros_time(stamp_ns):
    import rospy
    stamp_ns = int(stamp_ns)
    return rospy.Time(stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000)


class BagWriter:
    """Streams messages into a bag; callers must write in time order (checked)."""

    def __init__(self, path):
        import rosbag  # Debian's python3-rosbag; imported here so the rest works without ROS
        self._bag = rosbag.Bag(path, "w")
        self.path = path
        self._last_stamp = -1
        self._sequence = {}

    def _header(self, topic, stamp_ns, frame_id):
        from std_msgs.msg import Header
        if stamp_ns < self._last_stamp:
            raise ValueError(f"bag messages out of order: {stamp_ns} after {self._last_stamp}")
        self._last_stamp = stamp_ns
        sequence = self._sequence.get(topic, 0)
        self._sequence[topic] = sequence + 1
        return Header(seq=sequence, stamp=_ros_time(stamp_ns), frame_id=frame_id)

    def write_image(self, stamp_ns, image):
        from sensor_msgs.msg import Image
        height, width = image.shape
        message = Image(header=self._header(IMAGE_TOPIC, stamp_ns, "cam0"), height=height,
                        width=width, encoding="mono8", is_bigendian=0, step=width,
                        data=np.ascontiguousarray(image, dtype=np.uint8).tobytes())
        self._bag.write(IMAGE_TOPIC, message, t=message.header.stamp)

    def write_imu(self, stamp_ns, gyro, accel):
        from geometry_msgs.msg import Quaternion, Vector3
        from sensor_msgs.msg import Imu
        unknown_orientation = [-1.0] + [0.0] * 8
        message = Imu(header=self._header(IMU_TOPIC, stamp_ns, "imu4"),
                      orientation=Quaternion(0.0, 0.0, 0.0, 1.0),
                      orientation_covariance=unknown_orientation,
                      angular_velocity=Vector3(*map(float, gyro)),
                      angular_velocity_covariance=[0.0] * 9,
                      linear_acceleration=Vector3(*map(float, accel)),
                      linear_acceleration_covariance=[0.0] * 9)
        self._bag.write(IMU_TOPIC, message, t=message.header.stamp)

    def write_ground_truth(self, style, stamp_ns, position, quaternion_xyzw):
        from geometry_msgs.msg import (Point, PointStamped, Quaternion, Transform,
                                       TransformStamped, Vector3)
        topic = GROUND_TRUTH_TOPICS[style]
        header = self._header(topic, stamp_ns, "world")
        if style == "vicon":
            message = TransformStamped(
                header=header, child_frame_id="vicon/firefly_sbx/firefly_sbx",
                transform=Transform(translation=Vector3(*map(float, position)),
                                    rotation=Quaternion(*map(float, quaternion_xyzw))))
        else:
            message = PointStamped(header=header, point=Point(*map(float, position)))
        self._bag.write(topic, message, t=header.stamp)

    def close(self):
        self._bag.close()


# The sensor-to-body transform block every sensor.yaml starts with; {t_bs}: 4 rows of 4 numbers.
T_BS_YAML = """# Sensor extrinsics wrt. the body-frame.
T_BS:
  cols: 4
  rows: 4
  data: [{t_bs}]
"""

IDENTITY_T_BS = ",\n         ".join(["1.0, 0.0, 0.0, 0.0", "0.0, 1.0, 0.0, 0.0",
                                      "0.0, 0.0, 1.0, 0.0", "0.0, 0.0, 0.0, 1.0"])

CAMERA_SENSOR_YAML = """%YAML:1.0
# General sensor definitions.
sensor_type: camera
comment: Simulated VI-Sensor cam0 (vins_sim), real EuRoC cam0 calibration

""" + T_BS_YAML + """
# Camera specific definitions.
rate_hz: {rate:g}
resolution: [{width}, {height}]
camera_model: pinhole
intrinsics: [{fx!r}, {fy!r}, {cx!r}, {cy!r}] #fu, fv, cu, cv
distortion_model: radial-tangential
distortion_coefficients: [{k1!r}, {k2!r}, {p1!r}, {p2!r}]
"""

WIDE_CAMERA_SENSOR_YAML = """%YAML:1.0
# General sensor definitions.
sensor_type: camera
comment: Simulated cam0 (vins_sim), {model_type} model of the camera config

""" + T_BS_YAML + """
# Camera specific definitions (Kalibr's names; MEI = omni: xi, gamma1, gamma2, u0, v0).
rate_hz: {rate:g}
resolution: [{width}, {height}]
camera_model: {model}
intrinsics: [{intrinsics}]
distortion_model: {distortion_model}
distortion_coefficients: [{coefficients}]
"""

IMU_SENSOR_YAML = """%YAML:1.0
#Default imu sensor yaml file
sensor_type: imu
comment: {comment}

""" + T_BS_YAML + """rate_hz: {rate:g}

# inertial sensor noise model parameters (static)
gyroscope_noise_density: {gyro_n:.4e}     # [ rad / s / sqrt(Hz) ]   ( gyro "white noise" )
gyroscope_random_walk: {gyro_w:.4e}       # [ rad / s^2 / sqrt(Hz) ] ( gyro bias diffusion )
accelerometer_noise_density: {acc_n:.4e}  # [ m / s^2 / sqrt(Hz) ]   ( accel "white noise" )
accelerometer_random_walk: {acc_w:.4e}    # [ m / s^3 / sqrt(Hz) ].  ( accel bias diffusion )
"""

IDENTITY_SENSOR_YAML = """%YAML:1.0
# General sensor definitions.
sensor_type: visual-inertial
comment: {comment}

""" + T_BS_YAML


class AslWriter:
    """EuRoC ASL folder: mav0/{cam0,imu0,state_groundtruth_estimate0}/ with data.csv files,
    cam0/data/<ns>.png and sensor.yaml files."""

    def __init__(self, root):
        self.mav0 = os.path.join(root, "mav0")
        self.image_dir = os.path.join(self.mav0, "cam0", "data")
        for folder in (self.image_dir, os.path.join(self.mav0, "imu0"),
                       os.path.join(self.mav0, "state_groundtruth_estimate0")):
            os.makedirs(folder, exist_ok=True)
        self._camera_csv = open(os.path.join(self.mav0, "cam0", "data.csv"), "w")
        self._camera_csv.write("#timestamp [ns],filename\n")

    def write_image_png(self, stamp_ns, png_bytes):
        name = f"{int(stamp_ns)}.png"
        with open(os.path.join(self.image_dir, name), "wb") as handle:
            handle.write(png_bytes)
        self._camera_csv.write(f"{int(stamp_ns)},{name}\n")

    def write_imu(self, imu):
        with open(os.path.join(self.mav0, "imu0", "data.csv"), "w") as handle:
            handle.write(IMU_CSV_HEADER + "\n")
            for stamp, w, a in zip(imu.stamps_ns, imu.gyro.tolist(), imu.accel.tolist()):
                # repr of a float is its shortest exact round-trip text
                handle.write(f"{int(stamp)},{w[0]!r},{w[1]!r},{w[2]!r},{a[0]!r},{a[1]!r},{a[2]!r}\n")

    def write_ground_truth(self, stamps_ns, positions, rotations, velocities, gyro_biases,
                           accel_biases):
        write_euroc_state(os.path.join(self.mav0, "state_groundtruth_estimate0", "data.csv"),
                          stamps_ns, positions, rotations, velocities, gyro_biases, accel_biases)

    def write_sensor_yamls(self, rig, imu_noise, imu_comment):
        camera = rig.camera
        transform = np.eye(4)
        transform[:3, :3] = rig.rotation_body_camera
        transform[:3, 3] = rig.translation_body_camera
        rows = [", ".join(repr(float(x)) for x in row) for row in transform]
        with open(os.path.join(self.mav0, "cam0", "sensor.yaml"), "w") as handle:
            if hasattr(camera, "yaml_description"):  # KANNALA_BRANDT, MEI: Kalibr's names
                model, intrinsics, distortion_model, coefficients = camera.yaml_description()
                handle.write(WIDE_CAMERA_SENSOR_YAML.format(
                    t_bs=",\n         ".join(rows), rate=rig.rate_hz, width=camera.width,
                    height=camera.height, model=model, model_type=camera.model_type,
                    intrinsics=", ".join(repr(float(x)) for x in intrinsics),
                    distortion_model=distortion_model,
                    coefficients=", ".join(repr(float(x)) for x in coefficients)))
            else:
                handle.write(CAMERA_SENSOR_YAML.format(
                    t_bs=",\n         ".join(rows), rate=rig.rate_hz, width=camera.width,
                    height=camera.height, fx=float(camera.fx), fy=float(camera.fy),
                    cx=float(camera.cx), cy=float(camera.cy), k1=float(camera.k1),
                    k2=float(camera.k2), p1=float(camera.p1), p2=float(camera.p2)))
        with open(os.path.join(self.mav0, "imu0", "sensor.yaml"), "w") as handle:
            handle.write(IMU_SENSOR_YAML.format(
                comment=imu_comment, t_bs=IDENTITY_T_BS, rate=imu_noise.rate_hz,
                gyro_n=imu_noise.gyroscope_noise_density, gyro_w=imu_noise.gyroscope_random_walk,
                acc_n=imu_noise.accelerometer_noise_density,
                acc_w=imu_noise.accelerometer_random_walk))
        with open(os.path.join(self.mav0, "state_groundtruth_estimate0", "sensor.yaml"),
                  "w") as handle:
            handle.write(IDENTITY_SENSOR_YAML.format(
                t_bs=IDENTITY_T_BS,
                comment="Simulated ground truth: the smoothed trajectory (truth of all sensors)"))
        with open(os.path.join(self.mav0, "body.yaml"), "w") as handle:
            handle.write("%YAML:1.0\ncomment: Simulated VI-Sensor body (vins_sim)\n")

    def close(self):
        self._camera_csv.close()


def write_tum_ground_truth(path, stamps_ns, positions, rotations):
    write_tum(path, stamps_ns, positions, rotations)
