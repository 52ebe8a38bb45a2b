"""Reliability properties of the arm's FMUs that need the arm's own knowledge (its parameter tables with
strict bounds, its state layout, its operating ranges). Everything model-independent (bad values, FMU
state, reset, lifecycles, random driving) is fmikit.conformance's, run over these FMUs by
tests/test_conformance.py."""
import functools
import json
import math

import numpy as np
import pytest

from armcore.arm import NOMINAL_ARM_SPEC
from armcore.controllers.catalog import CONTROLLERS
from armcore.plant import PLANT_SPEC
from armcore.reference import REFERENCE_SPEC
from fmikit.conformance import ERROR, FATAL, OK, Library

H = 1e-3
CONTROLLERS_BY_FMU = {law.__name__: law for law in CONTROLLERS.values()}
ALL_FMUS = ("RobotArmPlant", "ReferenceTrajectory", *CONTROLLERS_BY_FMU)


def param_table(model):
    """(FMI name, armcore Param) of every parameter of the FMU ``model``."""
    if model == "RobotArmPlant":
        return [(p.name, p) for p in PLANT_SPEC]
    if model == "ReferenceTrajectory":
        return [(p.name, p) for p in REFERENCE_SPEC]
    law = CONTROLLERS_BY_FMU[model]
    return [(p.name, p) for p in law.GAIN_SPEC] + [("nominal." + p.name, p) for p in NOMINAL_ARM_SPEC]


@functools.lru_cache(maxsize=None)
def _library(path):
    return Library(path)


@pytest.fixture(params=ALL_FMUS)
def lib(request, fmus):
    return _library(str(fmus[request.param]))


def _bounded(lib):
    return [(n, p) for n, p in param_table(lib.model) if p.lower is not None or p.upper is not None]


def test_xml_parameters_and_bounds_are_the_armcore_tables(lib):
    table = param_table(lib.model)
    assert [n for n, _ in table] == [v.name for v in lib.md.modelVariables if v.causality == "parameter"]
    if lib.model != "ReferenceTrajectory":
        assert len(_bounded(lib)) >= 8, lib.model
    for name, p in table:
        v = lib.var[name]
        assert (v.min is not None) == (p.lower is not None), name
        assert (v.max is not None) == (p.upper is not None), name
        if p.lower is not None:
            assert float(v.min) == p.lower, name
        if p.upper is not None:
            assert float(v.max) == p.upper, name


def test_strict_bounds_are_errors_and_messages_state_the_range(lib):
    """The XML's min/max are inclusive; a strict bound (a mass > 0) is checked by the core: the bound itself
    is an fmi2Error too, and every message gives the allowed range as the core writes it."""
    checked = 0
    for name, p in _bounded(lib):
        bad = [x for x, is_open in ((p.lower, p.lower_open), (p.upper, p.upper_open)) if x is not None and is_open]
        bad += [p.lower - 1.0] if p.lower is not None else [p.upper + 1.0]
        for x in bad:
            inst = lib.instantiate(f"{name}_bad")
            try:
                mark = inst.mark()
                assert inst.initialize({name: float(x)}) == ERROR, (name, x)
                text = inst.messages(mark, ERROR)[0]
                assert f"{name} = {float(x)!r}" in text and p.range_text() in text, text
                assert inst.step(0.0, H) == ERROR
            finally:
                inst.free()
            checked += 1
    assert checked >= len(_bounded(lib))


def test_closed_bounds_are_accepted(lib):
    for name, p in _bounded(lib):
        for good in [x for x, closed in ((p.lower, not p.lower_open), (p.upper, not p.upper_open))
                     if x is not None and closed]:
            inst = lib.instantiate("edge")
            try:
                assert inst.initialize({name: float(good)}) == OK, (name, good, inst.messages())
            finally:
                inst.free()


def test_plant_state_becoming_non_finite_is_an_error(fmus):
    lib = _library(str(fmus["RobotArmPlant"]))
    inst = lib.instantiate("blowup")
    try:
        assert inst.initialize({"max_step": 1.0}) == OK
        assert inst.set(tau1=1e300, tau2=-1e300) == OK
        statuses, t = [], 0.0
        for _ in range(10):
            statuses.append(inst.step(t, 1.0))
            t += 1.0
            st, vals = inst.outputs()
            assert st == ERROR or all(math.isfinite(x) for x in vals), (st, vals)
            if statuses[-1] == ERROR:
                break
        assert statuses[-1] == ERROR and FATAL not in statuses, statuses
        text = inst.messages(0, ERROR)[0]
        assert "non-finite" in text and "t = " in text, text
        st, vals = inst.outputs()
        assert st == ERROR or all(math.isfinite(x) for x in vals)
        assert inst.step(t, 1.0) == ERROR
    finally:
        inst.free()


