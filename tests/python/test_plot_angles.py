#!/usr/bin/python3
"""scripts/analysis/plot_angles.py draws left and right as gait labs do, and a
batch names each trial once.

    test_plot_angles.py --cli PATH_TO_jointkin --source REPO --work WORKDIR

1. Figures of tidy tables made here, whose angles are straight lines in time
   (so their time-normalised curves are known exactly on 0..100 %):
   - a subject with left_knee and right_knee: one left/right figure, the left
     lines red and the right ones green (or the colours asked for), each equal
     to its constructed curve; the normative band only when a band file is
     given, and only for the angles it has rows for, at mean +- sd;
   - three right and one left subject of one joint: a mean per side, each the
     mean of its subjects' constructed curves, in its side's colour.
2. The normative band file: a missing column or a non-number is an error
   naming the file (and the line).
3. config/example_batch.xml run by the CLI: s06, listed in a <Subject> and
   found by the <SubjectPattern>, has its trial named "jump" like s01..s05, so
   plot_angles draws one mean_knee_grood_suntay_jump.png with all six subjects
   (five right in green, s06 left in red) and no file for "jump_dynamic".
Exit 0 on success, 1 with the list of failures.
"""
import argparse
import os
import subprocess
import sys

import h5py
import matplotlib.colors
import numpy as np
import pandas as pd

COLUMNS = ["flexion", "adduction", "internal_rotation"]
META = {"columns": COLUMNS, "positive": ["knee flexed", "varus", "internally rotated"],
        "sequence": "XYZ", "rotation_type": "body-fixed", "units": "deg"}


class Checks:
    def __init__(self):
        self.failures = []

    def check(self, ok, what):
        if not ok:
            self.failures.append(what)


def make_rows(subject, trial, joint, side, frames, slopes, offsets):
    """A trial whose angle k is offsets[k] + slopes[k] * t on t = 0..1 s."""
    t = np.linspace(0.0, 1.0, frames)
    table = {"subject": subject, "trial": trial, "joint": joint, "side": side,
             "angle_set": "grood_suntay", "frame": np.arange(frames), "time": t,
             "valid": np.ones(frames, bool), "flags": np.zeros(frames, np.uint8)}
    for k, c in enumerate(COLUMNS):
        table[c] = offsets[k] + slopes[k] * t
    return pd.DataFrame(table)


def expected_curve(slope, offset, plot_angles):
    return offset + slope * plot_angles.PERCENT / 100.0


def lines_labelled(ax, label):
    return [line for line in ax.get_lines() if line.get_label() == label]


def same_colour(a, b):
    return matplotlib.colors.to_rgba(a) == matplotlib.colors.to_rgba(b)


def check_left_right(c, plot_angles, work):
    df = pd.concat([make_rows("s01", "walk", "left_knee", "left", 51, [30, 4, 2], [5, 1, 0]),
                    make_rows("s01", "walk", "right_knee", "right", 77, [40, -3, 1], [2, 0, 1])],
                   ignore_index=True)
    pairs = plot_angles.find_side_pairs(df)
    c.check(pairs == {"knee": ("left_knee", "right_knee")}, f"find_side_pairs: {pairs}")
    c.check(plot_angles.joint_base("Knee_Left") == "Knee" and
            plot_angles.joint_base("knee") == "knee", "joint_base")

    fig = plot_angles.make_left_right_figure(df, "s01", "knee", pairs["knee"], "grood_suntay",
                                             META, "deg", plot_angles.DEFAULT_COLOURS, None)
    axes = fig.get_axes()
    for j, ax in enumerate(axes):
        for side, colour, slope, offset in (("left", "red", [30, 4, 2], [5, 1, 0]),
                                            ("right", "green", [40, -3, 1], [2, 0, 1])):
            lines = lines_labelled(ax, f"{side} walk")
            c.check(len(lines) == 1, f"left/right panel {j}: one {side} line, got {len(lines)}")
            if lines:
                c.check(same_colour(lines[0].get_color(), colour),
                        f"panel {j}: {side} is {lines[0].get_color()}, expected {colour}")
                c.check(np.allclose(lines[0].get_ydata(),
                                    expected_curve(slope[j], offset[j], plot_angles),
                                    atol=1e-9, rtol=0), f"panel {j}: the {side} curve")
        c.check(not any(coll.get_label().startswith("normative") for coll in ax.collections),
                f"panel {j}: a normative band without --normative")

    band_path = os.path.join(work, "band.csv")
    with open(band_path, "w") as fh:  # flexion only: 10 +- 2 at 0 %, 50 +- 6 at 100 %
        fh.write("joint,angle,percent,mean,sd\nknee,flexion,100,50,6\nknee,flexion,0,10,2\n")
    band = plot_angles.read_normative(band_path)
    fig = plot_angles.make_left_right_figure(df, "s01", "knee", pairs["knee"], "grood_suntay",
                                             META, "deg", {"left": "purple", "right": "orange"},
                                             band)
    axes = fig.get_axes()
    left = lines_labelled(axes[0], "left walk")
    c.check(left and same_colour(left[0].get_color(), "purple"), "--left-colour is used")
    bands = [coll for coll in axes[0].collections if coll.get_label().startswith("normative")]
    c.check(len(bands) == 1, f"flexion panel: one normative band, got {len(bands)}")
    if bands:
        y = bands[0].get_paths()[0].vertices[:, 1]
        # mean +- sd on 0..100 %: lowest 10 - 2 at 0 %, highest 50 + 6 at 100 %
        c.check(np.isclose(y.min(), 8.0) and np.isclose(y.max(), 56.0),
                f"normative band spans {y.min()}..{y.max()}, expected 8..56")
    c.check(not any(coll.get_label().startswith("normative") for coll in axes[1].collections),
            "adduction panel: no band (the file has no rows for it)")


