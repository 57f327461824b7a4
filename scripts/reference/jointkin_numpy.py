#!/usr/bin/python3
"""Independent numpy reference of a whole jointkin run (knee, right leg).

    jointkin_numpy.py --static S.mat --trial D.mat [--subject ID] --out OUT.h5 [--timing]
                      [--poses | --no-poses]

Reads the static and one dynamic trial (MATLAB .mat, markers as N x 3 doubles,
`units` = 'mm' | 'cm' | 'm', `time` in seconds), converts to metres once,
calibrates thigh and shank, computes every frame's poses and both angle sets
and writes the layout of docs/hdf5-layout.md (version 1.0) with h5py: the same
datasets as `jointkin run`, with the per-frame segment poses (--poses, the default)
or without them (--no-poses: time, per joint the angle sets, valid and flags, per
segment flags). open_results and write_subject put several subjects into one file
(scripts/bench_batch.py).

The model is hard-coded here (KNEE_RIGHT below), written from the
description of models/knee_right.xml rather than parsed from it, so this is
a second, independent implementation of the same math:
  Lcs (technical frame), the source document's rule: origin O, x = unit(A - O),
      y = unit((P - O) x x), z = unit(x x y); thigh O,A,P = T2,T1,T3, shank S2,S1,S3.
  Landmarks: KJC = mid(LAT_KNEE, MED_KNEE), AJC = mid(LAT_ANKLE, MED_ANKLE).
  Acs: origin KJC; thigh z along ASIS - KJC, shank z along KJC - AJC; x from
      LAT_KNEE - MED_KNEE orthogonalised (y = unit(z x x_raw), x = y x z).
  Calibration X_LcsAcs = ~X_GcsLcs * X_GcsAcs (static posture).
  Every frame X_GcsAcs = X_GcsLcs * X_LcsAcs; knee X_ProxDist = ~X_GcsThighAcs * X_GcsShankAcs.
  grood_suntay: body-fixed XYZ, R = Rx(a) Ry(b) Rz(c); clinical [-a, b, c].
  cardan_zyx:   body-fixed ZYX, R = Rz(psi) Ry(theta) Rx(phi); clinical [-phi, theta, psi].
Notation (X_GcsLcs = pose of Lcs in the lab, ...): docs/notation.md.

Every per-frame function works on whole arrays (leading axis = frames); there
is no Python loop over frames. Frames with a NaN marker get NaN poses, NaN
angles and flags, never invented numbers.
"""
import argparse
import datetime
import hashlib
import os
import sys
import time

import numpy as np

FORMAT_VERSION = (1, 0)
PROGRAM_VERSION = "0.1.0"
METRES_PER_UNIT = {"mm": 0.001, "cm": 0.01, "m": 1.0}
MIN_EDGE_M = 1e-9  # shorter cluster edges are degenerate (as jointkin's frames.cpp)

# Segment flags (docs/hdf5-layout.md).
SEGMENT_MISSING_MARKER = 1
SEGMENT_DEGENERATE = 2
# Joint flags.
JOINT_PROXIMAL_INVALID = 1
JOINT_DISTAL_INVALID = 2
JOINT_GIMBAL_BIT0 = 2  # 4 << k = 1 << (2 + k): angle set k within its gimbal margin

