#!/usr/bin/python3
"""Whole-run speed and peak memory: jointkin against the numpy peer on one big trial.

    bench_vs_numpy.py [--frames 1000000] [--repeats 5] [--cli build/plugin/jointkin]
                      [--work DIR] [--keep-outputs] [--kernel-bench PATH]

Generates a trial of --frames frames (make_example_trial.py: the 247-frame jump
repeated), then, in one session and --repeats times over, runs every row's
processes one after another, each into a new output file (a rerun on an
existing output resumes and computes nothing), and reports medians:
  (a) angles only: jointkin writing the lean output (`--no-poses` on a CLI whose
      default writes poses; no flag on one with `--poses`) against
      scripts/reference/jointkin_numpy.py --no-poses;
  (b) with poses: jointkin writing poses (its default, or `--poses`) against
      jointkin_numpy.py --poses;
  (c) peak memory (VmHWM, from /usr/bin/time, the largest of --memory-repeats
      runs of their own) of each process of (a) and (b), beside the trial's
      marker bytes and the target <= 1.2 x marker bytes + 64 MB (MB = 10^6 bytes);
  (d) jointkin on 2 threads over 1 thread (lean output), if `jointkin run --help`
      lists --threads. Each repeat runs the numpy peers first, then jointkin
      with poses, lean, 2 threads, lean, 1 thread: a run right after the numpy
      peer took 1.5-3.6 ms longer (December 2026), and each of the pair then
      follows the same kind of run (the lean row gets two runs a repeat);
  (e) the kernel alone, 1 M frames in memory on one core: the frames/s of
      build/tests/benchmarks/kernel_benchmark --benchmark_filter=Million (built with
      -DJOINTKIN_BUILD_BENCHMARKS=ON; --kernel-bench another path, or none).
Every run is a whole process (read .mat, calibrate, every frame, write HDF5),
so start-up and file I/O are in both numbers. Before the table it checks, on the
first repeat, that jointkin's and numpy's files of each row hold the same
datasets and that every angle set agrees to 1e-9 deg; exit status 1 if not.
The numpy processes run with OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE removed from
their environment (nothing set for the C++ side touches the reference).

The timed runs are started directly and timed from their start to their end.
Memory is measured in runs of its own, under /usr/bin/time: the wrapper's own
start (a fork and an exec more) added 4-5 ms to every run it timed (alternating
runs, N=15: 66.5 against 71.5 ms on two threads, 106.1 against 110.4 ms on
one), which is no part of either program. Without /usr/bin/time, memory comes
from os.wait4, whose ru_maxrss also counts this script's own resident memory at
the moment it starts the child.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(HERE)
PYTHON = "/usr/bin/python3"
NUMPY_PEER = os.path.join(HERE, "reference", "jointkin_numpy.py")
TRIAL_MAKER = os.path.join(HERE, "reference", "make_example_trial.py")
BLAS_VARS = ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")
TIME = "/usr/bin/time"
SUBJECT = "s07"
ANGLE_TOL_DEG = 1e-9
MB = 1e6
KERNEL_BENCH = os.path.join(SOURCE, "build", "tests", "benchmarks", "kernel_benchmark")


# ---------------------------------------------------------------- processes
def numpy_environment():
    """os.environ without the BLAS variables, and the names of those that were set."""
    return ({k: v for k, v in os.environ.items() if k not in BLAS_VARS},
            [k for k in BLAS_VARS if k in os.environ])


def spawn(cmd, log_path, env=None):
    """Run cmd to completion, output to log_path: (wall seconds from its start to
    its end, its rusage). Raises RuntimeError with the log's tail when cmd fails."""
    with open(log_path, "w") as log:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
        _, status, usage = os.wait4(proc.pid, 0)
        seconds = time.perf_counter() - t0
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        with open(log_path) as log:
            tail = log.read()[-2000:]
        raise RuntimeError("exit status %d: %s\n%s" % (code, " ".join(cmd), tail))
    return seconds, usage


def run_timed(cmd, log_path, env=None):
    """The wall seconds of cmd, started directly (spawn())."""
    return spawn(cmd, log_path, env)[0]


