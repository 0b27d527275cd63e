#!/usr/bin/env bash
# Reproduces support_files/brief_k10L4.bin, the pose graph's BRIEF vocabulary (k = 10, L = 4),
# trained on a general mix of images with 500 FAST corners (threshold 20) each:
#   - the 95 real EuRoC V1_01 cam0 images (../shared/data/euroc_v101_micro),
#   - scikit-image's sample images (Debian's python3-skimage), grey-converted,
#   - 30 frames rendered by our simulator on its builtin trajectory (5 scenes, 6 frames each).
# usage: support_files/scripts/train_vocabulary.sh [output file] [work folder]
#   VINS_WS: the catkin workspace holding devel/lib/pose_graph/pose_graph_train_vocabulary
#   TRAIN_VOCABULARY_BIN: the training binary, if not in VINS_WS
set -euo pipefail
export PATH="/usr/bin:/bin:$PATH"
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
OUT="${1:-$REPO/support_files/brief_k10L4.bin}"
WORK="${2:-$(mktemp -d /tmp/train_vocabulary.XXXXXX)}"
PYTHON="${VINS_PYTHON:-$REPO/.venv/bin/python}"
BIN="${TRAIN_VOCABULARY_BIN:-${VINS_WS:-$REPO/.ws}/devel/lib/pose_graph/pose_graph_train_vocabulary}"
EUROC="$REPO/../shared/data/euroc_v101_micro/mav0/cam0/data"
SKIMAGE="/usr/lib/python3/dist-packages/skimage/data"
[ -x "$BIN" ] || { echo "no training binary $BIN (build pose_graph first)" >&2; exit 1; }
[ -d "$EUROC" ] || { echo "no EuRoC images in $EUROC" >&2; exit 1; }
mkdir -p "$WORK/skimage" "$WORK/sim"

# scikit-image samples: grey PNGs, the ones at least 128 px on each side.
"$PYTHON" - "$SKIMAGE" "$WORK/skimage" <<'PY'
import glob, os, sys
import cv2
src, dst = sys.argv[1], sys.argv[2]
for path in sorted(glob.glob(os.path.join(src, "*.png")) + glob.glob(os.path.join(src, "*.jpg"))):
    if "truncated" in path:  # a deliberately broken JPEG of skimage's test suite
        continue
    grey = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
    if grey is None or min(grey.shape) < 128:
        continue
    cv2.imwrite(os.path.join(dst, os.path.splitext(os.path.basename(path))[0] + ".png"), grey)
PY

# Simulated frames: 5 scenes (seeds), 0.25 s (6 frames at 20 Hz) at different points of the path.
for seed in 1 2 3 4 5; do
  scene="$WORK/sim/scene_$seed"
  if [ ! -d "$scene/mav0/cam0/data" ]; then
    "$PYTHON" "$REPO/support_files/scripts/simulate_euroc.py" --out "$scene" --seed "$seed" \
      --start $((seed * 8)) --duration 0.25 --no-bag --workers 2 >/dev/null
  fi
done

"$BIN" --output "$OUT" --branching 10 --depth 4 --seed 1 --fast-threshold 20 --corners 500 \
  "$EUROC" "$WORK/skimage" "$WORK"/sim/scene_*/mav0/cam0/data
