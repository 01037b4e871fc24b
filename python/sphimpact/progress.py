"""Progress of a run (its output times) or of a sweep (its runs), on stderr.

On a terminal it is a tqdm bar, redrawn in place. Anywhere else (a log file, a pipe) a redrawn bar
writes every update as a carriage return on one endless line, so there it is one line at each tenth
of the total instead: ``parkes: 30 % (300/1000 outputs), 12 s``.
"""
from __future__ import annotations

import sys
import time

# Lines written over the whole of a non-terminal stream's progress.
LINES = 10


class LineProgress:
    """What the run loop and the sweep pool use of a tqdm bar (``update``, ``total``, ``refresh``,
    ``close``), written as a line each time the count passes another tenth of the total."""

    def __init__(self, total: int, initial: int = 0, unit: str = "it", desc: str | None = None, stream=None):
        self.total, self.n, self.unit, self.desc = total, initial, unit, desc
        self.stream = stream if stream is not None else sys.stderr
        self._started = time.perf_counter()
        self._shown = self._step()

    def _step(self) -> int:
        return int(LINES * self.n / self.total) if self.total else 0

    def update(self, n: int = 1) -> None:
        self.n += n
        step = self._step()
        if step > self._shown:
            self._shown = step
            lead = f"{self.desc}: " if self.desc else ""
            self.stream.write(f"{lead}{100 * self.n // self.total} % ({self.n}/{self.total} {self.unit}s), "
                              f"{time.perf_counter() - self._started:.0f} s\n")
            self.stream.flush()

    def refresh(self) -> None:
        pass

    def close(self) -> None:
        pass


def is_terminal(stream) -> bool:
    isatty = getattr(stream, "isatty", None)
    try:
        return bool(isatty and isatty())
    except ValueError:  # a closed stream
        return False


def progress_bar(total: int, *, initial: int = 0, unit: str = "it", desc: str | None = None, leave: bool = True,
                 stream=None):
    """A tqdm bar on ``stream`` (default stderr) when it is a terminal, else a LineProgress."""
    stream = stream if stream is not None else sys.stderr
    if is_terminal(stream):
        from tqdm import tqdm
        return tqdm(total=total, initial=initial, unit=unit, desc=desc, leave=leave, file=stream,
                    dynamic_ncols=True)
    return LineProgress(total, initial=initial, unit=unit, desc=desc, stream=stream)
