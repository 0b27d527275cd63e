"""Every input format parses to the same poses; bad files give errors naming file and line."""
import numpy as np
import pytest
from conftest import synthetic_ground_truth

from evaluation.trajectory_io import (TrajectoryReadError, detect_format, read_trajectory,
                                      split_source_spec, write_tum)

POSES = 40


@pytest.fixture(scope="module")
def reference():
    trajectory = synthetic_ground_truth(duration=2.0)
    assert trajectory.num_poses == POSES
    return trajectory


def _rows(trajectory):
    return zip(trajectory.timestamps, trajectory.positions_xyz, trajectory.orientations_quat_wxyz)


def _nanoseconds(stamp):
    return int(round(stamp * 1e9))


def write_vins_result(path, trajectory, with_velocity=True):
    """The estimator's vins_result_{no_,}loop.csv: integer ns, 5 decimals, trailing comma."""
    with open(path, "w") as stream:
        for stamp, p, q in _rows(trajectory):
            fields = [str(_nanoseconds(stamp))] + [f"{v:.5f}" for v in (*p, *q)]
            if with_velocity:
                fields += ["0.10000", "-0.20000", "0.00000"]
            stream.write(",".join(fields) + ",\n")


def write_euroc_csv(path, trajectory):
    with open(path, "w") as stream:
        stream.write("#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
                     "q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], "
                     "v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], "
                     "b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
                     "b_a_RS_S_z [m s^-2]\n")
        for stamp, p, q in _rows(trajectory):
            values = [f"{v:.6f}" for v in (*p, *q)] + ["0.0"] * 9
            stream.write(",".join([str(_nanoseconds(stamp))] + values) + "\n")


def write_odometry_bag(path, trajectory, topic="/vins_estimator/odometry"):
    import rosbag
    import rospy
    from nav_msgs.msg import Odometry
    from geometry_msgs.msg import PoseStamped
    with rosbag.Bag(path, "w") as bag:
        for stamp, p, q in _rows(trajectory):
            odometry = Odometry()
            odometry.header.stamp = rospy.Time.from_sec(stamp)
            odometry.header.frame_id = "world"
            odometry.pose.pose.position.x, odometry.pose.pose.position.y, \
                odometry.pose.pose.position.z = p
            o = odometry.pose.pose.orientation
            o.w, o.x, o.y, o.z = q
            bag.write(topic, odometry, odometry.header.stamp)
            pose = PoseStamped(header=odometry.header, pose=odometry.pose.pose)
            bag.write("/other/pose", pose, odometry.header.stamp)


def _max_difference(expected, actual):
    assert actual.num_poses == expected.num_poses
    return max(np.max(np.abs(actual.timestamps - expected.timestamps)),
               np.max(np.abs(actual.positions_xyz - expected.positions_xyz)),
               np.max(np.abs(actual.orientations_quat_wxyz - expected.orientations_quat_wxyz)))


@pytest.mark.parametrize("writer, file_name, expected_format, tolerance", [
    (lambda path, traj: write_vins_result(path, traj), "vins_result_no_loop.csv", "vins", 1e-5),
    (lambda path, traj: write_vins_result(path, traj, with_velocity=False),
     "vins_result_loop.csv", "vins", 1e-5),
    (write_euroc_csv, "data.csv", "euroc", 1e-6),
    (write_tum, "trajectory.txt", "tum", 1e-8),
])
def test_text_formats_parse(tmp_path, reference, writer, file_name, expected_format, tolerance,
                            figure):
    path = str(tmp_path / file_name)
    writer(path, reference)
    assert detect_format(path) == expected_format
    trajectory = read_trajectory(path)
    assert trajectory.meta["format"] == expected_format
    difference = _max_difference(reference, trajectory)
    figure(f"{expected_format} ({file_name}) round-trip max difference", difference, tolerance)
    assert difference < tolerance


def test_odometry_bag_parses(tmp_path, reference, figure):
    path = str(tmp_path / "run.bag")
    write_odometry_bag(path, reference)
    trajectory = read_trajectory(path + ":/vins_estimator/odometry")
    assert trajectory.meta["format"] == "bag"
    difference = _max_difference(reference, trajectory)
    figure("bag Odometry round-trip max difference", difference, 1e-8)
    assert difference < 1e-8
    assert _max_difference(reference, read_trajectory(path + ":/other/pose")) < 1e-8


