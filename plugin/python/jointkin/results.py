"""Load jointkin HDF5 results (layout 1.x, docs/hdf5-layout.md) into pandas.

Part of the package (pure Python: h5py, numpy, pandas; no compiled code):

    import jointkin
    df = jointkin.load("out.h5")                    # every subject, trial, joint, angle set
    df = jointkin.load("out.h5", subjects="s01", joints=["knee"], angle_sets="grood_suntay")
    st = jointkin.load_static("out.h5")             # static posture angles
    cal = jointkin.load_calibration("out.h5")       # {subject: {"segments": ..., "landmarks": ...}}
    jointkin.failed_subjects("out.h5")              # {subject: error} of a batch

scripts/analysis/jointkin_load.py is the same as a command (and as the module
jointkin_load for older scripts):

    jointkin_load.py OUT.h5 [--subject S ...] [--trial T ...] [--joint J ...]
                     [--angle-set A ...] [--csv TIDY.csv] [--static]

prints one line per subject/trial/joint/angle set (frames, valid frames, range
of every angle), or writes the tidy table to a CSV file.

The tidy table (one row per frame and angle set):

    subject, trial, joint, side, angle_set, frame, time, <angle columns>, valid, flags

- Several angle sets of a joint are stacked as rows, told apart by `angle_set`;
  the angle columns are not prefixed. The angle columns are the union, in
  order of first appearance, of the `columns` attributes of the selected angle
  datasets (flexion, adduction, internal_rotation for the knee model). A
  column an angle set does not have is NaN in that set's rows.
- `frame` is the 0-based frame index, `time` the trial's `time` in seconds.
- The angle values are exactly the datasets' values (clinical angles, unit in
  df.attrs["angle_unit"]); NaN where the frame could not be computed.
- `valid` (bool) and `flags` (uint8) are the joint's per-frame datasets, so
  they repeat for every angle set of the joint; see the layout for flag bits.
- df.attrs: "source" (the path), "format_version" ("1.3"), "angle_unit",
  "length_unit", "time_unit", "program_version", "angle_columns" (list) and
  "angle_sets": {subject: {joint: {set: {"columns", "units", "sequence",
  "rotation_type", "sequence_rotation", "signs", "offsets", "positive",
  "gimbal_margin"}}}} from the angle datasets' attributes, per subject,
  because subjects of one file may have different models (a left and a right
  leg have different signs). angle_set_meta(df, joint, set, subject) reads it.
  "interrupted" ("SIGINT"/"SIGTERM") only in the file of a stopped run, which
  holds just the subjects finished by then; reading one also warns.

The reader accepts format "jointkin-results" with format_version_major 1 and
any minor version; anything else raises FormatError. No loop runs over frames.

A subject whose group has status = "failed" (a batch run that could not
process it; the group holds only `status` and `error`) is skipped by every
function, as the layout asks; df.attrs["failed_subjects"] maps each skipped
subject to its error message, and failed_subjects(path) returns the same.
Asking for a failed subject by name is a KeyError that quotes its error.
"""
import argparse
import os
import sys
import warnings

import h5py
import numpy as np
import pandas as pd

FORMAT = "jointkin-results"
SUPPORTED_MAJOR = 1
ID_COLUMNS = ["subject", "trial", "joint", "side", "angle_set", "frame", "time"]
STATIC_ID_COLUMNS = ["subject", "joint", "side", "angle_set"]
ANGLE_META_ATTRS = ("columns", "units", "sequence", "rotation_type", "sequence_rotation",
                    "signs", "offsets", "positive", "gimbal_margin")


try:
    from .errors import FormatError
except ImportError:  # loaded by path, outside the package (scripts/analysis/jointkin_load.py)
    class FormatError(ValueError):
        """The file is not a jointkin results file this reader understands."""

        def __init__(self, message, file="", line=0, item="", frame=-1, detail=None):
            super().__init__(message)
            self.file, self.line, self.item, self.frame = file, line, item, frame
            self.detail = message if detail is None else detail


# --------------------------------------------------------------------------- helpers

def _text(value):
    """An HDF5 string attribute (str, bytes or 0-d array) as str."""
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.ndarray):
        if value.shape == ():
            return _text(value[()])
        if value.size == 1:
            return _text(value.reshape(-1)[0])
    return str(value)


def _texts(value):
    """An HDF5 string-array attribute as a list of str."""
    return [_text(v) for v in np.atleast_1d(value)]


