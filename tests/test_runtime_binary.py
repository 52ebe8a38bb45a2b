"""The Python FMU's binary (fmikit/pyfmu/: fmi2_python.c over the layer) in a Python host: the FMI 2.0
state machine, the status channel whichever path ran (C value table or the model's methods), fmi2Reset,
and what it leaves in the interpreter; and its type rows against fmikit.types. Statuses are the raw ints
of the ctypes calls."""
import ctypes
import functools
import gc
import re
import sys
import weakref
from pathlib import Path

import pytest

from fmikit.conformance import DISCARD, ERROR, FATAL, OK, Library

H = 1e-3


@functools.lru_cache(maxsize=None)
def library(path):
    return Library(path)


def slave_of(name):
    from pythonfmu import Fmi2Slave
    objs = [o for o in gc.get_objects() if isinstance(o, Fmi2Slave) and o.instance_name == name]
    assert len(objs) == 1, objs
    return objs[0]


def last_successful_time(lib, inst):
    f = lib._loader.dll.fmi2GetRealStatus
    f.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctypes.c_double)]
    f.restype = ctypes.c_int
    t = ctypes.c_double(-1.0)
    return f(inst.c, 2, ctypes.byref(t)), t.value     # 2 = fmi2LastSuccessfulTime


@pytest.fixture
def ref(fmus):
    return library(fmus["ReferenceTrajectory"])


def test_calls_in_a_wrong_state_are_errors_with_a_message(ref):
    inst = ref.instantiate("wrong_state")
    try:
        mark = inst.mark()
        assert inst.step(0.0, H) == ERROR
        assert inst.get("qd1")[0] == ERROR
        assert inst.terminate() == ERROR
        msgs = inst.messages(mark, ERROR)
        assert len(msgs) == 3 and all('is not allowed in state "instantiated"' in m for m in msgs), msgs
        assert "fmi2DoStep" in msgs[0] and "fmi2GetReal" in msgs[1] and "fmi2Terminate" in msgs[2]
        assert inst.initialize() == OK                       # refused calls change nothing
        assert inst.setup() == ERROR                         # setup only before initialization
        assert inst.step(0.0, H) == OK
        assert last_successful_time(ref, inst) == (OK, H)
    finally:
        inst.free()


def test_a_falsy_do_step_is_discard_and_the_step_is_not_counted(ref):
    inst = ref.instantiate("discarding")
    try:
        assert inst.initialize() == OK and inst.step(0.0, H) == OK
        slave_of(inst.name).do_step = lambda t, h: False
        mark = inst.mark()
        assert inst.step(H, H) == DISCARD
        assert any("did not complete the step" in m for m in inst.messages(mark))
        assert last_successful_time(ref, inst) == (OK, H)
        assert inst.step(H, H) == ERROR                      # step failed: no further step
        assert inst.get("qd1")[0] == OK                      # values can still be read
        assert inst.terminate() == OK
    finally:
        inst.free()


@pytest.mark.parametrize("path", ["do_step", "get_real", "_fmi_refresh"])
def test_a_logged_fatal_stops_the_instance_whichever_path_ran(fmus, path):
    from pythonfmu.enums import Fmi2Status
    lib = library(fmus["RobotArmPlant"])
    name = f"fatal_{path}"
    inst = lib.instantiate(name)
    try:
        assert inst.initialize() == OK
        model = slave_of(inst.name)

        def fatal(*args):
            model.log("deliberate fatal", Fmi2Status.fatal)
            return [0.0] * len(args[0]) if path == "get_real" else True
        setattr(model, path, fatal)
        model._fmi_stale = True               # stale outputs: the C value table calls _fmi_refresh first
        if path == "get_real":
            model._fmi_failure = "forced"     # a stopped instance: the C value table leaves it to get_real
        status = inst.step(0.0, H) if path == "do_step" else inst.get("q1")[0]
        assert status == FATAL
        mark = inst.mark()
        assert inst.get("q1")[0] == ERROR
        assert inst.set(tau1=1.0) == ERROR    # also the C fast path refuses
        assert inst.reset() == ERROR
        msgs = inst.messages(mark, ERROR)
        assert len(msgs) == 3 and all("failed fatally" in m for m in msgs), msgs
    finally:
        inst.free()


