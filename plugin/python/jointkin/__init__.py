"""jointkin in Python: marker trials to joint angles, and result files to pandas.

    import jointkin
    trial = jointkin.read_trial("jump.mat")             # markers, numpy views
    model = jointkin.Model("models/knee_right.xml")
    cal = model.calibrate("static.mat")
    knee = cal.angles(trial)["knee"]                     # per joint
    knee["grood_suntay"].values                          # (N, 3) degrees
    report = jointkin.run("config/example_batch.xml", out="batch.h5")
    df = jointkin.load("batch.h5")                       # tidy DataFrame

docs/python.md says more. The loader (load, load_static, load_calibration,
failed_subjects) is pure Python and works without the compiled module.
"""
from .errors import (CalibrationError, Error, FormatError, ModelError, RunError, RunWarning,
                     SetupError, TrialError)

# The loader imports h5py and pandas (most of a second): only when first used.
_LOADER = ("load", "load_static", "load_calibration", "failed_subjects", "list_subjects",
           "angle_set_meta")
_COMPILED = ("read_trial", "Trial", "Model", "Calibration", "Angles", "JointAngles", "AngleSet",
             "run", "RunReport", "RunProgress", "__version__")
_missing = None
try:
    from ._core import __version__
    from .api import (AngleSet, Angles, Calibration, JointAngles, Model, RunProgress, RunReport,
                      Trial, read_trial, run)
except ImportError as _error:  # a source tree without the build: the loader still works
    _missing = _error


def __getattr__(name):
    if name in _LOADER:
        from . import results
        return getattr(results, name)
    if name in _COMPILED and _missing is not None:
        raise ImportError(f"jointkin.{name} needs the compiled module jointkin._core, which "
                          f"did not import ({_missing}); build with "
                          f"-DJOINTKIN_BUILD_PYTHON=ON") from _missing
    raise AttributeError(f"module 'jointkin' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LOADER))
