"""Exceptions of the jointkin package.

The C++ library has one kind of user error, jointkin::Error, which carries
where the problem is (file, line, item, frame). Every one reaches Python as a
subclass of jointkin.Error with the same fields; the subclass says what was
being read when it happened:

    Error                  any user error of jointkin (bad file, XML, marker, unit)
      ModelError           reading a model document (Model(path), Model.from_xml)
      SetupError           reading a setup document (run)
      TrialError           reading a trial or computing its angles (read_trial, angles)
      CalibrationError     calibrating on a static trial (Model.calibrate)
      RunError             a problem that stops a whole run (output folder, ...)
      FormatError          a result file that load() cannot read (also a ValueError)

Bugs inside the library are not these (they are RuntimeError).
"""


class Error(Exception):
    """A user error of jointkin: str(e) reads "file:line: item: what (frame N)".

    Attributes: file (str, "" if none), line (int, 0 if none), item (str),
    frame (int, -1 if none), detail (the message without the location).
    """

    def __init__(self, message, file="", line=0, item="", frame=-1, detail=None):
        super().__init__(message)
        self.file = file
        self.line = line
        self.item = item
        self.frame = frame
        self.detail = message if detail is None else detail


class ModelError(Error):
    """A model document that cannot be read or built."""


class SetupError(Error):
    """A setup document that cannot be read."""


class TrialError(Error):
    """A trial file that cannot be read, or a trial the model cannot compute."""


class CalibrationError(Error):
    """A static trial the model cannot be calibrated on."""


class RunError(Error):
    """A problem that stops a whole run (for example a missing output folder)."""


class FormatError(Error, ValueError):
    """The file is not a jointkin results file this reader understands."""


class RunWarning(UserWarning):
    """Something a run reports that does not stop it."""