def test_bag_topic_errors_list_the_pose_topics(tmp_path, reference):
    path = str(tmp_path / "run.bag")
    write_odometry_bag(path, reference)
    with pytest.raises(TrajectoryReadError, match="/other/pose, /vins_estimator/odometry"):
        read_trajectory(path)  # two pose topics: the user must choose
    with pytest.raises(TrajectoryReadError, match="no topic '/missing'"):
        read_trajectory(path + ":/missing")


def test_path_topic_uses_the_last_message(tmp_path, reference):
    import rosbag
    import rospy
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path
    path = str(tmp_path / "loop.bag")
    with rosbag.Bag(path, "w") as bag:
        for count in (5, POSES):  # a growing path: only the last one is the full trajectory
            message = Path()
            message.header.frame_id = "world"
            for stamp, p, q in list(_rows(reference))[:count]:
                pose = PoseStamped()
                pose.header.stamp = rospy.Time.from_sec(stamp)
                pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = p
                o = pose.pose.orientation
                o.w, o.x, o.y, o.z = q
                message.poses.append(pose)
            bag.write("/pose_graph/pose_graph_path", message, rospy.Time.from_sec(reference.timestamps[0]))
    assert _max_difference(reference, read_trajectory(path)) < 1e-8


def test_split_source_spec():
    assert split_source_spec("a/run.bag:/vins_estimator/odometry") == \
        ("a/run.bag", "/vins_estimator/odometry")
    assert split_source_spec("run.bag") == ("run.bag", None)
    assert split_source_spec("vins_result_loop.csv") == ("vins_result_loop.csv", None)


@pytest.mark.parametrize("content, message", [
    ("1403715524907143168,0.5,1.9,0.9,1,0,0,0,\n1403715524957143168,0.5,x,0.9,1,0,0,0,\n",
     r":2: malformed vins line, non-numeric"),
    ("1403715524907143168,0.5,1.9,0.9,1,0,0,\n", r":1: malformed vins line, expected at least 8"),
    ("1403715524907143168,0.5,nan,0.9,1,0,0,0,\n", r":1: NaN or infinite"),
    ("1403715524907143168,0.5,1.9,0.9,2,0,0,0,\n", r"not a unit quaternion"),
    ("# timestamp tx ty tz qx qy qz qw\n1.0 0 0 0 0 0 0\n", r":2: malformed TUM line, expected 8"),
    ("", r"file is empty"),
    ("# only a header\n", r"contains no poses"),
])
def test_malformed_files_name_file_and_line(tmp_path, content, message):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(TrajectoryReadError, match=message) as error:
        read_trajectory(str(path))
    assert str(path) in str(error.value)


def test_missing_and_binary_files_are_reported(tmp_path):
    with pytest.raises(TrajectoryReadError, match="no such file"):
        read_trajectory(str(tmp_path / "absent.csv"))
    binary = tmp_path / "image.png"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe")
    with pytest.raises(TrajectoryReadError, match="binary"):
        read_trajectory(str(binary))
    with pytest.raises(TrajectoryReadError, match="cannot open bag"):
        not_a_bag = tmp_path / "broken.bag"
        not_a_bag.write_text("not a bag")
        read_trajectory(str(not_a_bag))


def test_unsorted_and_repeated_stamps_are_sorted_with_a_warning(tmp_path):
    path = tmp_path / "unsorted.txt"
    path.write_text("3.0 3 0 0 0 0 0 1\n1.0 1 0 0 0 0 0 1\n2.0 2 0 0 0 0 0 1\n2.0 2.5 0 0 0 0 0 1\n")
    trajectory = read_trajectory(str(path))
    assert list(trajectory.timestamps) == [1.0, 2.0, 3.0]
    assert trajectory.positions_xyz[1, 0] == 2.5  # the later of the repeated poses is kept
    assert len(trajectory.meta["warnings"]) == 2
