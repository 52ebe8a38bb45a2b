"""The conformance checks of FMU states, reset, lifecycles and random driving (see :mod:`.checks` for the
conventions)."""
from __future__ import annotations

import math
import random
import sys
import time
from pathlib import Path

from . import values as V
from .checks import fmt
from .library import ERROR, H, OK, WARNING, Library, refused
from .rules import NotChecked, expect, expect_house

LIFECYCLES = 300
WARMUP_CYCLES = 30
RSS_LIMIT_MB = 20.0
EXAMPLES = 40


def _init(lib, inst, parameters=None):
    st = inst.initialize(parameters)
    expect(st <= WARNING, f"initialization returned {lib.status(st)}: {inst.messages()[-1:]}", "initialize")


def _ok(lib, st, what, clause="fmu-state"):
    expect(st <= WARNING, f"{what} returned {lib.status(st)}", clause)


# ------------------------------------------------------------------------------------------------------
# fmu-state

def check_fmu_state(lib, options):
    cs, n = lib.cs, lib.name
    if not cs.canGetAndSetFMUstate:
        return f"{n('can_get_set_state')} not declared: nothing to check"
    inst = lib.instantiate("state")
    try:
        _init(lib, inst)
        warm = inst.drive("warm", 25, 0.0)
        st, s = inst.get_state()
        _ok(lib, st, n("get_state"))
        st, at_snapshot = inst.outputs()
        expect(V.same(at_snapshot, warm[-1]), f"reading the outputs after {n('get_state')} changed them", "fmu-state")
        frozen = None
        if cs.canSerializeFMUstate:
            st, frozen = inst.serialize(s)
            _ok(lib, st, n("serialize"))
        first = inst.drive("run", 40, 25 * H)
        if frozen is not None:
            st, again = inst.serialize(s)
            expect(again == frozen, "the stored state changed when the instance stepped on (aliasing)", "fmu-state")
        _ok(lib, inst.set_state(s), n("set_state"))
        st, restored = inst.outputs()
        expect(V.same(restored, at_snapshot), f"outputs after {n('set_state')} differ from those at the snapshot",
               "fmu-state")
        second = inst.drive("run", 40, 25 * H)
        expect(V.same(first, second), f"the continuation after restoring differs: {first[-1]} vs {second[-1]}",
               "fmu-state")
        _ok(lib, inst.set_state(s), n("set_state"))
        expect(V.same(inst.drive("run", 40, 25 * H), first), "a state restored a second time does not reproduce "
                                                             "the continuation", "fmu-state")
        _ok(lib, inst.free_state(s), n("free_state"))
    finally:
        inst.free()
    if not cs.canSerializeFMUstate:
        return f"get/step/set/step bit-identical ({n('can_serialize')} not declared)"
    data, first, params = _serialized_run(lib)
    for fresh_initialized in (True, False):
        dst = lib.instantiate("ser_dst")
        try:
            if fresh_initialized:
                _init(lib, dst)
            st, s2 = dst.deserialize(data)
            _ok(lib, st, n("deserialize"))
            _ok(lib, dst.set_state(s2), f"{n('set_state')} of a deserialized state")
            again = dst.drive("run", 30, 15 * H)
            expect(V.same(again, first), f"a {'initialized' if fresh_initialized else 'new'} instance given the "
                                         f"serialized state diverges: {again[-1]} vs {first[-1]}", "fmu-state")
            dst.free_state(s2)
        finally:
            dst.free()
    return (f"get/step/set/step bit-identical, restorable twice, not aliased; a {len(data)}-byte serialized state "
            f"({len(params)} non-default parameters) continues bit for bit in a fresh instance")


def _serialized_run(lib):
    """(serialized state after 15 steps with non-default parameters, the 30 steps that follow, parameters)."""
    params = lib.nondefault_parameters()
    src = lib.instantiate("ser_src")
    try:
        if refused(src.initialize(params)):
            src.free()
            src, params = lib.instantiate("ser_src"), {}
            _init(lib, src)
        src.drive("warm", 15, 0.0)
        st, s = src.get_state()
        _ok(lib, st, lib.name("get_state"))
        st, data = src.serialize(s)
        _ok(lib, st, lib.name("serialize"))
        expect(data, f"{lib.name('serialize')} gave no bytes", "fmu-state")
        first = src.drive("run", 30, 15 * H)
        src.free_state(s)
    finally:
        src.free()
    return data, first, params


