"""jointkin.load and friends against the datasets read with h5py."""
import h5py
import numpy as np
import pytest

import jointkin
from conftest import joint_datasets, same_bits


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def test_dataframe_equals_datasets(batch_h5):
    df = jointkin.load(batch_h5)
    expected = joint_datasets(batch_h5)
    groups = dict(list(df.groupby(["subject", "trial", "joint", "angle_set"], sort=False)))
    sets = [k for k in expected if k[3] not in ("valid", "flags")]
    assert set(groups) == set(sets)
    with h5py.File(batch_h5, "r") as f:
        for key in sets:
            g = groups[key]
            ds = f[f"subjects/{key[0]}/trials/{key[1]}/joints/{key[2]}/{key[3]}"]
            columns = [text(c) for c in ds.attrs["columns"]]
            assert same_bits(g[columns].to_numpy(), expected[key])
            assert np.array_equal(g["valid"].to_numpy(), expected[key[:3] + ("valid",)] == 1)
            assert np.array_equal(g["flags"].to_numpy(), expected[key[:3] + ("flags",)])
            assert same_bits(g["time"].to_numpy(),
                             f[f"subjects/{key[0]}/trials/{key[1]}/time"][()])
            assert np.array_equal(g["frame"].to_numpy(), np.arange(len(g)))


def test_metadata_per_subject_with_mixed_sides(batch_h5):
    """s06 is a left leg (knee_left.xml, other signs): its angle sets'
    attributes are its own, not the first subject's."""
    df = jointkin.load(batch_h5)
    meta = df.attrs["angle_sets"]
    assert list(meta) == list(dict.fromkeys(df["subject"]))
    with h5py.File(batch_h5, "r") as f:
        sides = {s: text(f[f"subjects/{s}"].attrs["side"]) for s in meta}
        assert sides["s06"] == "left" and sides["s01"] != "left"
        for subject in meta:
            (trial,) = f[f"subjects/{subject}/trials"].keys()
            for set_name, m in meta[subject]["knee"].items():
                ds = f[f"subjects/{subject}/trials/{trial}/joints/knee/{set_name}"]
                assert m["signs"] == ds.attrs["signs"].tolist()
                assert m["columns"] == [text(c) for c in ds.attrs["columns"]]
    right, left = meta["s01"]["knee"], meta["s06"]["knee"]
    assert any(right[s]["signs"] != left[s]["signs"] for s in right)  # the data can show it
    assert jointkin.angle_set_meta(df, "knee", "grood_suntay", "s06") == left["grood_suntay"]
    static = jointkin.load_static(batch_h5)
    assert static.attrs["angle_sets"]["s06"]["knee"] == left


def test_failed_subjects_and_calibration(source, tmp_path):
    setup = tmp_path / "setup.xml"
    text_ = (source / "config/example_setup.xml").read_text()
    text_ = text_.replace('"../', f'"{source}/').replace(
        "</Subject>", "</Subject>\n  <Subject id=\"broken\">\n"
        f"    <Static path=\"{tmp_path}/none.mat\"/>\n"
        f"    <Trial path=\"{source}/examples/jump_dynamic.mat\"/>\n  </Subject>")
    setup.write_text(text_)
    report = jointkin.run(setup, out=tmp_path / "out.h5", progress=False)
    assert list(report.failed) == ["broken"]
    failed = jointkin.failed_subjects(tmp_path / "out.h5")
    assert list(failed) == ["broken"] and "none.mat" in failed["broken"]
    cal = jointkin.load_calibration(tmp_path / "out.h5")
    assert list(cal) == ["subject01"]
    model = jointkin.Model(source / "models/knee_right.xml")
    ours = model.calibrate(source / "examples/static_trial.mat").segments
    for segment, poses in ours.items():
        for name, value in poses.items():
            assert same_bits(cal["subject01"]["segments"][segment][name], value)
    with pytest.raises(KeyError, match="broken"):
        jointkin.load(tmp_path / "out.h5", subjects="broken")
