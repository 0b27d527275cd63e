#!/usr/bin/env python3
"""Counts test cases in the JUnit XML files catkin writes, prints one line 'N passed, N failed'.

Exit code: 0 when at least one test ran and none failed or was skipped, 1 otherwise. A result
file that cannot be parsed counts as a failure (a crashed test binary leaves a broken or
missing-testcase file). Every skipped test is listed with its reason (e.g. the real EuRoC
material ../shared/data is missing); skips fail the run unless --allow-skipped is given, so a test
that CI must run cannot pass by skipping.
"""
import os
import sys
import xml.etree.ElementTree as ET


def count(results_dir):
    passed = failed = skipped = 0
    failures = []
    skips = []
    for root, _, files in os.walk(results_dir):
        for name in sorted(files):
            if not name.endswith(".xml"):
                continue
            path = os.path.join(root, name)
            try:
                tree = ET.parse(path)
            except ET.ParseError as err:
                failed += 1
                failures.append(f"{path}: unreadable result file ({err})")
                continue
            cases = tree.getroot().iter("testcase")
            found = False
            for case in cases:
                found = True
                label = f"{case.get('classname', '')}.{case.get('name', '')}"
                if case.find("failure") is not None or case.find("error") is not None:
                    failed += 1
                    failures.append(f"{path}: {label}")
                elif case.find("skipped") is not None or case.get("status") == "notrun":
                    skipped += 1
                    reason = case.find("skipped")
                    message = reason.get("message", "") if reason is not None else ""
                    skips.append(f"{path}: {label}: {message or 'no reason given'}")
                else:
                    passed += 1
            if not found:
                failed += 1
                failures.append(f"{path}: no test case recorded (test binary crashed or missing?)")
    return passed, failed, skipped, failures, skips


def main():
    import argparse
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("results_dir")
    parser.add_argument("--extra-failures", type=int, default=0,
                        help="failures seen outside the XML (e.g. a test that failed to build)")
    parser.add_argument("--allow-skipped", action="store_true",
                        help="skipped tests do not fail the run (a machine without the data)")
    args = parser.parse_args()
    passed, failed, skipped, failures, skips = count(args.results_dir)
    failed += args.extra_failures
    for line in failures:
        print(f"FAILED: {line}")
    for line in skips:
        print(f"SKIPPED: {line}")
    line = f"{passed} passed, {failed} failed"
    if skipped:
        line += f", {skipped} skipped"
        if not args.allow_skipped:
            line += " (skips fail the run: provide what they need, or --allow-skipped)"
    print(line)
    skips_ok = skipped == 0 or args.allow_skipped
    return 0 if failed == 0 and passed > 0 and skips_ok else 1


if __name__ == "__main__":
    sys.exit(main())
