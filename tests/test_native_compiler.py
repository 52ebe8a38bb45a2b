"""fmikit.native.compiler: FMUs whose model C is compiled from the Python core, against their Python FMUs.

Differential: the same FMI calls on both FMUs (parameters, inputs, step sizes, FMU state save/restore,
special values: +-0, +-inf, NaN, huge, tiny, negative bases of **) must give the same statuses, the same
output bits and the same messages, the refusals after a failure included (instance names aside); 200
cases per FMU by default, 10 000 in the slow run (docs/COMPILER.md, "Testing"). Models: the DC motor and its PI
controller (examples/dc_motor), the README's room and thermostat, and a test-only model using the
subset's constructs (tests/compiler_models/constructs.py). Also: a core outside the subset is refused
with one file:line line per construct (exit 1 of ``python -m fmikit.build --native``), and the FMU's
``sources/`` compile alone with the system cc into a binary giving the shipped binary's bits.
"""
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import zipfile
from pathlib import Path

import conftest
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fmikit.conformance import Library

ROOT = Path(__file__).resolve().parent.parent
HERE = Path(__file__).resolve().parent

SPECIALS = [0.0, -0.0, 1.0, -1.0, 2.0, 0.5, -2.5, 3.0, math.inf, -math.inf, math.nan, 1e308, -1e308, 5e-324,
            -5e-324, 2.2250738585072014e-308, 1e-300, 1e300, 1234.5, -1234.5, 7.0, -7.0, 0.1, 1e16, -1e-16]


def readme_modules(dest):
    """Write the README guide's room.py and thermostat.py into ``dest``; their module names."""
    text = (ROOT / "README.md").read_text()
    start = text.index("## Make your own FMU")
    text = text[start:text.index("\n## ", start + 1)]
    names = []
    for m in re.finditer(r"Write `([^`]+\.py)`:\s*\n\s*```python\n(.*?)```", text, re.S):
        (dest / m.group(1)).write_text(m.group(2))
        names.append(m.group(1)[:-3])
    return names


@pytest.fixture(scope="module")
def pairs(tmp_path_factory):
    """Model identifier -> (Python FMU Library, compiled FMU Library, spec)."""
    return {name: (Library(py), Library(nat), spec)
            for name, (py, nat, spec) in compiled_builds(tmp_path_factory, "compiled", ("linux64",)).items()}


def compiled_builds(tmp_path_factory, tag, platforms):
    """Model identifier -> (Python FMU path, compiled FMU path for ``platforms``, spec) of the non-arm
    compiled models: the DC motor pair, the constructs model and the README's room and thermostat."""
    from fmikit.builder import build_fmu, load_spec
    from fmikit.native.cs.build import build_compiled_fmu
    out, guide = tmp_path_factory.mktemp(tag), tmp_path_factory.mktemp(f"guide_{tag}")
    sys.path.insert(0, str(guide))
    sys.path.insert(0, str(HERE))
    refs = ["examples.dc_motor.motor", "examples.dc_motor.pi_speed", "compiler_models.constructs"]
    refs += [n for n in readme_modules(guide) if n in ("room", "thermostat")]
    result = {}
    for ref in refs:
        _m, spec = load_spec(ref)
        py = build_fmu(ref, out / "py")
        nat = build_compiled_fmu(spec, out / "native" / f"{spec.model_identifier}.fmu", platforms=platforms)
        result[spec.model_identifier] = (py, nat, spec)
    return result


MODELS = ("DCMotor", "PISpeedController", "CompilerConstructs", "Room", "Thermostat")
ARM = ("RobotArmPlant", "ReferenceTrajectory", "ProposedANFTSMC", "ANFTSMC16", "FNTSMC17", "SFSMC21")


@pytest.fixture(scope="module")
def arm_pairs(fmus, native_fmus):
    """The arm's Python FMUs (fmus/) and native FMUs (fmus/native/, compiled by cosim/native_build.py)."""
    from fmikit.builder import load_spec
    from cosim.fmu_specs import SPECS
    return {n: (Library(fmus[n]), Library(native_fmus[n]), load_spec(SPECS[n])[1]) for n in ARM}


def bits(values):
    return [struct.pack("<d", v) if not math.isnan(v) else b"nan" for v in values]


