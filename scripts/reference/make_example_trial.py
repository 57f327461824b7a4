#!/usr/bin/python3
"""Synthetic static + dynamic (vertical jump) trials with known knee angles.

Writes, into --out (default examples/):
  static_trial.mat        the static markers as 1x3 doubles (mm), time = 0, units = 'mm'
  <name>_dynamic.mat      T1..T3, S1..S3 as Nx3 doubles (mm), time Nx1 (s), units = 'mm'
  <name>_dynamic.trc      the same dynamic markers as an OpenSim TRC file (--format trc|both)
  <name>_truth.csv        the knee angles the markers were built from (frame is 0-based)

Ground truth comes from construction, not from jointkin: the anatomical frames
(Acs) of thigh and shank are built from the static trial with the model's rule
(models/knee_right.xml, see the list below), the cluster markers are fixed in
their Acs, and every frame poses the thigh Acs in the lab and the shank Acs as
X_GcsShankAcs = X_GcsThighAcs * [R_ProxDist 0; 0 1] (knee centres coincide),
with R_ProxDist = Rx(-flexion) Ry(adduction) Rz(internal_rotation), i.e. the
body-fixed X-Y-Z (Grood-Suntay) sequence with the clinical signs [-1, +1, +1].
The cardan_zyx truth is computed from the same R_ProxDist by scipy's
Rotation.as_euler('ZYX') (upper case = intrinsic = body-fixed), an independent
reference for the Z-Y-X formulas, with clinical signs [-1, +1, +1] on
(phi, theta, psi).

--side left mirrors every marker through the lab's sagittal plane (x -> -x):
a left leg for models/knee_left.xml with the same clinical truth.

Anatomical frames (origin KJC for both segments; KJC, AJC = epicondyle and
malleolus midpoints):
  thigh: z along ASIS - KJC, x from LAT_KNEE - MED_KNEE orthogonalised:
         y = unit(z x x_raw), x = y x z
  shank: z along KJC - AJC, x from LAT_KNEE - MED_KNEE, same orthogonalisation
This file deliberately does not import jointkin_numpy.py, so a mistake there
cannot cancel out against the same mistake here.

Notation (X_GcsAcs = pose of Acs in the lab, ...): docs/notation.md.
Lab: Z up, subject faces -Y, subject's right is -X (as in the source document).
"""
import argparse
import io
import os
import sys

import numpy as np
import scipy.io
from scipy.spatial.transform import Rotation

# The static trial of the source document (mm, lab frame). MATLAB printed the
# ASIS and PSIS heights as 1.0271e+03 and 1.0527e+03, so those are 5 digits.
STATIC_TRIAL_MM = {
    "ASIS": (325.0862, 522.0791, 1027.1),
    "PSIS": (337.5655, 695.8406, 1052.7),
    "LAT_KNEE": (293.3926, 495.8734, 499.9116),
    "MED_KNEE": (406.9175, 495.8000, 486.6986),
    "LAT_ANKLE": (315.9144, 544.0333, 78.1969),
    "MED_ANKLE": (402.7979, 526.1310, 103.6250),
    "T1": (263.9885, 520.7175, 708.1314),
    "T2": (328.6312, 452.4911, 675.8262),
    "T3": (292.6235, 470.0835, 622.2356),
    "S1": (270.4434, 522.7805, 322.9194),
    "S2": (331.8686, 472.3892, 283.1944),
    "S3": (300.1669, 508.5782, 219.0040),
}
THIGH_CLUSTER = ("T1", "T2", "T3")
SHANK_CLUSTER = ("S1", "S2", "S3")
DYNAMIC_MARKERS = THIGH_CLUSTER + SHANK_CLUSTER
# Markers that move with each segment when --anatomy-seed scales segment lengths.
THIGH_POINTS = ("ASIS", "PSIS") + THIGH_CLUSTER
SHANK_POINTS = ("LAT_ANKLE", "MED_ANKLE") + SHANK_CLUSTER

TRUTH_COLUMNS = (
    "frame", "time_s",
    "grood_suntay_flexion_deg", "grood_suntay_adduction_deg",
    "grood_suntay_internal_rotation_deg",
    "cardan_zyx_flexion_deg", "cardan_zyx_adduction_deg", "cardan_zyx_internal_rotation_deg",
)

# The nominal jump (2.46 s = 247 frames at 100 Hz), knots of the flexion curve
# in seconds and degrees; None = the static posture's flexion. Consecutive
# knots are joined by cosine blends (zero slope at each knot).
NOMINAL_DURATION_S = 2.46
FLEXION_KNOTS = (
    (0.00, None),   # standing
    (0.30, None),   # end of standing
    (1.10, 100.0),  # deep knee bend
    (1.40, 1.0),    # push-off, take-off
    (1.70, 15.0),   # flight with a slight flexion, touch-down
    (2.00, 60.0),   # landing
    (2.46, None),   # recovered to standing
)
TAKEOFF_S, TOUCHDOWN_S = 1.40, 1.70
FLIGHT_HEIGHT_MM = 300.0


