"""Fig. 5 shows what each law declares: its STATES as estimates, its other diagnostics as diagnostics."""
import pytest

pytest.importorskip("matplotlib")

from armcore.controllers.catalog import CONTROLLERS  # noqa: E402
from cosim import figures  # noqa: E402


@pytest.mark.parametrize("key", list(CONTROLLERS))
def test_fig5_signals_come_from_the_law(key):
    law = CONTROLLERS[key]
    estimates, diagnostics = figures.fig5_signals(key)
    assert estimates == [(n, u) for n, u, _ in law.STATES]
    assert [n for n, _ in diagnostics] == [n for n, _, _ in law.DIAGNOSTICS if n not in ("s1", "s2")]


def test_the_gain_xi_is_a_diagnostic_not_an_estimate():
    estimates, diagnostics = figures.fig5_signals("fntsmc17")
    assert estimates == [] and diagnostics == [("xi", "rad/s2")]


def test_display_unit():
    assert figures.display_unit("N.m.s2/rad2") == "N·m·s²/rad²"
    assert figures.display_unit("1") == "1"
