"""Model Exchange from any spec through the FMUs (fmikit.continuous; docs/MODEL_EXCHANGE.md): the README's
room against its analytic solution in fmpy's CVode, the bouncing load's bounce times in fmpy's CVode and in
this project's master, the arm plant's recorded bits, fmpy validate and the Model Exchange conformance
checks on every ME FMU, and win64 under Wine against linux64.

The native and Python ME FMUs of each model against each other, case by case: tests/test_me_differential.py.
"""
import math
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import conftest
import plant_me_bits
from fmikit.modeldescription import CS, ME

pytestmark = pytest.mark.links_win64          # me_fmus and me_hosts build for win64 too

HERE = Path(__file__).resolve().parent
G, H0, E = 9.81, 1.0, 0.8
LOAD = "examples.bouncing_load.load:SPEC"


def analytic_bounces(t_release=0.0, n=6, g=G, h0=H0, e=E):
    """The bouncing load's bounce times from rest at h0: the fall sqrt(2 h0 / g), then flights of 2 e^k u / g
    (u = sqrt(2 g h0), the speed at the first impact)."""
    u, t = math.sqrt(2 * g * h0), t_release + math.sqrt(2 * h0 / g)
    out = [t]
    for k in range(1, n):
        t += 2 * e ** k * u / g
        out.append(t)
    return out


@pytest.fixture(scope="module")
def me_fmus(tmp_path_factory):
    """{(model, FMI version): path} of the native ME+CS FMUs: the README's room, the bouncing load and the
    arm's plant (linux64 and win64)."""
    from fmikit.builder import load_spec
    from fmikit.native.cs.build import build_compiled_fmu
    from test_native_compiler import readme_modules
    root, guide = tmp_path_factory.mktemp("me_fmus"), tmp_path_factory.mktemp("me_guide")
    readme_modules(guide)
    sys.path.insert(0, str(guide))
    out = {}
    for model, ref in (("Room", "room:SPEC"), ("BouncingLoad", LOAD), ("RobotArmPlant", "plant_fmu.RobotArmPlant:SPEC")):
        spec = load_spec(ref)[1]
        for version in (2, 3):
            out[model, version] = build_compiled_fmu(spec, root / f"fmi{version}" / f"{model}.fmu", fmi_version=version,
                                                     platforms=("linux64", "win64"), interfaces=(ME, CS))
    return out


def _room_parameters(path):
    md = read_model_description(str(path))
    return {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}


@pytest.mark.parametrize("version", [2, 3])
def test_room_agrees_with_its_analytic_solution_in_fmpy_cvode(me_fmus, version):
    """fmpy's simulate_fmu, Model Exchange, CVode at rtol 1e-10, 10 h with the heating power held at
    2.5 kW: T(t) = T_end + (T_start - T_end) exp(-t / (R_th C)), T_end = T_ambient + P R_th, within 1e-8
    relative at every row (measured: printed)."""
    path = me_fmus["Room", version]
    p = _room_parameters(path)
    power = 2500.0
    inp = np.array([(0.0, power), (36000.0, power)], dtype=[("time", float), ("power", float)])
    r = simulate_fmu(str(path), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10,
                     stop_time=36000.0, output_interval=60.0, input=inp, output=["T"])
    t_end = p["T_ambient"] + power * p["R_th"]
    exact = t_end + (p["T_start"] - t_end) * np.exp(-r["time"] / (p["R_th"] * p["C"]))
    rel = float(np.max(np.abs(r["T"] - exact) / np.abs(exact)))
    print(f"\nroom FMI {version}.0: {len(r)} rows, max relative error {rel:.2e}")
    assert len(r) == 601 and r["T"][-1] - r["T"][0] > 14.0 and abs(r["T"][-1] - t_end) < 0.5   # 3.6 time constants
    assert rel < 1e-8


