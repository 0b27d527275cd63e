"""Simulation orchestration: trajectory -> timelines -> IMU -> scene -> frames -> bag / ASL folder.

`prepare()` builds everything but the frames (tests use it to render single frames);
`run()` renders all frames in parallel worker processes and streams the outputs in time order.
The outputs are a pure function of the options (seed included) and the installed texture photos:
every random stream is seeded from the seed, each frame's pixel noise from (seed, frame index), so
the number of workers does not change a byte.
"""
import json
import multiprocessing
import os
import platform
import time
from dataclasses import asdict, dataclass, field
from typing import Optional, Sequence

import cv2
import numpy as np
from scipy.spatial.transform import Rotation

from . import builtin_trajectory
from . import hard_imaging
from .hard_imaging import HardFrames, HardImaging, SceneLighting, weaken_textures
from .imu_synthesis import (DEFAULT_GRAVITY, ImuMeasurements, read_imu_csv,
                            real_noise_on_trajectory, synthesize_imu)
from .outputs import GROUND_TRUTH_RATES_HZ, AslWriter, BagWriter, write_tum_ground_truth
from .renderer import Renderer, RenderSettings
from .scene import build_scene
from .sensor_config import DEFAULT_CAMERA_CONFIG, ImuNoise, load_camera_rig, load_imu_noise
from .smooth_trajectory import SmoothTrajectory
from .textures import MipAtlas, TextureSources, choose_texel_sizes, make_scene_textures
from .trajectory_io import read_trajectory

DEFAULT_BUILTIN_DURATION = 50.0
# Random streams derived from the seed, one per purpose (numpy SeedSequence entropy lists).
STREAM_SCENE, STREAM_TEXTURES, STREAM_PIXEL_NOISE, STREAM_IMU, STREAM_BIAS = range(5)
# Real camera stamps differ from 10-us-rounded TUM stamps by a few us: snap within this.
SNAP_TO_IMU_NS = 500_000


class SimulationError(ValueError):
    """Options or inputs that cannot be simulated; the message says why."""


