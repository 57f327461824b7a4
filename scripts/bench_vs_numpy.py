#!/usr/bin/python3
"""Whole-run speed: the C++ CLI against the numpy reference on one big trial.

    bench_vs_numpy.py [--frames 1000000] [--cli PATH] [--work DIR] [--repeat 3]
                      [--kernel-bench PATH]

Generates a trial of --frames frames with make_example_trial.py (the 247-frame
jump repeated), then times, best of --repeat, with time.perf_counter around
subprocess.run:
  C++    PATH run --model models/knee_right.xml --static ... --trial ... --subject s07 --out cli.h5
  numpy  /usr/bin/python3 scripts/reference/jointkin_numpy.py ... --out numpy.h5
Both are whole runs (read .mat, calibrate, every frame, write HDF5), so process
start-up and file I/O are in both numbers. It also reports the memory floor:
the time to read the trial file into a fresh buffer, and the speed of touching
fresh memory against rewriting touched memory; no implementation that copies
the trial into its own memory can beat numpy by more than numpy's time over
that read. The numpy subprocess runs with
OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE removed from its environment (numpy
does not call BLAS for these element-wise and einsum operations; the variables
are removed so that nothing set for the C++ side can touch the reference).
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(HERE)
PYTHON = "/usr/bin/python3"
BLAS_VARS = ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")
SUBJECT = "s07"


def time_runs(cmd, repeat, env=None):
    """Best wall time over `repeat` runs and the last run's output; raises on failure."""
    best, out = float("inf"), ""
    for _ in range(repeat):
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              env=env)
        dt = time.perf_counter() - t0
        if proc.returncode != 0:
            raise RuntimeError("exit status %d: %s\n%s" % (proc.returncode, " ".join(cmd),
                                                            proc.stdout[-2000:]))
        best, out = min(best, dt), proc.stdout
    return best, out


def measure_memory_floor(trial, repeat):
    """What any implementation that copies the trial into its memory pays.

    Returns (seconds to read the trial file into a fresh buffer, first-touch
    GB/s of fresh anonymous memory, GB/s of writing memory already touched),
    best of `repeat`. On a VM whose host backs guest memory lazily, touching
    fresh memory can be far slower than writing memory already touched; the
    read of the input then bounds the whole run from below.
    """
    read_s, fresh, reused = float("inf"), 0.0, 0.0
    size = os.path.getsize(trial)
    for _ in range(repeat):
        buf = bytearray(size)  # calloc: pages are touched by the read below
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


