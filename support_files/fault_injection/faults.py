"""Sensor faults injected into a clean EuRoC-format bag, one faulty bag per fault class.

Each fault edits the bag's message list (topic, message, record time) from a start time `t0`
(seconds of sensor time) on. Ground-truth topics are never touched, so a faulty bag is scored
against the clean bag's ground truth; the only fault that moves sensor time is the clock jump,
whose shift is recorded in the fault's description so outputs can be mapped back (`unshift`).

The classes follow what real drivers and cables do: gaps (dropped USB packets, a stalled driver),
non-finite and spiking samples (bus errors), stamps that repeat or go backwards (clock glitches),
a clock that jumps forward on both streams (a re-synchronized sensor clock), and images that are
black, white, empty, the wrong size or the wrong encoding (auto-exposure failures, a
misconfigured driver), plus a restart request from the feature tracker.
"""
import copy
import math
from dataclasses import dataclass, field

import rospy

IMU_TOPIC = "/imu0"
IMAGE_TOPIC = "/cam0/image_raw"
RESTART_TOPIC = "/feature_tracker/restart"

# How long the image faults that corrupt frames (rather than drop them) last (s).
BAD_IMAGE_SPAN = 1.0


@dataclass
class Fault:
    name: str
    description: str
    start: float            # s, sensor time of the first affected message
    end: float              # s, sensor time at which the stream is clean again
    clock_shift: float = 0.0  # s added to every sensor stamp from `start` on (clock jump)
    extra: dict = field(default_factory=dict)

    def as_json(self):
        return {"name": self.name, "description": self.description, "start": self.start,
                "end": self.end, "clock_shift": self.clock_shift, **self.extra}


def unshift(stamp, fault):
    """A stamp of the faulty bag's clock -> the clean bag's (ground truth) clock."""
    if fault["clock_shift"] and stamp >= fault["start"] + fault["clock_shift"] - 1e-9:
        return stamp - fault["clock_shift"]
    return stamp


def _stamp(msg):
    return msg.header.stamp.to_sec()


def _set_stamp(msg, t):
    msg.header.stamp = rospy.Time.from_sec(t)


def _drop(messages, topic, t0, t1):
    return [m for m in messages if not (m[0] == topic and t0 <= _stamp(m[1]) < t1)]


def _edit(messages, topic, t0, t1, edit):
    """Replaces each message of `topic` stamped in [t0, t1) by edit(copy of it)."""
    out = []
    for topic_name, msg, record_time in messages:
        if topic_name == topic and t0 <= _stamp(msg) < t1:
            msg = edit(copy.deepcopy(msg))
        out.append((topic_name, msg, record_time))
    return out


def _first_after(messages, topic, t0, count):
    """Indices of the first `count` messages of `topic` stamped at or after t0."""
    indices = [i for i, m in enumerate(messages) if m[0] == topic and _stamp(m[1]) >= t0]
    return indices[:count]


def imu_gap(messages, t0, length):
    return _drop(messages, IMU_TOPIC, t0, t0 + length), Fault(
        "imu_gap_%.1fs" % length, "no IMU samples for %.1f s" % length, t0, t0 + length)


def image_gap(messages, t0, length):
    return _drop(messages, IMAGE_TOPIC, t0, t0 + length), Fault(
        "image_gap_%.1fs" % length, "no images for %.1f s" % length, t0, t0 + length)


def imu_non_finite_burst(messages, t0, count=20):
    """`count` consecutive IMU samples with NaN or Inf in one of their values."""
    messages = list(messages)
    indices = _first_after(messages, IMU_TOPIC, t0, count)
    poison = [float("nan"), float("inf"), -float("inf")]
    for k, i in enumerate(indices):
        topic, msg, record_time = messages[i]
        msg = copy.deepcopy(msg)
        if k % 2 == 0:
            msg.linear_acceleration.x = poison[k % 3]
        else:
            msg.angular_velocity.z = poison[k % 3]
        messages[i] = (topic, msg, record_time)
    end = _stamp(messages[indices[-1]][1])
    return messages, Fault("imu_nan_burst", "%d IMU samples with NaN/Inf values" % count, t0, end)


def imu_spikes(messages, t0, count=6, spacing=0.7):
    """Isolated samples with a large error on one axis: within the sensor's range (caught only by
    their neighbours) except one far outside it."""
    messages = list(messages)
    last = t0
    for k in range(count):
        i = _first_after(messages, IMU_TOPIC, t0 + k * spacing, 1)[0]
        topic, msg, record_time = messages[i]
        msg = copy.deepcopy(msg)
        if k == count - 1:
            msg.linear_acceleration.y += 400.0  # beyond any MEMS accelerometer's range
        elif k % 2 == 0:
            msg.linear_acceleration.z += 60.0 * (1 if k % 4 == 0 else -1)
        else:
            msg.angular_velocity.x += 12.0 * (1 if k % 3 == 0 else -1)
        messages[i] = (topic, msg, record_time)
        last = _stamp(msg)
    return messages, Fault("imu_spikes", "%d isolated IMU spikes (60 m/s^2, 12 rad/s, 400 m/s^2)"
                           % count, t0, last)


