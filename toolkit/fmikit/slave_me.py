"""The continuous part of the slave (:mod:`fmikit.continuous`): Model Exchange, and the toolkit's RK4
integrator with events for Co-Simulation.

:class:`ContinuousSlave` is a base of :class:`fmikit.slave.Slave`. Its ``me_*`` methods are what the
Python FMU's binary calls for the Model Exchange functions (the binary checks the state machine; these
do the model's part): set the time and the states, get the states, derivatives, event indicators and
nominals, and the discrete update of the event iteration. :meth:`ContinuousSlave._integrate` is the
Co-Simulation step of a spec with ``advance=RK4(max_step)``.

The native layer (``fmikit/native/cs/fmikit_layer.c``) does the same in C, in the same order of
operations and with the same messages, so that the Python and the native FMU of a spec give the same
bits. Every failure is a message naming the call, the variable, its value and the time; a model error
stops the instance (as in Co-Simulation), a bad argument (a non-finite state, a wrong count) does not.

Only the standard library is imported: this module is bundled into every FMU.
"""

import math

from .continuous import MAX_BISECTIONS, MAX_EVENT_ITERATIONS, MAX_SUBSTEPS, RK4, substeps

_INF = math.inf
_isfinite = math.isfinite


class ContinuousError(ArithmeticError):
    """A value of the continuous part that is not a number the model may have (a non-finite derivative,
    indicator or state after an event, a time event that is not in the future, an event iteration that
    does not converge): a model error (it stops the instance)."""


def crossed(z0, z1):
    """True when an event indicator changed sign from ``z0`` to ``z1`` (from < 0 to >= 0, or from > 0 to
    <= 0): a state event (fmpy's rule; an indicator at 0 has no sign to leave)."""
    for a, b in zip(z0, z1):
        if (a < 0.0 and b >= 0.0) or (a > 0.0 and b <= 0.0):
            return True
    return False


