"""Test FMUs for the generic master, built with pythonfmu at test time.

Each script has a unique module and class name (pythonfmu FMUs share sys.modules).
`patch_model_description` rewrites modelDescription.xml inside a built FMU, e.g. to
declare that an output has no feedthrough (dependencies="") or to add units.
"""
from __future__ import annotations

import textwrap
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

INTEGRATOR = '''
from pythonfmu import Fmi2Slave, Fmi2Causality, Fmi2Variability, Fmi2Initial, Real, Integer, Boolean


class {name}(Fmi2Slave):
    """x' = u + d, exact one-step update x(t+h) = x + h (u + d), d = ival (2 ival when flag: so a test sees
    that both reach the FMU; 0 by default); optional failure injection."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.x0 = 0.0
        self.x = 0.0
        self.u = 0.0
        self.fail_time = -1.0     # do_step returns False (fmi2Discard) when t >= fail_time >= 0
        self.raise_time = -1.0    # do_step raises (fmi2Fatal) when t >= raise_time >= 0
        self.warn_time = -1.0     # logs a warning at this step
        self.count = 0
        self.ival = 0
        self.flag = False
        self.register_variable(Real("x0", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed))
        self.register_variable(Real("fail_time", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed))
        self.register_variable(Real("raise_time", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed))
        self.register_variable(Real("warn_time", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed))
        self.register_variable(Real("u", causality=Fmi2Causality.input))
        self.register_variable(Real("x", causality=Fmi2Causality.output,
                                    initial=Fmi2Initial.exact, start=0.0))
        self.register_variable(Integer("count", causality=Fmi2Causality.output,
                                       variability=Fmi2Variability.discrete,
                                       initial=Fmi2Initial.exact, start=0))
        self.register_variable(Integer("ival", causality=Fmi2Causality.input,
                                       variability=Fmi2Variability.discrete, start=0))
        self.register_variable(Boolean("flag", causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed, start=False))

    def enter_initialization_mode(self):
        self.x = self.x0

    def do_step(self, current_time, step_size):
        if self.fail_time >= 0 and current_time >= self.fail_time - 1e-12:
            return False
        if self.raise_time >= 0 and current_time >= self.raise_time - 1e-12:
            raise RuntimeError("integrator blew up on purpose")
        if self.warn_time >= 0 and abs(current_time - self.warn_time) < 1e-12:
            from pythonfmu.enums import Fmi2Status
            self.log("warning on purpose", Fmi2Status.warning)
        self.x = self.x + step_size * (self.u + self.ival * (2.0 if self.flag else 1.0))
        self.count += 1
        return True
'''

CONTROLLER = '''
from pythonfmu import Fmi2Slave, Fmi2Causality, Fmi2Variability, Fmi2Initial, Real


class {name}(Fmi2Slave):
    """u = k (r - y), direct feedthrough from y."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.k = 1.0
        self.r = 0.0
        self.y = 0.0
        self.register_variable(Real("k", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.tunable))
        self.register_variable(Real("r", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.tunable))
        self.register_variable(Real("y", causality=Fmi2Causality.input))
        self.register_variable(Real("u", causality=Fmi2Causality.output,
                                    initial=Fmi2Initial.exact, start=0.0,
                                    getter=lambda: self.k * (self.r - self.y)))

    def do_step(self, current_time, step_size):
        return True
'''

GAIN = '''
from pythonfmu import Fmi2Slave, Fmi2Causality, Fmi2Variability, Fmi2Initial, Real


class {name}(Fmi2Slave):
    """Two inputs, two outputs; out1 = g*in1 (feedthrough), out2 = in2 held from the last step."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.g = 2.0
        self.in1 = 0.0
        self.in2 = 0.0
        self.held = 0.0
        self.register_variable(Real("g", causality=Fmi2Causality.parameter,
                                    variability=Fmi2Variability.fixed))
        self.register_variable(Real("in1", causality=Fmi2Causality.input))
        self.register_variable(Real("in2", causality=Fmi2Causality.input))
        self.register_variable(Real("out1", causality=Fmi2Causality.output,
                                    initial=Fmi2Initial.exact, start=0.0,
                                    getter=lambda: self.g * self.in1))
        self.register_variable(Real("out2", causality=Fmi2Causality.output,
                                    initial=Fmi2Initial.exact, start=0.0,
                                    getter=lambda: self.held))

    def do_step(self, current_time, step_size):
        self.held = self.in2
        return True
'''


def build(script_template: str, name: str, outdir: Path, **options) -> Path:
    """Build `name`.fmu from a template (class name = module name = `name`)."""
    from pythonfmu.builder import FmuBuilder

    outdir = Path(outdir)
    src = outdir / "src" / name
    src.mkdir(parents=True, exist_ok=True)
    script = src / f"{name}.py"
    script.write_text(textwrap.dedent(script_template.format(name=name)))
    fmu = FmuBuilder.build_FMU(script, dest=outdir, **options)
    return Path(fmu)


