"""pythonfmu adapters over the model core: the only FMI-aware module.

Each FMU class maps FMI variables onto the core objects (``Plant``,
``Reference``, a ``Controller``) and computes nothing itself.

Error channel. A failed call logs a message with status fmi2Error and returns
normally; the FMU's binary (fmikit/native/fmi2_python.c) returns the worst
status logged during the call. With pythonfmu's own binary (which turns an
exception into fmi2Fatal and releases the instance) the messages are still
logged but the call returns fmi2OK, so the adapters never let one escape.

Variables. All values live in one list indexed by value reference; the model
description (units, bounds, dependencies) is generated from the same tables
by ``to_xml`` so that the XML cannot drift from the code.
"""

import hashlib
import math
import os
import sys
import uuid
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Status
from pythonfmu.variables import Boolean, Real

from .arm import NOMINAL_ARM_SPEC
from .controllers import CONTROLLERS
from .params import ParameterError
from .plant import PLANT_SPEC, ModelError, Plant
from .reference import REFERENCE_SPEC, Reference
from .units import base_units

_NAN = float("nan")
_INF = float("inf")
_isfinite = math.isfinite

STATE_INPUTS = (
    ("q1", "rad", "Measured position of joint 1"),
    ("q2", "rad", "Measured position of joint 2"),
    ("dq1", "rad/s", "Measured velocity of joint 1"),
    ("dq2", "rad/s", "Measured velocity of joint 2"),
)
REFERENCE_OUTPUTS = (
    ("qd1", "rad", "Desired position of joint 1"),
    ("qd2", "rad", "Desired position of joint 2"),
    ("dqd1", "rad/s", "Desired velocity of joint 1"),
    ("dqd2", "rad/s", "Desired velocity of joint 2"),
    ("ddqd1", "rad/s2", "Desired acceleration of joint 1"),
    ("ddqd2", "rad/s2", "Desired acceleration of joint 2"),
)
TORQUES = (
    ("tau1", "N.m", "Torque applied at joint 1"),
    ("tau2", "N.m", "Torque applied at joint 2"),
)


def _forget_repeated_path(resources):
    """pythonfmu 0.7.0 prepends the resources folder to sys.path at every fmi2Instantiate: keep one entry
    (sys.path otherwise grows by one per instance, slowing every later import: measured)."""
    if not resources:
        return
    import sys
    candidates = {str(resources), os.path.normpath(str(resources))}
    seen = False
    keep = []
    for entry in sys.path:
        if entry in candidates:
            if seen:
                continue
            seen = True
        keep.append(entry)
    if len(keep) != len(sys.path):
        sys.path[:] = keep


class _Var:
    """Metadata of one FMI variable (the model description is built from it)."""

    __slots__ = ("name", "kind", "causality", "unit", "description", "start", "lower", "upper", "depends")

    def __init__(self, name, kind, causality, unit, description, start=None, lower=None, upper=None, depends=()):
        self.name, self.kind, self.causality, self.unit = name, kind, causality, unit
        self.description, self.start, self.lower, self.upper = description, start, lower, upper
        self.depends = depends


