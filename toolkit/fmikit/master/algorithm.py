"""Co-simulation algorithms: the buffer layout and, per ordering, the transfer plan of a communication point.

Values move through two ctypes buffers built once per Simulation:

* ``S`` (sources): every connected output, grouped by (dependency level, instance), then the other
  observed variables (one block per instance). Each output is placed by its first consumer (target
  instance, target value reference), and the instances of a level by their first output's consumer: when
  one FMU's inputs are fed by several FMUs of a level, its inputs lie contiguous and in value-reference
  order in ``S``, and fmi2SetReal reads them straight from ``S``.
* ``I`` (inputs): the inputs whose sources are not contiguous in ``S``, gathered before their fmi2SetReal.

A :class:`Stage` is: one fmi2GetReal per source instance into ``S``, the gathers into ``I``, one
fmi2SetReal per target instance. The algorithms differ only in how the stages of a step are cut:

* :class:`DependencyOrdering` (``"dependencies"``): one stage per dependency level of the output->input
  feedthrough (ModelStructure), so every input is set from outputs consistent with the inputs at t_n.
* :class:`JacobiOrdering` (``"jacobi"``): one stage: every source output is read (on the inputs of the
  previous communication point), then every input is set.

Initial values at t0 are propagated with the dependency stages in both orderings.

Connections of the other types (Integer, Enumeration, Boolean, String; FMI 3.0's Float32, Int8 ...
UInt64, Binary) go through their own buffers (:class:`DiscreteLayout`), never through ``S``/``I``: per
(source instance, target instance, source type, target type) one fmi2Get<Type> into a buffer and one
fmi2Set<Type> from that same buffer, before the Real stages of each communication point (the values of
the sources after their step). Where the C values differ (a Boolean is an int in FMI 2.0 and a bool in
FMI 3.0; an Enumeration an int and an Int64; a Float32 output into a Float64 input, an integer into a
wider one: :func:`fmikit.types.holds`), the value is copied from the source's buffer into the target's
between the two calls. A Binary buffer holds the values' sizes beside their pointers
(:func:`fmikit.binding.value_buffer`).

Every call is named by the instance's API (:mod:`fmikit.binding`): fmi2GetReal for an FMI 2.0 instance,
fmi3GetFloat64 (with its number of values) for an FMI 3.0 one; the buffers are the same. The Real transfers are unchanged by
them; a discrete output that depends at the same instant on a Real input sees that input as it was
before this point's transfer.

An FMI 3.0 Float64 array is placed as its elements (:class:`fmikit.master.system.Element`),
consecutive and in order, and read and set with one value reference and its number of values.
"""
from __future__ import annotations

import ctypes
from ctypes import c_double, c_uint
from dataclasses import dataclass, field

import numpy as np

from ..binding import reader, value_buffer

_DSIZE = ctypes.sizeof(c_double)


@dataclass
class Call:
    """One fmi2GetReal/fmi2SetReal (or fmi3Get/SetFloat64, ...) of ``inst`` on the value references ``vrs``
    with buffer ``buf``; ``n_values``: the number of values passed after ``buf`` (FMI 3.0), None for FMI 2.0."""
    inst: str
    function: str
    vrs: ctypes.Array
    buf: ctypes.Array
    n_values: int | None = None


def call(api, op: str, inst: str, kind: str, vrs, buf) -> Call:
    """The Call of ``api``'s ``op`` ("get"/"set") function of ``kind`` on ``vrs`` and ``buf``."""
    return Call(inst, api.function(op, kind), vrs, buf, len(buf) if api.n_values else None)


@dataclass
class Convert:
    """Copy of ``n`` values from ``src`` to ``dst`` (buffers of different C types)."""
    dst: ctypes.Array
    src: ctypes.Array


@dataclass
class Stage:
    reads: list[Call] = field(default_factory=list)
    #: gathers into I: (dst address, src address, bytes) runs, or (indices into S, out view of I) for np.take
    moves: list[tuple[int, int, int]] = field(default_factory=list)
    takes: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    writes: list[Call] = field(default_factory=list)


#: a gather of more runs than this is done with one np.take instead of one memmove per run
MAX_MOVE_RUNS = 4


def runs(indices) -> list[list[int]]:
    """[[position, first index, length], ...]: the maximal runs of consecutive ``indices``."""
    out: list[list[int]] = []
    for j, idx in enumerate(indices):
        if out and out[-1][1] + out[-1][2] == idx:
            out[-1][2] += 1
        else:
            out.append([j, idx, 1])
    return out


