"""fmikit.native.compiler: FMUs whose model C is compiled from the Python core, against their Python FMUs.

Differential (tests/differential.py): the same FMI calls on both FMUs (parameters inside and outside
their bounds, inputs, valid and refused step sizes, FMU state save/restore, special values: +-0, +-inf,
NaN, huge, tiny, negative bases of **) must give the same statuses, the same output bits (NaN payloads
too) and the same messages, every refusal included (instance names aside; the one wording the two still
give apart, a step after a failed initialization, is asserted word for word, tests/differential.py);
200 cases per FMU by default, 10 000 in the slow run (docs/COMPILER.md, "Testing"), each differential
counting what its cases reached, with floors: half took a step, a tenth had a call refused, a tenth
restored a saved state. Models: the DC motor and its PI controller (examples/dc_motor), the README's room
and thermostat, a test-only model using the subset's constructs (tests/compiler_models/constructs.py)
and the arm's six. Also: a core outside the subset is refused with one file:line line per construct
(exit 1 of ``python -m fmikit.build --native``), and the FMU's ``sources/`` compile alone with the system
cc into a binary giving the shipped binary's bits.
"""
import importlib
import math
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import conftest
import differential
import pytest
from conformance_expect import assert_every_check_ran
from differential import MAX_STEP, run

from fmikit.conformance import Library

ROOT = Path(__file__).resolve().parent.parent
HERE = Path(__file__).resolve().parent

def readme_modules(dest):
    """Write the README guide's room.py and thermostat.py into ``dest``; their module names. The modules of
    an earlier guide folder (another test module's, in the same worker process) are forgotten, so that the
    caller, which puts ``dest`` first on sys.path, imports these files and builds from them."""
    text = (ROOT / "README.md").read_text()
    start = text.index("## Make your own FMU")
    text = text[start:text.index("\n## ", start + 1)]
    names = []
    for m in re.finditer(r"Write `([^`]+\.py)`:\s*\n\s*```python\n(.*?)```", text, re.S):
        (dest / m.group(1)).write_text(m.group(2))
        names.append(m.group(1)[:-3])
    for name in names:
        sys.modules.pop(name, None)
    importlib.invalidate_caches()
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
    # the Python twins run here only: their host binary
    out, guide = tmp_path_factory.mktemp(tag), tmp_path_factory.mktemp(f"guide_{tag}")
    sys.path.insert(0, str(guide))
    sys.path.insert(0, str(HERE))
    refs = ["examples.dc_motor.motor", "examples.dc_motor.pi_speed", "compiler_models.constructs"]
    refs += [n for n in readme_modules(guide) if n in ("room", "thermostat")]
    result = {}
    for ref in refs:
        _m, spec = load_spec(ref)
        py = build_fmu(ref, out / "py", runtime=conftest.host_runtime())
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


def _compare(request, model, n):
    """The first ``n`` differential cases of ``model`` on its Python and compiled FMUs: the same trace and
    messages (differential.assert_same), and floors on what the cases reached (differential.Outcomes)."""
    py, nat, spec = _pairs(request, model)[model]
    outcomes = differential.Outcomes(f"{model} (linux64)")
    for c in differential.cases(model, spec, n):
        a = run(py, spec, *c, "py")
        differential.assert_same(a, run(nat, spec, *c, "nat"), c)
        outcomes.add(a[0])
    outcomes.check(request)


def _pairs(request, model):
    return request.getfixturevalue("arm_pairs" if model in ARM else "pairs")


#: cases per FMU: the default run compares DEFAULT_CASES per FMU (a few seconds each), the slow run
#: LONG_CASES (FMIKIT_DIFFERENTIAL_CASES overrides it); a case costs 2-5 ms on a loaded 2-core machine
#: (docs/COMPILER.md, "Testing")
DEFAULT_CASES = 200
LONG_CASES = int(os.environ.get("FMIKIT_DIFFERENTIAL_CASES", "10000"))


# The arm's tests are at the end of the module: they need the session's FMUs (fmus/, fmus/native/), which
# on a fresh machine another test process is still building when this module starts; the others first.
# They name those fixtures (usefixtures; _pairs asks for them by name only at run time): tests/conftest.py
# orders the files by the fixtures their tests name, and a file that waits for the build goes late.
@pytest.mark.parametrize("model", MODELS)
def test_compiled_fmu_matches_python_fmu(request, model):
    _compare(request, model, DEFAULT_CASES)


@pytest.mark.slow
@pytest.mark.usefixtures("fmus", "native_fmus")
@pytest.mark.parametrize("model", MODELS + ARM)
def test_compiled_fmu_matches_python_fmu_many_cases(request, model):
    _compare(request, model, LONG_CASES)


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validates_the_compiled_fmu(pairs, model):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(pairs[model][1].path)) == []


@pytest.mark.parametrize("model", MODELS)
def test_conformance_suite_passes_on_the_compiled_fmu(pairs, model):
    from fmikit import conformance
    foreign = pairs[MODELS[(MODELS.index(model) + 1) % len(MODELS)]][1].path
    assert_every_check_ran(conformance.run(str(pairs[model][1].path), foreign=str(foreign), level="strict"), model)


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


@pytest.mark.usefixtures("fmus", "native_fmus")
@pytest.mark.parametrize("model", ARM)
def test_compiled_arm_fmu_matches_python_fmu(request, model):
    _compare(request, model, DEFAULT_CASES)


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
