"""Deliberately faulty FMU specs for tests/test_conformance.py: each breaks one conformance property.

The model: an integrator y' = k u (parameter k in [0, 10], input u, output y)."""
import math
import os

from fmikit.spec import FmuSpec, Input, Output, Parameter


class Integrator:
    def __init__(self, k, check=True, abort_above=math.inf, restores=True):
        if check and not (0.0 <= k <= 10.0):
            raise ValueError(f"k = {k!r} is outside the allowed range [0.0, 10.0]")
        self.k, self.y, self.abort_above, self.restores = k, 0.0, abort_above, restores

    def outputs(self, time, inputs):
        return (self.y,)

    def step(self, time, step, inputs):
        if abs(inputs[0]) > self.abort_above:
            os.abort()                        # a crash of the host process
        self.y += self.k * inputs[0] * step

    def get_state(self):
        return self.y

    def set_state(self, state):
        if self.restores:
            self.y = float(state)


class _Unchecked(Parameter):
    """A parameter that accepts any number: the toolkit checks every declared range before the model
    sees a value, so an FMU that does not is made by replacing that check."""

    __slots__ = ()

    def check(self, value, owner=""):
        return float(value)


def _spec(name, check=True, **faults):
    k = (Parameter if check else _Unchecked)("k", 1.0, "1/s", "gain", min=0.0, max=10.0)
    return FmuSpec(name, model=lambda p: Integrator(p["k"], check, **faults), description=f"faulty integrator ({name})",
                   parameters=[k],
                   inputs=[Input("u", "1", "input")], outputs=[Output("y", "1", "integral of k u", depends=())])


UNCHECKED_PARAMETER = _spec("UncheckedParameter", check=False)     # accepts k = nan, -1, 1e6
CRASHES_ON_LARGE_INPUT = _spec("CrashesOnLargeInput", abort_above=1e6)
IGNORES_RESTORED_STATE = _spec("IgnoresRestoredState", restores=False)
