"""Ground-truth trajectory files: EuRoC state csv (ns, p, q wxyz, [v, b_w, b_a]) and TUM text.

Timestamps are kept as integer nanoseconds throughout (float seconds cannot hold EuRoC's ns).
"""
from dataclasses import dataclass
from typing import Optional

import numpy as np
from scipy.spatial.transform import Rotation

EUROC_STATE_HEADER = (
    "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
    "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
    "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
    "b_a_RS_S_z [m s^-2]")
TUM_HEADER = "# timestamp(s) tx ty tz qx qy qz qw"


class TrajectoryFormatError(ValueError):
    """A trajectory file cannot be parsed; the message names file and line."""


@dataclass
class TimedPoses:
    """Body (IMU) poses in the world: p_wb and R_wb, at integer-ns stamps (strictly increasing)."""
    stamps_ns: np.ndarray
    positions: np.ndarray
    rotations: Rotation
    velocities: Optional[np.ndarray] = None
    gyro_biases: Optional[np.ndarray] = None
    accel_biases: Optional[np.ndarray] = None

    def __post_init__(self):
        self.stamps_ns = np.asarray(self.stamps_ns, dtype=np.int64)
        self.positions = np.asarray(self.positions, dtype=float)
        count = len(self.stamps_ns)
        if self.positions.shape != (count, 3) or len(self.rotations) != count:
            raise ValueError("TimedPoses: stamps, positions and rotations differ in length")
        for name in ("velocities", "gyro_biases", "accel_biases"):
            value = getattr(self, name)
            if value is not None and np.asarray(value).shape != (count, 3):
                raise ValueError(f"TimedPoses: {name} must have shape ({count}, 3)")
        if count and np.any(np.diff(self.stamps_ns) <= 0):
            raise ValueError("TimedPoses: timestamps must be strictly increasing")
        if not np.all(np.isfinite(self.positions)):
            raise ValueError("TimedPoses: positions must be finite")

    def __len__(self):
        return len(self.stamps_ns)

    @property
    def seconds(self):
        """Seconds relative to the first stamp (float seconds lose ns at absolute epochs)."""
        return (self.stamps_ns - self.stamps_ns[0]) * 1e-9

    def has_biases(self):
        return self.gyro_biases is not None and self.accel_biases is not None


def seconds_text_to_ns(text):
    """'1403715273.26214' -> 1403715273262140000 exactly (no float rounding)."""
    text = text.strip()
    negative = text.startswith("-")
    if negative or text.startswith("+"):
        text = text[1:]
    if "e" in text.lower():  # scientific notation: float precision is all there is
        value = int(round(float(text) * 1e9))
        return -value if negative else value
    whole, _, fraction = text.partition(".")
    whole_ok = whole == "" or whole.isdigit()
    fraction_ok = fraction == "" or fraction.isdigit()
    if not (whole_ok and fraction_ok) or (whole == "" and fraction == ""):
        raise ValueError(f"not a decimal number: '{text}'")
    fraction = (fraction + "000000000")[:9]
    value = int(whole or "0") * 1_000_000_000 + int(fraction)
    return -value if negative else value


def ns_to_seconds_text(stamp_ns):
    stamp_ns = int(stamp_ns)
    return f"{stamp_ns // 1_000_000_000}.{stamp_ns % 1_000_000_000:09d}"


def read_trajectory(path):
    """Reads an EuRoC state csv (comma separated) or a TUM file (whitespace separated)."""
    try:
        with open(path, "r") as handle:
            lines = handle.readlines()
    except OSError as error:
        raise TrajectoryFormatError(f"cannot read trajectory '{path}': {error}") from error
    rows = [(number + 1, line.strip()) for number, line in enumerate(lines)
            if line.strip() and not line.lstrip().startswith("#")]
    if len(rows) < 4:
        raise TrajectoryFormatError(f"trajectory '{path}' has {len(rows)} poses, needs >= 4")
    if "," in rows[0][1]:
        poses = _parse_euroc_rows(path, rows)
    else:
        poses = _parse_tum_rows(path, rows)
    return poses