class Layout:
    """Buffers ``S``/``I`` and the groups of value references placed in them (see the module doc).

    observed: refs (inst, name) that observers read; each is found in ``S`` through :meth:`index_of`
    (a connected input: the value transferred to it; anything else not connected: an extra read).
    """

    def __init__(self, system, observed):
        insts = list(system.fmus)
        vr = system.value_reference
        levels = system.levels
        # Real connections only: the other types have their own buffers (DiscreteLayout)
        connections = [(a, b) for a, b in system.connections if system._vars[a[0]][a[1]].type == "Real"]
        fed_by = {b: a for a, b in connections}
        consumers: dict[tuple[str, str], tuple[int, int]] = {}
        elements = system.elements      # an FMI 3.0 array's element names (else [name]): read and set whole

        def whole(inst, names):         # names with each array's elements complete, consecutive, in order
            out = []
            for n in names:
                out += [e for e in elements(inst, n) if e not in out]
            return out

        def write_level(d):             # an FMI 3.0 array input: set once, after its last element's source
            return max(levels[fed_by[(d[0], e)]] for e in elements(*d))

        for src, dst in connections:
            key = (insts.index(dst[0]), vr(*dst))
            consumers[src] = min(consumers.get(src, key), key)
        sources = sorted({s for s, _ in connections},
                         key=lambda p: (consumers[p], insts.index(p[0]), p[1]))
        index: dict[tuple[str, str], int] = {}
        self.max_level = max(levels.values(), default=-1)
        read_groups = []                         # (level, inst, [outputs]) in S order
        for lv in range(self.max_level + 1):
            level_insts = sorted({s[0] for s in sources if levels[s] == lv},
                                 key=lambda i: min(consumers[s] for s in sources if s[0] == i))
            for inst in level_insts:
                outs = whole(inst, [s[1] for s in sources if s[0] == inst and levels[s] == lv])
                read_groups.append((lv, inst, outs))
                for o in outs:
                    index[(inst, o)] = len(index)
        extra: dict[str, list[str]] = {}         # observed, not connected: one fmi2GetReal per instance
        for ref in observed:
            for name in elements(*ref):
                if (ref[0], name) not in index and (ref[0], name) not in fed_by \
                        and name not in extra.get(ref[0], []):
                    extra.setdefault(ref[0], []).append(name)
        extra_groups = []
        self.extra_refs = {(inst, name) for inst, names in extra.items() for name in names}
        for inst, names in extra.items():
            extra_groups.append((inst, names, len(index)))
            for name in names:
                index[(inst, name)] = len(index)
        n_s = len(index)
        for dst, src in fed_by.items():     # a connected input reads as the value transferred to it
            index.setdefault(dst, index[src])
        self.index = index
        self.S = (c_double * max(n_s, 1))()
        self.S_np = np.frombuffer(self.S, dtype=np.float64)

        # I: connected inputs grouped by (level of their source, target instance), in value-reference order
        write_groups = []                        # (level, inst, [inputs], [S indices of their sources])
        for lv in range(self.max_level + 1):
            for inst in insts:
                ins = sorted([d[1] for _, d in connections if d[0] == inst and write_level(d) == lv],
                             key=lambda n: system.value_order(inst, n))
                if ins:
                    write_groups.append((lv, inst, ins, [index[fed_by[(inst, n)]] for n in ins]))
        n_i = sum(len(g[2]) for g in write_groups)
        self.I = (c_double * max(n_i, 1))()
        self.I_np = np.frombuffer(self.I, dtype=np.float64)

        def vrs(inst, names):           # one per scalar, one per FMI 3.0 array (its elements follow in names)
            refs = system.call_value_references(inst, names)
            return (c_uint * len(refs))(*refs)

        apis = system.apis
        self._reads = [(lv, call(apis[inst], "get", inst, "Real", vrs(inst, outs),
                                 self._view(self.S, index[(inst, outs[0])], len(outs))))
                       for lv, inst, outs in read_groups]
        self.extra_reads = [call(apis[inst], "get", inst, "Real", vrs(inst, names),
                                 self._view(self.S, off, len(names)))
                            for inst, names, off in extra_groups]
        self._writes = []                        # (level, Call, moves, takes)
        off = 0
        for lv, inst, ins, src in write_groups:
            moves, takes = [], []
            if src == list(range(src[0], src[0] + len(src))):
                buf = self._view(self.S, src[0], len(src))       # contiguous in S: no copy
            else:
                buf = self._view(self.I, off, len(src))
                pieces = runs(src)
                if len(pieces) <= MAX_MOVE_RUNS:
                    moves = [(ctypes.addressof(self.I) + (off + j) * _DSIZE, ctypes.addressof(self.S) + s * _DSIZE,
                              n * _DSIZE) for j, s, n in pieces]
                else:
                    takes = [(np.array(src, dtype=np.intp), self.I_np[off:off + len(src)])]
            self._writes.append((lv, call(apis[inst], "set", inst, "Real", vrs(inst, ins), buf), moves, takes))
            off += len(src)

    @staticmethod
    def _view(buf, offset, n):
        return (c_double * n).from_buffer(buf, offset * _DSIZE)

    def index_of(self, ref: tuple[str, str]) -> int:
        return self.index[ref]

    def stage(self, levels) -> Stage:
        """The reads and writes of the given dependency levels as one stage."""
        st = Stage()
        st.reads = [c for lv, c in self._reads if lv in levels]
        for lv, call, moves, takes in self._writes:
            if lv in levels:
                st.moves += moves
                st.takes += takes
                st.writes.append(call)
        return st

    def dependency_stages(self) -> list[Stage]:
        return [self.stage({lv}) for lv in range(self.max_level + 1)]