def check_side_means(c, plot_angles):
    parts = [make_rows(f"s0{k}", "jump", "knee", "right", 40 + 7 * k, [10 * k, 1, 1], [k, 0, 0])
             for k in (1, 2, 3)]
    parts.append(make_rows("s06", "jump", "knee", "left", 33, [-20, 1, 1], [4, 0, 0]))
    df = pd.concat(parts, ignore_index=True)
    fig = plot_angles.make_side_means_figure(df, "knee", "grood_suntay", "jump", META, "deg",
                                             plot_angles.DEFAULT_COLOURS, None)
    ax = fig.get_axes()[0]
    right = lines_labelled(ax, "right mean")
    left = lines_labelled(ax, "left mean")
    c.check(len(right) == 1 and len(left) == 1, "a mean line per side")
    if right and left:
        c.check(same_colour(right[0].get_color(), "green"), "right mean is green")
        c.check(same_colour(left[0].get_color(), "red"), "left mean is red")
        want = expected_curve(20, 2, plot_angles)  # mean of slopes 10, 20, 30 and offsets 1, 2, 3
        c.check(np.allclose(right[0].get_ydata(), want, atol=1e-9, rtol=0),
                "right mean = mean of the three right subjects")
        c.check(np.allclose(left[0].get_ydata(), expected_curve(-20, 4, plot_angles),
                            atol=1e-9, rtol=0), "left mean = the one left subject")


def check_band_errors(c, plot_angles, work):
    for name, text, expected in (
            ("no_sd.csv", "joint,angle,percent,mean\nknee,flexion,0,1\n", "lacks the column(s) sd"),
            ("word.csv", "joint,angle,percent,mean,sd\nknee,flexion,0,1,2\nknee,flexion,x,1,2\n",
             "word.csv:3: column percent is not a number")):
        path = os.path.join(work, name)
        with open(path, "w") as fh:
            fh.write(text)
        try:
            plot_angles.read_normative(path)
            c.check(False, f"{name}: no error")
        except ValueError as e:
            c.check(path in str(e) and expected in str(e), f"{name}: {e}")


def check_example_batch(c, cli, source, scripts, work):
    out = os.path.join(work, "batch.h5")
    r = subprocess.run([cli, "run", os.path.join(source, "config", "example_batch.xml"),
                        "--out", out, "--quiet"], capture_output=True, text=True)
    c.check(r.returncode == 0, f"example batch: exit {r.returncode}: {r.stderr}")
    if r.returncode != 0:
        return
    with h5py.File(out, "r") as f:
        names = {s: sorted(f["subjects"][s]["trials"]) for s in f["subjects"]}
    c.check(names == {f"s0{k}": ["jump"] for k in range(1, 7)},
            f"example batch trial names: {names}")
    png = os.path.join(work, "png")
    r = subprocess.run([sys.executable, os.path.join(scripts, "plot_angles.py"), out, "--out", png,
                        "--angle-set", "grood_suntay"], capture_output=True, text=True)
    c.check(r.returncode == 0, f"plot_angles on the batch: exit {r.returncode}: {r.stderr}")
    got = sorted(n for n in os.listdir(png) if n.startswith("mean_")) if os.path.isdir(png) else []
    c.check(got == ["mean_knee_grood_suntay_jump.png"], f"batch mean figures: {got}")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--cli", required=True)
    p.add_argument("--source", required=True)
    p.add_argument("--work", required=True)
    args = p.parse_args()
    os.makedirs(args.work, exist_ok=True)
    scripts = os.path.join(args.source, "scripts", "analysis")
    sys.path.insert(0, scripts)
    import plot_angles

    c = Checks()
    check_left_right(c, plot_angles, args.work)
    check_side_means(c, plot_angles)
    check_band_errors(c, plot_angles, args.work)
    check_example_batch(c, args.cli, args.source, scripts, args.work)
    for f in c.failures:
        print(f"FAIL: {f}")
    print(f"{len(c.failures)} failure(s)")
    return 1 if c.failures else 0


if __name__ == "__main__":
    sys.exit(main())