def _parse_euroc_rows(path, rows):
    stamps, values = [], []
    for number, line in rows:
        fields = [field.strip() for field in line.split(",") if field.strip() != ""]
        if len(fields) not in (8, 17):
            raise TrajectoryFormatError(f"{path}:{number}: EuRoC rows have 8 or 17 columns, "
                                        f"got {len(fields)}")
        try:
            stamps.append(int(fields[0]))
            values.append([float(field) for field in fields[1:]])
        except ValueError as error:
            raise TrajectoryFormatError(f"{path}:{number}: {error}") from error
    if len({len(v) for v in values}) != 1:
        raise TrajectoryFormatError(f"{path}: rows have different column counts")
    values = np.array(values)
    quaternions_wxyz = values[:, 3:7]
    extra = {}
    if values.shape[1] == 16:
        extra = dict(velocities=values[:, 7:10], gyro_biases=values[:, 10:13],
                     accel_biases=values[:, 13:16])
    return _make_poses(path, np.array(stamps, dtype=np.int64), values[:, 0:3],
                       quaternions_wxyz[:, [1, 2, 3, 0]], extra)


def _parse_tum_rows(path, rows):
    stamps, values = [], []
    for number, line in rows:
        fields = line.split()
        if len(fields) != 8:
            raise TrajectoryFormatError(f"{path}:{number}: TUM rows have 8 columns "
                                        f"(t tx ty tz qx qy qz qw), got {len(fields)}")
        try:
            stamps.append(seconds_text_to_ns(fields[0]))
            values.append([float(field) for field in fields[1:]])
        except ValueError as error:
            raise TrajectoryFormatError(f"{path}:{number}: {error}") from error
    values = np.array(values)
    return _make_poses(path, np.array(stamps, dtype=np.int64), values[:, 0:3], values[:, 3:7], {})


def _make_poses(path, stamps, positions, quaternions_xyzw, extra):
    if not np.all(np.isfinite(positions)) or not np.all(np.isfinite(quaternions_xyzw)):
        raise TrajectoryFormatError(f"{path}: non-finite position or quaternion")
    norms = np.linalg.norm(quaternions_xyzw, axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-2):
        bad = int(np.argmax(np.abs(norms - 1.0)))
        raise TrajectoryFormatError(f"{path}: quaternion of pose {bad} has norm {norms[bad]:.4f}")
    order = np.argsort(stamps, kind="stable")
    if np.any(order != np.arange(len(stamps))):
        raise TrajectoryFormatError(f"{path}: timestamps are not sorted")
    if np.any(np.diff(stamps) <= 0):
        bad = int(np.argmax(np.diff(stamps) <= 0))
        raise TrajectoryFormatError(f"{path}: repeated timestamp {stamps[bad]} ns")
    return TimedPoses(stamps, positions, Rotation.from_quat(quaternions_xyzw), **extra)


def write_tum(path, stamps_ns, positions, rotations):
    quaternions = rotations.as_quat()  # x y z w
    with open(path, "w") as handle:
        handle.write(TUM_HEADER + "\n")
        for stamp, p, q in zip(stamps_ns, positions, quaternions):
            handle.write(f"{ns_to_seconds_text(stamp)} {p[0]:.9f} {p[1]:.9f} {p[2]:.9f} "
                         f"{q[0]:.9f} {q[1]:.9f} {q[2]:.9f} {q[3]:.9f}\n")


def write_euroc_state(path, stamps_ns, positions, rotations, velocities, gyro_biases,
                      accel_biases):
    quaternions = rotations.as_quat()
    # EuRoC keeps q_w >= 0 (the sign is free); a stable convention keeps diffs readable.
    quaternions = np.where(quaternions[:, 3:4] < 0, -quaternions, quaternions)
    with open(path, "w") as handle:
        handle.write(EUROC_STATE_HEADER + "\n")
        for i, stamp in enumerate(stamps_ns):
            p, q, v = positions[i], quaternions[i], velocities[i]
            bw, ba = gyro_biases[i], accel_biases[i]
            handle.write(f"{int(stamp)},{p[0]:.9f},{p[1]:.9f},{p[2]:.9f},"
                         f"{q[3]:.9f},{q[0]:.9f},{q[1]:.9f},{q[2]:.9f},"
                         f"{v[0]:.9f},{v[1]:.9f},{v[2]:.9f},"
                         f"{bw[0]:.9f},{bw[1]:.9f},{bw[2]:.9f},"
                         f"{ba[0]:.9f},{ba[1]:.9f},{ba[2]:.9f}\n")
