#!/usr/bin/python3
"""Batch benchmark: S subjects x F frames end to end with jointkin --jobs 1 and
--jobs 2, beside the same batch done by the numpy implementation
(scripts/reference/jointkin_numpy.py) in one Python process, one subject after another,
each to its own HDF5 file (numpy is single-threaded here and does no merge, so
this favours it slightly). Prints frames/s for each and the speed-up of the
second core.

    /usr/bin/python3 scripts/bench_batch.py [--subjects 100] [--frames 10000]
        [--cli build/plugin/jointkin] [--work DIR]
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--subjects", type=int, default=100)
    parser.add_argument("--frames", type=int, default=10000)
    parser.add_argument("--cli", default=os.path.join(ROOT, "build", "plugin", "jointkin"))
    parser.add_argument("--work", default=None)
    args = parser.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="jointkin_bench_batch_")
    data = os.path.join(work, "data")
    t = time.perf_counter()
    for i in range(1, args.subjects + 1):
        folder = os.path.join(data, "s%03d" % i)
        if not os.path.exists(os.path.join(folder, "jump_dynamic.mat")):
            subprocess.run([sys.executable, os.path.join(HERE, "reference", "make_example_trial.py"), "--out", folder,
                            "--anatomy-seed", str(i), "--seed", str(i), "--frames", str(args.frames),
                            "--cycle-frames", "247", "--no-truth"], check=True, stdout=subprocess.DEVNULL)
    print("generated %d subjects x %d frames in %.1f s (%s)" % (args.subjects, args.frames,
                                                              time.perf_counter() - t, data))
    total = args.subjects * args.frames
    results = []
    for jobs in (1, 2):
        setup = os.path.join(work, "batch%d.xml" % jobs)
        out = os.path.join(work, "batch%d.h5" % jobs)
        with open(setup, "w") as f:
            f.write('<JointkinSetup>\n  <JointkinModel file="%s/models/knee_right.xml"/>\n'
                    '  <Output path="%s"/>\n  <SubjectPattern static="%s/{subject}/static_trial.mat" '
                    'trials="%s/{subject}/{trial}_dynamic.mat"/>\n</JointkinSetup>\n' % (ROOT, out, data, data))
        if os.path.exists(out):
            os.remove(out)
        t = time.perf_counter()
        subprocess.run([args.cli, "run", setup, "--quiet", "--jobs", str(jobs), "--redo"], check=True)
        results.append(("jointkin --jobs %d" % jobs, time.perf_counter() - t))

    sys.path.insert(0, os.path.join(HERE, "reference"))
    import jointkin_numpy
    env_note = ""
    for k in ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"):
        if os.environ.pop(k, None) is not None:
            env_note = " (OPENBLAS_CORETYPE/L2_SIZE unset for numpy)"
    out_dir = os.path.join(work, "numpy")
    os.makedirs(out_dir, exist_ok=True)
    model = os.path.join(ROOT, "models", "knee_right.xml")
    t = time.perf_counter()
    for i in range(1, args.subjects + 1):
        folder = os.path.join(data, "s%03d" % i)
        jointkin_numpy.run(os.path.join(folder, "static_trial.mat"), os.path.join(folder, "jump_dynamic.mat"),
                           os.path.join(out_dir, "s%03d.h5" % i), subject="s%03d" % i, model_file=model)
    results.append(("numpy, one process" + env_note, time.perf_counter() - t))

    print("\n%d subjects x %d frames = %d frames, end to end (read .mat, compute, write HDF5)"
          % (args.subjects, args.frames, total))
    print("%-44s %9s %12s %10s" % ("run", "seconds", "frames/s", "vs numpy"))
    numpy_seconds = results[-1][1]
    for name, seconds in results:
        print("%-44s %9.2f %12.0f %9.1fx" % (name, seconds, total / seconds, numpy_seconds / seconds))
    print("speed-up of the second core: %.2fx" % (results[0][1] / results[1][1]))


if __name__ == "__main__":
    main()