KNEE_RIGHT = {
    "name": "knee_right",
    "landmarks": [("KJC", ("LAT_KNEE", "MED_KNEE")), ("AJC", ("LAT_ANKLE", "MED_ANKLE"))],
    "segments": [
        {"name": "thigh", "cluster": ("T2", "T1", "T3"),  # origin, x-axis, plane marker
         "origin": "KJC", "primary": ("z", "KJC", "ASIS"), "secondary": ("x", "MED_KNEE", "LAT_KNEE")},
        {"name": "shank", "cluster": ("S2", "S1", "S3"),
         "origin": "KJC", "primary": ("z", "AJC", "KJC"), "secondary": ("x", "MED_KNEE", "LAT_KNEE")},
    ],
    "min_cluster_angle_deg": 1.0,
    "joints": [
        {"name": "knee", "proximal": "thigh", "distal": "shank", "side": "right",
         "angle_sets": [
             {"name": "grood_suntay", "sequence": "XYZ", "rotation_type": "body-fixed",
              "columns": ["flexion", "adduction", "internal_rotation"],
              "sequence_rotation": [1, 2, 3], "signs": [-1.0, 1.0, 1.0], "offsets": [0.0, 0.0, 0.0],
              "positive": ["knee flexed", "knee adducted (varus)", "tibia internally rotated"],
              "gimbal_margin_deg": 1.0},
             {"name": "cardan_zyx", "sequence": "ZYX", "rotation_type": "body-fixed",
              "columns": ["flexion", "adduction", "internal_rotation"],
              "sequence_rotation": [3, 2, 1], "signs": [-1.0, 1.0, 1.0], "offsets": [0.0, 0.0, 0.0],
              "positive": ["knee flexed", "knee adducted (varus)", "tibia internally rotated"],
              "gimbal_margin_deg": 1.0},
         ]},
    ],
}
AXIS_INDEX = {"x": 0, "y": 1, "z": 2}
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


class InputError(Exception):
    """A bad input file (named in the message)."""


# ---------------------------------------------------------------- input
def load_mat_trial(path):
    """Markers of a .mat trial in metres: dict with 'markers' {name: (N,3)}, 'time' (N,),
    'unit' (the file's), 'frames'. Raises InputError naming the file."""
    import scipy.io
    try:
        raw = scipy.io.loadmat(path)
    except Exception as exc:  # noqa: BLE001 - any reader failure is a bad file
        raise InputError("%s: cannot read as a MATLAB .mat file: %s" % (path, exc))
    if "units" not in raw:
        raise InputError("%s: no `units` variable (mm, cm or m)" % path)
    unit = "".join(np.asarray(raw["units"]).ravel().tolist()).strip()
    if unit not in METRES_PER_UNIT:
        raise InputError("%s: unknown length unit '%s' (expected mm, cm or m)" % (path, unit))
    scale = METRES_PER_UNIT[unit]
    markers = {}
    for name, value in raw.items():
        if name.startswith("__") or name in ("time", "units", "rate"):
            continue
        value = np.asarray(value, dtype=float)
        if value.ndim != 2 or value.shape[1] != 3:
            raise InputError("%s: variable %s is not an N x 3 marker matrix" % (path, name))
        markers[name] = np.ascontiguousarray(value) * scale
    frames = {v.shape[0] for v in markers.values()}
    if len(frames) != 1:
        raise InputError("%s: markers disagree on the frame count %s" % (path, sorted(frames)))
    n = frames.pop()
    t = np.asarray(raw["time"], dtype=float).ravel() if "time" in raw else np.zeros(1)
    if t.size != n:
        raise InputError("%s: time has %d samples, markers %d frames" % (path, t.size, n))
    return {"path": path, "markers": markers, "time": t, "unit": unit, "frames": n}


def calc_static_mean(trial, names):
    """One-frame static posture: NaN-aware mean of every marker over frames (metres).
    Raises InputError if a needed marker is absent or missing in every frame."""
    absent = [nm for nm in names if nm not in trial["markers"]]
    if absent:
        raise InputError("%s: static trial lacks markers %s" % (trial["path"], ", ".join(absent)))
    out = {}
    with np.errstate(all="ignore"):
        for nm in names:
            m = trial["markers"][nm]
            ok = np.all(np.isfinite(m), axis=1)
            if not ok.any():
                raise InputError("%s: marker %s is missing (NaN) in the static trial"
                                 % (trial["path"], nm))
            out[nm] = m[ok].mean(axis=0)
    return out


# ---------------------------------------------------------------- frame math
def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def make_transforms(R, p):
    """(..., 4, 4) homogeneous transforms [R p; 0 0 0 1] from R (...,3,3) and p (...,3)."""
    X = np.zeros(R.shape[:-2] + (4, 4))
    X[..., :3, :3] = R
    X[..., :3, 3] = p
    X[..., 3, 3] = 1.0
    return X


