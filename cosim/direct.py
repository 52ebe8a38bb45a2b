"""The paper's closed loop with the model core called directly (no FMI).

Reproduces the two master orderings of docs/ARCHITECTURE.md ("Timing
contract") exactly:

* ``"dependencies"``: at each point t: ref = Reference.evaluate(t);
  tau = torque(plant state, ref); record; controller.advance(h);
  plant.step(t, h, tau).
* ``"jacobi"``: the values at t0 are propagated in dependency order
  (tau0 = torque(x0, ref0)). Then each step: the controller evaluates its law
  at the inputs set at the last transfer and advances its estimates; the
  plant steps with the torque input set at the last transfer; the outputs are
  read (ref(t+h), plant state, and the controller's torque evaluated at its
  still stale inputs with the new estimates); then all inputs are set.
  The recorded tau1, tau2 are the torque as transferred (the plant's input
  over the next step); the recorded diagnostics are the controller's outputs
  after the transfer, i.e. its law at the new inputs (fmikit/master.py reads
  unconnected outputs after the transfer). Estimates are the controller state.

Rows are recorded at n = 0, k, 2k, ... (<= N), t = start + n step, with the
values as they are after the transfer at that point.
"""

import numpy as np

from armcore.controllers.catalog import CONTROLLERS
from armcore.plant import Plant
from armcore.reference import Reference

SIGNALS = ("time", "q1", "q2", "dq1", "dq2", "qd1", "qd2", "dqd1", "dqd2",
           "ddqd1", "ddqd2", "tau1", "tau2")

ORDERINGS = ("dependencies", "jacobi")


def make_controller(controller_key, controller_params=None):
    """Controller instance from its key; ``nominal.<name>`` keys go to the nominal model."""
    try:
        cls = CONTROLLERS[controller_key]
    except KeyError:
        raise ValueError(f"unknown controller {controller_key!r}; known: {', '.join(CONTROLLERS)}") from None
    gains, nominal = {}, {}
    for key, value in (controller_params or {}).items():
        if key.startswith("nominal."):
            nominal[key[len("nominal."):]] = value
        else:
            gains[key] = value
    return cls(nominal=nominal, **gains)


def column_names(controller):
    return (SIGNALS + tuple(d[0] for d in controller.DIAGNOSTICS)
            + tuple(s[0] for s in controller.STATES))


def number_of_steps(start_time, stop_time, step):
    n = int(round((stop_time - start_time) / step))
    if n < 0 or abs(start_time + n * step - stop_time) > 1e-9 * max(1.0, abs(stop_time)):
        raise ValueError(f"stop_time - start_time = {stop_time - start_time!r} s is not a "
                         f"non-negative multiple of step = {step!r} s")
    return n


def simulate(controller_key, step=1e-4, stop_time=10.0, start_time=0.0, ordering="dependencies",
             plant_params=None, controller_params=None, reference_params=None, record_every=1):
    """Run the closed loop; return a dict name -> numpy array (see ``column_names``)."""
    if ordering not in ORDERINGS:
        raise ValueError(f"ordering = {ordering!r}; allowed: {', '.join(ORDERINGS)}")
    if not step > 0.0:
        raise ValueError(f"step = {step!r} s must be > 0")
    k = int(record_every)
    if k < 1:
        raise ValueError(f"record_every = {record_every!r} must be an integer >= 1")
    n_steps = number_of_steps(start_time, stop_time, step)
    plant = Plant(**(plant_params or {}))
    ref = Reference(**(reference_params or {}))
    ctrl = make_controller(controller_key, controller_params)
    names = column_names(ctrl)

    evaluate = ref.evaluate
    torque = ctrl.torque
    advance = ctrl.advance
    pstep = plant.step
    diag = ctrl.diag
    est = ctrl.estimates
    rows = []
    append = rows.append
    h = step
    t0 = start_time

    if ordering == "dependencies":
        for n in range(n_steps + 1):
            t = t0 + n * h
            r = evaluate(t)
            q1, q2, dq1, dq2 = plant.q1, plant.q2, plant.dq1, plant.dq2
            tau1, tau2 = torque(q1, q2, dq1, dq2, *r)
            if n % k == 0:
                append((t, q1, q2, dq1, dq2, *r, tau1, tau2, *diag, *est))
            if n == n_steps:
                break
            advance(h)
            pstep(t, h, tau1, tau2)
    else:
        # initialisation in dependency order
        r = evaluate(t0)
        x = (plant.q1, plant.q2, plant.dq1, plant.dq2)
        tau1, tau2 = torque(*x, *r)
        append((t0, *x, *r, tau1, tau2, *diag, *est))
        for n in range(n_steps):
            t = t0 + n * h
            # controller doStep: its law was last evaluated at its current inputs (x, r)
            # (at the end of the previous transfer), so only the estimates advance
            advance(h)
            # plant doStep with the torque input set at the last transfer
            pstep(t, h, tau1, tau2)
            # read all outputs: the controller's torque at its stale inputs, new estimates
            t_new = t0 + (n + 1) * h
            r_new = evaluate(t_new)
            x_new = (plant.q1, plant.q2, plant.dq1, plant.dq2)
            tau1, tau2 = torque(*x, *r)
            # set all inputs; the controller's outputs after the transfer (diagnostics,
            # rates for the next doStep) are its law at the new inputs
            x, r = x_new, r_new
            torque(*x, *r)
            if (n + 1) % k == 0:
                append((t_new, *x, *r, tau1, tau2, *diag, *est))

    data = np.array(rows, dtype=float).reshape(len(rows), len(names))
    return {name: data[:, i].copy() for i, name in enumerate(names)}
