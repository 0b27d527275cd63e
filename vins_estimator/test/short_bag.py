"""The short simulated EuRoC bag of the estimator's rostests (the simulator's CI variant: builtin
trajectory, 20 s, seed 0), generated once per build folder and shared by the tests.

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

SIMULATOR_OPTIONS = ["--duration", "20", "--seed", "0", "--no-asl"]
BAG_NAME = "ci_20s.bag"


def _simulator_hash(repo_dir):
    digest = hashlib.sha1(" ".join(SIMULATOR_OPTIONS).encode())
    sources = sorted(glob.glob(os.path.join(repo_dir, "support_files", "vins_sim", "*.py")))
    sources.append(os.path.join(repo_dir, "support_files", "scripts", "simulate_euroc.py"))
    sources.append(os.path.join(repo_dir, "config", "euroc", "euroc_config.yaml"))
    for path in sources:
        with open(path, "rb") as stream:
            digest.update(stream.read())
    return digest.hexdigest()[:10]


def ensure_short_bag(data_dir, repo_dir, python):
    """Returns (bag path, ground-truth TUM path), generating them first when needed."""
    name = "ci_20s_" + _simulator_hash(repo_dir)
    final = os.path.join(data_dir, name)
    bag = os.path.join(final, BAG_NAME)
    ground_truth = os.path.join(final, "groundtruth.tum")
    os.makedirs(data_dir, exist_ok=True)
    with open(os.path.join(data_dir, ".short_bag.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if os.path.isfile(bag) and os.path.isfile(ground_truth):
            return bag, ground_truth
        for stale in glob.glob(os.path.join(data_dir, "ci_20s_*")):
            shutil.rmtree(stale, ignore_errors=True)
        partial = final + ".partial"
        command = [python, os.path.join(repo_dir, "support_files", "scripts", "simulate_euroc.py"),
                   "--out", partial, "--bag-name", BAG_NAME] + SIMULATOR_OPTIONS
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
    if len(sys.argv) != 4:
        print("usage: short_bag.py <data dir> <repo dir> <python>", file=sys.stderr)
        sys.exit(2)
    print(ensure_short_bag(*sys.argv[1:]))
