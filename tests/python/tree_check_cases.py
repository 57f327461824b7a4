"""Shared by the tests of the repository's tree checks (scripts/check_*.py):
the check must pass on the repository itself and, on small trees written for
the purpose, pass or fail as each case says."""
import argparse
import pathlib
import shutil
import subprocess
import sys


def run_check(script, tree):
    return subprocess.run([sys.executable, str(script), str(tree)], capture_output=True, text=True)


def make_tree(work, files):
    if work.exists():
        shutil.rmtree(work)
    for rel, text in files.items():
        p = work / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return work


def main(check, base, cases):
    """Runs scripts/<check> on the repository (--source) and on one tree per
    case under --work: base files plus the case's extra files. A case is
    name -> (extra files, text the report must contain, or None for a pass).
    Returns the exit status."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--source", required=True, type=pathlib.Path)
    ap.add_argument("--work", required=True, type=pathlib.Path)
    args = ap.parse_args()
    script = args.source / "scripts" / check
    failures = []

    r = run_check(script, args.source)
    if r.returncode != 0:
        failures.append("the repository itself:\n" + r.stdout)

    for name, (extra, expected) in cases.items():
        tree = make_tree(args.work / name, {**base, **extra})
        r = run_check(script, tree)
        if expected is None and r.returncode != 0:
            failures.append(f"{name}: expected a pass, got\n{r.stdout}")
        if expected is not None and (r.returncode == 0 or expected not in r.stdout):
            failures.append(f"{name}: expected a failure saying '{expected}', got "
                            f"exit {r.returncode}\n{r.stdout}")
    for f in failures:
        print("FAIL", f)
    print(f"{len(cases) + 1 - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0