def test_reset_creates_a_fresh_slave_and_frees_the_old_one(ref):
    inst = ref.instantiate("resetting")
    try:
        assert inst.initialize() == OK
        fresh = inst.get("qd1", "qd2")
        for k in range(5):
            assert inst.step(k * H, H) == OK
        old = weakref.ref(slave_of(inst.name))
        assert inst.reset() == OK
        gc.collect()
        assert old() is None
        assert inst.initialize() == OK
        assert inst.get("qd1", "qd2") == fresh
    finally:
        inst.free()


def test_free_instance_releases_every_python_object_of_the_instance(ref):
    inst = ref.instantiate("released")
    assert inst.initialize() == OK and inst.step(0.0, H) == OK
    st, s = inst.get_state()
    assert st == OK
    model = weakref.ref(slave_of(inst.name))
    assert inst.free_state(s) == OK
    inst.free()
    gc.collect()
    assert model() is None


def test_the_model_is_a_module_of_its_own_and_sys_path_is_untouched(ref):
    path_before = list(sys.path)
    inst = ref.instantiate("module_check")
    try:
        model = slave_of(inst.name)
        module = type(model).__module__
        assert module.startswith("_fmikit_ReferenceTrajectory_") and module in sys.modules
        assert sys.path == path_before
    finally:
        inst.free()


PYFMU = Path(__file__).resolve().parent.parent / "toolkit" / "fmikit" / "pyfmu"


def c_rows(text, macro, wrappers=()):
    """The X(...) rows of the X-macro ``macro`` in C text, each a tuple of its arguments as written; a row
    written W(X, ...) with W among ``wrappers`` (a row of some builds only) is (W, arguments...)."""
    body = re.search(rf"#define {macro}\(X\)((?:.*\\\n)*.*)", text).group(1).replace("\\\n", " ")
    heads = "|".join([r"X\("] + [re.escape(f"{w}(X,") for w in wrappers])
    rows = []
    for head, args in re.findall(rf"\b({heads})\s*([^()]*)\)", body):
        row = tuple(a.strip() for a in args.split(","))
        rows.append(row if head == "X(" else (head[:-3],) + row)
    return rows


def test_the_binary_type_rows_are_derived_from_fmikit_types():
    """pyfmu_types.h's rows are fmikit.types' rows, in its order, each column derived from its row; the
    rows of the types FMI 2.0 has not are those of the FMI 3.0 binary only (PF_FMI3_ROW); the slave has the
    getter and setter the derivation names for every row; the adapters' get/set calls have the C types
    fmikit.types gives their <T>, Binary among FMI 3.0's (its functions written apart: sizes too)."""
    from fmikit import types
    from fmikit.slave import Slave

    def text(word):
        return None if word == "NULL" else word.strip('"')

    def derived(t):
        name = (t.call2 or t.call3).lower()
        return (t.kind, t.call2, t.call3, t.fmi3, f"get_{name}", f"set_{name}")

    written = c_rows((PYFMU / "pyfmu_types.h").read_text(), "PF_TYPES", wrappers=("PF_FMI3_ROW",))
    rows = [tuple(text(a) for a in (row[2:] if row[0] == "PF_FMI3_ROW" else row[1:])) for row in written]
    assert rows == [derived(t) for t in types.TYPES] and len(rows) == 14
    fmi3_only = [text(row[2]) for row in written if row[0] == "PF_FMI3_ROW"]
    assert fmi3_only == [t.kind for t in types.TYPES if t.call2 is None] and len(fmi3_only) == 9
    accessors = [a for t in types.TYPES for a in derived(t)[4:]]
    assert [a for a in accessors if not callable(getattr(Slave, a, None))] == [] and len(accessors) == 28
    checked = 0
    for adapter, version, macros in (("fmi2_python.c", 2, ("FMI2_CALLS",)),
                                     ("fmi3_python.c", 3, ("FMI3_VALUE_CALLS", "FMI3_CALLS"))):
        source = (PYFMU / adapter).read_text()
        calls = {t: ct for macro in macros for t, ct, _storage in c_rows(source, macro)}
        wanted = {types.call(t, version): types.c_type(t, version) for t in types.TYPES if types.call(t, version)}
        assert calls == wanted, (adapter, calls, wanted)
        checked += len(calls)
    assert checked == 4 + 13, checked