@dataclass
class SimulationOptions:
    output_dir: str
    trajectory_path: Optional[str] = None  # None = the builtin procedural trajectory
    seed: int = 0
    start_offset: float = 0.0  # s after the first usable trajectory time
    duration: Optional[float] = None  # s; None = to the end (builtin: 50 s)
    real_imu_path: Optional[str] = None  # EuRoC imu0/data.csv to use instead of synthesis
    # With real_imu_path: keep only the real stream's noise above this frequency (Hz) and take
    # its motion from the ground truth (imu_synthesis.real_noise_on_trajectory). None = as is.
    real_imu_noise_cutoff_hz: Optional[float] = None
    imu_noise_path: Optional[str] = None  # EuRoC imu0/sensor.yaml (default: ADIS16448 figures)
    imu_noise_scale: float = 1.0  # scales white noise and random walks (0 = perfect IMU)
    initial_gyro_bias: Optional[Sequence[float]] = None  # None = random, sigma below
    initial_accel_bias: Optional[Sequence[float]] = None
    initial_gyro_bias_sigma: float = 0.01  # rad/s per axis
    initial_accel_bias_sigma: float = 0.05  # m/s^2 per axis
    gravity: float = DEFAULT_GRAVITY
    camera_config_path: str = DEFAULT_CAMERA_CONFIG
    knot_spacing: float = 0.1  # s, trajectory smoothing resolution
    pixel_noise_sigma: float = 2.0
    vignetting: float = 0.3
    edge_supersampling: int = 3
    texel_budget: float = 40e6
    clearance: float = 1.0  # m kept free between boxes and the path
    # Shared scene: the room, boxes and textures are built around these trajectories (all of
    # them, whole length) instead of the rendered one, so several bags see one scene when they
    # name the same files in the same order with the same scene seed. Empty = the rendered path.
    scene_trajectory_paths: Sequence[str] = ()
    scene_seed: Optional[int] = None  # seeds the scene and textures; None = seed
    ground_truth_topic: str = "auto"  # auto | vicon | leica | none
    write_bag: bool = True
    write_asl: bool = True
    bag_name: Optional[str] = None  # default: <basename of output_dir>.bag
    workers: int = 2
    hard_imaging: HardImaging = HardImaging()  # blur, rolling shutter, exposure, noise, textures

    def validate(self):
        if self.trajectory_path is None and self.real_imu_path is not None:
            raise SimulationError("--real-imu needs the matching --trajectory (its ground truth)")
        if self.real_imu_noise_cutoff_hz is not None:
            if self.real_imu_path is None:
                raise SimulationError("--real-imu-noise-only needs --real-imu")
            if not self.real_imu_noise_cutoff_hz > 0:
                raise SimulationError(f"--real-imu-noise-only: cutoff must be positive, got "
                                      f"{self.real_imu_noise_cutoff_hz}")
        if self.duration is not None and not self.duration > 0:
            raise SimulationError(f"duration must be positive, got {self.duration}")
        if not self.start_offset >= 0:
            raise SimulationError(f"start offset must be >= 0, got {self.start_offset}")
        if self.ground_truth_topic not in ("auto", "vicon", "leica", "none"):
            raise SimulationError(f"ground-truth topic style '{self.ground_truth_topic}' is not "
                                  f"one of auto, vicon, leica, none")
        for path in self.scene_trajectory_paths:
            if not os.path.isfile(path):
                raise SimulationError(f"scene trajectory '{path}' does not exist")
        if self.workers < 1:
            raise SimulationError(f"workers must be >= 1, got {self.workers}")
        if not self.texel_budget > 1e5:
            raise SimulationError(f"texel budget {self.texel_budget} is too small")
        for name in ("initial_gyro_bias", "initial_accel_bias"):
            value = getattr(self, name)
            if value is not None and len(value) != 3:
                raise SimulationError(f"{name} needs 3 values, got {len(value)}")
        try:
            self.hard_imaging.validate()
        except ValueError as error:
            raise SimulationError(str(error)) from error

    def ground_truth_style(self):
        if self.ground_truth_topic != "auto":
            return self.ground_truth_topic
        name = os.path.basename(self.trajectory_path or "")
        return "leica" if name.upper().startswith("MH") else "vicon"


@dataclass
class GroundTruth:
    stamps_ns: np.ndarray
    positions: np.ndarray
    rotations: Rotation
    velocities: np.ndarray
    gyro_biases: np.ndarray
    accel_biases: np.ndarray


@dataclass
class Simulation:
    options: SimulationOptions
    rig: object
    trajectory: SmoothTrajectory
    imu: ImuMeasurements
    imu_noise: ImuNoise
    camera_stamps_ns: np.ndarray
    camera_rotations: np.ndarray  # R_wc (N, 3, 3)
    camera_positions: np.ndarray  # p_wc (N, 3)
    ground_truth: GroundTruth
    scene: object
    renderer: Renderer
    texture_sources: TextureSources
    timings: dict = field(default_factory=dict)
    hard_frames: Optional[HardFrames] = None  # set when hard-image effects change the frames
    weak_texture_surfaces: Sequence[int] = ()

    def render_frame(self, index):
        if self.hard_frames is not None:
            return self.hard_frames.render_frame(index)
        rng = np.random.default_rng([self.options.seed, STREAM_PIXEL_NOISE, int(index)])
        image, _ = self.renderer.render(self.camera_rotations[index],
                                        self.camera_positions[index], rng)
        return image


