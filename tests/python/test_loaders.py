#!/usr/bin/python3
"""The analysis scripts against the HDF5 datasets they read.

    test_loaders.py --cli PATH_TO_jointkin --source REPO --work WORKDIR

1. Three subjects with different anatomies (make_example_trial.py
   --anatomy-seed 1, 2, 3) and different trial lengths:
   - s01: 247-frame jump and a 150-frame hop (two trials), model WORK/two_joints.xml
     (models/knee_right.xml plus a joint `shank_thigh` with one space-fixed
     angle set of its own column names, so joints differ in their sets);
   - s02: 200-frame jump with NaN marker samples (invalid frames), same model;
   - P-03: 320-frame jump, models/knee_right.xml (a name that is no identifier).
   The CLI writes one file per subject; h5py merges them into WORK/merged.h5
   (root attributes and /provenance of the first, every /subjects/<s> group)
   and adds a subject `s015` that "failed" (status = "failed", error = ...,
   nothing else), which every reader must skip.
2. Every subject/trial/joint/angle set of the merged file, read with plain
   h5py, must equal (exactly, NaN at the same places):
   - scripts/analysis/jointkin_load.py: load() angles, time, valid, flags, side,
     frame; load_static(); load_calibration(); selections; format errors;
   - scripts/analysis/plot_angles.py: the expected PNG files, each a non-empty PNG;
   - scripts/analysis/export_trial.py: .mot (header and values, NaN written as NaN) and
     .csv (NaN as empty), read back with pandas;
   - scripts/analysis/jointkin_load.m under Octave (`octave` must be on PATH: without it
     this test FAILS, so a CI without Octave is caught), which writes what it
     loaded to a text file; within 1e-12. Twice: through its Octave reader
     (load -hdf5 + h5dump, what Octave 7 has), and through its MATLAB branch,
     with stand-ins for MATLAB's h5info/h5read/h5readatt (WORK/matlab_api/,
     backed by h5py, returning what MATLAB documents: h5read's reversed
     dimensions, 1-D datasets as columns, string arrays as cellstr columns).
Exit 0 on success, 1 with the list of failures. Standard library + numpy,
pandas, h5py, scipy.
"""
import argparse
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np
import pandas as pd
import scipy.io

OCTAVE_TOL = 1e-12
FAILED_SUBJECT = "s015"  # sorts between s01 and s02: Octave's name mapping must cope
FAILED_ERROR = "static_trial.mat: marker LAT_KNEE is missing"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
EXTRA_JOINT = """  <Joint name="shank_thigh" proximal="thigh" distal="shank" side="none">
    <AngleSet name="cardan_yxz" sequence="YXZ" rotation_type="space-fixed" gimbal_margin_deg="2">
      <Angle rotation="1" name="tilt" sign="1" positive="shank tilted"/>
      <Angle rotation="2" name="obliquity" sign="-1" offset_deg="5"/>
      <Angle rotation="3" name="twist" sign="1"/>
    </AngleSet>
  </Joint>
</JointkinModel>"""
# subject -> (anatomy seed, model key, [(trial stem, frames, motion seed)], NaN samples)
SUBJECTS = {
    "s01": (1, "two", [("jump", 247, 1), ("hop", 150, 3)], {}),
    "s02": (2, "two", [("jump", 200, 2)], {"T1": range(40, 45), "S3": [120]}),
    "P-03": (3, "repo", [("jump", 320, 4)], {}),
}

