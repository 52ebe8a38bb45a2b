"""The one place the campaign engine calls the master (fmikit.master's public surface)."""
from __future__ import annotations

from fmikit.master import ConfigurationError, Result, Simulation, SimulationError, System

__all__ = ["simulate", "ConfigurationError", "SimulationError", "Result"]


def simulate(fmus, connections, parameters, step, stop_time, start_time=0.0, ordering="dependencies",
             record=None, record_every=1, step_hook=None, unzip_dirs=None) -> Result:
    """Run one simulation. ``parameters`` is {instance: {name: value}}; ``unzip_dirs`` {instance: folder}
    are FMUs the caller extracted once (reused by every run of a worker process)."""
    system = System(fmus, connections, parameters)
    sim = Simulation(system, step, stop_time, start_time=start_time, ordering=ordering, record=record,
                     record_every=record_every, step_hook=step_hook, unzip_dirs=unzip_dirs)
    return sim.run()
