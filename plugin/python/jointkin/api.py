"""The Python API over the compiled core: trials, models, calibration, angles
and batch runs. Metres and seconds for markers; angles in degrees unless
asked otherwise. Where an array is a view and where a copy: docs/python.md.
"""
import os
import sys
import warnings
from collections.abc import Mapping

import numpy as np

from . import _core
from .errors import RunWarning
from .progress import LineProgress, ProgressState, RunProgress, is_interactive

__all__ = ["Trial", "read_trial", "Model", "Calibration", "Angles", "JointAngles", "AngleSet",
           "run", "RunReport", "RunProgress"]


# --------------------------------------------------------------------------- trials

class Trial:
    """Marker trajectories of one trial in the lab frame, metres.

    time (N,) seconds; rate (Hz, from the median time step, NaN for one
    frame); units (the unit the file was stored in); labels; markers: a dict
    {label: (N, 3) array}, views of the library's memory (no copy; writing
    to them changes the trial); positions: an (N, M, 3) array (a copy). A
    missing sample is NaN.
    """

    def __init__(self, core):
        self._core = core
        self.markers = {label: core.marker_view(m) for m, label in enumerate(core.labels)}

    @classmethod
    def from_arrays(cls, markers, time=None, rate=None, units="m", source="<arrays>"):
        """A trial from {label: (N, 3) array-like} in `units` ("m", "cm",
        "mm"), converted to metres as the file readers do. time (N,) in
        seconds, or rate (Hz) for time = frame / rate; neither gives time 0
        in every frame (enough for a static trial, which is averaged). Copies
        the markers (once, into the library's layout)."""
        labels = list(markers)
        arrays = [np.asarray(markers[k], dtype=np.float64) for k in labels]
        n = arrays[0].shape[0] if arrays else 0
        if time is None:
            time = np.arange(n) / rate if rate is not None else np.zeros(n)
        return cls(_core.make_trial(labels, arrays, np.asarray(time, dtype=np.float64), units,
                                    os.fspath(source)))

    source_file = property(lambda self: self._core.source_file)
    labels = property(lambda self: list(self._core.labels))
    units = property(lambda self: self._core.units)
    unit_source = property(lambda self: self._core.unit_source)
    rate = property(lambda self: self._core.rate)
    time = property(lambda self: self._core.time)

    def __len__(self):
        return self._core.frame_count

    def __getitem__(self, label):
        return self.markers[label]

    @property
    def positions(self):
        """(N, M, 3) metres, markers in `labels` order. A copy."""
        if not self.markers:
            return np.empty((len(self), 0, 3))
        return np.stack([self.markers[k] for k in self._core.labels], axis=1)

    def __repr__(self):
        return (f"<jointkin.Trial {self.source_file!r}: {len(self)} frames, "
                f"{len(self.markers)} markers, {self.rate:.6g} Hz, file in {self.units}>")


def read_trial(path, units=None, lab_axes=None, threads=0):
    """Reads a trial file (C3D, TRC, .mat, CSV: the extension picks the
    reader) into a Trial in metres. units: the unit of a file that declares
    none ("mm", "cm", "m"); a file that declares another is a TrialError.
    lab_axes: rotate the lab once at import ("z-up", "y-up", "x,-z,y").
    threads: for a reader that can use several (0: the machine's cores).
    The GIL is released while reading."""
    return Trial(_core.read_trial(os.fspath(path), units, lab_axes, threads))


def _as_trial(trial, units, dynamic):
    """A Trial from a Trial, a path, or {label: (N, 3)} plus "time" (seconds;
    needed for a dynamic trial of several frames)."""
    if isinstance(trial, Trial):
        return trial
    if isinstance(trial, Mapping):
        markers = {k: v for k, v in trial.items() if k != "time"}
        time = trial.get("time")
        if dynamic and time is None and len(next(iter(markers.values()), ())) > 1:
            raise ValueError('a dynamic trial given as a dict needs a "time" entry (seconds)')
        return Trial.from_arrays(markers, time=time, units=units or "m")
    return read_trial(trial, units=units)


