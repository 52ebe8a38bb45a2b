"""fmikit/native/libm (glibc's sin, cos, exp, pow for binaries without glibc) against CPython, bit for bit.

The library is compiled with the native build's flags (``fmikit.native.cs.build.libm_objects``) into a
probe, for linux64 (its own code, not the system's) and for win64 (run under Wine), and fed arguments
from the ranges the twins see; every result must equal, bit for bit, what CPython computes here with
glibc (``math.sin``, ``math.cos``, ``math.exp``, ``float ** float``), whichever variant glibc picks on
this CPU (fmikit/native/libm/README.md, "Which code runs").
"""
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fmikit.native.cs.build import CFLAGS, LIBM, libm_objects, zig_cc
from conftest import wine as find_wine, wine_env

PROBE = Path(__file__).resolve().parent / "native" / "libm_twin_probe.c"
TARGETS = {"linux64": ("x86_64-linux-gnu", "probe"), "win64": ("x86_64-windows-gnu", "probe.exe")}


def _arguments(n=200_000):
    """Quadruples (x, y, z, w): five sets of n, the ranges of the twins' calls and beyond."""
    rng = np.random.default_rng(20261217)
    u = lambda lo, hi: rng.uniform(lo, hi, n)  # noqa: E731
    t = u(0.0, 10.0)
    sets = [
        (u(0.0, 20.0), u(0.0, 3.0), u(-100.0, 100.0), u(-50.0, 5.0)),                   # as the probe of docs/NATIVE.md
        (np.exp(u(math.log(1e-8), math.log(10.0))), u(0.5, 1.5),                       # |e| ** r of the laws
         t * rng.integers(1, 6, n), -t * u(0.1, 5.0)),                                   # sin(k t), exp(-k t)
        (u(0.0, 1.0), u(0.0, 20.0), u(-4.0, 4.0), u(-745.0, -700.0)),                   # subnormal exp results
        (u(0.5, 2.0), u(-300.0, 300.0), u(-1e8, 1e8), u(-20.0, 709.0)),
        (np.exp(u(-700.0, 700.0)), u(-1.0, 1.0), np.ldexp(u(-1.0, 1.0), rng.integers(-60, 40, n)), u(-1.0, 1.0)),
    ]
    q = np.concatenate([np.column_stack(s) for s in sets])
    special = np.array([[1.0, 0.5, 0.0, 0.0], [2.0, -1074.0, -0.0, -745.13321910194122],
                        [0.5, 1023.9, 1e-300, 709.78], [1e300, 1.0, 1e22, -1e-300],
                        [5e-324, 0.5, 5e-324, 5e-324], [3.0, 2.0, math.pi, 1.0]])
    return np.ascontiguousarray(np.concatenate([q, special]))


def _cpython(q):
    out = np.empty_like(q)
    for k, (x, y, z, w) in enumerate(q.tolist()):
        out[k] = (x ** y, math.sin(z), math.cos(z), math.exp(w))
    return out


@pytest.fixture(scope="module")
def arguments(tmp_path_factory):
    q = _arguments()
    path = tmp_path_factory.mktemp("libm_args") / "args.bin"
    q.tofile(path)
    return q, path, _cpython(q)


def _build(platform, tmp):
    target, name = TARGETS[platform]
    objects = libm_objects(platform, tmp / f"obj-{platform}")
    exe = tmp / name
    cmd = zig_cc() + ["-target", target, *CFLAGS, "-DFMIKIT_OWN_LIBM", f"-I{LIBM}", "-o", str(exe), str(PROBE),
                      *map(str, objects)]
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp)   # not the project: see cs/build.py _run
    assert r.returncode == 0, r.stderr
    return exe


def _compare(q, expected, got):
    assert got.shape == expected.shape
    names = ("pow", "sin", "cos", "exp")
    differ = {names[j]: int(np.count_nonzero(got[:, j].view(np.uint64) != expected[:, j].view(np.uint64)))
              for j in range(4)}
    assert differ == {n: 0 for n in names}, f"results differing from CPython's (of {len(q)} each): {differ}"


def test_the_library_built_for_linux64_equals_cpython_bit_for_bit(arguments, tmp_path):
    q, args, expected = arguments
    exe = _build("linux64", tmp_path)
    out = tmp_path / "out.bin"
    subprocess.run([str(exe), str(args), str(out)], check=True, env={"PATH": "/usr/bin:/bin"})
    _compare(q, expected, np.fromfile(out).reshape(-1, 4))


@pytest.mark.interop
@pytest.mark.links_win64
def test_the_library_built_for_win64_equals_cpython_bit_for_bit_under_wine(arguments, tmp_path):
    wine = find_wine()
    q, args, expected = arguments
    exe = _build("win64", tmp_path)
    out = tmp_path / "out.bin"
    r = subprocess.run([wine, str(exe), f"Z:{args}", f"Z:{out}"], capture_output=True, text=True,
                       env=wine_env(), timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    _compare(q, expected, np.fromfile(out).reshape(-1, 4))
