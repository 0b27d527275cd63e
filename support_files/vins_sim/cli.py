"""Command line of support_files/scripts/simulate_euroc.py."""
import argparse
import dataclasses
import os
import sys

from . import hard_imaging
from .sensor_config import DEFAULT_CAMERA_CONFIG, SensorConfigError
from .simulation import DEFAULT_BUILTIN_DURATION, SimulationError, SimulationOptions, run
from .trajectory_io import TrajectoryFormatError


def build_parser():
    parser = argparse.ArgumentParser(
        description="Simulate a EuRoC-format visual-inertial dataset (ROS bag + ASL folder + TUM "
                    "ground truth) along the builtin or a given trajectory.")
    io = parser.add_argument_group("input / output")
    io.add_argument("--out", required=True, help="output folder (created)")
    io.add_argument("--trajectory", help="ground truth: EuRoC state csv or TUM text "
                                         "(default: builtin procedural trajectory)")
    io.add_argument("--real-imu", help="EuRoC imu0/data.csv to use instead of a synthesized IMU "
                                       "(images then at the ground truth's stamps)")
    io.add_argument("--real-imu-noise-only", type=float, metavar="HZ",
                    help="with --real-imu: keep the real stream's noise above HZ (vibration, "
                         "white noise) and take its motion below HZ, and its biases, from the "
                         "ground truth, so that images and IMU agree on the motion")
    io.add_argument("--start", type=float, default=0.0, help="start offset (s)")
    io.add_argument("--duration", type=float, help=f"length (s); default: the whole trajectory "
                                                   f"(builtin: {DEFAULT_BUILTIN_DURATION:g} s)")
    io.add_argument("--seed", type=int, default=0, help="scene, texture and noise seed")
    io.add_argument("--camera-config", default=DEFAULT_CAMERA_CONFIG,
                    help="estimator config or EuRoC cam0/sensor.yaml (default: %(default)s)")
    io.add_argument("--gt-topic", choices=["auto", "vicon", "leica", "none"], default="auto",
                    help="ground-truth topic: Vicon TransformStamped or Leica PointStamped "
                         "(auto: leica for MH* trajectories, else vicon)")
    io.add_argument("--no-bag", action="store_true", help="skip the ROS bag")
    io.add_argument("--no-asl", action="store_true", help="skip the ASL folder (mav0/)")
    io.add_argument("--bag-name", help="bag file name (default: <out folder name>.bag)")
    io.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1),
                    help="rendering processes (default: %(default)s)")
    imu = parser.add_argument_group("IMU")
    imu.add_argument("--imu-noise-yaml", help="EuRoC imu0/sensor.yaml with noise densities "
                                              "(default: the real ADIS16448 figures)")
    imu.add_argument("--imu-noise-scale", type=float, default=1.0,
                     help="scale white noise and bias random walks (0 = none)")
    imu.add_argument("--no-imu-noise", action="store_true",
                     help="perfect IMU: no noise, no random walk, zero initial biases")
    imu.add_argument("--gyro-bias", type=float, nargs=3, metavar=("X", "Y", "Z"),
                     help="initial gyroscope bias (rad/s; default: random, sigma 0.01)")
    imu.add_argument("--accel-bias", type=float, nargs=3, metavar=("X", "Y", "Z"),
                     help="initial accelerometer bias (m/s^2; default: random, sigma 0.05)")
    imu.add_argument("--gravity", type=float, default=9.81, help="gravity magnitude (m/s^2)")
    image = parser.add_argument_group("images and scene")
    image.add_argument("--pixel-noise", type=float, default=2.0, help="grey-level sigma")
    image.add_argument("--vignetting", type=float, default=0.3,
                       help="darkening at the image corners, 0..1 (0 = off)")
    image.add_argument("--edge-supersampling", type=int, default=3,
                       help="n x n samples in pixels on geometric edges")
    image.add_argument("--texel-budget", type=float, default=40.0,
                       help="texture size budget (million texels)")
    image.add_argument("--clearance", type=float, default=1.0,
                       help="free distance between boxes and the path (m)")
    image.add_argument("--scene-from", nargs="+", metavar="TRAJECTORY", default=[],
                       help="build the scene (room, boxes, textures) around these trajectories "
                            "instead of the rendered one: bags rendered with the same list (same "
                            "order) and scene seed share one scene")
    image.add_argument("--scene-seed", type=int,
                       help="seed of the scene and textures (default: --seed)")
    image.add_argument("--knot-spacing", type=float, default=0.1,
                       help="trajectory smoothing resolution (s)")
    hard = parser.add_argument_group(
        "harder images (all off by default; --hard sets a preset, the options below override it)")
    hard.add_argument("--hard", action="store_true",
                      help="5-8 ms motion blur, auto-exposure with dim zones and bright pools, "
                           "shot and read noise, weak texture on a quarter of the surfaces")
    hard.add_argument("--exposure", type=float, metavar="MS",
                      help="motion blur: exposure time (ms) integrated along the trajectory")
    hard.add_argument("--max-exposure", type=float, metavar="MS",
                      help="the auto-exposure may lengthen the exposure up to this (ms)")
    hard.add_argument("--blur-step", type=float, metavar="PX",
                      help="sub-frame blur samples at most this image motion apart (1.5 px)")
    hard.add_argument("--max-blur-samples", type=int, metavar="N",
                      help="at most N renders per frame for the blur (6)")
    hard.add_argument("--rolling-shutter", action="store_true",
                      help="rolling shutter with the camera config's rolling_shutter_tr "
                           "(the config must have rolling_shutter: 1)")
    hard.add_argument("--rolling-shutter-tr", type=float, metavar="MS",
                      help="rolling shutter with this frame read-out time (ms)")
    hard.add_argument("--auto-exposure", action="store_true",
                      help="auto-exposure with a gain lagging the metered brightness")
    hard.add_argument("--exposure-target", type=float, metavar="GREY",
                      help="mean grey level the auto-exposure aims at (110)")
    hard.add_argument("--dim-zones", type=float, metavar="PER_10M2",
                      help="dim zones per 10 m^2 of floor")
    hard.add_argument("--bright-pools", type=float, metavar="PER_10M2",
                      help="bright pools of light per 10 m^2 of floor")
    hard.add_argument("--shot-noise", type=float, metavar="E_PER_GREY",
                      help="photon noise: photo-electrons per grey level at unit gain")
    hard.add_argument("--read-noise", type=float, metavar="GREY",
                      help="read noise sigma (grey levels before the gain)")
    hard.add_argument("--weak-texture", type=float, metavar="FRACTION",
                      help="share of the surfaces given a weak, low-contrast texture")
    hard.add_argument("--weak-texture-contrast", type=float, metavar="C",
                      help="their contrast relative to the original texture (0.15)")
    return parser