def invert_transforms(X):
    """~X for rigid transforms: [R^T, -R^T p; 0 1]."""
    Rt = np.swapaxes(X[..., :3, :3], -1, -2)
    return make_transforms(Rt, -np.einsum("...ij,...j->...i", Rt, X[..., :3, 3]))


def calc_three_marker_frames(p_origin, p_axis, p_plane, min_angle_rad):
    """X_GcsLcs (N,4,4) and flags (N,) uint8 from three (N,3) marker arrays (the source
    document's rule). Flag 1: a marker is NaN; 2: an edge shorter than 1e-9 m or the
    angle at the origin within min_angle_rad of 0 or pi. Flagged frames are all NaN."""
    p_origin, p_axis, p_plane = (np.atleast_2d(a) for a in (p_origin, p_axis, p_plane))
    with np.errstate(all="ignore"):
        u = p_axis - p_origin
        w = p_plane - p_origin
        lu = np.linalg.norm(u, axis=-1)
        lw = np.linalg.norm(w, axis=-1)
        x = u / lu[:, None]
        c = np.cross(w, x)
        lc = np.linalg.norm(c, axis=-1)
        y = c / lc[:, None]
        z = unit(np.cross(x, y))
    missing = ~np.all(np.isfinite(np.concatenate([p_origin, p_axis, p_plane], axis=1)), axis=1)
    good = (lu >= MIN_EDGE_M) & (lw >= MIN_EDGE_M) & (lc >= lw * np.sin(min_angle_rad))
    flags = np.where(missing, SEGMENT_MISSING_MARKER,
                     np.where(good, 0, SEGMENT_DEGENERATE)).astype(np.uint8)
    X = make_transforms(np.stack([x, y, z], axis=-1), p_origin)
    X[flags != 0] = np.nan
    return X, flags


def calc_rotation_from_two_axes(primary, d_primary, secondary, d_secondary):
    """R (...,3,3): axis `primary` exactly along d_primary, `secondary` in the plane of
    the two directions on d_secondary's side, third axis completing a right-handed set."""
    p, s = AXIS_INDEX[primary], AXIS_INDEX[secondary]
    t = 3 - p - s
    e_p = unit(d_primary)
    cyclic = (p + 1) % 3 == s  # then e_t = e_p x e_s
    e_t = unit(np.cross(e_p, d_secondary) if cyclic else np.cross(d_secondary, e_p))
    e_s = unit(np.cross(e_t, e_p) if cyclic else np.cross(e_p, e_t))
    cols = [None] * 3
    cols[p], cols[s], cols[t] = e_p, e_s, e_t
    return np.stack(cols, axis=-1)


def calc_sequence_angles(R, sequence):
    """Raw body-fixed angles (q1, q2, q3), radians, shape (...,3), of R (...,3,3).
    XYZ: R = Rx(q1) Ry(q2) Rz(q3); ZYX: R = Rz(q1) Ry(q2) Rx(q3) (source document)."""
    r = lambda i, j: R[..., i - 1, j - 1]  # noqa: E731 - 1-based like the document
    if sequence == "XYZ":
        beta = np.arctan2(r(1, 3), np.sqrt(r(1, 1) ** 2 + r(1, 2) ** 2))
        alpha = np.arctan2(-r(2, 3), r(3, 3))
        gamma = np.arctan2(-r(1, 2), r(1, 1))
        return np.stack([alpha, beta, gamma], axis=-1)
    if sequence == "ZYX":
        phi = np.arctan2(r(3, 2), r(3, 3))
        theta = np.arctan2(-r(3, 1), np.sqrt(r(1, 1) ** 2 + r(2, 1) ** 2))
        psi = np.arctan2(r(2, 1), r(1, 1))
        return np.stack([psi, theta, phi], axis=-1)
    raise ValueError("sequence %s not implemented in the numpy reference" % sequence)


