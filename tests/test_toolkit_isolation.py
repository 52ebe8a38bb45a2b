"""The toolkit imported alone pulls in no module of the arm or of the study (each module, fresh interpreter)."""
import json
import pkgutil
import subprocess
import sys

import pytest

import fmikit

FORBIDDEN = ("armcore", "plant_fmu", "reference_fmu", "controller_fmu", "cosim", "examples")
MODULES = ["fmikit"] + sorted(m.name for m in pkgutil.walk_packages(fmikit.__path__, "fmikit."))

_PROBE = """
import importlib, json, sys
importlib.import_module(sys.argv[1])
print(json.dumps(sorted(sys.modules)))
"""


def test_every_module_is_listed():
    assert {"fmikit.spec", "fmikit.slave", "fmikit.builder", "fmikit.modeldescription", "fmikit.check",
            "fmikit.conformance", "fmikit.build"} <= set(MODULES)
    assert any(m.startswith("fmikit.master") for m in MODULES)


@pytest.mark.parametrize("module", MODULES)
def test_importing_loads_no_module_of_the_arm_or_the_study(module, tmp_path):
    # from an empty folder: nothing of the source tree is importable through the working directory
    p = subprocess.run([sys.executable, "-c", _PROBE, module], cwd=tmp_path, capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    loaded = json.loads(p.stdout.strip().splitlines()[-1])
    assert module in loaded
    leaked = [m for m in loaded if m.partition(".")[0] in FORBIDDEN]
    assert not leaked, f"importing {module} loaded {leaked}"
