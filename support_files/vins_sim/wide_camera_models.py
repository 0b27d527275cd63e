"""Wide-angle camera models of camera_model/ (C++) for the ray caster: KANNALA_BRANDT (equidistant
fisheye) and MEI (unified omnidirectional), with the formulas of the YAML format the estimator
reads.

KANNALA_BRANDT: a ray at theta from the optical axis, azimuth phi, lands at
    theta_d = theta (1 + k2 theta^2 + k3 theta^4 + k4 theta^6 + k5 theta^8)
    u = mu theta_d cos(phi) + u0,  v = mv theta_d sin(phi) + v0        (valid beyond 90 deg)
MEI: the unit ray Xs is projected from (0, 0, -xi): m = (Xs_x, Xs_y) / (Xs_z + xi), distorted
radial-tangentially (k1 k2 p1 p2, as PinholeRadtanCamera.distort) and mapped by gamma1, gamma2,
u0, v0. With xi ~ 1 rays up to ~180 deg off the axis reach the image plane.

Unlike PinholeRadtanCamera, pixels are lifted to unit rays (pixel_to_ray), NaN where the pixel
has no ray (outside the model's image circle or its invertible range).
"""
from dataclasses import dataclass

import numpy as np

from .camera_model import PinholeRadtanCamera

# A lifted ray must project back onto its pixel this closely, or the pixel has no ray.
ROUND_TRIP_TOLERANCE_PX = 1e-6


def _validate_size(width, height):
    if width <= 0 or height <= 0:
        raise ValueError(f"camera size must be positive, got {width}x{height}")


def _invalidate_bad_round_trips(camera, uv, rays):
    with np.errstate(invalid="ignore"):
        back = camera.project(np.where(np.isfinite(rays), rays, [0.0, 0.0, 1.0]))
        bad = ~np.all(np.isfinite(rays), axis=-1) | (
            np.max(np.abs(back - uv), axis=-1) > ROUND_TRIP_TOLERANCE_PX)
    rays[bad] = np.nan
    return rays


@dataclass(frozen=True)
class KannalaBrandtCamera:
    width: int
    height: int
    k2: float
    k3: float
    k4: float
    k5: float
    mu: float
    mv: float
    u0: float
    v0: float

    model_type = "KANNALA_BRANDT"

    def __post_init__(self):
        _validate_size(self.width, self.height)
        if not (self.mu > 0 and self.mv > 0):
            raise ValueError(f"mu, mv must be positive, got {self.mu}, {self.mv}")
        if not np.all(np.isfinite([self.k2, self.k3, self.k4, self.k5, self.u0, self.v0])):
            raise ValueError("KANNALA_BRANDT parameters must be finite")

    # Renderer interface: the principal point and the focal length at the image centre.
    cx = property(lambda self: self.u0)
    cy = property(lambda self: self.v0)
    fx = property(lambda self: self.mu)

    def distorted_radius(self, theta):
        t2 = theta * theta
        return theta * (1.0 + t2 * (self.k2 + t2 * (self.k3 + t2 * (self.k4 + t2 * self.k5))))

    def distorted_radius_derivative(self, theta):
        t2 = theta * theta
        return 1.0 + t2 * (3 * self.k2 + t2 * (5 * self.k3 + t2 * (7 * self.k4 + t2 * 9 * self.k5)))

    def project(self, points_camera):
        """Camera-frame points (..., 3), any direction -> pixels (..., 2)."""
        points = np.asarray(points_camera, dtype=float)
        off_axis = np.hypot(points[..., 0], points[..., 1])
        theta_d = self.distorted_radius(np.arctan2(off_axis, points[..., 2]))
        with np.errstate(invalid="ignore", divide="ignore"):
            scale = np.where(off_axis > 0, theta_d / off_axis, 0.0)
        return np.stack([self.mu * scale * points[..., 0] + self.u0,
                         self.mv * scale * points[..., 1] + self.v0], axis=-1)

    def pixel_to_ray(self, uv, iterations=40):
        """Pixels (..., 2) -> unit rays (..., 3); NaN where theta_d(theta) cannot be inverted on
        [0, pi] (beyond the polynomial's first maximum)."""
        uv = np.asarray(uv, dtype=float)
        mx = (uv[..., 0] - self.u0) / self.mu
        my = (uv[..., 1] - self.v0) / self.mv
        radius = np.hypot(mx, my)
        theta = np.clip(radius, 0.0, np.pi)
        for _ in range(iterations):  # Newton from theta = theta_d (the polynomial ~ identity)
            slope = self.distorted_radius_derivative(theta)
            with np.errstate(invalid="ignore", divide="ignore"):
                theta = np.clip(theta - (self.distorted_radius(theta) - radius) / slope, 0.0, np.pi)
        phi = np.arctan2(my, mx)
        sin_theta = np.sin(theta)
        rays = np.stack([sin_theta * np.cos(phi), sin_theta * np.sin(phi), np.cos(theta)], -1)
        return _invalidate_bad_round_trips(self, uv, rays)

    def yaml_description(self):
        """(camera_model, intrinsics, distortion_model, coefficients) for a Kalibr-style
        cam0/sensor.yaml."""
        return ("pinhole", [self.mu, self.mv, self.u0, self.v0], "equidistant",
                [self.k2, self.k3, self.k4, self.k5])