OCTAVE_DUMP = r"""
function dump_octave(file, out)
  % everything jointkin_load returned, one record a line:
  %   N <tab> key <tab> rows <tab> cols <tab> values (row-major, %.17g)
  %   S <tab> key <tab> strings...
  data = jointkin_load(file);
  fid = fopen(out, 'w');
  I = data.info;
  wstr(fid, 'info|format_version', {I.format_version});
  wstr(fid, 'info|angle_unit', {I.angle_unit});
  wstr(fid, 'info|subjects', I.subjects);
  wstr(fid, 'info|failed_subjects', I.failed_subjects);
  wstr(fid, 'info|failed_errors', I.failed_errors);
  for s = 1:numel(I.subjects)
    sn = I.subjects{s};
    S = data.(I.subject_fields{s});
    wstr(fid, [sn '|info|name'], {S.info.name});
    C = S.calibration;
    for g = 1:numel(C.segment_names)
      seg = C.segments.(C.segment_fields{g});
      for m = {'X_LcsAcs', 'X_GcsLcs', 'X_GcsAcs'}
        wnum(fid, [sn '|cal|' C.segment_names{g} '|' m{1}], seg.(m{1}));
      end
    end
    wnum(fid, [sn '|cal|landmarks'], C.landmarks);
    wstr(fid, [sn '|cal|landmark_names'], C.landmark_names);
    jn = fieldnames(S.static);
    for j = 1:numel(jn)
      wjoint(fid, [sn '|static|' S.static.(jn{j}).name], S.static.(jn{j}), false);
    end
    wstr(fid, [sn '|trials'], S.info.trials);
    for t = 1:numel(S.info.trials)
      T = S.(S.info.trial_fields{t});
      for j = 1:numel(T.info.joints)
        J = T.(T.info.joint_fields{j});
        wjoint(fid, [sn '|' S.info.trials{t} '|' T.info.joints{j}], J, true);
      end
    end
  end
  fclose(fid);
end

function wjoint(fid, key, J, dynamic)
  wstr(fid, [key '|side'], {J.side});
  wstr(fid, [key '|angle_sets'], J.angle_sets);
  for k = 1:numel(J.angle_sets)
    f = J.set_fields{k};
    wnum(fid, [key '|' J.angle_sets{k}], J.(f));
    wstr(fid, [key '|' J.angle_sets{k} '|columns'], J.columns.(f));
    wstr(fid, [key '|' J.angle_sets{k} '|units'], {J.sets.(f).units});
  end
  wnum(fid, [key '|valid'], double(J.valid));
  wnum(fid, [key '|flags'], double(J.flags));
  if dynamic
    wnum(fid, [key '|time'], J.time);
  end
end

function wnum(fid, key, a)
  fprintf(fid, 'N\t%s\t%d\t%d', key, size(a, 1), size(a, 2));
  v = a.';
  fprintf(fid, '\t%.17g', v(:));
  fprintf(fid, '\n');
end

function wstr(fid, key, c)
  fprintf(fid, 'S\t%s', key);
  fprintf(fid, '\t%s', c{:});
  fprintf(fid, '\n');
end
"""


# Stand-ins for MATLAB's h5info / h5read / h5readatt, so that the MATLAB branch
# of jointkin_load.m runs here too. One h5py run (h5json.py) dumps the file to
# JSON, cached per file.
MATLAB_API = {
    "h5json.py": r"""
import json, sys
import h5py, numpy as np

def text(v):
    return v.decode("utf-8") if isinstance(v, bytes) else str(v)

def info(g):
    return {"Name": g.name,
            "Groups": [info(x) for x in g.values() if isinstance(x, h5py.Group)],
            "Datasets": [{"Name": k, "Dataspace": {"Size": list(reversed(x.shape))},
                          "Attributes": [{"Name": a} for a in x.attrs]}
                         for k, x in g.items() if isinstance(x, h5py.Dataset)],
            "Attributes": [{"Name": a} for a in g.attrs]}

def num(a):
    return [None if not np.isfinite(v) else float(v) for v in np.asarray(a, float).reshape(-1)]

out = {"info": None, "datasets": [], "attrs": []}
with h5py.File(sys.argv[1], "r") as f:
    out["info"] = info(f)
    def visit(name, obj):
        path = "/" + name
        if isinstance(obj, h5py.Dataset) and obj.dtype.kind in "fiub":
            out["datasets"].append({"path": path, "shape": list(obj.shape),
                                    "dtype": str(obj.dtype), "data": num(obj[()])})
    f.visititems(visit)
    def atts(path, obj):
        for k, v in obj.attrs.items():
            a = np.asarray(v)
            if a.dtype.kind in "OSU":
                kind = "str" if a.shape == () else "strs"
                value = text(a[()]) if a.shape == () else [text(x) for x in a.reshape(-1)]
            else:
                kind, value = "num", num(a)
            out["attrs"].append({"key": path + "|" + k, "kind": kind, "dtype": str(a.dtype),
                                 "value": value})
    atts("/", f)
    f.visititems(lambda n, o: atts("/" + n, o))
json.dump(out, sys.stdout)
""",
    "mock_h5cache.m": r"""
function c = mock_h5cache(file)
  persistent cache
  if isempty(cache)
    cache = containers.Map();
  end
  if ~cache.isKey(file)
    [st, out] = system(sprintf('"%s" "%s" "%s"', getenv('JK_MOCK_PYTHON'), ...
                               fullfile(fileparts(mfilename('fullpath')), 'h5json.py'), file));
    if st ~= 0
      error('mock:h5', '%s', out);
    end
    j = jsondecode(out);
    c = struct('info', j.info, 'd', containers.Map(), 'a', containers.Map());
    for k = 1:numel(j.datasets)
      c.d(j.datasets(k).path) = j.datasets(k);
    end
    for k = 1:numel(j.attrs)
      c.a(j.attrs(k).key) = j.attrs(k);
    end
    cache(file) = c;
  end
  c = cache(file);
end
""",
    "h5info.m": r"""
function info = h5info(file)
  info = mock_h5cache(file).info;
end
""",
    "h5read.m": r"""
function a = h5read(file, path)
  % MATLAB: dimensions reversed from the file's (C order); a 1-D dataset is a column
  d = mock_h5cache(file).d(path);
  shape = reshape(d.shape, 1, []);
  data = reshape(d.data, [], 1);
  if numel(shape) == 1
    a = data;
  else
    a = reshape(data, fliplr(shape));
  end
  if strcmp(d.dtype, 'uint8')
    a = uint8(a);
  end
end
""",
    "h5readatt.m": r"""
function v = h5readatt(file, path, name)
  % MATLAB: a string array as a cellstr column, numbers as a column in their class
  a = mock_h5cache(file).a([path '|' name]);
  switch a.kind
    case 'str'
      v = a.value;
    case 'strs'
      v = cellstr(a.value);
      v = v(:);
    otherwise
      v = reshape(a.value, [], 1);
      if strcmp(a.dtype, 'int32')
        v = int32(v);
      end
  end
end
""",
}


