#!/usr/bin/python3
"""The C++ CLI against the independent numpy reference and the generator's truth.

    check_against_numpy.py --cli PATH_TO_jointkin --source REPO --work WORKDIR

1. REPO/scripts/reference/make_example_trial.py writes a perturbed anatomy (--anatomy-seed 7)
   and a 300-frame jump into WORKDIR, with its truth csv.
2. NaN goes into a few marker samples of the dynamic trial (T1 frames 10-12,
   S3 frame 50), rewritten with scipy.io.savemat.
3. `jointkin run --model REPO/models/knee_right.xml ...` writes WORKDIR/cli.h5;
   REPO/scripts/reference/jointkin_numpy.py writes WORKDIR/numpy.h5 from the same inputs.
4. With h5py: angles (both sets) within 1e-9 deg where valid and NaN at the same
   frames, which must be exactly the frames with a NaN marker; valid and flags
   equal; per-frame X_GcsAcs and the calibration poses within 1e-12; angles within 1e-9 deg of
   the truth csv; root attributes and the angle datasets' attributes.
Exit 0 on success, 1 with a message at the first failure. Standard library +
numpy, scipy, h5py only.
"""
import argparse
import os
import subprocess
import sys

import numpy as np

ANGLE_TOL_DEG = 1e-9   # two double-precision implementations of the same formulas
POSE_TOL = 1e-12       # metres (positions) and unitless (rotation elements)
TRUTH_TOL_DEG = 1e-9   # truth is built from the angles, so only round-off separates them
SUBJECT = "s07"
TRIAL = "jump_dynamic"
FRAMES = 300
ANATOMY_SEED = 7
NAN_SAMPLES = {"T1": [10, 11, 12], "S3": [50]}  # marker -> frames set to NaN
ANGLE_SETS = {  # name -> (sequence, truth column prefix)
    "grood_suntay": "XYZ",
    "cardan_zyx": "ZYX",
}
COLUMNS = ["flexion", "adduction", "internal_rotation"]
ANGLE_ATTRS = ("units", "sequence", "rotation_type", "columns")


class CheckFailed(Exception):
    pass


def fail(message):
    raise CheckFailed(message)


def as_str(value):
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.ndarray) and value.shape == ():
        return as_str(value[()])
    return str(value)


def as_str_list(value):
    return [as_str(v) for v in np.atleast_1d(value)]


def run(cmd, what):
    print("+ " + " ".join(cmd), flush=True)
    try:
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    except OSError as exc:
        fail("%s could not be started: %s" % (what, exc))
    if proc.returncode != 0:
        fail("%s exited with status %d\n--- stdout\n%s--- stderr\n%s"
             % (what, proc.returncode, proc.stdout, proc.stderr))
    return proc


def insert_nans(path):
    import scipy.io
    raw = scipy.io.loadmat(path)
    out = {k: v for k, v in raw.items() if not k.startswith("__")}
    out["units"] = "".join(np.asarray(raw["units"]).ravel().tolist())
    for marker, frames in NAN_SAMPLES.items():
        out[marker] = np.array(out[marker], dtype=float)
        out[marker][frames, :] = np.nan  # a missing sample is NaN in x, y and z
    scipy.io.savemat(path, out, format="5")
    return sorted({f for frames in NAN_SAMPLES.values() for f in frames})


def get(f, path, label):
    if path not in f:
        fail("%s: missing %s" % (label, path))
    return f[path]


