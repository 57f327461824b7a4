"""Fixtures of the package tests (pytest, run by ctest as python_package).

ctest passes the build's package on PYTHONPATH and these in the environment:
JOINTKIN_SOURCE (the source tree) and JOINTKIN_CLI (the jointkin tool), so
the tests compare the package with the command line on the same inputs.
"""
import os
import pathlib
import subprocess

import h5py
import numpy as np
import pytest


@pytest.fixture(scope="session")
def source():
    return pathlib.Path(os.environ["JOINTKIN_SOURCE"])


@pytest.fixture(scope="session")
def cli():
    return os.environ["JOINTKIN_CLI"]


def run_cli(cli, *args):
    """Runs the jointkin tool; returns its CompletedProcess (check: exit 0)."""
    p = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert p.returncode == 0, f"jointkin {' '.join(map(str, args))}: {p.stderr}"
    return p


@pytest.fixture(scope="session")
def example_h5(cli, source, tmp_path_factory):
    """The bundled example computed by the command line."""
    out = tmp_path_factory.mktemp("cli_example") / "example.h5"
    run_cli(cli, "run", source / "config/example_setup.xml", "--out", out, "--quiet")
    return out


@pytest.fixture(scope="session")
def batch_h5(cli, source, tmp_path_factory):
    """The bundled batch (five right legs and one left) computed by the command line."""
    out = tmp_path_factory.mktemp("cli_batch") / "batch.h5"
    run_cli(cli, "run", source / "config/example_batch.xml", "--out", out, "--jobs", "2",
            "--quiet")
    return out


def same_bits(a, b):
    """True when two float arrays hold the same bytes (NaN where NaN, -0 where -0)."""
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def joint_datasets(path):
    """{(subject, trial, joint, set or "valid"/"flags"): array} of a result
    file, read with h5py, independently of the package's loader."""
    out = {}
    with h5py.File(path, "r") as f:
        for subject, sg in f["subjects"].items():
            for trial, tg in sg.get("trials", {}).items():
                for joint, jg in tg["joints"].items():
                    for name, ds in jg.items():
                        if isinstance(ds, h5py.Dataset):
                            out[(subject, trial, joint, name)] = ds[()]
    return out
