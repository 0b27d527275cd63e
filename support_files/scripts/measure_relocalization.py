#!/usr/bin/env python3
"""Relocalization into a saved map, two sessions in one scene (pose_graph_offline, deterministic).

Session 1 builds a map (--save-map); session 2 starts with it loaded (--load-map) and must
relocalize on its first verified loop into the map. Then session 1's SE3 alignment to its ground
truth is applied, unchanged, to session 2's keyframes (vins_result_loop.csv): their ATE in that
frame is the "map-frame ATE", compared with session 2's own SE3-aligned ATE. Also reported: the
time to relocalize (first loop into the map, from session 2's first keyframe in the graph and from
the bag start), loops into the map and wrong loops (> 0.3 m or > 3 deg against the truth).

    .venv/bin/python support_files/scripts/measure_relocalization.py \
        --runner .ws/devel/lib/pose_graph/pose_graph_offline --config config/euroc/euroc_config.yaml \
        --session1 /work/bags/reloc/V1_01_easy --session2 /work/bags/reloc/V1_02_medium \
        --work /tmp/reloc_run [--fast-relocalization] [--max-ratio 1.5]

With --live, session 2 runs the way a user meets it: `roslaunch vins_estimator euroc.launch` with
`load_previous_pose_graph: 1` and `rosbag play` at 1x (through measure_node_cpu.py); the map is
session 1's, copied into session 2's pose_graph_save_path. Loops into the map then come from the
map the node saves at shutdown.

Session folders hold one .bag and groundtruth.tum, rendered in one shared scene
(simulate_euroc.py --scene-from, support_files/vins_sim/README.md) and in one world frame. Exit
code 0 when session 2 relocalized and map-frame ATE <= max-ratio x its own ATE, 1 otherwise,
2 on errors. The last line is a JSON summary.
"""
import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys

from evo.core.trajectory import PoseTrajectory3D

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from evaluation.pose_graph_runs import (PoseGraphRunError, ate, ate_with_fixed_alignment,  # noqa
                                        check_loops, loops_into_map, read_map_keyframes,
                                        run_pose_graph_offline, se3_alignment)
from evaluation.trajectory_io import TrajectoryReadError, read_trajectory  # noqa: E402


def session_paths(folder):
    bags = glob.glob(os.path.join(folder, "*.bag"))
    if len(bags) != 1:
        raise PoseGraphRunError(f"{folder}: expected one .bag, found {len(bags)}")
    return bags[0], os.path.join(folder, "groundtruth.tum")


def config_with_switch_on(config, work, key):
    """A copy of the config (in `work`) with `key: 1`; the key must be there."""
    with open(config) as stream:
        text = stream.read()
    text, count = re.subn(rf"(?m)^{key}:\s*\d+", f"{key}: 1", text)
    if count != 1:
        raise PoseGraphRunError(f"{config}: no '{key}:' key to set")
    path = os.path.join(work, f"config_{key}.yaml")
    with open(path, "w") as stream:
        stream.write(text)
    return path


def run_session_live(config, bag, output_dir, map_folder):
    """Session 2 through euroc.launch at 1x, starting from a copy of `map_folder`."""
    shutil.copytree(map_folder, os.path.join(output_dir, "pose_graph"), dirs_exist_ok=True)
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "measure_node_cpu.py")
    result = subprocess.run([sys.executable, script, "--bag", bag, "--config", config,
                             "--output-dir", output_dir], capture_output=True, text=True)
    with open(os.path.join(output_dir, "live.log"), "w") as log:
        log.write(result.stdout + result.stderr)
    if result.returncode != 0:
        raise PoseGraphRunError(f"live session failed ({result.returncode}): "
                                f"{result.stderr.strip()[-500:]}")
    return result.stdout


def within(trajectory, ground_truth):
    """The poses of `trajectory` inside the ground truth's time span (one session's keyframes)."""
    stamps = trajectory.timestamps
    keep = (stamps >= ground_truth.timestamps[0] - 0.01) & (stamps <= ground_truth.timestamps[-1]
                                                           + 0.01)
    session = PoseTrajectory3D(
        positions_xyz=trajectory.positions_xyz[keep],
        orientations_quat_wxyz=trajectory.orientations_quat_wxyz[keep], timestamps=stamps[keep])
    return session


