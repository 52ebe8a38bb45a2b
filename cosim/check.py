"""Compliance report of the arm's FMUs at ``strict`` (``python cosim/check.py [FMU ...] [--level ...]``;
default: the six FMUs in fmus/).

The checks are the toolkit's (:mod:`fmikit.check`, which checks any FMU); this is their run over the study's
FMUs. Exit code 0 only when every FMU passes every check. ``--json FILE`` also writes the report as JSON.
"""
import sys

from cosim.build import FMU_DIR, SPECS
from fmikit.check import STRICT
from fmikit.check import main as check_main


def main(argv=None):
    """The project's own FMUs are judged at ``strict`` (fmikit's house rules too) unless ``--level`` says."""
    return check_main(argv, default_fmus=[FMU_DIR / f"{name}.fmu" for name in SPECS], prog="cosim/check.py",
                      default_level=STRICT)


if __name__ == "__main__":
    sys.exit(main())
