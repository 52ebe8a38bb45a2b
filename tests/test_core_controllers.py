"""The four control laws: each closed loop with a perfect model gives the ds/dt
it was designed for (written here from the paper, not from the controller code),
plus the continuity of the piecewise functions and the parameter validation."""

import math
import sys
import zlib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np
import pytest

from armcore.arm import NOMINAL_ARM_SPEC, Arm
from armcore.controllers.catalog import CONTROLLERS, ANFTSMC16, FNTSMC17, ProposedANFTSMC, SFSMC21
from armcore.params import Param, ParameterError
from armcore.reference import Reference

NOMINAL = Arm(NOMINAL_ARM_SPEC)
REF = Reference()


def sig(x, p):
    return np.sign(x) * np.abs(x) ** p


# --- surfaces written from the paper ----------------------------------------------
def h_paper(x, g):
    """Eq. 16 (with r1), a1 and a2 as printed under Eq. 16."""
    a, a3, b, d, r1, r2, r3 = g["a"], g["a3"], g["beta"], g["delta"], g["r1"], g["r2"], g["r3"]
    ax = abs(x)
    if ax >= d:
        return (a * ax ** (r1 - 1 / r2) + a3 * ax ** (r3 - 1 / r2) + b) ** r2
    a1 = a * (2 - r1) * d ** (r1 - 1) + a3 * (2 - r3) * d ** (r3 - 1)
    a2 = a * (r1 - 1) * d ** (r1 - 2) + a3 * (r3 - 1) * d ** (r3 - 2)
    return (a1 * ax ** (1 - 1 / r2) + a2 * ax ** (2 - 1 / r2) + b) ** r2


def s_proposed(e, de, g):
    return np.array([h_paper(e[i], g) * e[i] for i in range(2)]) + sig(de, g["r2"])


def s_anftsmc16(e, de, g):
    return e + g["k1"] * sig(e, g["alpha"]) + g["k2"] * sig(de, g["beta"])


def s_fntsmc17(e, de, g):
    return e + sig(e, g["gamma1"]) + sig(de, g["gamma2"])


def sfsmc_f(x, g):
    al, r, d = g["alpha"], g["r"], g["delta"]
    # Ka, Kb from value and slope continuity at delta (solved here numerically)
    ka, kb = np.linalg.solve([[d ** r, d], [r * d ** (r - 1), 1.0]], [d ** al, al * d ** (al - 1)])
    if abs(x) >= d:
        return sig(x, al)
    return ka * sig(x, r) + kb * x


def s_sfsmc21(e, de, g):
    return de + g["C1"] * np.array([sfsmc_f(x, g) for x in e]) + g["C2"] * sig(e, g["beta"])


SURFACES = {"proposed": s_proposed, "anftsmc16": s_anftsmc16, "fntsmc17": s_fntsmc17, "sfsmc21": s_sfsmc21}


def closed_loop_dsdt(key, ctrl, q, dq, r):
    """ds/dt of the closed loop with plant = nominal model, no disturbance, by the
    chain rule ds/dt = ds/de e' + ds/dde e'' with the partials by central differences."""
    g = ctrl.gains
    tau = ctrl.torque(q[0], q[1], dq[0], dq[1], *r)
    qdd = np.array(NOMINAL.forward_dynamics(q[0], q[1], dq[0], dq[1], *tau))
    e = q - np.array(r[0:2])
    de = dq - np.array(r[2:4])
    dde = qdd - np.array(r[4:6])
    surf = SURFACES[key]
    out = np.zeros(2)
    for j in range(2):
        for x, xdot in ((e, de), (de, dde)):
            k = 1e-6 * max(abs(x[j]), 1e-3)
            xp = x.copy(); xp[j] += k
            xm = x.copy(); xm[j] -= k
            if x is e:
                diff = surf(xp, de, g) - surf(xm, de, g)
            else:
                diff = surf(e, xp, g) - surf(e, xm, g)
            out += diff / (2 * k) * xdot[j]
    return out, np.array(tau), e, de


