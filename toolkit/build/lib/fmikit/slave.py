"""The slave base: runs an :class:`~fmikit.spec.FmuSpec` model as a pythonfmu ``Fmi2Slave``.

The builder generates, per FMU, ``class <ModelIdentifier>(Slave): SPEC = <the spec>``; this class does
the FMI side generically and calls only the spec's ``model``, ``evaluate`` and ``advance`` (and the
model's optional ``get_state``/``set_state``).

Error channel. A failed call never raises into pythonfmu or the FMU binary: it logs one message with
status fmi2Error (naming the instance, the FMI call, the variable, its value and what is allowed) and
returns normally; the binary (``fmikit/native``) returns the worst status logged during the call. A model
error at initialization or during a step stops the instance: later calls are refused with fmi2Error
until fmi2Reset, a restored FMU state or fmi2FreeInstance.

Value table (the contract with the binary's fast path). All values live in ``_fmi_values``, a list
indexed by value reference (parameters, inputs, outputs, in the spec's order); ``_fmi_is_input`` marks
the inputs; ``_fmi_stale`` is true when the outputs must be recomputed before they are read;
``_fmi_failure`` is None or the message that stopped the instance; ``FEEDTHROUGH`` says whether setting
an input makes the outputs stale. With ``_fmi_value_table = True`` the binary reads up-to-date values and
writes finite inputs directly in that list, calls ``_fmi_refresh()`` before reading stale outputs, and
``get_real``/``set_real`` for everything else.

Only the standard library and pythonfmu are imported: this module is bundled into every FMU.
"""

import math

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Status

_NAN = float("nan")
_INF = float("inf")
_isfinite = math.isfinite


class _Var:
    """Metadata of one FMI variable as the slave needs it at run time."""

    __slots__ = ("name", "kind", "causality", "start")

    def __init__(self, name, kind, causality, start):
        self.name, self.kind, self.causality, self.start = name, kind, causality, start


