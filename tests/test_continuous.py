"""The continuous part of a spec in the Python slave (fmikit.continuous, fmikit.slave_me), in process:
the toolkit's RK4 integrator with events in Co-Simulation against the bouncing load's analytic bounce
times, the Model Exchange methods (event iteration, time events, the messages of bad arguments and of
a model that never settles), values computed when read, and the FMU state of the continuous part.

The same through the FMUs' binaries, Python and native, is tests/test_model_exchange.py."""
import math

import pytest

from examples.bouncing_load.load import SPEC as LOAD
from fmikit.continuous import MAX_EVENT_ITERATIONS, RK4, ContinuousState, EventIndicator, substeps
from fmikit.slave import Slave
from fmikit.spec import FmuSpec, Output, Parameter

G, H0, E = 9.81, 1.0, 0.8
VR = LOAD.value_references()


def analytic_bounces(t_release=0.0, n=6, g=G, h0=H0, e=E):
    """The load's bounce times: the fall sqrt(2 h0 / g), then flights of 2 e^k u / g (u = sqrt(2 g h0))."""
    u, t = math.sqrt(2 * g * h0), t_release + math.sqrt(2 * h0 / g)
    out = [t]
    for k in range(1, n):
        t += 2 * e ** k * u / g
        out.append(t)
    return out


def slave(spec=LOAD, parameters=None, me=False):
    cls = type(spec.model_identifier, (Slave,), {"SPEC": spec})
    s = cls(instance_name="inst")
    if me:
        s.me_instantiated()
    for name, value in (parameters or {}).items():
        s.set_real([spec.value_references()[name]], [value])
    s.setup_experiment(0.0)
    s.exit_initialization_mode()
    assert not s.log_queue, [m.msg for m in s.log_queue]
    return s


def messages(s):
    return [m.msg for m in s.log_queue]


@pytest.mark.parametrize("t_release", [0.0, 0.3])
def test_co_simulation_integrates_the_derivatives_and_finds_each_bounce(t_release):
    """advance=RK4(1e-3): steps of 10 ms; after each step with a bounce the bounce time follows from the
    state (free flight from h = 0: h = v tau + g tau^2 / 2), within 1e-9 s of the analytic one; before
    t_release the load hangs at h_start (the time event)."""
    s = slave(parameters={"t_release": t_release})
    h, t, found = 1e-2, 0.0, []
    for n in range(300):
        v0 = s.get_real([VR["v"]])[0]
        s.do_step(t, h)
        t = (n + 1) * h
        x, v = s.get_real([VR["h"], VR["v"]])
        if t <= t_release:
            assert (x, v) == (H0, 0.0)
        if v0 < 0.0 <= v and v > 0.0:
            tau = (-v + math.sqrt(v * v + 2 * G * x)) / G
            found.append(t - tau)
    assert not s.log_queue, messages(s)
    expected = analytic_bounces(t_release, len(found))
    assert len(found) >= 5           # the bounces within 3 s
    assert max(abs(a - b) for a, b in zip(found, expected)) < 1e-9


def test_a_step_is_substeps_of_at_most_max_step_and_the_events_within_them():
    assert [substeps(h, 1e-3) for h in (1e-3, 1e-2, 1.5e-3, 1e-4)] == [1, 10, 2, 1]
    one, many = slave(), slave()
    one.do_step(0.0, 0.6)             # the bounce at 0.4515 s inside one step of 600 substeps
    for n in range(600):
        many.do_step(n * 1e-3, 1e-3)
    a, b = one.get_real([VR["h"], VR["v"]]), many.get_real([VR["h"], VR["v"]])
    assert a[1] > 0 and max(abs(x - y) for x, y in zip(a, b)) < 1e-9


def test_model_exchange_event_iteration_time_events_and_computed_values():
    """The discrete update reports a change once (newDiscreteStatesNeeded, valuesOfContinuousStatesChanged),
    then none; the next time event is announced until the release; der(v) and the indicator are computed
    when read, equal to fmi2GetDerivatives' and fmi2GetEventIndicators'."""
    s = slave(parameters={"t_release": 0.25}, me=True)
    assert s.me_update_discrete_states("u") == (False, False, False, False, True, 0.25)
    assert s.me_get_derivatives("d", 2) == [0.0, 0.0]            # held
    assert s.me_set_time("t", 0.25)
    assert s.me_update_discrete_states("u") == (False, False, False, False, False, 0.0)   # released
    assert s.me_get_derivatives("d", 2) == [0.0, -G]
    assert s.me_set_time("t", 0.7) and s.me_set_continuous_states("x", [-1e-9, -4.4])
    assert s.me_get_event_indicators("z", 1) == [-1e-9]
    assert s.me_update_discrete_states("u") == (True, False, False, True, False, 0.0)     # the bounce
    assert s.me_get_continuous_states("x", 2) == [0.0, E * 4.4]
    assert s.me_update_discrete_states("u") == (False, False, False, False, False, 0.0)   # a fixed point
    dx, z = s.me_get_derivatives("d", 2), s.me_get_event_indicators("z", 1)
    assert s.get_real([VR["der(v)"], VR["floor_gap"], VR["v"]]) == [dx[1], z[0], dx[0]]
    assert s.me_get_nominals("n", 2) == [1.0, 1.0]
    assert not s.log_queue, messages(s)