class DependencyOrdering:
    """Reads and writes level by level: inputs at t_n are set from outputs consistent with them."""
    name = "dependencies"

    @staticmethod
    def step_stages(layout: Layout) -> list[Stage]:
        return layout.dependency_stages()


class JacobiOrdering:
    """All outputs read (on the previous inputs), then all inputs set: one step of delay per feedthrough."""
    name = "jacobi"

    @staticmethod
    def step_stages(layout: Layout) -> list[Stage]:
        return [layout.stage(set(range(layout.max_level + 1)))]


ALGORITHMS = {a.name: a for a in (DependencyOrdering, JacobiOrdering)}


class DiscreteLayout:
    """The transfers and the observed values of the variables that are not Real (see the module doc).

    ``transfers``: [Call or Convert]: fmi2Get<Type> on a source instance and fmi2Set<Type> on a target
    instance with the same buffer (or with a Convert between two buffers: C types that differ between FMI
    2.0 and FMI 3.0, a Float32 into a Float64, an integer into a wider one); ``reads``: [Call] fmi2Get<Type>
    of the observed variables (one per instance and FMI type); ``values``: {(inst, name): (buffer,
    position, reader)} where an observed value is after those reads (``reader(buffer, position)``: its
    Python value, :func:`fmikit.binding.reader`).
    """

    def __init__(self, system, observed):
        vr = system.value_reference
        apis = system.apis
        groups: dict[tuple, list] = {}
        for src, dst in system.connections:
            t = system._vars[src[0]][src[1]].type
            if t != "Real":
                target = system._vars[dst[0]][dst[1]].type
                groups.setdefault((src[0], dst[0], t, target), []).append((src[1], dst[1]))
        self.transfers: list = []
        for (si, di, kind, target), pairs in groups.items():
            pairs.sort(key=lambda p: vr(di, p[1]))
            n = len(pairs)
            get_buf = value_buffer(apis[si], kind, n)
            same = target == kind and apis[di].ctype[target] is apis[si].ctype[kind]
            set_buf = get_buf if same else value_buffer(apis[di], target, n)
            self.transfers.append(call(apis[si], "get", si, kind, (c_uint * n)(*[vr(si, a) for a, _ in pairs]),
                                       get_buf))
            if set_buf is not get_buf:
                self.transfers.append(Convert(set_buf, get_buf))
            self.transfers.append(call(apis[di], "set", di, target, (c_uint * n)(*[vr(di, b) for _, b in pairs]),
                                       set_buf))
        wanted: dict[tuple, list] = {}
        for ref in observed:
            v = system._vars[ref[0]][ref[1]]
            if v.type != "Real" and ref not in wanted.get((ref[0], v.type), []):
                wanted.setdefault((ref[0], v.type), []).append(ref)
        self.reads = []
        self.values: dict[tuple[str, str], tuple] = {}
        for (inst, kind), refs in wanted.items():
            buf = value_buffer(apis[inst], kind, len(refs))
            self.reads.append(call(apis[inst], "get", inst, kind, (c_uint * len(refs))(*[vr(*r) for r in refs]), buf))
            for k, r in enumerate(refs):
                self.values[r] = (buf, k, reader(kind))
