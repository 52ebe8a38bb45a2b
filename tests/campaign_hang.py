"""A test FMU for tests/test_campaign_cluster.py: x' = -rate x by forward Euler, whose step never returns
when rate == HANG_RATE (a hung FMU: the campaign must time the run out and go on)."""
from time import sleep

from fmikit.spec import FmuSpec, Output, Parameter

HANG_RATE = 3.0


class HangingDecay:
    def __init__(self, rate):
        self.rate = rate
        self.x = 1.0

    def outputs(self, time, inputs):
        return (self.x,)

    def step(self, time, step, inputs):
        while self.rate == HANG_RATE:          # never returns: the run must be cut off from outside
            sleep(0.05)                        # blocked, not spinning: the core is the other tests'
        self.x *= 1.0 - self.rate * step


def decay(rate, step, n_steps):
    """x after n_steps steps, as the model computes it (the same operations in the same order)."""
    x = 1.0
    for _ in range(n_steps):
        x *= 1.0 - rate * step
    return x


SPEC = FmuSpec(
    "HangingDecay",
    description="x' = -rate x (forward Euler); the step hangs forever when rate = 3",
    model=lambda p: HangingDecay(**p),
    parameters=[Parameter("rate", 1.0, "1/s", "decay rate", min=0.0)],
    outputs=[Output("x", "1", "the decaying state")],
    default_experiment=(0.0, 1.0, 1e-3),
)