def patch_model_description(fmu: Path, dest: Path, dependencies: dict | None = None,
                            attributes: dict | None = None) -> Path:
    """Copy `fmu` to `dest` with a rewritten modelDescription.xml.

    dependencies: {output name: [input/state names]} written as the Outputs Unknown's
        dependencies attribute (indices), [] meaning "depends on nothing".
    attributes: {variable name: {attr: value}} set on the type element (Real/Integer...).
    """
    dependencies = dependencies or {}
    attributes = attributes or {}
    with zipfile.ZipFile(fmu) as zin:
        xml = zin.read("modelDescription.xml")
        root = ET.fromstring(xml)
        svs = root.find("ModelVariables").findall("ScalarVariable")
        index = {sv.get("name"): i + 1 for i, sv in enumerate(svs)}
        for sv in svs:
            for attr, value in attributes.get(sv.get("name"), {}).items():
                sv[0].set(attr, str(value))
        units = sorted({str(a["unit"]) for a in attributes.values() if "unit" in a})
        if units:
            ud = root.find("UnitDefinitions")
            if ud is None:
                ud = ET.Element("UnitDefinitions")
                pos = list(root).index(root.find("CoSimulation")) + 1
                root.insert(pos, ud)
            have = {u.get("name") for u in ud.findall("Unit")}
            for u in units:
                if u not in have:
                    ET.SubElement(ud, "Unit", name=u)
        outputs = root.find("ModelStructure/Outputs")
        if outputs is not None:
            for unk in outputs.findall("Unknown"):
                name = svs[int(unk.get("index")) - 1].get("name")
                if name in dependencies:
                    unk.set("dependencies", " ".join(str(index[d]) for d in dependencies[name]))
        new_xml = ET.tostring(root, encoding="utf-8", xml_declaration=True)
        dest = Path(dest)
        with zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as zout:
            for item in zin.infolist():
                data = new_xml if item.filename == "modelDescription.xml" else zin.read(item.filename)
                zout.writestr(item, data)
    return dest


class MasterFMUs:
    """Paths of the built test FMUs (see `build_all`)."""

    def __init__(self, **paths):
        self.__dict__.update(paths)


def build_all(outdir: Path) -> MasterFMUs:
    outdir = Path(outdir)
    integ_raw = build(INTEGRATOR, "MasterTestIntegrator", outdir)
    ctrl = build(CONTROLLER, "MasterTestController", outdir)
    gain = build(GAIN, "MasterTestGain", outdir)
    integ_state_raw = build(INTEGRATOR, "MasterTestIntegratorS", outdir, canGetAndSetFMUstate=True)
    ctrl_state = build(CONTROLLER, "MasterTestControllerS", outdir, canGetAndSetFMUstate=True)
    no_ft = {"x": [], "count": []}
    integ = patch_model_description(integ_raw, outdir / "IntegratorNoFT.fmu", dependencies=no_ft)
    integ_state = patch_model_description(integ_state_raw, outdir / "IntegratorStateNoFT.fmu", dependencies=no_ft)
    integ_rad = patch_model_description(integ_raw, outdir / "IntegratorRad.fmu", dependencies=no_ft,
                                        attributes={"x": {"unit": "rad"}})
    ctrl_m = patch_model_description(ctrl, outdir / "ControllerM.fmu", attributes={"y": {"unit": "m"}})
    ctrl_rad = patch_model_description(ctrl, outdir / "ControllerRad.fmu", attributes={"y": {"unit": "rad"}})
    gain_deps = patch_model_description(gain, outdir / "GainDeps.fmu",
                                        dependencies={"out1": ["in1"], "out2": []})
    # bounds for the master's parameter check: k in [0.5, 4.0], r >= -1.0; ival in [0, 3]
    ctrl_bounded = patch_model_description(ctrl, outdir / "ControllerBounded.fmu",
                                           attributes={"k": {"min": 0.5, "max": 4.0}, "r": {"min": -1.0}})
    integ_bounded = patch_model_description(integ_raw, outdir / "IntegratorBounded.fmu", dependencies=no_ft,
                                            attributes={"ival": {"min": 0, "max": 3}, "x0": {"max": 10.0}})
    return MasterFMUs(integ_raw=integ_raw, integ=integ, ctrl=ctrl, gain=gain, gain_deps=gain_deps,
                      integ_state=integ_state, ctrl_state=ctrl_state, integ_rad=integ_rad,
                      ctrl_m=ctrl_m, ctrl_rad=ctrl_rad, ctrl_bounded=ctrl_bounded, integ_bounded=integ_bounded)


try:
    import pytest

    @pytest.fixture(scope="session")
    def master_fmus(tmp_path_factory):
        """Session fixture: the test FMUs, built once (import it into a test module to use it)."""
        return build_all(tmp_path_factory.mktemp("master_fmus"))
except ImportError:  # pragma: no cover - usable without pytest (bench scripts)
    pass
