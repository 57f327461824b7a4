#!/usr/bin/python3
"""Batch runs end to end, against a single uninterrupted run as the reference.

1. 20 subjects, two of them broken (a missing marker, a corrupt static file):
   the 18 others finish, the two are reported with their reasons, exit 3.
2. --jobs 2, and --threads 1 (HDF5 calls on the subject's thread, not the run's),
   write the same file as --jobs 1.
3. A run killed midway and run again writes the same file as one that was not.
4. Three shards run as parallel processes and merged equal the single run.

"The same file" means the same subjects, datasets (exactly equal, NaN where
NaN) and attributes, apart from the time stamps and command lines.
Usage: test_batch.py --cli PATH --source REPO --work DIR
"""
import argparse
import os
import shutil
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import scipy.io

IGNORED_ATTRIBUTES = {"created_utc", "command_line", "merged_from", "merge_command_line"}


def fail(message):
    print("test_batch: FAIL: " + message)
    sys.exit(1)


def make_subjects(source, data, count):
    generator = os.path.join(source, "scripts", "reference", "make_example_trial.py")
    for i in range(1, count + 1):
        folder = os.path.join(data, "s%02d" % i)
        subprocess.run([sys.executable, generator, "--out", folder, "--anatomy-seed", str(i),
                        "--seed", str(i), "--frames", "400", "--no-truth"],
                       check=True, stdout=subprocess.DEVNULL)
    # s05: the dynamic trial lacks S3. s12: the static trial is not a MAT file.
    path = os.path.join(data, "s05", "jump_dynamic.mat")
    content = scipy.io.loadmat(path)
    del content["S3"]
    scipy.io.savemat(path, {k: v for k, v in content.items() if not k.startswith("__")})
    with open(os.path.join(data, "s12", "static_trial.mat"), "wb") as f:
        f.write(b"this is not a MAT file\n")


def write_setup(path, source, data, output):
    with open(path, "w") as f:
        f.write('<JointkinSetup>\n'
                '  <JointkinModel file="%s/models/knee_right.xml"/>\n'
                '  <Output path="%s"/>\n'
                '  <SubjectPattern static="%s/{subject}/static_trial.mat"'
                ' trials="%s/{subject}/{trial}_dynamic.mat"/>\n'
                '</JointkinSetup>\n' % (source, output, data, data))
    return path


def run(cli, *args, check_exit=None):
    result = subprocess.run([cli, "run", *args], capture_output=True, text=True)
    if check_exit is not None and result.returncode != check_exit:
        fail("jointkin run %s exited %d, expected %d:\n%s%s"
             % (" ".join(args), result.returncode, check_exit, result.stdout[-2000:], result.stderr[-2000:]))
    return result


def collect(path):
    """Every object below /subjects and /provenance: datasets and attributes."""
    items = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            attrs = {k: v for k, v in obj.attrs.items() if k not in IGNORED_ATTRIBUTES}
            value = obj[()] if isinstance(obj, h5py.Dataset) else None
            items[name] = (attrs, value)
        for top in ("subjects", "provenance"):
            f[top].visititems(lambda n, o, t=top: visit(t + "/" + n, o))
    return items


def equal_values(a, b):
    if isinstance(a, np.ndarray) and a.dtype.kind == "f":
        return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)
    if isinstance(a, np.ndarray):
        return a.shape == b.shape and np.array_equal(a, b)
    return a == b


