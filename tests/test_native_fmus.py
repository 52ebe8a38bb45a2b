"""The native FMUs (fmus/native/<id>.fmu) against their Python twins: same model description but for
what the binary changes, the same messages for the same mistakes, the same results bit for bit through
the master, a reproducible build, fmpy validation, and a C host without Python."""
import math
import re
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

from conftest import fmi_headers, zig_cc
from cosim.fmu_specs import SPECS
from conftest import valgrind as find_valgrind
from fmikit.conformance import ERROR, OK, Library
from test_reliability_arm import param_table

MODELS = ("RobotArmPlant", "ReferenceTrajectory", "ProposedANFTSMC", "ANFTSMC16", "FNTSMC17", "SFSMC21")
HERE = Path(__file__).resolve().parent


_LIBS = {}


def library(fmu):
    """fmikit.conformance's raw-call Library of ``fmu`` (extracted once per process)."""
    if str(fmu) not in _LIBS:
        _LIBS[str(fmu)] = Library(fmu)
    return _LIBS[str(fmu)]


def invalid_values(p):
    """Values outside armcore Param p's range: the bound itself when open, bound -/+ 1, a far value."""
    vals = []
    if p.lower is not None:
        vals += ([float(p.lower)] if p.lower_open else []) + [float(p.lower) - 1.0, float(p.lower) - 1e6]
    if p.upper is not None:
        vals += ([float(p.upper)] if p.upper_open else []) + [float(p.upper) + 1.0, float(p.upper) + 1e6]
    return vals


def _plain(message, inst):
    """The message with the instance's unique name (Library numbers them) written INST."""
    return message.replace(inst.name, "INST")


def _xml(fmu):
    with zipfile.ZipFile(fmu) as z:
        return z.read("modelDescription.xml").decode()


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validate_finds_no_problem(native_fmus, model):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(native_fmus[model])) == []


@pytest.mark.parametrize("model", MODELS)
def test_model_description_is_the_python_one_but_guid_tool_and_capabilities(fmus, native_fmus, model):
    """The native description declares what the Python one does: it differs in the GUID, the generation
    tool, the capability flags, the C sources it ships and, for the plant, its Model Exchange interface
    (the ModelExchange element, the states' nominals and derivatives, the outputs' dependencies on the
    states, the state derivatives and the initial unknowns they add; tests/test_native_me.py)."""
    import xml.etree.ElementTree as ET
    from fmikit.builder import load_spec
    from fmikit.modeldescription import CS, ME, NATIVE, PYTHON, capabilities
    from fmikit.native.cs.build import native_generation_tool
    py, nat = ET.fromstring(_xml(fmus[model])), ET.fromstring(_xml(native_fmus[model]))
    assert nat.get("generationTool") == native_generation_tool(2)
    assert nat.get("guid") != py.get("guid") and re.fullmatch(r"\{[0-9a-f-]{36}\}", nat.get("guid"))
    for root, binary in ((py, PYTHON), (nat, NATIVE)):
        flags = dict(root.find(CS).attrib)
        assert flags.pop("modelIdentifier") == model and flags == capabilities(2, CS, binary)
    assert [f.get("name") for f in nat.find("CoSimulation/SourceFiles")][-1] == f"{model}_model.c"
    spec = load_spec(SPECS[model])[1]
    assert (nat.find(ME) is not None) == spec.continuous
    structure = nat.find("ModelStructure")
    if spec.continuous:
        assert dict(nat.find(ME).attrib) == {"modelIdentifier": model, **capabilities(2, ME, NATIVE)}
        # with the Model Exchange part taken off, the two documents are one
        nat.remove(nat.find(ME))
        structure.remove(structure.find("Derivatives"))
        for sv in nat.find("ModelVariables"):
            for key in ("nominal", "derivative", "reinit"):
                sv[0].attrib.pop(key, None)
        for u, v in zip(structure.find("Outputs"), py.find("ModelStructure/Outputs")):
            assert u.get("index") == v.get("index")
            u.attrib.clear()
            u.attrib.update(v.attrib)       # the Python FMU's: no states to depend on
        python_unknowns = {u.get("index") for u in py.find("ModelStructure/InitialUnknowns")}
        for u in [u for u in structure.find("InitialUnknowns") if u.get("index") not in python_unknowns]:
            structure.find("InitialUnknowns").remove(u)
    nat.find(CS).remove(nat.find("CoSimulation/SourceFiles"))
    for root in (py, nat):
        del root.attrib["guid"], root.attrib["generationTool"]
        root.find(CS).attrib.clear()
        for e in root.iter():       # the layout (the writer's one form) is not compared here
            e.text = e.tail = None
    assert ET.tostring(py) == ET.tostring(nat)