#: the longest communication step of a model's random cases: a case must stay cheap in the Python FMU,
#: and the DC motor makes one RK4 substep per 1e-3 s, the arm's plant one per max_step (1e-4 s by
#: default); longer steps (60 s, 2000 s) are compared by test_long_steps_match
MAX_STEP = {"DCMotor": 0.05, "RobotArmPlant": 0.01}
STEPS = (1e-3, 0.01, 0.5, 60.0, 1e-9, 2e3, 5e-5)
#: the plant's parameter that sets the substep count: a drawn value keeps a step's substeps below 1e3
#: (1e-300 would make both FMUs loop 1e297 times); its refused values (<= 0, NaN, inf) stay drawn
WORK_PARAMETERS = {"max_step": ((0.0, -0.0, -1.0, math.inf, -math.inf, math.nan, 1e-4), 1e-5, 1.0)}
OPS = ("step",) * 6 + ("save", "restore", "read")
MAX_OPS, MAX_OVERRIDES = 12, 3
VALUE = struct.Struct("<BQ")          # a drawn value: a selector byte and 8 payload bytes


def _value(chunk):
    """A float from 9 drawn bytes: a special value (2 in 8), a uniform one in [-1e3, 1e3] (2 in 8) or in
    [-2, 2] (1 in 8), a small integer (2 in 8: integral exponents of negative bases), or any bit pattern
    (1 in 8: subnormals, huge, inf, NaN with any payload and sign)."""
    kind, u = VALUE.unpack(chunk)
    kind %= 8
    if kind < 2:
        return SPECIALS[u % len(SPECIALS)]
    if kind < 5:
        return (1e3 if kind < 4 else 2.0) * (2.0 * ((u >> 11) / 2.0 ** 53) - 1.0)
    if kind < 7:
        return float((u & 0xFF) - 128)
    return struct.unpack("<d", struct.pack("<Q", u))[0]


def _in(chunk, table, lo, hi):
    """A value of ``table``, or log-uniform in [lo, hi]."""
    kind, u = VALUE.unpack(chunk)
    if kind % 2 == 0:
        return table[u % len(table)]
    return lo * (hi / lo) ** ((u >> 11) / 2.0 ** 53)


def case(spec, max_step=2e3):
    """(parameter overrides, [(op, inputs, step)]) with op in step / save / restore / read: one value per
    input of ``spec``, steps up to ``max_step``.

    Hypothesis draws one fixed-size byte string per case, decoded here: drawing the ~100 floats of a case
    one by one costs ~10 ms per case, 10x the two FMUs' runs; bytes shrink towards zeros (0.0 values,
    1e-3 s steps, one step), derandomized as every draw."""
    steps = tuple(h for h in STEPS if h <= max_step)
    kinds = {p.name: p.kind for p in spec.parameters if p.kind != "string"}
    pnames = list(kinds)
    n_in = len(spec.inputs)
    op_size = 1 + VALUE.size * (n_in + 1)
    size = MAX_OVERRIDES * (1 + VALUE.size) + 1 + MAX_OPS * op_size

    def decode(data):
        params, ops, at = [], [], 0
        for _ in range(MAX_OVERRIDES):
            k, chunk = data[at], data[at + 1:at + 1 + VALUE.size]
            at += 1 + VALUE.size
            if pnames and k % 2:                                        # half of the slots override
                name = pnames[(k >> 1) % len(pnames)]
                params.append((name, _in(chunk, *WORK_PARAMETERS[name]) if name in WORK_PARAMETERS
                               else _value(chunk) if kinds[name] == "real"
                               else bool(chunk[1] & 1) if kinds[name] == "bool"
                               else chunk[1] - 128))                   # integer, enumeration
        n_ops = 1 + data[at] % MAX_OPS
        at += 1
        for _ in range(n_ops):
            op = OPS[data[at] % len(OPS)]
            at += 1
            inputs = [_value(data[at + VALUE.size * j:at + VALUE.size * (j + 1)]) for j in range(n_in)]
            at += VALUE.size * n_in
            ops.append((op, inputs, _in(data[at:at + VALUE.size], steps, 1e-6, min(1.0, max_step))))
            at += VALUE.size
        return params, ops
    return st.binary(min_size=size, max_size=size).map(decode)


def compared_messages(messages, name, init_failed):
    """The messages compared, instance name as INST: every one, the refusals after a failure too, but
    one: the Python FMU's binary keeps its state machine in initialization mode after a failed
    fmi2ExitInitializationMode, so its fmi2DoStep is "not allowed in state initialization mode" where
    the native layer's is refused for the failure (both fmi2Error, compared in the trace)."""
    return [m for m in (m.replace(name, "INST") for m in messages)
            if "is not allowed in state" not in m and not (init_failed and m.startswith("INST: fmi2DoStep: refused: "))]


