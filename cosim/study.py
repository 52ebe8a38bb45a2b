"""The paper's study on the generic master (fmikit.master knows nothing of robots; this module does).

System (docs/ARCHITECTURE.md, "Ports"): three FMU instances

* ``plant``      RobotArmPlant        inputs tau1, tau2; outputs q1, q2, dq1, dq2
* ``reference``  ReferenceTrajectory  outputs qd1, qd2, dqd1, dqd2, ddqd1, ddqd2
* ``controller`` one of ProposedANFTSMC, ANFTSMC16, FNTSMC17, SFSMC21

connected plant.q*/dq* -> controller, reference.* -> controller, controller.tau* -> plant.

Recorded columns (short names, no instance prefix): time, q1, q2, dq1, dq2, qd1, qd2, dqd1, dqd2,
ddqd1, ddqd2, tau1, tau2 and every other output of the controller (sliding variables, adaptive
estimates). In the Jacobi ordering tau1, tau2 are the torque as transferred to the plant.

Plant substeps: the plant's ``max_step`` is left at its default 1e-4 s, so a macro step h is integrated
with ceil(h / 1e-4) RK4 substeps (one substep of h for h <= 1e-4 s, i.e. max_step = min(h, 1e-4) in
effect). ``cosim.direct.simulate`` uses the same default, so the two loops are comparable bit for bit.

Default step 5e-5 s (docs/DECISIONS.md, "Calibration": at 1e-4 s ANFTSMC [16]'s adjustment time misses
the 5% band; at 5e-5 s all four controllers are within their bands).
"""
from __future__ import annotations

import logging
import time as _time
from pathlib import Path

import numpy as np

from cosim import metrics as M
from cosim import project_dir
from fmikit.master import ConfigurationError, Result, Simulation, SimulationError, System

FMU_DIR = project_dir() / "fmus"

#: study key -> controller FMU (model identifier)
CONTROLLER_FMUS = {"proposed": "ProposedANFTSMC", "anftsmc16": "ANFTSMC16",
                   "fntsmc17": "FNTSMC17", "sfsmc21": "SFSMC21"}
PLANT_FMU = "RobotArmPlant"
REFERENCE_FMU = "ReferenceTrajectory"
LABELS = {"proposed": "Proposed ANFTSMC", "anftsmc16": "ANFTSMC [16]",
          "fntsmc17": "FNTSMC [17]", "sfsmc21": "SFSMC [21]"}

DEFAULT_STEP = 5e-5
STOP_TIME = 10.0
ALGORITHMS = ("dependencies", "jacobi")
#: chattering is evaluated on t >= this (after the initial transient, docs/DECISIONS.md)
CHATTERING_FROM = 2.0

STATE = ("q1", "q2", "dq1", "dq2")
REFERENCE = ("qd1", "qd2", "dqd1", "dqd2", "ddqd1", "ddqd2")
TORQUE = ("tau1", "tau2")

#: Table 3 of the paper: key -> {"iae": [j1, j2], "isv": [..], "t_adj": [..]}
TABLE3 = {
    "proposed": {"iae": [0.2262, 0.1470], "isv": [0.9257, 0.2091], "t_adj": [1.113, 1.042]},
    "anftsmc16": {"iae": [0.4222, 0.2317], "isv": [1.8680, 0.3547], "t_adj": [1.895, 1.593]},
    "fntsmc17": {"iae": [0.5221, 0.3020], "isv": [0.8396, 0.2865], "t_adj": [2.025, 1.744]},
    "sfsmc21": {"iae": [0.2702, 0.1563], "isv": [0.3657, 0.4579], "t_adj": [1.362, 1.237]},
}
#: acceptance bands (relative) for IAE and adjustment time
TOLERANCE = {"proposed": 0.12, "anftsmc16": 0.05, "fntsmc17": 0.05, "sfsmc21": 0.05}


class StudyError(Exception):
    """A run failed (configuration or FMU error). Picklable: message plus ``csv`` (partial results or None)."""

    def __init__(self, message, csv=None):
        super().__init__(message)
        self.csv = csv

    def __reduce__(self):
        return (StudyError, (str(self), self.csv))


# ----------------------------------------------------------------------------------------------------------
# System
# ----------------------------------------------------------------------------------------------------------

def fmu_paths(key, fmu_dir=FMU_DIR, plant_fmu=None, reference_fmu=None, controller_fmu=None):
    """{"plant": path, "reference": path, "controller": path} for controller ``key``."""
    if key not in CONTROLLER_FMUS:
        raise ConfigurationError(f"unknown controller {key!r}; known: {', '.join(CONTROLLER_FMUS)}")
    d = Path(fmu_dir)
    return {"plant": Path(plant_fmu) if plant_fmu else d / f"{PLANT_FMU}.fmu",
            "reference": Path(reference_fmu) if reference_fmu else d / f"{REFERENCE_FMU}.fmu",
            "controller": Path(controller_fmu) if controller_fmu else d / f"{CONTROLLER_FMUS[key]}.fmu"}