def expect_same(path, reference, what):
    a, b = collect(path), collect(reference)
    if set(a) != set(b):
        fail("%s: objects differ from the reference: only in it %s, only in the reference %s"
             % (what, sorted(set(a) - set(b))[:5], sorted(set(b) - set(a))[:5]))
    for name in sorted(a):
        (attrs_a, value_a), (attrs_b, value_b) = a[name], b[name]
        if set(attrs_a) != set(attrs_b) or any(not equal_values(attrs_a[k], attrs_b[k]) for k in attrs_a):
            if not (name.startswith("provenance") and set(attrs_a) == set(attrs_b)):
                fail("%s: attributes of %s differ" % (what, name))
        if not equal_values(value_a, value_b):
            if name == "provenance/setup_xml":  # the setups name different outputs
                continue
            fail("%s: dataset %s differs from the reference" % (what, name))
    print("  %s: %d objects equal to the reference" % (what, len(a)))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    shutil.rmtree(args.work, ignore_errors=True)
    data = os.path.join(args.work, "data")
    make_subjects(args.source, data, 20)

    # 1 and the reference: one job, uninterrupted.
    write_setup(os.path.join(args.work, "ref.xml"), args.source, data, "ref.h5")
    ref = os.path.join(args.work, "ref.h5")
    result = run(args.cli, os.path.join(args.work, "ref.xml"), "--quiet", check_exit=3)
    for subject, reason in (("s05", "'S3'"), ("s12", "static_trial.mat")):
        start = result.stderr.find("subject %s failed" % subject)
        end = result.stderr.find("jointkin:", start + 1)
        if start < 0 or reason not in result.stderr[start:end if end > 0 else None]:
            fail("the failure of %s is not reported with its reason:\n%s" % (subject, result.stderr))
    with h5py.File(ref, "r") as f:
        status = {s: f["subjects"][s].attrs["status"] for s in f["subjects"]}
    ok = sorted(s for s, v in status.items() if v == "ok")
    failed = sorted(s for s, v in status.items() if v == "failed")
    if len(ok) != 18 or failed != ["s05", "s12"]:
        fail("expected 18 ok and s05, s12 failed, got ok %s failed %s" % (ok, failed))
    print("  20 subjects: 18 finished, s05 and s12 failed with their reasons, exit 3")

    # 2: two jobs; and one core, where the subject's own thread makes the
    # HDF5 calls instead of the run's thread.
    write_setup(os.path.join(args.work, "jobs.xml"), args.source, data, "jobs.h5")
    run(args.cli, os.path.join(args.work, "jobs.xml"), "--quiet", "--jobs", "2", check_exit=3)
    expect_same(os.path.join(args.work, "jobs.h5"), ref, "--jobs 2")
    write_setup(os.path.join(args.work, "one.xml"), args.source, data, "one.h5")
    run(args.cli, os.path.join(args.work, "one.xml"), "--quiet", "--threads", "1", check_exit=3)
    expect_same(os.path.join(args.work, "one.h5"), ref, "--threads 1")

    # 3: killed midway, then run again.
    write_setup(os.path.join(args.work, "kill.xml"), args.source, data, "kill.h5")
    # The run streams every subject into kill.h5.partial-<pid> and reports
    # each finished one on stderr; it is killed once six are done.
    process = subprocess.Popen([args.cli, "run", os.path.join(args.work, "kill.xml"), "--jobs", "1"],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    for line in process.stderr:
        if "subjects 6/20 done" in line:
            process.send_signal(signal.SIGKILL)
            break
    else:
        fail("the run finished before it could be killed; make the subjects bigger")
    process.wait()
    partials = [p for p in os.listdir(args.work) if p.startswith("kill.h5.partial-")]
    if len(partials) != 1:
        fail("a killed run should leave one temporary file, found %s" % partials)
    with h5py.File(os.path.join(args.work, partials[0]), "r") as f:
        done_before = sum(1 for s in f["subjects"] if f["subjects"][s].attrs["status"] == "ok")
    # Six done, one of them failed (s05), and the last one's "ok" reaches the
    # disk only with the next subject's flush: at least four.
    if done_before < 4:
        fail("the killed run's temporary file holds %d finished subjects, expected 4 or more"
             % done_before)
    if os.path.exists(os.path.join(args.work, "kill.h5")):
        fail("a killed run left an output file")
    result = run(args.cli, os.path.join(args.work, "kill.xml"), check_exit=3)
    if "subjects taken from an earlier run" not in result.stdout:
        fail("the second run did not resume:\n" + result.stdout[-1000:])
    expect_same(os.path.join(args.work, "kill.h5"), ref, "killed after %d subjects and resumed" % done_before)
    if any(p.startswith("kill.h5.") for p in os.listdir(args.work)):
        fail("the resumed run left the killed run's temporary or lock file behind: %s"
             % [p for p in os.listdir(args.work) if p.startswith("kill.h5.")])

    # 3b: Ctrl-C and SIGTERM stop the run cleanly (exit 130, 143): the
    # finished subjects are published to the output, marked as interrupted,
    # no temporary file is left, and a rerun resumes from the output.
    for sig, code in ((signal.SIGINT, 130), (signal.SIGTERM, 143)):
        name = "stop%d" % code
        write_setup(os.path.join(args.work, name + ".xml"), args.source, data, name + ".h5")
        process = subprocess.Popen([args.cli, "run", os.path.join(args.work, name + ".xml"),
                                    "--jobs", "1"],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        lines = []
        for line in process.stderr:
            lines.append(line)
            if "subjects 3/20 done" in line:
                process.send_signal(sig)
                break
        rest = process.stderr.read()
        process.wait()
        if process.returncode != code:
            fail("%s: exit %s, expected %d:\n%s" % (sig.name, process.returncode, code, rest))
        if "marked as an interrupted run" not in rest:
            fail("%s: the message does not say what was kept:\n%s" % (sig.name, rest))
        left = [p for p in os.listdir(args.work) if p.startswith(name + ".h5.")]
        if left:
            fail("%s: a stopped run left %s behind" % (sig.name, left))
        with h5py.File(os.path.join(args.work, name + ".h5"), "r") as f:
            if f.attrs.get("interrupted") != sig.name:
                fail("%s: the output is not marked interrupted: %s" % (sig.name, dict(f.attrs)))
            kept = sum(1 for s in f["subjects"] if f["subjects"][s].attrs["status"] == "ok")
        if kept < 2:
            fail("%s: the stopped run's output holds %d finished subjects, expected 2 or more"
                 % (sig.name, kept))
        result = run(args.cli, os.path.join(args.work, name + ".xml"), check_exit=3)
        if "%d subjects taken from an earlier run" % kept not in result.stdout:
            fail("%s: the rerun did not resume the %d:\n%s" % (sig.name, kept, result.stdout[-1000:]))
        with h5py.File(os.path.join(args.work, name + ".h5"), "r") as f:
            if "interrupted" in f.attrs:
                fail("%s: the completed rerun is still marked interrupted" % sig.name)
        expect_same(os.path.join(args.work, name + ".h5"), ref, "stopped by %s and resumed" % sig.name)

    # 4: three shards of one setup in parallel, merged. Without --out each
    # writes a file named after its share; with --out where it is told.
    setup = write_setup(os.path.join(args.work, "shards.xml"), args.source, data, "sharded.h5")
    shards = [os.path.join(args.work, "sharded.shard-%d-of-3.h5" % k) for k in (1, 2)]
    shards.append(os.path.join(args.work, "out", "third.h5"))  # a folder that does not exist yet
    processes = [subprocess.Popen([args.cli, "run", setup, "--quiet", "--shard", "%d/3" % k],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                 for k in (1, 2)]
    processes.append(subprocess.Popen([args.cli, "run", setup, "--quiet", "--shard", "3/3",
                                       "--out", shards[2]],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    for p in processes:
        p.wait()
    for path in shards:
        if not os.path.isfile(path):
            fail("a shard did not write %s" % path)
    if os.path.exists(os.path.join(args.work, "sharded.h5")):
        fail("a shard wrote the setup's own output")
    merged = os.path.join(args.work, "merged.h5")
    result = subprocess.run([args.cli, "merge", "-o", merged] + shards, capture_output=True, text=True)
    if result.returncode != 0:
        fail("merge failed: " + result.stderr)
    # The merge keeps the shards' order; compare as sets of objects.
    expect_same(merged, ref, "3 shards merged")
    # With --setup and the third shard missing, its subjects are named and
    # written as failed; the exit status is 3.
    partial = os.path.join(args.work, "merged-missing.h5")
    result = subprocess.run([args.cli, "merge", "--setup", setup, "-o", partial] + shards[:2],
                            capture_output=True, text=True)
    with h5py.File(shards[2], "r") as f:
        lost = sorted(f["subjects"])
    if result.returncode != 3 or not lost:
        fail("merge --setup with a shard missing: exit %d, lost %s: %s"
             % (result.returncode, lost, result.stderr))
    with h5py.File(partial, "r") as f, h5py.File(ref, "r") as r:
        for s in r["subjects"]:
            status, error = f["subjects"][s].attrs["status"], f["subjects"][s].attrs.get("error", "")
            if s in lost and (status != "failed" or "in none of the merged files" not in error
                              or "subject %s is missing" % s not in result.stderr):
                fail("merge --setup: missing %s is %s (%r), stderr: %s" % (s, status, error, result.stderr))
            if s not in lost and status != r["subjects"][s].attrs["status"]:
                fail("merge --setup: %s is %s, in the reference %s" % (s, status, r["subjects"][s].attrs["status"]))

    # 5: scripts/slurm_batch.sh through a stand-in sbatch that runs each array
    # task and then the dependent merge in this machine's shell.
    fake = os.path.join(args.work, "fakebin")
    os.makedirs(fake, exist_ok=True)
    with open(os.path.join(fake, "sbatch"), "w") as f:
        f.write('#!/usr/bin/env bash\n'
                'array=""; script="${@: -1}"\n'
                'for a in "$@"; do case "$a" in --array=*) array="${a#--array=}";; esac; done\n'
                'if [ -n "$array" ]; then for k in $(seq ${array%-*} ${array#*-}); do '
                'SLURM_ARRAY_TASK_ID=$k bash "$script" >/dev/null || exit 1; done; echo 1001; '
                'else bash "$script" >/dev/null || exit 1; echo 1002; fi\n')
    os.chmod(os.path.join(fake, "sbatch"), 0o755)
    write_setup(os.path.join(args.work, "slurm.xml"), args.source, data, "slurm.h5")
    env = dict(os.environ, PATH=fake + os.pathsep + os.environ["PATH"], JOINTKIN=args.cli)
    result = subprocess.run(["bash", os.path.join(args.source, "scripts", "slurm_batch.sh"),
                             os.path.join(args.work, "slurm.xml"), "4",
                             "--out", os.path.join(args.work, "slurm.h5")], env=env, capture_output=True, text=True)
    if result.returncode != 0:
        fail("slurm_batch.sh failed:\n" + result.stdout + result.stderr)
    expect_same(os.path.join(args.work, "slurm.h5"), ref, "slurm_batch.sh, 4 shards")
    print("test_batch: OK")


if __name__ == "__main__":
    main()