def stamps_backwards(messages, t0, topic, count=5, step_back=0.02):
    """`count` messages re-stamped `step_back` s before their predecessor."""
    messages = list(messages)
    indices = _first_after(messages, topic, t0, count + 1)
    previous = _stamp(messages[indices[0]][1])
    for i in indices[1:]:
        topic_name, msg, record_time = messages[i]
        msg = copy.deepcopy(msg)
        _set_stamp(msg, previous - step_back)
        messages[i] = (topic_name, msg, record_time)
    kind = "imu" if topic == IMU_TOPIC else "image"
    return messages, Fault("%s_stamps_backwards" % kind,
                           "%d %s stamps %.2f s older than their predecessor"
                           % (count, kind, step_back), t0, _stamp(messages[indices[-1]][1]))


def stamps_duplicated(messages, t0, topic, count=5):
    """`count` messages sent twice, and `count` more re-stamped with their predecessor's stamp."""
    out = []
    seen = 0
    previous = None
    for topic_name, msg, record_time in messages:
        if topic_name == topic and _stamp(msg) >= t0 and seen < 2 * count:
            if seen < count:
                out.append((topic_name, msg, record_time))
                out.append((topic_name, copy.deepcopy(msg), record_time))
            else:
                msg = copy.deepcopy(msg)
                _set_stamp(msg, previous)
                out.append((topic_name, msg, record_time))
            seen += 1
            previous = _stamp(msg)
            continue
        if topic_name == topic:
            previous = _stamp(msg)
        out.append((topic_name, msg, record_time))
    kind = "imu" if topic == IMU_TOPIC else "image"
    return out, Fault("%s_stamps_duplicated" % kind,
                      "%d %s messages sent twice, %d with a repeated stamp" % (count, kind, count),
                      t0, t0 + 1.0)


def clock_jump(messages, t0, shift=10.0):
    """From t0 on every IMU and image stamp is `shift` s later; the messages still arrive at the
    same (record) times, as when a sensor re-synchronizes its clock."""
    def shifted(msg):
        _set_stamp(msg, _stamp(msg) + shift)
        return msg
    messages = _edit(messages, IMU_TOPIC, t0, math.inf, shifted)
    messages = _edit(messages, IMAGE_TOPIC, t0, math.inf, shifted)
    return messages, Fault("clock_jump_%.0fs" % shift,
                           "IMU and image clocks jump %.0f s forward" % shift, t0, t0,
                           clock_shift=shift)


def _image_like(msg, data, width, height, encoding, step):
    msg.width, msg.height, msg.encoding, msg.step = width, height, encoding, step
    msg.data = data
    return msg


def bad_images(messages, t0, kind):
    """BAD_IMAGE_SPAN s of images replaced by a bad variant."""
    def edit(msg):
        w, h = msg.width, msg.height
        if kind == "black":
            return _image_like(msg, bytes(w * h), w, h, "mono8", w)
        if kind == "white":
            return _image_like(msg, b"\xff" * (w * h), w, h, "mono8", w)
        if kind == "empty":
            return _image_like(msg, b"", 0, 0, "mono8", 0)
        if kind == "wrong_size":
            half = bytes(msg.data)[: (w // 2) * (h // 2)]
            return _image_like(msg, half, w // 2, h // 2, "mono8", w // 2)
        if kind == "wrong_encoding":
            grey = bytes(msg.data)
            rgb = bytes(b for px in grey for b in (px, px, px))
            return _image_like(msg, rgb, w, h, "rgb8", 3 * w)
        raise ValueError("unknown bad image kind " + kind)
    return _edit(messages, IMAGE_TOPIC, t0, t0 + BAD_IMAGE_SPAN, edit), Fault(
        "image_%s" % kind, "%.0f s of %s images" % (BAD_IMAGE_SPAN, kind.replace("_", " ")),
        t0, t0 + BAD_IMAGE_SPAN)


def tracker_restart(messages, t0):
    """A restart request on /feature_tracker/restart, as the tracker sends after a stream jump."""
    from std_msgs.msg import Bool
    record_time = next(m[2] for m in messages if m[0] == IMAGE_TOPIC and _stamp(m[1]) >= t0)
    out = list(messages)
    index = next(i for i, m in enumerate(out) if m[2] >= record_time)
    out.insert(index, (RESTART_TOPIC, Bool(data=True), record_time))
    return out, Fault("tracker_restart", "one restart request from the feature tracker", t0, t0)


def extended_faults(messages, t0):
    """Harder variants beyond the CI suite: an IMU loss of 6 s, bridged by the images alone."""
    return [imu_gap(messages, t0, 6.0)]


def all_faults(messages, t0):
    """Every fault class, each applied to the clean message list: [(messages, Fault)]."""
    return [
        imu_gap(messages, t0, 0.2),
        imu_gap(messages, t0, 0.6),
        imu_gap(messages, t0, 3.0),
        imu_non_finite_burst(messages, t0),
        imu_spikes(messages, t0),
        stamps_backwards(messages, t0, IMU_TOPIC),
        stamps_duplicated(messages, t0, IMU_TOPIC),
        stamps_backwards(messages, t0, IMAGE_TOPIC, count=3, step_back=0.1),
        stamps_duplicated(messages, t0, IMAGE_TOPIC, count=3),
        clock_jump(messages, t0),
        image_gap(messages, t0, 0.5),
        image_gap(messages, t0, 2.0),
        bad_images(messages, t0, "black"),
        bad_images(messages, t0, "white"),
        bad_images(messages, t0, "empty"),
        bad_images(messages, t0, "wrong_size"),
        bad_images(messages, t0, "wrong_encoding"),
        tracker_restart(messages, t0),
    ]
