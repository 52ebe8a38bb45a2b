"""The conformance checks of values and steps: each takes a :class:`~.library.Library` and the options and
returns a one-line summary; a requirement of the standard that does not hold raises
:class:`~.rules.Failure`, a house rule that does not hold is advice (:meth:`Library.advise`), calls outside
the FMI contract run in :meth:`Library.beyond` blocks. Messages are made in the FMU's FMI version's words
(:meth:`Library.name`, :meth:`Library.status`)."""
from __future__ import annotations

import math
import re
from contextlib import nullcontext

from . import values as V
from .library import ERROR, H, OK, WARNING, refused
from .rules import expect, expect_house

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?|inf)")


def numbers_in(text):
    out = set()
    for m in _NUMBER.findall(text):
        try:
            out.add(float(m))
        except ValueError:
            pass
    return out


def fmt(x):
    if isinstance(x, list):
        return repr(x) if len(x) <= 4 else f"[{x[0]!r}, ... ({len(x)} values)]"
    return repr(x)


def judge_refusal(lib, inst, port, bad, label, mark, call, st):
    """House rule invalid-values-refused on a refused value: an error status (not a discard), a message naming
    the variable and the value and, for a finite value, the violated bound."""
    if st != ERROR:
        lib.advise("invalid-values-refused", f"{label}: {call} returned {lib.status(st)}; the house rule asks "
                                             f"for {lib.status(ERROR)}")
    said = inst.messages(mark)
    text = said[0] if said else ""
    first = bad[0] if isinstance(bad, list) else bad
    if not (port.name in text and any(s in text for s in V.spellings(first))):
        lib.advise("invalid-values-refused", f"{label}: the message does not name the variable and the value: "
                                             f"{text!r}")
        return
    bound = V.violated_bound(port, first)
    if bound is not None and float(bound) not in numbers_in(text):
        lib.advise("invalid-values-refused", f"{label}: the message does not state the violated bound "
                                             f"{bound!r}: {text!r}")


def _initialized(lib, name, parameters=None):
    inst = lib.instantiate(name)
    st = inst.initialize(parameters)
    expect(st <= WARNING, f"initialization at the start values returned {lib.status(st)}: {inst.messages()[-1:]}",
           "initialize")
    return inst


# ------------------------------------------------------------------------------------------------------
# parameter-bounds

def _bad_parameter(lib, port, bad):
    """One invalid value of ``port`` on a new instance: the status that refused it (None: accepted)."""
    label = f"{port.name} = {fmt(bad)}"
    inst = lib.instantiate("bad_param")
    try:
        with lib.reaction("invalid-values-refused"):
            st = inst.setup()
            expect(st <= WARNING, f"{lib.name('setup')} returned {lib.status(st)}", "initialize")
            mark = inst.mark()
            calls = [(lib.setter(port), lambda: inst.set(**{port.name: bad})), (lib.name("enter"), inst.enter),
                     (lib.name("exit"), inst.exit)]
            done = []
            for call, fn in calls:
                st = fn()
                done.append(f"{call} {lib.status(st)}")
                if refused(st):
                    break
            if not refused(st):
                lib.advise("invalid-values-refused", f"{label} accepted ({', '.join(done)})")
                return None
            judge_refusal(lib, inst, port, bad, label, mark, call, st)
            answer = st
        with lib.beyond("wrong-calls-refused"):
            st = inst.step(0.0, H)
            expect_house(st == ERROR, f"{label}: {lib.name('do_step')} on the instance whose initialization "
                                      f"failed returned {lib.status(st)}", "wrong-calls-refused")
            if lib.output_ports:
                st, _ = inst.outputs()
                expect_house(st == ERROR, f"{label}: reading the outputs of the instance whose initialization "
                                          f"failed returned {lib.status(st)}", "wrong-calls-refused")
        return answer
    finally:
        inst.free()


