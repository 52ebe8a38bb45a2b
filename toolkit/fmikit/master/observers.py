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
from .. import types
from .errors import ConfigurationError
from .system import split_ref

_DSIZE = ctypes.sizeof(ctypes.c_double)


class Result:
    """Recorded rows: ``.time`` (n,); ``.names`` and ``.data`` (n, m): the Real (Float64) columns, float64;
    ``.columns`` {name: (n,) array}: the columns of the other types that are not text, each of its type's
    numpy dtype (:attr:`fmikit.types.FmiType.dtype`: an Int64 is int64, a UInt64 uint64, a Float32
    float32, a Boolean bool, an Integer int32, an Enumeration int64; a Binary's are bytes objects);
    ``.texts`` {name: [str] * n} of the recorded String variables; ``.values`` {name: column} of
    ``names`` and ``columns``. ``result[name]`` is any of them (and ``"time"``). ``.note``: why the run
    ended before its stop time (an FMU asked to end it; its last row is at the time the FMU reached), else
    None."""

    def __init__(self, time: np.ndarray, data: np.ndarray, names: Sequence[str], texts: dict | None = None,
                 note: str | None = None, columns: dict | None = None):
        self.time = time
        self.data = data
        self.names = list(names)
        self.values = {name: data[:, j] for j, name in enumerate(self.names)}
        self.columns = dict(columns or {})
        self.values.update(self.columns)
        self.texts = dict(texts or {})
        self.note = note

    def __len__(self):
        return len(self.time)

    def __getitem__(self, name: str):
        if name == "time":
            return self.time
        if name in self.texts:
            return self.texts[name]
        return self.values[name]

    def __repr__(self):
        columns = self.names + list(self.columns) + list(self.texts)
        return f"Result({len(self)} rows, columns={columns}" + (f", note={self.note!r})" if self.note else ")")

    def to_structured(self) -> np.ndarray:
        """Structured array with fields 'time', the Real columns (float64) and the other columns that are not
        text, each of its dtype (as fmpy.simulate_fmu returns them)."""
        fields = [("time", np.float64)] + [(n, np.float64) for n in self.names] \
            + [(n, c.dtype) for n, c in self.columns.items()]
        arr = np.empty(len(self), dtype=fields)
        arr["time"] = self.time
        for j, n in enumerate(self.names):
            arr[n] = self.data[:, j]
        for n, c in self.columns.items():
            arr[n] = c
        return arr

    def to_csv(self, path) -> Path:
        """CSV with header "time","inst.var",... (each name quoted: the Real columns, the other columns, the
        texts) and every value exact: floats in full precision (a Float32 as the double it is), integers as
        integers (a UInt64 in all its 20 digits), Booleans as 1/0, Binary values as quoted hexadecimal text,
        String values as quoted text. Readable by fmpy.util.read_csv unless a name holds a comma (an element
        of a 2-D FMI 3.0 array, "inst.M[1,2]"), which the csv module and pandas read."""
        path = Path(path)
        header = ",".join(f'"{n}"' for n in ["time"] + self.names + list(self.columns) + list(self.texts))
        table = np.column_stack([self.time, self.data]) if len(self) else np.empty((0, 1 + len(self.names)))
        if not self.texts and not self.columns:
            np.savetxt(path, table, fmt="%.17g", delimiter=",", header=header, comments="")
            return path
        import csv
        cells = [_csv_cells(c) for c in self.columns.values()]
        with open(path, "w", newline="") as f:
            f.write(header + "\n")
            w = csv.writer(f, quoting=csv.QUOTE_NONNUMERIC)
            for k, row in enumerate(table):
                w.writerow([float(format(x, ".17g")) for x in row] + [c[k] for c in cells]
                           + [self.texts[n][k] for n in self.texts])
        return path