def _plain(value):
    """An attribute value as plain Python data (for df.attrs)."""
    if isinstance(value, (bytes, str)):
        return _text(value)
    arr = np.asarray(value)
    if arr.dtype.kind in "OSU":
        return _text(arr) if arr.shape == () else _texts(arr)
    if arr.shape == ():
        return arr.item()
    return arr.tolist()


def _selection(value, what):
    """None -> None (everything); a str -> [str]; an iterable -> list of str."""
    if value is None:
        return None
    if isinstance(value, (str, bytes)):
        return [_text(value)]
    out = [_text(v) for v in value]
    if not out:
        raise ValueError(f"empty {what} selection")
    return out


def _pick(available, wanted, what, where):
    """The members of `available` named in `wanted` (None: all), in file order."""
    if wanted is None:
        return list(available)
    missing = [w for w in wanted if w not in available]
    if missing:
        raise KeyError(f"{what} {', '.join(map(repr, missing))} not in {where}; "
                       f"it has: {', '.join(available) or '(none)'}")
    return [a for a in available if a in wanted]


def _members(group, key):
    return list(group[key].keys()) if key in group else []


def _joint_sets(joint_group):
    """Angle set names of a joint group, in the order of its angle_sets attribute."""
    if "angle_sets" in joint_group.attrs:
        names = _texts(joint_group.attrs["angle_sets"])
    else:  # tolerate a writer that left the attribute out: every N x 3 dataset
        names = [k for k, v in joint_group.items()
                 if isinstance(v, h5py.Dataset) and v.ndim == 2 and k not in ("valid", "flags")]
    return [n for n in names if n in joint_group]


def _angle_meta(dataset):
    meta = {}
    for name in ANGLE_META_ATTRS:
        if name in dataset.attrs:
            meta[name] = _plain(dataset.attrs[name])
    meta["columns"] = _texts(dataset.attrs["columns"]) if "columns" in dataset.attrs else \
        [f"angle{k + 1}" for k in range(dataset.shape[-1])]
    return meta


def check_format(f, path="<file>"):
    """Raise FormatError unless `f` (an open h5py.File) is jointkin results, major 1."""
    fmt = _text(f.attrs["format"]) if "format" in f.attrs else None
    if fmt != FORMAT:
        raise FormatError(f"{path}: not a jointkin results file: root attribute 'format' is "
                          f"{fmt!r}, expected {FORMAT!r}", file=os.fspath(path), item="format")
    if "format_version_major" not in f.attrs:
        raise FormatError(f"{path}: root attribute 'format_version_major' is missing",
                          file=os.fspath(path), item="format_version_major")
    major = int(np.asarray(f.attrs["format_version_major"]).reshape(-1)[0])
    minor = int(np.asarray(f.attrs.get("format_version_minor", 0)).reshape(-1)[0])
    if major != SUPPORTED_MAJOR:
        raise FormatError(f"{path}: layout version {major}.{minor} is not supported: this reader "
                          f"reads version {SUPPORTED_MAJOR}.x (any minor version)",
                          file=os.fspath(path), item="format_version_major")
    return major, minor


def open_results(path):
    """Open `path` read-only as an h5py.File after checking its format."""
    if not os.path.exists(path):
        raise FileNotFoundError(f"{path}: no such file")
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise FormatError(f"{path}: not an HDF5 file ({e})", file=os.fspath(path)) from None
    try:
        check_format(f, path)
    except Exception:
        f.close()
        raise
    return f


def file_info(f, path):
    major, minor = check_format(f, path)
    info = {"source": os.fspath(path), "format_version": f"{major}.{minor}"}
    for name in ("angle_unit", "length_unit", "time_unit", "program", "program_version",
                 "created_utc"):
        if name in f.attrs:
            info[name] = _text(f.attrs[name])
    if "interrupted" in f.attrs:
        # A run stopped by a signal publishes the subjects it finished, so
        # that a rerun resumes; the file is not the whole of its setup.
        info["interrupted"] = _text(f.attrs["interrupted"])
        warnings.warn(f"{path}: written by a run stopped by {info['interrupted']}; it holds only "
                      "the subjects finished by then (rerun the same command to complete it)",
                      stacklevel=3)
    return info


def _failed(f):
    """{subject: error message} of the subjects whose status is "failed"."""
    out = {}
    for name in _members(f, "subjects"):
        attrs = f["subjects"][name].attrs
        if "status" in attrs and _text(attrs["status"]) == "failed":
            out[name] = _text(attrs["error"]) if "error" in attrs else "(no error message)"
    return out


