"""Raw FMI 2.0 calls for the reliability tests: every call returns the int status, nothing raises.

fmpy's FMU2Slave methods raise on a non-OK status; here the underlying ctypes functions
(``slave._functions``) are called directly, and the FMU's log messages are captured through a logger
callback (with fmpy's C logger proxy, which formats the variadic message).
"""
import math
from ctypes import byref, c_char, c_double, c_int, c_size_t, c_uint

from fmpy import read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2FMUstate)

OK, WARNING, DISCARD, ERROR, FATAL = 0, 1, 2, 3, 4

_MD_CACHE = {}

#: (instance name, status, message) of every message logged by any instance in this process.
#: fmpy's C logger proxy (which formats the variadic message) keeps ONE Python logger per process: the last
#: one registered receives the messages of every FMU. So all libraries share one callbacks struct and this
#: one list; use unique instance names.
MESSAGES = []


def _log(env, instance_name, status, category, message):
    MESSAGES.append(((instance_name or b"").decode(errors="replace"), status,
                     (message or b"").decode(errors="replace")))


_CALLBACKS = None
_PY_LOGGER = fmi2CallbackLoggerTYPE(_log)


def callbacks():
    """The shared callbacks, with _log made the proxy's Python logger again (another part of the process,
    e.g. fmikit.master, may have registered its own since)."""
    global _CALLBACKS
    from fmpy.logging import addLoggerProxy
    if _CALLBACKS is None:
        from fmpy import calloc, free
        cb = fmi2CallbackFunctions()
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        _keep.append((cb.allocateMemory, cb.freeMemory))
        _CALLBACKS = cb
    _CALLBACKS.logger = _PY_LOGGER
    addLoggerProxy(byref(_CALLBACKS))
    return _CALLBACKS


_keep = []


def model_description(fmu_path):
    key = str(fmu_path)
    if key not in _MD_CACHE:
        _MD_CACHE[key] = read_model_description(key)
    return _MD_CACHE[key]


class Library:
    """One loaded FMU binary (one extraction folder); instances are created from it."""

    def __init__(self, fmu_path, unzipdir):
        self.md = model_description(fmu_path)
        self.unzipdir = unzipdir
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}
        self.messages = MESSAGES     # shared by all libraries (see MESSAGES)
        self._slave = FMU2Slave(guid=self.md.guid, unzipDirectory=unzipdir,
                                modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="lib")
        self.f = self._slave._functions
        self.callbacks = callbacks()

    def names(self, causality, type_="Real"):
        return [v.name for v in self.md.modelVariables if v.causality == causality and v.type == type_]

    def instantiate(self, name="inst", logging_on=True):
        self.callbacks = callbacks()
        f = self.f["fmi2Instantiate"]
        c = f(name.encode(), 1, self.md.guid.encode(), ("file://" + str(self.unzipdir) + "/resources").encode(),
              byref(self.callbacks), 0, 1 if logging_on else 0)
        if not c:
            return None
        return Raw(self, c, name)

    def free_library(self):
        self._slave.freeLibrary()


