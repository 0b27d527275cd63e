#!/usr/bin/env bash
# One-command setup for a fresh Debian 12 machine (run as root or with sudo available).
#   ./setup.sh            install dependencies, build the workspace (Release), generate the default
#                         bag and run the main job on it (support_files/scripts/run_default.sh)
#   ./setup.sh --deps     only install dependencies
#   ./setup.sh --build    install dependencies and (re)build the workspace (no default run)
# Idempotent: re-running skips what is already there.
set -euo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# Debian's ROS lives in /usr; pyenv's python3 must not shadow Debian's for anything ROS.
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"

APT_PACKAGES=(
  build-essential cmake git
  ros-base-dev catkin python3-rostest python3-rosbag python3-catkin-pkg python3-rospkg
  librosbag-dev libcv-bridge-dev python3-cv-bridge libimage-transport-dev libtf2-ros-dev
  libnav-msgs-dev ros-nav-msgs libsensor-msgs-dev ros-sensor-msgs python3-sensor-msgs python3-nav-msgs
  libgeometry-msgs-dev python3-geometry-msgs libstd-msgs-dev python3-std-msgs
  libvisualization-msgs-dev ros-visualization-msgs python3-visualization-msgs
  rviz xvfb xauth python3-pil
  libdiagnostic-updater-dev python3-diagnostic-msgs
  ros-message-generation ros-message-runtime python3-genpy
  libstd-srvs-dev ros-std-srvs python3-std-srvs python3-tf2-ros tf2-tools
  libceres-dev libopencv-dev python3-opencv libeigen3-dev libsuitesparse-dev libgoogle-glog-dev
  libgtest-dev googletest
  python3-numpy python3-scipy python3-yaml python3-matplotlib python3-venv python3-pip
  python3-skimage
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

install_deps() {
  local missing=()
  for p in "${APT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "[setup] installing ${#missing[@]} Debian packages: ${missing[*]}"
    $SUDO apt-get update
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
  else
    echo "[setup] Debian packages already installed"
  fi
}

# Workspace laid out inside the checkout: .ws/src/vins_mono -> the repository root.
WS="${VINS_WS:-$REPO/.ws}"
JOBS="${VINS_JOBS:-2}"

build_workspace() {
  mkdir -p "$WS/src"
  if [ ! -e "$WS/src/vins_mono" ]; then ln -s "$REPO" "$WS/src/vins_mono"; fi
  echo "[setup] building workspace $WS (Release, -j$JOBS)"
  # catkin's own CMake may consult python: make sure it is Debian's.
  catkin_make -C "$WS" -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 \
    -DCATKIN_ENABLE_TESTING=ON -j"$JOBS"
}

# Python tools (simulator, evaluation with evo, pytest) run in a venv on Debian's python3 so they
# see rospy/rosbag/cv2 from Debian; numpy<2 and pandas<2.3 keep Debian's cv2/matplotlib working.
VENV="${VINS_VENV:-$REPO/.venv}"
PY_REQUIREMENTS=("numpy<2" "pandas<2.3" "evo==1.31.1" "pytest>=7")
setup_python_env() {
  if [ ! -x "$VENV/bin/python" ]; then
    echo "[setup] creating Python venv $VENV"
    /usr/bin/python3 -m venv --system-site-packages "$VENV"
  fi
  if ! "$VENV/bin/python" -c "import evo, pytest, rosbag, cv2" 2>/dev/null; then
    echo "[setup] installing Python packages: ${PY_REQUIREMENTS[*]}"
    "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check "${PY_REQUIREMENTS[@]}"
  fi
}

MODE="${1:-all}"
case "$MODE" in
  --deps) install_deps ;;
  --build) install_deps; setup_python_env; build_workspace ;;
  all|--all) install_deps; setup_python_env; build_workspace
    "$REPO/support_files/scripts/run_default.sh" ;;
  *) echo "usage: $0 [--deps|--build]" >&2; exit 2 ;;
esac
