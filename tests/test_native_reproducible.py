"""A native FMU's bytes do not depend on where or when it was built: the same spec built twice, into two
folders (each build compiles in temporary folders of its own, each with an empty binary cache: both
compile every platform), gives the same bytes on every platform."""
import os
import subprocess
import sys
import zipfile

import pytest

ROOT = __import__("pathlib").Path(__file__).resolve().parent.parent


def _build(out):
    cache = out.parent / f"{out.name}-cache"
    r = subprocess.run([sys.executable, "-m", "fmikit.build", "examples.dc_motor.pi_speed:SPEC", "--native",
                        "--platforms", "all", "--out", str(out)], cwd=ROOT, capture_output=True, text=True,
                       timeout=900, env=dict(os.environ, FMIKIT_CACHE_DIR=str(cache)))
    assert r.returncode == 0, r.stderr
    assert len(list((cache / "runtime").iterdir())) == 4          # compiled here, one binary a platform
    return out / "PISpeedController.fmu"


@pytest.mark.links_win64
def test_native_fmu_built_twice_is_byte_identical(tmp_path):
    a, b = _build(tmp_path / "first"), _build(tmp_path / "second")
    with zipfile.ZipFile(a) as za, zipfile.ZipFile(b) as zb:
        names = za.namelist()
        assert names == zb.namelist()
        binaries = [n for n in names if n.startswith("binaries/")]
        assert {n.split("/")[1] for n in binaries} == {"linux64", "win64", "aarch64-linux", "darwin64"}
        differing = [n for n in names if za.read(n) != zb.read(n)]
    assert differing == []
    assert a.read_bytes() == b.read_bytes()
