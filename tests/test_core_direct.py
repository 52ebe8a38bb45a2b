"""The direct (no-FMI) loop: timing contract of both orderings, recording; and the metrics."""

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np
import pytest

from armcore.controllers.catalog import CONTROLLERS
from armcore.plant import Plant
from armcore.reference import Reference
from cosim import metrics
from cosim.direct import column_names, simulate

H = 1e-3
N = 20


def manual(key, ordering, n_steps=N, h=H):
    """Straightforward replay of docs/ARCHITECTURE.md 'Timing contract'."""
    plant, ref, ctrl = Plant(), Reference(), CONTROLLERS[key]()
    rows = []
    if ordering == "dependencies":
        for n in range(n_steps + 1):
            t = n * h
            r = ref.evaluate(t)
            x = tuple(plant.get_state())
            tau = ctrl.torque(*x, *r)
            rows.append((t, *x, *r, *tau, *ctrl.diagnostics(), *ctrl.estimates))
            if n < n_steps:
                ctrl.advance(h)
                plant.step(t, h, *tau)
        return np.array(rows)
    r = ref.evaluate(0.0)
    x = tuple(plant.get_state())
    inputs = (x, r)
    tau_in = ctrl.torque(*x, *r)
    rows.append((0.0, *x, *r, *tau_in, *ctrl.diagnostics(), *ctrl.estimates))
    for n in range(n_steps):
        t = n * h
        ctrl.torque(*inputs[0], *inputs[1])          # doStep: evaluate at current inputs...
        ctrl.advance(h)                              # ... then advance the estimates
        plant.step(t, h, *tau_in)                    # plant: torque set at the last transfer
        r_out = ref.evaluate((n + 1) * h)            # read all outputs
        x_out = tuple(plant.get_state())
        tau_out = ctrl.torque(*inputs[0], *inputs[1])
        inputs, tau_in = (x_out, r_out), tau_out    # set all inputs
        ctrl.torque(*x_out, *r_out)                  # unconnected outputs read after the transfer
        rows.append(((n + 1) * h, *x_out, *r_out, *tau_in, *ctrl.diagnostics(), *ctrl.estimates))
    return np.array(rows)


@pytest.mark.parametrize("key", list(CONTROLLERS))
@pytest.mark.parametrize("ordering", ["dependencies", "jacobi"])
def test_direct_loop_follows_timing_contract(key, ordering):
    data = simulate(key, step=H, stop_time=N * H, ordering=ordering)
    names = column_names(CONTROLLERS[key]())
    assert list(data) == list(names)
    want = manual(key, ordering)
    got = np.column_stack([data[n] for n in names])
    assert got.shape == want.shape == (N + 1, len(names))
    assert np.array_equal(got, want)


def test_orderings_share_the_first_step_then_differ():
    dep = simulate("proposed", step=H, stop_time=N * H)
    jac = simulate("proposed", step=H, stop_time=N * H, ordering="jacobi")
    for name in ("q1", "q2", "dq1", "dq2", "tau1", "tau2"):
        assert dep[name][0] == jac[name][0]
    for name in ("q1", "q2", "dq1", "dq2"):
        assert dep[name][1] == jac[name][1]
    assert dep["tau1"][1] != jac["tau1"][1]
    assert dep["q1"][2] != jac["q1"][2]


def test_time_grid_and_record_every():
    data = simulate("fntsmc17", step=1e-3, start_time=0.5, stop_time=0.53, record_every=7)
    assert np.array_equal(data["time"], 0.5 + np.arange(0, 31, 7) * 1e-3)
    full = simulate("fntsmc17", step=1e-3, start_time=0.5, stop_time=0.53)
    assert np.array_equal(full["q1"][::7], data["q1"])
    with pytest.raises(ValueError, match="ordering"):
        simulate("fntsmc17", stop_time=0.01, ordering="gauss")
    with pytest.raises(ValueError, match="unknown controller"):
        simulate("pid", stop_time=0.01)


def test_parameters_are_passed_through():
    a = simulate("sfsmc21", step=1e-3, stop_time=0.01, controller_params={"sigma": 0.2, "nominal.m2": 1.5},
                 plant_params={"disturbance_on": False}, reference_params={"qd1_offset": 1.0})
    assert a["qd1"][0] == pytest.approx(1.0 - 1.4 + 0.35)
    b = simulate("sfsmc21", step=1e-3, stop_time=0.01)
    assert a["tau1"][0] != b["tau1"][0]


def test_metrics():
    t = np.linspace(0.0, 2.0, 2001)
    assert metrics.iae(t, -np.ones_like(t)) == pytest.approx(2.0)
    assert metrics.isv(t, 3 * np.ones_like(t)) == pytest.approx(18.0)
    e = -0.01 * np.maximum(1 - t, 0.0)                   # enters the 0.001 band for good at t = 0.9
    assert metrics.adjustment_time(t, e) == pytest.approx(0.9, abs=1e-12)
    assert metrics.adjustment_time(t, 1e-4 * np.ones_like(t)) == 0.0
    e2 = np.where(t < 1.5, 0.0, 0.002)                    # leaves and never comes back
    assert metrics.adjustment_time(t, e2) == 2.0
    assert metrics.peak(np.array([1.0, -4.0, 2.0])) == 4.0
    ts = np.arange(0, 1.0, 1e-4)
    x = 3.0 * np.sin(2 * math.pi * 50 * ts) + 5.0 * np.sin(2 * math.pi * 100 * ts) + 7.0 * np.sin(2 * math.pi * 5 * ts) + 2.0
    assert metrics.chattering(ts, x) == pytest.approx(3.0 / math.sqrt(2), rel=1e-9)
    assert metrics.chattering(ts, 5.0 * np.sin(2 * math.pi * 100 * ts)) < 1e-9