def run_measured(cmd, log_path, env=None):
    """Run cmd to completion; (wall seconds, peak resident bytes VmHWM). The
    seconds include /usr/bin/time's own start where it is used (about 5 ms here):
    run_timed() times a run alone."""
    use_time = os.access(TIME, os.X_OK)
    rss_path = log_path + ".rss"
    seconds, usage = spawn([TIME, "-f", "%M", "-o", rss_path] + cmd if use_time else cmd,
                           log_path, env)
    if use_time:
        with open(rss_path) as f:
            peak_kib = int(f.read().split()[-1])  # after any "Command exited ..." line
        os.remove(rss_path)
    else:
        peak_kib = usage.ru_maxrss
    return seconds, peak_kib * 1024


def read_run_options(cli):
    """The long options `cli run --help` lists (a set of strings like '--jobs')."""
    proc = subprocess.run([cli, "run", "--help"], stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    return set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", proc.stdout))


def choose_pose_flags(options):
    """(flags for the lean output, flags for poses, a note) for a CLI with `options`:
    a CLI with --poses is lean by default; one with only --no-poses writes poses."""
    if "--poses" in options:
        return [], ["--poses"], "lean by default, `--poses` for poses"
    if "--no-poses" in options:
        return ["--no-poses"], [], "poses by default, `--no-poses` for the lean output"
    return [], [], "WARNING: run --help lists neither --poses nor --no-poses"


# ---------------------------------------------------------------- inputs
def count_mat_frames(path):
    """Frames of a .mat trial and the bytes of its markers (every N x 3 variable but
    `time`, as doubles), without loading it; (0, 0) if there is no such file."""
    import scipy.io
    if not os.path.isfile(path):
        return 0, 0
    frames, marker_bytes = 0, 0
    for name, shape, _ in scipy.io.whosmat(path):
        if name != "time" and len(shape) == 2 and shape[1] == 3:
            frames = shape[0]
            marker_bytes += shape[0] * 3 * 8
    return frames, marker_bytes


def make_trial(folder, frames, name, extra=()):
    """<folder>/<name>_dynamic.mat and static_trial.mat of `frames` frames, generated
    unless already there with that many frames. Returns the dynamic trial's path."""
    path = os.path.join(folder, "%s_dynamic.mat" % name)
    if (count_mat_frames(path)[0] != frames
            or not os.path.isfile(os.path.join(folder, "static_trial.mat"))):
        subprocess.run([PYTHON, TRIAL_MAKER, "--out", folder, "--frames", str(frames),
                        "--cycle-frames", "247", "--name", name, "--no-truth",
                        "--format", "mat"] + list(extra), check=True, stdout=subprocess.DEVNULL)
    return path


def settle_page_cache(paths):
    """Puts each input's page cache in the state of a file read once from disk:
    written back, dropped (POSIX_FADV_DONTNEED) and read once in order. The
    state a file happens to be in is otherwise measured with it: the 1 M-frame
    trial of an earlier session, cached for hours after being read piecemeal,
    was read by pread at 7.9 GB/s, a fresh copy of the same bytes at 11.7
    GB/s, and jointkin's run took 140 against 121 ms (one thread) and 93
    against 79 ms (two). Every process of a benchmark, numpy's included,
    then reads the same cached pages."""
    for path in paths:
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
            os.posix_fadvise(fd, 0, 0, os.POSIX_FADV_DONTNEED)
            while os.read(fd, 1 << 20):
                pass
        finally:
            os.close(fd)


# ---------------------------------------------------------------- output checks
def list_datasets(path):
    """{dataset name: (shape, dtype, compression)} of an HDF5 file."""
    import h5py
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(
            name, (obj.shape, str(obj.dtype), obj.compression))
            if isinstance(obj, h5py.Dataset) else None)
    return out


