#!/usr/bin/python3
"""Speed of the Python package against the command line on one big trial.

    bench_python.py [--frames 1000000] [--repeats 5] [--build build] [--work DIR]

Generates the trial of bench_vs_numpy.py (the 247-frame jump repeated to
--frames frames, with its static trial), then, --repeats times and
alternating, runs two whole processes on it and reports their medians:
  cli     jointkin run --model --static --trial --out (read .mat, calibrate,
          every frame, write the HDF5 file; no poses);
  python  /usr/bin/python3 with the build's package: import jointkin,
          read_trial, Model, calibrate, angles (every frame into numpy).
The Python process also reports its own time from read_trial to the end of
angles (without the interpreter's start and imports). Both use every core.
Prints the load average before and after: the machine may be shared, and
both series are measured in the same minutes so a load affects both.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(HERE)
sys.path.insert(0, HERE)
from bench_vs_numpy import make_trial  # noqa: E402  (the shared generator)

PYTHON_JOB = r"""
import sys, time
import jointkin
t0 = time.perf_counter()
trial = jointkin.read_trial(sys.argv[1])
cal = jointkin.Model(sys.argv[3]).calibrate(sys.argv[2])
angles = cal.angles(trial)
t1 = time.perf_counter()
print(f"{t1 - t0:.4f} {len(trial)} {int(angles['knee'].valid.sum())}")
"""


def load():
    return "%.2f %.2f %.2f" % os.getloadavg()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=1000000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--build", default=os.path.join(SOURCE, "build"))
    ap.add_argument("--work", default=None)
    args = ap.parse_args()
    cli = os.path.join(args.build, "plugin", "jointkin")
    model = os.path.join(SOURCE, "models", "knee_right.xml")
    work = args.work or tempfile.mkdtemp(prefix="jointkin_bench_python_")
    os.makedirs(work, exist_ok=True)
    trial = make_trial(work, args.frames, "bench")
    static = os.path.join(work, "static_trial.mat")
    env = dict(os.environ, PYTHONPATH=os.path.join(args.build, "python"))
    print(f"trial: {args.frames} frames ({os.path.getsize(trial) / 1e6:.0f} MB), "
          f"load average before: {load()}")
    times = {"cli": [], "python": [], "python compute": []}
    for k in range(args.repeats):
        out = os.path.join(work, f"cli_{k}.h5")
        t0 = time.perf_counter()
        subprocess.run([cli, "run", "--quiet", "--model", model, "--static", static, "--trial",
                        trial, "--subject", "s07", "--out", out], check=True)
        times["cli"].append(time.perf_counter() - t0)
        os.remove(out)
        t0 = time.perf_counter()
        p = subprocess.run(["/usr/bin/python3", "-c", PYTHON_JOB, trial, static, model],
                           check=True, env=env, capture_output=True, text=True)
        times["python"].append(time.perf_counter() - t0)
        compute, frames, valid = p.stdout.split()
        assert int(frames) == args.frames, p.stdout
        times["python compute"].append(float(compute))
    print(f"load average after: {load()}")
    cli_median = statistics.median(times["cli"])
    for name, values in times.items():
        m = statistics.median(values)
        print(f"  {name:15s} median {m:7.3f} s  ({', '.join(f'{v:.3f}' for v in values)})  "
              f"{m / cli_median:.2f} x cli")
    ratio = statistics.median(times["python"]) / cli_median
    print(f"python process / cli process: {ratio:.2f} (target <= 1.3)")
    return 0 if ratio <= 1.3 else 1


if __name__ == "__main__":
    sys.exit(main())