def run(lib, spec, params, ops, tag):
    """Every observable of the call sequence: statuses, output bits, messages (instance name as INST)."""
    inst = lib.instantiate(tag)
    mark = inst.mark()
    trace = []
    overrides = dict(params)
    trace.append(("init", inst.initialize(overrides)))
    saved = None
    t = 0.0
    for op, inputs, h in ops:
        if op == "save":
            st_, s = inst.get_state()
            trace.append(("save", st_))
            if st_ == 0:
                if saved is not None:
                    inst.free_state(saved[0])
                saved = (s, t)
            continue
        if op == "restore":
            if saved is not None:
                trace.append(("restore", inst.set_state(saved[0])))
                t = saved[1]
            continue
        names = [i.name for i in spec.inputs]
        if names:
            trace.append(("set", inst.set(**dict(zip(names, inputs)))))
        st_, outs = inst.outputs()
        trace.append(("get", st_, bits(outs) if st_ == 0 else None))
        if op == "step":
            trace.append(("step", inst.step(t, h)))
            t = t + h
    st_, outs = inst.outputs()
    trace.append(("final", st_, bits(outs) if st_ == 0 else None))
    messages = compared_messages(inst.messages(mark), inst.name, trace[0][1] != 0)
    if saved is not None:
        inst.free_state(saved[0])
    inst.free()
    return trace, messages


def _settings(n):
    return settings(derandomize=True, max_examples=n, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def _compare(pairs, model, n):
    py, nat, spec = pairs[model]

    @_settings(n)
    @given(case(spec, MAX_STEP.get(model, 2e3)))
    def check(c):
        params, ops = c
        a = run(py, spec, params, ops, "py")
        b = run(nat, spec, params, ops, "nat")
        assert a[1] == b[1], f"messages differ:\nPython {a[1]}\nnative {b[1]}"
        assert a[0] == b[0]
    check()


def _pairs(request, model):
    return request.getfixturevalue("arm_pairs" if model in ARM else "pairs")


#: cases per FMU: the default run compares DEFAULT_CASES per FMU (a few seconds each), the slow run
#: LONG_CASES (FMIKIT_DIFFERENTIAL_CASES overrides it); a case costs 2-5 ms on a loaded 2-core machine
#: (docs/COMPILER.md, "Testing")
DEFAULT_CASES = 200
LONG_CASES = int(os.environ.get("FMIKIT_DIFFERENTIAL_CASES", "10000"))


@pytest.mark.parametrize("model", MODELS + ARM)
def test_compiled_fmu_matches_python_fmu(request, model):
    _compare(_pairs(request, model), model, DEFAULT_CASES)


@pytest.mark.parametrize("model", [m for m in MAX_STEP])
def test_long_steps_match(request, model):
    """The steps beyond a model's random cases (many RK4 substeps in the Python FMU), with a save and a
    restore between them: the same statuses, bits and messages."""
    py, nat, spec = _pairs(request, model)[model]
    steps = [0.05, 0.5, 1.0] + ([60.0] if model == "DCMotor" else [])
    inputs = [[1.5, -0.25], [-3.0, 0.5], [0.0, -0.0]]
    ops = [("step", inputs[k % 3], h) for k, h in enumerate(steps)]
    ops = ops[:1] + [("save", inputs[0], 0.0)] + ops[1:] + [("restore", inputs[0], 0.0)] + ops[1:]
    a, b = run(py, spec, [], ops, "py"), run(nat, spec, [], ops, "nat")
    assert a == b
    assert [x[1] for x in a[0] if x[0] == "step"] == [0] * (2 * len(steps) - 1)     # every step computed


@pytest.mark.slow
@pytest.mark.parametrize("model", MODELS + ARM)
def test_compiled_fmu_matches_python_fmu_many_cases(request, model):
    _compare(_pairs(request, model), model, LONG_CASES)


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validates_the_compiled_fmu(pairs, model):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(pairs[model][1].path)) == []


@pytest.mark.parametrize("model", MODELS)
def test_conformance_suite_passes_on_the_compiled_fmu(pairs, model):
    from fmikit import conformance
    foreign = pairs[MODELS[(MODELS.index(model) + 1) % len(MODELS)]][1].path
    results = conformance.run(str(pairs[model][1].path), foreign=str(foreign), level="strict")
    assert {r.check for r in results} >= set(conformance.CHECKS), results
    assert not [r for r in results if not r.ok]


def test_refusals_after_a_failure_are_worded_alike(pairs):
    """After a failed initialization every call is refused with the failure's reason, in the same words
    by the Python FMU (fmikit/slave.py) and the native layer (fmi2_cs.c)."""
    from fmikit.conformance import ERROR
    words = []
    for lib, tag in zip(pairs["DCMotor"][:2], ("py", "nat")):
        inst = lib.instantiate(tag)
        mark = inst.mark()
        assert inst.initialize({"R": 0.0}) == ERROR
        assert inst.set(voltage=1.0) == ERROR and inst.outputs()[0] == ERROR
        words.append([m.replace(inst.name, "INST") for m in inst.messages(mark)])
        inst.free()
    reason = "(INST: fmi2ExitInitializationMode: R = 0.0 Ohm is outside the allowed range (0.0, +inf))"
    assert words[0] == words[1] == [
        reason[1:-1],
        f"INST: fmi2SetReal: refused: the instance stopped after an error {reason}; call fmi2Reset or fmi2FreeInstance",
        f"INST: fmi2GetReal: refused: the instance stopped after an error {reason}; call fmi2Reset or fmi2FreeInstance"]