def check_parameter_bounds(lib, options):
    ports = lib.checked_parameters
    if not ports:
        return "no parameter has values outside its declarations: nothing to check" + lib.driven_note()
    n, answers, example = 0, {}, None
    for port in ports:
        for bad in V.invalid_values(port):
            n += 1
            st = _bad_parameter(lib, port, bad)
            if st is not None:
                answers[lib.status(st)] = answers.get(lib.status(st), 0) + 1
                example = example or (port, bad)
    beside = ""
    if example is not None:
        port, bad = example
        good, other = lib.instantiate("good"), lib.instantiate("bad")
        try:
            with lib.reaction("invalid-values-refused"):
                other.initialize({port.name: bad})
            st = good.initialize()
            expect(st <= WARNING, f"an instance beside one that refused {port.name} = {fmt(bad)}: initialization "
                                  f"returned {lib.status(st)}: {good.messages()}", "status")
            st = good.step(0.0, H)
            expect(st <= WARNING, f"an instance beside one that refused a value: {lib.name('do_step')} returned "
                                  f"{lib.status(st)}", "status")
            st, vals = good.outputs()
            expect(st <= WARNING, f"an instance beside one that refused a value: its outputs are {lib.status(st)}",
                   "status")
            if not V.finite(vals):
                lib.advise("finite-outputs", f"outputs of a good instance at the start values: {vals}")
            beside = "; an instance beside a refused one is unaffected"
        finally:
            good.free()
            other.free()
    refusals = sum(answers.values())
    how = f" ({', '.join(f'{k}: {v}' for k, v in answers.items())})" if answers else ""
    return (f"{n} values outside the declarations of {len(ports)} parameters: {refusals} refused{how}, each with a "
            f"logged message{beside}" + lib.driven_note())


# ------------------------------------------------------------------------------------------------------
# non-finite-inputs (every input's values outside its declarations)

def check_non_finite_inputs(lib, options):
    probes = [(p, bad) for p in lib.input_ports for bad in V.invalid_values(p)]
    if not probes:
        return "no input has values outside its declarations: nothing to check" + lib.driven_note()
    inst = _initialized(lib, "invalid_inputs")
    refusals, after = 0, None
    try:
        st, before = inst.outputs()
        expect(st <= WARNING, f"reading the outputs after initialization returned {lib.status(st)}", "values")
        st, inputs_before = inst.get(*[p.name for p in lib.input_ports])
        expect(st <= WARNING, f"reading the inputs after initialization returned {lib.status(st)}", "values")
        previous = dict(zip([p.name for p in lib.input_ports], inputs_before))
        for port, bad in probes:
            label = f"input {port.name} = {fmt(bad)}"
            with lib.beyond("usable-after-refusal") if after else nullcontext(), \
                    lib.reaction("invalid-values-refused"):
                mark = inst.mark()
                st = inst.set(**{port.name: bad})
                if not refused(st):
                    lib.advise("invalid-values-refused", f"{label}: {lib.setter(port)} returned {lib.status(st)}")
                    st = inst.set(**{port.name: previous[port.name]})
                    expect(st <= WARNING, f"input {port.name} = {fmt(previous[port.name])} (its value before): "
                                          f"{lib.setter(port)} returned {lib.status(st)}", "values")
                    continue
                refusals += 1
                if not after:           # after a refusal, the next ones are judged for usability only
                    judge_refusal(lib, inst, port, bad, label, mark, lib.setter(port), st)
                after = after or label
                with lib.beyond("usable-after-refusal"):
                    st, now = inst.get(port.name)
                    expect_house(st == OK and V.same(now[0], previous[port.name]),
                                 f"{label}: after the refusal the input reads {lib.status(st)} {now}, not its "
                                 f"previous {fmt(previous[port.name])}", "usable-after-refusal")
                    st, vals = inst.outputs()
                    expect_house(st == OK and V.same(vals, before), f"{label}: after the refusal the outputs are "
                                 f"{lib.status(st)} {vals}, not the previous {before}", "usable-after-refusal")
        floats = [p for p in lib.input_ports if p.is_float and not p.array and p is not lib.input_ports[0]]
        if floats:          # one call with a valid and a NaN input: refused as a whole
            first, last = lib.input_ports[0], floats[-1]
            with lib.beyond("usable-after-refusal") if after else nullcontext(), \
                    lib.reaction("invalid-values-refused"):
                st = inst.set(**{first.name: previous[first.name], last.name: math.nan})
                if not refused(st):
                    lib.advise("invalid-values-refused", f"one call setting {first.name} (valid) and {last.name} = "
                                                         f"nan returned {lib.status(st)}")
                    st = inst.set(**{last.name: previous[last.name]})
                    expect(st <= WARNING, f"input {last.name} = {fmt(previous[last.name])} (its value before): "
                                          f"{lib.setter(last)} returned {lib.status(st)}", "values")
                else:
                    after = after or "a call with a NaN input"
        with lib.beyond("usable-after-refusal") if after else nullcontext():
            st = inst.step(0.0, H)
            expect(st <= WARNING, f"{lib.name('do_step')}(0.0, {H}) after the probes returned {lib.status(st)}: "
                                  f"{inst.messages()[-1:]}", "do-step")
            st, vals = inst.outputs()
            expect(st <= WARNING, f"the outputs after the step are {lib.status(st)}", "values")
            if not V.finite(vals):
                lib.advise("finite-outputs", f"outputs after the probes and a step: {vals}")
    finally:
        inst.free()
    return (f"{len(probes)} values outside the declarations of {len(lib.input_ports)} inputs: {refusals} refused"
            + lib.driven_note())


