"""The Python FMU binaries of every platform built (fmikit/pyfmu/binary.py): their exported fmi2* symbols
(parsed with lief), their architecture, and the win64 binary under Wine. Their byte-reproducibility (compiled
anew in another folder, the FMU's bytes equal) is tests/test_fmus.py::test_build_is_reproducible."""
import os
import re
import subprocess
import zipfile
from pathlib import Path

import lief
import pytest

from conftest import WIN64_TARGET, fmi_headers, wine, wine_env, zig_cc
from fmikit.pyfmu import PLATFORMS, host_platform

HERE = Path(__file__).resolve().parent

#: every function of fmi2Functions.h: the common, Co-Simulation and Model Exchange functions (FMI 2.0.x,
#: sections 2.1, 3.2 and 4.2); the binary serves both interfaces (an FMU without Model Exchange refuses
#: fmi2Instantiate(fmi2ModelExchange))
FMI2_API = set(re.findall(r"#define (fmi2\w+)\s+fmi2FullName", (Path(fmi_headers()) / "fmi2Functions.h").read_text()))
assert len(FMI2_API) == 44, sorted(FMI2_API)
#: symbols the Mach-O linker itself exports from every dylib
MACHO_LINKER_SYMBOLS = {"___dso_handle", "__mh_dylib_header"}


def fmu_binaries(fmu):
    with zipfile.ZipFile(fmu) as z:
        return {n.split("/")[1]: z.read(n) for n in z.namelist() if n.startswith("binaries/") and not n.endswith("/")}


@pytest.fixture(scope="module")
def binaries(fmus):
    b = fmu_binaries(fmus["RobotArmPlant"])
    # a failed cross build is a build error, never an FMU without that platform
    assert set(b) == set(PLATFORMS), sorted(b)
    return b


def _parse(data, tmp_path, name):
    p = tmp_path / name
    p.write_bytes(data)
    return lief, p


@pytest.mark.parametrize("platform_folder", sorted(PLATFORMS))
def test_exports_exactly_the_fmi2_api(binaries, tmp_path, platform_folder):
    lief, path = _parse(binaries[platform_folder], tmp_path, "bin")
    if platform_folder == "darwin64":
        fat = lief.MachO.parse(str(path))
        archs = {fat.at(i).header.cpu_type for i in range(fat.size)}
        assert archs == {lief.MachO.Header.CPU_TYPE.X86_64, lief.MachO.Header.CPU_TYPE.ARM64}
        for i in range(fat.size):
            names = {f.name for f in fat.at(i).exported_functions}
            assert names - MACHO_LINKER_SYMBOLS == {"_" + n for n in FMI2_API}, names
        return
    binary = lief.parse(str(path))
    names = {f.name for f in binary.exported_functions}
    assert names == FMI2_API, sorted(names ^ FMI2_API)
    if platform_folder == "win64":
        assert binary.header.machine == lief.PE.Header.MACHINE_TYPES.AMD64
    else:
        expected = {"linux64": lief.ELF.ARCH.X86_64, "aarch64-linux": lief.ELF.ARCH.AARCH64}[platform_folder]
        assert binary.header.machine_type == expected
        # no dependency on libpython (it is found and loaded at run time)
        assert not [lib for lib in binary.libraries if "python" in lib], binary.libraries


def test_no_pythonfmu_export_library_in_the_fmus(fmus):
    for fmu in fmus.values():
        with zipfile.ZipFile(fmu) as z:
            assert not [n for n in z.namelist() if "pythonfmu-export" in n], fmu


@pytest.mark.interop
def test_win64_binary_under_wine_answers_and_fails_instantiate_cleanly(fmus, tmp_path):
    wine_exe = wine()
    exe = tmp_path / "fmi2_probe_win.exe"
    subprocess.run(zig_cc(WIN64_TARGET) + [f"-I{fmi_headers()}", "-o", str(exe),
                   str(HERE / "c_host" / "fmi2_probe_win.c")], check=True, capture_output=True,
                   text=True, cwd=str(tmp_path))
    d = tmp_path / "fmu"
    with zipfile.ZipFile(fmus["RobotArmPlant"]) as z:
        z.extractall(d)
    from fmpy import read_model_description
    guid = read_model_description(str(fmus["RobotArmPlant"])).guid
    dll = "Z:" + str(d / "binaries" / "win64" / "RobotArmPlant.dll").replace("/", "\\")
    env = wine_env({"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/bin:/bin"})
    results = {}
    for label, uri in (("file:///Z:/", "file:///Z:" + str(d / "resources")),
                       ("file:/Z:/", "file:/Z:" + str(d / "resources"))):
        p = subprocess.run([wine_exe, str(exe), dll, guid, uri], env=env, capture_output=True, text=True,
                           timeout=300)
        assert p.returncode == 0, (label, p.returncode, p.stdout, p.stderr)
        results[label] = p.stdout
    for label, out in results.items():
        assert "fmi2GetVersion=2.0" in out and "fmi2GetTypesPlatform=default" in out, out
        assert "fmi2Instantiate=NULL" in out, out
        # the URI was understood (the folder and the model were found): the failure is the missing Python
        assert "no usable Python runtime" in out and "FMIKIT_PYTHON: not set" in out, (label, out)
    p = subprocess.run([wine_exe, str(exe), dll, guid, "http://example.org/x"], env=env, capture_output=True,
                       text=True, timeout=300)
    assert "fmi2Instantiate=NULL" in p.stdout and "is not a file URI" in p.stdout, p.stdout


def test_host_only_build_carries_this_machines_binary_and_is_stale_for_all(fmus, tmp_path):
    """--platforms host: only this machine's folder (an FMU run here only); asked for all platforms
    later, the FMU is stale and rebuilt with the four; an unknown platform is refused."""
    from cosim import build
    from fmikit.builder import BuildError
    (path,) = build.build(["ReferenceTrajectory"], tmp_path, quiet=True, platforms="host")
    assert build.platforms_of(path) == {host_platform()}
    assert not build.is_stale("ReferenceTrajectory", tmp_path, "host")
    assert build.is_stale("ReferenceTrajectory", tmp_path, "all")
    build.build(["ReferenceTrajectory"], tmp_path, quiet=True)
    assert build.platforms_of(path) == set(PLATFORMS)
    assert path.read_bytes() == fmus["ReferenceTrajectory"].read_bytes()
    with pytest.raises(BuildError, match="platforms 'linux32'"):
        build.build(["ReferenceTrajectory"], tmp_path, platforms="linux32")
