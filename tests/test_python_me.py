"""Model Exchange of Python FMUs, FMI 2.0 and 3.0: the Python binaries' ME entry points (fmikit/pyfmu: the
layer's Event Mode and Continuous-Time Mode, pyfmu_calls.h's PF_ME_CALLS) over the slave's ME methods
(fmikit/slave_me.py). The README's room and the bouncing load built as Python ME FMUs: fmpy validate, fmpy's
CVode against the analytic solutions, the same bits as the native ME FMU of the same version through fmpy's
Euler and through a hypothesis differential of Model Exchange calls (statuses, values and messages), the
conformance suite's ME checks at strict, and the interface an FMU does not have refused at instantiation.

The in-process differential of the slave against the native layer is tests/test_me_differential.py; this
one drives the Python FMU's binary.
"""
import ctypes
import functools
import sys

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from hypothesis import HealthCheck, given, settings

from fmikit import binding
from fmikit.modeldescription import CS, ME
from test_me_differential import LOAD_EVENTS_FLOOR, REACHED_FLOOR, bits, case
from test_model_exchange import LOAD, _counts, _fmpy_bounces, analytic_bounces

MODELS = {"Room": "room:SPEC", "BouncingLoad": LOAD}
VERSIONS = (2, 3)
KEYS = [(m, v) for m in MODELS for v in VERSIONS]
#: cases of the differential through the binaries, per model
CASES = 1000


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """{(model, "python" | "native", FMI version): path} of the ME+CS FMUs (linux64); {(model, "spec"): spec}."""
    from fmikit.builder import build_fmu, load_spec
    from fmikit.native.cs.build import build_compiled_fmu
    from fmikit.pyfmu import python_runtime
    from test_native_compiler import readme_modules
    guide, root = tmp_path_factory.mktemp("pyme_guide"), tmp_path_factory.mktemp("pyme")
    readme_modules(guide)
    sys.path.insert(0, str(guide))
    out = {}
    for model, ref in MODELS.items():
        spec = load_spec(ref)[1]
        out[model, "spec"] = spec
        for v in VERSIONS:
            runtime = functools.partial(python_runtime, platforms=("linux64",), fmi_version=v)
            out[model, "python", v] = build_fmu(ref, root / f"python{v}", runtime=runtime, fmi_version=v,
                                                interfaces=(ME, CS))
            out[model, "native", v] = build_compiled_fmu(spec, root / f"native{v}" / f"{model}.fmu", fmi_version=v,
                                                         platforms=("linux64",), interfaces=(ME, CS))
    return out


def test_fmpy_validate_finds_nothing_in_the_python_me_fmus(fmus):
    checked = 0
    for model, v in KEYS:
        md = read_model_description(str(fmus[model, "python", v]))
        assert md.fmiVersion == f"{v}.0" and md.modelExchange is not None and md.coSimulation is not None
        assert validate_fmu(str(fmus[model, "python", v])) == [], (model, v)
        checked += 1
    assert checked == 4


