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
indexed by value reference (parameters, calculated parameters, inputs, outputs, locals, in the spec's
order; a float, int, bool, str or bytes by the variable's type, :mod:`fmikit.types`); ``_fmi_is_real``
marks the Real variables (the only ones fmi2GetReal may read from the table), ``_fmi_is_input`` the
Real inputs whose only bound is finiteness (the only ones fmi2SetReal may write directly);
``_fmi_stale`` is true when the outputs must be recomputed before they are read; ``_fmi_failure`` is
None or the message that stopped the instance; ``FEEDTHROUGH`` says whether setting an input makes the
outputs stale. With ``_fmi_value_table = True``
the binary reads up-to-date Real values and writes finite unbounded Real inputs directly in that list,
calls ``_fmi_refresh()`` before reading stale outputs, and the get_*/set_* methods for everything else.

Bounds. Every parameter and input value is checked against its spec variable (:meth:`fmikit.spec.
_Variable.check`: type, min/max with open ends, finiteness) before the model sees it: an input at
fmi2Set* (fmi2Error, the previous value kept), a fixed parameter before the model factory is called
(fmi2Error at fmi2ExitInitializationMode, as the native layer does), a tunable parameter set between
steps at fmi2Set* (fmi2Error, the previous value kept) before ``model.set_parameter(name, value)``.

Types. Every value is checked and converted by its variable's row of :mod:`fmikit.types` (an Int64 or
UInt64 is a Python int, exact; a Float32 is rounded to float32; a Binary is bytes). The FMI 2.0 calls are
``get_real``/``set_real``, ``get_integer`` (Integer and Enumeration), ``get_boolean``, ``get_string``;
FMI 3.0's types without an FMI 2.0 call have ``get_float32``/``set_float32``, ``get_int8`` ...
``get_uint64`` (``get_int64`` reads an Enumeration too, as fmi3GetInt64 does) and ``get_binary``/
``set_binary``, whose messages name the FMI 3.0 call.

Words. A message names the FMI call in the words of the binary's FMI version, which the binary tells the
slave at creation (``_fmi_speak(3)``: fmi3GetFloat64, fmi3GetInt32, fmi3Reset, ...; FMI 2.0's words until
then, as this docstring uses them).

Only the standard library, pythonfmu and the toolkit's spec and type table are imported: this module is
bundled into every FMU.
"""

import math

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Status

from .slave_me import ContinuousError, ContinuousSlave
from .spec import BoundError
from .types import BY_KIND, TYPES, article, call as _call_of, element as _element


def _version(call: str) -> int:
    """The FMI version of a call's name (fmi2GetReal: 2, fmi3GetFloat32: 3)."""
    return 3 if call.startswith("fmi3") else 2


_NAN = float("nan")
_INF = float("inf")
_isfinite = math.isfinite


class _Var:
    """Metadata of one FMI variable as the slave needs it at run time (``var``: the spec variable)."""

    __slots__ = ("name", "kind", "causality", "start", "var", "type")

    def __init__(self, var):
        self.var, self.type = var, BY_KIND[var.kind]
        self.name, self.kind, self.causality = var.name, var.kind, var.causality
        self.start = var.start if var.start is not None else _ZERO[var.kind]


#: the value of a variable that declares no start: its type's zero (0.0, 0, False, "")
_ZERO = {t.kind: t.python() for t in TYPES}
#: what each fmi<v>Get<T>/fmi<v>Set<T> call accepts, by (v, T): the kinds read with it (an Enumeration
#: with fmi2GetInteger and with fmi3GetInt64)
_CALL_KINDS = {}
for _t in TYPES:
    for _v in (2, 3):
        if _call_of(_t, _v):
            _CALL_KINDS[_v, _call_of(_t, _v)] = _CALL_KINDS.get((_v, _call_of(_t, _v)), ()) + (_t.kind,)
del _t, _v