def designed_dsdt(key, ctrl, q, dq, e, de, tau):
    g = ctrl.gains
    est = ctrl.estimates
    s = SURFACES[key](e, de, g)
    nq = np.linalg.norm(q)
    ndq2 = float(dq @ dq)
    if key == "proposed":
        x = np.abs(de) ** (g["r2"] - 1)
        rho = np.where(x < g["mu"], np.sin(np.pi * x / (2 * g["mu"])), 1.0)
        theta = g["r2"] * x
        eta = est[0] + est[1] * nq + est[2] * ndq2
        return (-rho * (g["lambda1"] * sig(s, g["r4"]) + g["lambda2"] * sig(s, g["r5"]))
                - theta ** 2 * s * eta / (np.linalg.norm(theta * s) + g["epsilon"]))
    if key == "anftsmc16":
        w = est[0] + est[1] * nq + est[2] * ndq2 + g["eta"]
        return -g["beta"] * g["k2"] * np.abs(de) ** (g["beta"] - 1) * (g["k"] * s + w * np.sign(s))
    m11, m12, m22 = NOMINAL.mass_matrix(q[1])
    m0 = np.array([[m11, m12], [m12, m22]])
    if key == "fntsmc17":
        xi = np.linalg.norm(np.linalg.inv(m0), 2) * (g["b0"] + g["b1"] * nq + g["b2"] * ndq2)
        return -g["gamma2"] * np.abs(de) ** (g["gamma2"] - 1) * (g["K2"] * s + (xi + g["K1"]) * s / np.linalg.norm(s))
    if key == "sfsmc21":
        # tau0 of Eq. 53 from the paper's definitions
        ref = REF_STATE["r"]
        k = 1e-7
        fprime = np.array([(sfsmc_f(x + k, g) - sfsmc_f(x - k, g)) / (2 * k) for x in e])
        bmat = g["beta"] * np.abs(e) ** (g["beta"] - 1)
        c_dq_g = np.array(NOMINAL.bias(q[0], q[1], dq[0], dq[1]))
        tau0 = m0 @ np.array(ref[4:6]) + c_dq_g - m0 @ (g["C1"] * fprime * de + g["C2"] * bmat * de)
        tau1 = -g["K1"] * sig(s, g["gamma1"]) - g["K2"] * sig(s, g["gamma2"])
        tau2 = -s / np.linalg.norm(s) / (1 - g["sigma"]) * (g["b0"] + g["b1"] * ndq2
                                                             + g["sigma"] * np.linalg.norm(tau0 + tau1))
        return np.linalg.solve(m0, tau1 + tau2)
    raise KeyError(key)


REF_STATE = {}


def random_error(rng, scale_small):
    """An error with a random sign and a random magnitude on a log scale, away from branch points."""
    mag = 10 ** rng.uniform(math.log10(scale_small), 0.0)
    return mag * rng.choice([-1.0, 1.0])


@pytest.mark.parametrize("key", list(CONTROLLERS))
@pytest.mark.parametrize("variant", ["default", "other"])
def test_closed_loop_gives_designed_reaching_law(key, variant):
    params = {}
    if variant == "other":
        params = {"proposed": {"epsilon": 0.0, "r1": 1.4}, "anftsmc16": {"alpha": 1.5},
                  "fntsmc17": {"gamma1": 1.5}, "sfsmc21": {"sigma": 0.2}}[key]
    ctrl = CONTROLLERS[key](**params)
    # a fixed seed per case (str hashes are salted per process: a failure must be reproducible)
    rng = np.random.default_rng(zlib.crc32(f"{key}/{variant}".encode()))
    branch = {"proposed": ctrl.gains.get("delta"), "sfsmc21": ctrl.gains.get("delta")}.get(key)
    n_ok = 0
    while n_ok < 40:
        t = rng.uniform(0, 4)
        r = REF.evaluate(t)
        REF_STATE["r"] = r
        e = np.array([random_error(rng, 1e-5), random_error(rng, 1e-5)])
        if branch is not None and np.any(np.abs(np.abs(e) - branch) < 1e-3 * branch):
            continue
        de = np.array([random_error(rng, 1e-2), random_error(rng, 1e-2)])
        q = np.array(r[0:2]) + e
        dq = np.array(r[2:4]) + de
        if ctrl.STATES:
            ctrl.set_state(list(rng.uniform(0, 20, len(ctrl.STATES))))
        got, tau, e_, de_ = closed_loop_dsdt(key, ctrl, q, dq, r)
        want = designed_dsdt(key, ctrl, q, dq, e_, de_, tau)
        assert np.linalg.norm(got - want) <= 1e-6 * np.linalg.norm(want) + 1e-9, (key, e, de, got, want)
        n_ok += 1


