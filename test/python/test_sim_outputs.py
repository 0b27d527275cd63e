"""Simulator: the command line and its outputs (ROS bag, ASL folder, TUM), determinism,
real-IMU mode."""
import hashlib
import os
import subprocess
import sys

import cv2
import numpy as np
import pytest

from conftest import REPO_DIR, figure, shared_data
from vins_sim.imu_synthesis import read_imu_csv
from vins_sim.outputs import BagWriter
from vins_sim.sensor_config import load_camera_rig, load_imu_noise
from vins_sim.trajectory_io import read_trajectory

SCRIPT = os.path.join(REPO_DIR, "support_files", "scripts", "simulate_euroc.py")
DURATION = 1.0
FAST = ["--texel-budget", "8"]  # small textures: these tests check files, not image quality


def simulate(out_dir, *arguments):
    command = [sys.executable, SCRIPT, "--out", str(out_dir), *arguments]
    result = subprocess.run(command, capture_output=True, text=True, timeout=300)
    return result


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim") / "run_a"
    result = simulate(out, "--duration", str(DURATION), "--seed", "5", "--workers", "2", *FAST)
    assert result.returncode == 0, result.stderr
    return out


def _bag_messages(path):
    import rosbag
    with rosbag.Bag(str(path)) as bag:
        topics = bag.get_type_and_topic_info().topics
        messages = [(topic, message, t.to_nsec()) for topic, message, t in bag.read_messages()]
    return topics, messages


def test_bag_topics_types_counts_and_rates(default_run):
    topics, messages = _bag_messages(default_run / "run_a.bag")
    expected_types = {"/cam0/image_raw": "sensor_msgs/Image", "/imu0": "sensor_msgs/Imu",
                      "/vicon/firefly_sbx/firefly_sbx": "geometry_msgs/TransformStamped"}
    assert {name: info.msg_type for name, info in topics.items()} == expected_types
    counts = {name: info.message_count for name, info in topics.items()}
    assert counts == {"/cam0/image_raw": 21, "/imu0": 201, "/vicon/firefly_sbx/firefly_sbx": 101}
    stamps = {name: [] for name in expected_types}
    record_mismatch = 0
    for topic, message, record_ns in messages:
        stamp = message.header.stamp.to_nsec()
        stamps[topic].append(stamp)
        record_mismatch += stamp != record_ns
    order = [message.header.stamp.to_nsec() for _, message, _ in messages]
    for topic, rate in (("/cam0/image_raw", 20.0), ("/imu0", 200.0),
                        ("/vicon/firefly_sbx/firefly_sbx", 100.0)):
        period = np.diff(stamps[topic]) * 1e-9
        figure(f"{topic} rate", f"{1.0 / period.mean():.3f} Hz", f"{rate:g} Hz +- 0.1%")
        assert abs(1.0 / period.mean() / rate - 1.0) < 1e-3 and period.min() > 0
    figure("messages whose record time differs from the header stamp", record_mismatch, 0)
    assert record_mismatch == 0 and order == sorted(order)
    image = next(m for t, m, _ in messages if t == "/cam0/image_raw")
    assert (image.encoding, image.width, image.height, image.step) == ("mono8", 752, 480, 752)
    assert image.header.frame_id == "cam0" and len(image.data) == 752 * 480
    imu = next(m for t, m, _ in messages if t == "/imu0")
    assert imu.header.frame_id == "imu4" and imu.orientation_covariance[0] == -1.0


def test_asl_folder_parses_and_matches_the_bag(default_run):
    mav0 = default_run / "mav0"
    _, messages = _bag_messages(default_run / "run_a.bag")
    images = [(m.header.stamp.to_nsec(), m) for t, m, _ in messages if t == "/cam0/image_raw"]
    rows = [line.split(",") for line in (mav0 / "cam0" / "data.csv").read_text().splitlines()]
    assert rows[0] == ["#timestamp [ns]", "filename"]
    assert [int(r[0]) for r in rows[1:]] == [s for s, _ in images]
    for (stamp, message), row in zip(images[::10], rows[1::10]):
        png = cv2.imread(str(mav0 / "cam0" / "data" / row[1]), cv2.IMREAD_UNCHANGED)
        assert png.dtype == np.uint8 and png.tobytes() == bytes(message.data)
    imu = read_imu_csv(str(mav0 / "imu0" / "data.csv"))
    bag_imu = [m for t, m, _ in messages if t == "/imu0"]
    bag_gyro = np.array([[m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z]
                         for m in bag_imu])
    assert np.array_equal(imu.gyro, bag_gyro)  # exact text round trip
    assert np.array_equal(imu.stamps_ns, [m.header.stamp.to_nsec() for m in bag_imu])
    truth = read_trajectory(str(mav0 / "state_groundtruth_estimate0" / "data.csv"))
    tum = read_trajectory(str(default_run / "groundtruth.tum"))
    assert truth.has_biases() and len(truth) == len(imu) == len(tum)
    gt_gap = np.abs(truth.positions - tum.positions).max()
    figure("ASL ground truth vs TUM ground truth", f"{gt_gap:.1e} m", "1e-8 m")
    assert gt_gap < 1e-8 and np.array_equal(truth.stamps_ns, tum.stamps_ns)
    # Velocity column = derivative of the position column (the truth is one smooth trajectory).
    numeric = np.gradient(truth.positions, truth.seconds, axis=0)[5:-5]
    velocity_gap = np.abs(numeric - truth.velocities[5:-5]).max()
    figure("ground-truth velocity vs differentiated position", f"{velocity_gap:.1e} m/s",
           "1e-3 m/s")
    assert velocity_gap < 1e-3
    rig, reference = load_camera_rig(str(mav0 / "cam0" / "sensor.yaml")), load_camera_rig()
    assert rig.camera == reference.camera
    assert np.allclose(rig.rotation_body_camera, reference.rotation_body_camera, atol=1e-12)
    noise = load_imu_noise(str(mav0 / "imu0" / "sensor.yaml"))
    assert noise.rate_hz == 200.0 and abs(noise.gyroscope_noise_density - 1.6968e-4) < 1e-9


