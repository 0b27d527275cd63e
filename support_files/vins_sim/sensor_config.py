"""Camera and IMU parameters of the simulated sensor rig.

The camera comes from either the project's estimator config (config/euroc/euroc_config.yaml,
OpenCV FileStorage YAML; model_type PINHOLE, KANNALA_BRANDT or MEI) or an EuRoC `cam0/sensor.yaml`
(pinhole radial-tangential); the defaults hold the real EuRoC cam0 calibration.
IMU noise figures default to the ADIS16448 values of the EuRoC `imu0/sensor.yaml`.
"""
import os
from dataclasses import dataclass, replace

import cv2
import numpy as np

from .camera_model import PinholeRadtanCamera
from .wide_camera_models import KannalaBrandtCamera, MeiCamera

REPO_DIR = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT_CAMERA_CONFIG = os.path.join(REPO_DIR, "config", "euroc", "euroc_config.yaml")


# model_type -> (class, [(field, YAML key)]): the keys camera_model/ reads for these models.
WIDE_MODEL_KEYS = {
    "KANNALA_BRANDT": (KannalaBrandtCamera, [
        (name, "projection_parameters/" + name)
        for name in ("k2", "k3", "k4", "k5", "mu", "mv", "u0", "v0")]),
    "MEI": (MeiCamera, [("xi", "mirror_parameters/xi")] + [
        (name, "distortion_parameters/" + name) for name in ("k1", "k2", "p1", "p2")] + [
        (name, "projection_parameters/" + name) for name in ("gamma1", "gamma2", "u0", "v0")]),
}


class SensorConfigError(ValueError):
    """A sensor file is missing, unreadable or lacks a key; the message names key and file."""


@dataclass(frozen=True)
class CameraRig:
    camera: PinholeRadtanCamera
    rotation_body_camera: np.ndarray  # R_bc: camera frame -> body (IMU) frame
    translation_body_camera: np.ndarray  # t_bc: camera origin in the body frame
    rate_hz: float = 20.0

    def __post_init__(self):
        rotation = np.asarray(self.rotation_body_camera, dtype=float)
        if rotation.shape != (3, 3) or np.abs(rotation.T @ rotation - np.eye(3)).max() > 1e-6 \
                or np.linalg.det(rotation) < 0:
            raise ValueError("rotation_body_camera must be a 3x3 rotation matrix")
        if np.asarray(self.translation_body_camera).shape != (3,):
            raise ValueError("translation_body_camera must have 3 elements")
        if not self.rate_hz > 0:
            raise ValueError(f"camera rate must be positive, got {self.rate_hz}")


@dataclass(frozen=True)
class ImuNoise:
    """Continuous-time IMU noise densities (EuRoC / Kalibr convention)."""
    gyroscope_noise_density: float = 1.6968e-04  # rad / s / sqrt(Hz)
    gyroscope_random_walk: float = 1.9393e-05  # rad / s^2 / sqrt(Hz)
    accelerometer_noise_density: float = 2.0000e-3  # m / s^2 / sqrt(Hz)
    accelerometer_random_walk: float = 3.0000e-3  # m / s^3 / sqrt(Hz)
    rate_hz: float = 200.0

    def __post_init__(self):
        for name in ("gyroscope_noise_density", "gyroscope_random_walk",
                     "accelerometer_noise_density", "accelerometer_random_walk"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"IMU noise '{name}' must be finite and >= 0, got {value}")
        if not self.rate_hz > 0:
            raise ValueError(f"IMU rate must be positive, got {self.rate_hz}")

    def scaled(self, factor):
        if not (np.isfinite(factor) and factor >= 0):
            raise ValueError(f"IMU noise scale must be finite and >= 0, got {factor}")
        return replace(self,
                       gyroscope_noise_density=self.gyroscope_noise_density * factor,
                       gyroscope_random_walk=self.gyroscope_random_walk * factor,
                       accelerometer_noise_density=self.accelerometer_noise_density * factor,
                       accelerometer_random_walk=self.accelerometer_random_walk * factor)


def _open(path):
    if not os.path.isfile(path):
        raise SensorConfigError(f"sensor file '{path}' does not exist")
    storage = cv2.FileStorage(path, cv2.FILE_STORAGE_READ)
    if not storage.isOpened():
        raise SensorConfigError(f"sensor file '{path}' is not readable OpenCV YAML")
    return storage


def _node(storage, path, key):
    node = storage
    for part in key.split("/"):
        node = node.getNode(part)
        if node.empty():
            raise SensorConfigError(f"key '{key}' missing in '{path}'")
    return node


def _real(storage, path, key):
    node = _node(storage, path, key)
    if not node.isReal() and not node.isInt():
        raise SensorConfigError(f"key '{key}' in '{path}' is not a number")
    return float(node.real())


def _sequence(storage, path, key, length):
    node = _node(storage, path, key)
    if node.isSeq():
        values = [node.at(i).real() for i in range(node.size())]
    elif node.isMap():  # EuRoC matrices: {rows, cols, data}
        values = [node.getNode("data").at(i).real() for i in range(node.getNode("data").size())]
    else:
        matrix = node.mat()
        values = [] if matrix is None else list(np.asarray(matrix, dtype=float).ravel())
    if len(values) != length:
        raise SensorConfigError(f"key '{key}' in '{path}' must have {length} numbers, "
                                f"got {len(values)}")
    return np.array(values, dtype=float)