def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def calc_static_acs(m):
    """Returns (R_GcsThighAcs, R_GcsShankAcs, p_GcsKJC, p_GcsAJC) of a static trial (mm)."""
    kjc = 0.5 * (m["LAT_KNEE"] + m["MED_KNEE"])
    ajc = 0.5 * (m["LAT_ANKLE"] + m["MED_ANKLE"])
    x_raw = m["LAT_KNEE"] - m["MED_KNEE"]

    def from_z_then_x(d_z, d_x):
        z = unit(d_z)
        y = unit(np.cross(z, d_x))
        x = np.cross(y, z)
        return np.column_stack([x, y, z])

    return from_z_then_x(m["ASIS"] - kjc, x_raw), from_z_then_x(kjc - ajc, x_raw), kjc, ajc


def rot_x(a):
    c, s, o, i = np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([i, o, o, o, c, -s, o, s, c], axis=-1).reshape(a.shape + (3, 3))


def rot_y(a):
    c, s, o, i = np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([c, o, s, o, i, o, -s, o, c], axis=-1).reshape(a.shape + (3, 3))


def rot_z(a):
    c, s, o, i = np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([c, -s, o, s, c, o, o, o, i], axis=-1).reshape(a.shape + (3, 3))


def calc_grood_suntay_clinical_deg(R):
    """Clinical (flexion, adduction, internal rotation) of R = Rx(-f) Ry(a) Rz(i), degrees."""
    b = np.arctan2(R[..., 0, 2], np.hypot(R[..., 0, 0], R[..., 0, 1]))
    a = np.arctan2(-R[..., 1, 2], R[..., 2, 2])
    c = np.arctan2(-R[..., 0, 1], R[..., 0, 0])
    return np.degrees(np.stack([-a, b, c], axis=-1))


def make_static_markers(anatomy_seed):
    """The document's static trial, or a seeded perturbed anatomy (mm)."""
    m = {k: np.array(v, dtype=float) for k, v in STATIC_TRIAL_MM.items()}
    if anatomy_seed is None:
        return m
    rng = np.random.default_rng(anatomy_seed)
    kjc = 0.5 * (m["LAT_KNEE"] + m["MED_KNEE"])
    thigh_scale, shank_scale = rng.uniform(0.9, 1.1, size=2)
    for name in THIGH_POINTS:
        m[name] = kjc + thigh_scale * (m[name] - kjc)
    for name in SHANK_POINTS:
        m[name] = kjc + shank_scale * (m[name] - kjc)
    for name in STATIC_TRIAL_MM:  # fixed order: reproducible
        direction = unit(rng.normal(size=3))
        m[name] = m[name] + rng.uniform(0.0, 15.0) * direction
    return m


def cosine_blend_curve(t_s, knots):
    """Piecewise cosine blend through (time, value) knots; constant outside."""
    times = np.array([k[0] for k in knots])
    values = np.array([k[1] for k in knots])
    seg = np.clip(np.searchsorted(times, t_s, side="right") - 1, 0, len(times) - 2)
    u = np.clip((t_s - times[seg]) / (times[seg + 1] - times[seg]), 0.0, 1.0)
    w = 0.5 * (1.0 - np.cos(np.pi * u))
    return values[seg] + w * (values[seg + 1] - values[seg])


def bump(t_s, start_s, end_s):
    """sin^2 bump: 0 outside [start, end], 1 in the middle, C1."""
    u = np.clip((t_s - start_s) / (end_s - start_s), 0.0, 1.0)
    return np.sin(np.pi * u) ** 2