class Slave(Fmi2Slave):
    """Generic FMI 2.0 co-simulation slave of an FmuSpec (set ``SPEC`` in a subclass)."""

    SPEC = None
    #: the binary may read and write the value table directly (see the module docstring)
    _fmi_value_table = True
    FEEDTHROUGH = True

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        spec = cls.SPEC
        if spec is None:
            return
        meta = []
        for p in spec.parameters:
            meta.append(_Var(p.name, p.kind, "parameter", p.start))
        for i in spec.inputs:
            meta.append(_Var(i.name, "real", "input", i.start))
        for o in spec.outputs:
            meta.append(_Var(o.name, "real", "output", 0.0))
        cls._META = tuple(meta)
        cls._FIRST_INPUT = len(spec.parameters)
        cls._N_INPUTS = len(spec.inputs)
        cls._FIRST_OUTPUT = cls._FIRST_INPUT + cls._N_INPUTS
        cls._N_OUTPUTS = len(spec.outputs)
        cls._IS_INPUT = tuple(m.causality == "input" for m in meta)
        # slices of the value table, built once: the hot path slices the inputs and assigns the outputs
        cls._INPUTS = slice(cls._FIRST_INPUT, cls._FIRST_OUTPUT)
        cls._OUTPUTS = slice(cls._FIRST_OUTPUT, cls._FIRST_OUTPUT + cls._N_OUTPUTS)
        cls._PARAM_NAMES = tuple(p.name for p in spec.parameters)
        cls.FEEDTHROUGH = spec.feedthrough
        cls._EAGER = spec.eager_outputs
        cls._MODEL_ERRORS = spec.model_errors
        # bound once: the step loop calls them at every communication point
        cls._EVALUATE = staticmethod(spec.evaluate)
        # None: nothing to advance (outputs that are functions of time and inputs): no call per step
        cls._ADVANCE = None if spec.advance is None else staticmethod(spec.advance)
        cls.description = spec.description
        cls.author, cls.version, cls.license = spec.author, spec.version, spec.license

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        cls = type(self)
        if cls.SPEC is None:
            raise TypeError(f"{cls.__name__}: a Slave subclass must set SPEC")
        self.modelName = cls.SPEC.model_identifier
        self._fmi_values = [m.start for m in cls._META]
        self._fmi_is_input = list(cls._IS_INPUT)
        self._fmi_stale = True
        self._fmi_failure = None
        self._params_changed = True
        self._model = None
        self._initialized = False
        self._time = 0.0

    # --- error channel ---------------------------------------------------------------------------------
    def _error(self, call, message, stops_instance=False):
        """Log an fmi2Error (the binary turns it into the call's status)."""
        text = f"{self.instance_name}: {call}: {message}"
        if stops_instance and self._fmi_failure is None:
            self._fmi_failure = text
        self.log(text, Fmi2Status.error)

    def _refused(self, call):
        """True (and an fmi2Error logged) when the instance stopped after an error."""
        if self._fmi_failure is None:
            return False
        self.log(f"{self.instance_name}: {call} refused: the instance stopped after an error "
                 f"({self._fmi_failure}); call fmi2Reset or fmi2FreeInstance", Fmi2Status.error)
        return True

    # --- the model ---------------------------------------------------------------------------------------
    def _ensure_model(self):
        if self._params_changed or self._model is None:
            vals = self._fmi_values
            self._model = self.SPEC.model(dict(zip(self._PARAM_NAMES, vals)))
            self._params_changed = False
            self._fmi_stale = True

    def _refresh(self):
        """Recompute the outputs from the model (for the current inputs, state and time)."""
        if self._params_changed:
            self._ensure_model()
        vals = self._fmi_values
        outs = self._EVALUATE(self._model, self._time, vals[self._INPUTS])
        if len(outs) != self._N_OUTPUTS:
            raise RuntimeError(f"evaluate returned {len(outs)} values, the spec declares {self._N_OUTPUTS} outputs")
        vals[self._OUTPUTS] = outs
        # one C-level sum instead of a test per output: inf or nan in, inf or nan out (a finite sum that
        # overflows is sorted out by the exact check); a non-number raises TypeError, the outputs stale
        total = sum(outs)
        if total - total != 0.0:
            self._raise_non_finite_output()
        self._fmi_stale = False

    def _raise_non_finite_output(self):
        vals, o = self._fmi_values, self._FIRST_OUTPUT
        for k in range(self._N_OUTPUTS):
            x = vals[o + k]
            if not (isinstance(x, (int, float)) and _isfinite(x)):
                self._fmi_stale = True
                raise ArithmeticError(f"output {self._META[o + k].name} = {x!r} is not finite")
        # finite outputs whose sum overflowed: nothing to report

    # --- FMI calls ---------------------------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._time = float(start_time)
        self._fmi_stale = True

    def exit_initialization_mode(self):
        try:
            self._refresh()
            self._initialized = True
        except self._MODEL_ERRORS as e:
            self._error("fmi2ExitInitializationMode", str(e), stops_instance=True)
        except Exception as e:  # noqa: BLE001 - a bug in the model: report it, keep the host alive
            self._error("fmi2ExitInitializationMode", f"internal error {e!r}", stops_instance=True)

    def do_step(self, current_time, step_size):
        # one test for the common case; _step_refused sorts out and reports what is wrong
        if (self._fmi_failure is not None or not self._initialized or not 0.0 < step_size < _INF
                or current_time - current_time != 0.0):
            return self._step_refused(current_time, step_size)
        try:
            if self._fmi_stale:
                self._refresh()
            advance = self._ADVANCE
            if advance is not None:
                advance(self._model, current_time, step_size, self._fmi_values[self._INPUTS])
            self._time = current_time + step_size
            if self._EAGER:
                self._refresh()
            else:
                self._fmi_stale = True
        except self._MODEL_ERRORS as e:
            self._error("fmi2DoStep", f"{e} (step from t = {current_time!r} s)", stops_instance=True)
        except Exception as e:  # noqa: BLE001
            self._error("fmi2DoStep", f"internal error {e!r} at t = {current_time!r} s", stops_instance=True)
        return True

    def _step_refused(self, current_time, step_size):
        if self._fmi_failure is not None:
            self._refused("fmi2DoStep")
        elif not self._initialized:
            self._error("fmi2DoStep", "called before fmi2ExitInitializationMode")
        else:
            self._error("fmi2DoStep", f"communication step {step_size!r} s at t = {current_time!r} s: "
                        "the step must be finite and > 0 and the time finite")
        return True

    def _fmi_refresh(self):
        """Bring stale outputs up to date (what fmi2GetReal does first; the binary calls it, then reads the
        table). False, with the error logged, when the model fails: the instance stops."""
        try:
            self._refresh()
            return True
        except self._MODEL_ERRORS as e:
            self._error("fmi2GetReal", str(e), stops_instance=True)
        except Exception as e:  # noqa: BLE001
            self._error("fmi2GetReal", f"internal error {e!r}", stops_instance=True)
        return False

    def get_real(self, vrs):
        if self._fmi_failure is not None and self._refused("fmi2GetReal"):
            # the values as they were at the failure, for diagnostics only: the status is fmi2Error
            return [float(self._fmi_values[vr]) for vr in vrs]
        if self._fmi_stale and not self._fmi_refresh():
            return [_NAN] * len(vrs)
        vals = self._fmi_values
        try:
            return [vals[vr] for vr in vrs]   # the binary converts with PyFloat_AsDouble
        except (IndexError, TypeError):
            self._error("fmi2GetReal", f"value reference out of range in {list(vrs)!r} "
                        f"(0..{len(self._META) - 1})")
        return [_NAN] * len(vrs)

    def set_real(self, vrs, values):
        if self._refused("fmi2SetReal"):
            return
        is_input, vals = self._fmi_is_input, self._fmi_values
        try:
            for vr, x in zip(vrs, values):
                if 0 <= vr < len(vals) and is_input[vr] and x - x == 0.0:   # the common case: a finite input
                    vals[vr] = x
                else:
                    self._set_real_checked(vr, x)
            if self.FEEDTHROUGH:
                self._fmi_stale = True
        except Exception as e:  # noqa: BLE001
            self._error("fmi2SetReal", f"internal error {e!r}")

    def _set_real_checked(self, vr, x):
        """set_real of anything but a finite input: validate and report."""
        if not 0 <= vr < len(self._META):
            self._error("fmi2SetReal", f"value reference {vr} does not exist (0..{len(self._META) - 1})")
            return
        m = self._META[vr]
        if m.causality == "input":
            self._error("fmi2SetReal", f"input {m.name} = {x!r} rejected: it must be finite "
                        f"(allowed range (-inf, +inf)); the previous value {self._fmi_values[vr]!r} is kept")
        elif m.causality == "parameter" and m.kind == "real":
            if self._initialized:
                self._error("fmi2SetReal", f"parameter {m.name} is fixed: it cannot change after "
                            f"initialization (value {x!r} rejected)")
            else:
                self._fmi_values[vr] = float(x)
                self._params_changed = True
                self._fmi_stale = True      # every output may depend on a parameter
        else:
            self._error("fmi2SetReal", f"variable {m.name} (causality {m.causality}, type {m.kind}) "
                        "cannot be set with fmi2SetReal")

    def get_boolean(self, vrs):
        try:
            out = []
            for vr in vrs:
                if not (0 <= vr < len(self._META) and self._META[vr].kind == "bool"):
                    self._error("fmi2GetBoolean", f"value reference {vr} is not a Boolean variable")
                    return [False] * len(vrs)
                out.append(bool(self._fmi_values[vr]))
            return out
        except Exception as e:  # noqa: BLE001
            self._error("fmi2GetBoolean", f"internal error {e!r}")
            return [False] * len(vrs)

    def set_boolean(self, vrs, values):
        if self._refused("fmi2SetBoolean"):
            return
        try:
            for vr, x in zip(vrs, values):
                m = self._META[vr] if 0 <= vr < len(self._META) else None
                if m is None or m.kind != "bool" or m.causality != "parameter":
                    self._error("fmi2SetBoolean", f"value reference {vr} is not a Boolean parameter")
                elif self._initialized:
                    self._error("fmi2SetBoolean", f"parameter {m.name} is fixed: it cannot change after "
                                "initialization")
                else:
                    self._fmi_values[vr] = bool(x)
                    self._params_changed = True
                    self._fmi_stale = True
        except Exception as e:  # noqa: BLE001
            self._error("fmi2SetBoolean", f"internal error {e!r}")

    def get_integer(self, vrs):
        self._error("fmi2GetInteger", f"this FMU has no Integer variables (value references {list(vrs)!r})")
        return [0] * len(vrs)

    def get_string(self, vrs):
        self._error("fmi2GetString", f"this FMU has no String variables (value references {list(vrs)!r})")
        return [""] * len(vrs)

    def set_integer(self, vrs, values):
        self._error("fmi2SetInteger", f"this FMU has no Integer variables (value references {list(vrs)!r})")

    def set_string(self, vrs, values):
        self._error("fmi2SetString", f"this FMU has no String variables (value references {list(vrs)!r})")

    # --- FMU state: everything the instance remembers ---------------------------------------------------
    def _get_fmu_state(self):
        try:
            model = self._model
            core = model.get_state() if model is not None and hasattr(model, "get_state") else None
            return {"values": list(self._fmi_values), "core": core, "time": self._time,
                    "initialized": self._initialized, "failure": self._fmi_failure,
                    "model": self.SPEC.model_identifier}
        except Exception as e:  # noqa: BLE001
            self._error("fmi2GetFMUstate", f"internal error {e!r}")
            return {}

    def _set_fmu_state(self, state):
        """Restore a state of this model atomically: a state that is not one (another model's, or
        undecodable bytes) is reported as fmi2Error and leaves the instance as it was."""
        try:
            mine = self.SPEC.model_identifier
            if not isinstance(state, dict) or state.get("model") != mine:
                if isinstance(state, dict) and "undecodable" in state:
                    why = f"the serialized state could not be decoded ({state['undecodable']})"
                else:
                    owner = state.get("model") if isinstance(state, dict) else type(state).__name__
                    why = f"the state belongs to {owner!r}, not to {mine}"
                self._error("fmi2SetFMUstate", why + "; the instance is unchanged")
                return
            values = list(state["values"])
            if len(values) != len(self._fmi_values) or not all(isinstance(x, (int, float)) for x in values):
                raise ValueError(f"{len(values)} values, expected {len(self._fmi_values)} numbers")
            saved = (self._fmi_values, self._model, self._params_changed, self._time, self._initialized,
                     self._fmi_failure, self._fmi_stale)
            try:
                # the table is replaced in place: the binary's fast path holds no reference to the old list
                self._fmi_values = values
                self._params_changed = True
                self._model = None
                if state["core"] is not None:
                    self._ensure_model()
                    self._model.set_state(state["core"])
                self._time = float(state["time"])
                self._initialized = bool(state["initialized"])
                self._fmi_failure = state["failure"]
                self._fmi_stale = True
            except Exception:
                (self._fmi_values, self._model, self._params_changed, self._time, self._initialized,
                 self._fmi_failure, self._fmi_stale) = saved
                raise
        except Exception as e:  # noqa: BLE001
            self._error("fmi2SetFMUstate", f"the state could not be restored ({e!r}); the instance is unchanged")

    @staticmethod
    def _fmu_state_from_bytes(state):
        # an exception here would be fmi2Fatal in pythonfmu's bridge: report bad bytes at fmi2SetFMUstate
        import json
        try:
            return json.loads(bytes(state).decode("utf-8"))
        except Exception as e:  # noqa: BLE001
            return {"model": None, "undecodable": repr(e)}
