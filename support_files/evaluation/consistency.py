"""Covariance consistency (NEES) of the estimator's published uncertainty against ground truth.

Inputs: the offline runner's vins_result_no_loop.csv (t_ns, p, q wxyz, v in the estimator's world
frame), its --covariance-log (t_ns, then the upper triangle of the 15 x 15 state covariance in the
error-state order [dp, dtheta, dv, dba, dbg], dtheta right-multiplied in the body frame) and a
EuRoC state ground truth (t_ns, p, q wxyz, v, ...: mav0/state_groundtruth_estimate0/data.csv).

Checked are the quantities visual-inertial odometry observes, both independent of the world
frame's yaw and origin, so no alignment is needed:
  body-frame velocity  v_b = R^T v        (3 dof)   J = [0, [v_b]x, R^T, 0, 0]
  tilt                 g_b = R^T z         (2 dof)   R_true = R Exp(dtheta): g_b,true - g_b =
                                                      [g_b]x dtheta, taken on the plane normal
                                                      to g_b.
NEES = e^T C^-1 e per frame; a consistent covariance gives a mean NEES per dof of 1.
"""
import numpy as np
from scipy.spatial.transform import Rotation, Slerp
from scipy.stats import chi2

STATE_SIZE = 15
OFFSET_THETA, OFFSET_V = 3, 6
STAMP_TOLERANCE_NS = 1000


def skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def read_covariance_log(path):
    """{t_ns: 15 x 15 covariance}."""
    upper = np.triu_indices(STATE_SIZE)
    out = {}
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            fields = line.strip().split(",")
            values = np.array([float(x) for x in fields[1:]])
            if values.size != upper[0].size:
                raise ValueError("%s: a line with %d values, expected %d"
                                 % (path, values.size, upper[0].size))
            c = np.zeros((STATE_SIZE, STATE_SIZE))
            c[upper] = values
            out[int(fields[0])] = c + np.triu(c, 1).T
    return out


def read_states(path):
    """Rows t_ns, px py pz, qw qx qy qz, vx vy vz (the result CSV and EuRoC ground truth share
    these first 11 columns)."""
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            fields = [x for x in line.strip().split(",") if x.strip()]
            rows.append([float(x) for x in fields[:11]])
    states = np.array(rows)
    if states.size == 0:
        raise ValueError("%s: no states (did the run initialize?)" % path)
    if states.ndim != 2 or states.shape[1] < 11:
        raise ValueError("%s: expected t, p, q (wxyz), v per line" % path)
    return states


class GroundTruth:
    """Interpolated ground-truth rotation and velocity."""

    def __init__(self, states):
        self.t = states[:, 0] * 1e-9
        self.rotations = Rotation.from_quat(states[:, [5, 6, 7, 4]])  # xyzw
        self.slerp = Slerp(self.t, self.rotations)
        self.v = states[:, 8:11]

    def covers(self, t):
        return self.t[0] <= t <= self.t[-1]

    def at(self, t):
        R = self.slerp([t]).as_matrix()[0]
        v = np.array([np.interp(t, self.t, self.v[:, k]) for k in range(3)])
        return R, v


def errors_and_covariances(R, v, covariance, R_true, v_true):
    """(velocity error, its 3x3 covariance, tilt error, its 2x2 covariance) of one frame."""
    v_body, v_body_true = R.T.dot(v), R_true.T.dot(v_true)
    J_v = np.zeros((3, STATE_SIZE))
    J_v[:, OFFSET_THETA:OFFSET_THETA + 3] = skew(v_body)
    J_v[:, OFFSET_V:OFFSET_V + 3] = R.T
    up_body, up_body_true = R.T[:, 2], R_true.T[:, 2]
    # An orthonormal basis of the plane normal to the estimated up direction.
    helper = np.array([1.0, 0.0, 0.0]) if abs(up_body[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    b1 = np.cross(up_body, helper)
    b1 /= np.linalg.norm(b1)
    B = np.column_stack([b1, np.cross(up_body, b1)])
    J_tilt = np.zeros((2, STATE_SIZE))
    J_tilt[:, OFFSET_THETA:OFFSET_THETA + 3] = B.T.dot(skew(up_body))
    return (v_body_true - v_body, J_v.dot(covariance).dot(J_v.T),
            B.T.dot(up_body_true - up_body), J_tilt.dot(covariance).dot(J_tilt.T))


def nees(error, covariance):
    return float(error.dot(np.linalg.solve(covariance, error)))


def summarize(values, dof):
    values = np.asarray(values)
    low, high = chi2.ppf([0.025, 0.975], dof)
    return {
        "frames": int(values.size),
        "mean_nees_per_dof": float(values.mean() / dof) if values.size else float("nan"),
        "median_nees_per_dof": float(np.median(values) / dof) if values.size else float("nan"),
        "fraction_in_95_interval": float(np.mean((values >= low) & (values <= high)))
        if values.size else float("nan"),
    }


def nearest_covariance(covariances, sorted_stamps, t_ns):
    """The covariance logged within STAMP_TOLERANCE_NS of t_ns, or None. The result CSV's stamps
    went through float64, which is ~256 ns coarse at EuRoC's 1.4e18 ns: an exact key can miss."""
    k = int(np.searchsorted(sorted_stamps, t_ns))
    candidates = sorted_stamps[max(k - 1, 0):k + 1]
    if candidates.size == 0:
        return None
    nearest = int(candidates[np.argmin(np.abs(candidates - t_ns))])
    return covariances[nearest] if abs(nearest - t_ns) <= STAMP_TOLERANCE_NS else None


def consistency(result_states, covariances, ground_truth_states, skip_s=0.0):
    """NEES summaries of the body velocity and the tilt over the frames with a covariance and a
    ground truth, after the first `skip_s` seconds of output."""
    truth = GroundTruth(ground_truth_states)
    stamps = np.array(sorted(covariances), dtype=np.int64)
    velocity, tilt = [], []
    first = None
    for row in result_states:
        t_ns = int(round(row[0]))
        covariance = nearest_covariance(covariances, stamps, t_ns)
        t = t_ns * 1e-9
        first = t if first is None else first
        if covariance is None or t - first < skip_s or not truth.covers(t):
            continue
        R = Rotation.from_quat(row[[5, 6, 7, 4]]).as_matrix()
        R_true, v_true = truth.at(t)
        e_v, c_v, e_t, c_t = errors_and_covariances(R, row[8:11], covariance, R_true, v_true)
        velocity.append(nees(e_v, c_v))
        tilt.append(nees(e_t, c_t))
    return {"velocity_body": summarize(velocity, 3), "tilt": summarize(tilt, 2)}