class ArmFmuSlave(Fmi2Slave):
    """Common machinery; subclasses declare their variables and the core calls."""

    #: the FMU binary (fmikit/native/fmi2_python.c) reads up-to-date Reals and writes finite inputs in C
    #: on _fmi_values (by value reference), as get_real/set_real below would; _fmi_is_input marks the
    #: inputs, _fmi_stale says the outputs need a refresh, _fmi_failure (a message) stops the instance
    _fmi_value_table = True

    author = "fmi-arm-cosim"
    license = "MIT"
    version = "1.0.0"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=10.0, step_size=1e-4)

    # (fmi name, armcore Param) of each parameter; set by subclasses
    PARAMETERS = ()
    INPUTS = ()      # (name, unit, description, start)
    #: refresh the outputs at the end of fmi2DoStep (else at the next fmi2GetReal)
    EAGER_OUTPUTS = True
    #: outputs depend on the inputs at the same instant (setting an input makes them stale)
    FEEDTHROUGH = True
    OUTPUTS = ()     # (name, unit, description, names of the inputs it depends on)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        _forget_repeated_path(kwargs.get("resources"))
        self._meta = []
        self._fmi_values = []
        self._param_index = []     # (vr, Param) of every parameter
        self._input_vrs = []
        self._output_vrs = []
        self._fmi_stale = True         # inputs changed since the last evaluation
        self._params_changed = True
        self._core = None
        self._initialized = False  # exitInitializationMode done
        self._fmi_failure = None       # message of the error that stopped this instance
        self._time = 0.0
        for fmi_name, p in self.PARAMETERS:
            kind = "bool" if p.kind == "bool" else "real"
            start = bool(p.default) if kind == "bool" else float(p.default)
            vr = self._add(_Var(fmi_name, kind, "parameter", p.unit, p.description, start,
                                p.lower, p.upper))
            self._param_index.append((vr, fmi_name, p))
        for name, unit, desc, start in self.INPUTS:
            self._input_vrs.append(self._add(_Var(name, "real", "input", unit, desc, float(start))))
        for name, unit, desc, depends in self.OUTPUTS:
            self._output_vrs.append(self._add(_Var(name, "real", "output", unit, desc, None, depends=depends)))
        self._first_output_vr = self._output_vrs[0] if self._output_vrs else len(self._fmi_values)
        self._n_outputs = len(self._output_vrs)
        self._fmi_is_input = [m.causality == "input" for m in self._meta]

    # --- variable registration ------------------------------------------------
    def _add(self, var):
        vr = len(self._fmi_values)
        self._meta.append(var)
        self._fmi_values.append(var.start if var.start is not None else 0.0)
        getter = (lambda i=vr: self._fmi_values[i])
        if var.causality == "parameter":
            cls = Boolean if var.kind == "bool" else Real
            sv = cls(var.name, causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed,
                     description=var.description, getter=getter, setter=lambda v: None)
        elif var.causality == "input":
            sv = Real(var.name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                      description=var.description, getter=getter, setter=lambda v: None)
        else:
            sv = Real(var.name, causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                      initial=Fmi2Initial.calculated, description=var.description, getter=getter)
        self.register_variable(sv)
        assert sv.value_reference == vr
        return vr

    # --- error channel ----------------------------------------------------------
    def _error(self, call, message, fatal_for_instance=False):
        """Log an fmi2Error (the FMU binary turns it into the call's status)."""
        text = f"{self.instance_name}: {call}: {message}"
        if fatal_for_instance and self._fmi_failure is None:
            self._fmi_failure = text
        self.log(text, Fmi2Status.error)

    def _refuse_if_failed(self, call):
        if self._fmi_failure is not None:
            self.log(f"{self.instance_name}: {call} refused: the instance stopped after an error "
                     f"({self._fmi_failure}); call fmi2Reset or fmi2FreeInstance", Fmi2Status.error)
            return True
        return False

    # --- core lifecycle -----------------------------------------------------------
    def _parameter_values(self):
        vals = self._fmi_values
        return {name: vals[vr] for vr, name, _p in self._param_index}

    def _ensure_core(self):
        if self._params_changed or self._core is None:
            self._core = self._make_core(self._parameter_values())
            self._params_changed = False
            self._fmi_stale = True

    def _make_core(self, values):
        raise NotImplementedError

    def _evaluate(self):
        """Write the outputs from the core (for the current inputs and state)."""
        raise NotImplementedError

    def _advance(self, t, h):
        raise NotImplementedError

    def _refresh(self):
        if self._params_changed:
            self._ensure_core()
        self._evaluate()
        self._fmi_stale = False
        o = self._first_output_vr
        for x in self._fmi_values[o:o + self._n_outputs]:
            if x - x != 0.0:   # inf or nan
                self._raise_non_finite_output()

    def _raise_non_finite_output(self):
        vals = self._fmi_values
        for vr in self._output_vrs:
            if not _isfinite(vals[vr]):
                raise ModelError(f"output {self._meta[vr].name} = {vals[vr]!r} is not finite")

    # --- FMI calls ------------------------------------------------------------------
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._time = float(start_time)
        self._fmi_stale = True

    def exit_initialization_mode(self):
        try:
            self._refresh()
            self._initialized = True
        except (ParameterError, ModelError) as e:
            self._error("fmi2ExitInitializationMode", str(e), fatal_for_instance=True)
        except Exception as e:  # a bug: report it, keep the host alive
            self._error("fmi2ExitInitializationMode", f"internal error {e!r}", fatal_for_instance=True)

    def do_step(self, current_time, step_size):
        if self._fmi_failure is not None:
            self._refuse_if_failed("fmi2DoStep")
            return True
        try:
            if not self._initialized:
                raise ModelError("fmi2DoStep before fmi2ExitInitializationMode")
            if not (0.0 < step_size < _INF and current_time - current_time == 0.0):
                raise ModelError(f"communication step {step_size!r} s at t = {current_time!r} s: "
                                 "the step must be finite and > 0")
            if self._fmi_stale:
                self._refresh()
            self._advance(current_time, step_size)
            self._time = current_time + step_size
            if self.EAGER_OUTPUTS:
                self._refresh()
            else:
                self._fmi_stale = True
        except (ParameterError, ModelError, ArithmeticError, ValueError) as e:
            self._error("fmi2DoStep", f"{e} (step from t = {current_time!r} s)", fatal_for_instance=True)
        except Exception as e:
            self._error("fmi2DoStep", f"internal error {e!r} at t = {current_time!r} s", fatal_for_instance=True)
        return True

    def get_real(self, vrs):
        if self._fmi_failure is not None and self._refuse_if_failed("fmi2GetReal"):
            # the values as they were at the failure, for diagnostics only: the status is fmi2Error
            return [float(self._fmi_values[vr]) for vr in vrs]
        try:
            if self._fmi_stale:
                self._refresh()
            vals = self._fmi_values
            return [vals[vr] for vr in vrs]
        except (ParameterError, ModelError, ArithmeticError, ValueError) as e:
            self._error("fmi2GetReal", str(e), fatal_for_instance=True)
        except Exception as e:
            self._error("fmi2GetReal", f"internal error {e!r}", fatal_for_instance=True)
        return [_NAN] * len(vrs)

    def set_real(self, vrs, values):
        if self._fmi_failure is not None:
            self._refuse_if_failed("fmi2SetReal")
            return
        is_input, vals = self._fmi_is_input, self._fmi_values
        try:
            for vr, x in zip(vrs, values):
                if is_input[vr] and x - x == 0.0:   # the hot path: a finite input
                    vals[vr] = x
                else:
                    self._set_real_checked(vr, x)
            if self.FEEDTHROUGH:
                self._fmi_stale = True
        except Exception as e:
            self._error("fmi2SetReal", f"internal error {e!r}")

    def _set_real_checked(self, vr, x):
        """set_real of anything but a finite input: validate and report."""
        m = self._meta[vr]
        if m.causality == "input":
            self._error("fmi2SetReal", f"input {m.name} = {x!r} rejected: it must be finite "
                        f"(allowed range (-inf, +inf)); the previous value {self._fmi_values[vr]!r} is kept")
        elif m.causality == "parameter" and m.kind == "real":
            if self._initialized:
                self._error("fmi2SetReal", f"parameter {m.name} is fixed: it cannot change after "
                            f"initialization (value {x!r} rejected)")
            else:
                self._fmi_values[vr] = x
                self._params_changed = True
                self._fmi_stale = True      # every output may depend on a parameter
        else:
            self._error("fmi2SetReal", f"variable {m.name} (causality {m.causality}) cannot be set")

    def get_boolean(self, vrs):
        try:
            return [bool(self._fmi_values[vr]) for vr in vrs]
        except Exception as e:
            self._error("fmi2GetBoolean", f"internal error {e!r}")
            return [False] * len(vrs)

    def set_boolean(self, vrs, values):
        if self._refuse_if_failed("fmi2SetBoolean"):
            return
        try:
            for vr, x in zip(vrs, values):
                m = self._meta[vr]
                if m.kind != "bool" or m.causality != "parameter":
                    self._error("fmi2SetBoolean", f"variable {m.name} is not a Boolean parameter")
                elif self._initialized:
                    self._error("fmi2SetBoolean", f"parameter {m.name} is fixed: it cannot change after initialization")
                else:
                    self._fmi_values[vr] = bool(x)
                    self._params_changed = True
                    self._fmi_stale = True
        except Exception as e:
            self._error("fmi2SetBoolean", f"internal error {e!r}")

    def get_integer(self, vrs):
        self._error("fmi2GetInteger", "this FMU has no Integer variables")
        return [0] * len(vrs)

    def get_string(self, vrs):
        self._error("fmi2GetString", "this FMU has no String variables")
        return [""] * len(vrs)

    def set_integer(self, vrs, values):
        self._error("fmi2SetInteger", "this FMU has no Integer variables")

    def set_string(self, vrs, values):
        self._error("fmi2SetString", "this FMU has no String variables")

    # --- FMU state: everything the instance remembers ---------------------------------
    def _core_state(self):
        return self._core.get_state() if self._core is not None else None

    def _set_core_state(self, state):
        if state is not None:
            self._ensure_core()
            self._core.set_state(state)

    def _get_fmu_state(self):
        try:
            return {
                "values": list(self._fmi_values),
                "core": self._core_state(),
                "time": self._time,
                "initialized": self._initialized,
                "failure": self._fmi_failure,
                "model": type(self).__name__,
            }
        except Exception as e:
            self._error("fmi2GetFMUstate", f"internal error {e!r}")
            return {}

    def _set_fmu_state(self, state):
        """Restore a state of this model, atomically: a state that is not one (another model's, or
        undecodable bytes) is reported as fmi2Error and leaves the instance as it was."""
        try:
            model = type(self).__name__
            if not isinstance(state, dict) or state.get("model") != model:
                if isinstance(state, dict) and "undecodable" in state:
                    why = f"the serialized state could not be decoded ({state['undecodable']})"
                else:
                    owner = state.get("model") if isinstance(state, dict) else type(state).__name__
                    why = f"the state belongs to {owner!r}, not to {model}"
                self._error("fmi2SetFMUstate", why + "; the instance is unchanged")
                return
            values = list(state["values"])
            if len(values) != len(self._fmi_values) or not all(isinstance(x, (int, float)) for x in values):
                raise ValueError(f"{len(values)} values, expected {len(self._fmi_values)} numbers")
            saved = (self._fmi_values, self._core, self._params_changed, self._time, self._initialized,
                     self._fmi_failure, self._fmi_stale)
            try:
                self._fmi_values = values
                self._params_changed = True
                self._core = None
                self._set_core_state(state["core"])
                self._time = float(state["time"])
                self._initialized = bool(state["initialized"])
                self._fmi_failure = state["failure"]
                self._fmi_stale = True
            except Exception:
                (self._fmi_values, self._core, self._params_changed, self._time, self._initialized,
                 self._fmi_failure, self._fmi_stale) = saved
                raise
        except Exception as e:
            self._error("fmi2SetFMUstate", f"the state could not be restored ({e!r}); the instance is unchanged")

    @staticmethod
    def _fmu_state_from_bytes(state):
        # pythonfmu turns an exception here into fmi2Fatal: report bad bytes at fmi2SetFMUstate instead
        import json
        try:
            return json.loads(bytes(state).decode("utf-8"))
        except Exception as e:
            return {"model": None, "undecodable": repr(e)}

    # --- model description ------------------------------------------------------------------
    def to_xml(self, model_options=dict()):
        root = super().to_xml(model_options)
        root.attrib.pop("generationDateAndTime", None)
        root.set("generationTool", "fmi-arm-cosim build (pythonfmu " + root.get("generationTool", "").split()[-1] + ")")
        cs = root.find("CoSimulation")
        # write the units used, in a fixed order, right after CoSimulation
        used = sorted({m.unit for m in self._meta if m.kind == "real"})
        units = Element("UnitDefinitions")
        for u in used:
            ue = SubElement(units, "Unit", {"name": u})
            SubElement(ue, "BaseUnit", {k: str(v) for k, v in base_units(u).items()})
        root.insert(list(root).index(cs) + 1, units)
        index_of = {m.name: i + 1 for i, m in enumerate(self._meta)}
        for sv, m in zip(root.find("ModelVariables"), self._meta):
            typ = sv[0]
            if m.kind == "real":
                typ.set("unit", m.unit)
                if m.start is not None:
                    typ.set("start", repr(float(m.start)))
                if m.lower is not None:
                    typ.set("min", repr(float(m.lower)))
                if m.upper is not None:
                    typ.set("max", repr(float(m.upper)))
        structure = root.find("ModelStructure")
        for child in list(structure):
            structure.remove(child)
        outputs = SubElement(structure, "Outputs")
        initial = SubElement(structure, "InitialUnknowns")
        for m in self._meta:
            if m.causality != "output":
                continue
            deps = " ".join(str(index_of[d]) for d in m.depends)
            attrs = {"index": str(index_of[m.name]), "dependencies": deps}
            if deps:
                attrs["dependenciesKind"] = " ".join("dependent" for _ in m.depends)
            SubElement(outputs, "Unknown", attrs)
            # in Initialization Mode an output may depend on any known (parameters, inputs)
            SubElement(initial, "Unknown", {"index": str(index_of[m.name])})
        root.set("guid", "{" + str(self._content_guid(root)) + "}")
        return root

    def _content_guid(self, root):
        """GUID from the description and the bundled model sources (reproducible)."""
        from xml.etree.ElementTree import tostring
        root.set("guid", "")
        digest = hashlib.sha256(tostring(root))
        core_dir = os.path.dirname(os.path.abspath(__file__))
        for dirpath, dirnames, files in os.walk(core_dir):
            dirnames[:] = sorted(d for d in dirnames if d != "__pycache__")
            for f in sorted(files):
                if f.endswith(".py"):
                    with open(os.path.join(dirpath, f), "rb") as fh:
                        digest.update(f.encode() + b"\0" + fh.read())
        return uuid.UUID(bytes=digest.digest()[:16], version=5)


