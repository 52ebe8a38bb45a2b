"""Reliability (1, 2): bad parameters and non-finite values give fmi2Error with a message, never a crash.

Every call goes through the raw ctypes FMI functions (status as int) with a logger capturing messages.
"""
import math

import pytest

from reliability_driver import (ALL_FMUS, ERROR, FATAL, OK, all_finite, bounded_parameters, invalid_values,
                                library, specs_of)

H = 1e-3


@pytest.fixture(params=ALL_FMUS)
def lib(request, fmus):
    return library(fmus[request.param])


def _outputs(lib):
    return lib.names("output")


def test_every_fmu_has_bounded_parameters_with_min_max_in_xml(lib):
    bounded = bounded_parameters(lib)
    model = lib.md.coSimulation.modelIdentifier
    if model != "ReferenceTrajectory":
        assert len(bounded) >= 8, model
    assert {n for n, _ in specs_of(model)} == set(lib.names("parameter")) | set(lib.names("parameter", "Boolean"))
    for name, p in bounded:
        v = lib.var[name]
        assert (v.min is not None) == (p.lower is not None), name
        assert (v.max is not None) == (p.upper is not None), name


def test_every_bounded_parameter_out_of_range_is_an_error_at_initialization(lib):
    """Loop over the armcore Param tables: each invalid value -> fmi2ExitInitializationMode = fmi2Error,
    a message naming the variable, its value and the allowed range; later calls refused; free is clean."""
    checked = 0
    outs = _outputs(lib)
    for name, p in bounded_parameters(lib):
        for bad in invalid_values(p) + [math.nan, math.inf, -math.inf]:
            inst = lib.instantiate(f"{name}_bad")
            try:
                assert inst.setup() == OK
                assert inst.set(**{name: bad}) == OK          # checked at initialization, not when set
                assert inst.enter() == OK
                mark = len(lib.messages)
                assert inst.exit() == ERROR, (name, bad)
                msgs = [m for st, m in inst.messages(mark) if st == ERROR]
                assert msgs, (name, bad)
                text = msgs[0]
                assert f"{name} = {bad!r}" in text, text
                if math.isfinite(bad):
                    assert p.range_text() in text, text
                # the instance stopped: later calls are refused with fmi2Error, never fatal
                assert inst.step(0.0, H) == ERROR
                st, vals = inst.get(*outs)
                assert st == ERROR
                assert inst.terminate() in (OK, ERROR)
            finally:
                inst.free()
            checked += 1
    assert checked >= 2 * len(bounded_parameters(lib))


def test_closed_bounds_and_defaults_are_accepted(lib):
    for name, p in bounded_parameters(lib):
        for good in [x for x, closed in ((p.lower, not p.lower_open), (p.upper, not p.upper_open))
                     if x is not None and closed]:
            inst = lib.instantiate("edge")
            try:
                assert inst.initialize({name: good}) == OK, (name, good, inst.messages())
            finally:
                inst.free()


def test_a_good_instance_next_to_a_bad_one_is_unaffected(lib):
    bounded = bounded_parameters(lib)
    if not bounded:
        pytest.skip("no bounded parameter")
    name, p = bounded[0]
    good, bad = lib.instantiate("good"), lib.instantiate("bad")
    try:
        assert bad.initialize({name: invalid_values(p)[0]}) == ERROR
        assert good.initialize() == OK
        assert good.step(0.0, H) == OK
        st, vals = good.get(*_outputs(lib))
        assert st == OK and all_finite(vals)
    finally:
        good.free()
        bad.free()


