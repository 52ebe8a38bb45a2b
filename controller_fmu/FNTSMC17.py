"""FMU entry point: the FNTSMC of reference [17] (Eq. 52).

Built by `python cosim/build.py`. The class is a thin adapter defined in
armcore/fmi.py; the bundled model core is loaded under a module name unique to
this FMU, so that any set of these FMUs can share one Python process.
"""
import importlib.util as _util
import os as _os
import sys as _sys

_name = __name__ + "_armcore"
if _name not in _sys.modules:
    _spec = _util.spec_from_file_location(
        _name, _os.path.join(_os.path.dirname(_os.path.abspath(__file__)), "armcore", "__init__.py"))
    _sys.modules[_name] = _util.module_from_spec(_spec)
    _spec.loader.exec_module(_sys.modules[_name])
_fmi = __import__(_name + ".fmi", fromlist=["fmi"])


class FNTSMC17(_fmi.ControllerSlave):
    """The FNTSMC of reference [17] (Eq. 52)."""
    KEY = "fntsmc17"

    # pythonfmu 0.7.0 finds the slave class of a second instance in a process only
    # when the entry script's class defines __init__ itself (measured): keep it.
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
