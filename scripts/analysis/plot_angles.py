#!/usr/bin/python3
"""Plot the joint angles of a jointkin results file.

    plot_angles.py RESULTS.h5 --out DIR [--joint knee] [--angle-set grood_suntay]
                   [--trial T] [--dpi 110] [--left-colour red] [--right-colour green]
                   [--normative BAND.csv]

Colours are those of gait labs: a left joint red, a right one green (as
--left-colour/--right-colour set; any matplotlib colour), a joint of side
"none" blue. Writes into DIR (created if needed), for every selected joint
and angle set:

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
  so a jump caused by a missing subject is not mistaken for motion. Subjects
  of different sides (a batch of left and right legs) get a mean and band
  each, in their side's colour.
- <subject>_<joint>_<set>_left_right.png, one per subject that has the joint
  on both sides: left and right on one figure, each trial time-normalised as
  above (one line style per trial). The two sides are the joints whose names
  are equal once a word "left" or "right" is removed ("left_knee" and
  "right_knee" are the "knee"), with side attributes left and right and the
  same angle columns.
- mean_<joint>_<set>_<trial>_left_right.png, for such a pair of joints: the
  mean +- SD of each side across the subjects, on one figure.

--normative BAND.csv adds a normative band (grey, mean +- SD) behind the
curves of every figure drawn over 0-100 %. The file is a CSV with a header
and the columns joint, angle, percent, mean, sd (and optionally angle_set):
one row per point of the band, in the units of the results file. "joint" is
a joint name or one without its side word ("knee" serves left_knee and
right_knee), "angle" an angle column (flexion); a row with an angle_set
applies to that set only. Points between rows are linearly interpolated;
outside the rows there is no band.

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
import pandas as pd  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import jointkin_load  # noqa: E402

PERCENT = np.linspace(0.0, 100.0, 101)
DEFAULT_COLOURS = {"left": "red", "right": "green", "none": "tab:blue"}
NORMATIVE_COLUMNS = ["joint", "angle", "percent", "mean", "sd"]
TRIAL_STYLES = ["-", "--", ":", "-."]
SIDE_WORD = re.compile(r"(^|[_\- ])(left|right)(?=$|[_\- ])", re.IGNORECASE)


def safe(name):
    return re.sub(r"[^A-Za-z0-9._-]", "_", str(name))


def joint_base(joint):
    """The joint's name without a side word: 'right_knee' -> 'knee'; 'knee' stays."""
    base = SIDE_WORD.sub(lambda m: m.group(1), str(joint)).strip("_- ")
    return base or str(joint)


def side_colour(side, colours):
    return colours.get(str(side).lower(), DEFAULT_COLOURS["none"])


def read_normative(path):
    """The band file of --normative as a DataFrame sorted by percent; ValueError if malformed."""
    band = pd.read_csv(path)
    missing = [c for c in NORMATIVE_COLUMNS if c not in band.columns]
    if missing:
        raise ValueError(f"{path}: normative band file lacks the column(s) "
                         f"{', '.join(missing)} (it needs {', '.join(NORMATIVE_COLUMNS)})")
    for c in ("percent", "mean", "sd"):
        values = pd.to_numeric(band[c], errors="coerce")
        if values.isna().any():
            row = int(values.isna().to_numpy().argmax()) + 2  # the header is line 1
            raise ValueError(f"{path}:{row}: column {c} is not a number: {band[c].iloc[row - 2]!r}")
        band[c] = values
    band["joint"] = band["joint"].astype(str)
    band["angle"] = band["angle"].astype(str)
    return band.sort_values("percent", kind="stable")


def normative_band(band, joint, set_name, column):
    """(lower, upper) on PERCENT for one angle, or None without rows for it."""
    if band is None:
        return None
    rows = band[band["joint"].isin([joint, joint_base(joint)]) & (band["angle"] == column)]
    if "angle_set" in band.columns:
        rows = rows[rows["angle_set"].isna() | (rows["angle_set"].astype(str) == set_name)]
    if rows.empty:
        return None
    pct = rows["percent"].to_numpy(float)
    mean = np.interp(PERCENT, pct, rows["mean"].to_numpy(float), left=np.nan, right=np.nan)
    sd = np.interp(PERCENT, pct, rows["sd"].to_numpy(float), left=np.nan, right=np.nan)
    return mean - sd, mean + sd


def draw_normative(ax, band, joint, set_name, column):
    limits = normative_band(band, joint, set_name, column)
    if limits is not None:
        ax.fill_between(PERCENT, limits[0], limits[1], color="0.8", lw=0, zorder=0,
                        label="normative \u00b1 1 SD")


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


def save_figure(fig, path, dpi):
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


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
    path = os.path.join(out_dir, f"{safe(subject)}_{safe(joint)}_{safe(set_name)}.png")
    return save_figure(fig, path, dpi)


