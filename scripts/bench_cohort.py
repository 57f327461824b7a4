#!/usr/bin/python3
"""A generated cohort run in shards and merged, measured: the figures of docs/cluster.md.

    bench_cohort.py [--subjects 1000] [--shards 10] [--anatomies 8] [--trials 3]
                    [--frames 1500] [--cli build/plugin/jointkin] [--work DIR]

Generates --anatomies subjects' data (make_example_trial.py: a static trial and
--trials dynamic trials of --frames frames each, a different anatomy seed per
subject and motion seed per trial) and a setup of --subjects <Subject> entries
cycling over them (s0001, s0002, ...). Then, on one core (--threads 1):
  run      every shard `jointkin run SETUP --shard K/N --out ...` one after
           another: read + compute + write, per subject
  compute  the kernel_benchmark's CPU time per frame
           (BM_KneeKernelMillionFramesResident) times the frames of a subject,
           when build/tests/benchmarks has it; the run's CPU time less this is
           the reading, calibration and writing
  bytes    shard 1 run again with --poses (about 3 times the bytes): the
           extra seconds, to tell what the bytes written cost
  merge    `jointkin merge --setup SETUP` of the first shard, of about a third
           of them, of all of them; and a two-level tree (pairs of shards, then
           their merges) of all of them
  index    an HDF5 file of external links, one per subject, to the shard files
           (h5py), the alternative to a merge
with wall and CPU seconds (user + system), peak memory (VmHWM, /usr/bin/time) and file sizes, printed as
markdown tables. The machine's load (uptime) is printed before and after:
on a shared machine the seconds are noisy.
"""
import argparse
import csv
import os
import resource
import subprocess
import sys
import tempfile
import time

import bench_vs_numpy as bench

SOURCE = bench.SOURCE
MB = 1e6


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def make_data(data, anatomies, trials, frames):
    """Per anatomy a folder a01.. with static_trial.mat and t1_dynamic.mat..; returns
    the (static, [trials]) paths of each."""
    subjects = []
    for a in range(1, anatomies + 1):
        folder = os.path.join(data, "a%02d" % a)
        os.makedirs(folder, exist_ok=True)
        paths = [bench.make_trial(folder, frames, "t%d" % t,
                                  ["--anatomy-seed", str(a), "--seed", str(100 * a + t)])
                 for t in range(1, trials + 1)]
        subjects.append((os.path.join(folder, "static_trial.mat"), paths))
    return subjects


def write_setup(path, data, count, out):
    """A setup of `count` subjects cycling over the generated data."""
    with open(path, "w") as f:
        f.write('<JointkinSetup format_version="1">\n'
                '  <JointkinModel file="%s"/>\n'
                '  <Output path="%s" angle_units="deg"/>\n'
                % (os.path.join(SOURCE, "models", "knee_right.xml"), out))
        for i in range(count):
            static, trials = data[i % len(data)]
            f.write('  <Subject id="s%04d">\n    <Static path="%s"/>\n' % (i + 1, static))
            for t in trials:
                f.write('    <Trial path="%s"/>\n' % t)
            f.write('  </Subject>\n')
        f.write('</JointkinSetup>\n')


CPU = {}  # name -> CPU seconds (user + system) of its last measured run


