"""FMI 2.0 / FMI 3.0 compliance report of any Co-Simulation FMUs (``python -m fmikit.check FMU ...``).

For each FMU, judged at ``--level standard`` (the default: what the standards require; fmikit's house rules
are printed as advice) or ``--level strict`` (the house rules are failures too):

1. the archive and its description (:mod:`fmikit.conformance.archive`): a malformed FMU gets one line;
2. ``fmpy validate_fmu`` (schema, ModelStructure, causality/variability/initial, start values) and
   fmu-manipulation-toolbox's ``fmutool -check`` ("not checked" when fmutool is not installed);
3. checks of the description the two miss: ``descriptions-units`` (units used are defined, units only on
   floats; house rule: every Real has a unit and every variable a description) and ``parameter-bounds``
   (parameters' start values inside [min, max], min <= max);
4. checks through the FMU, each in a worker process with a time limit (the conformance suite's workers):
   ``dependencies`` (each input perturbed alone at three generic operating points within its declarations:
   an output declared independent of it must change at none; house rule: one declared dependent must change
   at one at least; FMI 3.0 reads outputs after setting inputs in Initialization Mode only, as its Step Mode
   forbids it), the capability flags each checked when declared (``canGetAndSetFMUstate``,
   ``canSerializeFMUstate``, ``canHandleVariableCommunicationStepSize``,
   ``canBeInstantiatedOnlyOncePerProcess=false``), and ``default-experiment`` (the DefaultExperiment runs
   from the start values without an error status; an FMU that asks to end the simulation ends it there).

Exit code 0 only when every FMU passes every check at the level. ``--json FILE`` also writes the report.
The robustness properties (bad values, crashes, FMU state across instances, reset, memory) are
:mod:`fmikit.conformance`'s.
"""
from __future__ import annotations

import argparse
import json
import math
import shutil
import subprocess
import sys
import threading
import time
import zipfile
from concurrent.futures import ThreadPoolExecutor
from ctypes import byref, c_int
from pathlib import Path

from . import binding, types
from .conformance import run as run_checks
from .conformance import values as V
from .conformance.archive import Malformed, open_fmu
from .conformance.cli import report_text
from .conformance.library import DISCARD, WARNING, refused
from .conformance.result import Result
from .conformance.rules import LEVELS, STANDARD, NotChecked, clause, expect
from .conformance.rules import STRICT  # noqa: F401 - the level cosim/check.py and the tests judge by
from .modeldescription import open_bounds_of
from .spec import in_range, out_of_range, range_text

#: communication step of the capability checks (s) and number of steps
CAP_STEP = 1e-3
CAP_STEPS = 5
#: the default experiment runs at most this many steps, for at most this long (s)
MAX_EXPERIMENT_STEPS = 1_000_000
EXPERIMENT_BUDGET_S = 60.0
#: the default experiment's outputs are read at about this many points
EXPERIMENT_SAMPLES = 1000


class Report:
    """The results of one FMU, judged at ``level``."""

    def __init__(self, fmu, level=STANDARD, version=None):
        self.fmu, self.level, self.version = Path(fmu), level, version
        self.results: list[Result] = []

    def add(self, name, failures=(), advice=(), summary="", not_checked=None):
        self.results.append(Result(self.fmu, name, summary, failures, advice, not_checked, level=self.level))

    @property
    def ok(self):
        return bool(self.results) and all(r.ok for r in self.results)

    @property
    def items(self):
        """(check, ok, message) of every result (the check by its key: FMI 2.0's flag names)."""
        return [(r.check, r.ok, r.message) for r in self.results]

    def text(self):
        return report_text(self.fmu, self.results, self.level, self.version)

    def as_dict(self):
        return {"fmu": str(self.fmu), "ok": self.ok, "level": self.level, "fmi_version": self.version,
                "checks": [{"name": r.title, **r.as_dict()} for r in self.results]}


# ------------------------------------------------------------------------------------------------------
# third-party checkers

