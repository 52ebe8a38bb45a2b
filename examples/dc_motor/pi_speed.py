"""PI speed controller FMU: voltage = clamp(kp e + integral, v_min, v_max), e = speed_ref - speed; the
integral (ki e, forward Euler over each step) is held while the output is saturated and e would drive
it further into saturation (conditional-integration anti-windup)."""

from fmikit.spec import FmuSpec, Input, Output, Parameter


class PISpeedController:
    def __init__(self, kp, ki, v_min, v_max):
        if not v_min < v_max:     # a relation: the bounds of each are the spec's
            raise ValueError(f"v_min = {v_min!r}, v_max = {v_max!r}: v_min must be below v_max")
        self.kp, self.ki, self.v_min, self.v_max = kp, ki, v_min, v_max
        self.integral = 0.0                         # integral term (V)

    def outputs(self, time, inputs):
        error = inputs[0] - inputs[1]
        return (min(max(self.kp * error + self.integral, self.v_min), self.v_max),)

    def step(self, time, step, inputs):
        error = inputs[0] - inputs[1]
        unclamped = self.kp * error + self.integral
        if not ((unclamped >= self.v_max and error > 0) or (unclamped <= self.v_min and error < 0)):
            self.integral += self.ki * error * step

    def get_state(self):
        return self.integral

    def set_state(self, state):
        self.integral = float(state)


SPEC = FmuSpec(
    "PISpeedController",
    description="PI speed controller with output saturation and conditional-integration anti-windup",
    model=lambda p: PISpeedController(**p),
    parameters=[Parameter("kp", 100.0, "V.s/rad", "proportional gain", min=0.0),
                Parameter("ki", 200.0, "V/rad", "integral gain", min=0.0),
                Parameter("v_min", -24.0, "V", "lowest output voltage (< v_max)"),
                Parameter("v_max", 24.0, "V", "highest output voltage (> v_min)")],
    inputs=[Input("speed_ref", "rad/s", "speed reference"), Input("speed", "rad/s", "measured speed")],
    outputs=[Output("voltage", "V", "armature voltage command")],
    eager_outputs=False,      # evaluated when read, after the step's inputs are set
    default_experiment=(0.0, 1.0, 1e-3),
)
