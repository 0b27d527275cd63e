"""measure_latency.py's statistics on arrivals with a known answer (latencies, percentiles, images
without odometry, outputs without input, stamp tolerance), the header parsing of raw messages, and
pipeline_launch.py's config redirection (shared with measure_node_cpu.py)."""
import os
import struct
import sys

import numpy as np
import pytest

from conftest import REPO_DIR, figure

sys.path.insert(0, os.path.join(REPO_DIR, "support_files", "scripts"))

from measure_latency import format_latency, header_stamp_ns, latency_statistics  # noqa: E402
from pipeline_launch import redirected_config  # noqa: E402

T0_NS = 1403715273262142976  # a EuRoC-like epoch: float seconds cannot hold it to the ns
PERIOD_NS = 50000000         # 20 Hz camera


def test_known_latencies_give_known_percentiles():
    # 10 images before the pipeline starts, then 100 with odometry (latency 1..100 ms, shuffled
    # receipt order), then 5 without; 2 odometry messages for images the probe never saw.
    arrivals_in, arrivals_out = {}, {}
    for k in range(115):
        arrivals_in[T0_NS + k * PERIOD_NS] = 10.0 + 0.05 * k
    latencies = np.random.default_rng(3).permutation(np.arange(1, 101))
    for k, latency in zip(range(10, 110), latencies):
        stamp = T0_NS + k * PERIOD_NS
        arrivals_out[stamp] = arrivals_in[stamp] + latency / 1000.0
    arrivals_out[T0_NS + 200 * PERIOD_NS] = 30.0
    arrivals_out[T0_NS - PERIOD_NS] = 9.0

    stats = latency_statistics(arrivals_in, arrivals_out)
    figure("p50 / p99 / max (ms)", "%.3f / %.3f / %.3f" % (stats["p50_ms"], stats["p99_ms"],
                                                           stats["max_ms"]),
           "50.5 / 99.01 / 100")
    assert stats["p50_ms"] == pytest.approx(np.percentile(np.arange(1, 101), 50), abs=1e-6)
    assert stats["p50_ms"] == pytest.approx(50.5, abs=1e-6)
    assert stats["p99_ms"] == pytest.approx(99.01, abs=1e-6)
    assert stats["max_ms"] == pytest.approx(100.0, abs=1e-6)
    assert stats["mean_ms"] == pytest.approx(50.5, abs=1e-6)
    assert stats["inputs"] == 115 and stats["outputs"] == 102
    assert stats["first_input_ns"] == T0_NS + 10 * PERIOD_NS
    assert stats["considered"] == 105      # the 10 before the first odometry are ignored
    assert stats["matched"] == 100
    assert stats["unmatched"] == 5         # "not processed"
    assert stats["fraction"] == pytest.approx(100 / 105)
    assert stats["unpaired_outputs"] == 2
    assert stats["duplicate_outputs"] == 0
    assert stats["max_stamp_difference_ns"] == 0

    line = format_latency("odometry", stats, "frames", "odometry", "1x, 0 busy loops")
    print(line)
    assert line == ("  figure: odometry latency p50 / p99 / max = 50.5 / 99.0 / 100.0 ms "
                    "(100 of 105 frames after the first odometry; 1x, 0 busy loops)")


def test_skipped_inputs_in_the_middle_count_as_not_processed():
    # Every other image gets an odometry (a tracker publishing at half the camera rate).
    arrivals_in = {T0_NS + k * PERIOD_NS: 0.05 * k for k in range(20)}
    arrivals_out = {T0_NS + k * PERIOD_NS: 0.05 * k + 0.020 for k in range(1, 20, 2)}
    stats = latency_statistics(arrivals_in, arrivals_out)
    assert stats["considered"] == 19 and stats["matched"] == 10 and stats["unmatched"] == 9
    assert stats["p50_ms"] == pytest.approx(20.0) and stats["max_ms"] == pytest.approx(20.0)


def test_stamps_rounded_through_double_seconds_pair_within_the_tolerance():
    # imu_propagate's stamp goes through double seconds: a few hundred ns off; 200 Hz IMU.
    period = 5000000
    arrivals_in = {T0_NS + k * period: 0.005 * k for k in range(40)}
    arrivals_out = {}
    for k in range(5, 40):
        stamp = T0_NS + k * period
        rounded = int(round(float(stamp * 1e-9) * 1e9))
        arrivals_out[rounded + (k % 3) * 100] = 0.005 * k + 0.001
    stats = latency_statistics(arrivals_in, arrivals_out)
    figure("largest stamp difference paired (ns)", stats["max_stamp_difference_ns"], "< 100000")
    assert 0 < stats["max_stamp_difference_ns"] < 100000
    assert stats["matched"] == 35 and stats["unmatched"] == 0 and stats["unpaired_outputs"] == 0
    assert stats["p99_ms"] == pytest.approx(1.0, abs=1e-6)

    # Exact matching only: the rounded stamps no longer pair.
    exact = latency_statistics(arrivals_in, arrivals_out, tolerance_ns=0)
    assert exact["matched"] < 35 and exact["unpaired_outputs"] == 35 - exact["matched"]
    # Half a period off is never the same message.
    shifted = {stamp + period // 2: t for stamp, t in arrivals_out.items()}
    assert latency_statistics(arrivals_in, shifted)["matched"] == 0


def test_a_second_output_for_one_input_is_a_duplicate_and_the_first_counts():
    arrivals_in = {T0_NS: 1.0, T0_NS + PERIOD_NS: 1.05}
    arrivals_out = {T0_NS: 1.01, T0_NS + 300: 1.5, T0_NS + PERIOD_NS: 1.08}
    stats = latency_statistics(arrivals_in, arrivals_out)
    assert stats["matched"] == 2 and stats["duplicate_outputs"] == 1
    assert stats["max_ms"] == pytest.approx(30.0)


def test_no_output_at_all():
    stats = latency_statistics({T0_NS: 1.0}, {})
    assert stats["matched"] == 0 and stats["considered"] == 0 and stats["fraction"] is None
    assert stats["p50_ms"] is None
    assert "n/a" in format_latency("odometry", stats, "frames", "odometry", "1x, 0 busy loops")


def test_header_stamp_of_a_serialized_message():
    secs, nsecs = divmod(T0_NS, 1000000000)
    raw = struct.pack("<III", 7, secs, nsecs) + struct.pack("<I", 4) + b"cam0" + b"\0" * 32
    assert header_stamp_ns(raw) == T0_NS
    # The real serializer, when genpy and the message packages are there.
    Image = pytest.importorskip("sensor_msgs.msg").Image
    genpy = pytest.importorskip("genpy")
    from io import BytesIO
    image = Image(height=1, width=2, encoding="mono8", step=2, data=b"\1\2")
    image.header.stamp = genpy.Time(secs, nsecs)
    image.header.frame_id = "cam0"
    buffer = BytesIO()
    image.serialize(buffer)
    assert header_stamp_ns(buffer.getvalue()) == T0_NS


def test_redirected_config_moves_the_outputs(tmp_path):
    config = tmp_path / "in.yaml"
    config.write_text('%YAML:1.0\nimu_topic: "/imu0"\noutput_path: "/tmp/vins_output/"\n'
                      'pose_graph_save_path: "/tmp/vins_output/pose_graph/"\n')
    out = tmp_path / "out"
    out.mkdir()
    path = redirected_config(str(config), str(out))
    assert path == str(out / "config.yaml")
    assert open(path).read() == ('%%YAML:1.0\nimu_topic: "/imu0"\noutput_path: "%s/"\n'
                                 'pose_graph_save_path: "%s/pose_graph/"\n' % (out, out))