CONNECTIONS = ([(f"plant.{v}", f"controller.{v}") for v in STATE]
               + [(f"reference.{v}", f"controller.{v}") for v in REFERENCE]
               + [(f"controller.{v}", f"plant.{v}") for v in TORQUE])


def make_system(paths, parameters=None):
    """The checked master System of the paper loop; parameters: {inst: {name: value}} (inst = plant,
    reference or controller), checked by the master against the FMUs' model descriptions."""
    return System({"plant": paths["plant"], "reference": paths["reference"], "controller": paths["controller"]},
                  CONNECTIONS, parameters)


def record_names(system):
    """Master record list: plant state, reference, then every Real output of the controller (tau first)."""
    md = system.model_descriptions["controller"]
    extra = [v.name for v in md.modelVariables
             if v.causality == "output" and v.type == "Real" and v.name not in TORQUE]
    return ([f"plant.{v}" for v in STATE] + [f"reference.{v}" for v in REFERENCE]
            + [f"controller.{v}" for v in TORQUE] + [f"controller.{v}" for v in extra])


def short(result: Result) -> Result:
    """Same rows with the instance prefix dropped from the column names (q1, qd1, tau1, s1, ...)."""
    return Result(result.time, result.data, [n.split(".", 1)[1] for n in result.names])


# ----------------------------------------------------------------------------------------------------------
# Metrics
# ----------------------------------------------------------------------------------------------------------

def study_metrics(data, chattering_from=CHATTERING_FROM):
    """Per-joint metrics of one run: {"iae": [j1, j2], "isv": .., "t_adj": .., "peak_torque": ..,
    "chattering": .., "max_late_error": .., "chattering_window": [t0, T]}.

    chattering: rms of the torque content above 20 Hz outside 95-105 Hz on t >= ``chattering_from``
    (the whole run if it is shorter). max_late_error: max |e| over the last second (or last 10%).
    """
    t = np.asarray(data["time"])
    T = float(t[-1])
    w0 = chattering_from if T > chattering_from + 0.5 else float(t[0])
    win = t >= w0 - 1e-12
    late = t >= T - min(1.0, 0.1 * (T - t[0]))
    out = {k: [] for k in ("iae", "isv", "t_adj", "peak_torque", "chattering", "max_late_error")}
    for j in (1, 2):
        e = data[f"q{j}"] - data[f"qd{j}"]
        tau = data[f"tau{j}"]
        out["iae"].append(M.iae(t, e))
        out["isv"].append(M.isv(t, tau))
        out["t_adj"].append(M.adjustment_time(t, e))
        out["peak_torque"].append(M.peak(tau))
        out["chattering"].append(M.chattering(t[win], tau[win]))
        out["max_late_error"].append(float(np.max(np.abs(e[late]))))
    out["chattering_window"] = [w0, T]
    return out


# ----------------------------------------------------------------------------------------------------------
# Runs
# ----------------------------------------------------------------------------------------------------------

class _FmuMessages(logging.Handler):
    """Collects the FMUs' warning/error log messages of a run (to name the cause in a one-line error)."""

    def __init__(self):
        super().__init__(level=logging.WARNING)
        self.messages = []

    def emit(self, record):
        try:
            self.messages.append(" ".join(record.getMessage().split()))
        except Exception:  # noqa: BLE001
            pass


def csv_rows(result: Result, every: int) -> Result:
    """Every ``every``-th row (and always the last one)."""
    if every <= 1 or len(result) == 0:
        return result
    idx = np.arange(0, len(result), every)
    if idx[-1] != len(result) - 1:
        idx = np.append(idx, len(result) - 1)
    return Result(result.time[idx], result.data[idx], result.names)


