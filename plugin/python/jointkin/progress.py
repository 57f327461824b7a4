"""Progress of a run, shown the Python way: one updating line on a terminal
or in a notebook (Jupyter keeps "\r" lines in place), nothing elsewhere."""
import collections
import sys
import time

RunProgress = collections.namedtuple(
    "RunProgress", "subject trial done total subjects_done subjects_total frames seconds")
RunProgress.__doc__ = """Where a run is, passed to run(progress=callable).

subject, trial: the trial being computed, with done of total frames (only
when one subject is computed at a time, jobs=1; else None, None, 0, 0);
subjects_done of subjects_total finished; frames computed in seconds so
far (both updated as subjects finish)."""


def is_interactive(stream):
    """True when `stream` is a terminal or the process is a Jupyter kernel."""
    if "ipykernel" in sys.modules:
        return True
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


class ProgressState:
    """Turns the run's two kinds of report (frames of a trial, subjects
    finished) into RunProgress values for one callable."""

    def __init__(self, callback):
        self.callback = callback
        self.now = RunProgress(None, None, 0, 0, 0, 0, 0, 0.0)

    def on_frames(self, subject, trial, done, total):
        self.now = self.now._replace(subject=subject, trial=trial, done=done, total=total)
        self.callback(self.now)

    def on_subjects(self, done, total, frames, seconds):
        self.now = self.now._replace(subjects_done=done, subjects_total=total, frames=frames,
                                     seconds=seconds)
        self.callback(self.now)


class LineProgress:
    """Writes "s01/jump 45%  subjects 2/6, 1.2e+06 frames/s" to `stream`,
    rewriting the line at most every `interval` seconds."""

    def __init__(self, stream=None, interval=0.2):
        self.stream = stream if stream is not None else sys.stderr
        self.interval = interval
        self.last = 0.0
        self.width = 0

    def __call__(self, p):
        now = time.monotonic()
        if now - self.last < self.interval and p.done != p.total:
            return
        self.last = now
        parts = []
        if p.subject is not None:
            parts.append(f"{p.subject}/{p.trial} {100 * p.done // max(p.total, 1)}%")
        if p.subjects_total:
            rate = p.frames / p.seconds if p.seconds > 0 else 0
            parts.append(f"subjects {p.subjects_done}/{p.subjects_total}, {rate:.3g} frames/s")
        text = "  ".join(parts)
        self.stream.write("\r" + text.ljust(self.width))
        self.stream.flush()
        self.width = len(text)

    def close(self):
        if self.width:
            self.stream.write("\n")
            self.stream.flush()