def _digest(folder):
    hasher = hashlib.sha256()
    for name in sorted(os.listdir(folder)):
        with open(os.path.join(folder, name), "rb") as handle:
            hasher.update(handle.read())
    return hasher.hexdigest()


def test_same_seed_gives_identical_bytes(default_run, tmp_path):
    again = tmp_path / "run_b"
    result = simulate(again, "--duration", str(DURATION), "--seed", "5", "--workers", "1",
                      "--no-bag", *FAST)
    assert result.returncode == 0, result.stderr
    other = tmp_path / "run_c"
    result = simulate(other, "--duration", "0.5", "--seed", "6", "--no-bag", *FAST)
    assert result.returncode == 0, result.stderr
    same_images = _digest(default_run / "mav0/cam0/data") == _digest(again / "mav0/cam0/data")
    for name in ("mav0/imu0/data.csv", "mav0/state_groundtruth_estimate0/data.csv",
                 "groundtruth.tum"):
        assert (default_run / name).read_bytes() == (again / name).read_bytes(), name
    first = sorted(os.listdir(default_run / "mav0/cam0/data"))[0]
    other_image = (other / "mav0/cam0/data" / first).read_bytes()
    figure("same seed, 2 vs 1 workers: identical image bytes", same_images, True)
    assert same_images
    assert other_image != (default_run / "mav0/cam0/data" / first).read_bytes()
    assert (other / "mav0/imu0/data.csv").read_bytes() != (
        default_run / "mav0/imu0/data.csv").read_bytes()


def test_real_imu_mode_keeps_the_real_stamps_and_samples(tmp_path):
    trajectory = shared_data("euroc_gt/V1_01_easy.txt")
    real_imu_path = shared_data("euroc_v101_micro/mav0/imu0/data.csv")
    real_cameras = shared_data("euroc_v101_micro/mav0/cam0/data.csv")
    out = tmp_path / "v101"
    result = simulate(out, "--trajectory", trajectory, "--real-imu", real_imu_path,
                      "--duration", "1.0", *FAST)
    assert result.returncode == 0, result.stderr
    stamps = [int(line.split(",")[0]) for line in
              (out / "mav0/cam0/data.csv").read_text().splitlines()[1:]]
    real = [int(line.split(",")[0]) for line in open(real_cameras).read().splitlines()[1:]]
    figure("real-IMU mode: image stamps equal to the real cam0 stamps",
           f"{sum(a == b for a, b in zip(stamps, real))}/{len(stamps)}", f"{len(stamps)}")
    assert len(stamps) == 21 and stamps == real[:len(stamps)]
    simulated = read_imu_csv(str(out / "mav0/imu0/data.csv"))
    original = read_imu_csv(real_imu_path)
    first = int(np.searchsorted(original.stamps_ns, simulated.stamps_ns[0]))
    window = slice(first, first + len(simulated))
    assert np.array_equal(simulated.stamps_ns, original.stamps_ns[window])
    assert np.array_equal(simulated.accel, original.accel[window])
    truth = read_trajectory(str(out / "mav0/state_groundtruth_estimate0/data.csv"))
    source = read_trajectory(shared_data("euroc_gt/V1_01_easy.csv"))
    at_images = np.searchsorted(truth.stamps_ns, stamps[:5])
    gap = np.abs(truth.positions[at_images] - source.positions[:5]).max()
    figure("real-IMU mode: ground truth at image times vs the input poses", f"{gap:.1e} m",
           "1e-5 m")
    assert gap < 1e-5


def test_leica_ground_truth_messages(tmp_path):
    import rosbag
    path = str(tmp_path / "leica.bag")
    writer = BagWriter(path)
    writer.write_ground_truth("leica", 1_000_000_000, [1.0, 2.0, 3.0], [0.0, 0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="out of order"):
        writer.write_imu(999_999_999, [0, 0, 0], [0, 0, 9.81])
    writer.close()
    with rosbag.Bag(path) as bag:
        (topic, message, _), = list(bag.read_messages())
    assert topic == "/leica/position" and message._type == "geometry_msgs/PointStamped"
    assert (message.point.x, message.point.y, message.point.z) == (1.0, 2.0, 3.0)


def test_command_line_rejects_bad_input(tmp_path):
    missing = simulate(tmp_path / "x", "--trajectory", str(tmp_path / "missing.txt"))
    assert missing.returncode == 2 and "missing.txt" in missing.stderr
    no_trajectory = simulate(tmp_path / "y", "--real-imu", str(tmp_path / "imu.csv"))
    assert no_trajectory.returncode == 2 and "--real-imu" in no_trajectory.stderr
    bad_duration = simulate(tmp_path / "z", "--duration", "-1")
    assert bad_duration.returncode == 2 and "duration" in bad_duration.stderr
