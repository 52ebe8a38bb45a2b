"""Generic fixed-step FMI 2.0 / FMI 3.0 co-simulation master on fmpy, along the lines of libcosim.

It knows nothing about the models it runs. A system may mix FMI 2.0 and FMI 3.0 FMUs, Co-Simulation and
Model Exchange: each instance is driven through its version's calls (:mod:`fmikit.binding`), a Model
Exchange one integrated by the master between communication points with fmpy's CVode or Euler
(:mod:`~fmikit.master.model_exchange`), and an FMI 3.0 variable is named by its FMI 2.0 type (a Float64 is
a Real). An FMU that asks to end the simulation ends it there (the rows so far, :attr:`Result.note`).
``python -m fmikit.master`` runs FMUs from the command line. Its parts:

* :mod:`~fmikit.master.system`: a :class:`System` is a set of FMU instances, connections
  output -> input by variable name, and parameter/start values, checked when it is built;
  the dependency graph of the output->input feedthrough declared in ModelStructure.
* :mod:`~fmikit.master.parameters`: the one parameter model ``{instance: {name: value}}``, checked
  against type, causality, variability and the model description's min/max before anything runs.
* :mod:`~fmikit.master.algorithm`: one algorithm object per ordering (``"dependencies"``,
  ``"jacobi"``): the buffer layout and the transfer plan of a communication point.
* :mod:`~fmikit.master.execution`: a :class:`Simulation` runs a System with a fixed macro step ``h``
  from ``start_time`` to ``stop_time`` (time kept as a step count, ``t = t0 + n*h``): lifecycle,
  status handling, the step loop, snapshots.
* :mod:`~fmikit.master.model_exchange`: Model Exchange instances (:class:`CVode`, :class:`Euler`, the
  event protocol).
* :mod:`~fmikit.master.observers`: recording (:class:`TimeSeriesObserver` -> :class:`Result`, CSV,
  decimation) and the step hook; any number of observers per Simulation.
* :mod:`fmikit.binding` (the toolkit's one FMU binding): FMI 2.0 and FMI 3.0 instances behind one
  interface, fmpy slaves, raw ctypes pointers, typed value access, the FMU logger callbacks, the
  extraction cache.
* :mod:`~fmikit.master.errors`: :class:`ConfigurationError` (before running), :class:`SimulationError`
  (an FMU failed; carries the rows so far).

Orderings and the timing contract are in docs/ARCHITECTURE.md ("Timing contract"). Connections,
recordings and parameter/start values of every FMI 2.0 type are supported; the variables that are not
Real have their own buffers and transfers (:class:`~fmikit.master.algorithm.DiscreteLayout`), so Real
connections cost the same with or without them.

Example::

    from fmikit.master import System, Simulation
    system = System({"plant": "Plant.fmu", "ctrl": "Controller.fmu"},
                    [("plant.y", "ctrl.y"), ("ctrl.u", "plant.u")],
                    parameters={"ctrl": {"k": 2.0}})
    result = Simulation(system, step=1e-3, stop_time=10.0, record=["plant.y", "ctrl.u"]).run()
    result["plant.y"], result.to_csv("out.csv")

Campaigns (many runs of one system): build the :class:`System` once and run as many
:class:`Simulation` objects on it as needed, each with its own values::

    system = System(fmus, connections, parameters=base)        # reads every model description once
    for draw in draws:                                          # draw = {inst: {name: value}}
        sim = Simulation(system, step, stop_time, parameters=draw, record=names, record_every=10)
        result = sim.run()                                      # instantiates, runs, frees

``parameters=`` overrides or adds to the system's values for that run only and is checked exactly
like them (a ConfigurationError names instance, variable, value and range before any FMU is
instantiated). A System holds no FMU instance and can be reused sequentially by any number of
Simulations; each FMU file is extracted once per process (keyed by path, size and modification time)
and every instance loads it from there, so a worker process pays the extraction once. The folders are
removed at process exit (:func:`release_extractions` removes unused ones earlier). Several Simulations
may be alive at once in one process (their logs are routed apart); their FMUs must allow that
(``canBeInstantiatedOnlyOncePerProcess="false"``).
"""
from .. import binding  # noqa: F401 - fmikit.master.binding: the toolkit's one binding, as before
from ..binding import FREE_AFTER_FATAL, release_extractions
from .errors import ConfigurationError, SimulationError
from .execution import Simulation, Snapshot, simulate
from .model_exchange import CVode, Euler, Event
from .observers import Observation, Observer, Result, StepHook, TimeSeriesObserver
from .parameters import parse_assignment
from .system import System

__all__ = [
    "ConfigurationError",
    "SimulationError",
    "System",
    "Simulation",
    "Result",
    "Snapshot",
    "Observer",
    "Observation",
    "TimeSeriesObserver",
    "StepHook",
    "simulate",
    "CVode",
    "Euler",
    "Event",
    "parse_assignment",
    "release_extractions",
    "FREE_AFTER_FATAL",
]