def _fmpy_bounces(path, t_release=0.0):
    r = simulate_fmu(str(path), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-10, stop_time=3.0,
                     output_interval=0.01, output=["h", "v"], record_events=True,
                     start_values={"t_release": t_release})
    t, v = r["time"], r["v"]
    return [float(t[i]) for i in range(1, len(t)) if t[i] == t[i - 1] and v[i - 1] < 0.0 < v[i]], r


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("t_release", [0.0, 0.3])
def test_bouncing_load_bounces_at_the_analytic_times_in_fmpy_cvode(me_fmus, version, t_release):
    """CVode at rtol 1e-10 finds each bounce (a state event: v jumps from < 0 to > 0 at one time) within
    1e-6 s of the analytic time; released at 0.3 s (a time event), the load hangs until then."""
    found, r = _fmpy_bounces(me_fmus["BouncingLoad", version], t_release)
    expected = analytic_bounces(t_release, len(found))
    worst = max(abs(a - b) for a, b in zip(found, expected))
    print(f"\nload FMI {version}.0, release {t_release}: {len(found)} bounces, worst {worst:.1e} s")
    assert len(found) >= 5
    assert worst < 1e-6
    held = r["time"] < t_release
    assert np.all(r["h"][held] == H0) and np.all(r["v"][held] == 0.0)


@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("t_release", [0.0, 0.3])
def test_bouncing_load_bounces_at_the_analytic_times_in_the_master(me_fmus, version, t_release):
    """fmikit.master runs the ME FMU with fmpy's CVode (rtol 1e-10), 10 ms steps: its state events are
    the bounces, within 1e-6 s of the analytic times; the release is its one time event."""
    from fmikit.master import CVode, Simulation, System
    system = System({"load": me_fmus["BouncingLoad", version]}, model_exchange=["load"], allow_unconnected=True,
                    parameters={"load": {"t_release": t_release}})
    sim = Simulation(system, 0.01, 3.0, record=["load.h", "load.v"], solver=CVode(relative_tolerance=1e-10))
    sim.run()
    bounces = [e.time for e in sim.events if "state" in e.kinds]
    expected = analytic_bounces(t_release, len(bounces))
    worst = max(abs(a - b) for a, b in zip(bounces, expected))
    print(f"\nmaster, load FMI {version}.0, release {t_release}: {len(bounces)} bounces, worst {worst:.1e} s")
    assert len(bounces) >= 5 and worst < 1e-6
    assert [e.time for e in sim.events if "time" in e.kinds] == ([t_release] if t_release else [])


def test_the_plant_gives_the_recorded_bits(me_fmus):
    """The arm's plant built through its spec's continuous part: fmpy's CVode (rtol 1e-8, 1e-10) and Euler
    give every column of every row as recorded from the build before the change."""
    got = plant_me_bits.compute({v: me_fmus["RobotArmPlant", v] for v in (2, 3)})
    recorded = plant_me_bits.recorded()
    assert got.keys() == recorded.keys() and len(got) == 6
    for run in recorded:
        for column in plant_me_bits.COLUMNS:
            assert got[run][column] == recorded[run][column], (run, column)


def test_fmpy_validate_finds_nothing_in_any_me_fmu(me_fmus):
    checked = 0
    for key, path in me_fmus.items():
        assert validate_fmu(str(path)) == [], key
        checked += 1
    assert checked == 6


def _counts(summary):
    """{name: number} of a Model Exchange check's summary ("calls 32, refused 15")."""
    return {k: int(v) for k, v in (part.rsplit(" ", 1) for part in summary.split(", "))}


@pytest.mark.parametrize("key", [(m, v) for m in ("Room", "BouncingLoad", "RobotArmPlant") for v in (2, 3)],
                         ids=lambda k: f"{k[0]}-fmi{k[1]}")