# ------------------------------------------------------------------------------------------------------
# extreme-inputs (valid values at the edges)

def check_extreme_inputs(lib, options):
    edges = {p.name: V.extreme_values(p) for p in lib.input_ports}
    edges = {k: xs for k, xs in edges.items() if xs}
    if not edges:
        return "no numeric input: nothing to check" + lib.driven_note()
    rounds, errors = max(len(xs) for xs in edges.values()), 0
    for k in range(rounds):
        values = {name: xs[k % len(xs)] for name, xs in edges.items()}
        inst = _initialized(lib, "extreme")
        try:
            st = inst.set(**values)
            if refused(st):
                errors += 1
                continue
            t = 0.0
            for _ in range(5):
                st = inst.step(t, H)
                if refused(st):
                    errors += 1
                    break
                t += H
                st, vals = inst.outputs()
                if refused(st):
                    errors += 1
                    break
                if not V.finite(vals):
                    lib.advise("finite-outputs", f"inputs {values}: {lib.status(st)} with outputs {vals}")
        finally:
            inst.free()
    return (f"{rounds} rounds of inputs at the edges of their declarations ({len(edges)} inputs): only defined "
            f"statuses, a message with every error ({errors} refused)" + lib.driven_note())


# ------------------------------------------------------------------------------------------------------
# step-sizes

def check_step_sizes(lib, options):
    variable = bool(lib.cs.canHandleVariableCommunicationStepSize)
    steps = (H, 2.5e-4, 3e-3) if variable else (H, H, H)
    inst = _initialized(lib, "goodstep")
    try:
        t = 0.0
        for h in steps:
            st = inst.step(t, h)
            expect(st <= WARNING, f"{lib.name('do_step')}({t}, {h}) returned {lib.status(st)}: "
                                  f"{inst.messages()[-1:]}", "do-step")
            t += h
    finally:
        inst.free()
    refusals = 0
    for h in (0.0, -H, math.nan, math.inf):            # +inf last: an FMU may loop for ever on it
        inst = _initialized(lib, "badstep")        # a new instance each: a refused step may end it
        try:
            with lib.beyond("bad-steps-refused"):
                st = inst.step(0.0, h)
                expect_house(st == ERROR, f"{lib.name('do_step')}(0.0, {h!r}) returned {lib.status(st)}",
                             "bad-steps-refused")
                refusals += 1
        finally:
            inst.free()
    sizes = ", ".join(map(str, steps))
    return (f"steps {sizes} s: {lib.status(OK)}; steps 0, < 0, nan, inf: {refusals} of 4 refused"
            + ("" if variable else " (canHandleVariableCommunicationStepSize is false: one step size)"))


# ------------------------------------------------------------------------------------------------------
# wrong-state-calls