class Raw:
    """One instance: thin wrappers returning the int status."""

    def __init__(self, lib, component, name):
        self.lib, self.c, self.name = lib, component, name
        self.f = lib.f
        self.freed = False

    # lifecycle
    def setup(self, t0=0.0):
        return self.f["fmi2SetupExperiment"](self.c, 0, 0.0, t0, 0, 0.0)

    def enter(self):
        return self.f["fmi2EnterInitializationMode"](self.c)

    def exit(self):
        return self.f["fmi2ExitInitializationMode"](self.c)

    def initialize(self, parameters=None, t0=0.0):
        """setup, set parameters, enter, exit; returns the worst status."""
        st = [self.setup(t0)]
        if parameters:
            st.append(self.set_parameters(parameters))
        st.append(self.enter())
        st.append(self.exit())
        return max(st)

    def set_parameters(self, parameters):
        worst = OK
        reals = {k: v for k, v in parameters.items() if self.lib.var[k].type == "Real"}
        bools = {k: v for k, v in parameters.items() if self.lib.var[k].type == "Boolean"}
        if reals:
            worst = max(worst, self.set(**reals))
        if bools:
            vr = (c_uint * len(bools))(*[self.lib.vr[k] for k in bools])
            vals = (c_int * len(bools))(*[1 if v else 0 for v in bools.values()])
            worst = max(worst, self.f["fmi2SetBoolean"](self.c, vr, len(bools), vals))
        return worst

    def step(self, t, h):
        return self.f["fmi2DoStep"](self.c, t, h, 1)

    def terminate(self):
        return self.f["fmi2Terminate"](self.c)

    def reset(self):
        return self.f["fmi2Reset"](self.c)

    def free(self):
        if not self.freed:
            self.f["fmi2FreeInstance"](self.c)
            self.freed = True

    # values
    def set(self, **values):
        n = len(values)
        vr = (c_uint * n)(*[self.lib.vr[k] for k in values])
        vals = (c_double * n)(*[float(x) for x in values.values()])
        return self.f["fmi2SetReal"](self.c, vr, n, vals)

    def get(self, *names):
        """(status, [values])"""
        n = len(names)
        vr = (c_uint * n)(*[self.lib.vr[k] for k in names])
        vals = (c_double * n)()
        st = self.f["fmi2GetReal"](self.c, vr, n, vals)
        return st, list(vals)

    # FMU state
    def get_state(self):
        s = fmi2FMUstate()
        st = self.f["fmi2GetFMUstate"](self.c, byref(s))
        return st, s

    def set_state(self, s):
        return self.f["fmi2SetFMUstate"](self.c, s)

    def free_state(self, s):
        return self.f["fmi2FreeFMUstate"](self.c, byref(s))

    def serialize(self, s):
        size = c_size_t()
        st = self.f["fmi2SerializedFMUstateSize"](self.c, s, byref(size))
        if st:
            return st, b""
        buf = (c_char * size.value)()
        st = self.f["fmi2SerializeFMUstate"](self.c, s, buf, size)
        return st, bytes(buf.raw)

    def deserialize(self, data):
        buf = (c_char * len(data)).from_buffer_copy(data)
        s = fmi2FMUstate()
        st = self.f["fmi2DeSerializeFMUstate"](self.c, buf, len(data), byref(s))
        return st, s

    # messages
    def messages(self, since=0):
        return [(st, m) for name, st, m in self.lib.messages[since:] if name == self.name]


def all_finite(values):
    return all(math.isfinite(x) for x in values)


# --- one extraction per FMU per process (extracting is slow) -------------------------------------------------
_LIBS = {}
_DIRS = []


def library(fmu_path):
    """The Library of ``fmu_path``, extracted once per process (folders removed at exit)."""
    import atexit
    import shutil
    import tempfile
    from fmpy import extract
    key = str(fmu_path)
    if key not in _LIBS:
        d = tempfile.mkdtemp(prefix="fmurel_")
        if not _DIRS:
            atexit.register(lambda: [shutil.rmtree(x, ignore_errors=True) for x in _DIRS])
        _DIRS.append(d)
        extract(key, d)
        _LIBS[key] = Library(fmu_path, d)
    return _LIBS[key]


def bounded_parameters(lib):
    """(fmi name, Param) of every parameter of the FMU whose armcore Param has a bound."""
    names = set(lib.names("parameter"))
    return [(n, p) for n, p in specs_of(lib.md.coSimulation.modelIdentifier)
            if n in names and (p.lower is not None or p.upper is not None)]


def specs_of(model):
    """(fmi name, Param) of every parameter of the FMU ``model`` (from the armcore tables)."""
    from armcore.arm import NOMINAL_ARM_SPEC
    from armcore.controllers.catalog import CONTROLLERS
    from armcore.plant import PLANT_SPEC
    from armcore.reference import REFERENCE_SPEC
    if model == "RobotArmPlant":
        return [(p.name, p) for p in PLANT_SPEC]
    if model == "ReferenceTrajectory":
        return [(p.name, p) for p in REFERENCE_SPEC]
    law = CONTROLLERS[CONTROLLER_KEYS[model]]
    return [(p.name, p) for p in law.GAIN_SPEC] + [("nominal." + p.name, p) for p in NOMINAL_ARM_SPEC]


CONTROLLER_KEYS = {"ProposedANFTSMC": "proposed", "ANFTSMC16": "anftsmc16",
                   "FNTSMC17": "fntsmc17", "SFSMC21": "sfsmc21"}
ALL_FMUS = ("RobotArmPlant", "ReferenceTrajectory", *CONTROLLER_KEYS)


def invalid_values(p):
    """Values outside the allowed range of Param p (bound itself when open, bound -/+ 1 and a far value)."""
    vals = []
    if p.lower is not None:
        if p.lower_open:
            vals.append(float(p.lower))
        vals += [float(p.lower) - 1.0, float(p.lower) - 1e6]
        if p.lower == 0.0 and not p.lower_open:
            vals.append(-1e-12)
    if p.upper is not None:
        if p.upper_open:
            vals.append(float(p.upper))
        vals += [float(p.upper) + 1.0, float(p.upper) + 1e6]
    return vals
