#!/usr/bin/env bash
# The main job on the bundled default input: generate the default simulated EuRoC bag (once),
# run the whole pipeline (feature tracker + estimator) on it offline, and score the trajectory
# against the ground truth (ATE, RPE, plot).
#   support_files/scripts/run_default.sh [output_dir]     (default: <repo>/output/default)
set -euo pipefail
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
WS="${VINS_WS:-$REPO/.ws}"
DATA="$REPO/data/default"
OUT="${1:-$REPO/output/default}"
PYTHON="$REPO/.venv/bin/python"

if [ ! -f "$DATA/default.bag" ]; then
  echo "[run_default] generating the default bag in $DATA (builtin trajectory, 50 s)"
  "$REPO/support_files/scripts/make_default_bag.sh" "$DATA" --no-asl
fi
mkdir -p "$OUT"
echo "[run_default] running feature tracker + estimator offline on $DATA/default.bag"
"$WS/devel/lib/vins_estimator/vins_offline" "$REPO/config/euroc/euroc_config.yaml" \
  "$DATA/default.bag" --output-dir "$OUT"
echo "[run_default] scoring against the ground truth"
"$PYTHON" "$REPO/support_files/scripts/evaluate_trajectory.py" \
  --gt "$DATA/groundtruth.tum" --est "$OUT/vins_result_no_loop.csv" --plot "$OUT/ate.png" \
  | tee "$OUT/evaluation.txt"
echo "[run_default] trajectory: $OUT/vins_result_no_loop.csv, plot: $OUT/ate.png"
