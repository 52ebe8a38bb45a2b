"""Model Exchange instances in a System: the master integrates them between communication points.

A Model Exchange (ME) instance takes part in a System as a Co-Simulation one does: the same connections,
orderings, parameters, recording and observers. Where a Co-Simulation FMU is stepped with fmi2DoStep, the
master advances an ME instance from t_n to t_(n+1) = t0 + (n+1) h itself (:class:`Stepper`), with its
inputs held at the values set at t_n, through one of fmpy's solvers (never a solver of its own):

* :class:`CVode`: ``fmpy.sundials.CVodeSolver`` (SUNDIALS CVODE bundled with fmpy: BDF, dense Newton, root
  finding on the event indicators), with fmpy's defaults (absolute tolerances rtol x nominals, at most 500
  steps per call, max step (stop - start) / 50);
* :class:`Euler`: ``fmpy.simulation.ForwardEuler`` (explicit Euler, a state event where an event indicator
  changes sign over a step; after an event the signs are those of the new state, where fmpy keeps the ones
  of before it), ``substeps`` equal steps per communication step.

Within a communication step the sequence is fmpy's ``simulateME`` loop: integrate to the next of t_(n+1),
a sub-point (Euler) and the FMU's next event time; set the time; call CompletedIntegratorStep where the
FMU needs it; on a time event (the time reached), a state event (a root of an event indicator) or a step
event (CompletedIntegratorStep's enterEventMode): EnterEventMode, the event iteration (NewDiscreteStates /
UpdateDiscreteStates until no further update is needed, at most :data:`MAX_EVENT_ITERATIONS` times),
EnterContinuousTimeMode, and the solver restarted at the event. An FMU asking to terminate
(CompletedIntegratorStep's or the event iteration's terminateSimulation) ends the step at that time: the
master then ends the simulation there (:mod:`fmikit.master.execution`).

At a communication point (see docs/MASTER.md):

* the instance is in Continuous-Time Mode, its time t_(n+1), while the master reads its outputs and sets
  its continuous (Real) inputs; if any input is connected the solver restarts at t_(n+1) before the next
  step (the held inputs may jump there), otherwise it goes on (a solver's step may cross communication
  points: CVode interpolates the states at them);
* an instance with a connected discrete input (Integer, Enumeration, Boolean, String, or a Real of
  discrete variability, which FMI sets only in Event Mode) is in Event Mode at each point instead, as fmpy
  treats an input event: the master enters it at the end of each step, the transfer sets the inputs there,
  then (:meth:`Stepper.after_transfer`) the event iteration, Continuous-Time Mode and the solver's restart,
  and its outputs are read again for the row (an instance fed by them got the values of before the
  iteration); if the FMU asks to terminate there, the run ends at that point;
* at t0, after ExitInitializationMode, the event iteration is done before the transfer and the first row
  (fmpy records after it); an instance of the second kind iterates after the transfer.

Events are listed in :attr:`Stepper.events` (time, instance, kinds) in the order they were handled.
"""
from __future__ import annotations

import math
from ctypes import c_double, c_size_t
from typing import NamedTuple

from .. import binding
from ..binding import OK, WARNING, log

#: the event iteration of one event stops with an error after this many updates (never a hang)
MAX_EVENT_ITERATIONS = 1000
#: the status a step reports when the FMU asked to terminate (not an FMI status; the master's
#: execution.TERMINATE_REQUESTED)
TERMINATE_REQUESTED = -1


class Event(NamedTuple):
    """One event of an ME instance: at ``time``, of ``kinds`` ("time", "state", "step", "input")."""
    time: float
    instance: str
    kinds: tuple


