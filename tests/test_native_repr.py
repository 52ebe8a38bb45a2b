"""The native layer's Python repr() of floats (fmikit_repr in fmikit/native/cs/fmikit_util.c), used in
every error message of a native FMU, against Python's repr (hypothesis, derandomized, 1 500 cases)."""
import ctypes

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    from fmikit.native.cs import build as nb
    d = tmp_path_factory.mktemp("repr")
    (d / "entry.c").write_text('#include "fmikit_model.h"\n'
                               '__attribute__((visibility("default"))) const char *t_repr(double x, char *buf) '
                               '{ return fmikit_repr(x, buf); }\n')
    out = d / "fmikit_repr_test.so"
    nb.compile_shared_library("linux64", [nb.HERE / "fmikit_util.c", d / "entry.c"], [nb.HERE], out)
    lib = ctypes.CDLL(str(out))
    lib.t_repr.argtypes = [ctypes.c_double, ctypes.c_char_p]
    lib.t_repr.restype = ctypes.c_char_p
    return lib


@settings(derandomize=True, max_examples=1500, deadline=None, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(x=st.one_of(st.floats(), st.floats(-1e3, 1e3), st.floats(-1e-3, 1e-3), st.integers(-10**17, 10**17).map(float)))
def test_repr_matches_python(lib, x):
    buf = ctypes.create_string_buffer(64)
    assert lib.t_repr(x, buf).decode() == repr(x)