def test_the_conformance_suite_with_its_model_exchange_checks_passes_at_strict(me_fmus, key):
    """fmikit.conformance on each ME FMU: the Co-Simulation checks, then the Model Exchange ones
    (fmikit/conformance/checks_me.py), every one passing with the house rules, each reaching its floor."""
    from fmikit import conformance
    from fmikit.conformance import checks_me
    results = {r.check: r for r in conformance.run(me_fmus[key], level="strict", cycles=50, examples=10)}
    assert list(results) == list(conformance.CHECKS) + list(checks_me.CHECKS)
    assert all(r.ok and r.not_checked is None for r in results.values()), \
        "\n".join(f"{r.check}: {r.message}" for r in results.values() if not r.ok)
    counts = {c: _counts(results[c].summary) for c in checks_me.CHECKS}
    print(f"\n{key}: " + "; ".join(f"{c}: {results[c].summary}" for c in checks_me.CHECKS))
    assert counts["me-state-machine"]["refused"] >= 15
    assert counts["me-time-and-states"]["cases"] == checks_me.CASES
    assert counts["me-fmu-state"] == {"restored": 1, "deserialized": 1}
    if key[0] == "BouncingLoad":
        assert counts["me-event-iteration"]["state events"] >= 5


# --- win64 under Wine ------------------------------------------------------------------------------

ME_HOST = HERE / "native" / "me_host.c"


@pytest.fixture(scope="module")
def wine():
    return conftest.wine()


@pytest.fixture(scope="module")
def me_hosts(tmp_path_factory):
    """{(FMI version, platform): executable} of tests/native/me_host.c for linux64 and win64."""
    from fmikit.native.cs.build import fmi_headers
    out = tmp_path_factory.mktemp("me_host")
    hosts = {}
    for version in (2, 3):
        for platform, target, suffix in (("linux64", conftest.LINUX_TARGET, ""), ("win64", conftest.WIN64_TARGET, ".exe")):
            exe = out / f"me_host{version}{suffix}"
            flags = ["-DFMI3"] if version == 3 else []
            r = subprocess.run(conftest.zig_cc(target) + ["-std=c99", "-Wall", "-Wextra", "-Werror", *flags,
                               f"-I{fmi_headers()}", "-o", str(exe), str(ME_HOST)], capture_output=True, text=True,
                               cwd=out)
            assert r.returncode == 0, r.stderr
            hosts[version, platform] = exe
    return hosts


def _bits(x):
    return struct.pack(">d", x).hex()


#: Euler steps of the Wine comparison, parameters by name: the plant under a torque and its disturbance,
#: the load dropped after a hold (its time event) from 1.5 m
WINE_RUNS = {"RobotArmPlant": (1e-3, 2000, {"tau1": 2.0, "tau2": -1.0}),
             "BouncingLoad": (1e-3, 3000, {"t_release": 0.25, "h_start": 1.5})}


@pytest.mark.interop
@pytest.mark.parametrize("model", list(WINE_RUNS))
@pytest.mark.parametrize("version", [2, 3])
def test_win64_model_exchange_under_wine_gives_linux64s_bits(me_fmus, me_hosts, wine, tmp_path, model, version):
    """The same Euler integration with the event protocol (tests/native/me_host.c) of the linux64 binary
    and, under Wine, of the win64 binary: every time, state, derivative, indicator and event bit equal."""
    import zipfile
    path = me_fmus[model, version]
    md = read_model_description(str(path))
    folder = tmp_path / "x"
    with zipfile.ZipFile(path) as z:
        z.extractall(folder)
    token = md.guid
    vr = {v.name: v.valueReference for v in md.modelVariables}
    h, steps, values = WINE_RUNS[model]
    nx, nz = len(md.derivatives), int(md.numberOfEventIndicators or 0) if version == 2 else len(md.eventIndicators)
    args = [str(nx), str(nz), _bits(h), str(steps)] + [f"{vr[n]}={_bits(x)}" for n, x in values.items()]
    lin_bin = folder / "binaries" / ("linux64" if version == 2 else "x86_64-linux") / f"{model}.so"
    win_bin = folder / "binaries" / ("win64" if version == 2 else "x86_64-windows") / f"{model}.dll"
    res = (folder / "resources").as_posix()
    lin = subprocess.run([str(me_hosts[version, "linux64"]), str(lin_bin), token,
                          f"file://{res}/" if version == 2 else f"{res}/", *args], capture_output=True, text=True,
                         timeout=600)
    win = subprocess.run([wine, str(me_hosts[version, "win64"]), f"Z:{win_bin}", token,
                          f"file:///Z:{res}/" if version == 2 else f"Z:{res}/", *args], capture_output=True,
                         text=True, env=conftest.wine_env(), timeout=600)
    assert lin.returncode == 0 and win.returncode == 0, (lin.stderr, win.stderr)
    a, b = lin.stdout.splitlines(), win.stdout.replace("\r", "").splitlines()
    events = sum(line.startswith("event") for line in a)
    print(f"\n{model} FMI {version}.0: {len(a)} lines, {events} events")
    assert len(a) == steps + 1 + events and not any(line.startswith(("status", "msg")) for line in a)
    if model == "BouncingLoad":
        assert events >= 6                  # the initial event, the release, the bounces
    assert a == b


