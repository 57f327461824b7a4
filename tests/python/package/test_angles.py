"""The package's angles are the command line's, bit for bit."""
import h5py
import numpy as np
import pytest
import scipy.io

import jointkin
from conftest import joint_datasets, same_bits


def compute_example(source, dynamic=None):
    model = jointkin.Model(source / "models/knee_right.xml")
    cal = model.calibrate(source / "examples/static_trial.mat")
    return cal, cal.angles(dynamic if dynamic is not None else source / "examples/jump_dynamic.mat")


def check_against_file(angles, h5, subject, trial):
    expected = joint_datasets(h5)
    compared = 0
    for joint_name, joint in angles.items():
        key = (subject, trial, joint_name)
        assert np.array_equal(joint.valid, expected[key + ("valid",)].astype(bool))
        assert np.array_equal(joint.flags, expected[key + ("flags",)])
        for set_name, angle_set in joint.items():
            assert same_bits(angle_set.values, expected[key + (set_name,)]), key + (set_name,)
            compared += 1
    assert compared == len([k for k in expected
                            if k[:2] == (subject, trial) and k[3] not in ("valid", "flags")])
    return compared


def test_example_equals_cli(source, example_h5):
    cal, angles = compute_example(source)
    assert check_against_file(angles, example_h5, "subject01", "jump") >= 1
    knee = angles["knee"]
    assert knee.valid.all() and len(knee.valid) == 247
    with h5py.File(example_h5, "r") as f:
        assert same_bits(angles.time, f["subjects/subject01/trials/jump/time"][()])
        joints = f["subjects/subject01/static/joints"]
        for name, joint in cal.static_angles().items():
            for set_name, angle_set in joint.items():
                assert same_bits(angle_set.values, joints[name][set_name][()].reshape(1, 3))
        for segment, poses in cal.segments.items():
            for pose, value in poses.items():
                assert same_bits(value, f[f"subjects/subject01/calibration/{segment}/{pose}"][()])


def test_columns_and_units(source, example_h5):
    _, angles = compute_example(source)
    gs = angles["knee"]["grood_suntay"]
    with h5py.File(example_h5, "r") as f:
        ds = f["subjects/subject01/trials/jump/joints/knee/grood_suntay"]
        assert gs.columns == [c.decode() if isinstance(c, bytes) else c for c in ds.attrs["columns"]]
    assert np.array_equal(gs["flexion"], gs.values[:, 0])
    rad = compute_example(source)[0].angles(source / "examples/jump_dynamic.mat", unit="rad")
    assert np.allclose(np.degrees(rad["knee"]["grood_suntay"].values), gs.values, rtol=1e-14)


def test_arrays_give_the_file_result(source):
    """Markers read by scipy (mm, as stored) and passed as arrays give the
    same angles as the file read by jointkin."""
    mat = scipy.io.loadmat(source / "examples/jump_dynamic.mat")
    assert str(mat["units"][0]) == "mm"
    markers = {k: v for k, v in mat.items() if not k.startswith("__") and k not in ("time", "units")}
    trial = jointkin.Trial.from_arrays(markers, time=mat["time"].ravel(), units="mm")
    from_file = jointkin.read_trial(source / "examples/jump_dynamic.mat")
    for label in from_file.labels:
        assert same_bits(trial[label], from_file[label])
    _, by_file = compute_example(source)
    _, by_arrays = compute_example(source, trial)
    in_metres = {k: v / 1000 for k, v in markers.items()}
    _, by_dict = compute_example(source, in_metres | {"time": mat["time"].ravel()})
    for joint in by_file:
        for s in by_file[joint]:
            assert same_bits(by_arrays[joint][s].values, by_file[joint][s].values)
            assert np.allclose(by_dict[joint][s].values, by_file[joint][s].values, atol=1e-9,
                               equal_nan=True)


def test_trial_views(source):
    trial = jointkin.read_trial(source / "examples/jump_dynamic.mat")
    assert trial.units == "mm" and len(trial) == 247
    mat = scipy.io.loadmat(source / "examples/jump_dynamic.mat")
    assert np.allclose(trial["T1"], mat["T1"] / 1000, rtol=0, atol=1e-15)
    assert np.allclose(trial.time, mat["time"].ravel(), rtol=0, atol=0)
    assert abs(trial.rate - 1 / np.median(np.diff(mat["time"].ravel()))) < 1e-9
    positions = trial.positions
    assert positions.shape == (247, len(trial.labels), 3)
    assert same_bits(positions[:, trial.labels.index("S2"), :], trial["S2"])
    # a view, no copy: the trial's memory, kept alive by the array
    view = trial["T1"]
    assert not view.flags.owndata and view.base is not None
    del trial
    assert np.isfinite(view).all()


def test_batch_run_equals_cli(source, batch_h5, tmp_path):
    seen = []
    report = jointkin.run(source / "config/example_batch.xml", jobs=2, out=tmp_path / "py.h5",
                          progress=seen.append)
    assert report.output == str(tmp_path / "py.h5") and not report.failed
    assert sorted(s["id"] for s in report.subjects) == ["s01", "s02", "s03", "s04", "s05", "s06"]
    ours, theirs = joint_datasets(tmp_path / "py.h5"), joint_datasets(batch_h5)
    assert ours.keys() == theirs.keys() and len(ours) > 6
    for key in ours:
        assert same_bits(ours[key], theirs[key]), key
    # two subjects at once: progress per subject, not per frame
    assert seen[-1].subjects_done == seen[-1].subjects_total == 6 and seen[-1].frames > 0
    assert [p.subjects_done for p in seen] == sorted(p.subjects_done for p in seen)


def test_run_progress_and_a_raising_callback(source, example_h5, tmp_path):
    seen = []
    jointkin.run(source / "config/example_setup.xml", jobs=1, out=tmp_path / "a.h5",
                 progress=seen.append)
    frames = [p for p in seen if p.subject is not None]
    assert frames and frames[-1].done == frames[-1].total == 247
    assert frames[-1].subject == "subject01" and seen[-1].subjects_done == 1
    assert same_bits(joint_datasets(tmp_path / "a.h5")[("subject01", "jump", "knee", "valid")],
                     joint_datasets(example_h5)[("subject01", "jump", "knee", "valid")])

    def stop(p):
        raise ValueError("stop here")
    with pytest.raises(ValueError, match="stop here"):
        jointkin.run(source / "config/example_setup.xml", jobs=1, out=tmp_path / "b.h5",
                     progress=stop)
    assert not (tmp_path / "b.h5").exists()


def test_batch_subject_by_api(source, batch_h5):
    """A left-leg subject of the batch computed through Model/calibrate/angles."""
    model = jointkin.Model(source / "models/knee_left.xml")
    cal = model.calibrate(source / "examples/batch/s06/static_trial.mat")
    angles = cal.angles(source / "examples/batch/s06/jump_dynamic.mat")
    with h5py.File(batch_h5, "r") as f:
        (trial,) = f["subjects/s06/trials"].keys()
        assert f["subjects/s06"].attrs["side"] == "left"
    check_against_file(angles, batch_h5, "s06", trial)
