"""The paper's study on the toolkit: build of the arm's FMUs, the study, checks, SSP and cross-check files.

Default folders: in a source checkout, ``fmus/`` and ``results/`` of the checkout; when installed from a
wheel, ``fmus/`` and ``results/`` of the current working directory.
"""
from pathlib import Path

_ROOT = Path(__file__).resolve().parent.parent
#: the source checkout that holds this package, or None when it is installed from a wheel
SOURCE_TREE = _ROOT if (_ROOT / "pyproject.toml").is_file() and (_ROOT / "plant_fmu").is_dir() else None


def project_dir():
    """The folder the default ``fmus/`` and ``results/`` live in."""
    return SOURCE_TREE or Path.cwd()
