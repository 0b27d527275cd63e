"""Reading trajectories in the formats of the project into evo PoseTrajectory3D objects.

Formats (all positions in metres, Hamilton quaternions):
  vins   the estimator's vins_result CSV: `t_ns,px,py,pz,qw,qx,qy,qz[,vx,vy,vz],` (trailing comma)
  euroc  EuRoC state_groundtruth_estimate0/data.csv: `#timestamp,...` header, ns, p, q wxyz, ...
  tum    TUM text: `t_s tx ty tz qx qy qz qw`, whitespace separated, `#` comments
  bag    a rosbag topic of nav_msgs/Odometry (also PoseStamped, PoseWithCovarianceStamped, or the
         last message of a nav_msgs/Path), given as `file.bag:/topic`
In CSV files an integer first column is a time in nanoseconds (as the original writes it), a
decimal one a time in seconds.
"""
import os

import numpy as np
from evo.core.trajectory import PoseTrajectory3D

FORMATS = ("vins", "euroc", "tum", "bag")
BAG_MAGIC = b"#ROSBAG"
# Tolerated deviation of a quaternion's norm from 1 (files carry 5-6 decimals); anything larger
# means the columns are not what the format says.
QUATERNION_NORM_TOLERANCE = 0.05


class TrajectoryReadError(Exception):
    """A trajectory source could not be read; the message names the file (and line)."""


def split_source_spec(spec):
    """`run.bag:/vins_estimator/odometry` -> ("run.bag", "/vins_estimator/odometry")."""
    marker = ".bag:"
    position = spec.rfind(marker)
    if position >= 0:
        return spec[:position + len(".bag")], spec[position + len(marker):] or None
    return spec, None


def detect_format(path):
    """Guesses the format from the extension, the bag magic bytes, or the first data line."""
    if path.endswith(".bag"):
        return "bag"
    try:
        with open(path, "rb") as stream:
            head = stream.read(4096)
    except OSError as error:
        raise TrajectoryReadError(f"{path}: cannot open: {error.strerror}") from None
    if head.startswith(BAG_MAGIC):
        return "bag"
    try:
        text = head.decode("utf-8")
    except UnicodeDecodeError:
        raise TrajectoryReadError(f"{path}: not a text trajectory file (binary content) "
                                  "and not a rosbag") from None
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    if not lines:
        raise TrajectoryReadError(f"{path}: file is empty")
    first = lines[0]
    if first.startswith("#"):
        # EuRoC's header is a comma-separated list of column names; TUM's is free text.
        return "euroc" if "," in first else "tum"
    if "," in first:
        fields = [field for field in first.split(",")]
        # The estimator's files end every line with a comma; EuRoC's have 17 columns without.
        return "vins" if fields[-1].strip() == "" or len(fields) in (8, 11) else "euroc"
    return "tum"


def read_trajectory(spec, file_format=None):
    """Reads `spec` (a path, or `file.bag:/topic`) into a PoseTrajectory3D sorted by time.

    `file_format` is one of FORMATS or None for auto-detection. The result's meta holds
    "format", "source" and "warnings" (e.g. dropped duplicate timestamps).
    """
    path, topic = split_source_spec(spec)
    if not os.path.exists(path):
        raise TrajectoryReadError(f"{path}: no such file")
    if os.path.isdir(path):
        raise TrajectoryReadError(f"{path}: is a directory, expected a trajectory file")
    if file_format is None:
        file_format = detect_format(path)
    if file_format not in FORMATS:
        raise TrajectoryReadError(f"{path}: unknown format '{file_format}' "
                                  f"(expected one of {', '.join(FORMATS)})")
    if file_format == "bag":
        stamps, positions, quaternions_wxyz = _read_bag(path, topic)
    elif file_format == "tum":
        stamps, positions, quaternions_wxyz = _read_tum(path)
    else:
        stamps, positions, quaternions_wxyz = _read_csv(path, file_format)
    return _make_trajectory(spec, file_format, stamps, positions, quaternions_wxyz)