class Checks:
    def __init__(self):
        self.failures = []
        self.count = 0

    def check(self, condition, message):
        self.count += 1
        if not condition:
            self.failures.append(message)
            print(f"FAIL: {message}", file=sys.stderr)
        return bool(condition)


def run(cmd, **kw):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)


def must_run(cmd, what):
    r = run(cmd)
    if r.returncode != 0:
        raise RuntimeError(f"{what} failed (exit {r.returncode}): {' '.join(map(str, cmd))}\n"
                           f"{r.stdout}\n{r.stderr}")
    return r


def text(v):
    if isinstance(v, bytes):
        return v.decode("utf-8")
    if isinstance(v, np.ndarray) and v.shape == ():
        return text(v[()])
    return str(v)


def texts(v):
    return [text(x) for x in np.atleast_1d(v)]


def same(a, b):
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


# --------------------------------------------------------------------------- inputs

def make_inputs(args, work):
    models = {"repo": os.path.join(args.source, "models", "knee_right.xml"),
              "two": os.path.join(work, "two_joints.xml")}
    with open(models["repo"]) as fh:
        xml = fh.read()
    if xml.count("</JointkinModel>") != 1:
        raise RuntimeError("models/knee_right.xml: cannot add the test joint")
    with open(models["two"], "w") as fh:
        fh.write(xml.replace("</JointkinModel>", EXTRA_JOINT))
    generator = os.path.join(args.source, "scripts", "reference", "make_example_trial.py")
    files = []
    for subject, (anatomy, model, trials, nan_samples) in SUBJECTS.items():
        d = os.path.join(work, "inputs", subject)
        trial_files = []
        for stem, frames, seed in trials:
            must_run([sys.executable, generator, "--out", d, "--anatomy-seed", anatomy,
                      "--frames", frames, "--seed", seed, "--name", stem, "--no-truth"],
                     "make_example_trial.py")
            trial_files.append(os.path.join(d, f"{stem}_dynamic.mat"))
        if nan_samples:
            mat = scipy.io.loadmat(trial_files[0])
            variables = {k: v for k, v in mat.items() if not k.startswith("__")}
            for marker, frames in nan_samples.items():
                variables[marker][list(frames), :] = np.nan
            scipy.io.savemat(trial_files[0], variables, format="5", do_compression=False)
        out = os.path.join(work, f"{subject}.h5")
        cmd = [args.cli, "run", "--model", models[model], "--static",
               os.path.join(d, "static_trial.mat")]
        for t in trial_files:
            cmd += ["--trial", t]
        # The first subject with per-frame poses, the others lean (the
        # default): every loader must read both kinds of file.
        if not files:
            cmd.append("--poses")
        must_run(cmd + ["--subject", subject, "--out", out, "--quiet"], "jointkin run")
        files.append(out)
    return files


