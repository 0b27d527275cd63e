#!/usr/bin/env bash
# The bundled default dataset: builtin trajectory, 50 s, seed 0.
#   support_files/scripts/make_default_bag.sh [out_dir] [extra simulate_euroc.py options...]
# Writes <out_dir>/default.bag (when out_dir is .../default), the ASL folder mav0/ and
# groundtruth.tum. Default out_dir: <repo>/data/default (gitignored).
set -euo pipefail
export PATH="/usr/bin:/bin:$PATH"
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
OUT="${1:-$REPO/data/default}"
shift || true
PYTHON="$REPO/.venv/bin/python"
[ -x "$PYTHON" ] || PYTHON=/usr/bin/python3
exec "$PYTHON" "$REPO/support_files/scripts/simulate_euroc.py" --out "$OUT" --duration 50 \
  --seed 0 --bag-name default.bag "$@"
