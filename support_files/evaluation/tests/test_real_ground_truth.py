"""Real EuRoC material: the same ground truth in two formats must score ~0."""
import os

import pytest
from conftest import shared_data_dir

from evaluation.metrics import EvaluationOptions, evaluate
from evaluation.trajectory_io import read_trajectory


def test_v1_02_medium_csv_against_its_tum_text(figure):
    folder = os.path.join(shared_data_dir(), "euroc_gt")
    csv_path = os.path.join(folder, "V1_02_medium.csv")
    txt_path = os.path.join(folder, "V1_02_medium.txt")
    if not (os.path.exists(csv_path) and os.path.exists(txt_path)):
        pytest.skip(f"real ground truth not found in {folder}")
    ground_truth = read_trajectory(csv_path)
    estimate = read_trajectory(txt_path)
    assert ground_truth.meta["format"] == "euroc" and estimate.meta["format"] == "tum"
    report = evaluate(ground_truth, estimate, EvaluationOptions(with_sim3=True)).report
    worst = max(report["ate_se3_rmse"], report["ate_4dof_rmse"], report["ate_sim3_rmse"],
                report["rpe_trans_rmse"])
    figure("V1_02_medium csv vs txt ATE/RPE max", worst, 1e-5)
    figure("V1_02_medium csv vs txt coverage", report["coverage"], "> 0.999")
    assert worst < 1e-5
    assert report["matched"] == ground_truth.num_poses
    assert report["coverage"] > 0.999