def merge(files, out):
    with h5py.File(out, "w") as dst:
        for k, path in enumerate(files):
            with h5py.File(path, "r") as src:
                if k == 0:
                    for name, value in src.attrs.items():
                        dst.attrs[name] = value
                    src.copy("provenance", dst)
                    dst.create_group("subjects")
                for subject in src["subjects"]:
                    src.copy(f"subjects/{subject}", dst["subjects"])
        failed = dst["subjects"].create_group(FAILED_SUBJECT)
        failed.attrs["status"] = "failed"
        failed.attrs["error"] = FAILED_ERROR


def expected(path):
    """Everything the loaders should return, read with plain h5py."""
    exp = {"trials": {}, "static": {}, "calibration": {}, "meta": {}, "order": {}, "sets": {}}
    with h5py.File(path, "r") as f:
        exp["angle_unit"] = text(f.attrs["angle_unit"])
        exp["subjects"] = [s for s in f["subjects"]
                           if text(f["subjects"][s].attrs.get("status", "ok")) != "failed"]
        for s in exp["subjects"]:
            sg = f["subjects"][s]
            exp["order"][s] = list(sg["trials"])
            for t in sg["trials"]:
                tg = sg["trials"][t]
                time = tg["time"][()]
                for j in tg["joints"]:
                    jg = tg["joints"][j]
                    sets = texts(jg.attrs["angle_sets"])
                    exp["order"][(s, t)] = exp["order"].get((s, t), []) + [j]
                    exp["sets"][(s, t, j)] = sets
                    for a in sets:
                        exp["trials"][(s, t, j, a)] = {
                            "angles": jg[a][()], "time": time, "valid": jg["valid"][()],
                            "flags": jg["flags"][()], "side": text(jg.attrs["side"]),
                            "columns": texts(jg[a].attrs["columns"]),
                            "units": text(jg[a].attrs["units"]), "sets": sets}
                        exp["meta"][(j, a)] = texts(jg[a].attrs["columns"])
            for j in sg["static/joints"]:
                jg = sg["static/joints"][j]
                for a in texts(jg.attrs["angle_sets"]):
                    exp["static"][(s, j, a)] = {
                        "angles": jg[a][()], "valid": jg["valid"][()], "flags": jg["flags"][()],
                        "side": text(jg.attrs["side"]), "columns": texts(jg[a].attrs["columns"]),
                        "units": text(jg[a].attrs["units"]), "sets": texts(jg.attrs["angle_sets"])}
            cal = sg["calibration"]
            exp["calibration"][s] = {
                "segments": {g: {m: cal[g][m][()] for m in cal[g]} for g in cal
                             if isinstance(cal[g], h5py.Group)},
                "landmarks": cal["landmarks"][()],
                "landmark_names": texts(cal["landmarks"].attrs["names"])}
    return exp


# --------------------------------------------------------------------------- checks