def _poses_and_trajectory(options):
    if options.trajectory_path is None:
        duration = options.duration or DEFAULT_BUILTIN_DURATION
        poses = builtin_trajectory.builtin_poses(options.start_offset + duration)
        trajectory = SmoothTrajectory(poses, options.knot_spacing)
        begin_ns = builtin_trajectory.DEFAULT_START_NS + int(round(options.start_offset * 1e9))
        return poses, trajectory, begin_ns, begin_ns + int(round(duration * 1e9))
    poses = read_trajectory(options.trajectory_path)
    try:
        # With a real IMU the images must sit exactly on the ground-truth poses: interpolate.
        trajectory = SmoothTrajectory(poses, options.knot_spacing,
                                      interpolate=options.real_imu_path is not None)
    except ValueError as error:
        raise SimulationError(f"{options.trajectory_path}: {error}") from error
    valid_begin, valid_end = trajectory.valid_interval
    begin_ns = trajectory.origin_ns + int(np.ceil((valid_begin + options.start_offset) * 1e9))
    end_ns = trajectory.origin_ns + int(np.floor(valid_end * 1e9))
    if options.duration is not None:
        end_ns = min(end_ns, begin_ns + int(round(options.duration * 1e9)))
    if end_ns - begin_ns < 1e9:
        raise SimulationError(f"less than 1 s of trajectory remains after the start offset "
                              f"({(end_ns - begin_ns) * 1e-9:.3f} s)")
    return poses, trajectory, begin_ns, end_ns


def _synthetic_timelines(begin_ns, end_ns, imu_rate, camera_rate):
    imu_step = int(round(1e9 / imu_rate))
    imu_stamps = np.arange(begin_ns, end_ns + 1, imu_step, dtype=np.int64)
    ratio = imu_rate / camera_rate
    if abs(ratio - round(ratio)) > 1e-9:
        raise SimulationError(f"IMU rate {imu_rate} Hz is not a multiple of the camera rate "
                              f"{camera_rate} Hz")
    return imu_stamps, imu_stamps[::int(round(ratio))]


def _real_imu_timelines(poses, imu, begin_ns, end_ns, camera_rate):
    """Images at the ground-truth stamps (the real camera stamps), thinned to the camera rate and
    snapped onto the IMU clock where a TUM file rounded them."""
    stamps = poses.stamps_ns[(poses.stamps_ns >= begin_ns) & (poses.stamps_ns <= end_ns)]
    chosen, last = [], None
    for stamp in stamps:
        if last is None or stamp - last >= 0.9e9 / camera_rate:
            chosen.append(stamp)
            last = stamp
    chosen = np.array(chosen, dtype=np.int64)
    nearest = np.clip(np.searchsorted(imu.stamps_ns, chosen), 1, len(imu) - 1)
    left, right = imu.stamps_ns[nearest - 1], imu.stamps_ns[nearest]
    closest = np.where(chosen - left <= right - chosen, left, right)
    camera_stamps = np.where(np.abs(closest - chosen) <= SNAP_TO_IMU_NS, closest, chosen)
    # The spline holds between its first and last pose; snapping may step just outside.
    inside = ((camera_stamps >= max(imu.stamps_ns[0], poses.stamps_ns[0])) &
              (camera_stamps <= min(imu.stamps_ns[-1], poses.stamps_ns[-1])))
    camera_stamps = np.unique(camera_stamps[inside])
    if len(camera_stamps) < 2:
        raise SimulationError("the real IMU stream does not overlap the trajectory window")
    keep = (imu.stamps_ns >= camera_stamps[0]) & (imu.stamps_ns <= camera_stamps[-1])
    return imu.select(keep), camera_stamps


def _imu(options, trajectory, imu_stamps):
    noise = load_imu_noise(options.imu_noise_path) if options.imu_noise_path else ImuNoise()
    noise = noise.scaled(options.imu_noise_scale)
    bias_rng = np.random.default_rng([options.seed, STREAM_BIAS])
    gyro_bias = options.initial_gyro_bias
    if gyro_bias is None:
        gyro_bias = bias_rng.normal(0.0, options.initial_gyro_bias_sigma, 3)
    accel_bias = options.initial_accel_bias
    if accel_bias is None:
        accel_bias = bias_rng.normal(0.0, options.initial_accel_bias_sigma, 3)
    imu = synthesize_imu(trajectory, imu_stamps, noise,
                         np.random.default_rng([options.seed, STREAM_IMU]), options.gravity,
                         gyro_bias, accel_bias)
    return imu, noise