@pytest.mark.parametrize("version", VERSIONS)
def test_the_python_room_agrees_with_its_analytic_solution_in_fmpy_cvode(fmus, version):
    """As tests/test_model_exchange.py checks the native room: CVode at rtol 1e-10, 10 h at 2.5 kW, within
    1e-8 relative of T(t) = T_end + (T_start - T_end) exp(-t / (R_th C)) at every row."""
    path = fmus["Room", "python", version]
    md = read_model_description(str(path))
    p = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    power = 2500.0
    inp = np.array([(0.0, power), (36000.0, power)], dtype=[("time", float), ("power", float)])
    r = simulate_fmu(str(path), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                     stop_time=36000.0, output_interval=60.0, input=inp, output=["T"])
    t_end = p["T_ambient"] + power * p["R_th"]
    exact = t_end + (p["T_start"] - t_end) * np.exp(-r["time"] / (p["R_th"] * p["C"]))
    rel = float(np.max(np.abs(r["T"] - exact) / np.abs(exact)))
    print(f"\nPython room FMI {version}.0: {len(r)} rows, max relative error {rel:.2e}")
    assert len(r) == 601 and r["T"][-1] - r["T"][0] > 14.0 and abs(r["T"][-1] - t_end) < 0.5
    assert rel < 1e-8


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("t_release", [0.0, 0.3])
def test_the_python_bouncing_load_bounces_at_the_analytic_times_in_fmpy_cvode(fmus, t_release, version):
    found, r = _fmpy_bounces(fmus["BouncingLoad", "python", version], t_release)
    expected = analytic_bounces(t_release, len(found))
    worst = max(abs(a - b) for a, b in zip(found, expected))
    print(f"\nPython load FMI {version}.0, release {t_release}: {len(found)} bounces, worst {worst:.1e} s")
    assert len(found) >= 5 and worst < 1e-6
    held = r["time"] < t_release
    assert np.all(r["h"][held] == 1.0) and np.all(r["v"][held] == 0.0)


@pytest.mark.parametrize("version", VERSIONS)
def test_the_python_bouncing_load_bounces_at_the_analytic_times_in_the_master(fmus, version):
    """fmikit.master runs the Python ME FMU with fmpy's CVode (rtol 1e-10), 10 ms steps, released at 0.3 s:
    its state events are the bounces, within 1e-6 s of the analytic times; the release is its time event."""
    from fmikit.master import CVode, Simulation, System
    system = System({"load": fmus["BouncingLoad", "python", version]}, model_exchange=["load"],
                    allow_unconnected=True, parameters={"load": {"t_release": 0.3}})
    sim = Simulation(system, 0.01, 3.0, record=["load.h", "load.v"], solver=CVode(relative_tolerance=1e-10))
    sim.run()
    bounces = [e.time for e in sim.events if "state" in e.kinds]
    worst = max(abs(a - b) for a, b in zip(bounces, analytic_bounces(0.3, len(bounces))))
    print(f"\nmaster, Python load FMI {version}.0: {len(bounces)} bounces, worst {worst:.1e} s")
    assert len(bounces) >= 5 and worst < 1e-6
    assert [e.time for e in sim.events if "time" in e.kinds] == [0.3]


#: fmpy Euler runs: (stop time, step, output interval, outputs, input)
EULER = {"Room": (7200.0, 1.0, 60.0, ["T", "der(T)"], ("power", 2500.0)),
         "BouncingLoad": (3.0, 1e-3, 0.01, ["h", "v", "a", "der(v)", "floor_gap"], None)}


@pytest.mark.parametrize("model,version", KEYS)
def test_python_and_native_me_fmus_give_the_same_bits_through_fmpy_euler(fmus, model, version):
    """fmpy's explicit Euler at a fixed step (its event handling: state events by the indicators' signs,
    time events, the event iteration): every recorded column of every row, bit for bit."""
    stop, step, interval, outputs, held = EULER[model]
    kwargs = {}
    if held:
        kwargs["input"] = np.array([(0.0, held[1]), (stop, held[1])], dtype=[("time", float), (held[0], float)])
    runs = {side: simulate_fmu(str(fmus[model, side, version]), fmi_type="ModelExchange", solver="Euler", step_size=step,
                               stop_time=stop, output_interval=interval, output=outputs, record_events=True,
                               **kwargs) for side in ("python", "native")}
    a, b = runs["python"], runs["native"]
    assert len(a) == len(b) >= stop / interval
    for name in ("time",) + tuple(outputs):
        assert a[name].tobytes() == b[name].tobytes(), name
    events = int(np.sum(a["time"][1:] == a["time"][:-1]))
    print(f"\n{model} FMI {version}.0: {len(a)} rows, {events} event rows, bit-identical")
    if model == "BouncingLoad":
        assert events >= 5


