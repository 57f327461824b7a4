#!/usr/bin/python3
"""The bundled example through the Python package: read the static and the
dynamic trial, calibrate the right-knee model, compute the knee angles and
plot flexion against time into a PNG.

    PYTHONPATH=build/python examples/knee_angles.py [--out knee_flexion.png]

(no PYTHONPATH needed once `cmake --install` has put the package in place).
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402

import jointkin  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="knee_flexion.png", help="PNG to write")
    args = p.parse_args()

    model = jointkin.Model(HERE.parent / "models/knee_right.xml")
    calibration = model.calibrate(HERE / "static_trial.mat")
    trial = jointkin.read_trial(HERE / "jump_dynamic.mat")
    angles = calibration.angles(trial)  # degrees
    knee = angles["knee"]["grood_suntay"]
    print(f"{trial}\n{len(trial)} frames, knee flexion {knee['flexion'].min():.1f} to "
          f"{knee['flexion'].max():.1f} {knee.unit}")

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(angles.time, knee["flexion"], color="tab:green", label="right knee")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"flexion ({knee.unit})")
    ax.set_title(f"{model.name}: {knee.name}")
    ax.legend()
    fig.tight_layout()
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
