#!/usr/bin/python3
"""A subject's <Parameter> in a setup replaces the static trial's parameter.

    test_setup_parameters.py --cli PATH_TO_jointkin --source REPO --work WORKDIR

On Vicon's static trial (tests/data/vicon/FunctionalStatic.c3d) with the
Conventional Gait Model, three runs:
  A. the setup gives <Parameter name="PROCESSING:InterAsisDistance" value="262"/>
     (the file holds another value);
  B. no <Parameter>, and the model itself says inter_asis="262" on every CGM
     rule (the model's own way of giving a number, read by another path);
  C. neither: the file's value.
A must equal B in every dataset, and differ from C in the hip centres; a
parameter given twice is refused naming it.
"""
import argparse
import os
import re
import subprocess
import sys

import h5py
import numpy as np

VALUE = "262"


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def setup_text(model, trial, out, parameters=""):
    return f"""<?xml version="1.0"?>
<JointkinSetup>
  <JointkinModel file="{model}"/>
  <Output path="{out}"/>
  <Subject id="s01">
    <Static path="{trial}"/>
    <Trial path="{trial}" name="static_as_dynamic"/>
    {parameters}
  </Subject>
</JointkinSetup>
"""


def datasets(path):
    found = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and "/provenance" not in "/" + name:
                found[name] = np.asarray(obj[()])
        f.visititems(visit)
    return found


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--cli", required=True)
    parser.add_argument("--source", required=True)
    parser.add_argument("--work", required=True)
    args = parser.parse_args()
    args.source, args.work, args.cli = (os.path.abspath(p) for p in (args.source, args.work, args.cli))
    os.makedirs(args.work, exist_ok=True)
    trial = os.path.join(args.source, "tests", "data", "vicon", "FunctionalStatic.c3d")
    model = os.path.join(args.source, "models", "cgm1_lower_body.xml")
    with open(model) as f:
        model_text = f.read()
    numbered = os.path.join(args.work, "cgm1_numbered.xml")
    write(numbered, re.sub(r"<(Cgm\w+Frame) ", r'<\1 inter_asis="%s" ' % VALUE, model_text))
    # The model's includes (if any) resolve against the shipped model's folder.
    assert 'file="' not in model_text, "the test assumes a model without includes"

    runs = {}
    for name, model_path, parameters in [
            ("A", model, f'<Parameter name="PROCESSING:InterAsisDistance" value="{VALUE}"/>'),
            ("B", numbered, ""), ("C", model, "")]:
        out = os.path.join(args.work, name + ".h5")
        setup = os.path.join(args.work, name + ".xml")
        write(setup, setup_text(model_path, trial, out, parameters))
        subprocess.run([args.cli, "run", setup, "--redo", "--quiet"], check=True)
        runs[name] = datasets(out)

    failures = []
    a, b, c = runs["A"], runs["B"], runs["C"]
    if sorted(a) != sorted(b):
        failures.append("A and B hold different datasets")
    for key in a:
        if key in b and not np.array_equal(a[key], b[key], equal_nan=a[key].dtype.kind == "f"):
            failures.append("A differs from B in " + key)
    hips = [k for k in a if k.endswith("landmarks/RHJC") or k.endswith("landmarks/LHJC")]
    if not hips:
        failures.append("no hip centre datasets found")
    for key in hips:
        if np.allclose(a[key], c[key], equal_nan=True):
            failures.append(key + ": the setup's parameter changed nothing")

    twice = os.path.join(args.work, "twice.xml")
    write(twice, setup_text(model, trial, os.path.join(args.work, "twice.h5"),
                            '<Parameter name="PROCESSING:InterAsisDistance" value="1"/>'
                            '<Parameter name="processing:interasisdistance" value="2"/>'))
    result = subprocess.run([args.cli, "run", twice, "--quiet"], capture_output=True, text=True)
    if result.returncode == 0 or "twice" not in result.stderr or "interasisdistance" not in result.stderr:
        failures.append("a parameter given twice was not refused by name: " + result.stderr)

    for f in failures:
        print("test_setup_parameters: FAIL:", f)
    if not failures:
        print("test_setup_parameters: a setup <Parameter> equals the model's number (%d datasets), "
              "and changes the hip centres (%d)" % (len(a), len(hips)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