def check_python_loader(c, jk, merged, exp, work, scripts):
    df = jk.load(merged)
    c.check(df.attrs.get("angle_unit") == exp["angle_unit"], "df.attrs angle_unit")
    c.check(df.attrs.get("format_version") == "1.3", "df.attrs format_version")
    c.check(list(df.columns[:7]) == jk.ID_COLUMNS and list(df.columns[-2:]) == ["valid", "flags"],
            f"tidy columns: {list(df.columns)}")
    c.check(len(df) == sum(len(e["time"]) for e in exp["trials"].values()),
            f"row count {len(df)} != frames x angle sets in the file")
    c.check(df["valid"].dtype == bool, "valid column is bool")
    c.check(list(dict.fromkeys(df["subject"])) == exp["subjects"], "subjects in file order")
    groups = {k: g for k, g in df.groupby(["subject", "trial", "joint", "angle_set"], sort=False)}
    c.check(set(groups) == set(exp["trials"]), f"tidy keys {sorted(groups)} != file's")
    for key, e in exp["trials"].items():
        g = groups.get(key)
        if g is None:
            continue
        n = len(e["time"])
        c.check(np.array_equal(g["frame"].to_numpy(), np.arange(n)), f"{key}: frame 0..{n - 1}")
        c.check(same(g["time"], e["time"]), f"{key}: time")
        c.check(np.array_equal(g["valid"].to_numpy(), e["valid"].astype(bool)), f"{key}: valid")
        c.check(np.array_equal(g["flags"].to_numpy(), e["flags"]), f"{key}: flags")
        c.check(set(g["side"]) == {e["side"]}, f"{key}: side")
        c.check(same(g[e["columns"]].to_numpy(), e["angles"]), f"{key}: angles")
        others = [x for x in df.attrs["angle_columns"] if x not in e["columns"]]
        c.check(not others or g[others].isna().all().all(), f"{key}: other sets' columns NaN")
        c.check(df.attrs["angle_sets"][key[0]][key[2]][key[3]]["columns"] == e["columns"],
                f"{key}: attrs columns")
    c.check(any((~e["valid"].astype(bool)).any() for e in exp["trials"].values()),
            "the test data has invalid frames (NaN markers of s02)")

    # the failed subject is skipped, and named
    c.check(df.attrs.get("failed_subjects") == {FAILED_SUBJECT: FAILED_ERROR},
            f"df.attrs failed_subjects: {df.attrs.get('failed_subjects')}")
    c.check(jk.list_subjects(merged) == exp["subjects"], "list_subjects skips the failed one")
    try:
        jk.load(merged, subjects=FAILED_SUBJECT)
        c.check(False, "load(subjects=<failed subject>) should raise KeyError")
    except KeyError as e:
        c.check(FAILED_ERROR in str(e), f"load(<failed subject>) quotes its error: {e}")

    # selections
    sel = jk.load(merged, subjects="s02", joints=["knee"], angle_sets="cardan_zyx")
    c.check(set(sel["subject"]) == {"s02"} and set(sel["joint"]) == {"knee"} and
            set(sel["angle_set"]) == {"cardan_zyx"} and len(sel) == 200,
            "load(subjects, joints, angle_sets) selects")
    sel = jk.load(merged, trials="hop_dynamic")
    c.check(set(sel["subject"]) == {"s01"} and set(sel["trial"]) == {"hop_dynamic"},
            "load(trials=) keeps only subjects with that trial")
    for kwargs in ({"subjects": "nobody"}, {"joints": "elbow"}, {"trials": ["nope"]}):
        try:
            jk.load(merged, **kwargs)
            c.check(False, f"load({kwargs}) should raise KeyError")
        except KeyError as e:
            c.check("not" in str(e), f"load({kwargs}) message: {e}")

    # static and calibration
    st = jk.load_static(merged)
    c.check(len(st) == len(exp["static"]), "load_static: one row per subject/joint/set")
    for (s, j, a), e in exp["static"].items():
        row = st[(st["subject"] == s) & (st["joint"] == j) & (st["angle_set"] == a)]
        c.check(len(row) == 1 and same(row[e["columns"]].to_numpy(), e["angles"]) and
                bool(row["valid"].iloc[0]) == bool(e["valid"][0]),
                f"load_static {s}/{j}/{a}")
    cal = jk.load_calibration(merged)
    c.check(list(cal) == exp["subjects"], "load_calibration subjects")
    for s, e in exp["calibration"].items():
        got = cal.get(s, {})
        for g, mats in e["segments"].items():
            for m, v in mats.items():
                c.check(same(got.get("segments", {}).get(g, {}).get(m), v),
                        f"load_calibration {s}/{g}/{m}")
        lm = got.get("landmarks")
        c.check(lm is not None and list(lm.index) == e["landmark_names"] and
                same(lm.to_numpy(), e["landmarks"]), f"load_calibration {s} landmarks")

    # format checks
    for name, attrs, ok, needle in (("bad_format.h5", {"format": "something-else"}, False,
                                     "jointkin-results"),
                                    ("major2.h5", {"format_version_major": np.int32(2)}, False,
                                     "version 2"),
                                    ("minor7.h5", {"format_version_minor": np.int32(7)}, True,
                                     "")):
        p = os.path.join(work, name)
        shutil.copy(merged, p)
        with h5py.File(p, "a") as f:
            for k, v in attrs.items():
                f.attrs[k] = v
        try:
            d = jk.load(p)
            c.check(ok and len(d) == len(df), f"{name}: should {'load' if ok else 'raise'}")
        except jk.FormatError as e:
            c.check(not ok and needle in str(e), f"{name}: FormatError message: {e}")

    # the command line
    r = run([sys.executable, os.path.join(scripts, "jointkin_load.py"), merged])
    c.check(r.returncode == 0 and all(s in r.stdout for s in exp["subjects"]) and
            f"{FAILED_SUBJECT}: FAILED" in r.stdout,
            f"jointkin_load.py summary: exit {r.returncode}\n{r.stdout}{r.stderr}")
    tidy_csv = os.path.join(work, "tidy.csv")
    r = run([sys.executable, os.path.join(scripts, "jointkin_load.py"), merged,
             "--csv", tidy_csv])
    back = pd.read_csv(tidy_csv, float_precision="round_trip") if r.returncode == 0 else None
    c.check(back is not None and back.shape == df.shape and
            same(back[df.attrs["angle_columns"]].to_numpy(),
                 df[df.attrs["angle_columns"]].to_numpy()), "jointkin_load.py --csv")
    r = run([sys.executable, os.path.join(scripts, "jointkin_load.py"),
             os.path.join(work, "bad_format.h5")])
    c.check(r.returncode == 1 and "jointkin-results" in r.stderr,
            f"jointkin_load.py on a bad file: exit {r.returncode}, {r.stderr.strip()}")
    return df