class CVode:
    """fmpy's CVode solver (``fmpy.sundials.CVodeSolver``) for the ME instances of a Simulation.

    relative_tolerance: None takes the FMU's DefaultExperiment tolerance, else 1e-5 (fmpy's defaults);
    max_step: None is (stop_time - start_time) / 50 (fmpy's); max_steps: internal steps per call (500).
    """
    name = "cvode"

    def __init__(self, relative_tolerance: float | None = None, max_step: float | None = None, max_steps: int = 500):
        for what, x in (("relative_tolerance", relative_tolerance), ("max_step", max_step)):
            if x is not None and not (isinstance(x, (int, float)) and not isinstance(x, bool)
                                      and math.isfinite(x) and x > 0):
                raise ValueError(f"CVode: {what} must be a positive finite number, got {x!r}")
        if isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1:
            raise ValueError(f"CVode: max_steps must be a positive integer, got {max_steps!r}")
        self.relative_tolerance, self.max_step, self.max_steps = relative_tolerance, max_step, max_steps

    def __repr__(self):
        return f"CVode(relative_tolerance={self.relative_tolerance!r}, max_step={self.max_step!r})"

    def make(self, calls, md, start_time: float, stop_time: float, t: float):
        from fmpy.sundials import CVodeSolver

        class Solver(CVodeSolver):
            # an FMU call that failed inside CVode's right-hand side or root function stops CVode (-1: an
            # unrecoverable failure) instead of integrating garbage; the caller reports the FMU's failure. An
            # exception there (Ctrl-C) would be printed and lost by ctypes: it is kept and raised after CVode.
            def f(self, t, y, ydot, user_data):
                try:
                    return -1 if super().f(t, y, ydot, user_data) or calls.failure else 0
                except BaseException as e:  # noqa: BLE001 - raised again by Stepper.step
                    calls.interrupt = e
                    return -1

            def g(self, t, y, gout, user_data):
                try:
                    return -1 if super().g(t, y, gout, user_data) or calls.failure else 0
                except BaseException as e:  # noqa: BLE001 - raised again by Stepper.step
                    calls.interrupt = e
                    return -1

        de = md.defaultExperiment
        rtol = self.relative_tolerance
        if rtol is None:
            rtol = float(de.tolerance) if de is not None and de.tolerance is not None else 1e-5
        max_step = self.max_step if self.max_step is not None else (stop_time - start_time) / 50.0
        return Solver(nx=md.numberOfContinuousStates, nz=md.numberOfEventIndicators, get_x=calls.get_x,
                      set_x=calls.set_x, get_dx=calls.get_dx, get_z=calls.get_z, get_nominals=calls.get_nominals,
                      set_time=calls.set_time, input=_NO_INPUT, startTime=t, maxStep=max_step,
                      relativeTolerance=rtol, maxNumSteps=self.max_steps)

    def points(self, t: float, end: float) -> list[float]:
        return [end]


class Euler:
    """fmpy's explicit Euler (``fmpy.simulation.ForwardEuler``): ``substeps`` equal steps per communication
    step (1: one step from t_n to t_(n+1), fmpy's Euler at step_size = output_interval)."""
    name = "euler"

    def __init__(self, substeps: int = 1):
        if isinstance(substeps, bool) or not isinstance(substeps, int) or substeps < 1:
            raise ValueError(f"Euler: substeps must be a positive integer, got {substeps!r}")
        self.substeps = substeps

    def __repr__(self):
        return f"Euler(substeps={self.substeps})"

    def make(self, calls, md, start_time: float, stop_time: float, t: float):
        from fmpy.simulation import ForwardEuler

        class Solver(ForwardEuler):
            # after an event the signs are compared with the event indicators of the new state (fmpy's
            # ForwardEuler keeps those of before the event, and reports a crossing back from them as one more
            # state event); the states and derivatives are fmpy's, bit for bit
            def reset(self, time):
                self.get_z(self._pz, self.z.size)

        return Solver(nx=md.numberOfContinuousStates, nz=md.numberOfEventIndicators, get_x=calls.get_x,
                      set_x=calls.set_x, get_dx=calls.get_dx, get_z=calls.get_z, input=_NO_INPUT)

    def points(self, t: float, end: float) -> list[float]:
        m = self.substeps
        return [t + k * (end - t) / m for k in range(1, m)] + [end]


def solver_of(solver) -> CVode | Euler:
    """A solver from ``"cvode"``, ``"euler"`` or a :class:`CVode` / :class:`Euler` object (ValueError)."""
    if isinstance(solver, (CVode, Euler)):
        return solver
    if isinstance(solver, str) and solver.lower() in ("cvode", "euler"):
        return CVode() if solver.lower() == "cvode" else Euler()
    raise ValueError(f"solver must be 'cvode', 'euler', fmikit.master.CVode(...) or fmikit.master.Euler(...), "
                     f"got {solver!r}")


class _NoInput:
    """fmpy's solvers apply the inputs of simulate_fmu; the master sets an ME instance's inputs itself."""

    @staticmethod
    def apply(*args, **kwargs):
        pass


_NO_INPUT = _NoInput()


class _Failed(Exception):
    def __init__(self, status: int, function: str, time: float, message: str = ""):
        super().__init__(function)
        self.status, self.function, self.time, self.message = status, function, time, message