def _ok_subjects(f, wanted, path):
    """The processed subjects named in `wanted` (None: all), in file order."""
    failed = _failed(f)
    if wanted is not None:
        bad = [w for w in wanted if w in failed]
        if bad:
            raise KeyError("; ".join(f"subject {b!r} failed in this run: {failed[b]}"
                                     for b in bad))
    ok = [s for s in _members(f, "subjects") if s not in failed]
    return _pick(ok, wanted, "subject", path), failed


def list_subjects(path):
    """Names of the processed (not failed) subjects of a results file, in file order."""
    with open_results(path) as f:
        return _ok_subjects(f, None, path)[0]


def failed_subjects(path):
    """{subject: error message} of the subjects a batch run could not process."""
    with open_results(path) as f:
        return _failed(f)


class _Table:
    """Collects per-dataset column pieces and concatenates them once."""

    def __init__(self, id_columns):
        self.id_columns = id_columns
        self.pieces = []          # (labels dict, n, numeric dict, angle values (n, k), columns)
        self.angle_columns = []   # union, in order of first appearance

    def add(self, labels, n, numeric, values, columns):
        for c in columns:
            if c not in self.angle_columns:
                self.angle_columns.append(c)
        self.pieces.append((labels, n, numeric, values, columns))

    def frame(self, numeric_dtypes, tail_columns):
        total = sum(p[1] for p in self.pieces)
        counts = np.array([p[1] for p in self.pieces], dtype=np.int64)
        data = {}
        for name in self.id_columns:
            if name in numeric_dtypes:
                data[name] = np.concatenate([p[2][name] for p in self.pieces]).astype(
                    numeric_dtypes[name]) if self.pieces else np.empty(0, numeric_dtypes[name])
            else:
                data[name] = np.repeat(np.array([p[0][name] for p in self.pieces], dtype=object),
                                       counts) if self.pieces else np.empty(0, dtype=object)
        offsets = np.concatenate([[0], np.cumsum(counts)])
        for c in self.angle_columns:
            data[c] = np.full(total, np.nan)
        for k, (_, n, _, values, columns) in enumerate(self.pieces):
            for j, c in enumerate(columns):
                data[c][offsets[k]:offsets[k + 1]] = values[:, j]
        for name in tail_columns:
            dtype = numeric_dtypes[name]
            data[name] = np.concatenate([p[2][name] for p in self.pieces]).astype(dtype) \
                if self.pieces else np.empty(0, dtype)
        return pd.DataFrame(data, columns=self.id_columns + self.angle_columns + tail_columns)


def _remember_meta(store, subject, joint, set_name, meta, where):
    known = store.setdefault(subject, {}).setdefault(joint, {})
    if set_name not in known:
        known[set_name] = meta
    elif known[set_name] != meta:  # one subject has one model: its trials agree
        warnings.warn(f"{where}: angle set {joint}/{set_name} has attributes that differ from an "
                      f"earlier trial of subject {subject!r}; df.attrs['angle_sets'] keeps the "
                      f"first")


def angle_set_meta(df, joint, set_name, subject=None):
    """The attributes of angle set `set_name` of `joint` (df from load or load_static):
    those of `subject`, or (None) of the first subject of df that has the set.
    KeyError if none has it."""
    store = df.attrs["angle_sets"]
    for s in ([subject] if subject is not None else list(store)):
        if set_name in store.get(s, {}).get(joint, {}):
            return store[s][joint][set_name]
    raise KeyError(f"angle set {joint}/{set_name} not in the table"
                   + (f" for subject {subject!r}" if subject is not None else ""))


def angle_sets_in(df):
    """{joint: [angle set, ...]} of df, in order of first appearance."""
    out = {}
    for subject_sets in df.attrs["angle_sets"].values():
        for joint, sets in subject_sets.items():
            names = out.setdefault(joint, [])
            names.extend(s for s in sets if s not in names)
    return out


def _check_units(dataset, info, where):
    unit = _text(dataset.attrs["units"]) if "units" in dataset.attrs else None
    if unit is not None and "angle_unit" in info and unit != info["angle_unit"]:
        raise FormatError(f"{where}: units {unit!r} differ from the file's angle_unit "
                          f"{info['angle_unit']!r}", file=info["source"],
                          item=f"{dataset.name}/units")


# --------------------------------------------------------------------------- public API

