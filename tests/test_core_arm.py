"""Arm dynamics (Eq. 48) and the RK4 plant."""

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from armcore.arm import NOMINAL_ARM_SPEC, TRUE_ARM_SPEC, Arm
from armcore.disturbance import Disturbance
from armcore.plant import Plant

ARMS = [Arm(TRUE_ARM_SPEC), Arm(NOMINAL_ARM_SPEC)]
GRID = np.linspace(-math.pi, math.pi, 13)


def mass(arm, q2):
    m11, m12, m22 = arm.mass_matrix(q2)
    return np.array([[m11, m12], [m12, m22]])


def coriolis(arm, q2, dq1, dq2):
    c11, c12, c21, c22 = arm.coriolis_matrix(q2, dq1, dq2)
    return np.array([[c11, c12], [c21, c22]])


@pytest.mark.parametrize("arm", ARMS)
def test_mass_matrix_symmetric_positive_definite(arm):
    for q1 in GRID:
        for q2 in GRID:
            m = mass(arm, q2)
            assert m[0, 1] == m[1, 0]
            assert np.all(np.linalg.eigvalsh(m) > 0.0)
            # the spectral norm of the inverse agrees with numpy
            assert arm.inverse_mass_spectral_norm(q2) == pytest.approx(
                np.linalg.norm(np.linalg.inv(m), 2), rel=1e-12)


@pytest.mark.parametrize("arm", ARMS)
def test_dM_minus_2C_is_skew_symmetric(arm):
    rng = np.random.default_rng(1)
    for _ in range(50):
        q1, q2 = rng.uniform(-math.pi, math.pi, 2)
        dq1, dq2 = rng.uniform(-3, 3, 2)
        k = 1e-6
        # dM/dt along q' by central differences of the mass matrix (M depends on q2 only
        # here, but difference along the full velocity direction)
        dm = (mass(arm, q2 + k * dq2) - mass(arm, q2 - k * dq2)) / (2 * k)
        n = dm - 2.0 * coriolis(arm, q2, dq1, dq2)
        assert np.max(np.abs(n + n.T)) < 1e-7 * (1 + np.max(np.abs(dm)))


@pytest.mark.parametrize("arm", ARMS)
def test_christoffel_c_times_dq_equals_paper_c(arm):
    rng = np.random.default_rng(2)
    for _ in range(50):
        q1, q2 = rng.uniform(-math.pi, math.pi, 2)
        dq1, dq2 = rng.uniform(-3, 3, 2)
        h = arm.m2 * arm.l1 * arm.l2 * math.sin(q2)
        paper = np.array([[-2 * h * dq2, -h * dq2], [h * dq1, 0.0]])   # Eq. 48 with C12 = -h dq2
        dq = np.array([dq1, dq2])
        want = paper @ dq
        assert coriolis(arm, q2, dq1, dq2) @ dq == pytest.approx(want, rel=1e-12, abs=1e-12)
        assert arm.coriolis_torque(q2, dq1, dq2) == pytest.approx(tuple(want), rel=1e-12, abs=1e-12)
        g = arm.gravity(q1, q2)
        assert arm.bias(q1, q2, dq1, dq2) == pytest.approx(tuple(want + np.array(g)), rel=1e-12, abs=1e-12)


def test_forward_and_inverse_dynamics_agree():
    arm = ARMS[0]
    rng = np.random.default_rng(3)
    for _ in range(20):
        q1, q2, dq1, dq2, a1, a2 = rng.uniform(-2, 2, 6)
        tau = arm.inverse_dynamics(q1, q2, dq1, dq2, a1, a2)
        assert arm.forward_dynamics(q1, q2, dq1, dq2, *tau) == pytest.approx((a1, a2), rel=1e-10, abs=1e-10)


def test_energy_conserved_without_torque_and_disturbance():
    plant = Plant(disturbance_on=False, max_step=1e-4)
    arm = plant.arm
    e0 = arm.energy(*plant.get_state())
    h = 0.01
    for n in range(1000):
        plant.step(n * h, h, 0.0, 0.0)
    e1 = arm.energy(*plant.get_state())
    assert abs(plant.dq1) + abs(plant.dq2) > 0.1   # it did move
    assert abs(e1 - e0) <= 1e-8 * abs(e0)


def test_plant_matches_solve_ivp_with_held_torque_and_disturbance():
    plant = Plant(max_step=1e-4)
    arm = Arm(TRUE_ARM_SPEC)
    dist = Disturbance()
    h = 0.01
    y = np.array(plant.get_state())

    def rhs(t, x, tau1, tau2):
        d1, d2 = dist.torque(t)
        a1, a2 = arm.forward_dynamics(x[0], x[1], x[2], x[3], tau1 + d1, tau2 + d2)
        return [x[2], x[3], a1, a2]

    for n in range(200):
        t = n * h
        tau = (5.0 * math.sin(t), 2.0 * math.cos(3.0 * t))     # held over the macro step
        plant.step(t, h, *tau)
        sol = solve_ivp(rhs, (t, t + h), y, method="DOP853", args=tau, rtol=1e-11, atol=1e-13)
        y = sol.y[:, -1]
    assert np.max(np.abs(np.array(plant.get_state())[:2] - y[:2])) < 1e-7
    assert np.max(np.abs(np.array(plant.get_state())[2:] - y[2:])) < 1e-6


def test_plant_substeps_and_errors():
    from armcore.plant import ModelError
    plant = Plant(max_step=1e-4)
    assert plant.substeps(1e-4) == 1
    assert plant.substeps(1e-3) == 10
    assert plant.substeps(1.5e-4) == 2
    with pytest.raises(ModelError):
        plant.step(0.0, 1e-3, float("nan"), 0.0)