@pytest.mark.parametrize("key", list(CONTROLLERS))
def test_torque_is_pure_and_sets_rates_and_diagnostics(key):
    ctrl = CONTROLLERS[key]()
    args = (1.0, 1.5, 0.3, -0.2) + REF.evaluate(0.5)
    tau_a = ctrl.torque(*args)
    rates_a, diag_a = list(ctrl.rates), list(ctrl.diagnostics())
    tau_b = ctrl.torque(*args)
    assert tau_a == tau_b and rates_a == list(ctrl.rates) and diag_a == list(ctrl.diagnostics())
    assert len(diag_a) == len(ctrl.DIAGNOSTICS) and [d[0] for d in ctrl.DIAGNOSTICS][:2] == ["s1", "s2"]
    est0 = list(ctrl.estimates)
    ctrl.advance(1e-3)
    assert ctrl.estimates == pytest.approx([x + 1e-3 * r for x, r in zip(est0, rates_a)], rel=1e-15)
    for name, _u, _d in ctrl.STATES:
        assert any(p.name == name + "_start" for p in ctrl.GAIN_SPEC)
    for p in ctrl.GAIN_SPEC:
        assert isinstance(p, Param) and p.unit is not None and p.description


@pytest.mark.parametrize("key", list(CONTROLLERS))
def test_finite_at_zero_error(key):
    ctrl = CONTROLLERS[key]()
    r = REF.evaluate(1.0)
    tau = ctrl.torque(r[0], r[1], r[2], r[3], *r)
    assert all(math.isfinite(x) for x in tau + tuple(ctrl.rates) + tuple(ctrl.diag))
    # exact tracking: only the feedforward remains
    ff = NOMINAL.inverse_dynamics(r[0], r[1], r[2], r[3], r[4], r[5])
    assert tau == pytest.approx(ff, rel=1e-12, abs=1e-12)


def test_proposed_initial_values_and_table1_defaults():
    ctrl = ProposedANFTSMC()
    assert ctrl.estimates == [11.0, 2.1, 2.7]
    g = ctrl.gains
    assert (g["a"], g["a3"], g["beta"], g["delta"], g["mu"]) == (1.8, 1.55, 2.4, 0.001, 0.1)
    assert (g["r1"], g["r2"], g["r3"], g["r4"], g["r5"]) == (1.2, 1.25, 1.25, 0.75, 1.6)
    assert (g["lambda1"], g["lambda2"], g["epsilon"]) == (0.6, 0.6, 0.0005)
    assert [d[0] for d in ctrl.DIAGNOSTICS] == ["s1", "s2", "eta_hat"]


def test_proposed_pure_unit_vector_is_zero_at_zero_sliding_variable():
    ctrl = ProposedANFTSMC(epsilon=0.0)
    r = REF.evaluate(0.3)
    ctrl.torque(r[0], r[1], r[2], r[3], *r)
    assert ctrl.rates == [0.0, 0.0, 0.0]


def test_h_times_x_is_c1_at_delta():
    for params in ({}, {"r1": 1.4, "r3": 1.7, "delta": 0.05}):
        ctrl = ProposedANFTSMC(**params)
        d = ctrl.gains["delta"]
        k = 1e-10
        for sgn in (1.0, -1.0):
            lo, hi = sgn * d * (1 - k), sgn * d * (1 + k)
            (h_lo, hs_lo), (h_hi, hs_hi) = ctrl.h_terms(lo), ctrl.h_terms(hi)
            assert h_lo * lo == pytest.approx(h_hi * hi, rel=1e-8)
            # d(h x)/dx = h + x h' = h + ht
            assert hs_lo == pytest.approx(hs_hi, rel=1e-7)
            assert h_paper(lo, ctrl.gains) == pytest.approx(h_lo, rel=1e-13)
        # ht = x h'(x) agrees with a numerical derivative on both branches
        for x in (0.3 * d, 3 * d, 0.7, -2.0):
            k = 1e-6 * abs(x)
            dh = (ctrl.h(x + k) - ctrl.h(x - k)) / (2 * k)
            assert ctrl.h_terms(x)[1] - ctrl.h(x) == pytest.approx(x * dh, rel=1e-6)