# =====================================================================================
class PlantSlave(ArmFmuSlave):
    """The true two-link arm of the paper with the disturbance of Eq. 49, RK4-integrated."""

    description = ("Two-link robot arm (Eq. 48) driven by the joint torques plus the external disturbance "
                   "of Eq. 49, integrated by fixed-step RK4 with substeps no longer than max_step")
    PARAMETERS = tuple((p.name, p) for p in PLANT_SPEC)
    FEEDTHROUGH = False   # outputs are the state: a new torque acts over the next step only
    INPUTS = tuple((n, u, d, 0.0) for n, u, d in TORQUES)
    OUTPUTS = (
        ("q1", "rad", "Position of joint 1", ()),
        ("q2", "rad", "Position of joint 2", ()),
        ("dq1", "rad/s", "Velocity of joint 1", ()),
        ("dq2", "rad/s", "Velocity of joint 2", ()),
    )

    def _make_core(self, values):
        return Plant(**values)

    def _evaluate(self):
        c, v, o = self._core, self._fmi_values, self._first_output_vr
        v[o], v[o + 1], v[o + 2], v[o + 3] = c.q1, c.q2, c.dq1, c.dq2

    def _advance(self, t, h):
        v, i = self._fmi_values, self._input_vrs[0]
        self._core.step(t, h, v[i], v[i + 1])