def make_jump(static, frames, rate_hz, seed, cycle_frames):
    """Markers (mm) of every frame, plus the truth angles. Fully vectorised."""
    rng = np.random.default_rng(seed)
    R_GcsThighAcs0, R_GcsShankAcs0, kjc0, ajc0 = calc_static_acs(static)
    static_gs = calc_grood_suntay_clinical_deg(R_GcsThighAcs0.T @ R_GcsShankAcs0)

    # Seeded variety of the same jump (seed 0 is as plausible as any other).
    peak_flexion = 100.0 + rng.uniform(-3.0, 3.0)
    landing_flexion = 60.0 + rng.uniform(-5.0, 5.0)
    adduction_per_flexion = rng.uniform(0.035, 0.055)  # deg/deg: ~4 deg at the bottom
    rotation_per_flexion = rng.uniform(0.10, 0.13)     # deg/deg: 10-13 deg at the bottom
    thigh_pitch_per_flexion = rng.uniform(0.50, 0.60)  # hip flexion share of knee flexion
    yaw_amp_deg = rng.uniform(2.0, 5.0)
    wobble_deg = rng.uniform(0.5, 2.0)

    # Nominal time within one jump: the whole trial, or repeated cycles.
    i = np.arange(frames, dtype=np.int64)
    time_s = i / float(rate_hz)
    cycle = frames if cycle_frames in (None, 0) else min(cycle_frames, frames)
    phase = (i % cycle) / float(max(cycle - 1, 1))  # 0..1 within a jump
    tn = phase * NOMINAL_DURATION_S

    f0, a0, r0 = static_gs
    knots = [(t, f0 if v is None else v) for t, v in FLEXION_KNOTS]
    knots[2] = (knots[2][0], peak_flexion)
    knots[5] = (knots[5][0], landing_flexion)
    flexion = cosine_blend_curve(tn, knots)
    d_flex = flexion - f0
    s2pi = np.sin(2.0 * np.pi * phase)
    adduction = a0 + adduction_per_flexion * d_flex + 0.8 * wobble_deg * s2pi
    internal_rotation = r0 + rotation_per_flexion * d_flex + wobble_deg * np.sin(np.pi * phase) ** 2
    gs_truth = np.stack([flexion, adduction, internal_rotation], axis=-1)

    # Knee: body-fixed X-Y-Z with the clinical signs undone.
    q = np.radians(gs_truth)
    R_ProxDist = rot_x(-q[:, 0]) @ rot_y(q[:, 1]) @ rot_z(q[:, 2])
    psi_theta_phi = Rotation.from_matrix(R_ProxDist).as_euler("ZYX")  # intrinsic Z-Y-X
    zyx_truth = np.degrees(np.stack(
        [-psi_theta_phi[:, 2], psi_theta_phi[:, 1], psi_theta_phi[:, 0]], axis=-1))

    # Thigh Acs in the lab: pitched forward about its static medio-lateral axis
    # with the bend, a small yaw about lab Z and a small ab/adduction wobble.
    pitch = np.radians(thigh_pitch_per_flexion * d_flex)
    yaw = np.radians(yaw_amp_deg * s2pi)
    wobble = np.radians(wobble_deg * np.sin(np.pi * phase) ** 2)
    R_pitch = Rotation.from_rotvec(pitch[:, None] * R_GcsThighAcs0[:, 0]).as_matrix()
    R_wobble = Rotation.from_rotvec(wobble[:, None] * R_GcsThighAcs0[:, 1]).as_matrix()
    R_yaw = rot_z(yaw)
    R_GcsThighAcs = R_yaw @ R_pitch @ R_wobble @ R_GcsThighAcs0
    R_GcsShankAcs = R_GcsThighAcs @ R_ProxDist

    # The knee centre keeps the ankle centre where the foot is (on the ground,
    # or lifted during the flight): KJC = AJC + L_shank * z_shank.
    z_shank = R_GcsShankAcs[:, :, 2]
    z_shank0 = (R_GcsThighAcs0 @ R_ProxDist[0])[:, 2]
    shank_length = np.linalg.norm(kjc0 - ajc0)
    lift = FLIGHT_HEIGHT_MM * bump(tn, TAKEOFF_S - 0.05, TOUCHDOWN_S + 0.05)
    p_GcsKJC = kjc0 + shank_length * (z_shank - z_shank0)
    p_GcsKJC[:, 2] += lift

    markers = {}
    for names, R0, R_t in ((THIGH_CLUSTER, R_GcsThighAcs0, R_GcsThighAcs),
                           (SHANK_CLUSTER, R_GcsShankAcs0, R_GcsShankAcs)):
        for name in names:
            p_AcsM = R0.T @ (static[name] - kjc0)  # fixed in the segment's Acs
            markers[name] = np.einsum("nij,j->ni", R_t, p_AcsM) + p_GcsKJC
    return time_s, markers, gs_truth, zyx_truth, static_gs


def savemat_reproducible(path, variables):
    """scipy.io.savemat (v5, uncompressed) with a fixed 116-byte header text instead of the
    creation time, so the same inputs give byte-identical files."""
    buf = io.BytesIO()
    scipy.io.savemat(buf, variables, format="5", do_compression=False)
    data = bytearray(buf.getvalue())
    text = b"MATLAB 5.0 MAT-file, written by jointkin scripts/reference/make_example_trial.py (scipy.io)"
    data[:116] = text.ljust(116, b" ")
    with open(path, "wb") as f:
        f.write(data)


def write_static_mat(path, static):
    variables = {name: static[name].reshape(1, 3) for name in STATIC_TRIAL_MM}
    variables["time"] = np.zeros((1, 1))
    variables["units"] = "mm"
    savemat_reproducible(path, variables)


