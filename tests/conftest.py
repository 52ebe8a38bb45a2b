"""Shared fixtures: the six product FMUs, built once per session if stale."""
import shutil
import tempfile
from pathlib import Path

import pytest

# Import the installed pythonfmu before any FMU runs in this process: every pythonfmu FMU prepends its
# resources folder (which bundles a copy of pythonfmu without the binaries) to sys.path, and a builder
# imported from such a copy writes FMUs without binaries.
import pythonfmu.builder  # noqa: F401,E402

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def fmus():
    """Model identifier -> path of the built FMU in fmus/ (rebuilt when stale)."""
    from cosim import build
    paths = build.build(quiet=True)
    return {p.stem: p for p in paths}


@pytest.fixture
def extract_dir():
    """Extract FMUs into temporary folders that are removed afterwards."""
    made = []

    def _extract(fmu):
        from fmpy import extract
        d = tempfile.mkdtemp(prefix="fmutest_")
        made.append(d)
        extract(str(fmu), d)
        return d

    yield _extract
    for d in made:
        shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def native_fmus():
    """Model identifier -> path of the native FMU in fmus/native/ (rebuilt when stale)."""
    from cosim import native_build
    paths = native_build.build(quiet=True)
    return {p.stem: p for p in paths}
