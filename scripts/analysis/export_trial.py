#!/usr/bin/python3
"""Export one trial's joint angles as an OpenSim .mot file and/or a CSV file.

    export_trial.py RESULTS.h5 --subject S --trial T [--mot OUT.mot] [--csv OUT.csv]

Columns: `time`, then one column per angle of every joint and angle set, in
file order, named <joint>_<angle> (for example knee_flexion). A joint with
several angle sets gets the set name as well, <joint>_<set>_<angle> (for
example knee_grood_suntay_flexion, knee_cardan_zyx_flexion), so no name is
ever ambiguous. The values are the clinical angles exactly as stored (unit:
the file's angle_unit).

.mot (OpenSim storage, tab-separated), header:

    <subject>_<trial>
    version=1
    nRows=<frames>
    nColumns=<columns including time>
    inDegrees=yes        (no when the file's angles are radians)
    endheader

A frame whose angles could not be computed is written as `NaN` in the .mot
(OpenSim's Storage reader parses it) and as an empty field in the CSV (what
pandas, R and spreadsheets read as missing). Numbers are written with the
shortest text that reads back to the same double (pandas: read_csv(...,
float_precision="round_trip"); its default parser can be one ulp off).
"""
import argparse
import os
import sys

import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import jointkin_load  # noqa: E402


def trial_table(path, subject, trial):
    """(wide DataFrame: time + one column per joint/set/angle, angle unit)."""
    df = jointkin_load.load(path, subjects=[subject], trials=[trial])
    if df.empty:
        raise ValueError(f"{path}: subject {subject!r} has no trial {trial!r} with joint angles")
    columns = {}
    time = None
    # groupby(sort=False) keeps file order of joints and sets
    for joint, jrows in df.groupby("joint", sort=False):
        sets = list(dict.fromkeys(jrows["angle_set"]))
        for set_name in sets:
            rows = jrows[jrows["angle_set"] == set_name].sort_values("frame")
            if time is None:
                time = rows["time"].to_numpy()
            elif len(rows) != len(time):
                raise ValueError(f"{path}: {subject}/{trial}: joint {joint} has {len(rows)} "
                                 f"frames, not {len(time)}")
            for angle in jointkin_load.angle_set_meta(df, joint, set_name, subject)["columns"]:
                name = f"{joint}_{set_name}_{angle}" if len(sets) > 1 else f"{joint}_{angle}"
                if name in columns:
                    raise ValueError(f"column name {name!r} would repeat")
                columns[name] = rows[angle].to_numpy()
    out = pd.DataFrame({"time": time, **columns})
    return out, df.attrs.get("angle_unit", "deg")


def write_mot(table, unit, path, name):
    header = [name, "version=1", f"nRows={len(table)}", f"nColumns={table.shape[1]}",
              f"inDegrees={'yes' if unit == 'deg' else 'no'}", "endheader"]
    with open(path, "w", newline="\n") as fh:
        fh.write("\n".join(header) + "\n")
        table.to_csv(fh, sep="\t", index=False, na_rep="NaN", lineterminator="\n")


def write_csv(table, path):
    table.to_csv(path, index=False, na_rep="", lineterminator="\n")


def main(argv=None):
    p = argparse.ArgumentParser(description="Export one trial's joint angles to .mot / .csv.")
    p.add_argument("file", help="jointkin results file (.h5)")
    p.add_argument("--subject", required=True)
    p.add_argument("--trial", required=True)
    p.add_argument("--mot", help="write an OpenSim .mot file here")
    p.add_argument("--csv", help="write a CSV file here")
    args = p.parse_args(argv)
    if not args.mot and not args.csv:
        p.error("give --mot and/or --csv")
    try:
        table, unit = trial_table(args.file, args.subject, args.trial)
        if args.mot:
            write_mot(table, unit, args.mot, f"{args.subject}_{args.trial}")
            print(f"wrote {args.mot}: {len(table)} rows, {table.shape[1]} columns ({unit})")
        if args.csv:
            write_csv(table, args.csv)
            print(f"wrote {args.csv}: {len(table)} rows, {table.shape[1]} columns ({unit})")
    except (jointkin_load.FormatError, KeyError, ValueError, OSError) as e:
        print(f"export_trial: {e.args[0] if isinstance(e, KeyError) else e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
