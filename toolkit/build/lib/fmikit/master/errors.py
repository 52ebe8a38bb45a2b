"""The master's two exceptions and the names of FMI 2.0 status codes."""
from __future__ import annotations

#: fmi2Status values (FMI 2.0, fmi2FunctionTypes.h)
OK, WARNING, DISCARD, ERROR, FATAL, PENDING = range(6)
_STATUS_NAMES = ("fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending")


def status_name(status: int) -> str:
    return _STATUS_NAMES[status] if 0 <= status < len(_STATUS_NAMES) else f"illegal status {status}"


class ConfigurationError(ValueError):
    """The system or the experiment is inconsistent (detected before anything runs)."""


class SimulationError(RuntimeError):
    """An FMU returned fmi2Discard/fmi2Error/fmi2Fatal (or failed to instantiate).

    Attributes: ``instance``, ``function``, ``time``, ``status`` (int or None), ``result`` (the rows
    recorded before the failure, a :class:`~fmikit.master.observers.Result`).
    """

    def __init__(self, message, result=None, instance=None, function=None, time=None, status=None):
        super().__init__(message)
        self.result = result
        self.instance = instance
        self.function = function
        self.time = time
        self.status = status