#: fmpy's validation parses the FMI schema with libxml2, whose schema parser is not thread-safe: two
#: FMUs checked in two threads (check_all) gave "Internal error: xmlSchemaPValAttrNodeValue" for valid FMUs
_VALIDATION_LOCK = threading.Lock()


def fmpy_validation(fmu):
    """(problems, or None when fmpy could not judge)."""
    from fmpy.validation import validate_fmu
    try:
        with _VALIDATION_LOCK:
            return validate_fmu(str(fmu))
    except Exception as e:  # noqa: BLE001
        return [f"validate_fmu raised {type(e).__name__}: {e}"]


def fmutool_check(fmu):
    """(ok, message); ok None when fmutool is not installed."""
    exe = Path(sys.executable).parent / "fmutool"
    found = str(exe) if exe.exists() else shutil.which("fmutool")
    if not found:
        return None, "fmutool (fmu-manipulation-toolbox) is not installed"
    try:
        p = subprocess.run([found, "-input", str(fmu), "-check"], capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.TimeoutExpired) as e:
        return None, f"fmutool could not run: {e}"
    out = (p.stdout + p.stderr).splitlines()
    errors = [ln.strip() for ln in out if ln.startswith("ERROR")]
    if p.returncode != 0 or errors:
        return False, f"exit {p.returncode}; " + "; ".join(errors or out[-3:])
    return True, "compliant, no semantic error"


# ------------------------------------------------------------------------------------------------------
# static checks of the description

def descriptions_and_units(opened):
    """(failures, advice, summary): units used must be defined and only floats may carry one (FMI 2.0
    §2.2.7 / FMI 3.0 §2.4.7); every float declaring a unit and every variable a description is a house rule."""
    md, version = opened.md, opened.version
    failures, advice = [], []
    defined = {u.name for u in md.unitDefinitions}
    n_float = 0
    for v in md.modelVariables:
        row = types.of_variable(version, v.type)
        if not (v.description or "").strip():
            advice.append(("units-descriptions", f"{v.name} ({v.type}) has no description"))
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None)
        if row is not None and row.is_float:
            n_float += 1
            if not unit:
                advice.append(("units-descriptions", f"{v.type} {v.name} declares no unit"))
            elif unit not in defined:
                failures.append(("model-variables", f"{v.type} {v.name}: unit '{unit}' is not defined in "
                                                    "UnitDefinitions"))
        elif v.unit:
            failures.append(("model-variables", f"{v.type} {v.name} carries a unit (FMI {version}.0: units on "
                                                f"{'Real' if version == 2 else 'float'} variables only)"))
    return failures, advice, f"{len(md.modelVariables)} variables, {n_float} floats with defined units"


def parameter_bounds(md, open_ends=None):
    """(ok, message): the parameters' start values inside their bounds (``open_ends``: {name: (min_open,
    max_open)}, the fmikit annotation; FMI's bounds are inclusive)."""
    failures, summary = _bound_failures(md, int(str(md.fmiVersion)[0]), open_ends)
    return not failures, "; ".join(m for _, m in failures) if failures else summary


def _bound_failures(md, version, open_ends=None):
    """(failures, summary) of :func:`parameter_bounds`."""
    open_ends = open_ends or {}
    failures, n = [], 0
    for v in md.modelVariables:
        row = types.of_variable(version, v.type)
        if v.causality != "parameter" or row is None or not row.ordered:
            continue
        try:
            port = V.Port(v, row, binding.size_of(v))
        except ValueError as e:
            failures.append(("model-variables", f"parameter {v.name}: {e}"))
            continue
        n += 1
        if port.start is None:
            failures.append(("model-variables", f"parameter {v.name} has no start value"))
            continue
        if port.lo is not None and port.hi is not None and port.lo > port.hi:
            failures.append(("model-variables", f"parameter {v.name}: min {port.lo} > max {port.hi}"))
        ends = open_ends.get(v.name, (False, False))
        for s in (port.start if port.array else [port.start]):
            if not in_range(s, port.lo, port.hi, *ends):
                allowed = range_text(port.lo, port.hi, *ends, kind="real" if row.is_float else "integer")
                unit = v.unit if row.is_float else None
                failures.append(("model-variables", f"start value: {out_of_range(v.name, s, unit, allowed)}"))
                break
    return failures, f"{n} parameters, starts inside [min, max]"