def test_rho_over_x_bounded_and_continuous():
    ctrl = ProposedANFTSMC()
    mu = ctrl.gains["mu"]
    c = math.pi / (2 * mu)
    assert ctrl.rho_over_x(0.0) == c
    assert ctrl.rho_over_x(1e-300) == pytest.approx(c, rel=1e-15)
    xs = np.concatenate([np.geomspace(1e-12, 1, 400), [mu * (1 - 1e-12), mu, mu * (1 + 1e-12)]])
    for x in xs:
        want = (math.sin(c * x) if x < mu else 1.0) / x
        assert ctrl.rho_over_x(float(x)) == pytest.approx(want, rel=1e-12)
    # no jump at the switch from the series to sin(cx)/x
    x_sw = 1e-4 / c
    assert ctrl.rho_over_x(x_sw * (1 - 1e-9)) == pytest.approx(ctrl.rho_over_x(x_sw * (1 + 1e-9)), rel=1e-12)
    assert ctrl.rho_over_x(mu * (1 - 1e-12)) == pytest.approx(ctrl.rho_over_x(mu), rel=1e-9)


def test_sfsmc_f_is_c1_at_delta():
    for params in ({}, {"alpha": 0.4, "r": 2.5, "delta": 0.05}):
        ctrl = SFSMC21(**params)
        d = ctrl.gains["delta"]
        k = 1e-10
        for sgn in (1.0, -1.0):
            (f_lo, fp_lo), (f_hi, fp_hi) = ctrl.f_terms(sgn * d * (1 - k)), ctrl.f_terms(sgn * d * (1 + k))
            assert f_lo == pytest.approx(f_hi, rel=1e-8)
            assert fp_lo == pytest.approx(fp_hi, rel=1e-8)
        for x in (0.3 * d, 3 * d, -0.5 * d):
            k = 1e-6 * abs(x)
            assert ctrl.f_terms(x)[1] == pytest.approx(
                (ctrl.f_terms(x + k)[0] - ctrl.f_terms(x - k)[0]) / (2 * k), rel=1e-7)
            assert ctrl.f_terms(x)[0] == pytest.approx(sfsmc_f(x, ctrl.gains), rel=1e-12)


@pytest.mark.parametrize("cls, name, value, range_text", [
    (ProposedANFTSMC, "r2", 2.5, "(1.0, 2.0)"),
    (ProposedANFTSMC, "delta", 1.0, "(0.0, 1.0)"),
    (ProposedANFTSMC, "mu", 0.0, "(0.0, +inf)"),
    (ProposedANFTSMC, "r4", 1.0, "(0.0, 1.0)"),
    (ProposedANFTSMC, "r5", 0.9, "(1.0, +inf)"),
    (ProposedANFTSMC, "epsilon", -1e-3, "[0.0, +inf)"),
    (ANFTSMC16, "beta", 2.0, "(1.0, 2.0)"),
    (ANFTSMC16, "alpha", 0.2, "[1.0, +inf)"),
    (FNTSMC17, "K1", -1.0, "(0.0, +inf)"),
    (SFSMC21, "sigma", 1.0, "[0.0, 1.0)"),
    (SFSMC21, "gamma2", 1.5, "(0.0, 1.0)"),
])
def test_parameter_errors_name_variable_value_and_range(cls, name, value, range_text):
    with pytest.raises(ParameterError) as info:
        cls(owner="ctl.", **{name: value})
    msg = str(info.value)
    assert f"ctl.{name}" in msg and repr(value) in msg and range_text in msg


def test_nominal_model_parameters_are_validated():
    with pytest.raises(ParameterError, match=r"nominal\.m1"):
        ProposedANFTSMC(nominal={"m1": -1.0})