@pytest.mark.parametrize("model", list(CONTROLLERS_BY_FMU))
def test_controller_overflowing_torque_is_an_error(fmus, model):
    """Finite but huge measurements that make the law overflow: fmi2Error, never a non-finite fmi2OK output."""
    lib = _library(str(fmus[model]))
    inst = lib.instantiate("overflow")
    try:
        assert inst.initialize() == OK
        assert inst.set(q1=1e300, dq1=1e300, q2=-1e300, dq2=1e300) == OK
        for _ in range(2):
            st, vals = inst.outputs()
            assert st == ERROR or all(math.isfinite(x) for x in vals), (st, vals)
        assert inst.step(0.0, H) in (OK, ERROR)
        st, vals = inst.outputs()
        assert st == ERROR or all(math.isfinite(x) for x in vals), (st, vals)
    finally:
        inst.free()


def test_integrator_estimates_and_time_are_in_the_state(lib):
    inst = lib.instantiate("state")
    try:
        assert inst.initialize() == OK
        inst.drive("w", 10, 0.0)
        st, s = inst.get_state()
        st, data = inst.serialize(s)
        state = json.loads(data)
        assert state["time"] == pytest.approx(10 * H)
        if lib.model == "RobotArmPlant":
            assert state["core"] == inst.get("q1", "q2", "dq1", "dq2")[1]
        elif lib.model in CONTROLLERS_BY_FMU:
            names = [n for n, _u, _d in CONTROLLERS_BY_FMU[lib.model].STATES]
            assert state["core"] == (inst.get(*names)[1] if names else [])
        inst.free_state(s)
    finally:
        inst.free()


def test_a_state_of_this_model_with_the_wrong_content_is_refused(fmus):
    lib = _library(str(fmus["ProposedANFTSMC"]))
    inst = lib.instantiate("wrong_content")
    try:
        assert inst.initialize() == OK
        before = inst.outputs()
        for blob in (b"[1, 2]", json.dumps({"model": "ProposedANFTSMC", "values": [1.0]}).encode()):
            mark = inst.mark()
            st, s = inst.deserialize(blob)
            assert st == OK                      # decoding problems are reported when the state is set
            assert inst.set_state(s) == ERROR
            msgs = inst.messages(mark, ERROR)
            assert msgs and "fmi2SetFMUstate" in msgs[0] and "unchanged" in msgs[0], msgs
            inst.free_state(s)
            assert inst.outputs() == before
        assert inst.step(0.0, H) == OK
    finally:
        inst.free()


def test_master_snapshot_restore_of_the_paper_loop(fmus):
    from fmikit.master import Simulation, System
    conns = [(f"plant.{n}", f"ctrl.{n}") for n in ("q1", "q2", "dq1", "dq2")]
    conns += [(f"ref.{n}", f"ctrl.{n}") for n in ("qd1", "qd2", "dqd1", "dqd2", "ddqd1", "ddqd2")]
    conns += [("ctrl.tau1", "plant.tau1"), ("ctrl.tau2", "plant.tau2")]
    system = System({"plant": fmus["RobotArmPlant"], "ref": fmus["ReferenceTrajectory"],
                     "ctrl": fmus["ProposedANFTSMC"]}, conns)
    assert system.can_get_and_set_state
    reference = Simulation(system, 1e-3, 0.3).run()
    with Simulation(system, 1e-3, 0.3) as sim:
        sim.advance(100)
        snap = sim.snapshot()
        first = sim.advance().data.copy()
        sim.restore(snap)
        assert sim.n == 100
        second = sim.advance().data.copy()
        sim.restore(snap)
        sim.advance(10)
        sim.free_snapshot(snap)
    np.testing.assert_array_equal(first, second)
    np.testing.assert_array_equal(first, reference.data)
    # the adaptive estimates moved: the snapshot had real state to restore
    col = reference.names.index("ctrl.phi0_hat")
    assert reference.data[-1, col] != reference.data[100, col]
