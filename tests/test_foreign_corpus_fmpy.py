"""The corpus FMUs the master is judged on (terminator3, discarder, bouncing_ball_me, bouncing_ball_me3,
van_der_pol, van_der_pol3, structural_arrays3 in tests/foreign_fmus/) meet the standard as fmpy reads it and
do in fmpy what their descriptions say (discarder's refused step is not run in fmpy: fmpy repeats it
forever); the FMI 2.0 and FMI 3.0 twins give the same rows."""
import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

import foreign_fmus

MINE = ("terminator3", "discarder", "bouncing_ball_me", "bouncing_ball_me3", "van_der_pol", "van_der_pol3",
        "structural_arrays3")


def bounce_times(h0=1.0, g=9.81, e=0.7, v_min=0.1):
    """The analytic bounce times of the corpus ball dropped from h0 at rest, up to the bounce it rests at."""
    t = math.sqrt(2 * h0 / g)
    v, times = g * t, [t]
    while e * v >= v_min:
        v *= e
        t += 2 * v / g
        times.append(t)
    return times


@pytest.mark.parametrize("name", MINE)
def test_fmpy_validates(name):
    assert validate_fmu(str(foreign_fmus.build(name))) == []


def test_terminator3_ends_where_it_asks_in_fmpy():
    rows = simulate_fmu(str(foreign_fmus.build("terminator3")), output_interval=0.1, stop_time=10.0)
    assert len(rows) == 89 and rows["time"][-1] == pytest.approx(8.8) and rows["x"][-1] == pytest.approx(8.8)


@pytest.mark.parametrize("name", ["bouncing_ball_me", "bouncing_ball_me3"])
def test_the_balls_bounce_at_the_analytic_times_in_fmpy(name):
    """Rows at the events (record_events): the first after each bounce is at its time. With v_min 0.5 m/s the
    ball rests after 7 bounces: below that speed the fixed absolute tolerance (rtol x nominal 1) makes the
    time error grow as 1/v (1.0e-6 s at the 11th bounce of the default v_min 0.1)."""
    rows = simulate_fmu(str(foreign_fmus.build(name)), relative_tolerance=1e-8, output_interval=0.01, stop_time=3.0,
                        start_values={"v_min": 0.5})
    up = np.flatnonzero(np.diff(rows["bounces"]) > 0) + 1          # the first row after each bounce
    expected = bounce_times(v_min=0.5)
    assert len(up) == len(expected) == 7
    assert np.max(np.abs(rows["time"][up] - expected)) < 1e-6
    assert rows["h"][-1] == 0.0 and rows["v"][-1] == 0.0            # at rest


def test_the_twins_give_the_same_rows_in_fmpy():
    kw = dict(relative_tolerance=1e-8, output_interval=0.01, record_events=False)
    for fmi2, fmi3, start, stop in (("bouncing_ball_me", "bouncing_ball_me3", {"maxBounces": 3}, 3.0),
                                    ("van_der_pol", "van_der_pol3",
                                     {"kickTime": 5.05, "kick": 0.5, "stepEventEvery": 7}, 20.0)):
        a = simulate_fmu(str(foreign_fmus.build(fmi2)), start_values=start, stop_time=stop, **kw)
        b = simulate_fmu(str(foreign_fmus.build(fmi3)), start_values=start, stop_time=stop, **kw)
        assert a.dtype.names == b.dtype.names and len(a) == len(b) > 100
        assert all(np.array_equal(a[k], b[k]) for k in a.dtype.names)
    assert b["stepEvents"][-1] > 100                                 # step events were taken


def test_structural_arrays_are_sized_by_n_in_fmpy():
    rows = simulate_fmu(str(foreign_fmus.build("structural_arrays3")), output_interval=0.1, stop_time=1.0)
    assert rows["x"].shape == (11, 3) and rows["M"].shape == (11, 3, 2)
    assert rows["x"][-1] == pytest.approx([2.0, 4.0, 6.0]) and rows["M"][-1, :, 1] == pytest.approx([2.0, 4.0, 6.0])