def calc_clinical_angles_deg(q_rad, angle_set):
    """Clinical columns: sign * q[sequence_rotation - 1] + offset, degrees."""
    idx = np.asarray(angle_set["sequence_rotation"]) - 1
    return (np.degrees(q_rad[..., idx]) * np.asarray(angle_set["signs"])
            + np.asarray(angle_set["offsets"]))


def is_near_gimbal_lock(q_rad, margin_rad):
    """Cardan sequences: middle angle within margin of +-pi/2."""
    with np.errstate(invalid="ignore"):
        return np.abs(q_rad[..., 1]) >= np.pi / 2 - margin_rad


# ---------------------------------------------------------------- the run
def model_marker_names(model):
    dyn = [m for seg in model["segments"] for m in seg["cluster"]]
    lm = {name for name, _ in model["landmarks"]}
    static = list(dyn)
    for _, pts in model["landmarks"]:
        static += [p for p in pts if p not in lm]
    for seg in model["segments"]:
        for item in (seg["primary"][1:], seg["secondary"][1:], (seg["origin"],)):
            static += [p for p in item if p not in lm]
    return list(dict.fromkeys(dyn)), list(dict.fromkeys(static))


def calc_landmarks(points, model):
    """Every landmark (midpoints, metres, Gcs) added to a copy of `points`."""
    pts = dict(points)
    for name, parts in model["landmarks"]:
        pts[name] = np.mean([pts[p] for p in parts], axis=0)
    return pts


def calc_joint_angles(R_ProxDist, joint):
    """Per angle set: clinical angles (N,3) in degrees and gimbal flags (N,) bool."""
    out = {}
    for k, aset in enumerate(joint["angle_sets"]):
        q = calc_sequence_angles(R_ProxDist, aset["sequence"])
        out[aset["name"]] = (calc_clinical_angles_deg(q, aset),
                             is_near_gimbal_lock(q, np.radians(aset["gimbal_margin_deg"])))
    return out


def calc_joint(R_ProxDist, joint, prox_flags, dist_flags):
    """One joint over N frames from R_ProxDist (N,3,3) and its segments' flags (N,):
    {"sets": {name: clinical angles (N,3) deg}, "flags": (N,) uint8, "valid": (N,) uint8}."""
    sets = calc_joint_angles(R_ProxDist, joint)
    flags = (np.where(prox_flags != 0, JOINT_PROXIMAL_INVALID, 0)
             | np.where(dist_flags != 0, JOINT_DISTAL_INVALID, 0))
    finite = np.ones(len(prox_flags), dtype=bool)
    for k, (angles, gimbal) in enumerate(sets.values()):
        flags = flags | np.where(gimbal, 1 << (JOINT_GIMBAL_BIT0 + k), 0)
        finite &= np.all(np.isfinite(angles), axis=1)
    valid = finite & (prox_flags == 0) & (dist_flags == 0)
    return {"sets": {n: a for n, (a, _) in sets.items()},
            "flags": flags.astype(np.uint8), "valid": valid.astype(np.uint8)}


def calc_calibration(static_points, model):
    """Per segment X_GcsLcs, X_GcsAcs, X_LcsAcs (4,4) of the static posture, landmarks,
    and the static joint angles. Raises InputError on a degenerate static frame."""
    pts = calc_landmarks(static_points, model)
    min_angle = np.radians(model["min_cluster_angle_deg"])
    calib = {"landmarks": {n: pts[n] for n, _ in model["landmarks"]}, "segments": {}}
    for seg in model["segments"]:
        o, a, p = (pts[m][None, :] for m in seg["cluster"])
        X_GcsLcs, flags = calc_three_marker_frames(o, a, p, min_angle)
        if flags[0]:
            raise InputError("static trial: the %s cluster %s is degenerate"
                             % (seg["name"], "/".join(seg["cluster"])))
        (ax_p, from_p, to_p), (ax_s, from_s, to_s) = seg["primary"], seg["secondary"]
        R = calc_rotation_from_two_axes(ax_p, pts[to_p] - pts[from_p], ax_s, pts[to_s] - pts[from_s])
        X_GcsAcs = make_transforms(R, pts[seg["origin"]])
        X_LcsAcs = invert_transforms(X_GcsLcs[0]) @ X_GcsAcs
        calib["segments"][seg["name"]] = {"X_GcsLcs": X_GcsLcs[0], "X_GcsAcs": X_GcsAcs,
                                          "X_LcsAcs": X_LcsAcs}
    calib["static_joints"] = {}
    for joint in model["joints"]:
        Rp = calib["segments"][joint["proximal"]]["X_GcsAcs"][:3, :3]
        Rd = calib["segments"][joint["distal"]]["X_GcsAcs"][:3, :3]
        built = np.zeros(1, dtype=np.uint8)  # a degenerate static cluster raised above
        calib["static_joints"][joint["name"]] = calc_joint((Rp.T @ Rd)[None], joint, built, built)
    return calib


