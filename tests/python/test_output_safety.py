#!/usr/bin/python3
"""Runs that must not damage an input, leave a half-written file or reuse a
result made under other settings (docs/output-safety.md, docs/inputs.md).

One check per case; a refused run must exit 1, name the user's path and
what to do, leave every input's bytes as they were and leave no temporary
or lock file. The file-system cases mount small tmpfs file systems (root
only); without root they are skipped with a message saying so.
Usage: test_output_safety.py --cli PATH --source REPO --work DIR [--only CHECK]
"""
import argparse
import hashlib
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import h5py

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from test_batch import expect_same  # noqa: E402


def fail(message):
    print("test_output_safety: FAIL: " + message)
    sys.exit(1)


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def snapshot(paths):
    return {p: digest(p) for p in paths}


def leftovers(folder):
    return sorted(n for n in os.listdir(folder) if ".partial-" in n or n.endswith(".lock"))


class Case:
    """The inputs of one small run: model (with an included segment), static
    and dynamic trial, a setup including the model."""

    def __init__(self, source, folder, frames=400, seed=1):
        self.folder = folder
        os.makedirs(folder, exist_ok=True)
        subprocess.run([sys.executable, os.path.join(source, "scripts", "reference", "make_example_trial.py"),
                        "--out", folder, "--frames", str(frames), "--seed", str(seed), "--no-truth"],
                       check=True, stdout=subprocess.DEVNULL)
        self.static = os.path.join(folder, "static_trial.mat")
        self.trial = os.path.join(folder, "jump_dynamic.mat")
        with open(os.path.join(source, "models", "knee_right.xml")) as f:
            text = f.read()
        segment = re.search(r"<Segment .*?</Segment>", text, re.S).group(0)
        self.segment = os.path.join(folder, "thigh.xml")
        with open(self.segment, "w") as f:
            f.write(segment + "\n")
        self.model = os.path.join(folder, "model.xml")
        with open(self.model, "w") as f:
            f.write(text.replace(segment, '<Segment file="thigh.xml"/>'))
        self.setup = self.write_setup("setup.xml", "out.h5")

    def write_setup(self, name, output, model=None, processing=""):
        path = os.path.join(self.folder, name)
        with open(path, "w") as f:
            f.write('<JointkinSetup>\n  <JointkinModel file="%s"/>\n  <Input>%s</Input>\n'
                    '  <Output path="%s"/>\n  <Subject id="s01">\n    <Static path="%s"/>\n'
                    '    <Trial path="%s" name="jump"/>\n  </Subject>\n</JointkinSetup>\n'
                    % (model or self.model, processing, output, self.static, self.trial))
        return path

    def inputs(self):
        return [self.static, self.trial, self.model, self.segment, self.setup]

    def args(self, out, *extra, quiet=True):
        return ["--model", self.model, "--static", self.static, "--trial", self.trial,
                "--out", out, *(["--quiet"] if quiet else []), *extra]


def run(cli, args, timeout=120, **kw):
    try:
        return subprocess.run([cli, "run", *args], capture_output=True, text=True, timeout=timeout, **kw)
    except subprocess.TimeoutExpired:
        fail("jointkin run %s did not end within %d s" % (" ".join(args), timeout))


def expect_refused(cli, case, args, expected, what, folder=None, **kw):
    before = snapshot(case.inputs())
    result = run(cli, args, timeout=60, **kw)
    if result.returncode != 1:
        fail("%s: exit %d, expected 1:\n%s" % (what, result.returncode, result.stderr[-1500:]))
    if "internal error" in result.stderr or expected not in result.stderr:
        fail("%s: the message does not say '%s':\n%s" % (what, expected, result.stderr[-1500:]))
    if snapshot(case.inputs()) != before:
        fail("%s: an input file changed" % what)
    for place in {folder or case.folder, case.folder}:
        if os.path.isdir(place) and leftovers(place):
            fail("%s: left %s behind" % (what, leftovers(place)))
    print("  %s: refused (exit 1), inputs unchanged, nothing left behind" % what)
    return result