def compare_datasets(cli_h5, numpy_h5):
    """(differences, storage notes): lines naming every dataset one file has and the
    other lacks or whose shape or type differ, and lines naming those whose
    compression differs; both empty when the files hold the same datasets alike."""
    a, b = list_datasets(cli_h5), list_datasets(numpy_h5)
    lines = ["only in jointkin's file: " + n for n in sorted(set(a) - set(b))]
    lines += ["only in numpy's file: " + n for n in sorted(set(b) - set(a))]
    common = sorted(set(a) & set(b))
    lines += ["%s: jointkin %s %s, numpy %s %s" % (n, a[n][0], a[n][1], b[n][0], b[n][1])
              for n in common if a[n][:2] != b[n][:2]]
    notes = ["%s: compression jointkin %s, numpy %s" % (n, a[n][2], b[n][2])
             for n in common if a[n][2] != b[n][2]]
    return lines, notes


def compare_angles(cli_h5, numpy_h5):
    """{angle dataset: max |jointkin - numpy| in degrees} over every angle set (a
    dataset with a `sequence` attribute) both files hold; inf where NaN sits at
    different frames or the shapes differ."""
    import h5py
    import numpy as np
    errors = {}
    with h5py.File(cli_h5, "r") as c, h5py.File(numpy_h5, "r") as n:
        names = []
        c.visititems(lambda name, obj: names.append(name)
                     if isinstance(obj, h5py.Dataset) and "sequence" in obj.attrs else None)
        for name in names:
            if name not in n:
                continue
            a, b = np.asarray(c[name][()], float), np.asarray(n[name][()], float)
            if a.shape != b.shape or not np.array_equal(np.isnan(a), np.isnan(b)):
                errors[name] = float("inf")
                continue
            ok = ~np.isnan(a)
            errors[name] = float(np.max(np.abs(a[ok] - b[ok]))) if ok.any() else 0.0
    return errors


def check_outputs(label, cli_h5, numpy_h5):
    """Print the dataset and angle comparison of one row; True if they hold the same
    datasets and the angles agree (a difference in compression only is printed)."""
    differences, notes = compare_datasets(cli_h5, numpy_h5)
    errors = compare_angles(cli_h5, numpy_h5)
    worst = max(errors.values()) if errors else float("inf")
    agree = not differences and worst <= ANGLE_TOL_DEG
    print("%s: %s datasets; angles max |jointkin - numpy| %.3g deg over %d sets (%s)"
          % (label, "same" if not differences else "DIFFERENT", worst, len(errors),
             "ok" if agree else "NOT OK, tolerance %g deg" % ANGLE_TOL_DEG))
    for line in differences:
        print("    " + line)
    for line in notes:
        print("    (storage) " + line)
    return agree


# ---------------------------------------------------------------- timing
class Series:
    """Repeated runs of one command: wall seconds and peak memory of each."""

    def __init__(self, label, make_cmd, env=None):
        self.label, self.make_cmd, self.env = label, make_cmd, env
        self.seconds, self.peaks, self.first_cmd = [], [], None

    def run(self, out_path, log_path):
        """One timed run into out_path, a new file."""
        cmd = self.command(out_path)
        self.first_cmd = self.first_cmd or cmd
        self.seconds.append(run_timed(cmd, log_path, self.env))
        self.check_written(out_path, cmd)

    def measure_peak(self, out_path, log_path):
        """One run into out_path for its peak memory only."""
        cmd = self.command(out_path)
        self.peaks.append(run_measured(cmd, log_path, self.env)[1])
        self.check_written(out_path, cmd)

    def command(self, out_path):
        if os.path.exists(out_path):
            raise RuntimeError("%s exists: a run on it would resume, not compute" % out_path)
        return self.make_cmd(out_path)

    @staticmethod
    def check_written(out_path, cmd):
        if not os.path.exists(out_path):
            raise RuntimeError("exited 0 but wrote no %s: %s" % (out_path, " ".join(cmd)))

    def median(self):
        return statistics.median(self.seconds)

    def peak_mb(self):
        return max(self.peaks) / MB

    def describe(self):
        return "%s: median %.3f s of %s; peak %.0f MB" % (
            self.label, self.median(), ", ".join("%.3f" % s for s in self.seconds),
            self.peak_mb())


