#!/usr/bin/python3
"""scripts/analysis/compare_plugin_gait.py on Vicon's static trial.

    test_compare_plugin_gait.py --cli PATH_TO_jointkin --source REPO --work WORKDIR

The script must report every hip, knee and ankle column and every joint
centre of tests/data/vicon/FunctionalStatic.c3d, and its figures must be the
ones tests/cgm_trial_test.cpp asserts through the library: hip and knee below
1e-4 deg, joint centres below 2e-4 mm; the ankle below 2.3 deg (Plug-in
Gait's dynamic foot on a static trial), 0.5 deg with --foot static_full and
1e-4 deg with --foot heel.
"""
import argparse
import os
import subprocess
import sys


def run(args, extra):
    script = os.path.join(args.source, "scripts", "analysis", "compare_plugin_gait.py")
    trial = os.path.join(args.source, "tests", "data", "vicon", "FunctionalStatic.c3d")
    out = subprocess.run([sys.executable, script, trial, "--cli", args.cli, "--work", args.work]
                         + extra, check=True, capture_output=True, text=True).stdout
    rows = {}
    for line in out.splitlines():
        fields = line.split()
        if len(fields) >= 6 and fields[-1].isdigit():
            rows[(fields[0], fields[-4])] = (float(fields[-3]), float(fields[-2]), int(fields[-1]))
    return rows


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    os.makedirs(args.work, exist_ok=True)
    failures = []

    def expect(condition, what):
        if not condition:
            failures.append(what)

    for extra, ankle_limit in (([], 2.3), (["--foot", "static_full"], 0.5),
                               (["--foot", "heel"], 1e-4)):
        rows = run(args, extra)
        for joint in ("hip_r", "hip_l", "knee_r", "knee_l", "ankle_r", "ankle_l"):
            columns = [k for k in rows if k[0] == joint]
            expect(len(columns) == 3, f"{extra}: {joint} has {len(columns)} columns")
            limit = ankle_limit if joint.startswith("ankle") else 1e-4
            for key in columns:
                rms, worst, frames = rows[key]
                expect(frames == 655, f"{extra}: {key} over {frames} frames")
                expect(worst < limit, f"{extra}: {key} max {worst} deg >= {limit}")
        for centre in ("PELO", "RHJC", "LHJC", "RKJC", "LKJC", "RAJC", "LAJC"):
            key = (centre, "distance")
            expect(key in rows and rows[key][1] < 2e-4, f"{extra}: {centre}: {rows.get(key)}")
    for f in failures:
        print("FAIL:", f)
    print("compare_plugin_gait:", "failed" if failures else "ok")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