def load(path, subjects=None, trials=None, joints=None, angle_sets=None):
    """The dynamic trials' joint angles as a tidy DataFrame (see the module docstring).

    subjects, trials, joints, angle_sets: None (all) or a name or list of names.
    A subject that is not in the file is a KeyError; so is a trial, joint or
    angle set that no selected subject has. A subject without a selected trial
    simply contributes no rows.
    """
    subjects = _selection(subjects, "subject")
    trials = _selection(trials, "trial")
    joints = _selection(joints, "joint")
    angle_sets = _selection(angle_sets, "angle set")
    table = _Table(ID_COLUMNS)
    meta_store = {}
    seen = {"trial": set(), "joint": set(), "angle set": set()}
    with open_results(path) as f:
        info = file_info(f, path)
        chosen, failed = _ok_subjects(f, subjects, path)
        for subject in chosen:
            sgroup = f["subjects"][subject]
            for trial in _members(sgroup, "trials"):
                if trials is not None and trial not in trials:
                    continue
                seen["trial"].add(trial)
                tgroup = sgroup["trials"][trial]
                time = tgroup["time"][()] if "time" in tgroup else None
                for joint in _members(tgroup, "joints"):
                    if joints is not None and joint not in joints:
                        continue
                    seen["joint"].add(joint)
                    jgroup = tgroup["joints"][joint]
                    side = _text(jgroup.attrs["side"]) if "side" in jgroup.attrs else "none"
                    valid = jgroup["valid"][()].astype(bool)
                    flags = jgroup["flags"][()] if "flags" in jgroup else \
                        np.zeros(valid.shape, np.uint8)
                    n = valid.shape[0]
                    t = time if time is not None else np.full(n, np.nan)
                    for set_name in _joint_sets(jgroup):
                        if angle_sets is not None and set_name not in angle_sets:
                            continue
                        seen["angle set"].add(set_name)
                        ds = jgroup[set_name]
                        where = f"{path}: {ds.name}"
                        _check_units(ds, info, where)
                        values = ds[()]
                        if values.ndim != 2 or values.shape[0] != n or t.shape[0] != n:
                            raise FormatError(f"{where}: shape {values.shape} does not match "
                                              f"{n} frames of valid/time",
                                              file=os.fspath(path), item=ds.name)
                        meta = _angle_meta(ds)
                        _remember_meta(meta_store, subject, joint, set_name, meta, where)
                        table.add({"subject": subject, "trial": trial, "joint": joint,
                                   "side": side, "angle_set": set_name}, n,
                                  {"frame": np.arange(n), "time": t, "valid": valid,
                                   "flags": flags},
                                  values, meta["columns"])
    for what, wanted in (("trial", trials), ("joint", joints), ("angle set", angle_sets)):
        if wanted is not None:
            missing = [w for w in wanted if w not in seen[what]]
            if missing:
                raise KeyError(f"{what} {', '.join(map(repr, missing))} not found in "
                               f"the selected subjects of {path}")
    df = table.frame({"frame": np.int64, "time": np.float64, "valid": bool, "flags": np.uint8},
                     ["valid", "flags"])
    df.attrs.update(info)
    df.attrs["angle_columns"] = list(table.angle_columns)
    df.attrs["angle_sets"] = meta_store
    df.attrs["failed_subjects"] = failed
    return df


def load_static(path, subjects=None, joints=None, angle_sets=None):
    """The static posture's joint angles: one row per subject, joint and angle set.

    Columns: subject, joint, side, angle_set, <angle columns>, valid, flags;
    attrs as for load().
    """
    subjects = _selection(subjects, "subject")
    joints = _selection(joints, "joint")
    angle_sets = _selection(angle_sets, "angle set")
    table = _Table(STATIC_ID_COLUMNS)
    meta_store = {}
    with open_results(path) as f:
        info = file_info(f, path)
        chosen, failed = _ok_subjects(f, subjects, path)
        for subject in chosen:
            sgroup = f["subjects"][subject]
            jgroups = sgroup["static/joints"] if "static/joints" in sgroup else {}
            for joint in list(jgroups.keys()):
                if joints is not None and joint not in joints:
                    continue
                jgroup = jgroups[joint]
                side = _text(jgroup.attrs["side"]) if "side" in jgroup.attrs else "none"
                valid = jgroup["valid"][()].astype(bool).reshape(-1)
                flags = jgroup["flags"][()].reshape(-1) if "flags" in jgroup else \
                    np.zeros(valid.shape, np.uint8)
                for set_name in _joint_sets(jgroup):
                    if angle_sets is not None and set_name not in angle_sets:
                        continue
                    ds = jgroup[set_name]
                    _check_units(ds, info, f"{path}: {ds.name}")
                    values = np.atleast_2d(ds[()])
                    meta = _angle_meta(ds)
                    _remember_meta(meta_store, subject, joint, set_name, meta, f"{path}: {ds.name}")
                    table.add({"subject": subject, "joint": joint, "side": side,
                               "angle_set": set_name}, values.shape[0],
                              {"valid": valid, "flags": flags}, values, meta["columns"])
    df = table.frame({"valid": bool, "flags": np.uint8}, ["valid", "flags"])
    df.attrs.update(info)
    df.attrs["angle_columns"] = list(table.angle_columns)
    df.attrs["angle_sets"] = meta_store
    df.attrs["failed_subjects"] = failed
    return df