def _text_lines(path):
    try:
        with open(path, "r", encoding="utf-8") as stream:
            return stream.read().splitlines()
    except UnicodeDecodeError:
        raise TrajectoryReadError(f"{path}: not a text file") from None
    except OSError as error:
        raise TrajectoryReadError(f"{path}: cannot read: {error.strerror}") from None


def _parse_numbers(path, line_number, tokens, what):
    try:
        values = [float(token) for token in tokens]
    except ValueError:
        raise TrajectoryReadError(
            f"{path}:{line_number}: malformed {what} line, non-numeric field in "
            f"{' '.join(tokens)[:120]!r}") from None
    if not all(np.isfinite(values)):
        raise TrajectoryReadError(f"{path}:{line_number}: NaN or infinite value in {what} line")
    return values


def _read_csv(path, file_format):
    """vins_result and EuRoC CSV share the leading columns: time, p xyz, q wxyz."""
    stamps, positions, quaternions = [], [], []
    for line_number, raw in enumerate(_text_lines(path), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        tokens = [token.strip() for token in line.split(",")]
        if tokens and tokens[-1] == "":
            tokens = tokens[:-1]  # the estimator's trailing comma
        if len(tokens) < 8:
            raise TrajectoryReadError(
                f"{path}:{line_number}: malformed {file_format} line, expected at least 8 "
                f"comma-separated fields (t,px,py,pz,qw,qx,qy,qz), got {len(tokens)}")
        values = _parse_numbers(path, line_number, tokens[:8], file_format)
        time_token = tokens[0].lstrip("+-")
        stamps.append(values[0] * 1e-9 if time_token.isdigit() else values[0])
        positions.append(values[1:4])
        quaternions.append(values[4:8])
    return stamps, positions, quaternions


def _read_tum(path):
    stamps, positions, quaternions = [], [], []
    for line_number, raw in enumerate(_text_lines(path), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        tokens = line.replace(",", " ").split()
        if len(tokens) != 8:
            raise TrajectoryReadError(
                f"{path}:{line_number}: malformed TUM line, expected 8 fields "
                f"(t tx ty tz qx qy qz qw), got {len(tokens)}")
        values = _parse_numbers(path, line_number, tokens, "TUM")
        stamps.append(values[0])
        positions.append(values[1:4])
        qx, qy, qz, qw = values[4:8]
        quaternions.append([qw, qx, qy, qz])
    return stamps, positions, quaternions


def _pose_of_message(message):
    """Stamp and geometry_msgs/Pose of a supported message, or None for an unsupported type."""
    message_type = message._type
    if message_type == "nav_msgs/Odometry":
        return message.header.stamp.to_sec(), message.pose.pose
    if message_type == "geometry_msgs/PoseStamped":
        return message.header.stamp.to_sec(), message.pose
    if message_type == "geometry_msgs/PoseWithCovarianceStamped":
        return message.header.stamp.to_sec(), message.pose.pose
    return None


SUPPORTED_BAG_TYPES = ("nav_msgs/Odometry", "geometry_msgs/PoseStamped",
                       "geometry_msgs/PoseWithCovarianceStamped", "nav_msgs/Path")


def _read_bag(path, topic):
    try:
        import rosbag  # Debian's python3-rosbag, visible in the project venv
    except ImportError:
        raise TrajectoryReadError(f"{path}: reading bags needs the rosbag Python module "
                                  "(run with the project venv, /work/main/.venv/bin/python)") from None
    try:
        bag = rosbag.Bag(path, "r")
    except Exception as error:  # rosbag raises several unrelated exception types
        raise TrajectoryReadError(f"{path}: cannot open bag: {error}") from None
    with bag:
        topics = bag.get_type_and_topic_info().topics
        candidates = sorted(name for name, info in topics.items()
                            if info.msg_type in SUPPORTED_BAG_TYPES)
        if topic is None:
            if len(candidates) != 1:
                raise TrajectoryReadError(
                    f"{path}: name the topic as {path}:/topic; pose topics in the bag: "
                    f"{', '.join(candidates) or 'none'}")
            topic = candidates[0]
        if topic not in topics:
            raise TrajectoryReadError(f"{path}: no topic '{topic}' in the bag; pose topics: "
                                      f"{', '.join(candidates) or 'none'}")
        if topics[topic].msg_type not in SUPPORTED_BAG_TYPES:
            raise TrajectoryReadError(
                f"{path}: topic '{topic}' has type {topics[topic].msg_type}, expected one of "
                f"{', '.join(SUPPORTED_BAG_TYPES)}")
        stamped_poses = []
        for _, message, _ in bag.read_messages(topics=[topic]):
            if message._type == "nav_msgs/Path":
                # A path message holds the whole (e.g. loop-corrected) trajectory: keep the last.
                stamped_poses = [(p.header.stamp.to_sec(), p.pose) for p in message.poses]
            else:
                stamped_poses.append(_pose_of_message(message))
    stamps, positions, quaternions = [], [], []
    for stamp, pose in stamped_poses:
        stamps.append(stamp)
        positions.append([pose.position.x, pose.position.y, pose.position.z])
        o = pose.orientation
        quaternions.append([o.w, o.x, o.y, o.z])
    location = f"{path}:{topic}"
    values = np.column_stack([np.asarray(stamps, dtype=float).reshape(-1, 1),
                              np.asarray(positions, dtype=float).reshape(-1, 3),
                              np.asarray(quaternions, dtype=float).reshape(-1, 4)])
    bad = np.flatnonzero(~np.all(np.isfinite(values), axis=1))
    if bad.size:
        raise TrajectoryReadError(f"{location}: message {bad[0]} has a NaN or infinite value")
    return stamps, positions, quaternions


def _make_trajectory(spec, file_format, stamps, positions, quaternions_wxyz):
    if len(stamps) == 0:
        raise TrajectoryReadError(f"{spec}: contains no poses")
    stamps = np.asarray(stamps, dtype=float)
    positions = np.asarray(positions, dtype=float).reshape(-1, 3)
    quaternions = np.asarray(quaternions_wxyz, dtype=float).reshape(-1, 4)
    norms = np.linalg.norm(quaternions, axis=1)
    bad = np.flatnonzero(np.abs(norms - 1.0) > QUATERNION_NORM_TOLERANCE)
    if bad.size:
        raise TrajectoryReadError(
            f"{spec}: pose {bad[0]} (t = {stamps[bad[0]]:.6f}) has a quaternion of norm "
            f"{norms[bad[0]]:.4f}, not a unit quaternion: wrong format or column order?")
    quaternions = quaternions / norms[:, None]

    warnings = []
    # Stable sort, then keep the last pose of every repeated stamp (a re-published state).
    order = np.argsort(stamps, kind="stable")
    if np.any(order != np.arange(stamps.size)):
        warnings.append(f"{spec}: timestamps were not in increasing order; sorted them")
    stamps, positions, quaternions = stamps[order], positions[order], quaternions[order]
    keep = np.append(np.diff(stamps) > 0.0, True)
    if not np.all(keep):
        warnings.append(f"{spec}: dropped {np.count_nonzero(~keep)} poses with repeated timestamps")
        stamps, positions, quaternions = stamps[keep], positions[keep], quaternions[keep]
    return PoseTrajectory3D(positions_xyz=positions, orientations_quat_wxyz=quaternions,
                            timestamps=stamps,
                            meta={"format": file_format, "source": spec, "warnings": warnings})


def write_tum(path, trajectory):
    """Writes a trajectory as TUM text (used by tests and to hand results to other tools)."""
    with open(path, "w", encoding="utf-8") as stream:
        stream.write("# timestamp(s) tx ty tz qx qy qz qw\n")
        for stamp, p, q in zip(trajectory.timestamps, trajectory.positions_xyz,
                               trajectory.orientations_quat_wxyz):
            stream.write(f"{stamp:.9f} {p[0]:.9f} {p[1]:.9f} {p[2]:.9f} "
                         f"{q[1]:.9f} {q[2]:.9f} {q[3]:.9f} {q[0]:.9f}\n")