def _estimated_biases(trajectory, poses, stamps_ns):
    """The biases a ground-truth file estimated, at the stamps (zero where it has none)."""
    if not poses.has_biases():
        return np.zeros((len(stamps_ns), 3)), np.zeros((len(stamps_ns), 3))
    source = trajectory.relative_seconds(poses.stamps_ns)
    target = trajectory.relative_seconds(stamps_ns)
    gyro_biases = np.stack([np.interp(target, source, poses.gyro_biases[:, a])
                            for a in range(3)], axis=1)
    accel_biases = np.stack([np.interp(target, source, poses.accel_biases[:, a])
                             for a in range(3)], axis=1)
    return gyro_biases, accel_biases


def _real_imu(options, trajectory, poses, imu):
    """The real stream as recorded, or its noise on the ground truth's motion."""
    if options.real_imu_noise_cutoff_hz is None:
        return imu
    if not poses.has_biases():
        raise SimulationError(f"--real-imu-noise-only needs the ground truth's bias estimates "
                              f"(a EuRoC state csv); '{options.trajectory_path}' has none")
    gyro_biases, accel_biases = _estimated_biases(trajectory, poses, imu.stamps_ns)
    try:
        return real_noise_on_trajectory(trajectory, imu, options.real_imu_noise_cutoff_hz,
                                        gyro_biases, accel_biases, options.gravity)
    except ValueError as error:
        raise SimulationError(f"--real-imu-noise-only: {error}") from error


def _ground_truth(trajectory, imu, poses):
    sample = trajectory.evaluate_ns(imu.stamps_ns)
    if imu.gyro_bias is not None:
        gyro_biases, accel_biases = imu.gyro_bias, imu.accel_bias
    else:  # real IMU: the biases the ground-truth file estimated
        gyro_biases, accel_biases = _estimated_biases(trajectory, poses, imu.stamps_ns)
    return GroundTruth(imu.stamps_ns, sample.positions, sample.rotations, sample.velocities,
                       gyro_biases, accel_biases)


def camera_poses(trajectory, rig, stamps_ns):
    """R_wc = R_wb R_bc and p_wc = p_wb + R_wb t_bc at the stamps."""
    sample = trajectory.evaluate_ns(stamps_ns)
    rotation_wb = sample.rotations.as_matrix()
    rotations = rotation_wb @ rig.rotation_body_camera
    positions = sample.positions + rotation_wb @ rig.translation_body_camera
    return rotations, positions


def _shared_scene_paths(options, rig):
    """Body + camera positions (IMU rate) and camera positions (camera rate) along the whole of
    every scene trajectory, sampled the same way whatever is rendered (no interpolation option,
    no start offset or duration), so every bag of a shared scene builds the same room."""
    paths, cameras = [], []
    imu_rate = ImuNoise().rate_hz
    for trajectory_path in options.scene_trajectory_paths:
        try:
            trajectory = SmoothTrajectory(read_trajectory(trajectory_path), options.knot_spacing)
        except ValueError as error:
            raise SimulationError(f"{trajectory_path}: {error}") from error
        valid_begin, valid_end = trajectory.valid_interval
        begin_ns = trajectory.origin_ns + int(np.ceil(valid_begin * 1e9))
        end_ns = trajectory.origin_ns + int(np.floor(valid_end * 1e9))
        imu_stamps, camera_stamps = _synthetic_timelines(begin_ns, end_ns, imu_rate, rig.rate_hz)
        paths.append(trajectory.evaluate_ns(imu_stamps).positions)
        paths.append(camera_poses(trajectory, rig, imu_stamps)[1])
        cameras.append(camera_poses(trajectory, rig, camera_stamps)[1])
    return np.concatenate(paths), np.concatenate(cameras)


