#!/usr/bin/python3
"""Batch speed and peak memory: jointkin --jobs 1 and --jobs 2 against the numpy peer.

    bench_batch.py [--subjects 100] [--frames 10000] [--repeats 5] [--poses]
                   [--cli build/plugin/jointkin] [--work DIR] [--keep-outputs]

Generates --subjects subjects of one --frames-frame trial each (make_example_trial.py,
a different anatomy and motion seed per subject), then, --repeats times over, runs
  jointkin run SETUP --quiet --jobs 1      (SETUP: a SubjectPattern over the subjects)
  jointkin run SETUP --quiet --jobs 2
  numpy: one Python process computing the subjects one after another with
         scripts/reference/jointkin_numpy.py and writing them into one HDF5 file
each into a new output file (a rerun on an existing output resumes and computes
nothing), and prints a markdown table of medians with the peak memory (VmHWM,
from /usr/bin/time, the largest of --memory-repeats runs of its own: the timed runs
are started directly, see bench_vs_numpy.py) of each process. Each repeat runs
numpy first, then each jointkin variant twice: `--jobs 1`, `--jobs 2`, `--jobs 2`,
`--jobs 1` (a run right after a numpy process runs slower; here that falls on one
of the four). Both write the lean datasets (time, per
joint the angle sets, valid and flags, per segment flags; the setup says
<Output poses="false">); --poses makes both write the per-frame poses too. On the
first repeat it checks that each jointkin file holds the numpy file's datasets and
that the angles agree to 1e-9 deg; exit status 1 if not.
"""
import argparse
import os
import sys
import tempfile
import time

import bench_vs_numpy as bench

HERE = bench.HERE
SOURCE = bench.SOURCE
TRIAL = "jump"


def subject_names(count):
    return ["s%03d" % i for i in range(1, count + 1)]


def write_setup(path, model, data, out, poses):
    """A setup document computing every subject folder of `data` into `out`."""
    with open(path, "w") as f:
        f.write('<JointkinSetup>\n'
                '  <JointkinModel file="%s"/>\n'
                '  <Output path="%s" poses="%s"/>\n'
                '  <SubjectPattern static="%s/{subject}/static_trial.mat"'
                ' trials="%s/{subject}/{trial}_dynamic.mat"/>\n'
                '</JointkinSetup>\n' % (model, out, "true" if poses else "false", data, data))
    return path


