#!/usr/bin/python3
"""Plot the joint angles of a jointkin results file.

    plot_angles.py RESULTS.h5 --out DIR [--joint knee] [--angle-set grood_suntay]
                   [--trial T] [--dpi 110]

Writes into DIR (created if needed), for every selected joint and angle set:

- <subject>_<joint>_<set>.png, one per subject: each angle in its own panel
  against time (s), one line per trial. Invalid frames (valid = 0 or NaN
  angles) are gaps, never joined across.
- mean_<joint>_<set>_<trial>.png, one per trial name: mean +- SD across the
  subjects that have that trial, with every subject as a thin line. Trials
  differ in length, so each one is time-normalised first: its time from the
  first to the last frame is mapped to 0-100 % and the angles are linearly
  interpolated onto 101 points (0, 1, ..., 100 %). A point next to an invalid
  frame is NaN for that subject. The mean (solid) and the sample SD (n - 1,
  band) are drawn where every subject contributes; where some subjects have
  invalid frames the mean of the others is drawn dotted and without a band,
  so a jump caused by a missing subject is not mistaken for motion.

Names, units and the meaning of a positive value come from the file's
attributes. Without --joint/--angle-set/--trial every one is plotted. Subjects
that failed in a batch run (status = "failed") are skipped and named on
stderr. Uses the
Agg backend (no display needed). File names keep letters, digits, '-', '_'
and '.' of the names and replace anything else with '_'.
"""
import argparse
import os
import re
import sys
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import jointkin_load  # noqa: E402

PERCENT = np.linspace(0.0, 100.0, 101)


def safe(name):
    return re.sub(r"[^A-Za-z0-9._-]", "_", str(name))


def time_normalise(time, values):
    """values (n, k) on time (n) -> (101, k) on 0..100 % of the trial; NaN stays NaN."""
    t = np.asarray(time, dtype=float)
    out = np.full((PERCENT.size, values.shape[1]), np.nan)
    span = t[-1] - t[0] if t.size else 0.0
    if t.size < 2 or not np.isfinite(span) or span <= 0:
        return out
    pct = (t - t[0]) / span * 100.0
    for j in range(values.shape[1]):  # a loop over the (three) angles, not over frames
        out[:, j] = np.interp(PERCENT, pct, values[:, j])  # NaN neighbours give NaN
    return out


def angle_label(column, unit, positive):
    label = f"{column.replace('_', ' ')} ({unit})"
    return f"{label}\n+ {positive}" if positive else label


def panel_axes(n_panels, title):
    fig, axes = plt.subplots(n_panels, 1, figsize=(8.5, 2.3 * n_panels + 0.9), sharex=True,
                             squeeze=False)
    fig.suptitle(title, fontsize=10.5)
    return fig, axes[:, 0]


def set_description(meta):
    seq = meta.get("sequence", "?")
    rot = meta.get("rotation_type", "")
    return f"{seq} {rot}".strip()