class _Calls:
    """The solvers' callbacks on one instance (raw FMI calls). A failing call is kept in ``failure``
    (status, function, the time last set) and never raises: the callbacks run inside CVode."""

    def __init__(self, inst):
        raw = {role: inst.raw(name, False) for role, name in inst.ME.items()
               if role in ("set_time", "get_states", "set_states", "get_derivatives", "get_event_indicators",
                           "get_nominals")}
        self._c, self._raw, self._names = inst.component, raw, inst.ME
        self.failure = None
        #: an exception raised inside a solver's callback (KeyboardInterrupt), raised again after it
        self.interrupt = None
        self.warnings = 0
        self.time = math.nan

    def _check(self, st, role):
        if st == WARNING:
            self.warnings += 1
        elif st and self.failure is None:
            self.failure = (st, self._names[role], self.time)
        return st if st > WARNING else 0

    def _array_call(self, role, p, n):
        if self.failure is not None:            # after an error FMI allows no further call of these
            return self.failure[0]
        return self._check(self._raw[role](self._c, p, c_size_t(int(n))), role)

    def set_time(self, t):
        if self.failure is not None:
            return self.failure[0]
        self.time = t
        return self._check(self._raw["set_time"](self._c, c_double(t)), "set_time")

    def get_x(self, p, n):
        return self._array_call("get_states", p, n)

    def set_x(self, p, n):
        return self._array_call("set_states", p, n)

    def get_dx(self, p, n):
        return self._array_call("get_derivatives", p, n)

    def get_z(self, p, n):
        return self._array_call("get_event_indicators", p, n)

    def get_nominals(self, p, n):
        return self._array_call("get_nominals", p, n)