def hard_imaging_from_args(args):
    """The --hard preset (or nothing) with the explicitly given hard-image options on top."""
    settings = hard_imaging.HARD_PRESET if args.hard else hard_imaging.HardImaging()
    changes = {}
    if args.exposure is not None:
        changes["exposure_s"] = args.exposure * 1e-3
    if args.max_exposure is not None:
        changes["max_exposure_s"] = args.max_exposure * 1e-3
    elif args.exposure is not None and not args.hard:
        changes["max_exposure_s"] = args.exposure * 1e-3
    for option, field in (("blur_step", "blur_step_px"), ("max_blur_samples", "max_blur_samples"),
                          ("exposure_target", "exposure_target"), ("dim_zones", "dim_zones"),
                          ("bright_pools", "bright_pools"), ("shot_noise", "electrons_per_level"),
                          ("read_noise", "read_noise"), ("weak_texture", "weak_texture_fraction"),
                          ("weak_texture_contrast", "weak_texture_contrast")):
        if getattr(args, option) is not None:
            changes[field] = getattr(args, option)
    if args.auto_exposure:
        changes["auto_exposure"] = True
    if args.rolling_shutter_tr is not None:
        changes["rolling_shutter_tr"] = args.rolling_shutter_tr * 1e-3
    elif args.rolling_shutter:
        readout = hard_imaging.rolling_shutter_readout(args.camera_config)
        if not readout > 0:
            raise SimulationError(f"--rolling-shutter: '{args.camera_config}' has no "
                                  f"rolling_shutter: 1 with a rolling_shutter_tr > 0")
        changes["rolling_shutter_tr"] = readout
    return dataclasses.replace(settings, **changes)


def options_from_args(args):
    no_noise = args.no_imu_noise
    return SimulationOptions(
        output_dir=args.out,
        trajectory_path=args.trajectory,
        seed=args.seed,
        start_offset=args.start,
        duration=args.duration,
        real_imu_path=args.real_imu,
        real_imu_noise_cutoff_hz=args.real_imu_noise_only,
        imu_noise_path=args.imu_noise_yaml,
        imu_noise_scale=0.0 if no_noise else args.imu_noise_scale,
        initial_gyro_bias=(0.0, 0.0, 0.0) if no_noise else args.gyro_bias,
        initial_accel_bias=(0.0, 0.0, 0.0) if no_noise else args.accel_bias,
        gravity=args.gravity,
        camera_config_path=args.camera_config,
        knot_spacing=args.knot_spacing,
        pixel_noise_sigma=args.pixel_noise,
        vignetting=args.vignetting,
        edge_supersampling=args.edge_supersampling,
        texel_budget=args.texel_budget * 1e6,
        clearance=args.clearance,
        scene_trajectory_paths=tuple(args.scene_from),
        scene_seed=args.scene_seed,
        ground_truth_topic=args.gt_topic,
        write_bag=not args.no_bag,
        write_asl=not args.no_asl,
        bag_name=args.bag_name,
        workers=args.workers,
        hard_imaging=hard_imaging_from_args(args))


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        run(options_from_args(args))
    except (SimulationError, SensorConfigError, TrajectoryFormatError, ValueError) as error:
        print(f"simulate_euroc: error: {error}", file=sys.stderr)
        return 2
    return 0
