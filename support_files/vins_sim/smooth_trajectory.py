"""A trajectory that can be differentiated twice: the truth for images, IMU and ground truth.

Position: quintic B-spline (C4), least-squares fitted on uniform knots (smoothing) or interpolating
every sample. Rotation: scipy's RotationSpline (continuous angular rate and acceleration) through
knot rotations that are Gaussian-weighted rotation means of the samples (smoothing) or through the
samples themselves (interpolation). Times are float seconds relative to an integer-ns origin.
"""
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import make_interp_spline, make_lsq_spline
from scipy.spatial.transform import Rotation, RotationSpline

POSITION_SPLINE_DEGREE = 5


@dataclass
class TrajectorySample:
    positions: np.ndarray  # p_wb (N, 3)
    velocities: np.ndarray  # world frame (N, 3)
    accelerations: np.ndarray  # world frame, gravity not included (N, 3)
    rotations: Rotation  # R_wb
    angular_velocities: np.ndarray  # body frame omega_b: dR/dt = R [omega_b]x (N, 3)


class SmoothTrajectory:
    def __init__(self, poses, knot_spacing=0.1, interpolate=False):
        """poses: trajectory_io.TimedPoses of the body (IMU) in the world.

        knot_spacing (s): smoothing resolution, ignored when interpolate=True (then the spline
        passes through every pose, e.g. to render exactly at ground-truth camera poses).
        """
        if len(poses) < POSITION_SPLINE_DEGREE + 2:
            raise ValueError(f"trajectory needs >= {POSITION_SPLINE_DEGREE + 2} poses, "
                             f"got {len(poses)}")
        self.origin_ns = int(poses.stamps_ns[0])
        times = poses.seconds
        self.first_time, self.last_time = float(times[0]), float(times[-1])
        self.interpolating = bool(interpolate)
        if interpolate:
            self._position = make_interp_spline(times, poses.positions, k=POSITION_SPLINE_DEGREE)
            self._rotation = RotationSpline(times, poses.rotations)
            self.edge_margin = 0.0
        else:
            if not knot_spacing > 0:
                raise ValueError(f"knot spacing must be positive, got {knot_spacing}")
            self._check_sampling(times, knot_spacing)
            self._position = self._fit_positions(times, poses.positions, knot_spacing)
            knot_times, knot_rotations = self._smoothed_rotation_knots(times, poses.rotations,
                                                                       knot_spacing)
            self._rotation = RotationSpline(knot_times, knot_rotations)
            # The ends of a least-squares spline are held by one side only: keep clear of them.
            self.edge_margin = 2.0 * knot_spacing

    @staticmethod
    def _check_sampling(times, knot_spacing):
        duration = times[-1] - times[0]
        if duration < 4.0 * knot_spacing:
            raise ValueError(f"trajectory spans {duration:.3f} s, needs >= 4 knot spacings "
                             f"({4.0 * knot_spacing:.3f} s)")
        largest_gap = float(np.max(np.diff(times)))
        if largest_gap > knot_spacing:
            raise ValueError(f"trajectory has a {largest_gap:.3f} s gap between poses, more than "
                             f"the knot spacing {knot_spacing:.3f} s: use a larger knot spacing")

    @staticmethod
    def _fit_positions(times, positions, knot_spacing):
        degree = POSITION_SPLINE_DEGREE
        interval_count = max(1, int(round((times[-1] - times[0]) / knot_spacing)))
        breakpoints = np.linspace(times[0], times[-1], interval_count + 1)
        knots = np.concatenate([[times[0]] * degree, breakpoints, [times[-1]] * degree])
        try:
            return make_lsq_spline(times, positions, knots, k=degree)
        except (np.linalg.LinAlgError, ValueError) as error:
            raise ValueError(f"position spline fit failed ({error}); the poses are too sparse "
                             f"for knot spacing {knot_spacing} s") from error

    @staticmethod
    def _smoothed_rotation_knots(times, rotations, knot_spacing):
        """Knot rotations by local quadratic regression in the tangent space of a weighted mean:
        a plain windowed mean would cut corners (bias ~ sigma^2 * angular acceleration)."""
        interval_count = max(1, int(round((times[-1] - times[0]) / knot_spacing)))
        knot_times = np.linspace(times[0], times[-1], interval_count + 1)
        sigma = 0.5 * knot_spacing
        quaternions = rotations.as_quat()
        starts = np.searchsorted(times, knot_times - 2.0 * sigma, side="left")
        ends = np.searchsorted(times, knot_times + 2.0 * sigma, side="right")
        knot_quaternions = np.empty((len(knot_times), 4))
        for j, (begin, end) in enumerate(zip(starts, ends)):
            end = max(end, begin + 1)
            offsets = times[begin:end] - knot_times[j]
            weights = np.exp(-0.5 * (offsets / sigma) ** 2)
            window = Rotation.from_quat(quaternions[begin:end])
            centre = window.mean(weights)
            if end - begin >= 4:
                tangent = (centre.inv() * window).as_rotvec()
                design = np.stack([np.ones_like(offsets), offsets, offsets ** 2], axis=1)
                root = np.sqrt(weights)[:, None]
                coefficients = np.linalg.lstsq(design * root, tangent * root, rcond=None)[0]
                centre = centre * Rotation.from_rotvec(coefficients[0])
            knot_quaternions[j] = centre.as_quat()
        return knot_times, Rotation.from_quat(knot_quaternions)

    @property
    def valid_interval(self):
        """(begin, end) in seconds relative to origin_ns where the spline is trustworthy."""
        return self.first_time + self.edge_margin, self.last_time - self.edge_margin

    def relative_seconds(self, stamps_ns):
        return (np.asarray(stamps_ns, dtype=np.int64) - self.origin_ns) * 1e-9

    def evaluate(self, times):
        """times: seconds relative to origin_ns (1-D array)."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        begin, end = self.first_time, self.last_time
        if times.size and (times.min() < begin - 1e-9 or times.max() > end + 1e-9):
            raise ValueError(f"times [{times.min():.3f}, {times.max():.3f}] s outside the "
                             f"trajectory [{begin:.3f}, {end:.3f}] s")
        return TrajectorySample(
            positions=self._position(times),
            velocities=self._position(times, 1),
            accelerations=self._position(times, 2),
            rotations=self._rotation(times),
            angular_velocities=np.atleast_2d(self._rotation(times, 1)))

    def evaluate_ns(self, stamps_ns):
        return self.evaluate(self.relative_seconds(stamps_ns))
