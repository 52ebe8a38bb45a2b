"""Progress of a set of runs on stderr: runs done, failed, rate, time left."""
from __future__ import annotations

import sys
import time


def _duration(s):
    if s != s or s == float("inf"):
        return "?"
    s = int(round(s))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {(s % 3600) // 60:02d} min"


class Progress:
    """``update(ok=.., failed=..)`` after runs finish; ``close()`` prints the final line.

    On a terminal the line is rewritten in place (at most every ``interval`` s); otherwise a line is
    printed at most every ``log_interval`` s. ``already``: runs finished before (a resumed campaign),
    counted as done but not in the rate.
    """

    def __init__(self, total, label="runs", already=0, stream=None, interval=0.5, log_interval=10.0,
                 enabled=True):
        self.total, self.label, self.already = total, label, already
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.interval = interval if self.tty else log_interval
        self.enabled = enabled
        self.ok = self.failed = 0
        self.t0 = time.perf_counter()
        self._last = -1e9
        self._width = 0

    @property
    def done(self):
        return self.already + self.ok + self.failed

    def text(self):
        el = time.perf_counter() - self.t0
        new = self.ok + self.failed
        rate = new / el if el > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        s = f"{self.done}/{self.total} {self.label} done, {self.failed} failed"
        if self.already:
            s += f" ({self.already} from before)"
        s += f", {rate:.3g} {self.label}/s, elapsed {_duration(el)}"
        if self.done < self.total:
            s += f", ~{_duration(left)} left"
        return s

    def update(self, ok=0, failed=0, force=False):
        self.ok += ok
        self.failed += failed
        now = time.perf_counter()
        if self.enabled and (force or now - self._last >= self.interval):
            self._last = now
            self._emit(self.text())

    def _emit(self, s):
        if self.tty:
            pad = max(0, self._width - len(s))
            self.stream.write("\r" + s + " " * pad)
            self._width = len(s)
        else:
            self.stream.write(s + "\n")
        self.stream.flush()

    def close(self):
        if self.enabled:
            self._emit(self.text())
            if self.tty:
                self.stream.write("\n")
                self.stream.flush()