def _me(inst, role, *args):
    """The status of the Model Exchange call ``role`` (binding's ModelExchange2/3 ME names) of ``inst``."""
    return inst.function(inst.ME[role])(inst.component, *args)


class Side:
    """One ME FMU (either version) driven through fmikit.binding by tests/test_me_differential.py's sequence
    of calls: (trace of (call, status, value bits), messages) per case."""

    def __init__(self, path, spec):
        self.path, self.spec = path, spec
        self.md = read_model_description(str(path))
        self.var = {v.name: v for v in self.md.modelVariables}
        self.sink = binding.MessageSink(keep_all=True, forward=False)
        self.cb = binding.callbacks(self.sink)

    def run(self, overrides, t, x, u):
        inst = binding.instance("case", self.path, self.md, self.cb, False, interface=binding.MODEL_EXCHANGE)
        trace = []
        try:
            for name, value in overrides.items():
                trace.append(("set", inst.set([self.var[name]], [value])))
            trace.append(("init", max(inst.enter_initialization(0.0, None)[0], inst.exit_initialization())))
            trace += self._iterate(inst)
            trace.append(("ct", inst.enter_continuous_time_mode()))
            trace.append(("time", _me(inst, "set_time", ctypes.c_double(t))))
            if self.spec.inputs:
                trace.append(("inputs", inst.set([self.var[i.name] for i in self.spec.inputs], u)))
            n = len(x)
            trace.append(("states", _me(inst, "set_states", (ctypes.c_double * max(1, n))(*x), ctypes.c_size_t(n))))
            trace += [self._vector(inst, "get_states", n), self._vector(inst, "get_derivatives", n),
                      self._vector(inst, "get_event_indicators", len(self.spec.indicators))]
            trace.append(("event", inst.enter_event_mode()))
            trace += self._iterate(inst, 1)
            trace.append(self._vector(inst, "get_states", n))
        finally:
            inst.free()
        messages = [text for _name, _status, text in self.sink.messages]
        del self.sink.messages[:]
        return trace, messages

    @staticmethod
    def _vector(inst, role, n):
        out = (ctypes.c_double * max(1, n))()
        status = _me(inst, role, out, ctypes.c_size_t(n))
        return (role, status, bits(list(out)[:n]) if status == 0 else None)

    @staticmethod
    def _iterate(inst, calls=5):
        out = []
        for _ in range(calls):
            r = inst.update_discrete_states()
            out.append(("update", r[0], r[1:] if r[0] == 0 else None))
            if r[0] != 0 or not r[1]:
                break
        return out


