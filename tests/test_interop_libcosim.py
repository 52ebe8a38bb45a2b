"""The paper's closed loop in a third-party master (libcosim via libcosimpy) equals our master.

libcosim's fixed-step algorithm steps every FMU, then transfers: our "jacobi" ordering. Its initialization
propagates the initial outputs like ours (row 0 and the first step agree). Two conventions differ and are
aligned here, not hidden by tolerance:

* time base: libcosim counts integer nanoseconds and passes t_n = n*step_ns/1e9 and
  h_n = t_{n+1} - t_n; we pass t0 + n*h and h. With h = 1e-3 s the two differ by an ulp now and then,
  which the sliding-mode controller amplifies (after 1 s: ~3e-12 rad in q, ~1e-9 rad/s in dq, ~1e-5 N.m
  in tau). With h = 1/512 s = 1953125 ns both grids are exact binary fractions: identical inputs to every
  fmi2DoStep, so we compare there.
* observation: libcosim's observers sample after the step, before the transfer; our recorder samples after
  the transfer. Source outputs (plant, reference, torque) are the same in both; an input observed by
  libcosim at row n is the one our master recorded at row n-1.
"""
import numpy as np
import pytest

pytest.importorskip("libcosimpy")

from fmikit.master import simulate  # noqa: E402
from cosim.ssp import REFERENCE, STATE, TORQUE, libcosim_run, paper_connections, paper_fmus  # noqa: E402

pytestmark = pytest.mark.interop

STEP_NS = 1953125            # 1/512 s, exact in binary and in nanoseconds
H = STEP_NS * 1e-9
SOURCES = ([f"plant.{n}" for n in STATE] + [f"reference.{n}" for n in REFERENCE]
           + [f"controller.{n}" for n in TORQUE])
INPUTS = [f"controller.{n}" for n in STATE + REFERENCE] + [f"plant.{n}" for n in TORQUE]


@pytest.fixture(scope="module")
def loop(fmus):
    return paper_fmus("proposed")


@pytest.fixture(scope="module")
def runs(loop):
    t_lc, lc = libcosim_run(loop, STEP_NS, 1.0, SOURCES + INPUTS)
    ours = simulate(loop, paper_connections(), step=H, stop_time=1.0, ordering="jacobi",
                    record=SOURCES + INPUTS)
    return t_lc, lc, ours


def test_same_time_grid(runs):
    t_lc, lc, ours = runs
    assert len(t_lc) == len(ours) == 513
    assert np.array_equal(t_lc, ours.time)


def test_libcosim_equals_our_jacobi_master(runs):
    _, lc, ours = runs
    worst = {k: float(np.max(np.abs(lc[k] - ours[k]))) for k in SOURCES}
    assert max(worst.values()) <= 1e-9, worst
    assert max(worst.values()) == 0.0, worst          # identical inputs to every step on this grid: bit for bit


def test_initialization_and_first_step_agree(runs):
    _, lc, ours = runs
    for k in SOURCES:
        assert lc[k][0] == ours[k][0] and lc[k][1] == ours[k][1], k
    # the controller's torque at t0 is computed from the propagated initial outputs, not from start values
    assert ours["controller.qd1"][0] == ours["reference.qd1"][0] != 0.0
    assert lc["controller.tau1"][0] == ours["controller.tau1"][0]


def test_inputs_observed_before_the_transfer(runs):
    _, lc, ours = runs
    for k in INPUTS:
        assert lc[k][0] == ours[k][0], k
        assert np.array_equal(lc[k][1:], ours[k][:-1]), k


def test_dependency_ordering_differs_by_the_one_step_delay(loop, runs):
    _, lc, _ = runs
    dep = simulate(loop, paper_connections(), step=H, stop_time=1.0, record=SOURCES)
    assert dep["controller.tau1"][0] == lc["controller.tau1"][0]
    assert np.max(np.abs(dep["controller.tau1"] - lc["controller.tau1"])) > 1.0