# ------------------------------------------------------------------------------------------------------
# foreign-state

def _foreign_blob(lib, foreign):
    """(label, the serialized state of another FMU), or None when it has none to give."""
    try:
        other = Library(foreign)
    except Exception:  # noqa: BLE001 - a partner that cannot give a state gives none
        return None
    if not (other.cs.canGetAndSetFMUstate and other.cs.canSerializeFMUstate):
        return None
    o = other.instantiate("foreign")
    try:
        if refused(o.initialize()):
            return None
        o.drive("f", 3, 0.0)
        st, s = o.get_state()
        st2, data = o.serialize(s)
        o.free_state(s)
        return (f"state of {other.model}", data) if max(st, st2) <= WARNING else None
    finally:
        o.free()


def check_foreign_state(lib, options):
    cs, n = lib.cs, lib.name
    if not (cs.canGetAndSetFMUstate and cs.canSerializeFMUstate):
        return f"{n('can_serialize')} not declared: nothing to check"
    blobs = {"garbage": b"not a state \x00\xff", "empty": b"\x00"}
    inst = lib.instantiate("own")
    try:
        _init(lib, inst)
        st, s = inst.get_state()
        _ok(lib, st, n("get_state"))
        st, own = inst.serialize(s)
        _ok(lib, st, n("serialize"))
        inst.free_state(s)
        blobs["truncated"] = own[: len(own) // 2]
    finally:
        inst.free()
    foreign = options.get("foreign")
    if foreign and Path(foreign).resolve() != lib.path.resolve():
        got = _foreign_blob(lib, foreign)
        if got:
            blobs[got[0]] = got[1]
    refusals = []
    inst = lib.instantiate("target")
    try:
        _init(lib, inst)
        inst.drive("t", 3, 0.0)
        st, before = inst.outputs()
        _ok(lib, st, "reading the outputs", "values")
        for what, blob in blobs.items():
            with lib.beyond("foreign-states-refused"):
                mark = inst.mark()
                st, s = inst.deserialize(blob)
                if st == OK:
                    st = inst.set_state(s)
                    inst.free_state(s)
                expect_house(st == ERROR, f"{what}: {n('deserialize')}/{n('set_state')} returned {lib.status(st)}",
                             "foreign-states-refused")
                expect_house(inst.messages(mark), f"{what}: refused without a message", "foreign-states-refused")
                refusals.append(what)
                with lib.beyond("usable-after-refusal"):
                    st, now = inst.outputs()
                    expect_house(st == OK and V.same(now, before), f"{what}: after the refused state the outputs "
                                 f"are {lib.status(st)} {now}, not {before}", "usable-after-refusal")
        with lib.beyond("usable-after-refusal"):
            st = inst.step(3 * H, H)
            expect_house(st <= WARNING, f"{n('do_step')} after the refused states returned {lib.status(st)}",
                         "usable-after-refusal")
    finally:
        inst.free()
    return f"{len(refusals)} of {len(blobs)} states not of this FMU refused, the instance unchanged: " + \
        ", ".join(blobs)


# ------------------------------------------------------------------------------------------------------
# reset

def check_reset(lib, options):
    n = lib.name
    params = lib.nondefault_parameters()
    a, fresh = lib.instantiate("reset_a"), lib.instantiate("reset_fresh")
    try:
        if refused(a.initialize(params)):
            _ok(lib, a.reset(), n("reset"), "initialize")
            params = {}
            _init(lib, a)
        a.drive("before", 5, 0.0)
        _ok(lib, a.reset(), f"{n('reset')} after stepping", "initialize")
        _init(lib, a)
        _init(lib, fresh)
        st, after_reset = a.outputs()
        st2, first = fresh.outputs()
        expect(V.same(after_reset, first), f"after {n('reset')}: {after_reset} vs a fresh instance {first}",
               "initialize")
        expect(V.same(a.drive("after", 10, 0.0), fresh.drive("after", 10, 0.0)),
               f"after {n('reset')} the instance diverges from a fresh one", "initialize")
        cleared = ""
        if lib.checked_parameters:
            port = lib.checked_parameters[0]
            bad = V.invalid_values(port)[0]
            _ok(lib, a.reset(), n("reset"), "initialize")
            with lib.reaction("invalid-values-refused"):
                st = a.initialize({port.name: bad})
            if refused(st):
                _ok(lib, a.reset(), f"{n('reset')} after {lib.status(st)}", "status")
                _init(lib, a)
                _ok(lib, a.step(0.0, H), f"{n('do_step')} after {n('reset')} from an error", "status")
                cleared = f"; {n('reset')} clears an error"
            else:
                lib.advise("invalid-values-refused", f"{port.name} = {fmt(bad)} accepted at initialization")
                cleared = f"; no error to clear ({port.name} = {fmt(bad)} was accepted)"
    finally:
        a.free()
        fresh.free()
    return (f"{n('reset')} with {len(params)} non-default parameters, then the start values: equal to a fresh "
            f"instance{cleared}")


# ------------------------------------------------------------------------------------------------------
# lifecycles

def _rss_mb():
    import resource
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def check_lifecycles(lib, options):
    count = int(options.get("cycles", LIFECYCLES))
    inputs = lib.generic_inputs(random.Random(0))

    def cycle():
        inst = lib.instantiate("cycle")
        try:
            _init(lib, inst)
            if inputs:
                _ok(lib, inst.set(**inputs), "setting the inputs", "values")
            _ok(lib, inst.step(0.0, H), lib.name("do_step"), "do-step")
            st, vals = inst.outputs()
            _ok(lib, st, "reading the outputs", "values")
            if not V.finite(vals):
                lib.advise("finite-outputs", f"outputs after one step: {vals}")
            _ok(lib, inst.terminate(), lib.name("terminate"), "initialize")
        finally:
            inst.free()
        del lib.messages[:]

    for _ in range(WARMUP_CYCLES):
        cycle()
    path0, rss0, t0 = len(sys.path), _rss_mb(), time.perf_counter()
    for _ in range(count):
        cycle()
    seconds, growth, path_growth = time.perf_counter() - t0, _rss_mb() - rss0, len(sys.path) - path0
    summary = f"{count} lifecycles in {seconds:.2f} s, RSS {rss0:.1f} MB +{growth:.2f} MB, sys.path +{path_growth}"
    expect(growth < RSS_LIMIT_MB, f"{summary}: resident memory grew by {RSS_LIMIT_MB} MB or more "
                                  f"({lib.name('free')} frees what an instance allocated)", "instantiate")
    expect(path_growth == 0, f"{summary}: the FMU adds to the host's sys.path at every instance", "instantiate")
    return summary


# ------------------------------------------------------------------------------------------------------
# random

def _valid_candidates(port):
    """The valid values the random check draws from for ``port`` (its start and values within its
    declarations; the edges are extreme-inputs')."""
    rng = random.Random(port.name)
    return [V.start_value(port)] + [V.valid_value(port, rng) for _ in range(4)]


def _valid(ports):
    """A strategy of {name: a valid value} of some of ``ports``."""
    from hypothesis import strategies as st
    return st.fixed_dictionaries({}, optional={p.name: st.sampled_from(_valid_candidates(p)) for p in ports})


def _one_bad(lib, settable):
    """A strategy of None (two draws in three: the example stays within the contract) or one thing outside
    it: ("parameter", name, value), ("input", name, value) or ("step", None, h); put at step k of the
    example (the integer drawn with it)."""
    from hypothesis import strategies as st
    bad = [("parameter", p.name, x) for p in settable for x in V.invalid_values(p)]
    bad += [("input", p.name, x) for p in lib.input_ports for x in V.invalid_values(p)]
    bad += [("step", None, h) for h in (0.0, -H, math.nan)]
    return st.one_of(st.none(), st.none(), st.tuples(st.sampled_from(bad), st.integers(0, 7)))


def check_random(lib, options):
    try:
        from hypothesis import HealthCheck, given, settings
        from hypothesis import strategies as st
    except ImportError:
        raise NotChecked("hypothesis is not installed") from None
    settable = [p for p in lib.parameter_ports if not p.array]
    valid_steps = st.sampled_from([H, 1e-6, 0.1] if lib.cs.canHandleVariableCommunicationStepSize else [H])
    steps = st.lists(st.tuples(_valid(lib.input_ports) if lib.input_ports else st.just({}), valid_steps), min_size=1,
                     max_size=8)
    counts = {"examples": 0, "stepped": 0, "refused": 0, "outside": 0}

    @settings(max_examples=int(options.get("examples", EXAMPLES)), deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(_valid(settable), steps, _one_bad(lib, settable))
    def prop(pvals, seq, bad):
        counts["examples"] += 1
        pvals, seq = dict(pvals), [(dict(v), h) for v, h in seq]
        if bad is not None:
            counts["outside"] += 1
            (kind, name, x), k = bad
            if kind == "parameter":
                pvals[name] = x
            else:
                vals, h = seq[min(k, len(seq) - 1)]
                seq[min(k, len(seq) - 1)] = ({**vals, name: x}, h) if kind == "input" else (vals, x)
        inst = lib.instantiate("prop")
        try:
            _random_example(lib, inst, pvals, seq, counts)
        finally:
            inst.free()
            del lib.messages[:]

    prop()
    return (f"{counts['examples']} random examples (parameters, inputs, steps; {counts['outside']} with a value or "
            f"step outside the contract): {counts['stepped']} steps taken, {counts['refused']} refusals, statuses "
            "as required")


def _random_example(lib, inst, pvals, seq, counts):
    """One example: stops at the first refused call (what follows an error is not required) or after the
    first value or step outside the contract that the FMU takes (it is judged by the house rules)."""
    invalid = {k: x for k, x in pvals.items() if not V.is_valid(lib.ports[k], x)}
    with lib.reaction("invalid-values-refused"):
        st = inst.initialize(pvals)
    if refused(st):
        counts["refused"] += 1
        return
    if invalid:         # the FMU runs outside its declarations from here on: nothing more is asked of it
        lib.advise("invalid-values-refused", f"parameters {invalid} accepted")
        return
    t = 0.0
    for vals, h in seq:
        bad = {k: x for k, x in vals.items() if not V.is_valid(lib.ports[k], x)}
        before = None
        if vals and lib.version == 2:       # FMI 2.0 reads outputs set from inputs at the same point
            st, before = inst.outputs()
            expect(st <= WARNING, f"reading the outputs returned {lib.status(st)}", "values")
        with lib.reaction("invalid-values-refused"):
            st = inst.set(**vals) if vals else OK
        if refused(st):
            counts["refused"] += 1
            return
        if bad:
            lib.advise("invalid-values-refused", f"inputs {bad} accepted")
            return
        if before is not None:
            _independence(lib, inst, vals, before)
        if not (h > 0 and math.isfinite(h)):
            with lib.beyond("bad-steps-refused"):
                st = inst.step(t, h)
                expect_house(st == ERROR, f"{lib.name('do_step')}({t}, {h!r}) returned {lib.status(st)}",
                             "bad-steps-refused")
            return
        st = inst.step(t, h)
        if refused(st):
            counts["refused"] += 1
            return
        counts["stepped"] += 1
        t += h
        st, out = inst.outputs()
        expect(st <= WARNING, f"reading the outputs after a step returned {lib.status(st)}", "values")
        if not V.finite(out):
            lib.advise("finite-outputs", f"{lib.status(st)} with outputs {out} after {fmt(vals)}, step {h}")
    expect(inst.terminate() <= WARNING, f"{lib.name('terminate')} returned an error", "initialize")


def _independence(lib, inst, vals, before):
    """Outputs ModelStructure declares independent of the inputs just set do not change (FMI 2.0)."""
    st, after = inst.outputs()
    if st > WARNING:
        return
    for k, port in enumerate(lib.output_ports):
        if not (lib.depends.get(port.name, set()) & set(vals)):
            expect(V.same(after[k], before[k]), f"{port.name} declared independent of {sorted(vals)} changed when "
                                                f"they were set ({before[k]!r} -> {after[k]!r})", "model-structure")