def check_plots(c, merged, exp, work, scripts):
    sys.path.insert(0, scripts)
    import plot_angles
    # time normalisation: a straight line stays exact; a gap stays a gap
    t = np.linspace(0.0, 2.0, 37)
    y = np.stack([3.0 * t, np.where((t > 0.9) & (t < 1.1), np.nan, t)], axis=1)
    norm = plot_angles.time_normalise(t, y)
    c.check(np.allclose(norm[:, 0], 3.0 * plot_angles.PERCENT / 50.0, atol=1e-12, rtol=0),
            "time_normalise: linear signal on 0..100 %")
    c.check(np.isnan(norm[50, 1]) and np.isfinite(norm[0, 1]) and np.isfinite(norm[100, 1]),
            "time_normalise: NaN gap stays NaN")

    out = os.path.join(work, "png")
    r = run([sys.executable, os.path.join(scripts, "plot_angles.py"), merged, "--out", out])
    c.check(r.returncode == 0, f"plot_angles.py exit {r.returncode}: {r.stderr}")
    want = set()
    for (s, t, j, a) in exp["trials"]:
        want.add(f"{plot_angles.safe(s)}_{j}_{a}.png")
        want.add(f"mean_{j}_{a}_{t}.png")
    got = set(os.listdir(out)) if os.path.isdir(out) else set()
    c.check(got == want, f"plot_angles PNGs: missing {sorted(want - got)}, "
                         f"unexpected {sorted(got - want)}")
    for name in sorted(got & want):
        with open(os.path.join(out, name), "rb") as fh:
            head = fh.read(8)
        size = os.path.getsize(os.path.join(out, name))
        c.check(head == PNG_SIGNATURE and size > 5000, f"{name}: a PNG ({size} bytes)")

    out2 = os.path.join(work, "png_knee")
    r = run([sys.executable, os.path.join(scripts, "plot_angles.py"), merged, "--out", out2,
             "--joint", "knee", "--angle-set", "grood_suntay"])
    got2 = set(os.listdir(out2)) if os.path.isdir(out2) else set()
    want2 = {n for n in want if "_knee_grood_suntay" in n}
    c.check(r.returncode == 0 and got2 == want2,
            f"plot_angles --joint knee --angle-set grood_suntay: {sorted(got2)}")
    r = run([sys.executable, os.path.join(scripts, "plot_angles.py"), merged, "--out", out2,
             "--joint", "elbow"])
    c.check(r.returncode == 1 and "elbow" in r.stderr, "plot_angles: unknown joint is an error")


def read_mot(path):
    with open(path) as fh:
        lines = fh.read().split("\n")
    end = lines.index("endheader")
    header = dict(line.split("=", 1) for line in lines[1:end] if "=" in line)
    table = pd.read_csv(path, sep="\t", skiprows=end + 1, float_precision="round_trip")
    return lines[0], header, table