def _check_path_fits_scene(scene, path, options):
    """The rendered path must lie in the shared room, clear of its boxes."""
    outside = ~scene.contains(path)
    blocked = [box for box in scene.boxes if np.min(box.distance(path)) < 0.5 * options.clearance]
    if np.any(outside) or blocked:
        raise SimulationError(
            f"the rendered trajectory leaves the shared scene built from "
            f"{', '.join(options.scene_trajectory_paths)} ({int(np.sum(outside))} path points "
            f"outside the room, {len(blocked)} boxes closer than {0.5 * options.clearance:g} m): "
            f"name it in --scene-from too")


def prepare(options, log=print):
    options.validate()
    started = time.perf_counter()
    try:
        rig = load_camera_rig(options.camera_config_path)
    except ValueError as error:
        raise SimulationError(str(error)) from error
    poses, trajectory, begin_ns, end_ns = _poses_and_trajectory(options)
    if options.real_imu_path is not None:
        try:
            real_imu = read_imu_csv(options.real_imu_path)
        except ValueError as error:
            raise SimulationError(str(error)) from error
        imu, camera_stamps = _real_imu_timelines(poses, real_imu, begin_ns, end_ns, rig.rate_hz)
        imu = _real_imu(options, trajectory, poses, imu)
        noise = (load_imu_noise(options.imu_noise_path) if options.imu_noise_path
                 else ImuNoise())
    else:
        imu_stamps, camera_stamps = _synthetic_timelines(begin_ns, end_ns, ImuNoise().rate_hz,
                                                         rig.rate_hz)
        imu, noise = _imu(options, trajectory, imu_stamps)
    ground_truth = _ground_truth(trajectory, imu, poses)
    rotations_wc, positions_wc = camera_poses(trajectory, rig, camera_stamps)

    # Scene around the path actually travelled (or the shared scene's paths), textures sharp at
    # the closest approaches of the camera.
    path = np.concatenate([ground_truth.positions, camera_poses(trajectory, rig,
                                                                imu.stamps_ns)[1]])
    texel_points = positions_wc
    if options.scene_trajectory_paths:
        rendered_path = path
        path, texel_points = _shared_scene_paths(options, rig)
    scene_seed = options.seed if options.scene_seed is None else options.scene_seed
    scene = build_scene(path, np.random.default_rng([scene_seed, STREAM_SCENE]),
                        clearance=options.clearance)
    if options.scene_trajectory_paths:
        _check_path_fits_scene(scene, rendered_path, options)
    sources = TextureSources()
    if not sources.photo_paths:
        log("[vins_sim] warning: no photo textures found (install python3-skimage or "
            "matplotlib); using procedural textures only")
    texel_sizes = choose_texel_sizes(scene, texel_points, rig.camera.fx, options.texel_budget)
    images = make_scene_textures(scene, texel_sizes,
                                 np.random.default_rng([scene_seed, STREAM_TEXTURES]), sources)
    hard = options.hard_imaging
    weak_surfaces = ()
    if hard.weak_texture_fraction > 0:
        images, weak_surfaces = weaken_textures(
            images, hard.weak_texture_fraction, hard.weak_texture_contrast,
            np.random.default_rng([scene_seed, hard_imaging.STREAM_WEAK_TEXTURES]))
    atlas = MipAtlas(images, [(s.width, s.height) for s in scene.surfaces])
    lighting = (SceneLighting(scene, hard, np.random.default_rng(
        [scene_seed, hard_imaging.STREAM_LIGHTING])) if hard.varies_lighting else None)
    settings = RenderSettings(options.pixel_noise_sigma, options.vignetting,
                              options.edge_supersampling)
    renderer = Renderer(rig.camera, scene, atlas, settings, lighting)
    simulation = Simulation(options, rig, trajectory, imu, noise, camera_stamps, rotations_wc,
                            positions_wc, ground_truth, scene, renderer, sources)
    simulation.weak_texture_surfaces = [int(s) for s in weak_surfaces]
    if hard.changes_frames:
        simulation.hard_frames = HardFrames(
            simulation, hard, lambda stamps: camera_poses(trajectory, rig, stamps), log)
    simulation.timings["prepare_s"] = time.perf_counter() - started
    simulation.timings["texels"] = atlas.texel_count
    return simulation