class Stepper:
    """One ME instance as the master steps it: :meth:`step` advances it from the communication point in
    the master's time reference to the next one (see the module doc); every other attribute is the binding
    instance's (:class:`fmikit.binding.ModelExchange2` or ``ModelExchange3``).

    After a step that returned an error status, ``failed`` is (FMI function or solver, time, message);
    after one that returned :data:`TERMINATE_REQUESTED`, ``end_time`` and ``end_reason`` say when and
    through which call the FMU asked to end.
    """

    #: how the master names the step of an ME instance in its messages
    DO_STEP = "the Model Exchange step"
    terminate_requested = None

    def __init__(self, inst, solver, md, t0: float, h: float, stop_time: float, reset_at_points: bool,
                 event_mode_at_points: bool, events: list):
        self.__dict__["_inner"] = inst
        self._solver_kind, self._md = solver, md
        self._t0, self._h, self._stop = t0, h, stop_time
        self._needs_completed = bool(md.modelExchange.needsCompletedIntegratorStep)
        self._reset_at_points, self.event_mode_at_points = reset_at_points, event_mode_at_points
        self.events = events
        self._solver = None
        self._calls = _Calls(inst)
        self._calls.time = t0
        self._pending_event_mode = self._deferred_end = False
        self._time = t0
        self._next_event = None
        self._tc = None
        self.failed = None
        self.end_time = self.end_reason = None

    def __getattr__(self, name):
        return getattr(self.__dict__["_inner"], name)

    @property
    def state(self):
        return self._inner.state

    @state.setter
    def state(self, value):
        self._inner.state = value

    # -- the master's interface ----------------------------------------------------------------------------

    def do_step_call(self, time, step, no_prior_state: int, release_gil: bool):
        """(the step callable, no raw pointer): the step reads the communication point from ``time``."""
        self._tc = time
        return self.step, None

    def exit_initialization(self) -> int:
        """ExitInitializationMode, then (unless the instance is in Event Mode at communication points) the
        event iteration at t0 and EnterContinuousTimeMode; TERMINATE_REQUESTED if the FMU asks to end."""
        st = self._inner.exit_initialization()
        if st > WARNING:
            return st
        self.failed = None
        exit_status = st                         # a warning is the master's to log
        try:
            if self.event_mode_at_points:
                self._pending_event_mode = True
            elif self._iterate(self._t0):
                return self._terminate(self._t0, self.ME["update_discrete_states"])
            else:
                self._call(self.ME["enter_continuous_time_mode"], self._inner.enter_continuous_time_mode(), self._t0)
        except _Failed as f:
            self.failed = (f.function, f.time, f.message)
            return f.status
        return exit_status

    def step(self) -> int:
        """Integrate from the current communication point to the next; an FMI status (or
        TERMINATE_REQUESTED)."""
        self.failed = None
        try:
            return self._step()
        except _Failed as f:
            self.failed = (f.function, f.time, f.message)
            return f.status
        except Exception as e:  # noqa: BLE001 - a solver's failure is the step's (reported by the master)
            if self._calls.interrupt is not None:
                raise self._calls.interrupt from None
            failure = self._calls.failure
            if failure is not None:
                self.failed = (failure[1], failure[2], "")
                return failure[0]
            self.failed = (f"fmpy's {self._solver_kind.name} solver", self._time, str(e) or type(e).__name__)
            return binding.ERROR

    def after_transfer(self, *_unused) -> int:
        """After the transfer at a communication point of an instance in Event Mode there: the event
        iteration, Continuous-Time Mode, the solver restarted (a call of the transfer list; an FMI status).
        An FMU asking to terminate here ends the run at this point (its next step reports it)."""
        if not self._pending_event_mode:
            return OK
        self._pending_event_mode = False
        self.failed = None
        try:
            self._deferred_end = self._event((), self._time, in_event_mode=True)
        except _Failed as f:
            self.failed = (f.function, f.time, f.message)
            return f.status
        return OK

    def free(self):
        self._solver = None            # CVode's memory before the FMU it calls back
        self._inner.free()

    # -- the integration -----------------------------------------------------------------------------------

    def _step(self) -> int:
        n = round((self._tc.value - self._t0) / self._h)
        end = self._t0 + (n + 1) * self._h
        t = self._time
        if self._deferred_end:                   # the iteration after the transfer at t asked to end
            return TERMINATE_REQUESTED
        if self._pending_event_mode:             # the transfer at t set the inputs in Event Mode
            self._pending_event_mode = False
            if self._event((), t, in_event_mode=True):
                return TERMINATE_REQUESTED
        elif self._solver is not None and self._reset_at_points:
            self._solver.reset(t)                # the held inputs may have jumped at t
        if self._solver is None:
            self._solver = self._solver_kind.make(self._calls, self._md, self._t0, self._stop, t)
        repeats = 0
        for point in self._solver_kind.points(t, end):
            while not (t >= point or math.isclose(t, point)):
                target, ne = point, self._next_event
                if ne is not None and (ne < t or math.isclose(ne, t)):
                    repeats += 1                 # a time event at the current time: no integration
                    if repeats > MAX_EVENT_ITERATIONS:
                        raise _Failed(binding.ERROR, self.ME["update_discrete_states"], t,
                                      f"the next event time stays at t={t:.17g}")
                    if self._event(("time",), t):
                        return TERMINATE_REQUESTED
                    continue
                if ne is not None and target > ne and not math.isclose(target, ne):
                    target = ne
                time_event = ne is not None and math.isclose(target, ne)
                state_event, _roots, t = self._solver.step(t, target)
                self._raise_call_failure(t)
                self._time = t
                self._call(self.ME["set_time"], self._calls.set_time(t), t)
                step_event = False
                if self._needs_completed:
                    st, step_event, stop = self._inner.completed_integrator_step(True)
                    self._call(self.ME["completed_integrator_step"], st, t)
                    if stop:
                        return self._terminate(t, self.ME["completed_integrator_step"])
                kinds = tuple(k for k, on in (("time", time_event), ("state", state_event), ("step", step_event))
                              if on)
                if kinds and self._event(kinds, t):
                    return TERMINATE_REQUESTED
        if self.event_mode_at_points:
            self._call(self.ME["enter_event_mode"], self._inner.enter_event_mode(), t)
            self._pending_event_mode = True
        if self._calls.warnings:
            log.warning("FMU instance '%s': %d Model Exchange call(s) returned a warning before t=%.12g",
                        self.name, self._calls.warnings, t)
            self._calls.warnings = 0
        return OK

    def _event(self, kinds: tuple, t: float, in_event_mode: bool = False) -> bool:
        """Handle an event at ``t``: Event Mode, the iteration, Continuous-Time Mode, the solver restarted;
        True if the FMU asks to end the simulation."""
        if kinds:
            self.events.append(Event(t, self.name, kinds))
        if not in_event_mode:
            self._call(self.ME["enter_event_mode"], self._inner.enter_event_mode(), t)
        if self._iterate(t):
            self._terminate(t, self.ME["update_discrete_states"])
            return True
        self._call(self.ME["enter_continuous_time_mode"], self._inner.enter_continuous_time_mode(), t)
        if self._solver is None:
            self._solver = self._solver_kind.make(self._calls, self._md, self._t0, self._stop, t)
        else:
            self._solver.reset(t)
        self._raise_call_failure(t)
        return False

    def _iterate(self, t: float) -> bool:
        """The event iteration at ``t``; True if the FMU asks to terminate."""
        name = self.ME["update_discrete_states"]
        for _ in range(MAX_EVENT_ITERATIONS):
            st, needed, stop, _nominals, _values, defined, next_time = self._inner.update_discrete_states()
            self._call(name, st, t)
            self._next_event = next_time if defined else None
            if stop:
                return True
            if not needed:
                return False
        raise _Failed(binding.ERROR, name, t, f"the event iteration did not settle in {MAX_EVENT_ITERATIONS} updates")

    def _terminate(self, t: float, function: str) -> int:
        self.end_time, self.end_reason = t, function
        return TERMINATE_REQUESTED

    def _call(self, function: str, st: int, t: float):
        if st == WARNING:
            log.warning("FMU instance '%s': %s returned a warning at t=%.12g", self.name, function, t)
        elif st:
            raise _Failed(st, function, t)

    def _raise_call_failure(self, t: float):
        failure = self._calls.failure
        if failure is not None:
            raise _Failed(failure[0], failure[1], failure[2])