def run_repeats(series, repeats, work, keep, check=None, order=None, memory_repeats=2):
    """Run the Series of `order` (default: `series`; one may come more than once)
    in turn, once per repeat, each into a new file under work. After the first
    repeat, check(paths by label) runs before the files go (unless keep). Then
    memory_repeats runs of each Series for its peak memory. Returns check's
    result."""
    order = order or series
    result = None
    for r in range(repeats):
        paths, written = {}, []
        for k, s in enumerate(order):
            turn = "-%d" % (order[:k].count(s) + 1) if s in order[:k] else ""
            stem = os.path.join(work, "%s-%d%s" % (re.sub(r"\W+", "_", s.label), r, turn))
            s.run(stem + ".h5", stem + ".log")
            paths.setdefault(s.label, stem + ".h5")
            written.append(stem + ".h5")
        if r == 0 and check:
            result = check(paths)
        if not keep:
            for p in written:
                os.remove(p)
    for r in range(memory_repeats):
        for s in series:
            stem = os.path.join(work, "%s-memory-%d" % (re.sub(r"\W+", "_", s.label), r))
            s.measure_peak(stem + ".h5", stem + ".log")
            if not keep:
                os.remove(stem + ".h5")
    return result


def flags_cell(flags):
    """How a table row names the flags it passed to jointkin."""
    return "`%s`" % " ".join(flags) if flags else "jointkin's default"


def print_table(title, rows):
    """A markdown table: rows of (row, jointkin, numpy, x numpy, goal)."""
    print()
    print(title)
    print()
    print("| row | jointkin | numpy | x numpy | goal |")
    print("|---|---|---|---|---|")
    for row in rows:
        print("| " + " | ".join(row) + " |")


def measure_memory_floor(trial, repeats):
    """What any implementation that copies the trial into its memory pays: (seconds
    to read the trial into a fresh buffer, first-touch GB/s of fresh anonymous memory,
    GB/s of rewriting touched memory), best of `repeats`."""
    import numpy as np
    read_s, fresh, reused = float("inf"), 0.0, 0.0
    for _ in range(repeats):
        buf = bytearray(os.path.getsize(trial))
        t0 = time.perf_counter()
        with open(trial, "rb", buffering=0) as f:
            f.readinto(buf)
        read_s = min(read_s, time.perf_counter() - t0)
        del buf
        n = 256 << 20
        t0 = time.perf_counter()
        a = np.empty(n, dtype=np.uint8)
        a.fill(1)
        t1 = time.perf_counter()
        a.fill(2)
        t2 = time.perf_counter()
        fresh, reused = max(fresh, n / 1e9 / (t1 - t0)), max(reused, n / 1e9 / (t2 - t1))
        del a
    return read_s, fresh, reused