@pytest.mark.parametrize("version", [2, 3])
def test_a_model_exchange_only_fmu_validates_runs_and_refuses_co_simulation(tmp_path, version):
    """--interfaces me: no CoSimulation element, no sources; fmpy runs its ME; the conformance suite's Model
    Exchange checks pass on it at strict (its Co-Simulation checks are not checked, with the reason); a
    Co-Simulation instantiation of its binary is refused with the reason (NULL)."""
    from fmikit.binding import MessageSink, callbacks
    from fmikit.build import main
    assert main([LOAD, "--native", "--interfaces", "me", "--fmi", str(version), "--platforms", "linux64",
                 "--out", str(tmp_path)]) == 0
    path = tmp_path / ("" if version == 2 else "fmi3") / "BouncingLoad.fmu"
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    assert md.coSimulation is None and md.modelExchange is not None
    found, _r = _fmpy_bounces(path)
    assert len(found) >= 5
    _me_only_conforms(path)
    sink = MessageSink(keep_all=True, forward=False)
    if version == 2:
        from fmpy.fmi2 import FMU2Slave, fmi2CoSimulation
        lib = FMU2Slave(guid=md.guid, unzipDirectory=_extracted(path, tmp_path), modelIdentifier="BouncingLoad",
                        instanceName="cs")
        cb = callbacks(sink)
        import ctypes
        assert lib.fmi2Instantiate(b"cs", fmi2CoSimulation, md.guid.encode(), b"", ctypes.byref(cb), 0, 0) is None
        lib.freeLibrary()
        assert sink.messages[-1][2] == "cs: fmi2Instantiate: BouncingLoad implements FMI 2.0 Model Exchange only " \
                                       "(fmuType 1 requested)"
    else:
        from fmikit.binding import instantiate3, library
        lib = library(md, _extracted(path, tmp_path), "cs", interface="ModelExchange")
        component, _env = instantiate3(lib._functions, "cs", md.guid, None, callbacks(sink), False)
        assert not component
        assert sink.messages[-1][2] == "cs: fmi3InstantiateCoSimulation: BouncingLoad implements FMI 3.0 Model " \
                                       "Exchange only"
        lib.freeLibrary()


def _me_only_conforms(path):
    from fmikit import conformance
    from fmikit.conformance import checks_me
    results = {r.check: r for r in conformance.run(path, level="strict", cycles=20, examples=5)}
    assert list(results) == list(conformance.CHECKS) + list(checks_me.CHECKS)
    assert {results[c].not_checked for c in conformance.CHECKS} == {
        "the FMU has no Co-Simulation interface (only Model Exchange); fmikit's checks drive Co-Simulation FMUs"}
    me = [results[c] for c in checks_me.CHECKS]
    assert all(r.ok and r.not_checked is None for r in me), [(r.check, r.message) for r in me if not r.ok]
    counts = {c: _counts(results[c].summary) for c in checks_me.CHECKS}
    print(f"\nME only: " + "; ".join(f"{c}: {results[c].summary}" for c in checks_me.CHECKS))
    assert counts["me-state-machine"]["refused"] >= 15 and counts["me-event-iteration"]["state events"] >= 5
    assert counts["me-fmu-state"] == {"restored": 1, "deserialized": 1}


def _extracted(path, tmp_path):
    from fmpy import extract
    return extract(str(path), unzipdir=str(tmp_path / "x"))
