"""A load dropped onto a floor: m dv/dt = F - m g, dh/dt = v, and at h = 0 (a state event) it bounces,
v -> -e v; released at t_release (a time event); a bounce slower than v_min leaves it at rest there."""
import math

from fmikit.spec import (RK4, ContinuousState, EventIndicator, FmuSpec, Input, Local, Output,
                         Parameter)


class BouncingLoad:
    def __init__(self, m, g, e, h_start, t_release, v_min):
        self.m, self.g, self.e, self.t_release, self.v_min = m, g, e, t_release, v_min
        self.h, self.v = h_start, 0.0             # height above the floor (m), velocity upwards (m/s)
        self.released = t_release <= 0.0          # held until t_release
        self.resting = False                      # on the floor for good

    def outputs(self, time, inputs):
        return (self.h, self.v, self.acceleration(inputs[0]))

    def acceleration(self, force):
        if self.resting or not self.released:
            return 0.0
        return force / self.m - self.g

    def derivatives(self, time, states, inputs):
        return (states[1], self.acceleration(inputs[0]))

    def event_indicators(self, time, states, inputs):
        return (states[0],)

    def on_event(self, time, states, inputs):
        h, v = states
        if not self.released and time >= self.t_release:
            self.released = True
        if h <= 0.0 and v < 0.0:                  # at the floor, moving down: the bounce
            h, v = 0.0, -self.e * v
            if v < self.v_min:
                v, self.resting = 0.0, True
        return (h, v)

    def next_event_time(self, time):
        return math.inf if self.released else self.t_release

    def get_state(self):
        return [self.h, self.v, self.released, self.resting]

    def set_state(self, state):
        self.h, self.v = float(state[0]), float(state[1])
        self.released, self.resting = bool(state[2]), bool(state[3])


SPEC = FmuSpec(
    "BouncingLoad",
    description="A load dropped onto a floor under gravity and a lift force, bouncing with a coefficient of "
                "restitution (a state event), released at t_release (a time event)",
    model=lambda p: BouncingLoad(**p),
    parameters=[Parameter("m", 10.0, "kg", "mass of the load (> 0)", min=0.0, min_open=True),
                Parameter("g", 9.81, "m/s2", "gravitational acceleration (> 0)", min=0.0, min_open=True),
                Parameter("e", 0.8, "1", "coefficient of restitution, the speed kept at a bounce", min=0.0,
                          max=1.0, max_open=True),
                Parameter("h_start", 1.0, "m", "height of the load while it is held", min=0.0),
                Parameter("t_release", 0.0, "s", "time the load is released", min=0.0),
                Parameter("v_min", 0.01, "m/s", "a bounce slower than this leaves the load at rest (> 0)",
                          min=0.0, min_open=True)],
    inputs=[Input("F", "N", "lift force on the load, upwards")],
    outputs=[Output("h", "m", "height of the load above the floor", depends=()),
             Output("v", "m/s", "velocity of the load, upwards", depends=())],
    locals=[Local("a", "m/s2", "acceleration of the load, upwards")],
    evaluate=lambda load, time, inputs: load.outputs(time, inputs),
    states=[ContinuousState("h", nominal=1.0, derivative="v", depends=("v",)),
            ContinuousState("v", nominal=1.0, depends=("F",))],
    indicators=[EventIndicator("floor_gap", "m", "height above the floor: the load bounces where it reaches 0")],
    on_event=lambda load, time, states, inputs: load.on_event(time, states, inputs),
    next_event_time=lambda load, time: load.next_event_time(time),
    advance=RK4(max_step=1e-3),
    default_experiment=(0.0, 3.0, 1e-3),
)
