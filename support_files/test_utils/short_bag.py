"""The short simulated EuRoC bags of the tests, generated once per build folder and shared:
- "ci" (default): the simulator's CI variant, builtin trajectory, 20 s, seed 0 (the estimator's
  and the pose graph's rostests, the offline pytest);
- "loop": the first 42 s of V1_02_medium (real ground truth from ../shared/data, seed 1), which
  revisits its start: ~13 verified loops, for the loop-closure / relocalization pytest;
- "fisheye": the "ci" trajectory (builtin, 20 s, seed 0) through config/tum_vi/tum_vi_config.yaml
  (512x512 KANNALA_BRANDT) with that config's IMU noise, for the tum_vi.launch rostest;
- "reloc_session1" / "reloc_session2": the first 25 s of V1_01_easy (seed 1) and of V1_02_medium
  (seed 2) in one scene built around both whole trajectories (--scene-from, scene seed 1), for
  the relocalization pytest (map from session 1, session 2 relocalizes in it).

The folder name carries a hash of the simulator's sources and options, so a changed simulator
regenerates it; a lock file serializes tests that start at the same time; generation goes to a
temporary folder renamed when complete, so an interrupted run never leaves a half-written bag.
"""
import fcntl
import glob
import hashlib
import os
import shutil
import subprocess
import sys
import time


def _variants(repo_dir):
    """name -> (folder prefix, bag file name, simulator options)."""
    v1_02 = os.path.join(os.path.dirname(os.path.realpath(repo_dir)), "shared", "data", "euroc_gt",
                         "V1_02_medium.csv")
    v1_01 = os.path.join(os.path.dirname(v1_02), "V1_01_easy.txt")
    v1_02_tum = os.path.join(os.path.dirname(v1_02), "V1_02_medium.txt")
    shared_scene = ["--scene-from", v1_01, v1_02_tum, "--scene-seed", "1", "--duration", "25",
                    "--no-asl"]
    tum_vi_config = os.path.join(repo_dir, "config", "tum_vi", "tum_vi_config.yaml")
    return {
        "ci": ("ci_20s_", "ci_20s.bag", ["--duration", "20", "--seed", "0", "--no-asl"]),
        "fisheye": ("fisheye_20s_", "fisheye_20s.bag",
                    ["--duration", "20", "--seed", "0", "--no-asl", "--camera-config",
                     tum_vi_config, "--imu-noise-yaml", tum_vi_config]),
        "loop": ("loop_42s_", "loop_42s.bag",
                 ["--trajectory", v1_02, "--duration", "42", "--seed", "1", "--no-asl"]),
        "reloc_session1": ("reloc_session1_25s_", "reloc_session1_25s.bag",
                           ["--trajectory", v1_01, "--seed", "1"] + shared_scene),
        "reloc_session2": ("reloc_session2_25s_", "reloc_session2_25s.bag",
                           ["--trajectory", v1_02_tum, "--seed", "2"] + shared_scene),
    }


def _simulator_hash(repo_dir, options):
    # Paths inside the checkout hashed relative to it: the same bag whichever way it is reached.
    digest = hashlib.sha1(" ".join(options).replace(repo_dir, "<repo>").encode())
    sources = sorted(glob.glob(os.path.join(repo_dir, "support_files", "vins_sim", "*.py")))
    sources.append(os.path.join(repo_dir, "support_files", "scripts", "simulate_euroc.py"))
    sources.append(os.path.join(repo_dir, "config", "euroc", "euroc_config.yaml"))
    for option in ("--trajectory", "--camera-config", "--imu-noise-yaml"):
        if option in options:
            sources.append(options[options.index(option) + 1])
    for path in sources:
        with open(path, "rb") as stream:
            digest.update(stream.read())
    return digest.hexdigest()[:10]


def ensure_short_bag(data_dir, repo_dir, python, variant="ci"):
    """Returns (bag path, ground-truth TUM path), generating them first when needed. Raises
    FileNotFoundError when the variant's trajectory (../shared/data) is missing."""
    prefix, bag_name, options = _variants(repo_dir)[variant]
    if "--trajectory" in options and not os.path.isfile(options[options.index("--trajectory") + 1]):
        raise FileNotFoundError("the '%s' test bag needs %s"
                                % (variant, options[options.index("--trajectory") + 1]))
    name = prefix + _simulator_hash(repo_dir, options)
    final = os.path.join(data_dir, name)
    bag = os.path.join(final, bag_name)
    ground_truth = os.path.join(final, "groundtruth.tum")
    os.makedirs(data_dir, exist_ok=True)
    with open(os.path.join(data_dir, ".short_bag.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if os.path.isfile(bag) and os.path.isfile(ground_truth):
            return bag, ground_truth
        for stale in glob.glob(os.path.join(data_dir, prefix + "*")):
            shutil.rmtree(stale, ignore_errors=True)
        partial = final + ".partial"
        command = [python, os.path.join(repo_dir, "support_files", "scripts", "simulate_euroc.py"),
                   "--out", partial, "--bag-name", bag_name] + options
        env = dict(os.environ)
        env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
        print("[short_bag] generating the test bag: " + " ".join(command))
        sys.stdout.flush()
        start = time.time()
        result = subprocess.run(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                universal_newlines=True)
        if result.returncode != 0:
            raise RuntimeError("simulating the test bag failed (exit %d):\n%s"
                               % (result.returncode, result.stdout[-3000:]))
        os.rename(partial, final)
        print("[short_bag] generated %s in %.0f s" % (bag, time.time() - start))
        sys.stdout.flush()
    return bag, ground_truth


if __name__ == "__main__":
    if len(sys.argv) not in (4, 5):
        print("usage: short_bag.py <data dir> <repo dir> <python> "
              "[ci|loop|fisheye|reloc_session1|reloc_session2]",
              file=sys.stderr)
        sys.exit(2)
    print(ensure_short_bag(*sys.argv[1:]))