# --------------------------------------------------------------------------- models

class Model:
    """A model document: segments, landmarks, joints and their angle sets,
    as plain Python data (lists and dicts; lengths in metres, angles in
    radians, as in the XML after conversion).

    Model(path) reads a file; Model.from_xml(text) reads XML in memory. A
    problem is a ModelError naming the file (or "<string>"), line and item.
    """

    def __init__(self, path=None, *, _core_model=None):
        self._core = _core_model if _core_model is not None else _core.read_model(os.fspath(path))
        d = self._core.describe()
        self.name = d["name"]
        self.description = d["description"]
        self.source_file = d["source_file"]
        self.segments = d["segments"]
        self.landmarks = d["landmarks"]
        self.joints = d["joints"]
        self.dynamic_markers = d["dynamic_markers"]
        self.static_markers = d["static_markers"]

    @classmethod
    def from_xml(cls, text, path="<string>"):
        """A model from XML text; `path` names it in messages and resolves file= includes."""
        return cls(_core_model=_core.read_model_text(text, os.fspath(path)))

    @property
    def xml(self):
        return self._core.source_text

    @property
    def angle_sets(self):
        """{joint: {angle set: its convention, columns, signs, offsets}}."""
        return {j["name"]: {s["name"]: s for s in j["angle_sets"]} for j in self.joints}

    def calibrate(self, static, units=None):
        """Calibrates every segment on a static trial (a Trial, a file path,
        or a dict {label: (N, 3)} in `units`, default m), as a run does: the length
        plausibility check, the static mean, then calibration. Returns a
        Calibration; a problem is a CalibrationError naming the file and the
        segment, landmark or marker."""
        static = _as_trial(static, units, dynamic=False)
        return Calibration(self, _core.calibrate(self._core, static._core))

    def __repr__(self):
        return (f"<jointkin.Model {self.name!r}: {len(self.segments)} segments, "
                f"{len(self.joints)} joints>")


class AngleSet:
    """One angle set of one joint: values (N, 3) clinical angles in `unit`
    (NaN where the joint is invalid), columns (their names, e.g. flexion),
    and set["flexion"] for one column (a view)."""

    def __init__(self, name, columns, values, unit):
        self.name = name
        self.columns = list(columns)
        self.values = values
        self.unit = unit

    def __getitem__(self, column):
        return self.values[:, self.columns.index(column)]

    def __array__(self, dtype=None):
        return self.values if dtype is None else self.values.astype(dtype)

    def __repr__(self):
        return f"<jointkin.AngleSet {self.name!r} {self.values.shape} {self.columns} {self.unit}>"


class _ByName(Mapping):
    """A read-only mapping over the dict self._items."""

    def __getitem__(self, name):
        return self._items[name]

    def __iter__(self):
        return iter(self._items)

    def __len__(self):
        return len(self._items)


class JointAngles(_ByName):
    """A joint's angles through a trial: a mapping angle set name ->
    AngleSet, plus name, side, valid (N,) bool (both segments built) and
    flags (N,) uint8 (JointFlag bits, docs/hdf5-layout.md)."""

    def __init__(self, d, unit):
        self.name = d["name"]
        self.side = d["side"]
        self.valid = d["valid"]
        self.flags = d["flags"]
        self.sets = self._items = {
            s["name"]: AngleSet(s["name"], s["columns"], s["values"], unit) for s in d["sets"]}

    def __repr__(self):
        return (f"<jointkin.JointAngles {self.name!r} ({self.side}): {list(self.sets)}, "
                f"{int(self.valid.sum())}/{len(self.valid)} valid>")


class Angles(_ByName):
    """Every joint's angles through one trial: a mapping joint name ->
    JointAngles, plus time (the trial's, seconds) and unit."""

    def __init__(self, joints, time, unit):
        self.joints = self._items = {j["name"]: JointAngles(j, unit) for j in joints}
        self.time = time
        self.unit = unit