#: the clause each check of the description enforces
STATIC_CLAUSES = {"fmpy validate_fmu": "description", "fmutool -check": "description",
                  "descriptions-units": "model-variables", "parameter-bounds": "model-variables"}


def _static(report, opened):
    fmu = opened.path
    problems = fmpy_validation(fmu)
    report.add("fmpy validate_fmu", failures=[(clause(STATIC_CLAUSES["fmpy validate_fmu"], opened.version), p)
                                              for p in problems], summary="no problem")
    failures, advice, summary = descriptions_and_units(opened)
    report.add("descriptions-units", [(clause(c, opened.version), m) for c, m in failures], advice, summary)
    with zipfile.ZipFile(fmu) as z:
        ends = open_bounds_of(z.read("modelDescription.xml"))
    failures, summary = _bound_failures(opened.md, opened.version, ends)
    report.add("parameter-bounds", [(clause(c, opened.version), m) for c, m in failures], summary=summary)


# ------------------------------------------------------------------------------------------------------
# checks through the FMU (run in workers: FUNCTIONS)

def _float_inputs(lib):
    return [p for p in lib.input_ports if p.is_float]


def _unit(port):
    """The scale of a float input's generic offsets: a quarter of its range, else max(1, |start|)."""
    if port.lo is not None and port.hi is not None and port.hi > port.lo:
        return (port.hi - port.lo) / 4
    s = V.start_value(port)
    return max(1.0, abs(float(s[0] if port.array else s)))


def _shifted(port, base, offset):
    """``base`` (a value of ``port``) with its first element moved by ``offset`` and kept within bounds."""
    first = base[0] if port.array else base
    x = float(first) + offset
    if not V.valid_scalar(port, x):
        x = float(first) - offset
    x = V._clamp(port, x)
    return [x] + list(base[1:]) if port.array else x


def operating_point(lib):
    """{float input: its generic value}: start plus a distinct, non-zero offset each, within bounds."""
    op = {}
    for i, p in enumerate(_float_inputs(lib)):
        offset = (0.13 + 0.071 * i) * (-1) ** i * _unit(p)          # 0.13, -0.201, 0.272, ...
        op[p.name] = _shifted(p, V.start_value(p), offset)
    return op


class _Operated:
    """An instance initialized at the defaults with its float inputs at the operating point (FMI 3.0: kept in
    Initialization Mode when ``in_initialization``)."""

    def __init__(self, lib, name, op, in_initialization=False):
        self.lib, self.inst = lib, lib.instantiate(name)
        self.t = 0.0
        try:
            st = max(self.inst.setup(), self.inst.enter())
            expect(st <= WARNING, f"entering initialization returned {lib.status(st)}", "initialize")
            if in_initialization:
                self.set(op)
                return
            st = self.inst.exit()
            expect(st <= WARNING, f"{lib.name('exit')} returned {lib.status(st)}: {self.inst.messages()[-1:]}",
                   "initialize")
            self.set(op)
        except BaseException:
            self.inst.free()
            raise

    def set(self, values):
        if values:
            st = self.inst.set(**values)
            expect(st <= WARNING, f"setting inputs within their declarations returned {self.lib.status(st)}: "
                                  f"{self.inst.messages()[-1:]}", "values")

    def outputs(self):
        st, vals = self.inst.outputs()
        expect(st <= WARNING, f"reading the outputs returned {self.lib.status(st)}", "values")
        return vals

    def step(self, h):
        st = self.inst.step(self.t, h)
        expect(st <= WARNING, f"{self.lib.name('do_step')}({self.t}, {h}) returned {self.lib.status(st)}: "
                              f"{self.inst.messages()[-1:]}", "do-step")
        self.t += h
        return self.outputs()

    def close(self):
        self.inst.free()