def check_exports(c, merged, exp, work, scripts):
    for s in exp["subjects"]:
        for t in exp["order"][s]:
            mot = os.path.join(work, "export", f"{s}_{t}.mot")
            csv = os.path.join(work, "export", f"{s}_{t}.csv")
            os.makedirs(os.path.dirname(mot), exist_ok=True)
            r = run([sys.executable, os.path.join(scripts, "export_trial.py"), merged,
                     "--subject", s, "--trial", t, "--mot", mot, "--csv", csv])
            if not c.check(r.returncode == 0, f"export_trial {s}/{t}: {r.stderr}"):
                continue
            columns, values, time = ["time"], [], None
            for j in exp["order"][(s, t)]:
                sets = exp["sets"][(s, t, j)]
                for a in sets:
                    e = exp["trials"][(s, t, j, a)]
                    time = e["time"]
                    for k, col in enumerate(e["columns"]):
                        columns.append(f"{j}_{a}_{col}" if len(sets) > 1 else f"{j}_{col}")
                        values.append(e["angles"][:, k])
            want = np.column_stack([time] + values)
            name, header, table = read_mot(mot)
            c.check(name == f"{s}_{t}" and header.get("version") == "1" and
                    header.get("nRows") == str(len(time)) and
                    header.get("nColumns") == str(len(columns)) and
                    header.get("inDegrees") == ("yes" if exp["angle_unit"] == "deg" else "no"),
                    f"{mot}: header {name} {header}")
            c.check(list(table.columns) == columns, f"{mot}: columns {list(table.columns)}")
            c.check(same(table.to_numpy(), want), f"{mot}: values equal the datasets")
            back = pd.read_csv(csv, float_precision="round_trip")
            c.check(list(back.columns) == columns, f"{csv}: columns {list(back.columns)}")
            c.check(same(back.to_numpy(), want), f"{csv}: values equal the datasets")
            if np.isnan(want).any():
                with open(mot) as fh:
                    mot_text = fh.read()
                with open(csv) as fh:
                    csv_text = fh.read()
                c.check("\tNaN" in mot_text and "\tnan" not in mot_text,
                        f"{mot}: NaN written as NaN")
                c.check("NaN" not in csv_text and ",," in csv_text, f"{csv}: NaN written empty")
    r = run([sys.executable, os.path.join(scripts, "export_trial.py"), merged, "--subject", "s01",
             "--trial", "nope", "--csv", os.path.join(work, "export", "x.csv")])
    c.check(r.returncode == 1 and "nope" in r.stderr, "export_trial: unknown trial is an error")
    r = run([sys.executable, os.path.join(scripts, "export_trial.py"), merged, "--subject",
             FAILED_SUBJECT, "--trial", "jump_dynamic", "--csv", os.path.join(work, "x.csv")])
    c.check(r.returncode == 1 and FAILED_ERROR in r.stderr,
            f"export_trial: a failed subject is an error quoting it: {r.stderr.strip()}")


def parse_dump(path):
    nums, strs = {}, {}
    with open(path) as fh:
        for line in fh.read().split("\n"):
            if not line:
                continue
            parts = line.split("\t")
            if parts[0] == "N":
                rows, cols = int(parts[2]), int(parts[3])
                v = np.array([float(x) for x in parts[4:]], dtype=float)
                nums[parts[1]] = v.reshape(rows, cols)
            elif parts[0] == "S":
                strs[parts[1]] = parts[2:]
    return nums, strs


def octave_eval(octave, code, env=None):
    return run([octave, "--no-gui", "--quiet", "--no-init-file", "--no-history", "--eval", code],
               timeout=600, env=env)


def check_octave(c, merged, exp, work, scripts):
    octave = shutil.which("octave") or shutil.which("octave-cli")
    if not c.check(octave is not None,
                   "Octave is required for the MATLAB/Octave loader check but `octave` is not "
                   "on PATH: install it (Debian: apt-get install -y --no-install-recommends "
                   "octave; the Octave reader also needs h5dump from hdf5-tools)"):
        return
    with open(os.path.join(work, "dump_octave.m"), "w") as fh:
        fh.write(OCTAVE_DUMP)
    r = octave_eval(octave, "printf('%d', exist('h5read'));")
    c.check(r.returncode == 0, f"octave runs: {r.stderr}")
    native_h5read = r.stdout.strip() not in ("", "0")
    print(f"test_loaders: Octave {'has' if native_h5read else 'has no'} h5read; "
          f"{'its own' if native_h5read else 'the load -hdf5 + h5dump'} reader is checked")
    out = os.path.join(work, "octave_dump.txt")
    r = octave_eval(octave, f"addpath('{scripts}'); addpath('{work}'); "
                            f"dump_octave('{merged}', '{out}');")
    if c.check(r.returncode == 0 and os.path.exists(out),
               f"octave jointkin_load failed (exit {r.returncode}):\n{r.stdout}\n{r.stderr}"):
        compare_dump(c, out, exp, "octave")

    # the MATLAB branch, through stand-ins for h5info/h5read/h5readatt
    api = os.path.join(work, "matlab_api")
    os.makedirs(api, exist_ok=True)
    for name, body in MATLAB_API.items():
        with open(os.path.join(api, name), "w") as fh:
            fh.write(body)
    out = os.path.join(work, "octave_dump_matlab_api.txt")
    env = dict(os.environ, JK_MOCK_PYTHON=sys.executable)
    r = octave_eval(octave, f"addpath('{scripts}'); addpath('{work}'); addpath('{api}'); "
                            f"dump_octave('{merged}', '{out}');", env=env)
    if c.check(r.returncode == 0 and os.path.exists(out),
               f"jointkin_load through the MATLAB API stand-ins failed (exit {r.returncode}):"
               f"\n{r.stdout}\n{r.stderr}"):
        compare_dump(c, out, exp, "matlab-api")

    # a file of another format is an error naming the expected format
    r = octave_eval(octave, f"addpath('{scripts}'); "
                            f"jointkin_load('{os.path.join(work, 'bad_format.h5')}');")
    c.check(r.returncode != 0 and "jointkin-results" in r.stderr,
            f"octave jointkin_load on a bad file: exit {r.returncode}: {r.stderr.strip()}")


