"""Observers: what watches a Simulation at its communication points (recording, progress).

An observer declares ``every`` (it is called at n = 0, every, 2*every, ... <= N) and the variables it
reads; the Simulation calls :meth:`Observer.start` once with an :class:`Observation` (where each of
those values lives), then :meth:`Observer.observe` at each of its points, after the transfer of that
point (connected inputs hold the values transferred to them, other observed variables are read after
the transfer), and :meth:`Observer.rewind` when a snapshot is restored. Any number of observers can be
attached; they are called in the order given.

:class:`TimeSeriesObserver` records rows into preallocated arrays and builds a :class:`Result`
(decimation: ``every``); :class:`StepHook` calls a function (progress reporting).
"""
from __future__ import annotations

import ctypes
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np

from . import algorithm
from .errors import ConfigurationError
from .system import split_ref

_DSIZE = ctypes.sizeof(ctypes.c_double)


class Result:
    """Recorded rows: ``.time`` (n,), ``.names`` (column names), ``.data`` (n, m), ``.values`` {name: column}."""

    def __init__(self, time: np.ndarray, data: np.ndarray, names: Sequence[str]):
        self.time = time
        self.data = data
        self.names = list(names)
        self.values = {name: data[:, j] for j, name in enumerate(self.names)}

    def __len__(self):
        return len(self.time)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time":
            return self.time
        return self.values[name]

    def __repr__(self):
        return f"Result({len(self)} rows, columns={self.names})"

    def to_structured(self) -> np.ndarray:
        """Structured array with fields 'time' and the recorded names (as fmpy.simulate_fmu returns)."""
        arr = np.empty(len(self), dtype=[("time", np.float64)] + [(n, np.float64) for n in self.names])
        arr["time"] = self.time
        for j, n in enumerate(self.names):
            arr[n] = self.data[:, j]
        return arr

    def to_csv(self, path) -> Path:
        """CSV with header "time","inst.var",... and full-precision values; readable by fmpy.util.read_csv."""
        path = Path(path)
        header = ",".join(f'"{n}"' for n in ["time"] + self.names)
        table = np.column_stack([self.time, self.data]) if len(self) else np.empty((0, 1 + len(self.names)))
        np.savetxt(path, table, fmt="%.17g", delimiter=",", header=header, comments="")
        return path


@dataclass(frozen=True)
class Observation:
    """What an observer needs to read the master's values: ``values[index[(inst, name)]]`` at time
    ``t0 + n*h``, n = 0..n_steps."""
    values: np.ndarray
    address: int
    index: dict
    n_steps: int
    t0: float
    h: float


class Observer:
    """Base class (see the module doc). ``variables``: the (inst, name) pairs or "inst.name" strings it
    reads; :attr:`Observation.index` is keyed by (inst, name). An observer serves one Simulation."""
    every: int = 1
    variables: Sequence[tuple[str, str]] = ()

    def start(self, obs: Observation) -> None:
        pass

    def observe(self, n: int, t: float) -> None:
        pass

    def rewind(self, n: int) -> None:
        """The simulation went back to communication point ``n`` (drop what was observed after it)."""


def positive_every(every, what="every") -> int:
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise ConfigurationError(f"{what} must be a positive integer, got {every!r}")
    return every


class TimeSeriesObserver(Observer):
    """Rows of Real variables at n = 0, every, 2*every, ... <= N into preallocated arrays.

    system: the :class:`~fmikit.master.system.System` (names are checked against it);
    record: "inst.var" names of Real variables (None: every Real output of every instance).
    """

    def __init__(self, system, record: Iterable[str] | None = None, every: int = 1, what: str = "every"):
        self.every = positive_every(every, what)
        if record is None:
            record = system.real_outputs()
        self.names: list[str] = []
        refs: list[tuple[str, str]] = []
        for name in record:
            ref = split_ref(name, "record")
            v = system._lookup(ref, f"record {name!r}")
            if v.type != "Real":
                raise ConfigurationError(f"record {name!r}: only Real variables can be recorded (got {v.type})")
            label = f"{ref[0]}.{ref[1]}"
            if label in self.names:
                raise ConfigurationError(f"record: {label} listed twice")
            if "," in label or '"' in label:
                raise ConfigurationError(f"record: {label!r} cannot be a CSV column name")
            self.names.append(label)
            refs.append(ref)
        self.variables = refs
        self.rows = 0
        self._time = np.zeros(0)
        self._data = np.zeros((0, len(self.names)))

    def start(self, obs: Observation):
        n_rows = obs.n_steps // self.every + 1
        self._time = obs.t0 + (np.arange(n_rows) * self.every).astype(np.float64) * obs.h   # t0 + n*h
        self._data = np.zeros((n_rows, len(self.names)), dtype=np.float64)
        self.rows = 0
        idx = [obs.index[r] for r in self.variables]
        self._row_bytes = len(idx) * _DSIZE
        # a few byte-slice copies when the columns lie in a few runs of the value buffer, else one np.take;
        # memoryview slices (no ctypes call, no conversion) cost about a quarter of a ctypes.memmove
        pieces = algorithm.runs(idx)
        self._dst = memoryview(self._data).cast("B")
        self._src = memoryview(obs.values).cast("B")
        self._moves = [(j * _DSIZE, s * _DSIZE, (s + k) * _DSIZE) for j, s, k in pieces] \
            if len(pieces) <= algorithm.MAX_MOVE_RUNS else None
        self._idx = np.array(idx, dtype=np.intp)
        self._values = obs.values

    def observe(self, n: int, t: float):
        row = self.rows
        if self._moves is not None:
            base = row * self._row_bytes
            dst, src = self._dst, self._src
            for off, a, b in self._moves:
                dst[base + off:base + off + b - a] = src[a:b]
        else:
            np.take(self._values, self._idx, out=self._data[row], mode="clip")
        self.rows = row + 1

    def rewind(self, n: int):
        self.rows = n // self.every + 1

    @property
    def result(self) -> Result:
        """Rows recorded so far (views into the preallocated arrays)."""
        return Result(self._time[:self.rows], self._data[:self.rows], self.names)


class StepHook(Observer):
    """Calls ``hook(n, t)`` at every communication point (after the observers attached before it)."""

    def __init__(self, hook: Callable[[int, float], None], every: int = 1):
        if not callable(hook):
            raise ConfigurationError(f"step_hook must be callable, got {hook!r}")
        self.hook = hook
        self.every = positive_every(every)

    def observe(self, n: int, t: float):
        self.hook(n, t)