def load_calibration(path, subjects=None):
    """Each subject's calibration.

    Failed subjects are skipped. Returns {subject: {"segments": {segment:
    {"X_LcsAcs": (4, 4), "X_GcsLcs": (4, 4),
    "X_GcsAcs": (4, 4)}}, "landmarks": DataFrame (index = landmark name, columns
    x, y, z; metres, lab frame, static posture), "attrs": the subject's
    attributes (static_file, static_sha256, static_unit, static_frames, ...)}}.
    Poses are 4 x 4 [R p; 0 0 0 1] in metres (docs/notation.md).
    """
    subjects = _selection(subjects, "subject")
    out = {}
    with open_results(path) as f:
        for subject in _ok_subjects(f, subjects, path)[0]:
            sgroup = f["subjects"][subject]
            cal = sgroup["calibration"] if "calibration" in sgroup else {}
            segments = {}
            landmarks = pd.DataFrame(columns=["x", "y", "z"], dtype=float)
            for name in list(cal.keys()):
                item = cal[name]
                if isinstance(item, h5py.Group):
                    segments[name] = {k: v[()] for k, v in item.items()
                                      if isinstance(v, h5py.Dataset)}
                elif name == "landmarks":
                    names = _texts(item.attrs["names"]) if "names" in item.attrs else \
                        [f"landmark{k}" for k in range(item.shape[0])]
                    landmarks = pd.DataFrame(item[()].reshape(-1, 3), index=names,
                                             columns=["x", "y", "z"])
                    landmarks.attrs["units"] = _text(item.attrs.get("units", "m"))
            out[subject] = {"segments": segments, "landmarks": landmarks,
                            "attrs": {k: _plain(v) for k, v in sgroup.attrs.items()}}
    return out


# --------------------------------------------------------------------------- command line

def summary(df):
    """One line per subject/trial/joint/angle set: frames, valid frames, ranges."""
    lines = []
    unit = df.attrs.get("angle_unit", "")
    keys = ["subject", "trial", "joint", "angle_set"]
    for key, g in df.groupby(keys, sort=False):
        cols = angle_set_meta(df, key[2], key[3], key[0])["columns"]
        ranges = "  ".join(f"{c} {g[c].min():.2f}..{g[c].max():.2f}" for c in cols)
        lines.append(f"{key[0]} {key[1]} {key[2]}/{key[3]} ({g['side'].iloc[0]}): "
                     f"{len(g)} frames, {int(g['valid'].sum())} valid, "
                     f"{g['time'].iloc[0]:.3f}..{g['time'].iloc[-1]:.3f} s; {ranges} ({unit})")
    return lines


def main(argv=None):
    p = argparse.ArgumentParser(description="Load jointkin HDF5 results into a tidy table.")
    p.add_argument("file", help="jointkin results file (.h5)")
    p.add_argument("--subject", action="append", help="only this subject (repeatable)")
    p.add_argument("--trial", action="append", help="only this trial (repeatable)")
    p.add_argument("--joint", action="append", help="only this joint (repeatable)")
    p.add_argument("--angle-set", action="append", help="only this angle set (repeatable)")
    p.add_argument("--static", action="store_true", help="the static posture's angles instead")
    p.add_argument("--csv", help="write the tidy table to this CSV file (NaN as empty)")
    args = p.parse_args(argv)
    try:
        if args.static:
            df = load_static(args.file, args.subject, args.joint, args.angle_set)
        else:
            df = load(args.file, args.subject, args.trial, args.joint, args.angle_set)
    except (FormatError, KeyError, ValueError, OSError) as e:
        print(f"jointkin_load: {e.args[0] if isinstance(e, KeyError) else e}", file=sys.stderr)
        return 1
    if args.csv:
        df.to_csv(args.csv, index=False)
        print(f"wrote {len(df)} rows to {args.csv}")
    elif args.static:
        print(df.to_string(index=False))
    else:
        print(f"{args.file}: layout {df.attrs['format_version']}, angles in "
              f"{df.attrs.get('angle_unit', '?')}, {df['subject'].nunique()} subjects, "
              f"{len(df)} rows")
        for line in summary(df):
            print("  " + line)
    for subject, error in df.attrs.get("failed_subjects", {}).items():
        print(f"  {subject}: FAILED in the run, skipped: {error}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
