"""The one place the campaign engine calls the master (fmikit.master's public surface).

Two forms of that surface are supported, so that the master can change without touching the engine:
a master whose ``Simulation`` takes ``parameters=`` reuses one ``System`` per worker process for every run
and extracts each FMU once per process itself; otherwise a ``System`` is built per run and the worker's
extraction folders are passed as ``unzip_dirs=``. Either way an FMU is extracted, and its shared library
loaded, once per worker process.
"""
from __future__ import annotations

import inspect
import os

from fmikit.master import ConfigurationError, Result, Simulation, SimulationError, System

__all__ = ["simulate", "ConfigurationError", "SimulationError", "Result", "MASTER_REUSES_SYSTEM"]

#: the master runs many Simulations on one System with per-run parameters (and caches extractions)
MASTER_REUSES_SYSTEM = "parameters" in inspect.signature(Simulation).parameters

#: (FMU paths with their mtime and size, connections) -> System, one per worker process
_SYSTEMS: dict = {}


def _system(fmus, connections):
    key = (tuple((inst, str(p), os.stat(p).st_mtime_ns, os.stat(p).st_size) for inst, p in fmus.items()),
           tuple(tuple(c) for c in connections))
    system = _SYSTEMS.get(key)
    if system is None:
        system = _SYSTEMS[key] = System(fmus, connections)
    return system


def simulate(fmus, connections, parameters, step, stop_time, start_time=0.0, ordering="dependencies",
             record=None, record_every=1, step_hook=None, extracted=None) -> Result:
    """Run one simulation. ``parameters`` is {instance: {name: value}}; ``extracted(path) -> folder`` gives
    the worker's extraction of an FMU (used only with a master that does not cache extractions itself)."""
    if MASTER_REUSES_SYSTEM:
        sim = Simulation(_system(fmus, connections), step, stop_time, start_time=start_time, ordering=ordering,
                         record=record, record_every=record_every, step_hook=step_hook, parameters=parameters)
    else:
        system = System(fmus, connections, parameters)
        dirs = {inst: extracted(p) for inst, p in fmus.items()} if extracted else None
        sim = Simulation(system, step, stop_time, start_time=start_time, ordering=ordering, record=record,
                         record_every=record_every, step_hook=step_hook, unzip_dirs=dirs)
    return sim.run()