def _changed(a, b):
    """An output changed: beyond rounding for a float, any change for the other types."""
    if isinstance(a, list) and isinstance(b, list):
        return any(_changed(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float):
        return not V.same(a, b) and abs(b - a) > 1e-12 * (1.0 + abs(a))
    return a != b


#: operating points of the dependency check: start + offset * scale (a saturating output may hide a
#: dependency at the largest offsets)
DEPENDENCY_SCALES = (1.0, 0.1, 0.01)


def _perturbations(lib, inst, op):
    """{(output, input)} of the changes seen when each input is moved alone, at every scale."""
    seen = set()
    floats = _float_inputs(lib)
    for scale in DEPENDENCY_SCALES:
        point = {p.name: _shifted(p, V.start_value(p), 0.0) for p in floats}
        for p in floats:
            base = V.start_value(p)
            first = float(base[0] if p.array else base)
            target = op[p.name][0] if p.array else op[p.name]
            point[p.name] = _shifted(p, base, (target - first) * scale)
        inst.set(point)
        y0 = inst.outputs()
        for p in floats:
            inst.set({p.name: _shifted(p, point[p.name], 1e-3 * _unit(p))})
            y1 = inst.outputs()
            inst.set({p.name: point[p.name]})
            seen |= {(o.name, p.name) for k, o in enumerate(lib.output_ports) if _changed(y0[k], y1[k])}
    inst.set(op)
    y0 = inst.outputs()
    for p in lib.input_ports:
        if p.is_float:
            continue
        x0 = inst.inst.get(p.name)[1][0]
        x1 = V.other_value(p, x0)
        if x1 is None:
            continue
        inst.set({p.name: x1})
        y1 = inst.outputs()
        inst.set({p.name: x0})
        seen |= {(o.name, p.name) for k, o in enumerate(lib.output_ports) if _changed(y0[k], y1[k])}
    return seen


def check_dependencies(lib, options):
    if not lib.input_ports:
        return "no inputs: nothing to perturb"
    if not lib.output_ports:
        return "no outputs fmikit reads: nothing to observe" + lib.driven_note()
    op = operating_point(lib)
    inst = _Operated(lib, "dependencies", op, in_initialization=lib.version == 3)
    try:
        y_op = inst.outputs()
        seen = _perturbations(lib, inst, op)
        back = inst.outputs()
    finally:
        inst.close()
    hidden = sorted((o, i) for o, i in seen if i not in lib.depends.get(o, set()))
    where = " (read in Initialization Mode)" if lib.version == 3 else ""
    expect(not hidden, "; ".join(f"{o} declared independent of {i} but changes{where}" for o, i in hidden),
           "model-structure")
    n_dep = n_seen = 0
    for o in lib.output_ports:
        for p in lib.input_ports:
            if p.name in lib.depends.get(o.name, set()):
                n_dep += 1
                n_seen += (o.name, p.name) in seen
                if (o.name, p.name) not in seen:
                    lib.advise("exact-dependencies", f"{o.name} declared dependent on {p.name} but does not change "
                                                     f"at any of {len(DEPENDENCY_SCALES)} operating points")
    expect(not any(_changed(a, b) for a, b in zip(back, y_op)), "outputs differ after restoring the operating point",
           "model-structure")
    visible = "visible" if n_seen == n_dep else f"declared, {n_seen} visible"
    return (f"{len(lib.input_ports)} inputs x {len(lib.output_ports)} outputs{where}: {n_dep} declared dependencies "
            f"{visible}, none hidden" + lib.driven_note())


def _steps(inst, n=CAP_STEPS, h=CAP_STEP):
    return [inst.step(h) for _ in range(n)]


def check_get_set_state(lib, options):
    n = lib.name
    if not lib.cs.canGetAndSetFMUstate:
        raise NotChecked(f"{n('can_get_set_state')} is not declared")
    inst = _Operated(lib, "check_state", operating_point(lib))
    try:
        _steps(inst)
        st, state = inst.inst.get_state()
        expect(st <= WARNING, f"{n('get_state')} returned {lib.status(st)}", "fmu-state")
        t = inst.t
        y1 = _steps(inst)
        expect(inst.inst.set_state(state) <= WARNING, f"{n('set_state')} failed", "fmu-state")
        inst.t = t
        y2 = _steps(inst)
        expect(V.same(y1, y2), f"outputs after restoring differ: {y1[-1]} vs {y2[-1]}", "fmu-state")
        inst.inst.free_state(state)
    finally:
        inst.close()
    return "get/step/set/step: identical outputs"


def check_serialize(lib, options):
    n = lib.name
    if not (lib.cs.canGetAndSetFMUstate and lib.cs.canSerializeFMUstate):
        raise NotChecked(f"{n('can_serialize')} is not declared")
    inst = _Operated(lib, "check_serialize", operating_point(lib))
    try:
        _steps(inst)
        st, state = inst.inst.get_state()
        expect(st <= WARNING, f"{n('get_state')} returned {lib.status(st)}", "fmu-state")
        t = inst.t
        y1 = _steps(inst)
        st, data = inst.inst.serialize(state)
        expect(st <= WARNING, f"{n('serialize')} returned {lib.status(st)}", "fmu-state")
        st, copy = inst.inst.deserialize(data)
        expect(st <= WARNING, f"{n('deserialize')} returned {lib.status(st)}", "fmu-state")
        expect(inst.inst.set_state(copy) <= WARNING, f"{n('set_state')} of the deserialized state failed", "fmu-state")
        inst.t = t
        y3 = _steps(inst)
        expect(V.same(y1, y3), f"outputs differ after deserializing: {y1[-1]} vs {y3[-1]}", "fmu-state")
        inst.inst.free_state(copy)
        inst.inst.free_state(state)
    finally:
        inst.close()
    return f"{len(data)}-byte round trip reproduces the continuation"


VARIABLE_STEPS = (1e-3, 2.5e-4, 3e-3, 1e-5, 7.5e-4)


def check_variable_step(lib, options):
    if not lib.cs.canHandleVariableCommunicationStepSize:
        raise NotChecked("canHandleVariableCommunicationStepSize is not declared")
    inst = _Operated(lib, "check_variable", operating_point(lib))
    try:
        ys = [inst.step(h) for h in VARIABLE_STEPS]
    finally:
        inst.close()
    if not V.finite(ys):
        lib.advise("finite-outputs", f"non-finite outputs with steps {VARIABLE_STEPS}: {ys[-1]}")
    return f"steps {', '.join(map(str, VARIABLE_STEPS))} s: {lib.status(0)}"


def check_instances(lib, options):
    if lib.cs.canBeInstantiatedOnlyOncePerProcess:
        raise NotChecked("canBeInstantiatedOnlyOncePerProcess is declared true: one instance per process")
    op = operating_point(lib)
    lone = _Operated(lib, "check_lone", op)
    try:
        y_lone = _steps(lone)
    finally:
        lone.close()
    a = _Operated(lib, "check_a", op)
    try:
        b = _Operated(lib, "check_b", op)
        try:
            ya, yb = [], []
            for _ in range(CAP_STEPS):
                ya.append(a.step(CAP_STEP))
                yb.append(b.step(CAP_STEP))
        finally:
            b.close()
    finally:
        a.close()
    expect(V.same(ya, yb) and V.same(ya, y_lone), f"instances disagree: {ya[-1]} / {yb[-1]} / lone {y_lone[-1]}",
           "capabilities")
    return "two live instances, interleaved: identical to a lone instance"


def _experiment(md):
    """(start, stop, step) of the DefaultExperiment (defaults: 0, start + 1, a thousandth of the interval); a
    failure naming the attribute when one is not a number (the schema's xs:double)."""
    de = md.defaultExperiment

    def number(attr, default):
        text = getattr(de, attr, None) if de is not None else None
        if text is None:
            return default
        try:
            return float(text)
        except (TypeError, ValueError):
            expect(False, f"DefaultExperiment {attr}={text!r} is not a number", "default-experiment")

    start = number("startTime", 0.0)
    stop = number("stopTime", start + 1.0)
    step = number("stepSize", (stop - start) / 1000)
    return start, stop, step


def _terminated(inst):
    """The FMU asked to end the simulation (FMI 2.0: fmi2Terminated; FMI 3.0: terminateSimulation)."""
    if inst.lib.version == 3:
        return bool(inst.inst.terminate_requested and inst.inst.terminate_requested.value)
    flag = c_int(0)
    st = inst.inst.function("fmi2GetBooleanStatus")(inst.inst.component, 3, byref(flag))  # 3: fmi2Terminated
    return st == 0 and bool(flag.value)


def check_default_experiment(lib, options):
    start, stop, step = _experiment(lib.md)
    expect(step > 0 and all(map(math.isfinite, (start, stop, step))) and stop >= start,
           f"DefaultExperiment [{start}, {stop}] s step {step} s cannot be run", "default-experiment")
    inst = lib.instantiate("experiment")
    try:
        st = inst.initialize(t0=start)
        expect(st <= WARNING, f"initialization at the start values returned {lib.status(st)}: "
                              f"{inst.messages()[-1:]}", "default-experiment")
        n_steps = int(round((stop - start) / step))
        every = max(1, n_steps // EXPERIMENT_SAMPLES)          # outputs read at about 1000 points
        do_step = inst.stepper(step)
        t0, t, k, rows, note = time.perf_counter(), start, 0, 0, ""
        nonfinite = None
        while k < min(n_steps, MAX_EXPERIMENT_STEPS):
            st = do_step(t)
            if st == DISCARD and _terminated(inst):
                k += 1
                note = f"; the FMU asked to end the simulation at t = {t + step:.12g} s, where the run ends"
                break
            expect(not refused(st), f"{lib.name('do_step')}({t:.12g}, {step}) returned {lib.status(st)}: "
                                    f"{inst.messages()[-1:]}", "default-experiment")
            k += 1
            t = start + k * step
            if k % every and k != n_steps:
                continue
            st, out = inst.outputs()
            rows += 1
            expect(st <= WARNING, f"reading the outputs at t = {t:.12g} s returned {lib.status(st)}", "values")
            if nonfinite is None and not V.finite(out):
                nonfinite = f"non-finite outputs at t = {t:.12g} s: {out}"
            if time.perf_counter() - t0 > EXPERIMENT_BUDGET_S:
                note = f"; stopped after {k} of {n_steps} steps ({EXPERIMENT_BUDGET_S:g} s budget)"
                break
        else:
            if n_steps > MAX_EXPERIMENT_STEPS:
                note = f"; the first {MAX_EXPERIMENT_STEPS} of {n_steps} steps"
        if nonfinite:
            lib.advise("finite-outputs", nonfinite)
    finally:
        inst.free()
    return (f"[{start}, {stop}] s step {step} s: {k} steps, outputs read in {rows} rows{note}"
            + lib.driven_note())


#: the checks through the FMU, run by fmikit.conformance's workers
FUNCTIONS = {
    "dependencies": check_dependencies,
    "canGetAndSetFMUstate": check_get_set_state,
    "canSerializeFMUstate": check_serialize,
    "canHandleVariableCommunicationStepSize": check_variable_step,
    "canBeInstantiatedOnlyOncePerProcess=false": check_instances,
    "default-experiment": check_default_experiment,
}
#: the checks named after a capability flag: the flag in the FMU's version's words (binding.NAMES)
TITLES = {"canGetAndSetFMUstate": "can_get_set_state", "canSerializeFMUstate": "can_serialize"}
CHECK_CLAUSES = {"dependencies": "model-structure", "canGetAndSetFMUstate": "fmu-state",
                 "canSerializeFMUstate": "fmu-state", "canHandleVariableCommunicationStepSize": "capabilities",
                 "canBeInstantiatedOnlyOncePerProcess=false": "capabilities",
                 "default-experiment": "default-experiment"}


def check_fmu(fmu, fmutool_result=None, level=STANDARD, time_limit=None) -> Report:
    """The report of ``fmu`` at ``level`` (``fmutool_result``: fmutool's (ok, message), when already run)."""
    fmu = Path(fmu)
    try:
        opened = open_fmu(fmu)
    except Malformed as e:
        report = Report(fmu, level)
        report.add("open", failures=[(clause(e.clause, e.version), e.line)])
        return report
    report = Report(fmu, level, opened.version)
    _static(report, opened)
    ok, message = fmutool_result or fmutool_check(fmu)
    report.add("fmutool -check", failures=[] if ok is not False else [(clause(STATIC_CLAUSES["fmutool -check"],
                                                                              opened.version), message)],
               summary=message, not_checked=message if ok is None else None)
    options = {"time_limit": time_limit} if time_limit else {}
    dynamic = run_checks(fmu, list(FUNCTIONS), module="fmikit.check", clauses=CHECK_CLAUSES, level=level, jobs=1,
                         **options)
    report.results += dynamic
    return report


def check_all(paths, jobs=6, level=STANDARD, time_limit=None, workers=2):
    """Reports of every FMU in ``paths``: fmutool runs in ``jobs`` parallel subprocesses first, then the
    FMUs are checked ``workers`` at a time (each in its own worker process)."""
    paths = [Path(p) for p in paths]

    def tool(p):
        try:
            open_fmu(p)
        except Malformed:
            return None, "not run on a malformed FMU"
        return fmutool_check(p)
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        results = list(pool.map(tool, paths))
    with ThreadPoolExecutor(max_workers=max(1, workers)) as pool:
        return list(pool.map(lambda pt: check_fmu(pt[0], pt[1], level, time_limit), zip(paths, results)))


def main(argv=None, default_fmus=None, prog="python -m fmikit.check", default_level=STANDARD):
    """Console entry: check the FMUs given (or ``default_fmus`` when none is), print the report; exit code."""
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n")[0])
    ap.add_argument("fmus", nargs="*" if default_fmus is not None else "+",
                    help="FMU files" + (" (default: %s)" % ", ".join(Path(p).name for p in default_fmus)
                                        if default_fmus else ""))
    ap.add_argument("--level", choices=LEVELS, default=default_level,
                    help=f"standard: what FMI requires (fmikit's house rules are advice); strict: the house rules "
                         f"too (default: {default_level})")
    ap.add_argument("--time-limit", type=float, help="seconds each check through the FMU may take (default 120)")
    ap.add_argument("--json", help="also write the report to this JSON file")
    args = ap.parse_args(argv)
    paths = [Path(p) for p in args.fmus] or [Path(p) for p in default_fmus or ()]
    if not paths:
        print("no FMU to check", file=sys.stderr)
        return 2
    missing = [str(p) for p in paths if not p.is_file()]
    if missing:
        print("error: no such FMU file: " + ", ".join(missing), file=sys.stderr)
        return 2
    reports = check_all(paths, level=args.level, time_limit=args.time_limit)
    for r in reports:
        print(r.text())
    print(f"{sum(r.ok for r in reports)}/{len(reports)} FMUs pass at {args.level}")
    if args.json:
        Path(args.json).write_text(json.dumps([r.as_dict() for r in reports], indent=2))
    return 0 if all(r.ok for r in reports) else 1


if __name__ == "__main__":
    sys.exit(main())