class _Words:
    """The FMI calls the slave's messages name, in the words of FMI version ``v``: ``get_real`` ... ``set_string``
    the calls of the accessors both versions have (fmi2GetReal or fmi3GetFloat64, ...), ``real`` ...
    ``string`` their ``<T>`` ("Real" or "Float64", ...), and the other calls the slave names. The binary tells
    the slave its version (:meth:`Slave._fmi_speak`); FMI 2.0's until then."""

    def __init__(self, v):
        f, state = f"fmi{v}", "FMUstate" if v == 2 else "FMUState"
        self.exit_initialization, self.do_step = f"{f}ExitInitializationMode", f"{f}DoStep"
        self.get_state, self.set_state = f"{f}Get{state}", f"{f}Set{state}"
        self.reset, self.free = f"{f}Reset", f"{f}FreeInstance"
        # the Model Exchange modes, named as each version's state machine names them
        self.event_mode, self.continuous_time_mode = (("event mode", "continuous-time mode") if v == 2
                                                      else ("Event Mode", "Continuous-Time Mode"))
        for kind in ("real", "integer", "bool", "string"):
            name, t = BY_KIND[kind].call2.lower(), _call_of(BY_KIND[kind], v)
            setattr(self, name, t)
            setattr(self, f"get_{name}", f"{f}Get{t}")
            setattr(self, f"set_{name}", f"{f}Set{t}")


_WORDS = {v: _Words(v) for v in (2, 3)}