# ---------------------------------------------------------------- main
def run_kernel_bench(path):
    """Runs the Google Benchmark kernel bench's 1 M-frame cases; {"text": its output,
    "rates": {case name: frames/s}}, or None where there is no such executable."""
    if path in (None, "none") or not os.access(path, os.X_OK):
        return None
    proc = subprocess.run([path, "--benchmark_filter=Million"], stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    rates = {}
    for line in proc.stdout.splitlines():
        m = re.match(r"(BM_\S+)\s.*frames/s=([0-9.]+)([kMG]?)/s", line)
        if m:
            rates[m.group(1)] = float(m.group(2)) * {"": 1, "k": 1e3, "M": 1e6, "G": 1e9}[m.group(3)]
    text = proc.stdout.rstrip() + ("\n(exit status %d)" % proc.returncode
                                   if proc.returncode else "")
    return {"text": text, "rates": rates}


def kernel_row(kernel):
    """Row (e) of the issue's table: the kernel on one core, 1 M frames in memory."""
    label = ("(e) kernel, 1 M frames in memory, one core (streamed lean; streamed with poses; "
             "resident)")
    if not kernel:
        return (label, "n/a: no kernel_benchmark (-DJOINTKIN_BUILD_BENCHMARKS=ON)", "", "",
                ">= 20 M frames/s")
    rates = kernel["rates"]
    names = ("BM_KneeKernelMillionFramesStreamed/threads:1/poses:0/real_time",
             "BM_KneeKernelMillionFramesStreamed/threads:1/poses:1/real_time",
             "BM_KneeKernelMillionFramesResident/real_time")
    cell = " ; ".join("%.1f M frames/s" % (rates[n] / 1e6) if rates.get(n) else "n/a"
                      for n in names)
    return (label, cell, "", "", ">= 20 M frames/s")


def exit_status(agree):
    """0 when jointkin's and numpy's outputs agree, else 1 with a note on stderr."""
    if agree:
        return 0
    print("the outputs of jointkin and numpy differ (see above)", file=sys.stderr)
    return 1


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=1000000)
    ap.add_argument("--cli", default=os.path.join(SOURCE, "build", "plugin", "jointkin"),
                    help="jointkin executable (default %(default)s)")
    ap.add_argument("--work", default=None, help="directory for the trial and results "
                                                 "(default: a new temporary directory)")
    ap.add_argument("--repeats", "--repeat", type=int, default=5, help="runs of each process; "
                    "the table shows medians (default %(default)s)")
    ap.add_argument("--model", default=os.path.join(SOURCE, "models", "knee_right.xml"),
                    help="model XML (default %(default)s)")
    ap.add_argument("--keep-outputs", action="store_true",
                    help="keep every result file (default: each is removed after its repeat)")
    ap.add_argument("--memory-repeats", type=int, default=2,
                    help="runs of each process under /usr/bin/time for its peak memory, "
                         "apart from the timed ones (default %(default)s)")
    ap.add_argument("--no-floor", action="store_true", help="skip the memory floor measurement")
    ap.add_argument("--kernel-bench", default=KERNEL_BENCH,
                    help="kernel benchmark executable for row (e), run with --benchmark_filter="
                         "Million (default %(default)s where it is built; 'none' to skip)")
    args = ap.parse_args(argv)
    if args.memory_repeats < 1:
        ap.error("--memory-repeats must be 1 or more")
    if not (os.path.isfile(args.cli) and os.access(args.cli, os.X_OK)):
        ap.error("--cli %s is not an executable" % args.cli)
    work = args.work or tempfile.mkdtemp(prefix="jointkin_bench_")
    os.makedirs(work, exist_ok=True)

    t0 = time.perf_counter()
    trial = make_trial(work, args.frames, "bench")
    static = os.path.join(work, "static_trial.mat")
    _, marker_bytes = count_mat_frames(trial)
    settle_page_cache([trial, static])
    print("trial: %d frames, %s (%.0f MB file, %.0f MB of markers), ready in %.1f s "
          "(dropped from the page cache and read once in order)"
          % (args.frames, trial, os.path.getsize(trial) / MB, marker_bytes / MB,
             time.perf_counter() - t0))

    options = read_run_options(args.cli)
    lean_flags, pose_flags, pose_note = choose_pose_flags(options)
    print("jointkin run: %s; %s" % (pose_note, "--threads listed" if "--threads" in options
                                    else "no --threads"))
    env, removed = numpy_environment()
    print("numpy environment: %s unset (%s)" % (" and ".join(BLAS_VARS), "were set: "
          + ", ".join(removed) if removed else "neither was set"))

    def jointkin(flags):
        return lambda out: [args.cli, "run", "--quiet", "--model", args.model, "--static", static,
                            "--trial", trial, "--subject", SUBJECT, "--out", out] + flags

    def numpy_peer(flag):
        return lambda out: [PYTHON, NUMPY_PEER, "--static", static, "--trial", trial,
                            "--subject", SUBJECT, "--model-file", args.model, "--out", out,
                            "--timing", flag]

    rows = {"a": (Series("jointkin lean", jointkin(lean_flags)),
                  Series("numpy lean", numpy_peer("--no-poses"), env)),
            "b": (Series("jointkin poses", jointkin(pose_flags)),
                  Series("numpy poses", numpy_peer("--poses"), env))}
    series = [s for pair in rows.values() for s in pair]
    threads = None
    if "--threads" in options:
        threads = (Series("jointkin 2 threads", jointkin(lean_flags + ["--threads", "2"])),
                   Series("jointkin 1 thread", jointkin(lean_flags + ["--threads", "1"])))
        series += threads

    def check(paths):
        print()
        pairs = [("(%s)" % key, c, n) for key, (c, n) in rows.items()]
        pairs += [("(d) %s" % s.label, s, rows["a"][1]) for s in threads or ()]
        return all([check_outputs(label, paths[c.label], paths[n.label])
                    for label, c, n in pairs])

    # A run right after the numpy peer took 1.5-3.6 ms longer, and what runs
    # before a run moves it: the peers run first, and each of the threads'
    # pair right after a lean run (twice a repeat then, both timed for (a)).
    (a_cli, a_np), (b_cli, b_np) = rows["a"], rows["b"]
    order = [a_np, b_np, b_cli, a_cli]
    if threads:
        order += [threads[0], a_cli, threads[1]]
    agree = run_repeats(series, args.repeats, work, args.keep_outputs, check, order,
                        args.memory_repeats)

    target = 1.2 * marker_bytes / MB + 64

    def memory_cell(s):
        mb = s.peak_mb()
        return "%.0f MB (%.2fx markers, %s)" % (mb, mb * MB / marker_bytes,
                                              "met" if mb <= target else "over")

    table = [
        ("(a) angles only, %s" % flags_cell(lean_flags),
         "%.3f s" % a_cli.median(), "%.3f s" % a_np.median(),
         "%.1f" % (a_np.median() / a_cli.median()), ">= 25"),
        ("(b) with poses, %s" % flags_cell(pose_flags),
         "%.3f s" % b_cli.median(), "%.3f s" % b_np.median(),
         "%.1f" % (b_np.median() / b_cli.median()), ">= 12"),
        ("(c) peak memory (a), marker bytes %.0f MB" % (marker_bytes / MB),
         memory_cell(a_cli), "%.0f MB" % a_np.peak_mb(), "", "<= %.0f MB" % target),
        ("(c) peak memory (b)", memory_cell(b_cli), "%.0f MB" % b_np.peak_mb(), "",
         "<= %.0f MB" % target)]
    if threads:
        two, one = threads
        table.append(("(d) 2 threads over 1 `--threads 2` / `--threads 1`",
                      "%.3f s / %.3f s" % (two.median(), one.median()), "", "%.2f (1 / 2)"
                      % (one.median() / two.median()), ">= 1.6"))
    else:
        table.append(("(d) 2 threads over 1", "n/a: CLI has no --threads", "", "", ">= 1.6"))
    kernel = run_kernel_bench(args.kernel_bench)
    table.append(kernel_row(kernel))
    print_table("whole run, %d frames, median of %d, each into a new file (x numpy = numpy "
                "seconds / jointkin seconds; memory: VmHWM, largest of %d runs of its own, "
                "1 MB = 10^6 bytes)" % (args.frames, args.repeats, args.memory_repeats), table)

    print()
    for s in series:
        print(s.describe())
    print("commands (first repeat):")
    for s in series:
        print("  " + " ".join(s.first_cmd))
    for s in (a_np, b_np):
        with open(os.path.join(work, "%s-%d.log" % (re.sub(r"\W+", "_", s.label),
                                                    args.repeats - 1))) as log:
            print("%s, last repeat: %s" % (s.label, log.read().strip().splitlines()[-1]))

    if not args.no_floor:
        read_s, fresh, reused = measure_memory_floor(trial, min(args.repeats, 3))
        print("memory floor: reading the %.0f MB trial into a fresh buffer takes %.3f s; fresh "
              "memory is first touched at %.2f GB/s, touched memory rewritten at %.1f GB/s"
              % (os.path.getsize(trial) / MB, read_s, fresh, reused))
    if kernel:
        print()
        print("kernel benchmark: %s --benchmark_filter=Million" % args.kernel_bench)
        print(kernel["text"])
    return exit_status(agree)


if __name__ == "__main__":
    sys.exit(main())