def test_build_is_byte_reproducible(native_fmus, tmp_path):
    """Rebuilt elsewhere: the same bytes (binaries for both platforms, XML, archive); no build path in
    the binaries."""
    from cosim import native_build
    again = native_build.build_one("ReferenceTrajectory", tmp_path)
    assert again.read_bytes() == native_fmus["ReferenceTrajectory"].read_bytes()
    with zipfile.ZipFile(again) as z:
        names = z.namelist()
        assert "binaries/linux64/ReferenceTrajectory.so" in names
        assert "binaries/win64/ReferenceTrajectory.dll" in names
        for n in names:
            if n.startswith("binaries/"):
                data = z.read(n)
                for path in (str(tmp_path), str(HERE.parent), "/tmp/"):
                    assert path.encode() not in data, (n, path)


# --- same mistakes, same messages ---------------------------------------------------------------------

def _exit_message(lib, name, value, instance):
    inst = lib.instantiate(instance)
    try:
        assert inst.setup() == OK
        assert inst.set(**{name: value}) == OK
        assert inst.enter() == OK
        mark = inst.mark()
        st = inst.exit()
        msgs = [_plain(m, inst) for m in inst.messages(mark, ERROR)]     # every message of the failed call
        mark = inst.mark()
        refused = inst.step(0.0, 1e-3)
        refusal = [_plain(m, inst) for m in inst.messages(mark, ERROR)]
        assert refusal and all("fmi2DoStep" in m for m in refusal), refusal
        return st, msgs, refused
    finally:
        inst.free()


@pytest.mark.parametrize("model", MODELS)
def test_bad_parameter_gives_the_python_fmus_message(fmus, native_fmus, model):
    """Every invalid value of every bounded parameter: fmi2Error at fmi2ExitInitializationMode with the
    messages of the Python FMU, every one character for character; the next fmi2DoStep refused, with a
    logged reason."""
    py, nat = library(fmus[model]), library(native_fmus[model])
    checked = 0
    for name, p in [(n, p) for n, p in param_table(model) if p.lower is not None or p.upper is not None]:
        for bad in invalid_values(p) + [math.nan, math.inf]:
            st_p, msg_p, ref_p = _exit_message(py, name, bad, "badpar")
            st_n, msg_n, ref_n = _exit_message(nat, name, bad, "badpar")
            assert st_n == st_p == ERROR and ref_n == ref_p == ERROR, (name, bad)
            assert msg_n == msg_p and msg_n, (name, bad, msg_n, msg_p)
            checked += 1
    assert checked > 0
    if model == "ProposedANFTSMC":
        st, msgs, _ = _exit_message(nat, "r2", 2.5, "inst")
        assert msgs[0] == "INST: fmi2ExitInitializationMode: r2 = 2.5 is outside the allowed range (1.0, 2.0)"