class Mount:
    """A tmpfs of `size` at `path`, unmounted on exit; None when it cannot be made."""

    def __init__(self, path, options):
        self.path, self.options = path, options

    def __enter__(self):
        os.makedirs(self.path, exist_ok=True)
        made = subprocess.run(["mount", "-t", "tmpfs", "-o", self.options, "tmpfs", self.path],
                              capture_output=True, text=True)
        if made.returncode != 0:
            print("  SKIPPED (cannot mount a tmpfs: %s): %s" % (made.stderr.strip() or "not root", self.options))
            return None
        return self.path

    def __exit__(self, *exc):
        subprocess.run(["umount", self.path], capture_output=True)
        shutil.rmtree(self.path, ignore_errors=True)


def fill(folder, leave_bytes):
    """Fills the file system of `folder` up to `leave_bytes` free."""
    stat = os.statvfs(folder)
    free = stat.f_bavail * stat.f_frsize
    with open(os.path.join(folder, "filler"), "wb") as f:
        f.write(b"\0" * max(0, free - leave_bytes))


def check_output_is_input(cli, case):
    os.makedirs(os.path.join(case.folder, "sub"), exist_ok=True)
    os.symlink(case.setup, os.path.join(case.folder, "link.h5"))
    for out, role in ((case.segment, "setup's include"),
                      (os.path.join(case.folder, "sub", "..", "jump_dynamic.mat"), "trial"),
                      (os.path.join(case.folder, "link.h5"), "setup")):
        expect_refused(cli, case, [case.setup, "--out", out, "--quiet"], "is the same file as the " + role,
                       "output = the %s (%s)" % (role, os.path.relpath(out, case.folder)))
    os.remove(os.path.join(case.folder, "link.h5"))


def check_unwritable_places(cli, case, work):
    folder = os.path.join(case.folder, "results")
    os.makedirs(folder)
    expect_refused(cli, case, case.args(folder), "the output is a folder", "output is a folder")
    long_name = os.path.join(folder, "x" * 246 + ".h5")  # 249 characters, 265 with .partial-<pid>
    expect_refused(cli, case, case.args(long_name), "the file name is too long", "file name too long",
                   folder)
    # Not writable: as the user nobody in a folder of root's (root writes everywhere).
    shared = os.path.join(work, "shared")
    os.makedirs(shared)
    for path in case.inputs():
        shutil.copy(path, shared)
    os.chmod(shared, 0o755)
    nobody = Case.__new__(Case)
    nobody.folder = shared
    nobody.static, nobody.trial = os.path.join(shared, "static_trial.mat"), os.path.join(shared, "jump_dynamic.mat")
    nobody.model, nobody.segment = os.path.join(shared, "model.xml"), os.path.join(shared, "thigh.xml")
    nobody.setup = os.path.join(shared, "setup.xml")
    if os.getuid() == 0:
        expect_refused(cli, nobody, nobody.args(os.path.join(shared, "out.h5")),
                       "cannot write in the output folder", "folder not writable (user nobody)",
                       preexec_fn=lambda: (os.setgid(65534), os.setuid(65534)))
    else:
        print("  SKIPPED (not root, cannot switch to the user nobody): folder not writable")
    with Mount(os.path.join(work, "readonly"), "ro,size=1m") as mounted:
        if mounted:
            expect_refused(cli, case, case.args(os.path.join(mounted, "out.h5")),
                           "is on a read-only file system; choose an output elsewhere", "read-only file system",
                           mounted)


