#!/usr/bin/env bash
# Builds the workspace (installing dependencies if needed) and runs every gtest and rostest.
# Ends with one line "N passed, N failed" counted from the JUnit XML; exits non-zero on any
# failure, on any skipped test (each is listed with its reason), or when no test ran.
# VINS_ALLOW_SKIPS=1 accepts skips, e.g. on a machine without the real EuRoC material.
set -uo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
WS="${VINS_WS:-$REPO/.ws}"
JOBS="${VINS_JOBS:-2}"

"$REPO/setup.sh" --build || { echo "0 passed, 1 failed"; echo "build failed" >&2; exit 1; }

# The tests that read the real EuRoC material skip without it: say so before they run.
shared_data="$(sed -n 's/^VINS_SHARED_DATA_DIR:[A-Z]*=//p' "$WS/build/CMakeCache.txt")"
for needed in euroc_gt euroc_v101_micro; do
  if [ ! -d "$shared_data/$needed" ]; then
    echo "WARNING: $shared_data/$needed is missing: the tests that need it will skip, and skips" \
         "fail this run unless VINS_ALLOW_SKIPS=1" >&2
  fi
done

# shellcheck disable=SC1091
set +u; source "$WS/devel/setup.bash"; set -u
rm -rf "$WS/build/test_results"
# Tests may write logs; keep ROS_HOME inside the workspace so a clean checkout stays clean.
export ROS_HOME="$WS/ros_home"
export ROS_LOG_DIR="$ROS_HOME/log"
# Build every test in parallel, then run them one at a time: the rostests play bags at 1x through
# the nodes, and a test running beside them on the two cores starves them (a concurrent pytest
# once delayed the fault suite's images by 1-3 s and made its estimator diverge).
# -k: one test that fails to build must not stop the others; the build failure is counted below.
catkin_make -C "$WS" tests -j"$JOBS" -k > "$WS/run_tests.log" 2>&1
build_status=$?
catkin_make -C "$WS" run_tests -j1 -k >> "$WS/run_tests.log" 2>&1
make_status=$?
[ "$build_status" -ne 0 ] && make_status=$build_status
grep -E "^\[ +(OK|FAILED|PASSED) +\]|^  (figure|error):|error:|SUMMARY|FAILURE" "$WS/run_tests.log" || true
catkin_test_results "$WS/build/test_results" --verbose > "$WS/test_summary.txt" 2>&1 || true
grep -E "^Summary|Failure|Error" "$WS/test_summary.txt" | head -40 || true
extra_failures=0
if [ "$make_status" -ne 0 ]; then
  echo "FAILED: building or running the tests exited with status $make_status (see $WS/run_tests.log)"
  extra_failures=1
fi
skip_flag=()
[ "${VINS_ALLOW_SKIPS:-0}" = "1" ] && skip_flag=(--allow-skipped)
/usr/bin/python3 "$REPO/support_files/scripts/count_test_results.py" "$WS/build/test_results" \
  --extra-failures "$extra_failures" "${skip_flag[@]}"