def write_dynamic_mat(path, time_s, markers):
    variables = {name: np.ascontiguousarray(markers[name]) for name in DYNAMIC_MARKERS}
    variables["time"] = time_s.reshape(-1, 1)
    variables["units"] = "mm"
    savemat_reproducible(path, variables)


def write_trc(path, time_s, markers, rate_hz):
    """OpenSim TRC (PathFileType 4), tab separated, mm, full double precision."""
    n = len(time_s)
    names = list(DYNAMIC_MARKERS)
    lines = [
        "PathFileType\t4\t(X/Y/Z)\t%s" % os.path.basename(path),
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
        "OrigDataStartFrame\tOrigNumFrames",
        "%g\t%g\t%d\t%d\tmm\t%g\t1\t%d" % (rate_hz, rate_hz, n, len(names), rate_hz, n),
        "Frame#\tTime\t" + "".join("%s\t\t\t" % nm for nm in names).rstrip("\t"),
        "\t\t" + "\t".join("X%d\tY%d\tZ%d" % (k, k, k) for k in range(1, len(names) + 1)),
        "",
    ]
    table = np.column_stack([np.arange(1, n + 1), time_s] + [markers[nm] for nm in names])
    with open(path, "w", newline="\n") as f:
        f.write("\n".join(lines) + "\n")
        np.savetxt(f, table, fmt=["%d"] + ["%.17g"] * (table.shape[1] - 1), delimiter="\t")


def write_truth_csv(path, time_s, gs, zyx):
    table = np.column_stack([np.arange(len(time_s)), time_s, gs, zyx])
    np.savetxt(path, table, fmt=["%d"] + ["%.17g"] * 7, delimiter=",",
               header=",".join(TRUTH_COLUMNS), comments="")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=None, help="output directory (default: <repo>/examples)")
    ap.add_argument("--frames", type=int, default=247)
    ap.add_argument("--rate", type=float, default=100.0, help="sample rate, Hz")
    ap.add_argument("--seed", type=int, default=0, help="motion seed")
    ap.add_argument("--anatomy-seed", type=int, default=None,
                    help="perturb the static markers (0-15 mm) and segment lengths (+-10%%); "
                         "default: the document's static trial")
    ap.add_argument("--format", choices=("mat", "trc", "both"), default="mat",
                    help="dynamic trial format(s); the static trial is always .mat")
    ap.add_argument("--name", default="jump", help="stem: <name>_dynamic.*, <name>_truth.csv")
    ap.add_argument("--cycle-frames", type=int, default=0,
                    help="repeat one jump every this many frames (default 0: one jump "
                         "stretched over all frames)")
    ap.add_argument("--no-truth", action="store_true", help="skip the truth csv (benchmarks)")
    ap.add_argument("--side", choices=("right", "left"), default="right",
                    help="left: the mirror image of the right leg through the lab's sagittal "
                         "plane (x -> -x), for models/knee_left.xml; the clinical truth is the "
                         "same, since flexion, adduction (varus) and internal rotation are "
                         "defined mirror-symmetrically")
    args = ap.parse_args(argv)
    if args.frames < 2:
        ap.error("--frames must be at least 2")
    out = args.out or os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                   "examples")
    os.makedirs(out, exist_ok=True)

    static = make_static_markers(args.anatomy_seed)
    time_s, markers, gs, zyx, static_gs = make_jump(static, args.frames, args.rate, args.seed,
                                                    args.cycle_frames)
    if args.side == "left":
        for points in (static, markers):
            for name in points:
                points[name] = points[name] * np.array([-1.0, 1.0, 1.0])
    written = []
    path = os.path.join(out, "static_trial.mat")
    write_static_mat(path, static)
    written.append(path)
    if args.format in ("mat", "both"):
        path = os.path.join(out, args.name + "_dynamic.mat")
        write_dynamic_mat(path, time_s, markers)
        written.append(path)
    if args.format in ("trc", "both"):
        path = os.path.join(out, args.name + "_dynamic.trc")
        write_trc(path, time_s, markers, args.rate)
        written.append(path)
    if not args.no_truth:
        path = os.path.join(out, args.name + "_truth.csv")
        write_truth_csv(path, time_s, gs, zyx)
        written.append(path)
    k = int(np.argmax(gs[:, 0]))
    print("make_example_trial: %d frames @ %g Hz, anatomy %s, static knee grood_suntay "
          "[%.3f %.3f %.3f] deg, peak flexion %.2f deg at %.2f s -> %s"
          % (args.frames, args.rate, "document" if args.anatomy_seed is None
             else "seed %d" % args.anatomy_seed, static_gs[0], static_gs[1], static_gs[2],
             gs[k, 0], time_s[k], ", ".join(os.path.basename(p) for p in written)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