def normalised_curves(rows, columns):
    """[(subject, side, (101, k))] of rows of one joint, angle set and trial."""
    curves = []
    for (subject, side), srows in rows.groupby(["subject", "side"], sort=False):
        srows = srows.sort_values("frame")
        values = srows[columns].to_numpy(dtype=float)
        values[~srows["valid"].to_numpy()] = np.nan
        curves.append((subject, side, time_normalise(srows["time"].to_numpy(), values)))
    return curves


def draw_mean(ax, curves, j, colour, label):
    """Mean +- SD of curves[:, :, j] across subjects (the rules: the module docstring)."""
    stack = np.stack(curves)                              # (subjects, 101, k)
    count = np.sum(np.isfinite(stack[:, :, j]), axis=0)   # (101,)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)   # all-NaN points stay NaN
        mean = np.nanmean(stack[:, :, j], axis=0)
        sd = np.where(count >= 2, np.nanstd(stack[:, :, j], axis=0, ddof=1), np.nan)
    full = count == len(curves)                          # every subject contributes
    part = (count > 0) & ~full
    part_draw = part.copy()                              # reach the neighbouring solid points
    part_draw[1:] |= part[:-1]
    part_draw[:-1] |= part[1:]
    for c in curves:
        ax.plot(PERCENT, c[:, j], color=colour, lw=0.7, alpha=0.35)
    band = np.where(full, sd, np.nan)
    ax.fill_between(PERCENT, mean - band, mean + band, color=colour, alpha=0.2, lw=0,
                    label=f"{label} \u00b1 1 SD")
    ax.plot(PERCENT, np.where(full, mean, np.nan), color=colour, lw=2.0, label=f"{label} mean")
    if part.any():
        ax.plot(PERCENT, np.where(part_draw, mean, np.nan), color=colour, lw=1.2, ls=":",
                label=f"{label}: mean of fewer subjects (invalid frames)")