def measure(args):
    os.makedirs(args.work, exist_ok=True)
    # fast_relocalization: 1 lets the estimator take the loops.
    config = (config_with_switch_on(args.config, args.work, "fast_relocalization")
              if args.fast_relocalization else args.config)
    bag1, gt1_path = session_paths(args.session1)
    bag2, gt2_path = session_paths(args.session2)
    gt1, gt2 = read_trajectory(gt1_path), read_trajectory(gt2_path)
    if gt2.timestamps[0] <= gt1.timestamps[-1] and gt1.timestamps[0] <= gt2.timestamps[-1]:
        raise PoseGraphRunError("the two sessions overlap in time: their keyframes could not be "
                                "told apart in the loop CSV")
    out1, out2 = os.path.join(args.work, "session1"), os.path.join(args.work, "session2")
    map_folder = os.path.join(out1, "map")
    for folder in (out1, out2):
        os.makedirs(folder, exist_ok=True)
    extra = ["--progress", "0"] + (["--vins-folder", args.vins_folder] if args.vins_folder
                                   else [])
    run_pose_graph_offline(args.runner, config, bag1, out1, save_map=map_folder, extra=extra)
    map_size = len(read_map_keyframes(map_folder))
    if args.live:
        live_config = config_with_switch_on(config, args.work, "load_previous_pose_graph")
        run_session_live(live_config, bag2, out2, map_folder)
        saved2 = os.path.join(out2, "pose_graph")  # saved by the node at shutdown
        # Loops into the map, from the saved graph: session 2's keyframes follow the map's.
        reloc_keyframes = [kf for kf in read_map_keyframes(saved2)
                           if kf.index >= map_size and kf.has_loop and kf.old_index < map_size]
    else:
        stdout2, stderr2 = run_pose_graph_offline(args.runner, config, bag2, out2,
                                                  load_map=map_folder,
                                                  save_map=os.path.join(out2, "map"), extra=extra)
        saved2 = os.path.join(out2, "map")

    est1 = read_trajectory(os.path.join(out1, "vins_result_loop.csv"))
    rotation, translation = se3_alignment(gt1, est1)
    session1_se3, _, _ = ate(gt1, est1)

    everything2 = read_trajectory(os.path.join(out2, "vins_result_loop.csv"))
    est2 = within(everything2, gt2)
    own_se3, own_4dof, matched = ate(gt2, est2)
    map_frame_ate, _ = ate_with_fixed_alignment(gt2, est2, rotation, translation)

    if args.live:
        reloc = [(kf.index, kf.old_index) for kf in reloc_keyframes]
    else:
        reloc = loops_into_map(stdout2 + stderr2, map_size)
    report = {"mode": "live (euroc.launch, 1x)" if args.live else "offline","session1_loop_ate_se3": session1_se3, "session2_poses": matched,
              "session2_own_ate_se3": own_se3, "session2_own_ate_4dof": own_4dof,
              "map_frame_ate": map_frame_ate, "ratio": map_frame_ate / own_se3,
              "map_keyframes": map_size, "loops_into_map": len(reloc),
              "relocalized": bool(reloc)}
    if reloc and args.live:
        relocalized_at = reloc_keyframes[0].stamp_ns * 1e-9
    elif reloc:
        # Graph index = line of the loop CSV (map keyframes first, then session 2's).
        relocalized_at = float(everything2.timestamps[reloc[0][0]])
    if reloc:
        report["relocalized_at_s"] = float(relocalized_at)
        report["time_to_relocalize_from_first_keyframe_s"] = float(
            relocalized_at - est2.timestamps[0])
        report["time_to_relocalize_from_bag_start_s"] = float(relocalized_at - gt2.timestamps[0])
    checks = check_loops(read_map_keyframes(saved2), [gt1, gt2])
    report["loops_session2"] = len([c for c in checks if c.current_index >= map_size])
    report["wrong_loops_session2"] = sum(c.wrong for c in checks if c.current_index >= map_size)
    report["passed"] = bool(reloc) and report["ratio"] <= args.max_ratio
    return report


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runner", required=True, help="pose_graph_offline executable")
    parser.add_argument("--config", required=True)
    parser.add_argument("--session1", required=True, help="folder: map-building session")
    parser.add_argument("--session2", required=True, help="folder: session run in the map")
    parser.add_argument("--work", required=True, help="output folder")
    parser.add_argument("--vins-folder", help="passed to pose_graph_offline (vocabulary)")
    parser.add_argument("--fast-relocalization", action="store_true",
                        help="run both sessions with fast_relocalization: 1")
    parser.add_argument("--live", action="store_true",
                        help="session 2 through euroc.launch and rosbag play at 1x")
    parser.add_argument("--max-ratio", type=float, default=1.5,
                        help="map-frame ATE / own ATE that passes (default: %(default)s)")
    args = parser.parse_args()
    try:
        report = measure(args)
    except (PoseGraphRunError, TrajectoryReadError) as error:
        print(f"measure_relocalization: {error}", file=sys.stderr)
        return 2
    print(f"session 1: loop-closed ATE (SE3) {report['session1_loop_ate_se3']:.3f} m; map of "
          f"{report['map_keyframes']} keyframes")
    print(f"session 2: {report['session2_poses']} keyframes, own ATE SE3 "
          f"{report['session2_own_ate_se3']:.3f} m, 4-DOF {report['session2_own_ate_4dof']:.3f} m")
    print(f"  figure: map-frame ATE = {report['map_frame_ate']:.3f} m "
          f"({report['ratio']:.2f}x the own ATE, limit {args.max_ratio}x)")
    if report["relocalized"]:
        print(f"  figure: time to relocalize = "
              f"{report['time_to_relocalize_from_first_keyframe_s']:.1f} s after session 2's first "
              f"keyframe in the graph ({report['time_to_relocalize_from_bag_start_s']:.1f} s "
              f"after the bag start); {report['loops_into_map']} loops into the map")
    else:
        print("  figure: time to relocalize = never (no loop into the map)")
    print(f"  figure: session 2 loops = {report['loops_session2']}, wrong "
          f"{report['wrong_loops_session2']}")
    print(json.dumps(report))
    return 0 if report["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