class Slave(ContinuousSlave, Fmi2Slave):
    """Generic FMI 2.0 co-simulation slave of an FmuSpec (set ``SPEC`` in a subclass)."""

    SPEC = None
    #: the words of the calls in messages (an instance's: :meth:`_fmi_speak`)
    _words = _WORDS[2]
    #: the binary may read and write the value table directly (see the module docstring)
    _fmi_value_table = True
    FEEDTHROUGH = True

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        spec = cls.SPEC
        if spec is None:
            return
        # one entry per scalar: an array input or output is its scalars (fmikit.spec.scalar_names), in
        # the inputs the core is given and in the outputs it returns
        meta = tuple(_Var(v) for v in spec.scalar_variables)
        cls._META = meta
        # values per value reference in FMI 3.0 (read by its binary): an array of n is n at its first
        # scalar's value reference and 0 at the others, which are no FMI 3.0 variable
        cls._ELEMENTS = tuple(k for v in spec.variables for k in (v.size,) + (0,) * (v.size - 1))
        n_par, n_calc = len(spec.parameters), len(spec.calculated_parameters)
        cls._N_PARAMS = n_par
        cls._CALCULATED = slice(n_par, n_par + n_calc)
        cls._N_CALCULATED = n_calc
        cls._FIRST_INPUT = n_par + n_calc
        cls._N_INPUTS = sum(i.size for i in spec.inputs)
        cls._FIRST_OUTPUT = cls._FIRST_INPUT + cls._N_INPUTS
        # the outputs and then the locals: what evaluate returns
        cls._N_OUTPUTS = sum(o.size for o in spec.outputs) + len(spec.locals)
        cls._continuous_setup(spec)
        # read from the table by the binary: the Reals but the locals of the continuous part computed when
        # read (get_real computes them)
        cls._IS_REAL = tuple(m.kind == "real" and vr not in cls._COMPUTED for vr, m in enumerate(meta))
        # set directly (by the binary's fast path too): a Real input whose only bound is finiteness
        cls._IS_INPUT = tuple(m.causality == "input" and m.kind == "real" and not m.var.checked for m in meta)
        # slices of the value table, built once: the hot path slices the inputs and assigns the outputs
        cls._INPUTS = slice(cls._FIRST_INPUT, cls._FIRST_OUTPUT)
        cls._OUTPUTS = slice(cls._FIRST_OUTPUT, cls._FIRST_OUTPUT + cls._N_OUTPUTS)
        cls._PARAM_NAMES = tuple(p.name for p in spec.parameters)
        cls.FEEDTHROUGH = spec.feedthrough
        cls._EAGER = spec.eager_outputs
        cls._MODEL_ERRORS = tuple(spec.model_errors) + (BoundError, ContinuousError)
        # bound once: the step loop calls them at every communication point
        cls._EVALUATE = staticmethod(spec.evaluate)
        # None: nothing to advance (outputs that are functions of time and inputs): no call per step
        cls._ADVANCE = None if spec.advance is None else staticmethod(spec.advance)
        # outputs and locals all Real: one sum checks them (_refresh); else each by its type
        if not all(cls._IS_REAL[cls._OUTPUTS]):
            cls._refresh = cls._refresh_typed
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
        self._fmi_is_real = list(cls._IS_REAL)
        self._fmi_stale = True
        self._fmi_failure = None
        self._params_changed = True
        self._model = None
        self._initialized = False
        self._time = 0.0
        self._continuous_init()

    def _fmi_speak(self, version):
        """Name the calls in FMI ``version``'s words (2 or 3): the binary says its version at creation."""
        self._words = _WORDS[int(version)]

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
        # the native layer's words (fmikit/native/cs/fmi2_cs.c, refused()): both FMUs of a spec log the same
        w = self._words
        self._error(call, f"refused: the instance stopped after an error ({self._fmi_failure}); "
                          f"call {w.reset} or {w.free}")
        return True

    # --- the model ---------------------------------------------------------------------------------------
    def _ensure_model(self):
        if self._params_changed or self._model is None:
            vals, meta = self._fmi_values, self._META
            # every parameter against its bounds before the model sees it (BoundError: the one message)
            for k in range(self._N_PARAMS):
                vals[k] = meta[k].var.check(vals[k])
            self._model = self.SPEC.model(dict(zip(self._PARAM_NAMES, vals)))
            self._params_changed = False
            self._fmi_stale = True
            if self._N_CALCULATED:
                self._calculate()

    def _calculate(self):
        """The calculated parameters from the model (spec.calculate), each of its type."""
        values = list(self.SPEC.calculate(self._model))
        if len(values) != self._N_CALCULATED:
            raise RuntimeError(f"calculate returned {len(values)} values, the spec declares "
                               f"{self._N_CALCULATED} calculated parameters")
        first = self._CALCULATED.start
        for k, x in enumerate(values):
            values[k] = self._typed_result(first + k, x)
        self._fmi_values[self._CALCULATED] = values

    def _typed_result(self, vr, x):
        """A value the model computed (output, local, calculated parameter) in its variable's type, or
        ArithmeticError (a Real that is not finite) / TypeError (a value of another type)."""
        m = self._META[vr]
        try:
            return m.var.check(x)
        except BoundError as e:
            error = e
        if m.type.convert(x) is None:
            raise TypeError(f"{m.causality} {m.name} = {x!r} is not a valid {m.type.name}")
        if m.kind == "real":
            raise ArithmeticError(f"{m.causality} {m.name} = {x!r} is not finite")
        raise ArithmeticError(f"{m.causality} {error}")     # outside its type's range (a Float32's, an Int8's)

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

    def _refresh_typed(self):
        """_refresh of a model with outputs or locals that are not all Real: each checked by its type."""
        if self._params_changed:
            self._ensure_model()
        vals = self._fmi_values
        outs = self._EVALUATE(self._model, self._time, vals[self._INPUTS])
        if len(outs) != self._N_OUTPUTS:
            raise RuntimeError(f"evaluate returned {len(outs)} values, the spec declares {self._N_OUTPUTS} "
                               "outputs and locals")
        o = self._FIRST_OUTPUT
        typed = [self._typed_result(o + k, x) for k, x in enumerate(outs)]
        vals[self._OUTPUTS] = typed
        self._fmi_stale = False

    def _raise_non_finite_output(self):
        vals, o = self._fmi_values, self._FIRST_OUTPUT
        for k in range(self._N_OUTPUTS):
            x = vals[o + k]
            if not (isinstance(x, (int, float)) and _isfinite(x)):
                self._fmi_stale = True
                m = self._META[o + k]   # an output or a local, named as the native layer names it
                raise ArithmeticError(f"{m.causality} {m.name} = {x!r} is not finite")
        # finite outputs whose sum overflowed: nothing to report

    # --- FMI calls ---------------------------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._time = float(start_time)
        self._fmi_stale = True

    def exit_initialization_mode(self):
        try:
            self._refresh()
            if self._RK4 and not self._me_instance:    # the toolkit's integrator: the initial event
                self._event_iteration(self._time, self._fmi_values[self._INPUTS])
            self._initialized = True
        except self._MODEL_ERRORS as e:
            self._error(self._words.exit_initialization, str(e), stops_instance=True)
        except Exception as e:  # noqa: BLE001 - a bug in the model: report it, keep the host alive
            self._error(self._words.exit_initialization, f"internal error {e!r}", stops_instance=True)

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
            self._error(self._words.do_step, f"{e} (step from t = {current_time!r} s)", stops_instance=True)
        except Exception as e:  # noqa: BLE001
            self._error(self._words.do_step, f"internal error {e!r} at t = {current_time!r} s", stops_instance=True)
        return True

    def _step_refused(self, current_time, step_size):
        w = self._words
        if self._fmi_failure is not None:
            self._refused(w.do_step)
        elif not self._initialized:
            self._error(w.do_step, f"called before {w.exit_initialization}")
        else:
            self._error(w.do_step, f"communication step {step_size!r} s at t = {current_time!r} s: "
                        "the step must be finite and > 0 and the time finite")
        return True

    def _fmi_refresh(self):
        """Bring stale outputs up to date (what fmi2GetReal does first; the binary calls it, then reads the
        table). False, with the error logged, when the model fails: the instance stops."""
        try:
            self._refresh()
            return True
        except self._MODEL_ERRORS as e:
            self._error(self._words.get_real, str(e), stops_instance=True)
        except Exception as e:  # noqa: BLE001
            self._error(self._words.get_real, f"internal error {e!r}", stops_instance=True)
        return False

    def get_real(self, vrs):
        if self._fmi_failure is not None and self._refused(self._words.get_real):
            # the values as they were at the failure, for diagnostics only: the status is fmi2Error
            vals, is_real = self._fmi_values, self._IS_REAL
            return [float(vals[vr]) if 0 <= vr < len(vals) and (is_real[vr] or vr in self._COMPUTED) else _NAN
                    for vr in vrs]
        if self._fmi_stale and not self._fmi_refresh():
            return [_NAN] * len(vrs)
        vals, is_real = self._fmi_values, self._IS_REAL
        try:
            if all(is_real[vr] for vr in vrs) and min(vrs, default=0) >= 0:
                return [vals[vr] for vr in vrs]   # the binary converts with PyFloat_AsDouble
            if self._COMPUTED and all(is_real[vr] or vr in self._COMPUTED for vr in vrs) and min(vrs) >= 0:
                # der(<state>) and event indicators: computed now
                if not self._computed_into_table("fmi2GetReal", vrs):
                    return [_NAN] * len(vrs)
                return [vals[vr] for vr in vrs]
        except (IndexError, TypeError):
            pass
        self._wrong_references(self._words.get_real, self._words.real, vrs)
        return [_NAN] * len(vrs)

    def _variable(self, call, fmi_type, vr):
        """The variable of value reference ``vr`` when it exists and is of ``fmi_type``; else None, with
        the error logged."""
        if not (isinstance(vr, int) and 0 <= vr < len(self._META)):
            self._error(call, f"value reference {vr!r} does not exist (0..{len(self._META) - 1})")
            return None
        m = self._META[vr]
        version = _version(call)
        if m.kind not in _CALL_KINDS[version, fmi_type]:
            self._error(call, f"variable {m.name} (value reference {vr}) is "
                              f"{article(_element(m.type, version) or m.type.name)}, not {article(fmi_type)}")
            return None
        return m

    def _wrong_references(self, call, fmi_type, vrs):
        """Report the first value reference of ``vrs`` that does not exist or is not of ``fmi_type``."""
        for vr in vrs:
            if self._variable(call, fmi_type, vr) is None:
                return

    def _get(self, call, fmi_type, vrs, default):
        """fmi2GetInteger/Boolean/String, fmi3GetFloat32 ... fmi3GetBinary: the values of ``vrs`` (all read
        with the call of ``fmi_type``), outputs refreshed."""
        n = len(vrs)
        try:
            kinds, meta = _CALL_KINDS[_version(call), fmi_type], self._META
            if not all(isinstance(vr, int) and 0 <= vr < len(meta) and meta[vr].kind in kinds for vr in vrs):
                self._wrong_references(call, fmi_type, vrs)
                return [default] * n
            if self._fmi_failure is not None and self._refused(call):
                return [self._fmi_values[vr] for vr in vrs]
            if self._fmi_stale and not self._fmi_refresh():
                return [default] * n
            vals = self._fmi_values
            return [vals[vr] for vr in vrs]
        except Exception as e:  # noqa: BLE001
            self._error(call, f"internal error {e!r}")
            return [default] * n

    def get_integer(self, vrs):
        w = self._words
        return self._get(w.get_integer, w.integer, vrs, 0)

    def get_boolean(self, vrs):
        w = self._words
        return self._get(w.get_boolean, w.boolean, vrs, False)

    def get_string(self, vrs):
        w = self._words
        return self._get(w.get_string, w.string, vrs, "")

    def set_real(self, vrs, values):
        w = self._words
        if self._refused(w.set_real):
            return
        is_input, vals = self._fmi_is_input, self._fmi_values
        try:
            for vr, x in zip(vrs, values):
                if 0 <= vr < len(vals) and is_input[vr] and x - x == 0.0:   # the common case: a finite input
                    vals[vr] = x
                else:
                    self._set_checked(w.set_real, w.real, vr, x)
            if self.FEEDTHROUGH:
                self._fmi_stale = True
        except Exception as e:  # noqa: BLE001
            self._error(w.set_real, f"internal error {e!r}")

    def _set(self, call, fmi_type, vrs, values):
        if self._refused(call):
            return
        try:
            for vr, x in zip(vrs, values):
                self._set_checked(call, fmi_type, vr, x)
            if self.FEEDTHROUGH:
                self._fmi_stale = True
        except Exception as e:  # noqa: BLE001
            self._error(call, f"internal error {e!r}")

    def set_integer(self, vrs, values):
        w = self._words
        self._set(w.set_integer, w.integer, vrs, values)

    def set_boolean(self, vrs, values):
        w = self._words
        self._set(w.set_boolean, w.boolean, vrs, values)

    def set_string(self, vrs, values):
        w = self._words
        self._set(w.set_string, w.string, vrs, values)

    def _set_checked(self, call, fmi_type, vr, x):
        """One value of an fmi2Set* call (anything but a finite unbounded Real input): check and report."""
        m = self._variable(call, fmi_type, vr)
        if m is None:
            return
        if x is None:     # a NULL fmi2String
            self._error(call, f"{m.causality} {m.name}: NULL is not a value")
            return
        if self._continuous_time and (m.causality == "parameter" or m.causality == "input" and m.type.kind != "real"):
            # only a continuous (Float64) input changes in Continuous-Time Mode; a discrete input or a
            # parameter changes at an event (FMI 2.0 section 3.2.3, FMI 3.0 section 3.2.1), as in the native layer
            w = self._words
            self._error(call, f"{m.causality} {m.name} is discrete: it can change in {w.event_mode} only, "
                              f"not in {w.continuous_time_mode}")
            return
        vals = self._fmi_values
        if m.causality == "input":
            try:
                vals[vr] = m.var.check(x)
            except BoundError as e:
                self._error(call, f"input {e}; the previous value {vals[vr]!r} is kept")
        elif m.causality == "parameter":
            if not self._initialized:
                # checked before the model is made (fmi2ExitInitializationMode), as the native layer does
                vals[vr] = float(x) if m.type.is_float else x
                self._params_changed = True
                self._fmi_stale = True      # every output may depend on a parameter
            elif m.var.tunable:
                self._tune(call, vr, m, x)
            else:
                self._error(call, f"parameter {m.name} is fixed: it cannot change after "
                            f"initialization (value {x!r} rejected)")
        else:
            self._error(call, f"variable {m.name} (causality {m.causality}) cannot be set")

    def _tune(self, call, vr, m, x):
        """A tunable parameter between steps: checked, then told to the model (the previous value is kept
        when either fails)."""
        vals = self._fmi_values
        try:
            value = m.var.check(x)
        except BoundError as e:
            self._error(call, f"parameter {e}; the previous value {vals[vr]!r} is kept")
            return
        if self._model is None:
            self._ensure_model()         # none made since a restored state of a model without get_state
        setter = getattr(self._model, "set_parameter", None)
        if setter is None:
            self._error(call, f"tunable parameter {m.name}: the model has no set_parameter(name, value)")
            return
        previous = vals[vr]
        try:
            setter(m.name, value)
            vals[vr] = value
            if self._N_CALCULATED:
                self._calculate()
            self._fmi_stale = True
        except self._MODEL_ERRORS as e:
            vals[vr] = previous
            self._error(call, f"parameter {m.name} = {value!r} rejected by the model ({e}); the previous "
                        f"value {previous!r} is kept")

    # --- FMU state: everything the instance remembers ---------------------------------------------------
    def _get_fmu_state(self):
        try:
            model = self._model
            core = model.get_state() if model is not None and hasattr(model, "get_state") else None
            # JSON-serialisable: a Binary value as its hexadecimal text (fmikit.types: text/parse)
            values = [x.hex() if type(x) is bytes else x for x in self._fmi_values]
            return {"values": values, "core": core, "time": self._time,
                    "initialized": self._initialized, "failure": self._fmi_failure,
                    "model": self.SPEC.model_identifier, "continuous": self._continuous_state()}
        except Exception as e:  # noqa: BLE001
            self._error(self._words.get_state, f"internal error {e!r}")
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
                self._error(self._words.set_state, why + "; the instance is unchanged")
                return
            values = list(state["values"])
            if len(values) != len(self._fmi_values) or not all(isinstance(x, (int, float, str)) for x in values):
                raise ValueError(f"{len(values)} values, expected {len(self._fmi_values)} values")
            values = [m.type.parse(x) if m.type.python is bytes else x for m, x in zip(self._META, values)]
            saved = (self._fmi_values, self._model, self._params_changed, self._time, self._initialized,
                     self._fmi_failure, self._fmi_stale, self._continuous_state())
            try:
                # the table is replaced in place: the binary's fast path holds no reference to the old list
                self._fmi_values = values
                self._params_changed = True
                self._model = None
                continuous = state.get("continuous")
                if state["core"] is not None or continuous is not None:
                    self._ensure_model()
                if state["core"] is not None:
                    self._model.set_state(state["core"])
                self._restore_continuous(continuous)
                self._time = float(state["time"])
                self._initialized = bool(state["initialized"])
                self._fmi_failure = state["failure"]
                self._fmi_stale = True
            except Exception:
                (self._fmi_values, self._model, self._params_changed, self._time, self._initialized,
                 self._fmi_failure, self._fmi_stale, continuous) = saved
                if self._model is not None:
                    self._restore_continuous(continuous)
                raise
        except Exception as e:  # noqa: BLE001
            self._error(self._words.set_state, f"the state could not be restored ({e!r}); the instance is unchanged")

    @staticmethod
    def _fmu_state_from_bytes(state):
        # an exception here would be fmi2Fatal in pythonfmu's bridge: report bad bytes at fmi2SetFMUstate
        import json
        try:
            return json.loads(bytes(state).decode("utf-8"))
        except Exception as e:  # noqa: BLE001
            return {"model": None, "undecodable": repr(e)}


def _fmi3_accessors(row):
    """``get_<t>``/``set_<t>`` of an FMI 3.0 type that FMI 2.0 has no call for (fmi3GetFloat32 ...
    fmi3GetBinary; t is the call's type in lower case): values in the row's Python type, checked and
    converted as the spec variable says (a Float32 rounded to float32, an Int64/UInt64 an exact int, a
    Binary bytes), with the FMI 3.0 call's name in the messages. fmi3GetInt64 reads Enumerations too."""
    t = row.call3
    get_call, set_call, zero = f"fmi3Get{t}", f"fmi3Set{t}", row.python()

    def get(self, vrs):
        return self._get(get_call, t, vrs, zero)

    def set_(self, vrs, values):
        self._set(set_call, t, vrs, values)

    get.__name__, set_.__name__ = f"get_{t.lower()}", f"set_{t.lower()}"
    get.__doc__, set_.__doc__ = f"{get_call}: the values of vrs.", f"{set_call}: set values on vrs."
    return get, set_


for _t in TYPES:
    if _t.call2 is None:
        for _f in _fmi3_accessors(_t):
            setattr(Slave, _f.__name__, _f)
del _t, _f
