"""The command line: summary + final JSON line, PNG plot, exit codes on bad input."""
import json
import os
import subprocess
import sys

import pytest
from conftest import REPO_DIR, synthetic_ground_truth, transformed_copy
from scipy.spatial.transform import Rotation
from test_trajectory_io import write_euroc_csv, write_odometry_bag, write_vins_result

from evaluation.cli import EXIT_BAD_INPUT, EXIT_EVALUATION_FAILED, EXIT_OK, main

SCRIPT = os.path.join(REPO_DIR, "support_files", "scripts", "evaluate_trajectory.py")
EXPECTED_KEYS = {"ate_se3_rmse", "ate_4dof_rmse", "ate_sim3_rmse", "rpe_trans_rmse", "coverage",
                 "matched", "duration"}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("cli")
    ground_truth = synthetic_ground_truth(duration=20.0)
    estimate = transformed_copy(ground_truth, Rotation.from_euler("z", 25.0, degrees=True),
                                (1.0, 2.0, 0.0), position_noise=0.005)
    paths = {"gt": str(folder / "data.csv"), "est": str(folder / "vins_result_no_loop.csv"),
             "bag": str(folder / "run.bag"), "folder": folder}
    write_euroc_csv(paths["gt"], ground_truth)
    write_vins_result(paths["est"], estimate)
    write_odometry_bag(paths["bag"], estimate)
    return paths


def _last_json_line(text):
    return json.loads(text.strip().splitlines()[-1])


def test_summary_json_plot_and_json_file(files, capsys, figure):
    plot, json_file = str(files["folder"] / "eval.png"), str(files["folder"] / "eval.json")
    status = main(["--gt", files["gt"], "--est", files["est"], "--sim3", "--plot", plot,
                   "--json", json_file])
    output = capsys.readouterr().out
    assert status == EXIT_OK
    report = _last_json_line(output)
    assert EXPECTED_KEYS <= report.keys()
    assert "ATE 4-DOF RMSE" in output
    figure("CLI 4-DOF ATE (5 mm noise)", report["ate_4dof_rmse"], "0.0087 +-20%")
    assert report["ate_4dof_rmse"] == pytest.approx(0.005 * 3 ** 0.5, rel=0.2)
    with open(json_file) as stream:
        assert json.load(stream) == report
    with open(plot, "rb") as stream:
        assert stream.read(8) == b"\x89PNG\r\n\x1a\n"
    assert os.path.getsize(plot) > 10000


def test_bag_estimate(files, capsys):
    status = main(["--gt", files["gt"], "--est", files["bag"] + ":/vins_estimator/odometry"])
    assert status == EXIT_OK
    report = _last_json_line(capsys.readouterr().out)
    assert report["matched"] == 400
    assert report["ate_sim3_rmse"] is None  # not asked for


def test_unreadable_input_exits_non_zero_with_message(files, capsys):
    missing = str(files["folder"] / "missing.csv")
    assert main(["--gt", files["gt"], "--est", missing]) == EXIT_BAD_INPUT
    error = capsys.readouterr().err
    assert "error:" in error and "missing.csv" in error and "no such file" in error


def test_disjoint_time_ranges_exit_non_zero(files, capsys):
    other = str(files["folder"] / "other.txt")
    with open(other, "w") as stream:
        stream.write("".join(f"{t}.0 {t} 0 0 0 0 0 1\n" for t in range(10)))
    assert main(["--gt", files["gt"], "--est", other]) == EXIT_EVALUATION_FAILED
    assert "no common timestamps" in capsys.readouterr().err


def test_script_runs_as_a_program(files):
    completed = subprocess.run([sys.executable, SCRIPT, "--gt", files["gt"], "--est", files["est"],
                                "--rpe-delta", "10", "--rpe-unit", "frames"],
                               capture_output=True, text=True, timeout=60)
    assert completed.returncode == 0, completed.stderr
    report = _last_json_line(completed.stdout)
    assert report["rpe_unit"] == "frames" and report["rpe_pairs"] > 0