def run_controller(key, step=DEFAULT_STEP, stop_time=STOP_TIME, algorithm="dependencies", out_dir=None,
                   fmu_dir=FMU_DIR, plant_fmu=None, reference_fmu=None, controller_fmu=None,
                   parameters=None, csv_step=1e-3, chattering_from=CHATTERING_FROM):
    """Run the paper loop through the FMUs for controller ``key``.

    parameters: {inst: {name: value}} for the instances plant, reference, controller.
    Returns {"key", "step", "stop_time", "algorithm", "data": {column: array} (every step), "metrics",
    "csv": path or None, "elapsed": s}. With ``out_dir`` the rows are written to ``<out_dir>/<key>.csv``
    (master's Result.to_csv; every ``csv_step`` seconds, 0: every step). Raises :class:`StudyError`
    with a one-line message; after an FMU error the rows recorded so far (every step) are written to the
    CSV first and the message says where.
    """
    if algorithm not in ALGORITHMS:
        raise StudyError(f"algorithm must be one of {', '.join(ALGORITHMS)}, got {algorithm!r}")
    csv = Path(out_dir) / f"{key}.csv" if out_dir is not None else None
    fmu_log = logging.getLogger("fmikit.master.fmu")
    handler = _FmuMessages()
    fmu_log.addHandler(handler)
    t0 = _time.perf_counter()
    try:
        try:
            paths = fmu_paths(key, fmu_dir, plant_fmu, reference_fmu, controller_fmu)
            system = make_system(paths, parameters)
            sim = Simulation(system, step, stop_time, ordering=algorithm, record=record_names(system))
        except ConfigurationError as e:
            raise StudyError(f"{key}: {_one_line(e)}") from e
        try:
            result = short(sim.run())
        except SimulationError as e:
            msg = f"{key}: {_one_line(e)}"
            # the FMU's own log messages, unless the master already quotes them
            cause = [m for m in handler.messages[-3:] if m.split(": ", 1)[-1] not in msg]
            if cause:
                msg += f" ({'; '.join(cause)})"
            part = e.result
            if csv is not None and part is not None and len(part):
                csv.parent.mkdir(parents=True, exist_ok=True)
                short(part).to_csv(csv)
                msg += f"; the {len(part)} rows recorded up to t={part.time[-1]:.6g} s are in {csv}"
                raise StudyError(msg, csv=str(csv)) from e
            raise StudyError(msg) from e
    finally:
        fmu_log.removeHandler(handler)
    elapsed = _time.perf_counter() - t0
    if csv is not None:
        csv.parent.mkdir(parents=True, exist_ok=True)
        every = max(1, int(round(csv_step / step))) if csv_step else 1
        csv_rows(result, every).to_csv(csv)
    data = {"time": result.time.copy(), **{n: result[n].copy() for n in result.names}}
    return {"key": key, "step": step, "stop_time": stop_time, "algorithm": algorithm, "data": data,
            "metrics": study_metrics(data, chattering_from), "csv": str(csv) if csv else None,
            "elapsed": elapsed}


def _one_line(e):
    return " ".join(str(e).split())


# ----------------------------------------------------------------------------------------------------------
# Comparison with the paper
# ----------------------------------------------------------------------------------------------------------

def rel(ours, paper):
    return ours / paper - 1.0


def comparison_table(metrics_by_key):
    """Markdown table: IAE, ISV, t_adj per joint (ours, paper, relative difference)."""
    lines = ["| controller | metric | joint 1 ours | joint 1 paper | diff | joint 2 ours | joint 2 paper | diff |"
             " band |",
             "|---|---|---|---|---|---|---|---|---|"]
    for key, m in metrics_by_key.items():
        p = TABLE3[key]
        for name, label in (("iae", "IAE [rad.s]"), ("isv", "ISV [N²m²s]"), ("t_adj", "t_adj [s]")):
            cells = []
            for j in range(2):
                o, r = m[name][j], p[name][j]
                fmt = "{:.4g}" if name == "isv" else "{:.4f}"
                # ISV: a ratio of ~1e4-1e8 says nothing more than "not comparable" (README, "The study")
                diff = f"×{o / r:.3g}" if name == "isv" and r else f"{100 * rel(o, r):+.1f}%"
                cells += [fmt.format(o), f"{r:.4f}", diff]
            if name == "isv":
                band = "not comparable"
            else:
                ok = all(abs(rel(m[name][j], p[name][j])) <= TOLERANCE[key] for j in range(2))
                band = f"{'within' if ok else 'OUTSIDE'} ±{100 * TOLERANCE[key]:.0f}%"
            lines.append(f"| {LABELS[key]} | {label} | " + " | ".join(cells) + f" | {band} |")
    return "\n".join(lines)


#: Section 4.2 claims: (metric, other controller) -> per joint saving of the proposed, in %
CLAIMS = {("t_adj", "anftsmc16"): (41.27, 34.59), ("t_adj", "fntsmc17"): (45.04, 40.25),
          ("iae", "sfsmc21"): (16.28, 5.95)}


def savings_table(metrics_by_key):
    """The Section 4.2 savings of the proposed controller: ours vs the paper's (needs 'proposed')."""
    if "proposed" not in metrics_by_key:
        return ""
    lines = ["| claim (Section 4.2) | joint 1 ours | joint 1 paper | joint 2 ours | joint 2 paper |",
             "|---|---|---|---|---|"]
    prop = metrics_by_key["proposed"]
    for (metric, other), paper in CLAIMS.items():
        if other not in metrics_by_key:
            continue
        what = "convergence time saved" if metric == "t_adj" else "IAE reduced"
        cells = []
        for j in range(2):
            ours = 100.0 * (1.0 - prop[metric][j] / metrics_by_key[other][metric][j])
            cells += [f"{ours:.2f}%", f"{paper[j]:.2f}%"]
        lines.append(f"| {what} vs {LABELS[other]} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def rankings(metrics_by_key):
    """Ranking lines by IAE and by t_adj per joint, ours vs the paper's."""
    keys = list(metrics_by_key)
    lines = []
    for name in ("iae", "t_adj"):
        for j in range(2):
            ours = sorted(keys, key=lambda k: metrics_by_key[k][name][j])
            paper = sorted(keys, key=lambda k: TABLE3[k][name][j])
            same = "same" if ours == paper else "DIFFERENT"
            lines.append(f"ranking by {name} joint {j + 1}: ours {' < '.join(ours)}; "
                         f"paper {' < '.join(paper)} ({same})")
    return "\n".join(lines)