def test_model_exchange_bad_arguments_are_refused_and_the_instance_goes_on():
    s = slave(me=True)
    calls = [(s.me_set_time, ("setTime", math.inf)), (s.me_set_continuous_states, ("setX", [0.5, math.nan])),
             (s.me_set_continuous_states, ("setX", [0.5])), (s.me_get_derivatives, ("getDx", 3)),
             (s.me_get_event_indicators, ("getZ", 2)), (s.me_get_nominals, ("getN", 1))]
    for f, args in calls:
        assert f(*args) in (False, None)
    assert messages(s) == ["inst: setTime: time inf s must be finite",
                           "inst: setX: continuous state 1 = nan is not finite",
                           "inst: setX: continuous states: 1 given, the model has 2",
                           "inst: getDx: derivatives: 3 given, the model has 2",
                           "inst: getZ: event indicators: 2 given, the model has 1",
                           "inst: getN: continuous states: 1 given, the model has 2"]
    assert s.me_get_continuous_states("x", 2) == [H0, 0.0] and s._fmi_failure is None


class Restless:
    """A model whose discrete update never settles, whose next time event is in the past, or whose
    derivative is not finite."""

    def __init__(self, mode):
        self.mode, self.x = mode, 1.0

    def outputs(self, time, inputs):
        return (self.x,)

    def derivatives(self, time, states, inputs):
        return (math.inf if self.mode == "inf" and states[0] > 1.5 else -states[0],)


def _restless(mode, **kw):
    return FmuSpec("Restless", model=lambda p: Restless(p["mode"] and ("inf", "loop", "past")[int(p["mode"]) - 1]),
                   parameters=[Parameter("mode", 0.0)], outputs=[Output("x", "m", depends=())],
                   states=[ContinuousState("x")], on_event=lambda m, t, x, u: [x[0] + 1.0 if m.mode == "loop" else x[0]],
                   next_event_time=lambda m, t: t - 1.0 if m.mode == "past" else math.inf, **kw)


def test_model_failures_stop_the_instance_with_the_reason():
    s = slave(_restless("loop"), {"mode": 2.0}, me=True)
    results = [s.me_update_discrete_states("u") for _ in range(MAX_EVENT_ITERATIONS)]
    assert all(r[0] for r in results[:-1]) and results[-1] is None
    assert messages(s) == [f"inst: u: the event iteration does not converge: {MAX_EVENT_ITERATIONS} discrete updates "
                           "at t = 0.0 s each changed the states (on_event must reach a fixed point)"]
    assert s.me_get_derivatives("d", 1) is None and "refused: the instance stopped" in messages(s)[-1]
    s = slave(_restless("past"), {"mode": 3.0}, me=True)
    assert s.me_update_discrete_states("u") is None
    assert messages(s)[-1] == ("inst: u: next_event_time = -1.0 s at t = 0.0 s: a time event must come after the "
                               "current time (inf: none)")
    s = slave(_restless("inf"), {"mode": 1.0}, me=True)
    assert s.me_set_continuous_states("x", [2.0]) and s.me_get_derivatives("d", 1) is None
    assert messages(s)[-1] == "inst: d: derivative der(x) = inf is not finite (at t = 0.0 s)"
    s = slave(_restless("inf", advance=RK4(0.1)), {"mode": 1.0})
    s.me_set_continuous_states("x", [2.0])      # (the method works on a Co-Simulation instance too)
    s.do_step(0.0, 0.5)
    assert messages(s)[-1] == "inst: fmi2DoStep: derivative der(x) = inf is not finite (at t = 0.0 s) " \
                              "(step from t = 0.0 s)"
    s = slave(_restless("inf", advance=RK4(1e-9)), {"mode": 0.0})
    s.do_step(0.0, 1.0)             # 1e9 substeps: refused, not a hang
    assert messages(s)[-1] == ("inst: fmi2DoStep: a step of 1.0 s is 1000000000 RK4 substeps of at most 1e-09 s: "
                               "more than 100000000 (step from t = 0.0 s)")


def test_the_fmu_state_holds_the_continuous_part():
    """Saved in flight (Model Exchange, between two bounces), the instance moved on and restored: the
    states, the next time event and the derivatives are those saved, bit for bit."""
    s = slave(parameters={"t_release": 0.5}, me=True)
    s.me_update_discrete_states("u")
    s.me_set_time("t", 0.1)
    s.me_set_continuous_states("x", [0.7, -1.25])
    saved = s._get_fmu_state()
    before = (s.me_get_continuous_states("x", 2), s.me_get_derivatives("d", 2), s._next_event)
    s.me_set_time("t", 0.6)
    s.me_update_discrete_states("u")
    s.me_set_continuous_states("x", [-0.1, -3.0])
    assert s.me_get_derivatives("d", 2) != before[1]
    s._set_fmu_state(saved)
    assert (s.me_get_continuous_states("x", 2), s.me_get_derivatives("d", 2), s._next_event) == before
    assert before[2] == 0.5 and not s.log_queue, messages(s)