def _csv_cells(column: np.ndarray) -> list:
    """The CSV cells of a column that is not Real: exact numbers (csv writes them unquoted), Binary values
    as their hexadecimal text (quoted)."""
    if column.dtype == object:
        return ["" if x is None else bytes(x).hex() for x in column]
    if column.dtype.kind == "f":
        return [float(x) for x in column]       # a float32 as the double it is: its repr is exact
    return [int(x) for x in column]             # an integer or a Boolean (1/0), exact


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
    #: {(inst, name): (ctypes buffer, position)} of the observed variables that are not Real
    discrete: dict = None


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
    """Rows of variables at n = 0, every, 2*every, ... <= N into preallocated arrays.

    system: the :class:`~fmikit.master.system.System` (names are checked against it);
    record: "inst.var" names of variables of any type (None: every Real output of every instance). The
    Real columns come first (one float64 array, which the C step loop fills too), then the others that
    are not text, each in an array of its type's dtype (:class:`Result`), in the order given; String
    variables are recorded as text (:attr:`Result.texts`). When an FMU ends the run early, its last row is
    recorded at the time it ended, due or not (:meth:`observe_at`), with the note of :attr:`Result.note`.
    """

    def __init__(self, system, record: Iterable[str] | None = None, every: int = 1, what: str = "every"):
        self.every = positive_every(every, what)
        if record is None:
            record = system.real_outputs()
        by_type: dict[str, list] = {"Real": [], "typed": [], "String": []}
        self._dtypes: dict[str, np.dtype] = {}
        seen = set()
        for name in record:
            ref = split_ref(name, "record")
            v = system._lookup(ref, f"record {name!r}")
            label = f"{ref[0]}.{ref[1]}"
            if label in seen:
                raise ConfigurationError(f"record: {label} listed twice")
            if '"' in label:
                raise ConfigurationError(f"record: {label!r} cannot be a CSV column name")
            seen.add(label)
            by_type[v.type if v.type in ("Real", "String") else "typed"].append((label, ref))
            self._dtypes[label] = np.dtype(types.BY_NAME[v.type].dtype)
        self.names: list[str] = [label for label, _ in by_type["Real"]]
        self.column_names: list[str] = [label for label, _ in by_type["typed"]]
        self.text_names: list[str] = [label for label, _ in by_type["String"]]
        self._real_refs = [ref for _, ref in by_type["Real"]]
        self._typed_refs = [ref for _, ref in by_type["typed"]]
        self._text_refs = [ref for _, ref in by_type["String"]]
        self.variables = self._real_refs + self._typed_refs + self._text_refs
        self._texts: dict[str, list] = {n: [] for n in self.text_names}
        self._columns: dict[str, np.ndarray] = {n: np.zeros(0, self._dtypes[n]) for n in self.column_names}
        self._typed = self._text_sources = ()
        self.rows = 0
        self.note = None
        self._time = np.zeros(0)
        self._data = np.zeros((0, len(self.names)))

    def start(self, obs: Observation):
        n_rows = obs.n_steps // self.every + 1
        # one spare row: the last point of a run that an FMU ends between two due points (observe_at)
        self._time = obs.t0 + (np.arange(n_rows + 1) * self.every).astype(np.float64) * obs.h   # t0 + n*h
        self._data = np.zeros((n_rows + 1, len(self.names)), dtype=np.float64)
        self.rows = 0
        self.note = None
        idx = [obs.index[r] for r in self._real_refs]
        # not Real: read from their own buffers (a Python loop, only when asked), each column of its dtype
        self._columns = {n: np.zeros(n_rows + 1, self._dtypes[n]) for n in self.column_names}
        self._typed = tuple((self._columns[n], *obs.discrete[r]) for n, r in zip(self.column_names,
                                                                              self._typed_refs))
        self._text_sources = tuple((self._texts[n], *obs.discrete[r]) for n, r in zip(self.text_names,
                                                                                   self._text_refs))
        for texts in self._texts.values():
            texts.clear()
        if self.has_discrete:
            self.observe = self._observe_with_discrete
        self._row_bytes = len(self.names) * _DSIZE     # the row stride of _data
        # a few byte-slice copies when the columns lie in a few runs of the value buffer, else one np.take;
        # memoryview slices (no ctypes call, no conversion) cost about a quarter of a ctypes.memmove
        pieces = algorithm.runs(idx)
        self._moves = [(j * _DSIZE, s * _DSIZE, (s + k) * _DSIZE) for j, s, k in pieces] \
            if len(pieces) <= algorithm.MAX_MOVE_RUNS else None
        # no Real column (an FMU without Real outputs): a row of time only, nothing to copy
        self._dst = memoryview(self._data).cast("B") if self._data.size else None
        self._src = memoryview(obs.values).cast("B") if pieces else None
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
            np.take(self._values, self._idx, out=self._data[row, :len(self._idx)], mode="clip")
        self.rows = row + 1

    def observe_at(self, n: int, t: float):
        """Record a row now, at time ``t``, due or not: the last point of a run an FMU ended."""
        self._time[self.rows] = t
        self.observe(n, t)

    def _observe_with_discrete(self, n: int, t: float):
        """observe() when variables that are not Real are recorded too (chosen in start())."""
        row = self.rows
        TimeSeriesObserver.observe(self, n, t)
        for column, buf, k, value in self._typed:
            x = value(buf, k)
            column[row] = b"" if x is None and column.dtype == object else x
        for texts, buf, k, value in self._text_sources:
            x = value(buf, k)
            texts.append("" if x is None else x)

    @property
    def has_discrete(self) -> bool:
        """True when variables that are not Real are recorded (the C step loop records only Reals)."""
        return bool(self._typed_refs or self._text_refs)

    def rewind(self, n: int):
        self.rows = n // self.every + 1
        for texts in self._texts.values():
            del texts[self.rows:]

    @property
    def result(self) -> Result:
        """Rows recorded so far (views into the preallocated arrays)."""
        return Result(self._time[:self.rows], self._data[:self.rows], self.names,
                      {n: self._texts[n][:self.rows] for n in self.text_names}, self.note,
                      {n: self._columns[n][:self.rows] for n in self.column_names})


class StepHook(Observer):
    """Calls ``hook(n, t)`` at every communication point (after the observers attached before it)."""

    def __init__(self, hook: Callable[[int, float], None], every: int = 1):
        if not callable(hook):
            raise ConfigurationError(f"step_hook must be callable, got {hook!r}")
        self.hook = hook
        self.every = positive_every(every)

    def observe(self, n: int, t: float):
        self.hook(n, t)