class ContinuousSlave:
    """The continuous part of the generic slave (mixed into :class:`fmikit.slave.Slave`)."""

    def _continuous_setup(cls, spec):
        """Class attributes of the continuous part (called from Slave.__init_subclass__)."""
        cls._CONTINUOUS = spec.continuous
        cls._ATTRIBUTES = tuple(s.attribute for s in spec.states)
        cls._N_STATES = len(spec.states)
        cls._N_INDICATORS = len(spec.indicators)
        cls._NOMINALS = tuple(s.nominal for s in spec.states)
        cls._DERIVATIVE_NAMES = spec.derivative_names()
        cls._STATE_NAMES = tuple(s.name for s in spec.states)
        cls._INDICATOR_NAMES = tuple(i.name for i in spec.indicators)
        refs = spec.value_references()
        # the locals computed when read, (value reference, position among the derivatives / indicators):
        # der(<state>) of the states that name no derivative variable, then the indicators
        cls._DERIVATIVE_LOCALS = tuple((refs[name], k) for k, (name, s) in enumerate(zip(cls._DERIVATIVE_NAMES,
                                                                                         spec.states))
                                       if s.derivative is None)
        cls._INDICATOR_LOCALS = tuple((refs[name], k) for k, name in enumerate(cls._INDICATOR_NAMES))
        cls._COMPUTED = frozenset(vr for vr, _k in cls._DERIVATIVE_LOCALS + cls._INDICATOR_LOCALS)
        cls._DERIVATIVES = staticmethod(spec.derivatives)
        cls._EVENT_INDICATORS = staticmethod(spec.event_indicators)
        cls._ON_EVENT = None if spec.on_event is None else staticmethod(spec.on_event)
        cls._NEXT_EVENT_TIME = None if spec.next_event_time is None else staticmethod(spec.next_event_time)
        rk4 = spec.advance if isinstance(spec.advance, RK4) else None
        cls._RK4 = rk4 is not None
        cls._MAX_STEP_VR = refs[rk4.max_step] if rk4 is not None and isinstance(rk4.max_step, str) else None
        cls._MAX_STEP = rk4.max_step if rk4 is not None and cls._MAX_STEP_VR is None else None

    _continuous_setup = classmethod(_continuous_setup)

    def _continuous_init(self):
        self._next_event = None       # the next time event (absolute time), None: none
        self._event_updates = 0       # discrete updates at the current event (Model Exchange)
        self._me_instance = False     # instantiated for Model Exchange
        self._continuous_time = False  # in Continuous-Time Mode (Model Exchange)
        if self._RK4:
            self._ADVANCE = self._integrate   # do_step calls it as it calls the core's own step

    # --- the model's functions, their results checked --------------------------------------------------
    def _states(self):
        model = self._model
        return [getattr(model, a) for a in self._ATTRIBUTES]

    def _set_states(self, x):
        model = self._model
        for a, value in zip(self._ATTRIBUTES, x):
            setattr(model, a, value)

    def _derivatives_at(self, t, x, inputs):
        dx = self._DERIVATIVES(self._model, t, x, inputs)
        if len(dx) != self._N_STATES:
            raise RuntimeError(f"derivatives returned {len(dx)} values, the spec declares {self._N_STATES} "
                               "continuous states")
        dx = [float(v) for v in dx]
        for k, v in enumerate(dx):
            if not _isfinite(v):
                raise ContinuousError(f"derivative {self._DERIVATIVE_NAMES[k]} = {v!r} is not finite (at t = {t!r} s)")
        return dx

    def _indicators_at(self, t, x, inputs):
        z = self._EVENT_INDICATORS(self._model, t, x, inputs)
        if len(z) != self._N_INDICATORS:
            raise RuntimeError(f"event_indicators returned {len(z)} values, the spec declares "
                               f"{self._N_INDICATORS} event indicators")
        z = [float(v) for v in z]
        for k, v in enumerate(z):
            if not _isfinite(v):
                raise ContinuousError(f"event indicator {self._INDICATOR_NAMES[k]} = {v!r} is not finite "
                                      f"(at t = {t!r} s)")
        return z

    def _discrete_update(self, t, inputs):
        """One call of on_event at ``t``: True when it changed a state (the states are then its result)."""
        if self._ON_EVENT is None:
            return False
        x = self._states()
        xn = self._ON_EVENT(self._model, t, list(x), inputs)
        if len(xn) != self._N_STATES:
            raise RuntimeError(f"on_event returned {len(xn)} values, the spec declares {self._N_STATES} "
                               "continuous states")
        xn = [float(v) for v in xn]
        for k, v in enumerate(xn):
            if not _isfinite(v):
                raise ContinuousError(f"on_event: continuous state {self._STATE_NAMES[k]} = {v!r} is not finite "
                                      f"(at t = {t!r} s)")
        self._set_states(xn)
        self._fmi_stale = True          # discrete variables may have changed too
        return any(a != b for a, b in zip(xn, x))

    def _query_next_event(self, t):
        """The next time event after ``t`` (None: none), from next_event_time."""
        if self._NEXT_EVENT_TIME is None:
            return None
        te = float(self._NEXT_EVENT_TIME(self._model, t))
        if te == _INF:
            return None
        if not te > t:
            raise ContinuousError(f"next_event_time = {te!r} s at t = {t!r} s: a time event must come after "
                                  "the current time (inf: none)")
        return te

    def _event_iteration(self, t, inputs):
        """The discrete updates at an event of the toolkit's integrator, until one leaves the states as
        they were; then the next time event."""
        for _ in range(MAX_EVENT_ITERATIONS):
            if not self._discrete_update(t, inputs):
                break
        else:
            raise ContinuousError(_no_convergence(t))
        self._next_event = self._query_next_event(t)

    # --- Co-Simulation: RK4 with events ------------------------------------------------------------------
    def _rk4(self, t, dt, x, inputs):
        """One classical Runge-Kutta step of ``dt`` from (t, x)."""
        f = self._derivatives_at
        half = 0.5 * dt
        k1 = f(t, x, inputs)
        k2 = f(t + half, [a + half * b for a, b in zip(x, k1)], inputs)
        k3 = f(t + half, [a + half * b for a, b in zip(x, k2)], inputs)
        k4 = f(t + dt, [a + dt * b for a, b in zip(x, k3)], inputs)
        sixth = dt / 6.0
        return [a + sixth * (p + 2.0 * q + 2.0 * r + s) for a, p, q, r, s in zip(x, k1, k2, k3, k4)]

    def _integrate(self, model, t, h, inputs):
        """Co-Simulation step of ``advance=RK4(max_step)``: from t to t + h in equal substeps, each cut at a
        time event and at a state event (located by bisection), the event iteration at each event."""
        max_step = self._MAX_STEP if self._MAX_STEP_VR is None else self._fmi_values[self._MAX_STEP_VR]
        if not (max_step > 0.0 and _isfinite(max_step)):
            raise ContinuousError(f"RK4 max_step = {max_step!r} s must be finite and > 0")
        n = substeps(h, max_step)
        if n > MAX_SUBSTEPS:
            raise ContinuousError(f"a step of {h!r} s is {n} RK4 substeps of at most {max_step!r} s: more than "
                                  f"{MAX_SUBSTEPS}")
        dt = h / n
        indicators = self._N_INDICATORS > 0
        x = self._states()
        z = self._indicators_at(t, x, inputs) if indicators else None
        tc = t
        for k in range(n):
            end = t + h if k == n - 1 else t + (k + 1) * dt
            while tc < end:
                seg_end = end
                te = self._next_event
                if te is not None and te <= seg_end:
                    seg_end = te
                x1 = self._rk4(tc, seg_end - tc, x, inputs)
                event = seg_end == te
                if indicators:
                    z1 = self._indicators_at(seg_end, x1, inputs)
                    if crossed(z, z1):
                        seg_end, x1, z1 = self._locate(tc, seg_end, x, z, x1, z1, inputs)
                        event = True
                tc, x = seg_end, x1
                self._set_states(x)
                if event:
                    self._event_iteration(tc, inputs)
                    x = self._states()
                    if indicators:
                        z = self._indicators_at(tc, x, inputs)
                elif indicators:
                    z = z1
        for k, v in enumerate(x):
            if not _isfinite(v):
                raise ContinuousError(f"continuous state {self._STATE_NAMES[k]} = {v!r} is not finite "
                                      f"(at t = {tc!r} s)")

    def _locate(self, tc, t_end, x, z, x_end, z_end, inputs):
        """The state event within (tc, t_end]: (its time, the states and indicators there), by bisection
        of the RK4 step from (tc, x): the earliest time found at which an indicator has changed sign."""
        lo, hi, t_hi = 0.0, t_end - tc, t_end
        for _ in range(MAX_BISECTIONS):
            mid = lo + 0.5 * (hi - lo)
            if not (lo < mid < hi):
                break
            xm = self._rk4(tc, mid, x, inputs)
            zm = self._indicators_at(tc + mid, xm, inputs)
            if crossed(z, zm):
                hi, t_hi, x_end, z_end = mid, tc + mid, xm, zm
            else:
                lo = mid
        return t_hi, x_end, z_end

    # --- Model Exchange (called by the binary after its state check) -------------------------------------
    def _me_ready(self, call):
        """The model made and the outputs up to date, as the native layer's me_ready: False (the error
        logged) when the instance stopped or the model failed."""
        if self._refused(call):
            return False
        if self._fmi_stale or self._params_changed or self._model is None:
            try:
                self._refresh()
            except self._MODEL_ERRORS as e:
                self._error(call, str(e), stops_instance=True)
                return False
            except Exception as e:  # noqa: BLE001
                self._error(call, f"internal error {e!r}", stops_instance=True)
                return False
        return True

    def _me_model_call(self, call, f, *args):
        """(True, ``f(*args)``) of the model's continuous part; (False, None), with the error logged and
        the instance stopped, when it fails."""
        try:
            return True, f(*args)
        except ContinuousError as e:
            self._error(call, str(e), stops_instance=True)
        except self._MODEL_ERRORS as e:
            self._error(call, f"{e} (at t = {self._time!r} s)", stops_instance=True)
        except Exception as e:  # noqa: BLE001
            self._error(call, f"internal error {e!r} (at t = {self._time!r} s)", stops_instance=True)
        return False, None

    def _me_count(self, call, n, expected, what):
        if n == expected:
            return True
        self._error(call, f"{what}: {n} given, the model has {expected}")
        return False

    def me_instantiated(self):
        """The instance is a Model Exchange one (the binary says so once, after instantiating it)."""
        self._me_instance = True

    def me_set_time(self, call, time):
        if self._refused(call):
            return False
        if not _isfinite(time):
            self._error(call, f"time {time!r} s must be finite")
            return False
        self._time = float(time)
        self._fmi_stale = True
        return True

    def me_set_continuous_states(self, call, x):
        if not self._me_ready(call) or not self._me_count(call, len(x), self._N_STATES, "continuous states"):
            return False
        for k, v in enumerate(x):   # refused, the old states kept, as a non-finite input
            if not _isfinite(v):
                self._error(call, f"continuous state {k} = {v!r} is not finite")
                return False
        self._set_states([float(v) for v in x])
        self._fmi_stale = True
        return True

    def me_get_continuous_states(self, call, n):
        if not self._me_ready(call) or not self._me_count(call, n, self._N_STATES, "continuous states"):
            return None
        return [float(v) for v in self._states()]

    def me_get_derivatives(self, call, n):
        if not self._me_ready(call) or not self._me_count(call, n, self._N_STATES, "derivatives"):
            return None
        return self._me_model_call(call, self._derivatives_at, self._time, self._states(),
                                   self._fmi_values[self._INPUTS])[1]

    def me_get_event_indicators(self, call, n):
        if not self._me_ready(call) or not self._me_count(call, n, self._N_INDICATORS, "event indicators"):
            return None
        if not self._N_INDICATORS:
            return []
        return self._me_model_call(call, self._indicators_at, self._time, self._states(),
                                   self._fmi_values[self._INPUTS])[1]

    def me_get_nominals(self, call, n):
        if not self._me_count(call, n, self._N_STATES, "continuous states"):
            return None
        return list(self._NOMINALS)

    def me_enter_mode(self, call):
        """Event Mode or Continuous-Time Mode entered: a new event iteration starts at the next update."""
        if self._refused(call):
            return False
        self._event_updates = 0
        self._continuous_time = call.endswith("EnterContinuousTimeMode")
        return True

    def me_update_discrete_states(self, call):
        """One discrete update of the event iteration: (newDiscreteStatesNeeded, terminateSimulation,
        nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined,
        nextEventTime), or None when it failed."""
        if not self._me_ready(call):
            return None
        inputs = self._fmi_values[self._INPUTS]
        ok, changed = self._me_model_call(call, self._discrete_update, self._time, inputs)
        if not ok:
            return None
        self._event_updates += 1
        if changed and self._event_updates >= MAX_EVENT_ITERATIONS:
            self._error(call, _no_convergence(self._time), stops_instance=True)
            return None
        ok, te = self._me_model_call(call, self._query_next_event, self._time)
        if not ok:
            return None
        self._next_event = te
        return (changed, False, False, changed, te is not None, 0.0 if te is None else te)

    def me_completed_integrator_step(self, call):
        """(enterEventMode, terminateSimulation): there are no step events."""
        if self._refused(call):
            return None
        return (False, False)

    # --- values computed when read: der(<state>) and the event indicators --------------------------------
    def _computed_into_table(self, call, vrs):
        """The derivative and indicator locals among ``vrs`` computed into the value table (the outputs
        refreshed first); False when that failed (the error logged)."""
        wanted = self._COMPUTED.intersection(vrs)
        if not wanted:
            return True
        vals, t, x, inputs = self._fmi_values, self._time, self._states(), self._fmi_values[self._INPUTS]
        if any(vr in wanted for vr, _k in self._DERIVATIVE_LOCALS):
            ok, dx = self._me_model_call(call, self._derivatives_at, t, x, inputs)
            if not ok:
                return False
            for vr, k in self._DERIVATIVE_LOCALS:
                vals[vr] = dx[k]
        if any(vr in wanted for vr, _k in self._INDICATOR_LOCALS):
            ok, z = self._me_model_call(call, self._indicators_at, t, x, inputs)
            if not ok:
                return False
            for vr, k in self._INDICATOR_LOCALS:
                vals[vr] = z[k]
        return True

    # --- FMU state of the continuous part ----------------------------------------------------------------
    def _continuous_state(self):
        if not self._CONTINUOUS or self._model is None:
            return None
        return {"states": [float(v) for v in self._states()], "next_event": self._next_event,
                "event_updates": self._event_updates}

    def _restore_continuous(self, saved):
        if saved is None:
            return
        self._set_states([float(v) for v in saved["states"]])
        self._next_event = None if saved["next_event"] is None else float(saved["next_event"])
        self._event_updates = int(saved["event_updates"])


def _no_convergence(t):
    return (f"the event iteration does not converge: {MAX_EVENT_ITERATIONS} discrete updates at t = {t!r} s "
            "each changed the states (on_event must reach a fixed point)")
