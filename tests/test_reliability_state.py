"""Reliability (3): FMU state is complete (integrator, adaptive estimates, inputs, parameters, time),
restores bit for bit, serializes into a fresh instance, is not aliased, and is refused across models."""
import json
import random

import numpy as np
import pytest

from armcore.controllers.catalog import CONTROLLERS
from reliability_driver import ALL_FMUS, CONTROLLER_KEYS, ERROR, OK, library

H = 1e-3


@pytest.fixture(params=ALL_FMUS)
def lib(request, fmus):
    return library(fmus[request.param])


def _random_inputs(lib, rng):
    ins = lib.names("input")
    if ins == ["tau1", "tau2"]:
        return {"tau1": rng.uniform(-30, 30), "tau2": rng.uniform(-30, 30)}
    return {n: rng.uniform(-2, 2) for n in ins}


def drive(inst, lib, seed, n, t0):
    """n steps with random inputs; returns every output read before each step and at the end."""
    rng = random.Random(seed)
    outs = lib.names("output")
    rows, t = [], t0
    for _ in range(n):
        if lib.names("input"):
            assert inst.set(**_random_inputs(lib, rng)) == OK
        st, vals = inst.get(*outs)
        assert st == OK
        rows.append(vals)
        assert inst.step(t, H) == OK
        t += H
    st, vals = inst.get(*outs)
    assert st == OK
    rows.append(vals)
    return rows


def test_capability_flags(lib):
    cs = lib.md.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate


def test_get_steps_set_steps_is_bit_identical_and_state_not_aliased(lib):
    inst = lib.instantiate("state_a")
    try:
        assert inst.initialize() == OK
        warm = drive(inst, lib, "warm", 25, 0.0)
        st, s = inst.get_state()
        assert st == OK
        st, frozen = inst.serialize(s)
        assert st == OK
        at_snapshot = inst.get(*lib.names("output"))[1]
        assert at_snapshot == warm[-1]
        first = drive(inst, lib, "run", 40, 25 * H)
        # a later step must not change the saved state (aliasing of lists)
        assert inst.serialize(s) == (OK, frozen)
        assert inst.set_state(s) == OK
        assert inst.get(*lib.names("output"))[1] == at_snapshot
        second = drive(inst, lib, "run", 40, 25 * H)
        assert first == second
        assert inst.set_state(s) == OK          # restorable more than once
        assert drive(inst, lib, "run", 40, 25 * H) == first
        # the state changed something observable (otherwise the test proves nothing)
        assert first[-1] != at_snapshot or lib.md.coSimulation.modelIdentifier == "FNTSMC17"
        assert inst.free_state(s) == OK
    finally:
        inst.free()


def test_adaptive_estimates_and_time_are_in_the_state(lib):
    """The serialized state holds the core's state (integrator, estimates) and the time."""
    inst = lib.instantiate("state_b")
    try:
        assert inst.initialize() == OK
        drive(inst, lib, "w", 10, 0.0)
        st, s = inst.get_state()
        st, data = inst.serialize(s)
        state = json.loads(data)
        assert state["time"] == pytest.approx(10 * H)
        model = lib.md.coSimulation.modelIdentifier
        if model == "RobotArmPlant":
            assert state["core"] == inst.get("q1", "q2", "dq1", "dq2")[1]
        elif model in CONTROLLER_KEYS:
            est_names = [n for n, _u, _d in CONTROLLERS[CONTROLLER_KEYS[model]].STATES]
            assert state["core"] == inst.get(*est_names)[1] if est_names else state["core"] == []
        inst.free_state(s)
    finally:
        inst.free()


@pytest.mark.parametrize("fresh_initialized", [True, False])
def test_serialize_into_a_fresh_instance_is_bit_identical(lib, fresh_initialized):
    src = lib.instantiate("ser_src")
    try:
        # non-default parameters in the source: the state carries them
        params = {}
        if "max_step" in lib.var:
            params["max_step"] = 2.5e-4
        if "nominal.m2" in lib.var:
            params["nominal.m2"] = 2.0
        if "qd1_offset" in lib.var:
            params["qd1_offset"] = 0.5
        assert src.initialize(params) == OK
        drive(src, lib, "w", 15, 0.0)
        st, s = src.get_state()
        st, data = src.serialize(s)
        assert st == OK and data
        first = drive(src, lib, "r", 30, 15 * H)
        src.free_state(s)
    finally:
        src.free()
    dst = lib.instantiate("ser_dst")
    try:
        if fresh_initialized:
            assert dst.initialize() == OK       # defaults: overwritten by the state
        st, s2 = dst.deserialize(data)
        assert st == OK
        assert dst.set_state(s2) == OK
        assert drive(dst, lib, "r", 30, 15 * H) == first
        dst.free_state(s2)
    finally:
        dst.free()


def test_state_of_another_model_or_garbage_is_refused_and_instance_unchanged(fmus):
    plant, ctrl = library(fmus["RobotArmPlant"]), library(fmus["ProposedANFTSMC"])
    p, c = plant.instantiate("x_plant"), ctrl.instantiate("x_ctrl")
    try:
        assert p.initialize() == OK and c.initialize() == OK
        st, sp = p.get_state()
        st, data = p.serialize(sp)
        before = c.get(*ctrl.names("output"))[1]
        for blob in (data, b"not json", b"[1, 2]", json.dumps({"model": "ProposedANFTSMC", "values": [1.0]}).encode()):
            mark = len(ctrl.messages)
            st, s = c.deserialize(blob)
            assert st == OK                  # decoding problems are reported when the state is set
            assert c.set_state(s) == ERROR
            msgs = [m for s_, m in c.messages(mark) if s_ == ERROR]
            assert msgs and "fmi2SetFMUstate" in msgs[0] and "unchanged" in msgs[0], msgs
            c.free_state(s)
            assert c.get(*ctrl.names("output")) == (OK, before)
        assert c.step(0.0, H) == OK
        p.free_state(sp)
    finally:
        p.free()
        c.free()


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
