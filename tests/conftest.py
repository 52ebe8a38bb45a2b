"""Shared fixtures: the six product FMUs, built once per session if stale."""
import shutil
import tempfile
from pathlib import Path

import pytest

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