# Forked rendering workers inherit the prepared simulation (textures shared copy-on-write).
_WORKER_SIMULATION = None


def _worker_init():
    cv2.setNumThreads(1)


def _render_for_output(index):
    simulation = _WORKER_SIMULATION
    image = simulation.render_frame(index)
    png = None
    if simulation.options.write_asl:
        ok, encoded = cv2.imencode(".png", image)
        if not ok:
            raise RuntimeError(f"PNG encoding of frame {index} failed")
        png = encoded.tobytes()
    return image, png


def _frames(simulation):
    """Yields (image, png bytes) in frame order, rendered by `workers` processes."""
    global _WORKER_SIMULATION
    _WORKER_SIMULATION = simulation
    count = len(simulation.camera_stamps_ns)
    workers = simulation.options.workers
    if workers == 1 or "fork" not in multiprocessing.get_all_start_methods():
        for index in range(count):
            yield _render_for_output(index)
        return
    with multiprocessing.get_context("fork").Pool(workers, initializer=_worker_init) as pool:
        yield from pool.imap(_render_for_output, range(count), chunksize=2)


def ground_truth_message_stamps(simulation, style):
    """Ground-truth topic stamps: Vicon at 100 Hz, Leica at 20 Hz, on the IMU clock."""
    stamps = simulation.imu.stamps_ns
    step = max(1, int(round(simulation.imu_noise.rate_hz / GROUND_TRUTH_RATES_HZ[style])))
    return stamps[::step]


