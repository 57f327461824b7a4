#!/usr/bin/python3
"""jointkin's Conventional Gait Model against the Plug-in Gait outputs a C3D holds.

    compare_plugin_gait.py TRIAL.c3d [--static STATIC.c3d] [--model MODEL.xml]
                           [--foot static|static_full|heel] [--cli JOINTKIN] [--work DIR]

Runs `jointkin run` with the model (default models/cgm1_lower_body.xml) on
the trial (calibrated on --static, default the trial itself), reads the
Plug-in Gait angles and points Vicon stored in the trial (through `jointkin
inspect --csv`, so no C3D reader of its own), and prints per joint and angle
the RMS and max difference (deg) over the frames both have, then per joint
centre the RMS and max distance (mm).

--foot sets the feet's offsets= (docs/cgm.md): static (the model's, Plug-in
Gait's dynamic foot), static_full (the whole static offset rotation) or heel
(the foot from the heel marker in every frame, as Plug-in Gait's static
processing builds it). Joints and points are paired by name: hip_r/RHipAngles ...,
RHJC/RFEP, RKJC/RFEO, RAJC/RTIO, PELO/PELO (docs/cgm.md). Exit status 0 when
the comparison ran, 1 on a missing output or failed run.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
ANGLES = [("hip_r", "RHipAngles"), ("hip_l", "LHipAngles"),
          ("knee_r", "RKneeAngles"), ("knee_l", "LKneeAngles"),
          ("ankle_r", "RAnkleAngles"), ("ankle_l", "LAnkleAngles")]
POINTS = [("PELO", "PELO"), ("RHJC", "RFEP"), ("LHJC", "LFEP"), ("RKJC", "RFEO"),
          ("LKJC", "LFEO"), ("RAJC", "RTIO"), ("LAJC", "LTIO")]


def read_stored(cli, trial, work):
    """Vicon's points of the trial: {label: N x 3}, file units (deg for angles, mm)."""
    csv = os.path.join(work, "stored.csv")
    subprocess.run([cli, "inspect", trial, "--csv", csv], check=True, stdout=subprocess.DEVNULL)
    with open(csv) as f:
        header = f.readline().rstrip("\n").split(",")
    data = np.genfromtxt(csv, delimiter=",", skip_header=1)
    stored = {}
    for k, name in enumerate(header):
        if name.endswith("_X"):
            stored[name[:-2]] = data[:, k:k + 3]
    return stored


def run_model(cli, model, static, trial, work):
    out = os.path.join(work, "cgm.h5")
    subprocess.run([cli, "run", "--model", model, "--static", static, "--trial", trial,
                    "--out", out, "--quiet"], check=True)
    return out


def find_trial_group(f):
    subject = next(iter(f["subjects"].values()))
    return next(iter(subject["trials"].values()))


def report(rows, unit):
    width = max(len(r[0]) for r in rows) + 2
    print(f"{'item':<{width}}{'column':<20}{'rms_' + unit:>12}{'max_' + unit:>12}{'frames':>8}")
    for name, column, rms, worst, frames in rows:
        print(f"{name:<{width}}{column:<20}{rms:12.6f}{worst:12.6f}{frames:8d}")


def compare(h5, stored):
    angle_rows, point_rows = [], []
    with h5py.File(h5, "r") as f:
        unit = f.attrs["angle_unit"]
        unit = unit.decode() if isinstance(unit, bytes) else str(unit)
        if unit != "deg":
            sys.exit(f"angles in {unit}: run with degrees (the default)")
        trial = find_trial_group(f)
        for joint, label in ANGLES:
            if joint not in trial["joints"] or label not in stored:
                continue
            group = trial["joints"][joint]
            dataset = group["plugin_gait"]
            columns = [c.decode() if isinstance(c, bytes) else str(c)
                       for c in dataset.attrs["columns"]]
            ours = dataset[()]
            theirs = stored[label]
            both = np.isfinite(ours).all(axis=1) & np.isfinite(theirs).all(axis=1)
            for c, column in enumerate(columns):
                d = ours[both, c] - theirs[both, c]
                angle_rows.append((f"{joint} ({label})", column, float(np.sqrt(np.mean(d * d))),
                                   float(np.max(np.abs(d))), int(both.sum())))
        for landmark, label in POINTS:
            if landmark not in trial.get("landmarks", {}) or label not in stored:
                continue
            ours = trial["landmarks"][landmark][()] * 1000
            theirs = stored[label]
            both = np.isfinite(ours).all(axis=1) & np.isfinite(theirs).all(axis=1)
            d = np.linalg.norm(ours[both] - theirs[both], axis=1)
            point_rows.append((f"{landmark} ({label})", "distance",
                               float(np.sqrt(np.mean(d * d))), float(np.max(d)),
                               int(both.sum())))
    return angle_rows, point_rows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("trial", help="a C3D with Plug-in Gait outputs")
    parser.add_argument("--static", help="the static trial (default: the trial itself)")
    parser.add_argument("--model", default=os.path.join(ROOT, "models", "cgm1_lower_body.xml"))
    parser.add_argument("--foot", choices=["static", "static_full", "heel"], default="static",
                        help="the feet's offsets= in the model")
    parser.add_argument("--cli", default=os.path.join(ROOT, "build", "plugin", "jointkin"),
                        help="the jointkin executable")
    parser.add_argument("--work", help="folder for the intermediate files (default: a temporary one)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as scratch:
        work = args.work or scratch
        os.makedirs(work, exist_ok=True)
        model = args.model
        if args.foot != "static":
            with open(model) as f:
                text = re.sub(r'(<CgmFootFrame[^>]*offsets=")static(")', rf"\g<1>{args.foot}\2",
                              f.read())
            model = os.path.join(work, f"cgm_{args.foot}_foot.xml")
            with open(model, "w") as f:
                f.write(text)
        try:
            stored = read_stored(args.cli, args.trial, work)
            h5 = run_model(args.cli, model, args.static or args.trial, args.trial, work)
        except (subprocess.CalledProcessError, OSError) as e:
            print(f"compare_plugin_gait: {e}", file=sys.stderr)
            return 1
        angle_rows, point_rows = compare(h5, stored)
    if not angle_rows:
        print("compare_plugin_gait: no joint of the model has Plug-in Gait angles in the trial",
              file=sys.stderr)
        return 1
    report(angle_rows, "deg")
    print()
    if point_rows:
        report(point_rows, "mm")
    return 0


if __name__ == "__main__":
    sys.exit(main())