def measured(cmd, work, name):
    """(wall seconds, peak bytes) of cmd; its CPU seconds in CPU[name]."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    seconds, peak = bench.run_measured(cmd, os.path.join(work, name + ".log"))
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    CPU[name] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return seconds, peak


def size(path):
    return os.path.getsize(path)


def make_index(index, shard_files):
    """An HDF5 file whose /subjects/<id> are external links into the shard files."""
    import h5py
    with h5py.File(index, "w") as out:
        group = out.create_group("subjects")
        for path in shard_files:
            with h5py.File(path, "r") as f:
                names = list(f["subjects"])
            rel = os.path.relpath(path, os.path.dirname(index))
            for name in names:
                group[name] = h5py.ExternalLink(rel, "/subjects/" + name)


def read_one_dataset_per_subject(index):
    import h5py
    with h5py.File(index, "r") as f:
        n = 0
        for name in f["subjects"]:
            trials = f["subjects"][name]["trials"]
            for t in trials:
                n += trials[t]["time"].shape[0]
                break
    return n


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--subjects", type=int, default=1000)
    ap.add_argument("--shards", type=int, default=10)
    ap.add_argument("--anatomies", type=int, default=8)
    ap.add_argument("--trials", type=int, default=3)
    ap.add_argument("--frames", type=int, default=1500)
    ap.add_argument("--cli", default=os.path.join(SOURCE, "build", "plugin", "jointkin"))
    ap.add_argument("--kernel-bench", default=os.path.join(SOURCE, "build", "tests", "benchmarks",
                                                           "kernel_benchmark"))
    ap.add_argument("--work", default=None, help="folder for data and results (default: a new "
                                                 "temporary folder)")
    args = ap.parse_args(argv)
    work = args.work or tempfile.mkdtemp(prefix="jointkin-cohort-")
    os.makedirs(work, exist_ok=True)
    cli = os.path.abspath(args.cli)
    print("bench_cohort: %d subjects (%d trials of %d frames each), %d shards, in %s"
          % (args.subjects, args.trials, args.frames, args.shards, work))
    print("load average before: %s (%d cores)" % (load(), os.cpu_count()))

    data = make_data(os.path.join(work, "data"), args.anatomies, args.trials, args.frames)
    setup = os.path.join(work, "cohort.xml")
    merged = os.path.join(work, "cohort.h5")
    write_setup(setup, data, args.subjects, merged)
    frames_per_subject = args.trials * args.frames
    input_bytes = size(data[0][0]) + sum(size(t) for t in data[0][1])

    # run: the shards one after another, one core
    shard_files, shard_seconds, run_peak = [], [], 0
    for k in range(1, args.shards + 1):
        out = os.path.join(work, "cohort.shard-%d-of-%d.h5" % (k, args.shards))
        for stale in (out, merged):
            if os.path.exists(stale):
                os.remove(stale)
        s, peak = measured([cli, "run", setup, "--shard", "%d/%d" % (k, args.shards), "--out",
                            out, "--threads", "1", "--quiet"], work, "shard-%d" % k)
        shard_seconds.append(s)
        run_peak = max(run_peak, peak)
        shard_files.append(out)
    shard_bytes = sum(size(p) for p in shard_files)
    run_s = sum(shard_seconds)

    # write: shard 1 again with the per-frame poses; the extra seconds per extra
    # byte price the writing (taken as linear in the bytes)
    poses = os.path.join(work, "cohort-poses.h5")
    poses_s, _ = measured([cli, "run", setup, "--shard", "1/%d" % args.shards, "--out", poses,
                           "--threads", "1", "--quiet", "--poses"], work, "poses")
    extra_bytes = size(poses) - size(shard_files[0])
    extra_s = poses_s - shard_seconds[0]

    compute_s = None
    if os.access(args.kernel_bench, os.X_OK):
        proc = subprocess.run([args.kernel_bench, "--benchmark_filter=MillionFramesResident",
                               "--benchmark_format=csv"], stdout=subprocess.PIPE,
                              stderr=subprocess.DEVNULL, text=True)
        rows = list(csv.reader(line for line in proc.stdout.splitlines() if line.strip()))
        header = next((row for row in rows if row and row[0] == "name"), [])
        scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
        for row in rows:
            if row[0].startswith("BM_KneeKernelMillionFramesResident") and "cpu_time" in header:
                # CPU time, not the real time behind its frames/s: on a shared
                # machine the real time counts the other processes' turns too.
                cpu = float(row[header.index("cpu_time")]) * scale[row[header.index("time_unit")]]
                compute_s = frames_per_subject * cpu / 1e6

    # merges: one level over 1, about a third, all shards; a two-level tree
    rows = []
    for count in sorted({1, max(1, args.shards // 3), args.shards}):
        out = os.path.join(work, "merge-%d.h5" % count)
        cmd = [cli, "merge", "-o", out] + shard_files[:count]
        if count == args.shards:
            cmd[2:2] = ["--setup", setup]
        s, peak = measured(cmd, work, "merge-%d" % count)
        subjects = args.subjects * count // args.shards
        rows.append(("one merge of %d shard files" % count, subjects, s, CPU["merge-%d" % count],
                     peak, size(out)))
    tree_s, tree_cpu, tree_peak, level = 0.0, 0.0, 0, []
    for i in range(0, args.shards, 2):
        out = os.path.join(work, "tree-%d.h5" % i)
        s, peak = measured([cli, "merge", "-o", out] + shard_files[i:i + 2], work, "tree-%d" % i)
        tree_s, tree_peak = tree_s + s, max(tree_peak, peak)
        tree_cpu += CPU["tree-%d" % i]
        level.append(out)
    out = os.path.join(work, "tree.h5")
    s, peak = measured([cli, "merge", "--setup", setup, "-o", out] + level, work, "tree")
    rows.append(("tree: %d pair merges, then one of %d" % (len(level), len(level)),
                 args.subjects, tree_s + s, tree_cpu + CPU["tree"], max(tree_peak, peak),
                 size(out)))
    rows.append(("  (its last level alone)", args.subjects, s, CPU["tree"], peak, size(out)))

    index = os.path.join(work, "cohort-index.h5")
    t0 = time.perf_counter()
    make_index(index, shard_files)
    index_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    read_one_dataset_per_subject(index)
    index_read_s = time.perf_counter() - t0
    print("load average after: %s" % load())

    print("\n| per subject (%d trials x %d frames, one core) | seconds | CPU seconds |"
          % (args.trials, args.frames))
    print("|---|---|---|")
    run_one = run_s / args.subjects
    run_cpu = sum(CPU["shard-%d" % k] for k in range(1, args.shards + 1)) / args.subjects
    merge_row = rows[-3]
    print("| run: read + compute + write (%d shards, %d subjects) | %.4f | %.4f |"
          % (args.shards, args.subjects, run_one, run_cpu))
    if compute_s is not None:
        print("| compute (kernel benchmark's CPU time x %d frames) | - | %.4f |"
              % (frames_per_subject, compute_s))
        print("| read, calibrate, write (%.2f MB of .mat in, %.3f MB out): run - compute | - | "
              "%.4f |" % (input_bytes / MB, shard_bytes / MB / args.subjects, run_cpu - compute_s))
    print("| merge (one merge of all shards) | %.4f | %.4f |"
          % (merge_row[2] / args.subjects, merge_row[3] / args.subjects))
    print("\nbytes written: shard 1 with --poses wrote %.1f MB more in %+.2f s (%.2f s without)"
          % (extra_bytes / MB, extra_s, shard_seconds[0]))
    print("\nshards: %.1f MB in all (%.3f MB per subject), peak memory of a shard run %.0f MB"
          % (shard_bytes / MB, shard_bytes / MB / args.subjects, run_peak / MB))
    print("\n| merge | subjects | seconds | CPU seconds | peak memory (MB) | merged file (MB) |")
    print("|---|---|---|---|---|---|")
    for name, subjects, s, cpu, peak, nbytes in rows:
        print("| %s | %d | %.2f | %.2f | %.0f | %.1f |"
              % (name, subjects, s, cpu, peak / MB, nbytes / MB))
    print("| index of %d external links (h5py) | %d | %.2f | - | - | %.2f |"
          % (args.subjects, args.subjects, index_s, size(index) / MB))
    print("\nreading one dataset of every subject through the index: %.2f s" % index_read_s)
    return 0


if __name__ == "__main__":
    sys.exit(main())