def load_camera_rig(path=DEFAULT_CAMERA_CONFIG):
    """Reads the estimator config format or an EuRoC cam0/sensor.yaml (detected by its keys)."""
    storage = _open(path)
    try:
        if not storage.getNode("T_BS").empty():
            return _camera_rig_from_euroc_sensor_yaml(storage, path)
        return _camera_rig_from_estimator_config(storage, path)
    finally:
        storage.release()


def _camera_rig_from_estimator_config(storage, path):
    model = _node(storage, path, "model_type").string().upper()
    if model not in WIDE_MODEL_KEYS and model != "PINHOLE":
        raise SensorConfigError(f"key 'model_type' in '{path}' is '{model}', the simulator "
                                f"supports PINHOLE, KANNALA_BRANDT and MEI")
    if model in WIDE_MODEL_KEYS:
        model_class, keys = WIDE_MODEL_KEYS[model]
        try:
            camera = model_class(width=int(_real(storage, path, "image_width")),
                                 height=int(_real(storage, path, "image_height")),
                                 **{name: _real(storage, path, key) for name, key in keys})
        except ValueError as error:
            if isinstance(error, SensorConfigError):
                raise
            raise SensorConfigError(f"'{path}': {error}") from error
    else:
        camera = PinholeRadtanCamera(
            width=int(_real(storage, path, "image_width")),
            height=int(_real(storage, path, "image_height")),
            fx=_real(storage, path, "projection_parameters/fx"),
            fy=_real(storage, path, "projection_parameters/fy"),
            cx=_real(storage, path, "projection_parameters/cx"),
            cy=_real(storage, path, "projection_parameters/cy"),
            k1=_real(storage, path, "distortion_parameters/k1"),
            k2=_real(storage, path, "distortion_parameters/k2"),
            p1=_real(storage, path, "distortion_parameters/p1"),
            p2=_real(storage, path, "distortion_parameters/p2"))
    rotation = _sequence(storage, path, "extrinsicRotation", 9).reshape(3, 3)
    translation = _sequence(storage, path, "extrinsicTranslation", 3)
    # The estimator config names no camera rate; `freq` is the feature publishing rate, at most
    # the camera's: 20 Hz (EuRoC, TUM VI) unless freq asks for more.
    freq_node = storage.getNode("freq")
    freq = freq_node.real() if not freq_node.empty() and (freq_node.isReal() or
                                                          freq_node.isInt()) else 0.0
    return CameraRig(camera, _orthonormalized(rotation), translation,
                     max(CameraRig.rate_hz, float(freq)))


def _camera_rig_from_euroc_sensor_yaml(storage, path):
    model = _node(storage, path, "camera_model").string()
    distortion_model = _node(storage, path, "distortion_model").string()
    if model != "pinhole" or distortion_model != "radial-tangential":
        raise SensorConfigError(f"'{path}': camera_model '{model}' / distortion_model "
                                f"'{distortion_model}' unsupported (pinhole, radial-tangential)")
    width, height = _sequence(storage, path, "resolution", 2)
    fx, fy, cx, cy = _sequence(storage, path, "intrinsics", 4)
    k1, k2, p1, p2 = _sequence(storage, path, "distortion_coefficients", 4)
    transform = _sequence(storage, path, "T_BS", 16).reshape(4, 4)
    camera = PinholeRadtanCamera(int(width), int(height), fx, fy, cx, cy, k1, k2, p1, p2)
    return CameraRig(camera, _orthonormalized(transform[:3, :3]), transform[:3, 3],
                     _real(storage, path, "rate_hz"))


def _orthonormalized(rotation):
    """Nearest rotation (the calibration is printed with ~1e-12 rounding)."""
    u, _, vt = np.linalg.svd(rotation)
    result = u @ vt
    if np.linalg.det(result) < 0 or np.abs(result - rotation).max() > 1e-4:
        raise SensorConfigError("extrinsic rotation is not a rotation matrix")
    return result


def load_imu_noise(path):
    """Noise densities from an EuRoC imu0/sensor.yaml, or from an estimator config's acc_n,
    gyr_n, acc_w, gyr_w: then the noise the estimator's model assumes. Its bias walks take one
    step of acc_w * dt per sample (density acc_w / sqrt(200 Hz)); its mid-point steps give each
    of a step's two samples an independent noise of acc_n, which matches a stream whose samples
    carry acc_n / sqrt(2) (vins_estimator/include/vins_estimator/imu_noise.h), so the white
    noise densities are acc_n / sqrt(2) / sqrt(200 Hz) and gyr_n / sqrt(2) / sqrt(200 Hz)."""
    storage = _open(path)
    try:
        if not storage.getNode("acc_n").empty():
            root_rate = np.sqrt(ImuNoise().rate_hz)
            white = root_rate * np.sqrt(2.0)  # see above: two mid-point endpoints per sample
            return ImuNoise(
                gyroscope_noise_density=_real(storage, path, "gyr_n") / white,
                gyroscope_random_walk=_real(storage, path, "gyr_w") / root_rate,
                accelerometer_noise_density=_real(storage, path, "acc_n") / white,
                accelerometer_random_walk=_real(storage, path, "acc_w") / root_rate)
        return ImuNoise(
            gyroscope_noise_density=_real(storage, path, "gyroscope_noise_density"),
            gyroscope_random_walk=_real(storage, path, "gyroscope_random_walk"),
            accelerometer_noise_density=_real(storage, path, "accelerometer_noise_density"),
            accelerometer_random_walk=_real(storage, path, "accelerometer_random_walk"),
            rate_hz=_real(storage, path, "rate_hz"))
    finally:
        storage.release()