def plot_subject(df, subject, joint, set_name, meta, unit, out_dir, dpi):
    rows = df[(df["subject"] == subject) & (df["joint"] == joint) & (df["angle_set"] == set_name)]
    if rows.empty:
        return None
    columns = meta["columns"]
    positive = meta.get("positive") or [""] * len(columns)
    side = rows["side"].iloc[0]
    fig, axes = panel_axes(len(columns), f"{subject}: {joint} ({side}), {set_name} "
                                         f"({set_description(meta)}); gaps = invalid frames")
    for trial, trows in rows.groupby("trial", sort=False):
        trows = trows.sort_values("frame")
        ok = trows["valid"].to_numpy()
        n_bad = int((~ok).sum())
        label = f"{trial} ({n_bad} invalid frames)" if n_bad else trial
        for ax, col in zip(axes, columns):
            y = np.where(ok, trows[col].to_numpy(), np.nan)
            ax.plot(trows["time"].to_numpy(), y, lw=1.4, label=label)
    for ax, col, pos in zip(axes, columns, positive):
        ax.set_ylabel(angle_label(col, unit, pos), fontsize=9)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8, loc="best")
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    path = os.path.join(out_dir, f"{safe(subject)}_{safe(joint)}_{safe(set_name)}.png")
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def plot_mean(df, joint, set_name, trial, meta, unit, out_dir, dpi):
    rows = df[(df["joint"] == joint) & (df["angle_set"] == set_name) & (df["trial"] == trial)]
    if rows.empty:
        return None
    columns = meta["columns"]
    positive = meta.get("positive") or [""] * len(columns)
    curves = []  # (subject, (101, k))
    for subject, srows in rows.groupby("subject", sort=False):
        srows = srows.sort_values("frame")
        values = srows[columns].to_numpy(dtype=float)
        values[~srows["valid"].to_numpy()] = np.nan
        curves.append((subject, time_normalise(srows["time"].to_numpy(), values)))
    stack = np.stack([c for _, c in curves])             # (subjects, 101, k)
    count = np.sum(np.isfinite(stack), axis=0)           # (101, k)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)   # all-NaN points stay NaN
        mean = np.nanmean(stack, axis=0)
        sd = np.where(count >= 2, np.nanstd(stack, axis=0, ddof=1), np.nan)
    n = len(curves)
    full = count == n                                    # every subject contributes
    part = (count > 0) & ~full
    part_draw = part.copy()                              # reach the neighbouring solid points
    part_draw[1:] |= part[:-1]
    part_draw[:-1] |= part[1:]
    side = rows["side"].iloc[0]
    fig, axes = panel_axes(
        len(columns),
        f"{joint} ({side}), {set_name} ({set_description(meta)}), trial {trial}: "
        + (f"mean \u00b1 SD across {n} subjects\n" if n > 1 else
           "1 subject only (no mean or SD across subjects)\n")
        + "each trial time-normalised to 0\u2013100 % by linear interpolation "
        "(trials differ in length)")
    for j, (ax, col, pos) in enumerate(zip(axes, columns, positive)):
        for subject, c in curves:
            ax.plot(PERCENT, c[:, j], color="0.6", lw=0.7, alpha=0.8)
        band = np.where(full[:, j], sd[:, j], np.nan)
        ax.fill_between(PERCENT, mean[:, j] - band, mean[:, j] + band, color="C0",
                        alpha=0.25, lw=0, label="\u00b1 1 SD")
        ax.plot(PERCENT, np.where(full[:, j], mean[:, j], np.nan), color="C0", lw=2.0,
                label="mean")
        if part[:, j].any():
            ax.plot(PERCENT, np.where(part_draw[:, j], mean[:, j], np.nan), color="C0", lw=1.2,
                    ls=":", label="mean of fewer subjects (invalid frames)")
        ax.set_ylabel(angle_label(col, unit, pos), fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.set_xlim(0, 100)
    axes[0].plot([], [], color="0.6", lw=0.7, label="each subject")
    axes[0].legend(fontsize=8, loc="best")
    axes[-1].set_xlabel("trial (% of its duration)")
    fig.tight_layout()
    path = os.path.join(out_dir, f"mean_{safe(joint)}_{safe(set_name)}_{safe(trial)}.png")
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def plot_file(path, out_dir, joints=None, angle_sets=None, trials=None, dpi=110):
    """Write every PNG; returns the list of paths written."""
    df = jointkin_load.load(path, trials=trials, joints=joints, angle_sets=angle_sets)
    os.makedirs(out_dir, exist_ok=True)
    unit = df.attrs.get("angle_unit", "")
    written = []
    for joint, set_names in jointkin_load.angle_sets_in(df).items():
        for set_name in set_names:
            meta = jointkin_load.angle_set_meta(df, joint, set_name)  # columns, units: one model
            set_unit = meta.get("units", unit)
            for subject in dict.fromkeys(df["subject"]):
                p = plot_subject(df, subject, joint, set_name, meta, set_unit, out_dir, dpi)
                if p:
                    written.append(p)
            jrows = df[(df["joint"] == joint) & (df["angle_set"] == set_name)]
            for trial in dict.fromkeys(jrows["trial"]):
                p = plot_mean(df, joint, set_name, trial, meta, set_unit, out_dir, dpi)
                if p:
                    written.append(p)
    return written


def main(argv=None):
    p = argparse.ArgumentParser(description="Plot jointkin joint angles to PNG files.")
    p.add_argument("file", help="jointkin results file (.h5)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--joint", action="append", help="only this joint (repeatable)")
    p.add_argument("--angle-set", action="append", help="only this angle set (repeatable)")
    p.add_argument("--trial", action="append", help="only this trial (repeatable)")
    p.add_argument("--dpi", type=int, default=110)
    args = p.parse_args(argv)
    try:
        written = plot_file(args.file, args.out, args.joint, args.angle_set, args.trial, args.dpi)
    except (jointkin_load.FormatError, KeyError, ValueError, OSError) as e:
        print(f"plot_angles: {e.args[0] if isinstance(e, KeyError) else e}", file=sys.stderr)
        return 1
    for w in written:
        print(w)
    for subject, error in jointkin_load.failed_subjects(args.file).items():
        print(f"plot_angles: skipped {subject}, which failed in the run: {error}",
              file=sys.stderr)
    if not written:
        print("plot_angles: nothing to plot", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