def make_side_means_figure(rows, joint, set_name, trial, meta, unit, colours, band):
    """The figure of rows (one or two joints, one set, one trial): mean +- SD per side."""
    if rows.empty:
        return None
    columns = meta["columns"]
    positive = meta.get("positive") or [""] * len(columns)
    by_side = {}
    for subject, side, c in normalised_curves(rows, columns):
        by_side.setdefault(side, []).append(c)
    counts = ", ".join(f"{len(c)} {side}" for side, c in by_side.items())
    n = sum(len(c) for c in by_side.values())
    fig, axes = panel_axes(
        len(columns),
        f"{joint} ({'/'.join(by_side)}), {set_name} ({set_description(meta)}), trial {trial}: "
        + (f"mean \u00b1 SD across subjects ({counts})\n" if n > 1 else
           "1 subject only (no mean or SD across subjects)\n")
        + "each trial time-normalised to 0\u2013100 % by linear interpolation "
        "(trials differ in length)")
    for j, (ax, col, pos) in enumerate(zip(axes, columns, positive)):
        draw_normative(ax, band, joint, set_name, col)
        for side, curves in by_side.items():
            draw_mean(ax, curves, j, side_colour(side, colours), side)
        ax.set_ylabel(angle_label(col, unit, pos), fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.set_xlim(0, 100)
    axes[0].plot([], [], color="0.6", lw=0.7, label="each subject (thin)")
    axes[0].legend(fontsize=8, loc="best")
    axes[-1].set_xlabel("trial (% of its duration)")
    return fig


def plot_side_means(rows, joint, set_name, trial, meta, unit, out_dir, dpi, colours, band,
                    name):
    fig = make_side_means_figure(rows, joint, set_name, trial, meta, unit, colours, band)
    return save_figure(fig, os.path.join(out_dir, name), dpi) if fig else None


def plot_mean(df, joint, set_name, trial, meta, unit, out_dir, dpi, colours=DEFAULT_COLOURS,
              band=None):
    rows = df[(df["joint"] == joint) & (df["angle_set"] == set_name) & (df["trial"] == trial)]
    return plot_side_means(rows, joint, set_name, trial, meta, unit, out_dir, dpi, colours, band,
                           f"mean_{safe(joint)}_{safe(set_name)}_{safe(trial)}.png")


def find_side_pairs(df):
    """{base: (left joint, right joint)} of joints that are one joint's two sides."""
    sides = {}
    for joint in dict.fromkeys(df["joint"]):
        for side in dict.fromkeys(df.loc[df["joint"] == joint, "side"]):
            if side in ("left", "right"):
                sides.setdefault(joint_base(joint), {}).setdefault(side, set()).add(joint)
    pairs = {}
    for base, found in sides.items():
        if len(found.get("left", ())) == 1 and len(found.get("right", ())) == 1:
            left, right = next(iter(found["left"])), next(iter(found["right"]))
            if left != right:
                pairs[base] = (left, right)
    return pairs


def make_left_right_figure(df, subject, base, pair, set_name, meta, unit, colours, band):
    """Left and right joint of one subject on one figure, each trial over 0-100 %."""
    rows = df[(df["subject"] == subject) & df["joint"].isin(pair) & (df["angle_set"] == set_name)]
    if set(rows["joint"]) != set(pair):
        return None
    columns = meta["columns"]
    positive = meta.get("positive") or [""] * len(columns)
    fig, axes = panel_axes(len(columns), f"{subject}: {base}, left and right, {set_name} "
                                         f"({set_description(meta)}); each trial 0\u2013100 %")
    for j, (ax, col, pos) in enumerate(zip(axes, columns, positive)):
        draw_normative(ax, band, base, set_name, col)
        for k, trial in enumerate(dict.fromkeys(rows["trial"])):
            for joint in pair:
                trows = rows[(rows["trial"] == trial) & (rows["joint"] == joint)]
                for _, side, c in normalised_curves(trows, columns):
                    ax.plot(PERCENT, c[:, j], color=side_colour(side, colours), lw=1.4,
                            ls=TRIAL_STYLES[k % len(TRIAL_STYLES)], label=f"{side} {trial}")
        ax.set_ylabel(angle_label(col, unit, pos), fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.set_xlim(0, 100)
    axes[0].legend(fontsize=8, loc="best")
    axes[-1].set_xlabel("trial (% of its duration)")
    return fig


def plot_left_right(df, subject, base, pair, set_name, meta, unit, out_dir, dpi, colours, band):
    fig = make_left_right_figure(df, subject, base, pair, set_name, meta, unit, colours, band)
    name = f"{safe(subject)}_{safe(base)}_{safe(set_name)}_left_right.png"
    return save_figure(fig, os.path.join(out_dir, name), dpi) if fig else None


def plot_file(path, out_dir, joints=None, angle_sets=None, trials=None, dpi=110,
              colours=None, normative=None):
    """Write every PNG; returns the list of paths written.

    colours: {"left": ..., "right": ...} over the gait-lab defaults;
    normative: the path of a band file (see the module docstring) or None.
    """
    colours = {**DEFAULT_COLOURS, **(colours or {})}
    band = read_normative(normative) if normative else None
    df = jointkin_load.load(path, trials=trials, joints=joints, angle_sets=angle_sets)
    os.makedirs(out_dir, exist_ok=True)
    unit = df.attrs.get("angle_unit", "")
    written = []
    sets = jointkin_load.angle_sets_in(df)
    for joint, set_names in sets.items():
        for set_name in set_names:
            meta = jointkin_load.angle_set_meta(df, joint, set_name)  # columns, units: one model
            set_unit = meta.get("units", unit)
            for subject in dict.fromkeys(df["subject"]):
                p = plot_subject(df, subject, joint, set_name, meta, set_unit, out_dir, dpi)
                if p:
                    written.append(p)
            jrows = df[(df["joint"] == joint) & (df["angle_set"] == set_name)]
            for trial in dict.fromkeys(jrows["trial"]):
                p = plot_mean(df, joint, set_name, trial, meta, set_unit, out_dir, dpi, colours,
                              band)
                if p:
                    written.append(p)
    for base, (left, right) in find_side_pairs(df).items():
        for set_name in sets[left]:
            meta = jointkin_load.angle_set_meta(df, left, set_name)
            if set_name not in sets[right] or \
                    jointkin_load.angle_set_meta(df, right, set_name)["columns"] != meta["columns"]:
                continue  # not the same angles: nothing to overlay
            set_unit = meta.get("units", unit)
            for subject in dict.fromkeys(df["subject"]):
                p = plot_left_right(df, subject, base, (left, right), set_name, meta, set_unit,
                                    out_dir, dpi, colours, band)
                if p:
                    written.append(p)
            rows = df[df["joint"].isin((left, right)) & (df["angle_set"] == set_name)]
            for trial in dict.fromkeys(rows["trial"]):
                p = plot_side_means(rows[rows["trial"] == trial], base, set_name, trial, meta,
                                    set_unit, out_dir, dpi, colours, band,
                                    f"mean_{safe(base)}_{safe(set_name)}_{safe(trial)}"
                                    "_left_right.png")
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
    p.add_argument("--left-colour", default=DEFAULT_COLOURS["left"],
                   help="colour of left joints (default red)")
    p.add_argument("--right-colour", default=DEFAULT_COLOURS["right"],
                   help="colour of right joints (default green)")
    p.add_argument("--normative", metavar="BAND.csv",
                   help="normative band to draw behind the 0-100 %% figures "
                        "(columns joint, angle, percent, mean, sd[, angle_set])")
    args = p.parse_args(argv)
    try:
        for colour in (args.left_colour, args.right_colour):
            if not matplotlib.colors.is_color_like(colour):
                raise ValueError(f"{colour!r} is not a matplotlib colour")
        written = plot_file(args.file, args.out, args.joint, args.angle_set, args.trial, args.dpi,
                            {"left": args.left_colour, "right": args.right_colour},
                            args.normative)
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