@dataclass(frozen=True)
class MeiCamera:
    width: int
    height: int
    xi: float
    k1: float
    k2: float
    p1: float
    p2: float
    gamma1: float
    gamma2: float
    u0: float
    v0: float

    model_type = "MEI"

    def __post_init__(self):
        _validate_size(self.width, self.height)
        if not (self.gamma1 > 0 and self.gamma2 > 0):
            raise ValueError(f"gamma1, gamma2 must be positive, got {self.gamma1}, {self.gamma2}")
        if not (np.isfinite(self.xi) and self.xi >= 0):
            raise ValueError(f"xi must be finite and >= 0, got {self.xi}")
        if not np.all(np.isfinite([self.k1, self.k2, self.p1, self.p2, self.u0, self.v0])):
            raise ValueError("MEI parameters must be finite")

    cx = property(lambda self: self.u0)
    cy = property(lambda self: self.v0)
    # Near the axis m ~ (X / Z) / (1 + xi): the pixel focal length there.
    fx = property(lambda self: self.gamma1 / (1.0 + self.xi))

    @property
    def _radtan(self):
        # The distortion arithmetic only (unit focal length, no offset).
        return PinholeRadtanCamera(1, 1, 1.0, 1.0, 0.0, 0.0, self.k1, self.k2, self.p1, self.p2)

    def project(self, points_camera):
        """Camera-frame points (..., 3) -> pixels (..., 2) (valid where Z + xi |P| > 0)."""
        points = np.asarray(points_camera, dtype=float)
        denominator = points[..., 2] + self.xi * np.linalg.norm(points, axis=-1)
        with np.errstate(invalid="ignore", divide="ignore"):
            m = points[..., :2] / denominator[..., None]
        distorted = self._radtan.distort(m)
        return np.stack([self.gamma1 * distorted[..., 0] + self.u0,
                         self.gamma2 * distorted[..., 1] + self.v0], axis=-1)

    def pixel_to_ray(self, uv, iterations=30):
        """Pixels (..., 2) -> unit rays (..., 3); NaN outside the model's image disc or where the
        distortion cannot be inverted."""
        uv = np.asarray(uv, dtype=float)
        target = np.stack([(uv[..., 0] - self.u0) / self.gamma1,
                           (uv[..., 1] - self.v0) / self.gamma2], axis=-1)
        radtan = self._radtan
        m = target.copy()
        for _ in range(iterations):  # Newton on distort(m) = target, per pixel
            residual = radtan.distort(m) - target
            jac = radtan.distortion_jacobian(m)
            det = jac[..., 0, 0] * jac[..., 1, 1] - jac[..., 0, 1] * jac[..., 1, 0]
            with np.errstate(invalid="ignore", divide="ignore"):
                step_x = (jac[..., 1, 1] * residual[..., 0] - jac[..., 0, 1] * residual[..., 1]) / det
                step_y = (jac[..., 0, 0] * residual[..., 1] - jac[..., 1, 0] * residual[..., 0]) / det
            m = m - np.stack([step_x, step_y], axis=-1)
        # Unit sphere: Xs = (lambda m, lambda - xi), lambda = (xi + sqrt(1 + (1 - xi^2) r^2)) /
        # (1 + r^2), the root in front of the projection centre; no root: outside the disc.
        r2 = np.sum(m * m, axis=-1)
        with np.errstate(invalid="ignore"):
            discriminant = 1.0 + (1.0 - self.xi ** 2) * r2
            lam = (self.xi + np.sqrt(np.where(discriminant >= 0, discriminant, np.nan))) / (1 + r2)
        rays = np.concatenate([lam[..., None] * m, (lam - self.xi)[..., None]], axis=-1)
        with np.errstate(invalid="ignore"):
            rays = rays / np.linalg.norm(rays, axis=-1, keepdims=True)
        return _invalidate_bad_round_trips(self, uv, rays)

    def yaml_description(self):
        return ("omni", [self.xi, self.gamma1, self.gamma2, self.u0, self.v0],
                "radial-tangential", [self.k1, self.k2, self.p1, self.p2])
