"""The test-result counter of run_tests.sh: a skipped test fails the run unless skips are allowed,
and every skip is listed with its reason."""
import os
import subprocess
import sys

from conftest import REPO_DIR, figure

COUNTER = os.path.join(REPO_DIR, "support_files", "scripts", "count_test_results.py")

PASSED = '<testcase classname="Suite" name="Passes" status="run" result="completed"/>'
SKIPPED = ('<testcase classname="Suite" name="NeedsData" status="run" result="skipped">'
           '<skipped message="shared EuRoC data missing: /nowhere"/></testcase>')
FAILED = ('<testcase classname="Suite" name="Fails" status="run">'
          '<failure message="expected 1"/></testcase>')


def run_counter(tmp_path, cases, *flags):
    (tmp_path / "gtest-suite.xml").write_text(
        f'<?xml version="1.0"?><testsuites><testsuite name="Suite">{"".join(cases)}'
        "</testsuite></testsuites>")
    result = subprocess.run([sys.executable, COUNTER, str(tmp_path), *flags],
                            capture_output=True, text=True)
    print(result.stdout)
    return result


def test_passing_tests_pass(tmp_path):
    result = run_counter(tmp_path, [PASSED, PASSED])
    figure("exit code with 2 passing tests", result.returncode, "0")
    assert result.returncode == 0
    assert "2 passed, 0 failed" in result.stdout


def test_a_skip_fails_the_run_and_names_its_reason(tmp_path):
    result = run_counter(tmp_path, [PASSED, SKIPPED])
    figure("exit code with a skipped test", result.returncode, "1")
    assert result.returncode == 1
    assert "SKIPPED:" in result.stdout and "Suite.NeedsData" in result.stdout
    assert "shared EuRoC data missing: /nowhere" in result.stdout
    assert "1 passed, 0 failed, 1 skipped" in result.stdout


def test_skips_can_be_allowed_but_are_still_listed(tmp_path):
    result = run_counter(tmp_path, [PASSED, SKIPPED], "--allow-skipped")
    figure("exit code with a skipped test and --allow-skipped", result.returncode, "0")
    assert result.returncode == 0
    assert "Suite.NeedsData" in result.stdout


def test_a_failure_fails_even_when_skips_are_allowed(tmp_path):
    result = run_counter(tmp_path, [PASSED, FAILED], "--allow-skipped")
    figure("exit code with a failed test", result.returncode, "1")
    assert result.returncode == 1
    assert "FAILED:" in result.stdout and "Suite.Fails" in result.stdout
