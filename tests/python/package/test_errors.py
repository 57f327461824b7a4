"""Every kind of jointkin error reaches Python as its exception class, with
the file, line and item of the C++ jointkin::Error."""
import shutil

import h5py
import numpy as np
import pytest
import scipy.io

import jointkin


def test_hierarchy():
    for cls in (jointkin.ModelError, jointkin.SetupError, jointkin.TrialError,
                jointkin.CalibrationError, jointkin.RunError, jointkin.FormatError):
        assert issubclass(cls, jointkin.Error) and issubclass(cls, Exception)
    assert issubclass(jointkin.FormatError, ValueError)


def test_model_error_names_line_and_item(source):
    text = (source / "models/knee_right.xml").read_text()
    bad = text.replace("<Segment ", "<Segment colour=\"red\" ", 1)
    line = bad[:bad.index("colour=")].count("\n") + 1
    with pytest.raises(jointkin.ModelError) as e:
        jointkin.Model.from_xml(bad, "inline.xml")
    assert e.value.file == "inline.xml" and e.value.line == line
    assert "colour" in e.value.item + e.value.detail
    assert str(e.value).startswith(f"inline.xml:{line}:")


def test_model_file_missing(tmp_path):
    with pytest.raises(jointkin.ModelError) as e:
        jointkin.Model(tmp_path / "none.xml")
    assert e.value.file == str(tmp_path / "none.xml")


def test_trial_error_missing_file_and_unit(source, tmp_path):
    with pytest.raises(jointkin.TrialError) as e:
        jointkin.read_trial(tmp_path / "missing.trc")
    assert e.value.file == str(tmp_path / "missing.trc")
    with pytest.raises(jointkin.TrialError) as e:  # the file says mm
        jointkin.read_trial(source / "examples/jump_dynamic.mat", units="m")
    assert e.value.file.endswith("jump_dynamic.mat")


def test_trial_error_missing_marker(source, tmp_path):
    mat = scipy.io.loadmat(source / "examples/jump_dynamic.mat")
    del mat["S3"]
    path = tmp_path / "no_s3.mat"
    scipy.io.savemat(path, {k: v for k, v in mat.items() if not k.startswith("__")})
    cal = jointkin.Model(source / "models/knee_right.xml").calibrate(
        source / "examples/static_trial.mat")
    with pytest.raises(jointkin.TrialError) as e:
        cal.angles(path)
    assert e.value.file == str(path) and "S3" in e.value.detail  # the message lists them


def test_calibration_error_names_marker(source):
    static = jointkin.read_trial(source / "examples/static_trial.mat")
    markers = {k: v for k, v in static.markers.items() if k != "MED_KNEE"}
    model = jointkin.Model(source / "models/knee_right.xml")
    with pytest.raises(jointkin.CalibrationError) as e:
        model.calibrate(jointkin.Trial.from_arrays(markers, source="static_arrays"))
    assert e.value.file == "static_arrays" and "MED_KNEE" in str(e.value)


def test_setup_error(source, tmp_path):
    setup = tmp_path / "setup.xml"
    text = (source / "config/example_setup.xml").read_text().replace('"../', f'"{source}/')
    text = text.replace("<Input ", "<Input colour=\"red\" ")
    setup.write_text(text)
    line = text[:text.index("colour=")].count("\n") + 1
    with pytest.raises(jointkin.SetupError) as e:
        jointkin.run(setup, progress=False)
    assert e.value.file == str(setup) and e.value.line == line
    assert "colour" in e.value.item + e.value.detail


def test_run_error_names_output(source, tmp_path):
    copy = tmp_path / "static.mat"
    shutil.copy(source / "examples/static_trial.mat", copy)
    out = tmp_path / "a_file" / "out.h5"
    (tmp_path / "a_file").write_text("not a folder")
    with pytest.raises(jointkin.RunError) as e:
        jointkin.run(source / "config/example_setup.xml", out=out, progress=False)
    assert e.value.file == str(out)


def test_format_error(tmp_path):
    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "something-else"
        f["x"] = np.zeros(3)
    with pytest.raises(jointkin.FormatError) as e:
        jointkin.load(path)
    assert e.value.file == str(path) and e.value.item == "format"


def test_bad_arguments_are_value_errors(source):
    with pytest.raises(ValueError):
        jointkin.read_trial(source / "examples/jump_dynamic.mat", units="furlong")
    with pytest.raises(ValueError):
        jointkin.Trial.from_arrays({"A": np.zeros((4, 2))}, rate=100)


def test_run_warnings_are_python_warnings(source, tmp_path):
    """A static marker 10 mm off its mean (the run warns above 5 mm) gives a RunWarning."""
    static = scipy.io.loadmat(source / "examples/static_trial.mat")
    two = {k: np.vstack([v, v]) for k, v in static.items()
           if not k.startswith("__") and k not in ("time", "units")}
    two["T1"][1, 0] += 20.0  # mm: each frame 10 mm from the mean
    scipy.io.savemat(tmp_path / "static2.mat", two | {"units": "mm", "time": [[0.0], [0.01]]})
    setup = tmp_path / "setup.xml"
    text = (source / "config/example_setup.xml").read_text().replace('"../', f'"{source}/')
    setup.write_text(text.replace(f"{source}/examples/static_trial.mat",
                                  str(tmp_path / "static2.mat")))
    with pytest.warns(jointkin.RunWarning, match="'T1' moves up to 10 mm"):
        report = jointkin.run(setup, out=tmp_path / "out.h5", progress=False)
    assert not report.failed