def test_model_description_is_the_python_one_but_guid_tool_capabilities_and_sources(pairs):
    from fmikit.modeldescription import CS, NATIVE, capabilities
    CAPABILITIES = capabilities(2, CS, NATIVE)
    py, nat, _spec = pairs["DCMotor"]

    def xml(lib):
        with zipfile.ZipFile(lib.path) as z:
            return z.read("modelDescription.xml").decode()

    def strip(x):
        x = re.sub(r'\s(guid|generationTool)="[^"]*"', "", x)
        for k in CAPABILITIES:
            x = re.sub(rf'\s{k}="[^"]*"', "", x)
        x = re.sub(r"\s*<SourceFiles>.*?</SourceFiles>\s*", "", x, flags=re.S)
        return re.sub(r"<CoSimulation([^>]*)>\s*</CoSimulation>", r"<CoSimulation\1/>", x).replace(" />", "/>")
    a, b = xml(py), xml(nat)
    assert "<SourceFiles>" in b and '<File name="DCMotor_model.c"/>' in b
    assert strip(a).replace(" />", "/>") == strip(b)


def test_a_core_outside_the_subset_is_refused_with_one_line_per_construct(tmp_path):
    (tmp_path / "bad_core.py").write_text('''\
from fmikit.spec import FmuSpec, Input, Output, Parameter


class Bad:
    def __init__(self, k):
        self.k = k
        self.names = {1.0, 2.0}

    def outputs(self, time, inputs):
        y = [x * self.k for x in inputs]
        return (sum(y),)

    def step(self, time, step, inputs):
        print("stepping")


SPEC = FmuSpec("Bad", model=lambda p: Bad(**p), parameters=[Parameter("k", 1.0)],
               inputs=[Input("u")], outputs=[Output("y")])
''')
    r = subprocess.run([sys.executable, "-m", "fmikit.build", "bad_core", "--native", "--platforms", "linux64",
                        "--out", str(tmp_path / "out")], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 1
    lines = [ln.split("bad_core.py:", 1)[1] for ln in r.stderr.splitlines() if "bad_core.py:" in ln]
    assert lines == ["7: set display", "10: list comprehension", "11: call of sum", "14: call of print"], r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 + len(lines), r.stderr     # the heading, then one line each
    assert not (tmp_path / "out" / "Bad.fmu").exists()


def test_the_shipped_sources_compile_alone_into_the_same_results(pairs, tmp_path):
    """sources/ of the compiled FMU, compiled by the system cc as sources/README.txt says, gives a binary
    whose outputs have the shipped binary's bits."""
    conftest.require_tool("a system C compiler (cc)", shutil.which("cc"), "apt-get install gcc; .ci/run installs it")
    py, nat, spec = pairs["CompilerConstructs"]
    src = tmp_path / "src"
    with zipfile.ZipFile(nat.path) as z:
        for n in z.namelist():
            if n.startswith("sources/"):
                z.extract(n, tmp_path)
        shutil.copytree(tmp_path / "sources", src)
    unz = tmp_path / "fmu"
    with zipfile.ZipFile(nat.path) as z:
        z.extractall(unz)
    out = unz / "binaries" / "linux64" / "CompilerConstructs.so"
    cfiles = sorted(str(p) for p in src.glob("*.c") if p.name != "fmi2_me.c")
    r = subprocess.run(["cc", "-shared", "-fPIC", "-O2", "-ffp-contract=off", "-fno-builtin", "-std=c99",
                        f"-I{src}", "-o", str(out), *cfiles, "-lm"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rebuilt = tmp_path / "rebuilt.fmu"
    with zipfile.ZipFile(rebuilt, "w") as z:
        for p in unz.rglob("*"):
            if p.is_file():
                z.write(p, p.relative_to(unz).as_posix())
    own = Library(rebuilt)
    ops = [("step", [x, y, z], h) for x, y, z, h in
           [(0.3, 2.0, 1.0, 0.01), (-2.5, 0.5, -1e300, 0.1), (5e-324, -3.0, math.nan, 1.0), (1e300, 7.0, 0.5, 0.2)]]
    assert run(own, spec, [], ops, "own") == run(nat, spec, [], ops, "nat2")