class ReferenceSlave(ArmFmuSlave):
    """The desired joint trajectory of Eq. 50 with its analytic derivatives."""

    description = "Reference trajectory of Eq. 50: desired positions, velocities and accelerations of both joints"
    PARAMETERS = tuple((p.name, p) for p in REFERENCE_SPEC)
    FEEDTHROUGH = False
    OUTPUTS = tuple((n, u, d, ()) for n, u, d in REFERENCE_OUTPUTS)

    def _make_core(self, values):
        return Reference(**values)

    def _evaluate(self):
        o = self._first_output_vr
        self._fmi_values[o:o + 6] = self._core.evaluate(self._time)

    def _advance(self, t, h):
        pass  # a function of time only: _time is advanced by do_step

    def _core_state(self):
        return None  # no state besides the time, which _get_fmu_state saves


_CLASS_TABLES = {}


class ControllerSlave(ArmFmuSlave):
    """Common adapter of the four controllers: same ports, so each replaces another."""

    KEY = ""  # key into armcore.controllers.CONTROLLERS, set by subclasses
    # the law is evaluated when the torque is read (after the next inputs are set), not twice per step
    EAGER_OUTPUTS = False

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        if not cls.KEY:
            return
        if cls.KEY in _CLASS_TABLES:
            # pythonfmu 0.7.0 re-runs the entry script, so creates this class anew, at every
            # fmi2Instantiate and never releases the old class: share the tables (measured leak per
            # instance down from ~10 kB to ~4 kB)
            cls.LAW, cls.description, cls.PARAMETERS, cls.INPUTS, cls.OUTPUTS = _CLASS_TABLES[cls.KEY]
            return
        law = CONTROLLERS[cls.KEY]
        cls.LAW = law
        cls.description = (f"{law.TITLE}: joint torques of the two-link arm from the measured state and the "
                           "reference (direct feedthrough, sampled-data adaptation)")
        cls.PARAMETERS = (tuple((p.name, p) for p in law.GAIN_SPEC)
                          + tuple(("nominal." + p.name, p) for p in NOMINAL_ARM_SPEC))
        cls.INPUTS = (tuple((n, u, d, 0.0) for n, u, d in STATE_INPUTS)
                      + tuple((n, u, d, 0.0) for n, u, d in REFERENCE_OUTPUTS))
        every_input = tuple(n for n, _u, _d, _s in cls.INPUTS)
        outputs = [(n, u, d, every_input) for n, u, d in TORQUES]
        for name, unit, desc in law.DIAGNOSTICS:
            outputs.append((name, unit, desc, _diagnostic_dependencies(law, name, every_input)))
        for name, unit, desc in law.STATES:
            outputs.append((name, unit, desc, ()))
        cls.OUTPUTS = tuple(outputs)
        _CLASS_TABLES[cls.KEY] = (cls.LAW, cls.description, cls.PARAMETERS, cls.INPUTS, cls.OUTPUTS)

    def _make_core(self, values):
        gains = {k: v for k, v in values.items() if not k.startswith("nominal.")}
        nominal = {k[len("nominal."):]: v for k, v in values.items() if k.startswith("nominal.")}
        return self.LAW(nominal=nominal, **gains)

    def _evaluate(self):
        v, i, o = self._fmi_values, self._input_vrs[0], self._first_output_vr
        c = self._core
        v[o], v[o + 1] = c.torque(v[i], v[i + 1], v[i + 2], v[i + 3], v[i + 4],
                                  v[i + 5], v[i + 6], v[i + 7], v[i + 8], v[i + 9])
        d = c.diag
        nd = len(d)
        v[o + 2:o + 2 + nd] = d
        est = c.estimates
        v[o + 2 + nd:o + 2 + nd + len(est)] = est

    def _advance(self, t, h):
        self._core.advance(h)


def _diagnostic_dependencies(law, name, every_input):
    """Inputs a diagnostic output depends on: as the law declares in DEPENDENCIES,
    else s_i on joint i's errors and anything else on every input."""
    declared = getattr(law, "DEPENDENCIES", {})
    if name in declared:
        return tuple(declared[name])
    if len(name) == 2 and name[0] == "s" and name[1] in "12":
        j = name[1]
        return (f"q{j}", f"dq{j}", f"qd{j}", f"dqd{j}")
    return every_input