def compare_outputs(cli_h5, numpy_h5, trial):
    """Max |cli - numpy| of both angle sets (a sanity check of the timed runs)."""
    import h5py
    errs = []
    with h5py.File(cli_h5, "r") as c, h5py.File(numpy_h5, "r") as n:
        base = "subjects/%s/trials/%s/joints/knee/" % (SUBJECT, trial)
        for name in ("grood_suntay", "cardan_zyx"):
            a, b = c[base + name][()], n[base + name][()]
            ok = np.isfinite(a) & np.isfinite(b)
            errs.append("%s %.3g deg" % (name, float(np.max(np.abs(a[ok] - b[ok])))))
    return ", ".join(errs)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=1000000)
    default_cli = os.path.join(SOURCE, "build", "plugin", "jointkin")
    ap.add_argument("--cli", default=default_cli, help="jointkin executable (default %(default)s)")
    ap.add_argument("--work", default=None, help="directory for the trial and results "
                                                 "(default: a new temporary directory)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per implementation (best of)")
    ap.add_argument("--cycle-frames", type=int, default=247, help="frames per repeated jump")
    ap.add_argument("--model", default=os.path.join(SOURCE, "models", "knee_right.xml"),
                    help="model XML for the CLI (default %(default)s)")
    ap.add_argument("--kernel-bench", default=None, help="kernel benchmark executable to run too")
    args = ap.parse_args(argv)
    work = args.work or tempfile.mkdtemp(prefix="jointkin_bench_")
    os.makedirs(work, exist_ok=True)
    model = args.model
    static = os.path.join(work, "static_trial.mat")
    trial = os.path.join(work, "bench_dynamic.mat")

    t0 = time.perf_counter()
    subprocess.run([PYTHON, os.path.join(HERE, "reference", "make_example_trial.py"), "--out", work,
                    "--frames", str(args.frames), "--cycle-frames", str(args.cycle_frames),
                    "--name", "bench", "--no-truth", "--format", "mat"], check=True)
    print("generated %d frames in %.2f s (%s, %.0f MB)"
          % (args.frames, time.perf_counter() - t0, trial, os.path.getsize(trial) / 1e6))

    rows = []
    cli_time = None
    cli_out = os.path.join(work, "cli.h5")
    if not (os.path.isfile(args.cli) and os.access(args.cli, os.X_OK)):
        print("C++ CLI: %s is not an executable; skipped" % args.cli)
    elif not os.path.isfile(model):
        print("C++ CLI: model %s not found; skipped" % model)
    else:
        cmd = [args.cli, "run", "--redo", "--model", model, "--static", static, "--trial", trial,
               "--subject", SUBJECT, "--out", cli_out]
        try:
            cli_time, _ = time_runs(cmd, args.repeat)
            if not os.path.isfile(cli_out):
                raise RuntimeError("exited 0 but wrote no %s" % cli_out)
            rows.append(("C++ jointkin run", cli_time))
        except RuntimeError as exc:
            print("C++ CLI failed: %s" % exc)
            cli_time = None

    env = {k: v for k, v in os.environ.items() if k not in BLAS_VARS}
    removed = [k for k in BLAS_VARS if k in os.environ]
    numpy_out = os.path.join(work, "numpy.h5")
    cmd = [PYTHON, os.path.join(HERE, "reference", "jointkin_numpy.py"), "--static", static, "--trial", trial,
           "--subject", SUBJECT, "--out", numpy_out, "--timing"]
    numpy_time, numpy_log = time_runs(cmd, args.repeat, env=env)
    rows.append(("numpy jointkin_numpy.py", numpy_time))

    print()
    print("whole run, %d frames, best of %d (wall clock around subprocess.run):"
          % (args.frames, args.repeat))
    print("%-26s %10s %14s %18s" % ("implementation", "seconds", "frames/s", "ratio numpy/C++"))
    for name, sec in rows:
        ratio = ("%.2f" % (numpy_time / cli_time)) if cli_time else "-"
        if name.startswith("C++"):
            ratio = "1.00"
        print("%-26s %10.3f %14.0f %18s" % (name, sec, args.frames / sec, ratio))
    print("numpy breakdown (last run): " + numpy_log.strip().splitlines()[-1])
    read_s, fresh, reused = measure_memory_floor(trial, args.repeat)
    print("memory floor: reading the %.0f MB trial into a fresh buffer takes %.3f s; fresh "
          "memory is first touched at %.2f GB/s, touched memory rewritten at %.1f GB/s"
          % (os.path.getsize(trial) / 1e6, read_s, fresh, reused))
    print("  so a whole run that copies the trial into memory takes at least %.3f s here: "
          "at most %.1fx numpy's time" % (read_s, numpy_time / read_s))
    print("numpy subprocess environment: %s unset (%s)"
          % (" and ".join(BLAS_VARS), "were set: " + ", ".join(removed) if removed
             else "neither was set"))
    if cli_time:
        try:
            print("agreement of the timed outputs: " +
                  compare_outputs(cli_out, numpy_out, "bench_dynamic"))
        except Exception as exc:  # noqa: BLE001 - a report line, not the benchmark
            print("could not compare the outputs: %s" % exc)

    if args.kernel_bench:
        print()
        print("kernel benchmark: %s" % args.kernel_bench)
        proc = subprocess.run([args.kernel_bench], stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True)
        print(proc.stdout.rstrip())
        if proc.returncode != 0:
            print("(exit status %d)" % proc.returncode)
    return 0


if __name__ == "__main__":
    sys.exit(main())
