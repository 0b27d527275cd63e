"""PNG report: top view of the aligned trajectories and the position error over time."""
import matplotlib

matplotlib.use("Agg")  # headless: CI and bag-processing machines have no display
import matplotlib.pyplot as plt  # noqa: E402

ALIGNMENT_LABELS = {"4dof": "4-DOF (yaw + t)", "se3": "SE3", "sim3": "Sim3"}
ALIGNMENT_COLORS = {"4dof": "tab:blue", "se3": "tab:orange", "sim3": "tab:green"}


def plot_evaluation(result, output_path, title=None):
    """Writes the top view (x-y) after 4-DOF alignment and the ATE of every alignment over time."""
    reference = result.reference
    figure, (top_view, error_axis) = plt.subplots(1, 2, figsize=(13, 5.5))
    gt_xyz = reference.positions_xyz
    top_view.plot(gt_xyz[:, 0], gt_xyz[:, 1], "k-", linewidth=1.2, label="ground truth")
    for name in ("4dof", "se3"):
        if name in result.aligned:
            xyz = result.aligned[name].positions_xyz
            top_view.plot(xyz[:, 0], xyz[:, 1], linewidth=1.0, color=ALIGNMENT_COLORS[name],
                          label=f"estimate, {ALIGNMENT_LABELS[name]} aligned")
    top_view.plot(gt_xyz[0, 0], gt_xyz[0, 1], "go", label="start")
    top_view.set_xlabel("x [m]")
    top_view.set_ylabel("y [m]")
    top_view.set_aspect("equal", adjustable="datalim")
    top_view.grid(True, alpha=0.3)
    top_view.legend(loc="best", fontsize=8)
    top_view.set_title("top view")

    elapsed = reference.timestamps - reference.timestamps[0]
    for name in ("4dof", "se3", "sim3"):
        if name not in result.errors:
            continue
        rmse = result.report[f"ate_{name}_rmse"]
        error_axis.plot(elapsed, result.errors[name], linewidth=1.0, color=ALIGNMENT_COLORS[name],
                        label=f"{ALIGNMENT_LABELS[name]}: RMSE {rmse:.4g} m")
    error_axis.set_xlabel("time since first matched pose [s]")
    error_axis.set_ylabel("position error [m]")
    error_axis.grid(True, alpha=0.3)
    error_axis.legend(loc="best", fontsize=8)
    error_axis.set_title("absolute trajectory error")
    if title:
        figure.suptitle(title, fontsize=10)
    figure.tight_layout()
    figure.savefig(output_path, dpi=110)
    plt.close(figure)
