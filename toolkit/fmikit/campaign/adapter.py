"""The one place the campaign engine calls the master (fmikit.master's public surface).

One ``System`` per worker process and set of FMUs is reused by every run of that worker, each run a
``Simulation`` with its own ``parameters={instance: {name: value}}``; the master extracts each FMU once
per process, so a worker extracts (and loads) an FMU once, not once a run.
"""
from __future__ import annotations

import os

from fmikit.master import ConfigurationError, Result, Simulation, SimulationError, System

__all__ = ["simulate", "ConfigurationError", "SimulationError", "Result"]

#: (FMU paths with their mtime and size, connections) -> System, one per worker process
_SYSTEMS: dict = {}


def _system(fmus, connections):
    key = (tuple((inst, str(p), *_stamp(p)) for inst, p in fmus.items()), tuple(tuple(c) for c in connections))
    system = _SYSTEMS.get(key)
    if system is None:
        system = _SYSTEMS[key] = System(fmus, connections)
    return system


def _stamp(path):
    """(mtime, size) of a file: a System is made again when an FMU file changes under the same path."""
    st = os.stat(path)
    return st.st_mtime_ns, st.st_size


def simulate(fmus, connections, parameters, step, stop_time, start_time=0.0, ordering="dependencies",
             record=None, record_every=1, step_hook=None) -> Result:
    """Run one simulation of the FMUs ``fmus`` ({instance: path}) with ``parameters`` {instance: {name: value}}."""
    sim = Simulation(_system(fmus, connections), step, stop_time, start_time=start_time, ordering=ordering,
                     record=record, record_every=record_every, step_hook=step_hook, parameters=parameters)
    return sim.run()