def check_wrong_state_calls(lib, options):
    refusals = []

    def probe(what, prepare, call):
        inst = lib.instantiate("wrongstate")
        try:
            prepare(inst)
            with lib.beyond("wrong-calls-refused"):
                st = call(inst)
                expect_house(st == ERROR, f"{what} returned {lib.status(st)}", "wrong-calls-refused")
                refusals.append(what)
        finally:
            inst.free()

    def initialize(inst):
        st = inst.initialize()
        expect(st <= WARNING, f"initialization returned {lib.status(st)}: {inst.messages()[-1:]}", "initialize")

    def enter(inst):
        expect(max(inst.setup(), inst.enter()) <= WARNING, "setting up and entering initialization failed",
               "initialize")

    step = lib.name("do_step")
    probe(f"{step} before initialization", lambda i: None, lambda i: i.step(0.0, H))
    probe(f"{step} in initialization mode", enter, lambda i: i.step(0.0, H))
    fixed = [p for p in lib.parameter_ports if p.variability == "fixed"]
    if fixed:
        p = fixed[0]
        probe(f"setting the fixed parameter {p.name} after initialization", initialize,
              lambda i: i.set(**{p.name: V.start_value(p)}))
    if lib.output_ports:
        p = lib.output_ports[0]
        probe(f"setting the output {p.name}", initialize, lambda i: i.set(**{p.name: V.valid_value(p, _rng())}))
    kind = "Real"
    missing = max(v.valueReference for v in lib.md.modelVariables) + 1000
    probe(f"{lib.api.function('set', kind)} of value reference {missing}", initialize,
          lambda i: i.set_vr([missing], [0.0], kind))
    probe(f"{lib.api.function('get', kind)} of value reference {missing}", initialize,
          lambda i: i.get_vr([missing], kind)[0])
    return f"{lib.status(ERROR)} for: " + "; ".join(refusals) if refusals else "no wrong call was refused"


def _rng():
    import random
    return random.Random(0)


# ------------------------------------------------------------------------------------------------------
# state-machine

def check_state_machine(lib, options):
    """The co-simulation state machine (FMI 2.0's; FMI 3.0's without Event Mode): a call the state does not
    allow is refused (house rule wrong-calls-refused: the standard asks the importer not to make it)."""
    refusals = []

    def probe(what, prepare, call):
        inst = lib.instantiate("fsm")
        try:
            st = prepare(inst)
            expect(st <= WARNING, f"{what}: the calls before it returned {lib.status(st)}: {inst.messages()}",
                   "initialize")
            with lib.beyond("wrong-calls-refused"):
                st = call(inst)
                expect_house(st == ERROR, f"{what} returned {lib.status(st)}", "wrong-calls-refused")
                refusals.append(what)
        finally:
            inst.free()

    n = lib.name
    if lib.version == 3:
        probe(f"{n('exit')} in Instantiated", lambda i: OK, lambda i: i.exit())
        probe(f"{n('do_step')} in Instantiated", lambda i: OK, lambda i: i.step(0.0, H))
        probe(f"{n('enter')} in Initialization Mode", lambda i: i.enter(), lambda i: i.enter())
        probe(f"{n('do_step')} in Initialization Mode", lambda i: i.enter(), lambda i: i.step(0.0, H))
        probe(f"{n('enter')} in Step Mode", lambda i: i.initialize(), lambda i: i.enter())
        probe(f"{n('do_step')} in Terminated", lambda i: max(i.initialize(), i.terminate()), lambda i: i.step(0.0, H))
    else:
        probe(f"{n('exit')} without {n('enter')}", lambda i: i.setup(), lambda i: i.exit())
        probe(f"{n('enter')} twice", lambda i: max(i.setup(), i.enter()), lambda i: i.enter())
        probe(f"{n('setup')} after initialization", lambda i: i.initialize(), lambda i: i.setup())
        probe(f"{n('do_step')} after {n('terminate')}", lambda i: max(i.initialize(), i.terminate()),
              lambda i: i.step(0.0, H))
    total = 6 if lib.version == 3 else 4
    return (f"{len(refusals)} of {total} calls the state does not allow refused with {lib.status(ERROR)}"
            + (": " + "; ".join(refusals) if refusals else ""))