@pytest.mark.parametrize("model,version", KEYS)
def test_python_and_native_me_binaries_are_bit_identical_under_random_calls(fmus, model, version):
    """tests/test_me_differential.py's sequence of Model Exchange calls (initialization and its event
    iteration, set time, inputs and states, the states, derivatives and indicators, an event and the states
    after it) on hypothesis's cases, through both binaries: every status, value bit and message equal."""
    spec = fmus[model, "spec"]
    python, native = Side(fmus[model, "python", version], spec), Side(fmus[model, "native", version], spec)
    counts = {"cases": 0, "reached derivatives": 0, "events that changed the states": 0, "refused states": 0,
              "failed": 0}

    @settings(derandomize=True, max_examples=CASES, deadline=None, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
    @given(case(spec))
    def check(c):
        a, b = native.run(*c), python.run(*c)
        assert a[1] == b[1], f"messages differ for {c}:\nnative {a[1]}\nPython {b[1]}"
        assert a[0] == b[0], f"traces differ for {c}:\nnative {a[0]}\nPython {b[0]}"
        counts["cases"] += 1
        calls = {step[0]: step for step in a[0]}
        counts["reached derivatives"] += calls.get("get_derivatives", (0, 1))[1] == 0
        counts["refused states"] += calls.get("states", (0, 0))[1] != 0
        counts["failed"] += any(m and "refused: the instance stopped" in m for m in a[1])
        last_update = [s for s in a[0] if s[0] == "update"][-1]
        counts["events that changed the states"] += bool(last_update[1] == 0 and last_update[2][3]
                                                          and calls.get("event", (0, 1))[1] == 0)
    check()
    print(f"\n{model} FMI {version}.0 through the binaries: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    assert counts["cases"] >= CASES * 0.99
    assert counts["reached derivatives"] >= REACHED_FLOOR * counts["cases"]
    assert counts["refused states"] > 0 and counts["failed"] > 0
    if model == "BouncingLoad":
        assert counts["events that changed the states"] >= LOAD_EVENTS_FLOOR * counts["cases"]


@pytest.mark.parametrize("model,version", KEYS)
def test_the_conformance_suite_with_its_model_exchange_checks_passes_at_strict(fmus, model, version):
    from fmikit import conformance
    from fmikit.conformance import checks_me
    results = {r.check: r for r in conformance.run(fmus[model, "python", version], level="strict", cycles=50,
                                                   examples=10)}
    assert list(results) == list(conformance.CHECKS) + list(checks_me.CHECKS)
    assert all(r.ok and r.not_checked is None for r in results.values()), \
        "\n".join(f"{r.check}: {r.message}" for r in results.values() if not r.ok)
    counts = {c: _counts(results[c].summary) for c in checks_me.CHECKS}
    print(f"\nPython {model} FMI {version}.0: " + "; ".join(f"{c}: {results[c].summary}" for c in checks_me.CHECKS))
    assert counts["me-state-machine"]["refused"] >= 15
    assert counts["me-time-and-states"]["cases"] == checks_me.CASES
    assert counts["me-fmu-state"] == {"restored": 1, "deserialized": 1}
    if model == "BouncingLoad":
        assert counts["me-event-iteration"]["state events"] >= 5


def _messages_of_calls(path, interface, calls):
    """An instance of ``interface`` (None: refused) and the messages of ``calls(instance)``: (instance
    made, [(status, text)])."""
    md = read_model_description(str(path))
    sink = binding.MessageSink(keep_all=True, forward=False)
    cb = binding.callbacks(sink)
    try:
        inst = binding.instance("i", path, md, cb, False, interface=interface)
    except Exception:  # noqa: BLE001 - the refused instantiation: its message is the sink's
        return False, [(s, t) for _n, s, t in sink.messages]
    try:
        calls(inst)
    finally:
        inst.free()
    return True, [(s, t) for _n, s, t in sink.messages]


def test_wrong_state_calls_are_refused_with_the_model_exchange_state_machine_named(fmus):
    path = fmus["BouncingLoad", "python", 2]

    def calls(inst):
        f, c = inst.function, inst.component
        x = (ctypes.c_double * 2)(1.0, 0.0)
        assert f("fmi2SetContinuousStates")(c, x, 2) == binding.ERROR          # Instantiated
        inst.setup_experiment(0.0, None)
        assert f("fmi2EnterInitializationMode")(c) == 0 and inst.exit_initialization() == 0
        assert f("fmi2SetContinuousStates")(c, x, 2) == binding.ERROR          # Event Mode
        assert inst.enter_continuous_time_mode() == 0
        assert inst.update_discrete_states()[0] == binding.ERROR               # Continuous-Time Mode
        assert f("fmi2SetContinuousStates")(c, x, 3) == binding.ERROR          # a wrong count
        assert inst.slave.dll.fmi2DoStep(c, ctypes.c_double(0.0), ctypes.c_double(0.1), ctypes.c_int(1)) == binding.ERROR
        assert f("fmi2NewDiscreteStates")(c, None) == binding.ERROR           # still CT mode: refused by state
        assert f("fmi2SetContinuousStates")(c, x, 2) == 0
    made, messages = _messages_of_calls(path, binding.MODEL_EXCHANGE, calls)
    assert made
    assert messages == [
        (3, 'fmi2SetContinuousStates is not allowed in state "instantiated" (FMI 2.0 model exchange state machine)'),
        (3, 'fmi2SetContinuousStates is not allowed in state "event mode" (FMI 2.0 model exchange state machine)'),
        (3, 'fmi2NewDiscreteStates is not allowed in state "continuous-time mode" (FMI 2.0 model exchange state '
            'machine)'),
        (3, "i: fmi2SetContinuousStates: continuous states: 3 given, the model has 2"),
        (3, 'fmi2DoStep is not allowed in state "continuous-time mode" (FMI 2.0 model exchange state machine)'),
        (3, 'fmi2NewDiscreteStates is not allowed in state "continuous-time mode" (FMI 2.0 model exchange state '
            'machine)')]


def _instantiate(path, fmu_type, folder):
    """fmi2Instantiate of the FMU's binary with ``fmu_type`` (fmi2ModelExchange 0, fmi2CoSimulation 1): (the
    component or None, [(status, text)] logged)."""
    from pathlib import Path

    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave
    md = read_model_description(str(path))
    unzipped = extract(str(path), unzipdir=str(folder))
    lib = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.modelExchange.modelIdentifier
                    if md.modelExchange else md.coSimulation.modelIdentifier, instanceName="i")
    sink = binding.MessageSink(keep_all=True, forward=False)
    cb = binding.callbacks(sink)
    uri = Path(unzipped, "resources").as_uri().encode()
    component = lib.fmi2Instantiate(b"i", fmu_type, md.guid.encode(), uri, ctypes.byref(cb), 0, 0)
    if component:
        lib.fmi2FreeInstance(component)
    lib.freeLibrary()
    return component, [(s, t) for _n, s, t in sink.messages]


def test_an_interface_the_model_description_lacks_is_refused_at_instantiation(fmus, tmp_path):
    """A Co-Simulation only Python FMU refuses fmi2ModelExchange, a Model Exchange only one fmi2CoSimulation
    (NULL, the reason logged); each accepts its own; an fmuType of neither is refused."""
    from fmikit.builder import build_fmu
    from fmikit.pyfmu import python_runtime
    runtime = functools.partial(python_runtime, platforms=("linux64",))
    refused = accepted = 0
    for interfaces, own, other, missing in (((CS,), 1, 0, "ModelExchange"), ((ME,), 0, 1, "CoSimulation")):
        path = build_fmu(LOAD, tmp_path / missing, runtime=runtime, interfaces=interfaces)
        component, messages = _instantiate(path, other, tmp_path / f"x{missing}")
        assert not component
        have = "Co-Simulation" if missing == "ModelExchange" else "Model Exchange"
        assert len(messages) == 1 and messages[0][0] == binding.ERROR, messages
        assert messages[0][1].startswith(f"fmi2Instantiate: the FMU implements FMI 2.0 {have} only (")
        assert messages[0][1].endswith(f"modelDescription.xml has no {missing} element)")
        refused += 1
        component, messages = _instantiate(path, own, tmp_path / f"y{missing}")
        accepted += bool(component) and not messages
    component, messages = _instantiate(path, 7, tmp_path / "z")
    assert not component and messages == [
        (binding.ERROR, "fmi2Instantiate: fmuType = 7 is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)")]
    assert refused == 2 and accepted == 2
    md = read_model_description(str(path))
    assert md.coSimulation is None and validate_fmu(str(path)) == []
    found, _r = _fmpy_bounces(path)
    assert len(found) >= 5


def test_fmi3_wrong_state_calls_give_the_native_binarys_messages(fmus):
    """FMI 3.0: calls the Model Exchange state machine does not allow, on the Python and the native ME FMU of
    the bouncing load: the same statuses and the same messages (`<instance>: <call>: not allowed in state
    <state> (FMI 3.0 model exchange state machine)`)."""
    def calls(inst):
        x = (ctypes.c_double * 2)(1.0, 0.0)
        out = [_me(inst, "set_time", ctypes.c_double(0.0)), _me(inst, "set_states", x, ctypes.c_size_t(2)),
               inst.update_discrete_states()[0], inst.completed_integrator_step()[0]]
        out.append(inst.enter_initialization(0.0, None)[0])
        out += [_me(inst, "set_states", x, ctypes.c_size_t(2)), inst.enter_continuous_time_mode()]
        out.append(inst.exit_initialization())
        out += [_me(inst, "set_states", x, ctypes.c_size_t(2)), inst.completed_integrator_step()[0]]
        out.append(inst.enter_continuous_time_mode())
        out += [inst.update_discrete_states()[0], inst.enter_continuous_time_mode(),
                _me(inst, "set_states", x, ctypes.c_size_t(3))]
        return out
    seen = {}
    for side in ("python", "native"):
        path = fmus["BouncingLoad", side, 3]
        md = read_model_description(str(path))
        sink = binding.MessageSink(keep_all=True, forward=False)
        inst = binding.instance("i", path, md, binding.callbacks(sink), False, interface=binding.MODEL_EXCHANGE)
        try:
            statuses = calls(inst)
        finally:
            inst.free()
        seen[side] = statuses, [(s, t) for _n, s, t in sink.messages]
    assert seen["python"] == seen["native"]
    statuses, messages = seen["python"]
    assert statuses == [3, 3, 3, 3, 0, 3, 3, 0, 3, 3, 0, 3, 3, 3]
    assert len(messages) == 11 and all(s == binding.ERROR for s, _t in messages)
    assert messages[0][1] == "i: fmi3SetTime: not allowed in state Instantiated (FMI 3.0 model exchange state machine)"
    assert messages[-1][1] == "i: fmi3SetContinuousStates: continuous states: 3 given, the model has 2"


@pytest.mark.parametrize("version", VERSIONS)
def test_a_parameter_set_in_continuous_time_mode_is_refused_as_the_native_layer_refuses_it(fmus, version):
    """In Continuous-Time Mode only a continuous (Float64) input may change: the bouncing load's parameter m
    is refused there with the native layer's words by both binaries, its input F is taken; in Event Mode
    the parameter gets the refusal of a fixed parameter after initialization."""
    seen = {}
    for side in ("python", "native"):
        path = fmus["BouncingLoad", side, version]
        md = read_model_description(str(path))
        by_name = {v.name: v for v in md.modelVariables}
        sink = binding.MessageSink(keep_all=True, forward=False)
        inst = binding.instance("i", path, md, binding.callbacks(sink), False, interface=binding.MODEL_EXCHANGE)
        try:
            assert inst.enter_initialization(0.0, None)[0] == binding.OK and inst.exit_initialization() == binding.OK
            statuses = [inst.enter_continuous_time_mode(), inst.set([by_name["m"]], [12.0]),
                        inst.set([by_name["F"]], [5.0]), inst.enter_event_mode(), inst.set([by_name["m"]], [12.0])]
        finally:
            inst.free()
        seen[side] = statuses, [(s, t) for _n, s, t in sink.messages if s >= binding.ERROR]
    assert seen["python"] == seen["native"], seen
    statuses, messages = seen["python"]
    assert statuses == [binding.OK, binding.ERROR, binding.OK, binding.OK, binding.ERROR]
    modes = ("event mode", "continuous-time mode") if version == 2 else ("Event Mode", "Continuous-Time Mode")
    assert len(messages) == 2
    assert messages[0][1].endswith(f"parameter m is discrete: it can change in {modes[0]} only, not in {modes[1]}")
    assert "parameter m is fixed: it cannot change after initialization" in messages[1][1]
