"""Packaging as users get it: a wheel (not an editable install) builds the six FMUs from any folder,
byte-identical to the source checkout's build."""
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent



def test_wheel_install_builds_the_six_fmus_anywhere_identical_to_the_checkout(fmus, tmp_path):
    wheel_dir, target, out, elsewhere = (tmp_path / d for d in ("wheel", "site", "out", "elsewhere"))
    elsewhere.mkdir()
    # the study's wheel and the toolkit's (toolkit/), the study installed on top of the toolkit
    for project in (ROOT, ROOT / "toolkit"):
        subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps",
                        "-w", str(wheel_dir), str(project)], check=True, capture_output=True)
    wheels = sorted(wheel_dir.glob("*.whl"))
    names = set()
    for wheel in wheels:
        with zipfile.ZipFile(wheel) as z:
            names.update(z.namelist())
    for package in ("fmikit/builder.py", "fmikit/pyfmu/fmi2_python.c", "fmikit/pyfmu/pyfmu_types.h", "plant_fmu/RobotArmPlant.py", "reference_fmu/ReferenceTrajectory.py",
                    "controller_fmu/ProposedANFTSMC.py", "armcore/plant.py", "cosim/build.py"):
        assert package in names, package
    subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target), *map(str, wheels)],
                   check=True, capture_output=True)
    env = {"PYTHONPATH": str(target), "PATH": "/usr/bin:/bin", "HOME": str(tmp_path),
           # zig's cache of compiled C libraries (else rebuilt for the four targets under the fresh HOME) and
           # fmikit's of the FMU binaries (compiling them anew is tests/test_fmus.py::test_build_is_reproducible)
           "ZIG_GLOBAL_CACHE_DIR": str(Path.home() / ".cache" / "zig")}
    from fmikit.toolchain import cache_dir
    if cache_dir() is not None:
        env["FMIKIT_CACHE_DIR"] = str(cache_dir())
    where = subprocess.run([sys.executable, "-c", "import cosim, fmikit; print(cosim.__file__, fmikit.__file__)"],
                           env=env, cwd=elsewhere, capture_output=True, text=True, check=True).stdout
    assert str(target) in where and str(ROOT) not in where, where
    script = target / "bin" / "fmi-arm-build"
    r = subprocess.run([sys.executable, str(script), "--out", str(out)], env=env, cwd=elsewhere,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    built = sorted(p.name for p in out.glob("*.fmu"))
    assert built == sorted(f"{name}.fmu" for name in fmus)
    for name, path in fmus.items():
        assert (out / f"{name}.fmu").read_bytes() == path.read_bytes(), name
    assert not (elsewhere / "fmus").exists() and not list(target.glob("fmus"))
