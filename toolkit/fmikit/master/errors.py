"""The master's two exceptions (and the FMI 2.0 status codes of :mod:`fmikit.binding`)."""
from __future__ import annotations

from ..binding import DISCARD, ERROR, FATAL, OK, PENDING, WARNING, status_name  # noqa: F401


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
