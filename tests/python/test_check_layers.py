#!/usr/bin/python3
"""scripts/check_layers.py passes on the repository and fails on a tree that
has an upward include, an include cycle, a source outside the areas, or a CLI
file that includes a private header.

    /usr/bin/python3 tests/python/test_check_layers.py --source REPO --work DIR
"""
import argparse
import pathlib
import shutil
import subprocess
import sys


def run_check(source, tree):
    return subprocess.run([sys.executable, str(source / "scripts/check_layers.py"), str(tree)],
                          capture_output=True, text=True)


def make_tree(work, files):
    if work.exists():
        shutil.rmtree(work)
    for rel, text in files.items():
        p = work / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return work


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--source", required=True, type=pathlib.Path)
    ap.add_argument("--work", required=True, type=pathlib.Path)
    args = ap.parse_args()
    failures = []

    r = run_check(args.source, args.source)
    if r.returncode != 0:
        failures.append("the repository itself:\n" + r.stdout)

    base = {
        "plugin/include/jointkin/error.h": "",
        "plugin/src/support/error.cpp": '#include "jointkin/error.h"\n',
        "plugin/include/jointkin/model.h": '#include "jointkin/error.h"\n',
        "plugin/src/kinematics/model.cpp": '#include "jointkin/model.h"\n',
        "plugin/cli/main.cpp": '#include "jointkin/model.h"\n',
    }
    cases = {
        "clean": ({}, None),
        "upward": ({"plugin/include/jointkin/error.h": '#include "jointkin/model.h"\n'},
                   "support may use only nothing of ours"),
        "cycle": ({"plugin/include/jointkin/model.h": '#include "jointkin/other.h"\n',
                   "plugin/include/jointkin/other.h": '#include "jointkin/model.h"\n',
                   "plugin/src/kinematics/other.cpp": ""}, "include cycle"),
        "outside": ({"plugin/src/loose.cpp": ""}, "not in one of the areas"),
        "cli_private": ({"plugin/cli/main.cpp": '#include "support/bulk_math.h"\n',
                         "plugin/src/support/bulk_math.h": ""}, "not a public header"),
    }
    for name, (extra, expected) in cases.items():
        tree = make_tree(args.work / name, {**base, **extra})
        r = run_check(args.source, tree)
        if expected is None and r.returncode != 0:
            failures.append(f"{name}: expected a pass, got\n{r.stdout}")
        if expected is not None and (r.returncode == 0 or expected not in r.stdout):
            failures.append(f"{name}: expected a failure saying '{expected}', got "
                            f"exit {r.returncode}\n{r.stdout}")
    for f in failures:
        print("FAIL", f)
    print(f"{len(cases) + 1 - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