def compare_dump(c, out, exp, what):
    nums, strs = parse_dump(out)
    want_n, want_s = {}, {}
    want_s["info|format_version"] = ["1.3"]
    want_s["info|angle_unit"] = [exp["angle_unit"]]
    want_s["info|subjects"] = exp["subjects"]
    want_s["info|failed_subjects"] = [FAILED_SUBJECT]
    want_s["info|failed_errors"] = [FAILED_ERROR]
    for s in exp["subjects"]:
        want_s[f"{s}|info|name"] = [s]
        want_s[f"{s}|trials"] = exp["order"][s]
        cal = exp["calibration"][s]
        for g, mats in cal["segments"].items():
            for m, v in mats.items():
                want_n[f"{s}|cal|{g}|{m}"] = v
        want_n[f"{s}|cal|landmarks"] = cal["landmarks"]
        want_s[f"{s}|cal|landmark_names"] = cal["landmark_names"]
    for (s, t, j, a), e in list(exp["trials"].items()) + \
            [((s, "static", j, a), e) for (s, j, a), e in exp["static"].items()]:
        key = f"{s}|{t}|{j}"
        want_s[f"{key}|side"] = [e["side"]]
        want_s[f"{key}|angle_sets"] = e["sets"]
        want_n[f"{key}|{a}"] = e["angles"]
        want_s[f"{key}|{a}|columns"] = e["columns"]
        want_s[f"{key}|{a}|units"] = [e["units"]]
        want_n[f"{key}|valid"] = e["valid"].reshape(-1, 1).astype(float)
        want_n[f"{key}|flags"] = e["flags"].reshape(-1, 1).astype(float)
        if t != "static":
            want_n[f"{key}|time"] = e["time"].reshape(-1, 1)
    c.check(set(nums) == set(want_n), f"{what} arrays: missing {sorted(set(want_n) - set(nums))}, "
                                      f"unexpected {sorted(set(nums) - set(want_n))}")
    c.check(set(strs) == set(want_s), f"{what} strings: missing {sorted(set(want_s) - set(strs))},"
                                      f" unexpected {sorted(set(strs) - set(want_s))}")
    for key, want in want_n.items():
        got = nums.get(key)
        ok = got is not None and got.shape == want.shape and \
            np.array_equal(np.isnan(got), np.isnan(want)) and \
            np.all(np.abs(np.nan_to_num(got) - np.nan_to_num(want)) <= OCTAVE_TOL)
        c.check(ok, f"{what} {key}: shape {None if got is None else got.shape} vs {want.shape}"
                    f"{'' if got is None or got.shape != want.shape else ', values differ'}")
    for key, want in want_s.items():
        c.check(strs.get(key) == list(want), f"{what} {key}: {strs.get(key)} != {want}")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--cli", required=True)
    p.add_argument("--source", required=True)
    p.add_argument("--work", required=True)
    args = p.parse_args()
    scripts = os.path.join(os.path.abspath(args.source), "scripts", "analysis")
    work = os.path.abspath(args.work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    c = Checks()
    try:
        sys.path.insert(0, scripts)
        import jointkin_load as jk
        files = make_inputs(args, work)
        merged = os.path.join(work, "merged.h5")
        merge(files, merged)
        exp = expected(merged)
        check_python_loader(c, jk, merged, exp, work, scripts)
        check_plots(c, merged, exp, work, scripts)
        check_exports(c, merged, exp, work, scripts)
        check_octave(c, merged, exp, work, scripts)
    except Exception as e:  # a crash is a failure with its message, not a traceback only
        import traceback
        traceback.print_exc()
        c.failures.append(f"{type(e).__name__}: {e}")
    passed = c.count - len(c.failures)
    if c.failures:
        print(f"test_loaders: {len(c.failures)} failure(s):", file=sys.stderr)
        for f in c.failures:
            print(f"  - {f.splitlines()[0]}", file=sys.stderr)
        return 1
    print(f"test_loaders: all {passed} checks passed ({len(SUBJECTS)} subjects, "
          f"Octave and Python loaders, plots, exports) in {work}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