class Calibration:
    """A model calibrated on a static trial: segments {name: {"X_LcsAcs",
    "X_GcsLcs", "X_GcsAcs"}} (4 x 4 [R p; 0 0 0 1], metres), and the angles
    of trials computed with it."""

    def __init__(self, model, core):
        self.model = model
        self._core = core
        self.segments = core.poses()

    def static_angles(self, unit="deg"):
        """The static posture's angles: Angles with one frame (time empty)."""
        return Angles(self._core.static_angles(unit), np.empty(0), unit)

    def angles(self, trial, units=None, unit="deg", threads=0):
        """Joint angles of a dynamic trial (a Trial, a file path, or a dict
        {label: (N, 3) in `units` (default m), "time": (N,) seconds}), computed as a run computes them (the same
        numbers as the result file's datasets, bit for bit). unit: "deg" or
        "rad". threads: blocks computed at once (0: the machine's cores). The
        GIL is released while computing; the result arrays are written once,
        block by block, and not copied afterwards. A trial lacking a marker
        the model needs is a TrialError naming the file and the marker."""
        trial = _as_trial(trial, units, dynamic=True)
        return Angles(self._core.angles(trial._core, unit, threads), trial.time, unit)


# --------------------------------------------------------------------------- batch runs

class RunReport:
    """What a run did: output (the file), subjects [{"id", "ok", "resumed",
    "error", "not_resumed_because"}], frames, seconds, failed ({id: error}),
    interrupted (the signal that stopped the run, 0 if none: the finished
    subjects are then in the output, marked interrupted) and written
    (whether the output file was written)."""

    def __init__(self, d):
        self.output = d["output"]
        self.subjects = d["subjects"]
        self.frames = d["frames"]
        self.seconds = d["seconds"]
        self.interrupted = d["interrupted"]
        self.written = d["written"]

    @property
    def failed(self):
        return {s["id"]: s["error"] for s in self.subjects if not s["ok"]}

    def __repr__(self):
        return (f"<jointkin.RunReport {self.output!r}: {len(self.subjects)} subjects, "
                f"{len(self.failed)} failed, {self.frames} frames in {self.seconds:.2f} s>")


def run(setup_path, jobs=0, out=None, threads=0, redo=False, shard=None, progress=None):
    """Runs a setup document as `jointkin run SETUP.xml` does, into its
    output file (or `out`). Returns a RunReport; subjects that fail are in
    it (and in the file), the others go on. A setup that cannot be read is a
    SetupError; a problem that stops the whole run a RunError.

    jobs: subjects at once (0: one per core when there are that many);
    threads: cores used (0: all); redo: recompute subjects an interrupted
    run finished; shard: (k, n) to run the k-th (1-based) of n shares.
    progress: None shows one updating line on a terminal or in a notebook
    and nothing elsewhere; False shows nothing; a callable is called with a
    RunProgress (jointkin.progress) at each report of the run. Warnings of
    the run are Python warnings (RunWarning). The GIL is released while
    computing; Ctrl-C stops the run at its next block, keeps its finished
    subjects for a resume, and raises KeyboardInterrupt.
    """
    line = None
    if callable(progress):
        state = ProgressState(progress)
    elif progress is None and is_interactive(sys.stderr):
        line = LineProgress()
        state = ProgressState(line)
    else:
        state = None
    on_frames = state.on_frames if state else None
    on_subjects = state.on_subjects if state else None

    def on_warning(message):
        warnings.warn(message, RunWarning, stacklevel=2)

    k, n = shard if shard is not None else (1, 1)
    try:
        report = _core.run(os.fspath(setup_path), None if out is None else os.fspath(out), jobs,
                           threads, redo, k, n, on_frames, on_subjects, on_warning)
    finally:
        if line is not None:
            line.close()
    return RunReport(report)