def calc_trial_kinematics(calib, trial, model):
    """Per segment X_GcsLcs, X_GcsAcs (N,4,4) and flags; per joint angles, valid, flags."""
    min_angle = np.radians(model["min_cluster_angle_deg"])
    absent = [m for seg in model["segments"] for m in seg["cluster"] if m not in trial["markers"]]
    if absent:
        raise InputError("%s: trial lacks markers %s" % (trial["path"], ", ".join(absent)))
    segs = {}
    for seg in model["segments"]:
        o, a, p = (trial["markers"][m] for m in seg["cluster"])
        X_GcsLcs, flags = calc_three_marker_frames(o, a, p, min_angle)
        # einsum, not matmul: no BLAS call per 4x4 product (and no BLAS tuning effects).
        X_GcsAcs = np.einsum("nij,jk->nik", X_GcsLcs, calib["segments"][seg["name"]]["X_LcsAcs"])
        segs[seg["name"]] = {"X_GcsLcs": X_GcsLcs, "X_GcsAcs": X_GcsAcs, "flags": flags}
    joints = {}
    for joint in model["joints"]:
        prox, dist = segs[joint["proximal"]], segs[joint["distal"]]
        # R_ProxDist = R_GcsProx^T R_GcsDist: the rotation of ~X_GcsProxAcs * X_GcsDistAcs.
        R_ProxDist = np.einsum("nji,njk->nik", prox["X_GcsAcs"][:, :3, :3],
                               dist["X_GcsAcs"][:, :3, :3])
        joints[joint["name"]] = calc_joint(R_ProxDist, joint, prox["flags"], dist["flags"])
    return {"segments": segs, "joints": joints}


