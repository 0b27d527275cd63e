"""Pinhole camera with radial-tangential (OpenCV "plumb bob", k1 k2 p1 p2) distortion.

Normalized undistorted coordinates (x, y) = (X/Z, Y/Z) are distorted as
    r2 = x^2 + y^2,  radial = 1 + k1 r2 + k2 r2^2
    xd = x radial + 2 p1 x y + p2 (r2 + 2 x^2)
    yd = y radial + p1 (r2 + 2 y^2) + 2 p2 x y
and mapped to pixels u = fx xd + cx, v = fy yd + cy (pixel centres at integer coordinates).
All functions are vectorized over leading dimensions.
"""
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PinholeRadtanCamera:
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    k1: float
    k2: float
    p1: float
    p2: float

    def __post_init__(self):
        if self.width <= 0 or self.height <= 0:
            raise ValueError(f"camera size must be positive, got {self.width}x{self.height}")
        if not (self.fx > 0 and self.fy > 0):
            raise ValueError(f"focal lengths must be positive, got fx={self.fx} fy={self.fy}")
        values = [self.cx, self.cy, self.k1, self.k2, self.p1, self.p2]
        if not np.all(np.isfinite(values)):
            raise ValueError(f"camera parameters must be finite, got {values}")

    @property
    def distortion_coefficients(self):
        return np.array([self.k1, self.k2, self.p1, self.p2])

    @property
    def intrinsic_matrix(self):
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def distort(self, xy):
        """Undistorted normalized (..., 2) -> distorted normalized (..., 2)."""
        xy = np.asarray(xy, dtype=float)
        x, y = xy[..., 0], xy[..., 1]
        r2 = x * x + y * y
        radial = 1.0 + r2 * (self.k1 + self.k2 * r2)
        xd = x * radial + 2.0 * self.p1 * x * y + self.p2 * (r2 + 2.0 * x * x)
        yd = y * radial + self.p1 * (r2 + 2.0 * y * y) + 2.0 * self.p2 * x * y
        return np.stack([xd, yd], axis=-1)

    def distortion_jacobian(self, xy):
        """d(distorted)/d(undistorted), shape (..., 2, 2)."""
        xy = np.asarray(xy, dtype=float)
        x, y = xy[..., 0], xy[..., 1]
        r2 = x * x + y * y
        radial = 1.0 + r2 * (self.k1 + self.k2 * r2)
        dradial_dr2 = self.k1 + 2.0 * self.k2 * r2  # d(radial)/d(r2); d(r2)/dx = 2x
        jac = np.empty(xy.shape[:-1] + (2, 2))
        jac[..., 0, 0] = radial + 2.0 * x * x * dradial_dr2 + 2.0 * self.p1 * y + 6.0 * self.p2 * x
        jac[..., 0, 1] = 2.0 * x * y * dradial_dr2 + 2.0 * self.p1 * x + 2.0 * self.p2 * y
        jac[..., 1, 0] = 2.0 * x * y * dradial_dr2 + 2.0 * self.p1 * x + 2.0 * self.p2 * y
        jac[..., 1, 1] = radial + 2.0 * y * y * dradial_dr2 + 6.0 * self.p1 * y + 2.0 * self.p2 * x
        return jac

    def normalized_to_pixel(self, xy_undistorted):
        xd = self.distort(xy_undistorted)
        return np.stack([self.fx * xd[..., 0] + self.cx, self.fy * xd[..., 1] + self.cy], axis=-1)

    def project(self, points_camera):
        """Camera-frame points (..., 3) -> pixels (..., 2); points must have Z > 0."""
        points_camera = np.asarray(points_camera, dtype=float)
        z = points_camera[..., 2]
        if np.any(~(z > 0)):
            raise ValueError("project(): points must lie in front of the camera (Z > 0)")
        return self.normalized_to_pixel(points_camera[..., :2] / z[..., None])

    def undistort_normalized(self, xy_distorted, max_iterations=30, tolerance=1e-14):
        """Distorted normalized -> undistorted normalized by Newton's method on distort().

        Raises ValueError when some point does not converge (outside the model's valid region).
        """
        target = np.asarray(xy_distorted, dtype=float)
        xy = target.copy()
        for _ in range(max_iterations):
            residual = self.distort(xy) - target
            if np.max(np.abs(residual), initial=0.0) < tolerance:
                break
            jac = self.distortion_jacobian(xy)
            det = jac[..., 0, 0] * jac[..., 1, 1] - jac[..., 0, 1] * jac[..., 1, 0]
            if np.any(np.abs(det) < 1e-12):
                raise ValueError("undistortion hit a singular distortion Jacobian")
            step_x = (jac[..., 1, 1] * residual[..., 0] - jac[..., 0, 1] * residual[..., 1]) / det
            step_y = (-jac[..., 1, 0] * residual[..., 0] + jac[..., 0, 0] * residual[..., 1]) / det
            xy = xy - np.stack([step_x, step_y], axis=-1)
        residual = np.max(np.abs(self.distort(xy) - target), initial=0.0)
        if not residual < 1e-10:
            raise ValueError(f"undistortion did not converge (max residual {residual:.3e})")
        return xy

    def pixel_to_normalized(self, uv):
        """Pixels (..., 2) -> undistorted normalized coordinates (..., 2) (ray = (x, y, 1))."""
        uv = np.asarray(uv, dtype=float)
        xd = np.stack([(uv[..., 0] - self.cx) / self.fx, (uv[..., 1] - self.cy) / self.fy], axis=-1)
        return self.undistort_normalized(xd)