def check_full_disk(cli, case, big, work):
    with Mount(os.path.join(work, "small"), "size=8m") as mounted:
        if not mounted:
            return
        out = os.path.join(mounted, "out.h5")
        first = run(cli, case.args(out))
        if first.returncode != 0:
            fail("the first run onto the small file system failed:\n" + first.stderr)
        kept = digest(out)
        fill(mounted, 3 << 20)  # room to start, not to finish: the big trial with poses is ~20 MB
        result = expect_refused(cli, big, big.args(out, "--poses"), "could not write the result file",
                                "disk full during the run", mounted)
        if digest(out) != kept:
            fail("disk full: the earlier output changed")
        if result.returncode == 139 or "Segmentation" in result.stderr:
            fail("disk full: the run crashed")
        os.remove(os.path.join(mounted, "filler"))
        fill(mounted, 200 << 10)
        expect_refused(cli, big, big.args(out), "KiB are free", "disk full before the run", mounted)
        if digest(out) != kept:
            fail("disk full before the run: the earlier output changed")
        os.remove(os.path.join(mounted, "filler"))
        # A batch of many subjects that fills the disk partway: with two
        # cores the subjects' HDF5 calls (a finish, its flush) fail on the
        # run's thread, and must end the run as a failure of the worker does.
        batch = os.path.join(case.folder, "batch_full.xml")
        subjects = "".join('  <Subject id="s%02d">\n    <Static path="%s"/>\n'
                           '    <Trial path="%s" name="jump"/>\n  </Subject>\n'
                           % (k, case.static, case.trial) for k in range(60))
        with open(batch, "w") as f:
            f.write('<JointkinSetup>\n  <JointkinModel file="%s"/>\n  <Output path="%s"/>\n%s'
                    '</JointkinSetup>\n' % (case.model, out, subjects))
        fill(mounted, 2 << 20)  # room to start (the run wants about 1 MiB), not for 60 subjects
        for jobs in ("1", "2"):
            result = expect_refused(cli, case, [batch, "--quiet", "--poses", "--jobs", jobs],
                                    "could not write the result file",
                                    "disk full during a batch, --jobs " + jobs, mounted)
            if digest(out) != kept:
                fail("disk full during a batch: the earlier output changed")
            if result.returncode == 139 or "Segmentation" in result.stderr:
                fail("disk full during a batch: the run crashed")
        os.remove(batch)
        print("  full disk: the earlier output is byte for byte the same")


def check_special_files(cli, case, big):
    fifo = os.path.join(case.folder, "pipe.mat")
    os.mkfifo(fifo)
    args = ["--model", case.model, "--static", case.static, "--trial", fifo, "--out",
            os.path.join(case.folder, "fifo.h5"), "--quiet"]
    expect_refused(cli, case, args, "is a FIFO", "a FIFO as a trial")
    for target, kind, name in (("/dev/zero", "character device", "/dev/zero"), (fifo, "FIFO", "a FIFO")):
        setup = case.write_setup("special.xml", "special.h5", model=target)
        expect_refused(cli, case, [setup, "--quiet"], "is a " + kind, "%s as an include" % name)
    # merge reads result files: a FIFO among them is refused, not waited on
    merged = os.path.join(case.folder, "merged.h5")
    try:
        result = subprocess.run([cli, "merge", "-o", merged, fifo], capture_output=True, text=True,
                                timeout=30)
    except subprocess.TimeoutExpired:
        fail("merge of a FIFO did not end within 30 s")
    if result.returncode != 1 or "is a FIFO" not in result.stderr or os.path.exists(merged):
        fail("merge of a FIFO: exit %d\n%s" % (result.returncode, result.stderr))
    print("  a FIFO as a result file to merge: refused (exit 1)")
    os.remove(fifo)
    os.remove(os.path.join(case.folder, "special.xml"))
    env = dict(os.environ, JOINTKIN_MAX_TRIAL_MB="0")
    expect_refused(cli, case, case.args(os.path.join(case.folder, "x.h5")), "JOINTKIN_MAX_TRIAL_MB",
                   "an unreadable size limit", env=env)
    env = dict(os.environ, JOINTKIN_MAX_TRIAL_MB="1")
    expect_refused(cli, big, big.args(os.path.join(big.folder, "x.h5")), "more than the 1 MiB",
                   "a trial over the size limit", env=env)