def run_numpy_batch(data, out, subjects, model_file, poses):
    """The numpy peer of a batch: every subject of `data`, one after another, into one
    results file `out` (written to a temporary sibling, renamed at the end)."""
    sys.path.insert(0, os.path.join(HERE, "reference"))
    import jointkin_numpy
    tmp = out + ".tmp-numpy"
    with jointkin_numpy.open_results(tmp, model_file, " ".join(sys.argv)) as f:
        for subject in subjects:
            folder = os.path.join(data, subject)
            (static_trial, calib, trial, kin), _ = jointkin_numpy.calc_subject(
                os.path.join(folder, "static_trial.mat"),
                os.path.join(folder, "%s_dynamic.mat" % TRIAL))
            jointkin_numpy.write_subject(f, jointkin_numpy.KNEE_RIGHT, subject, static_trial,
                                         calib, trial, kin, poses, trial_name=TRIAL)
    os.replace(tmp, out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subjects", type=int, default=100)
    ap.add_argument("--frames", type=int, default=10000)
    ap.add_argument("--repeats", "--repeat", type=int, default=5, help="runs of each process; "
                    "the table shows medians (default %(default)s)")
    ap.add_argument("--memory-repeats", type=int, default=2,
                    help="runs of each process under /usr/bin/time for its peak memory, apart "
                         "from the timed ones (default %(default)s)")
    ap.add_argument("--poses", action="store_true", help="both write the per-frame poses too")
    ap.add_argument("--cli", default=os.path.join(SOURCE, "build", "plugin", "jointkin"),
                    help="jointkin executable (default %(default)s)")
    ap.add_argument("--model", default=os.path.join(SOURCE, "models", "knee_right.xml"))
    ap.add_argument("--work", default=None, help="directory for the subjects and results "
                                                 "(default: a new temporary directory)")
    ap.add_argument("--keep-outputs", action="store_true",
                    help="keep every result file (default: each is removed after its repeat)")
    ap.add_argument("--numpy-batch", nargs=2, metavar=("DATA", "OUT"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.memory_repeats < 1:
        ap.error("--memory-repeats must be 1 or more")
    subjects = subject_names(args.subjects)
    if args.numpy_batch:  # the timed numpy process, started by the benchmark below
        run_numpy_batch(*args.numpy_batch, subjects, args.model, args.poses)
        return 0
    if not (os.path.isfile(args.cli) and os.access(args.cli, os.X_OK)):
        ap.error("--cli %s is not an executable" % args.cli)
    work = args.work or tempfile.mkdtemp(prefix="jointkin_bench_batch_")
    # One folder per shape: the SubjectPattern takes every subject folder it finds.
    data = os.path.join(work, "data-%dx%d" % (args.subjects, args.frames))
    t0 = time.perf_counter()
    for i, subject in enumerate(subjects, start=1):
        bench.make_trial(os.path.join(data, subject), args.frames, TRIAL,
                         ["--anatomy-seed", str(i), "--seed", str(i)])
    bench.settle_page_cache([os.path.join(data, subject, name) for subject in subjects
                             for name in ("static_trial.mat", "%s_dynamic.mat" % TRIAL)])
    print("subjects: %d x %d frames in %s, ready in %.1f s (dropped from the page cache "
          "and read once in order)" % (args.subjects, args.frames, data, time.perf_counter() - t0))
    env, removed = bench.numpy_environment()
    print("numpy environment: %s unset (%s)" % (" and ".join(bench.BLAS_VARS), "were set: "
          + ", ".join(removed) if removed else "neither was set"))

    def jointkin(jobs):
        return lambda out: [args.cli, "run", write_setup(out[:-3] + ".xml", args.model, data, out,
                                                         args.poses),
                            "--quiet", "--jobs", str(jobs)]

    numpy_cmd = [bench.PYTHON, os.path.abspath(__file__), "--subjects", str(args.subjects),
                 "--model", args.model] + (["--poses"] if args.poses else [])
    one = bench.Series("jointkin --jobs 1", jointkin(1))
    two = bench.Series("jointkin --jobs 2", jointkin(2))
    numpy = bench.Series("numpy", lambda out: numpy_cmd + ["--numpy-batch", data, out], env)

    def check(paths):
        print()
        return all([bench.check_outputs(s.label, paths[s.label], paths[numpy.label])
                    for s in (one, two)])

    agree = bench.run_repeats([one, two, numpy], args.repeats, work, args.keep_outputs, check,
                              [numpy, one, two, two, one], args.memory_repeats)

    rows = [("`--jobs %d`, %s" % (jobs, "poses" if args.poses else "lean"),
             "%.3f s, %.0f MB" % (s.median(), s.peak_mb()),
             "%.3f s, %.0f MB" % (numpy.median(), numpy.peak_mb()),
             "%.1f" % (numpy.median() / s.median()), goal)
            for jobs, s, goal in ((1, one, ">= 7"), (2, two, ">= 11"))]
    bench.print_table("batch, %d subjects x %d frames, median of %d, each into a new file "
                      "(x numpy = numpy seconds / jointkin seconds; memory: VmHWM, largest of "
                      "%d runs of its own, 1 MB = 10^6 bytes)"
                      % (args.subjects, args.frames, args.repeats, args.memory_repeats), rows)
    print()
    print("second job: %.2fx (--jobs 1 seconds / --jobs 2 seconds)"
          % (one.median() / two.median()))
    for s in (one, two, numpy):
        print(s.describe())
    print("commands (first repeat):")
    for s in (one, two, numpy):
        print("  " + " ".join(s.first_cmd))
    return bench.exit_status(agree)


if __name__ == "__main__":
    sys.exit(main())