# ---------------------------------------------------------------- output
def sha256_of(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _strings(values):
    import h5py
    return np.array(list(values), dtype=h5py.string_dtype("utf-8"))


def _write_angle_set(group, name, angles, aset):
    d = group.create_dataset(name, data=np.asarray(angles, dtype=np.float64))
    d.attrs["units"] = "deg"
    d.attrs["sequence"] = aset["sequence"]
    d.attrs["rotation_type"] = aset["rotation_type"]
    d.attrs["columns"] = _strings(aset["columns"])
    d.attrs["sequence_rotation"] = np.asarray(aset["sequence_rotation"], dtype=np.int32)
    d.attrs["signs"] = np.asarray(aset["signs"], dtype=np.float64)
    d.attrs["offsets"] = np.asarray(aset["offsets"], dtype=np.float64)
    d.attrs["positive"] = _strings(aset["positive"])
    d.attrs["gimbal_margin"] = float(aset["gimbal_margin_deg"])


def _write_joint_attrs(group, joint):
    group.attrs["proximal"] = joint["proximal"]
    group.attrs["distal"] = joint["distal"]
    group.attrs["side"] = joint["side"]
    group.attrs["angle_sets"] = _strings(a["name"] for a in joint["angle_sets"])


def open_results(path, model_file, command_line, setup_xml=""):
    """A new results file (h5py.File, open for writing) with the root attributes and
    /provenance of docs/hdf5-layout.md; the caller adds subjects and closes it."""
    import h5py
    f = h5py.File(path, "w")
    f.attrs["format"] = "jointkin-results"
    f.attrs["format_version_major"] = np.int32(FORMAT_VERSION[0])
    f.attrs["format_version_minor"] = np.int32(FORMAT_VERSION[1])
    f.attrs["program"] = "jointkin_numpy.py"
    f.attrs["program_version"] = PROGRAM_VERSION
    f.attrs["created_utc"] = datetime.datetime.now(datetime.timezone.utc).strftime(
        "%Y-%m-%dT%H:%M:%SZ")
    f.attrs["angle_unit"], f.attrs["length_unit"], f.attrs["time_unit"] = "deg", "m", "s"

    prov = f.create_group("provenance")
    model_text = ""
    if model_file and os.path.exists(model_file):
        with open(model_file, encoding="utf-8") as mf:
            model_text = mf.read()
    model_sha256 = sha256_of(model_file) if model_text else ""
    prov.create_dataset("model_xml", data=model_text, dtype=h5py.string_dtype("utf-8"))
    prov.create_dataset("setup_xml", data=setup_xml, dtype=h5py.string_dtype("utf-8"))
    prov.attrs["model_file"] = model_file or ""
    prov.attrs["model_sha256"] = model_sha256
    prov.attrs["command_line"] = command_line
    if model_text:
        d = prov.create_dataset("models/" + model_sha256, data=model_text,
                                dtype=h5py.string_dtype("utf-8"))
        d.attrs["model_file"] = model_file
    return f


def _write_bytes(group, name, data):
    """A uint8 dataset stored as jointkin's default output stores one: uncompressed."""
    return group.create_dataset(name, data=data)


def _write_joint_flags(group, flags, joint):
    d = _write_bytes(group, "flags", flags)
    d.attrs["flag_bits"] = _strings(
        ["1: proximal segment not built", "2: distal segment not built"]
        + ["%d: %s within its gimbal margin" % (1 << (JOINT_GIMBAL_BIT0 + k), a["name"])
           for k, a in enumerate(joint["angle_sets"])])


def write_subject(f, model, subject, static_trial, calib, trial, kin, poses=True,
                  trial_name=None):
    """Subject `subject` with its calibration, static angles and one trial (named
    `trial_name`, default the file's stem) into the open results file `f`. Without
    `poses`, the per-frame segment poses (X_GcsAcs) are left out: the lean output of
    time, angle sets, valid and flags."""
    sg = f.create_group("subjects/" + subject)
    sg.attrs["static_file"] = static_trial["path"]
    sg.attrs["static_sha256"] = sha256_of(static_trial["path"])
    sg.attrs["static_unit"] = static_trial["unit"]
    sg.attrs["static_frames"] = np.int32(static_trial["frames"])
    for seg, c in calib["segments"].items():
        g = sg.create_group("calibration/" + seg)
        for key in ("X_LcsAcs", "X_GcsLcs", "X_GcsAcs"):
            g.create_dataset(key, data=c[key])
    names = list(calib["landmarks"])
    lm = sg.create_dataset("calibration/landmarks",
                           data=np.array([calib["landmarks"][n] for n in names]))
    lm.attrs["names"] = _strings(names)
    for joint in model["joints"]:
        jg = sg.create_group("static/joints/" + joint["name"])
        _write_joint_attrs(jg, joint)
        static = calib["static_joints"][joint["name"]]
        for aset in joint["angle_sets"]:
            _write_angle_set(jg, aset["name"], static["sets"][aset["name"]], aset)
        _write_bytes(jg, "valid", static["valid"])
        _write_joint_flags(jg, static["flags"], joint)

    name = trial_name or os.path.splitext(os.path.basename(trial["path"]))[0]
    tg = sg.create_group("trials/" + name)
    tg.attrs["source_file"] = trial["path"]
    tg.attrs["source_sha256"] = sha256_of(trial["path"])
    tg.attrs["source_unit"] = trial["unit"]
    tg.attrs["frame_count"] = np.int64(trial["frames"])
    tg.create_dataset("time", data=trial["time"])
    for seg, s in kin["segments"].items():
        g = tg.create_group("segments/" + seg)
        if poses:
            g.create_dataset("X_GcsAcs", data=s["X_GcsAcs"])
        d = _write_bytes(g, "flags", s["flags"])
        d.attrs["flag_bits"] = _strings(["1: a cluster marker is missing",
                                         "2: cluster degenerate"])
    for joint in model["joints"]:
        j = kin["joints"][joint["name"]]
        jg = tg.create_group("joints/" + joint["name"])
        _write_joint_attrs(jg, joint)
        for aset in joint["angle_sets"]:
            _write_angle_set(jg, aset["name"], j["sets"][aset["name"]], aset)
        _write_bytes(jg, "valid", j["valid"])
        _write_joint_flags(jg, j["flags"], joint)


def calc_subject(static_path, trial_path, model=KNEE_RIGHT):
    """Read, calibrate and compute one subject: (static trial, calibration, trial,
    kinematics) and the seconds spent reading and computing."""
    t0 = time.perf_counter()
    dyn_names, static_names = model_marker_names(model)
    static_trial = load_mat_trial(static_path)
    static_points = calc_static_mean(static_trial, static_names)
    trial = load_mat_trial(trial_path)
    t1 = time.perf_counter()
    calib = calc_calibration(static_points, model)
    kin = calc_trial_kinematics(calib, trial, model)
    return (static_trial, calib, trial, kin), (t1 - t0, time.perf_counter() - t1)


def run(static_path, trial_path, out_path, subject="subject01", model=KNEE_RIGHT,
        model_file=None, command_line="", timing=False, poses=True):
    """The whole run; returns (calibration, kinematics) and writes out_path (through a
    temporary sibling renamed at the end). `poses`: see write_subject."""
    (static_trial, calib, trial, kin), (load_s, compute_s) = calc_subject(
        static_path, trial_path, model)
    t2 = time.perf_counter()
    tmp = out_path + ".tmp-numpy"
    with open_results(tmp, model_file, command_line) as f:
        write_subject(f, model, subject, static_trial, calib, trial, kin, poses)
    os.replace(tmp, out_path)
    write_s = time.perf_counter() - t2
    if timing:
        print("jointkin_numpy timing: %d frames  load %.3f s  compute %.3f s  write %.3f s  "
              "total %.3f s" % (trial["frames"], load_s, compute_s, write_s,
                                load_s + compute_s + write_s))
    return calib, kin


def main(argv=None):
    ap = argparse.ArgumentParser(description="numpy reference of a jointkin knee run")
    ap.add_argument("--static", required=True, help="static trial .mat")
    ap.add_argument("--trial", required=True, help="dynamic trial .mat")
    ap.add_argument("--subject", default="subject01")
    ap.add_argument("--out", required=True, help="result .h5")
    ap.add_argument("--model-file", default=None,
                    help="model XML copied into /provenance (default: <repo>/models/"
                         "knee_right.xml if present); the math does not read it")
    ap.add_argument("--timing", action="store_true", help="print load/compute/write seconds")
    poses = ap.add_mutually_exclusive_group()
    poses.add_argument("--poses", dest="poses", action="store_true", default=True,
                       help="write the per-frame segment poses X_GcsAcs (the default)")
    poses.add_argument("--no-poses", dest="poses", action="store_false",
                       help="lean output: time, per joint the angle sets, valid and flags, "
                            "per segment flags")
    args = ap.parse_args(argv)
    model_file = args.model_file or os.path.join(REPO, "models", "knee_right.xml")
    try:
        run(args.static, args.trial, args.out, args.subject, KNEE_RIGHT,
            model_file if os.path.exists(model_file) else None,
            " ".join([os.path.basename(sys.argv[0])] + (argv if argv is not None else sys.argv[1:])),
            args.timing, args.poses)
    except InputError as exc:
        print("jointkin_numpy: error: %s" % exc, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