def start_and_freeze(cli, args, lock):
    """Starts a run and stops it (SIGSTOP) as soon as it holds `lock`, before
    its first subject can finish."""
    process = subprocess.Popen([cli, "run", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while time.time() < deadline:
        if os.path.exists(lock) and open(lock).read().startswith("%d " % process.pid):
            process.send_signal(signal.SIGSTOP)
            return process
        if process.poll() is not None:
            fail("the run ended before it could be stopped; make the trial longer")
        time.sleep(0.001)
    fail("the run never took its lock")


def check_stop_before_any_subject(cli, case, work):
    """SIGTERM before a subject is finished: nothing is written, the earlier
    output (of other options, so nothing resumes) is left as it was."""
    out = os.path.join(work, "stopped.h5")
    if run(cli, case.args(out)).returncode != 0:
        fail("the first run failed")
    kept, inputs = digest(out), snapshot(case.inputs())
    process = start_and_freeze(cli, case.args(out, "--angle-units", "rad"), out + ".lock")
    process.send_signal(signal.SIGTERM)
    process.send_signal(signal.SIGCONT)
    _, err = process.communicate(timeout=60)
    if process.returncode != 143 or "nothing was written" not in err:
        fail("SIGTERM before the first subject: exit %s\n%s" % (process.returncode, err))
    if digest(out) != kept or leftovers(work) or snapshot(case.inputs()) != inputs:
        fail("SIGTERM before the first subject: the earlier output changed or %s were left" % leftovers(work))
    print("  SIGTERM before any subject finished: exit 143, nothing written, earlier output kept")


def check_two_runs(cli, case, work):
    """The first run is frozen (SIGSTOP) while it holds the lock; the second
    must refuse, naming it; the first then finishes undisturbed."""
    out = os.path.join(work, "two.h5")
    reference = os.path.join(work, "two_reference.h5")
    if run(cli, case.args(reference)).returncode != 0:
        fail("the reference run failed")
    inputs = snapshot(case.inputs())
    first = start_and_freeze(cli, case.args(out), out + ".lock")
    try:
        result = run(cli, case.args(out), timeout=60)
        if result.returncode != 1 or "pid %d on host %s" % (first.pid, os.uname().nodename) not in result.stderr:
            fail("a second run on the same output did not refuse naming the first:\n" + result.stderr)
        print("  two runs at once: the second refused, naming pid %d" % first.pid)
        # Ctrl-C while waiting gives up, touching nothing.
        given_up = subprocess.Popen([cli, "run", *case.args(out), "--wait-lock"],
                                    stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(1)
        given_up.send_signal(signal.SIGINT)
        _, err = given_up.communicate(timeout=60)
        if given_up.returncode != 1 or "stopped while waiting for pid %d" % first.pid not in err:
            fail("Ctrl-C while waiting for the lock: exit %s\n%s" % (given_up.returncode, err))
        # Not --quiet: the notice that it waits is a warning, which --quiet leaves out.
        waiting = subprocess.Popen([cli, "run", *case.args(out, quiet=False), "--wait-lock"],
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(1)
        if waiting.poll() is not None:
            fail("--wait-lock did not wait:\n" + waiting.stderr.read())
    finally:
        first.send_signal(signal.SIGCONT)
    first.wait(timeout=120)
    if first.returncode != 0:
        fail("the first run was disturbed: exit %d\n%s" % (first.returncode, first.stderr.read()))
    expect_same(out, reference, "the first of two runs")
    _, err = waiting.communicate(timeout=120)
    if waiting.returncode != 0 or "waiting for pid %d" % first.pid not in err:
        fail("--wait-lock: exit %d\n%s" % (waiting.returncode, err))
    expect_same(out, reference, "the run that waited")
    if leftovers(work) or snapshot(case.inputs()) != inputs:
        fail("two runs left %s or changed an input" % leftovers(work))
    print("  --wait-lock: waited for the first, then wrote the same file")


def check_rerun_with_other_options(cli, case, work):
    out = os.path.join(work, "options.h5")

    def rerun(extra, expected, reference_name):
        result = run(cli, case.args(out, *extra, quiet=False))  # the summary is checked
        if result.returncode != 0 or expected not in result.stdout:
            fail("rerun %s: expected '%s' in:\n%s%s" % (extra, expected, result.stdout[-800:], result.stderr[-800:]))
        reference = os.path.join(work, reference_name)
        if run(cli, case.args(reference, *extra)).returncode != 0:
            fail("reference run %s failed" % extra)
        expect_same(out, reference, "rerun %s" % " ".join(extra))

    if run(cli, case.args(out)).returncode != 0:
        fail("the first run failed")
    rerun([], "1 subjects taken from an earlier run", "same.h5")
    rerun(["--angle-units", "rad"], "1 recomputed: angle units changed", "rad.h5")
    with h5py.File(out, "r") as f:
        if f.attrs["angle_unit"] != "rad":
            fail("the rerun in radians kept degrees")
    rerun(["--angle-units", "rad", "--poses"], "1 recomputed: poses changed", "poses.h5")
    rerun(["--angle-units", "rad", "--poses", "--checksum", "sha256"], "1 recomputed: checksums changed",
          "sha.h5")
    # A setup's processing: low-pass, then gap fill.
    setup_out = os.path.join(work, "setup_options.h5")
    for processing, expected in (("", None), ('<LowPass cutoff_hz="6"/>', "low-pass changed"),
                                 ('<GapFill max_frames="5"/><LowPass cutoff_hz="6"/>', "gap fill changed")):
        setup = case.write_setup("options.xml", setup_out, processing=processing)
        result = run(cli, [setup])
        if result.returncode != 0 or (expected and "1 recomputed: " + expected not in result.stdout):
            fail("setup rerun with %s: expected '%s':\n%s%s" % (processing, expected, result.stdout, result.stderr))
        fresh = case.write_setup("fresh.xml", os.path.join(work, "fresh.h5"), processing=processing)
        if run(cli, [fresh, "--quiet"]).returncode != 0:
            fail("fresh setup run failed")
        expect_same(setup_out, os.path.join(work, "fresh.h5"), "setup rerun %s" % (expected or "unchanged"))
        os.remove(os.path.join(work, "fresh.h5"))
    # An include of the model changed: the included segment's text.
    with open(case.segment) as f:
        segment = f.read()
    with open(case.segment, "w") as f:
        f.write(segment.replace("<Segment ", "<!-- edited -->\n<Segment ", 1))
    result = run(cli, [setup])
    if result.returncode != 0 or "1 recomputed: model includes changed" not in result.stdout:
        fail("an edited include did not recompute:\n" + result.stdout + result.stderr)
    print("  reruns with other options recompute and say why")


def check_merge_output_is_input(cli, case, work):
    """jointkin merge never replaces one of its inputs (or its --setup)."""
    folder = os.path.join(work, "merge")
    os.makedirs(folder, exist_ok=True)
    a, b = os.path.join(folder, "a.h5"), os.path.join(folder, "b.h5")
    for out, subject in ((a, "sa"), (b, "sb")):
        if run(cli, case.args(out, "--subject", subject)).returncode != 0:
            fail("merge check: the run that makes %s failed" % out)
    os.symlink(a, os.path.join(folder, "link.h5"))
    for out, expected in ((a, "same file as the input"),
                          (os.path.join(folder, "sub", "..", "b.h5"), "same file as the input"),
                          (os.path.join(folder, "link.h5"), "same file as the input"),
                          (case.setup, "same file as the setup")):
        os.makedirs(os.path.join(folder, "sub"), exist_ok=True)
        before = snapshot([a, b, case.setup])
        args = [cli, "merge", "--out", out, a, b]
        if expected.endswith("setup"):
            args[2:2] = ["--setup", case.setup]
        result = subprocess.run(args, capture_output=True, text=True, timeout=60)
        if result.returncode != 1 or expected not in result.stderr:
            fail("merge --out %s: exit %d, expected 1 saying '%s':\n%s"
                 % (out, result.returncode, expected, result.stderr[-1500:]))
        if snapshot([a, b, case.setup]) != before:
            fail("merge --out %s: an input changed" % out)
        if leftovers(folder):
            fail("merge --out %s: left %s behind" % (out, leftovers(folder)))
    print("  merge onto one of its inputs or its setup: refused (exit 1), inputs unchanged")


CHECKS = ["output_is_input", "unwritable_places", "special_files", "full_disk", "two_runs",
          "stop_before_any_subject", "rerun_with_other_options", "merge_output_is_input"]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--work", required=True)
    parser.add_argument("--only", help="run one check: " + ", ".join(CHECKS))
    args = parser.parse_args()
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    os.chmod(args.work, 0o755)
    case = Case(args.source, os.path.join(args.work, "case"))
    big = Case(args.source, os.path.join(args.work, "big"), frames=60000, seed=2)
    checks = {
        "output_is_input": lambda: check_output_is_input(args.cli, case),
        "unwritable_places": lambda: check_unwritable_places(args.cli, case, args.work),
        "special_files": lambda: check_special_files(args.cli, case, big),
        "full_disk": lambda: check_full_disk(args.cli, case, big, args.work),
        "two_runs": lambda: check_two_runs(args.cli, big, args.work),
        "stop_before_any_subject": lambda: check_stop_before_any_subject(args.cli, big, args.work),
        "rerun_with_other_options": lambda: check_rerun_with_other_options(args.cli, case, args.work),
        "merge_output_is_input": lambda: check_merge_output_is_input(args.cli, case, args.work),
    }
    assert list(checks) == CHECKS
    for name in [args.only] if args.only else CHECKS:
        checks[name]()
    print("test_output_safety: OK")


if __name__ == "__main__":
    main()