@pytest.mark.parametrize("model", ["RobotArmPlant", "ProposedANFTSMC"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_gives_the_python_fmus_message_and_keeps_the_value(fmus, native_fmus, model, bad):
    results = []
    for lib in (library(fmus[model]), library(native_fmus[model])):
        inst = lib.instantiate("nonfinite")
        try:
            assert inst.initialize() == OK
            name = lib.inputs[0]
            assert inst.set(**{name: 0.25}) == OK
            mark = inst.mark()
            st = inst.set(**{name: bad})
            msgs = [_plain(m, inst) for m in inst.messages(mark, ERROR)]
            kept = inst.get(name)
            step = inst.step(0.0, 1e-3)
            results.append((st, msgs, kept, step))
        finally:
            inst.free()
    assert results[0] == results[1]
    st, msgs, kept, step = results[1]
    assert st == ERROR and kept == (OK, [0.25]) and step == OK and "previous value 0.25 is kept" in msgs[0]


def test_state_machine_refuses_calls_out_of_order(native_fmus):
    lib = library(native_fmus["ProposedANFTSMC"])
    inst = lib.instantiate("order")
    try:
        mark = inst.mark()
        assert inst.get("tau1")[0] == ERROR                   # no fmi2GetReal before initialization mode
        assert inst.step(0.0, 1e-3) == ERROR                   # no step before initialization
        assert inst.exit() == ERROR                            # not in initialization mode
        msgs = inst.messages(mark, ERROR)
        assert len(msgs) == 3 and all("not allowed in state instantiated" in m for m in msgs), msgs
        assert inst.initialize() == OK                         # the instance is still usable
        assert inst.step(0.0, 1e-3) == OK
        assert inst.terminate() == OK
        assert inst.set(q1=1.0) == ERROR and inst.step(1e-3, 1e-3) == ERROR
        assert inst.get("tau1")[0] == OK                       # outputs readable after fmi2Terminate
        assert inst.reset() == OK and inst.initialize() == OK and inst.step(0.0, 1e-3) == OK
    finally:
        inst.free()


def test_torque_has_direct_feedthrough_and_do_step_advances_the_estimates(native_fmus, fmus):
    """The timing contract: tau read after setting inputs is the law at those inputs; fmi2DoStep moves the
    estimates with the rates of that instant. Native and Python FMUs agree bit for bit."""
    seen = []
    for lib in (library(fmus["ProposedANFTSMC"]), library(native_fmus["ProposedANFTSMC"])):
        inst = lib.instantiate("contract")
        try:
            assert inst.initialize() == OK
            rows = []
            for k, q1 in enumerate((1.0, 0.5, 0.7)):
                assert inst.set(q1=q1, q2=1.5, dq1=0.3) == OK
                rows.append(inst.get("tau1", "tau2", "phi0_hat"))
                assert inst.step(k * 1e-3, 1e-3) == OK
                rows.append(inst.get("phi0_hat"))
            seen.append(rows)
        finally:
            inst.free()
    assert seen[0] == seen[1]
    taus = [r[1][0] for r in seen[1][0::2]]
    assert len(set(taus)) == 3                       # a new q1 gives a new torque before any step
    assert seen[1][1][1][0] != seen[1][0][1][2]      # the step moved phi0_hat


# --- the paper loop through the master ----------------------------------------------------------------

def _loop(paths, key, stop, ordering):
    from cosim import study
    from fmikit.master import Simulation
    system = study.make_system(paths)
    return Simulation(system, study.DEFAULT_STEP, stop, ordering=ordering, record=study.record_names(system)).run()


def _paths(d, key):
    from cosim import study
    return study.fmu_paths(key, d)


@pytest.mark.parametrize("ordering", ["dependencies", "jacobi"])
@pytest.mark.parametrize("key", ["proposed", "anftsmc16", "fntsmc17", "sfsmc21"])
def test_paper_loop_native_equals_python_bit_for_bit(fmus, native_fmus, key, ordering):
    """0.2 s (4000 steps at the default 5e-5 s) through fmikit.master: every recorded value identical."""
    py = _loop(_paths(fmus["RobotArmPlant"].parent, key), key, 0.2, ordering)
    nat = _loop(_paths(native_fmus["RobotArmPlant"].parent, key), key, 0.2, ordering)
    assert py.names == nat.names
    assert np.asarray(py.time).tobytes() == np.asarray(nat.time).tobytes()
    a, b = np.asarray(py.data), np.asarray(nat.data)
    assert a.shape == b.shape and a.tobytes() == b.tobytes(), np.argwhere(a != b)[:3]


@pytest.mark.parametrize("key", ["proposed", *(pytest.param(k, marks=pytest.mark.slow)
                                         for k in ("anftsmc16", "fntsmc17", "sfsmc21"))])
def test_paper_loop_10_s_native_equals_python_bit_for_bit(fmus, native_fmus, key):
    """The study's runs: 10 s at 5e-5 s (200 000 steps), dependencies ordering, every recorded value."""
    from cosim import study
    py = _loop(_paths(fmus["RobotArmPlant"].parent, key), key, study.STOP_TIME, "dependencies")
    nat = _loop(_paths(native_fmus["RobotArmPlant"].parent, key), key, study.STOP_TIME, "dependencies")
    a, b = np.asarray(py.data), np.asarray(nat.data)
    assert len(a) == 200001 and a.tobytes() == b.tobytes(), np.argwhere(a != b)[:3]


# --- a host without Python ------------------------------------------------------------------------------

@pytest.mark.interop
def test_c_host_runs_every_native_fmu_without_python(native_fmus, extract_dir, tmp_path):
    """tests/c_host/fmi2_host.c runs each native FMU's DefaultExperiment with `env -i PATH=/usr/bin:/bin`:
    no Python, no LD_PRELOAD, nothing but libc/libm."""
    exe = tmp_path / "fmi2_host"
    subprocess.run(zig_cc() + ["-Wall", "-Werror", f"-I{fmi_headers()}", "-o", str(exe),
                               str(HERE / "c_host" / "fmi2_host.c"), "-ldl", "-lm"], check=True, capture_output=True)
    for name in MODELS:
        d = extract_dir(native_fmus[name])
        p = subprocess.run(["env", "-i", "PATH=/usr/bin:/bin", str(exe), d], capture_output=True, text=True,
                           timeout=120)
        assert p.returncode == 0, f"{name}: exit {p.returncode}\n{p.stdout}\n{p.stderr}"
        assert p.stdout.startswith(f"{name} (FMI 2.0): 100000 steps of 0.0001 s to t = 10 s"), p.stdout


def test_study_on_native_fmus_gives_the_same_metrics(fmus, native_fmus, tmp_path):
    """`python cosim/run.py --native` writes the metrics.json and CSVs of the Python FMUs (run times aside)."""
    import json
    import sys
    out = {}
    for kind, extra in (("python", []), ("native", ["--native"])):
        d = tmp_path / kind
        r = subprocess.run([sys.executable, str(HERE.parent / "cosim" / "run.py"), *extra, "--stop-time", "0.1",
                            "--controllers", "proposed,anftsmc16", "--no-figures", "--jobs", "1", "--out", str(d)],
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        metrics = json.loads((d / "metrics.json").read_text())
        for m in metrics["controllers"].values():
            m.pop("run_time_s")
        out[kind] = (metrics, [(d / f"{k}.csv").read_bytes() for k in ("proposed", "anftsmc16")])
    assert out["python"] == out["native"]


@pytest.mark.interop
def test_failure_reset_and_state_paths_are_clean_under_valgrind(native_fmus, extract_dir, tmp_path):
    """tests/native/state_driver.c through the error, reset and FMU-state paths of two native FMUs:
    no invalid access, no leak (valgrind --leak-check=full), every refusal logged."""
    valgrind = find_valgrind()
    exe = tmp_path / "state_driver"
    subprocess.run(zig_cc() + ["-g", f"-I{fmi_headers()}", "-o", str(exe),
                               str(HERE / "native" / "state_driver.c"), "-ldl"], check=True, capture_output=True)
    args = []
    for name in ("RobotArmPlant", "ProposedANFTSMC"):
        d = Path(extract_dir(native_fmus[name]))
        guid = re.search(r'guid="([^"]*)"', (d / "modelDescription.xml").read_text()).group(1)
        args += [str(d / "binaries" / "linux64" / f"{name}.so"), guid]
    p = subprocess.run([valgrind, "-q", "--error-exitcode=9", "--leak-check=full", str(exe), *args],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.splitlines() == ["foreign set -> 3", "done"], p.stdout
    for text in ("does not match this binary's", "l2 = -1.0 m is outside the allowed range (0.0, +inf)",
                 "fmi2DoStep: refused: the instance stopped after an error",
                 "the serialized state has ", "the state belongs to 'ProposedANFTSMC'"):
        assert text in p.stderr, (text, p.stderr)
