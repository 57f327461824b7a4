#!/usr/bin/python3
"""The least-squares cluster frame's residual and a cluster-carried landmark
reach the HDF5 file with the right values.

The bundled knee model is changed so that the thigh uses ClusterFitFrame on
its three markers and the knee centre KJC is carried by the thigh cluster.
The bundled jump moves rigid clusters, so by construction the fit residual is
zero (to rounding), the angles equal those of the three-marker model, and
the carried KJC is the thigh's anatomical origin in every frame (the model
puts the thigh Acs origin at KJC).
Usage: test_fit_outputs.py --cli PATH --source REPO --work DIR
"""
import argparse
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np


def fail(message):
    print("test_fit_outputs: FAIL: " + message)
    sys.exit(1)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    with open(os.path.join(args.source, "models", "knee_right.xml")) as f:
        text = f.read()
    rule = '<ThreeMarkerFrame origin="T2" x_axis="T1" xz_plane="T3" min_angle_deg="1"/>'
    if rule not in text:
        fail("knee_right.xml no longer holds the expected thigh rule")
    text = text.replace(rule, '<ClusterFitFrame markers="T1 T2 T3" origin="T2" axis="T1" plane="T3"/>', 1)
    text = text.replace('<Midpoint name="KJC" points="LAT_KNEE MED_KNEE"/>',
                        '<Midpoint name="KJC" points="LAT_KNEE MED_KNEE" segment="thigh"/>', 1)
    model = os.path.join(args.work, "fit.xml")
    with open(model, "w") as f:
        f.write(text)
    outputs = {}
    for name, m in (("fit", model), ("plain", os.path.join(args.source, "models", "knee_right.xml"))):
        out = os.path.join(args.work, name + ".h5")
        r = subprocess.run([args.cli, "run", "--poses", "--model", m, "--static",
                            os.path.join(args.source, "examples", "static_trial.mat"), "--trial",
                            os.path.join(args.source, "examples", "jump_dynamic.mat"), "--out", out, "-q"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            fail("jointkin run with %s failed: %s" % (name, r.stderr))
        outputs[name] = out
    trial = "subjects/subject01/trials/jump_dynamic"
    with h5py.File(outputs["fit"], "r") as fit, h5py.File(outputs["plain"], "r") as plain:
        residual = fit[trial + "/segments/thigh/fit_residual"][()]
        if residual.shape != (247,) or not np.all(np.abs(residual) < 1e-12):
            fail("thigh fit residual should be ~0 for rigid clusters, max %g" % np.nanmax(np.abs(residual)))
        if "fit_residual" in fit[trial + "/segments/shank"]:
            fail("the shank (three-marker rule) must have no fit_residual")
        kjc = fit[trial + "/landmarks/KJC"][()]
        origin = fit[trial + "/segments/thigh/X_GcsAcs"][()][:, :3, 3]
        error = np.max(np.abs(kjc - origin))
        if kjc.shape != (247, 3) or error > 1e-12:
            fail("carried KJC differs from the thigh Acs origin by %g m" % error)
        if fit[trial + "/landmarks/KJC"].attrs["carried_by"] != "thigh":
            fail("carried_by attribute missing or wrong")
        for s in ("grood_suntay", "cardan_zyx"):
            d = np.max(np.abs(fit[trial + "/joints/knee/" + s][()] - plain[trial + "/joints/knee/" + s][()]))
            if d > 1e-9:
                fail("%s differs between the fitted and the three-marker thigh by %g deg" % (s, d))
    print("test_fit_outputs: OK (residual max %.2g m, carried KJC max error %.2g m)"
          % (np.max(np.abs(residual)), error))


if __name__ == "__main__":
    main()