def run(options, log=print):
    started = time.perf_counter()
    simulation = prepare(options, log)
    os.makedirs(options.output_dir, exist_ok=True)
    style = options.ground_truth_style()
    frame_count = len(simulation.camera_stamps_ns)
    duration = (simulation.camera_stamps_ns[-1] - simulation.camera_stamps_ns[0]) * 1e-9
    log(f"[vins_sim] {frame_count} frames, {len(simulation.imu)} IMU samples, {duration:.1f} s; "
        f"scene: {len(simulation.scene.boxes)} boxes, {simulation.timings['texels'] / 1e6:.1f} M "
        f"texels; prepared in {simulation.timings['prepare_s']:.1f} s")

    bag_path = None
    bag = asl = None
    if options.write_bag:
        bag_name = options.bag_name or os.path.basename(os.path.normpath(options.output_dir)) + ".bag"
        bag_path = os.path.join(options.output_dir, bag_name)
        bag = BagWriter(bag_path)
    if options.write_asl:
        asl = AslWriter(options.output_dir)

    gt_stamps = (ground_truth_message_stamps(simulation, style) if style != "none"
                 else np.empty(0, np.int64))
    gt_sample = simulation.trajectory.evaluate_ns(gt_stamps) if len(gt_stamps) else None
    events = [(int(s), 0, 0, i) for i, s in enumerate(simulation.imu.stamps_ns)]
    events += [(int(s), 1, 1, i) for i, s in enumerate(gt_stamps)]
    events += [(int(s), 2, 2, i) for i, s in enumerate(simulation.camera_stamps_ns)]
    events.sort()

    render_started = time.perf_counter()
    frames = _frames(simulation)
    imu = simulation.imu
    gt_quaternions = gt_sample.rotations.as_quat() if gt_sample is not None else None
    rendered = 0
    try:
        for stamp, _, kind, index in events:
            if kind == 0:
                if bag:
                    bag.write_imu(stamp, imu.gyro[index], imu.accel[index])
            elif kind == 1:
                if bag:
                    bag.write_ground_truth(style, stamp, gt_sample.positions[index],
                                           gt_quaternions[index])
            else:
                image, png = next(frames)
                if bag:
                    bag.write_image(stamp, image)
                if asl:
                    asl.write_image_png(stamp, png)
                rendered += 1
                if rendered % 200 == 0 or rendered == frame_count:
                    elapsed = time.perf_counter() - render_started
                    log(f"[vins_sim] {rendered}/{frame_count} frames, "
                        f"{elapsed / rendered:.3f} s per frame")
    finally:
        frames.close()
        if bag:
            bag.close()
        if asl:
            asl.close()
    render_seconds = time.perf_counter() - render_started

    ground_truth = simulation.ground_truth
    if asl:
        asl.write_imu(imu)
        asl.write_ground_truth(ground_truth.stamps_ns, ground_truth.positions,
                               ground_truth.rotations, ground_truth.velocities,
                               ground_truth.gyro_biases, ground_truth.accel_biases)
        imu_comment = "Simulated ADIS16448-like IMU (vins_sim)"
        if options.real_imu_path:
            imu_comment = "Real EuRoC IMU stream (" + os.path.basename(options.real_imu_path) + ")"
            if options.real_imu_noise_cutoff_hz is not None:
                imu_comment += (f": its noise above {options.real_imu_noise_cutoff_hz:g} Hz on "
                                f"the ground truth's motion")
        asl.write_sensor_yamls(simulation.rig, simulation.imu_noise, imu_comment)
    tum_path = os.path.join(options.output_dir, "groundtruth.tum")
    write_tum_ground_truth(tum_path, ground_truth.stamps_ns, ground_truth.positions,
                           ground_truth.rotations)

    total_seconds = time.perf_counter() - started
    summary = {
        "frames": frame_count,
        "imu_samples": len(imu),
        "duration_s": duration,
        "prepare_s": simulation.timings["prepare_s"],
        "render_and_write_s": render_seconds,
        "seconds_per_frame": render_seconds / max(1, frame_count),
        "total_s": total_seconds,
        "seconds_per_simulated_second": total_seconds / max(duration, 1e-9),
        "bag": bag_path,
        "ground_truth_tum": tum_path,
    }
    _write_info(simulation, summary, style)
    log(f"[vins_sim] done in {total_seconds:.1f} s: {summary['seconds_per_frame']:.3f} s per "
        f"frame ({options.workers} workers), {summary['seconds_per_simulated_second']:.2f} s "
        f"per simulated second")
    return summary


def _write_info(simulation, summary, style):
    scene = simulation.scene
    info = {
        "generator": "vins_sim",
        "options": asdict(simulation.options),
        "ground_truth_topic_style": style,
        "camera": asdict(simulation.rig.camera),
        "imu_noise": asdict(simulation.imu_noise),
        "room_min": scene.room_min.tolist(),
        "room_max": scene.room_max.tolist(),
        "boxes": [{"center": b.center.tolist(), "half_extents": b.half_extents.tolist(),
                   "yaw": b.yaw} for b in scene.boxes],
        "texture_sources": simulation.texture_sources.describe(),
        "weak_texture_surfaces": list(simulation.weak_texture_surfaces),
        "machine": {"cpus": os.cpu_count(), "platform": platform.platform(),
                    "numpy": np.__version__, "opencv": cv2.__version__},
        "summary": summary,
    }
    frames = simulation.hard_frames
    if frames is not None:
        info["hard_frames"] = {"exposure_factor": frames.factors.tolist(),
                               "exposure_s": frames.exposures.tolist(),
                               "blur_samples": frames.sample_counts.tolist()}
    with open(os.path.join(simulation.options.output_dir, "sim_info.json"), "w") as handle:
        json.dump(info, handle, indent=2, default=float)