# --- non-finite inputs ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_is_rejected_with_a_message(lib, bad):
    inputs = lib.names("input")
    if not inputs:
        pytest.skip("no inputs")
    outs = _outputs(lib)
    inst = lib.instantiate("nonfinite")
    try:
        assert inst.initialize() == OK
        st0, before = inst.get(*outs)
        assert st0 == OK
        for name in inputs:
            mark = len(lib.messages)
            assert inst.set(**{name: bad}) == ERROR, name
            msgs = [m for st, m in inst.messages(mark) if st == ERROR]
            assert msgs and f"{name} = {bad!r}" in msgs[0], msgs
            # the input kept its previous value: outputs unchanged and finite, the instance goes on
            st, vals = inst.get(*outs)
            assert st == OK and vals == before
        # a mixed call: the finite values are taken, the non-finite one rejected
        assert inst.set(**{inputs[0]: 0.1, inputs[-1]: bad}) == ERROR
        assert inst.step(0.0, H) == OK
        st, vals = inst.get(*outs)
        assert st == OK and all_finite(vals)
    finally:
        inst.terminate()
        inst.free()


@pytest.mark.parametrize("mag", [1e9, -1e9, 1e300])
def test_extreme_finite_inputs_never_crash(lib, mag):
    inputs = lib.names("input")
    if not inputs:
        pytest.skip("no inputs")
    outs = _outputs(lib)
    inst = lib.instantiate("extreme")
    try:
        assert inst.initialize() == OK
        statuses = [inst.set(**{n: mag for n in inputs})]
        t = 0.0
        for _ in range(5):
            st, vals = inst.get(*outs)
            statuses.append(st)
            if st == OK:
                assert all_finite(vals), vals
            statuses.append(inst.step(t, H))
            t += H
        st, vals = inst.get(*outs)
        statuses.append(st)
        if st == OK:
            assert all_finite(vals), vals
        assert FATAL not in statuses and set(statuses) <= {OK, ERROR}, statuses
        if ERROR in statuses:
            assert any(s == ERROR for s, _ in inst.messages())
    finally:
        inst.free()


def test_plant_state_becoming_non_finite_is_an_error(fmus):
    lib = library(fmus["RobotArmPlant"])
    inst = lib.instantiate("blowup")
    outs = _outputs(lib)
    try:
        assert inst.initialize({"max_step": 1.0}) == OK
        assert inst.set(tau1=1e300, tau2=-1e300) == OK
        statuses, t = [], 0.0
        for _ in range(10):
            statuses.append(inst.step(t, 1.0))
            t += 1.0
            st, vals = inst.get(*outs)
            assert st == ERROR or all_finite(vals), (st, vals)
            if statuses[-1] == ERROR:
                break
        assert statuses[-1] == ERROR and FATAL not in statuses, statuses
        text = [m for s, m in inst.messages() if s == ERROR][0]
        assert "non-finite" in text and "t = " in text, text
        # after the error: outputs are never handed out as OK non-finite values, steps refused
        st, vals = inst.get(*outs)
        assert st == ERROR or all_finite(vals)
        assert inst.step(t, 1.0) == ERROR
    finally:
        inst.free()


def test_controller_non_finite_torque_is_an_error(fmus):
    """Finite but huge inputs that make the law overflow: fmi2Error, never a non-finite OK output."""
    for model in ("ProposedANFTSMC", "ANFTSMC16", "FNTSMC17", "SFSMC21"):
        lib = library(fmus[model])
        inst = lib.instantiate("overflow")
        try:
            assert inst.initialize() == OK
            assert inst.set(q1=1e300, dq1=1e300, q2=-1e300, dq2=1e300) == OK
            st, vals = inst.get(*_outputs(lib))
            assert st == ERROR or all_finite(vals), (model, st, vals)
            st2, vals2 = inst.get(*_outputs(lib))
            assert st2 == ERROR or all_finite(vals2), (model, st2, vals2)
            st3 = inst.step(0.0, H)
            assert st3 in (OK, ERROR)
            st4, vals4 = inst.get(*_outputs(lib))
            assert st4 == ERROR or all_finite(vals4), (model, st4, vals4)
        finally:
            inst.free()


def test_bad_step_size_is_an_error(lib):
    inst = lib.instantiate("badstep")
    try:
        assert inst.initialize() == OK
        for h in (0.0, -1e-3, math.nan, math.inf):
            other = lib.instantiate("badstep2")
            try:
                assert other.initialize() == OK
                assert other.step(0.0, h) == ERROR, h
            finally:
                other.free()
        assert inst.step(0.0, H) == OK
    finally:
        inst.free()