def compare_arrays(a, b, tol, what):
    """Same shape, NaN at the same places, max |a - b| <= tol elsewhere. Returns max error."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        fail("%s: shape %s (cli) vs %s (numpy)" % (what, a.shape, b.shape))
    na, nb = np.isnan(a), np.isnan(b)
    if not np.array_equal(na, nb):
        idx = np.argwhere(na != nb)[:5].tolist()
        fail("%s: NaN at different places (first indices %s)" % (what, idx))
    err = float(np.max(np.abs(a[~na] - b[~na]))) if (~na).any() else 0.0
    if not err <= tol:
        k = np.unravel_index(np.nanargmax(np.where(na, -1.0, np.abs(a - b))), a.shape)
        fail("%s: max |cli - numpy| = %.3g > %.3g at index %s (cli %r, numpy %r)"
             % (what, err, tol, tuple(int(i) for i in k), a[k], b[k]))
    return err


def check_angle_attrs(d, name, label):
    for key in ANGLE_ATTRS:
        if key not in d.attrs:
            fail("%s: %s lacks attribute '%s'" % (label, d.name, key))
    if as_str(d.attrs["units"]) != "deg":
        fail("%s: %s units = %r, expected 'deg'" % (label, d.name, as_str(d.attrs["units"])))
    if as_str(d.attrs["sequence"]).upper() != ANGLE_SETS[name]:
        fail("%s: %s sequence = %r, expected %r"
             % (label, d.name, as_str(d.attrs["sequence"]), ANGLE_SETS[name]))
    if as_str(d.attrs["rotation_type"]) != "body-fixed":
        fail("%s: %s rotation_type = %r, expected 'body-fixed'"
             % (label, d.name, as_str(d.attrs["rotation_type"])))
    if as_str_list(d.attrs["columns"]) != COLUMNS:
        fail("%s: %s columns = %r, expected %r"
             % (label, d.name, as_str_list(d.attrs["columns"]), COLUMNS))


def check_files(cli_path, numpy_path, truth_path, nan_frames):
    import h5py
    errors = {}
    truth = np.genfromtxt(truth_path, delimiter=",", names=True)
    with h5py.File(cli_path, "r") as c, h5py.File(numpy_path, "r") as n:
        if as_str(c.attrs.get("format", "")) != "jointkin-results":
            fail("cli.h5: root attribute format = %r, expected 'jointkin-results'"
                 % c.attrs.get("format"))
        if "format_version_major" not in c.attrs or int(c.attrs["format_version_major"]) != 1:
            fail("cli.h5: root attribute format_version_major = %r, expected 1"
                 % c.attrs.get("format_version_major"))
        subj = "subjects/%s" % SUBJECT
        trial = "%s/trials/%s" % (subj, TRIAL)
        cj, nj = get(c, trial + "/joints/knee", "cli.h5"), get(n, trial + "/joints/knee", "numpy.h5")

        # Segments by role (the model names them; numpy calls them thigh/shank).
        roles = {}
        for role in ("proximal", "distal"):
            if role not in cj.attrs:
                fail("cli.h5: %s lacks attribute '%s'" % (cj.name, role))
            roles[role] = (as_str(cj.attrs[role]), as_str(nj.attrs[role]))

        # time
        t_c = get(c, trial + "/time", "cli.h5")[()]
        t_n = get(n, trial + "/time", "numpy.h5")[()]
        errors["time [s]"] = compare_arrays(np.ravel(t_c), np.ravel(t_n), 1e-12, "time")
        frames = t_n.size

        # Angles: cli vs numpy, NaN frames, truth.
        for name in ANGLE_SETS:
            dc = get(cj, name, "cli.h5")
            check_angle_attrs(dc, name, "cli.h5")
            a_c, a_n = dc[()], nj[name][()]
            errors["%s vs numpy [deg]" % name] = compare_arrays(a_c, a_n, ANGLE_TOL_DEG,
                                                                dc.name)
            nan_rows = sorted(np.flatnonzero(np.any(np.isnan(a_c), axis=1)).tolist())
            if nan_rows != nan_frames:
                fail("cli.h5: %s is NaN at frames %s, the NaN markers are at frames %s"
                     % (dc.name, nan_rows, nan_frames))
            if np.any(np.isnan(a_c[~np.all(np.isnan(a_c), axis=1)])):
                fail("cli.h5: %s has frames with some but not all angles NaN" % dc.name)
            ok = ~np.isnan(a_c[:, 0])
            want = np.column_stack([truth["%s_%s_deg" % (name, col)] for col in COLUMNS])
            if want.shape != a_c.shape:
                fail("truth csv has %d frames, cli.h5 %s has %d" % (len(want), name, len(a_c)))
            err = float(np.max(np.abs(a_c[ok] - want[ok])))
            if not err <= TRUTH_TOL_DEG:
                k = int(np.argmax(np.where(ok[:, None], np.abs(a_c - want), -1)) // 3)
                fail("cli.h5: %s differs from the truth by %.3g deg > %.3g at frame %d: cli %s, "
                     "truth %s" % (name, err, TRUTH_TOL_DEG, k, a_c[k].tolist(), want[k].tolist()))
            errors["%s vs truth [deg]" % name] = err
            errors["%s numpy vs truth [deg]" % name] = float(
                np.max(np.abs(a_n[ok] - want[ok])))

            # Static posture angles.
            sp = "%s/static/joints/knee/%s" % (subj, name)
            sc = get(c, sp, "cli.h5")
            check_angle_attrs(sc, name, "cli.h5")
            errors["static %s [deg]" % name] = compare_arrays(
                np.reshape(sc[()], (-1, 3)), np.reshape(n[sp][()], (-1, 3)), ANGLE_TOL_DEG, sc.name)

        # valid and flags
        v_c = np.asarray(get(cj, "valid", "cli.h5")[()]).astype(np.int64)
        v_n = np.asarray(nj["valid"][()]).astype(np.int64)
        if not np.array_equal(v_c, v_n):
            fail("cli.h5: joints/knee/valid differs from numpy at frames %s"
                 % np.flatnonzero(v_c != v_n)[:10].tolist())
        if sorted(np.flatnonzero(v_c == 0).tolist()) != nan_frames:
            fail("cli.h5: joints/knee/valid is 0 at frames %s, expected %s"
                 % (np.flatnonzero(v_c == 0).tolist(), nan_frames))
        f_c = np.asarray(get(cj, "flags", "cli.h5")[()]).astype(np.int64)
        f_n = np.asarray(nj["flags"][()]).astype(np.int64)
        if not np.array_equal(f_c, f_n):
            k = np.flatnonzero(f_c != f_n)[:10]
            fail("cli.h5: joints/knee/flags differ from numpy at frames %s: cli %s numpy %s"
                 % (k.tolist(), f_c[k].tolist(), f_n[k].tolist()))

        # Segments: per-frame poses and flags, calibration.
        for role, (seg_c, seg_n) in roles.items():
            sc_path, sn_path = trial + "/segments/" + seg_c, trial + "/segments/" + seg_n
            for key in ("X_GcsAcs",):
                xc = get(c, "%s/%s" % (sc_path, key), "cli.h5")[()]
                xn = get(n, "%s/%s" % (sn_path, key), "numpy.h5")[()]
                if xc.shape != (frames, 4, 4):
                    fail("cli.h5: %s/%s has shape %s, expected %s"
                         % (sc_path, key, xc.shape, (frames, 4, 4)))
                errors["%s %s" % (seg_c, key)] = compare_arrays(xc, xn, POSE_TOL,
                                                               "%s/%s" % (sc_path, key))
            fl_c = np.asarray(get(c, sc_path + "/flags", "cli.h5")[()]).astype(np.int64)
            fl_n = np.asarray(n[sn_path + "/flags"][()]).astype(np.int64)
            if not np.array_equal(fl_c, fl_n):
                k = np.flatnonzero(fl_c != fl_n)[:10]
                fail("cli.h5: %s/flags differ from numpy at frames %s: cli %s numpy %s"
                     % (sc_path, k.tolist(), fl_c[k].tolist(), fl_n[k].tolist()))
            for key in ("X_LcsAcs", "X_GcsLcs", "X_GcsAcs"):
                p_c = "%s/calibration/%s/%s" % (subj, seg_c, key)
                p_n = "%s/calibration/%s/%s" % (subj, seg_n, key)
                errors["calibration %s %s" % (seg_c, key)] = compare_arrays(
                    get(c, p_c, "cli.h5")[()], get(n, p_n, "numpy.h5")[()], POSE_TOL, p_c)
    return errors


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cli", required=True, help="path to the jointkin executable")
    ap.add_argument("--source", required=True, help="the repository (scripts/, models/)")
    ap.add_argument("--work", required=True, help="directory for every file this check writes")
    args = ap.parse_args(argv)
    source, work = os.path.abspath(args.source), os.path.abspath(args.work)
    python = sys.executable or "/usr/bin/python3"
    try:
        if not os.path.isfile(args.cli) or not os.access(args.cli, os.X_OK):
            fail("--cli %s is not an executable file" % args.cli)
        model = os.path.join(source, "models", "knee_right.xml")
        if not os.path.isfile(model):
            fail("model %s not found" % model)
        os.makedirs(work, exist_ok=True)
        for stale in ("cli.h5", "numpy.h5"):
            if os.path.exists(os.path.join(work, stale)):
                os.remove(os.path.join(work, stale))
        run([python, os.path.join(source, "scripts", "reference", "make_example_trial.py"), "--out", work,
             "--anatomy-seed", str(ANATOMY_SEED), "--frames", str(FRAMES)], "make_example_trial.py")
        static = os.path.join(work, "static_trial.mat")
        dynamic = os.path.join(work, TRIAL + ".mat")
        nan_frames = insert_nans(dynamic)
        cli_out, numpy_out = os.path.join(work, "cli.h5"), os.path.join(work, "numpy.h5")
        run([args.cli, "run", "--poses", "--model", model, "--static", static, "--trial", dynamic,
             "--subject", SUBJECT, "--out", cli_out], "the C++ CLI")
        if not os.path.isfile(cli_out):
            fail("the C++ CLI exited 0 but wrote no %s" % cli_out)
        run([python, os.path.join(source, "scripts", "reference", "jointkin_numpy.py"), "--static", static,
             "--trial", dynamic, "--subject", SUBJECT, "--out", numpy_out,
             "--model-file", model], "jointkin_numpy.py")
        errors = check_files(cli_out, numpy_out, os.path.join(work, "jump_truth.csv"),
                             nan_frames)
    except CheckFailed as exc:
        print("FAIL: %s" % exc, file=sys.stderr)
        return 1
    print("check_against_numpy: OK (%d frames, NaN frames %s). Max errors:" % (FRAMES, nan_frames))
    width = max(len(k) for k in errors)
    for key, err in errors.items():
        print("  %-*s %.3g" % (width, key, err))
    return 0


if __name__ == "__main__":
    sys.exit(main())
