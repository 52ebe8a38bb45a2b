"""DC motor FMU: armature circuit and shaft, L di/dt = V - R i - k_e w, J dw/dt = k_t i - b w - T_load,
integrated by RK4 over each communication step (inputs held) in substeps no longer than MAX_SUBSTEP."""
import math

from fmikit.spec import FmuSpec, Input, Output, Parameter

MAX_SUBSTEP = 1e-3   # s: RK4 error ~ (MAX_SUBSTEP / time constant)^5 per substep


class DCMotor:
    def __init__(self, R, L, k_t, k_e, J, b):
        self.R, self.L, self.k_t, self.k_e, self.J, self.b = R, L, k_t, k_e, J, b
        self.i = self.w = 0.0                      # armature current (A), shaft speed (rad/s)

    def step(self, time, step, inputs):
        (v, load), n = inputs, math.ceil(step / MAX_SUBSTEP)
        h, i, w = step / n, self.i, self.w

        def rates(i, w):
            return (v - self.R * i - self.k_e * w) / self.L, (self.k_t * i - self.b * w - load) / self.J
        for _ in range(n):
            a1, b1 = rates(i, w)
            a2, b2 = rates(i + h / 2 * a1, w + h / 2 * b1)
            a3, b3 = rates(i + h / 2 * a2, w + h / 2 * b2)
            a4, b4 = rates(i + h * a3, w + h * b3)
            i, w = i + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4), w + h / 6 * (b1 + 2 * b2 + 2 * b3 + b4)
        self.i, self.w = i, w

    def outputs(self, time, inputs):
        return (self.w, self.i)

    def get_state(self):
        return [self.i, self.w]

    def set_state(self, state):
        self.i, self.w = map(float, state)


SPEC = FmuSpec(
    "DCMotor",
    description="DC motor: armature voltage and load torque in, shaft speed and armature current out (RK4)",
    model=lambda p: DCMotor(**p),
    parameters=[Parameter("R", 1.0, "Ohm", "armature resistance (> 0)", min=0.0, min_open=True),
                Parameter("L", 0.5, "V.s/A", "armature inductance (> 0)", min=0.0, min_open=True),
                Parameter("k_t", 0.01, "N.m/A", "torque constant (> 0)", min=0.0, min_open=True),
                Parameter("k_e", 0.01, "V.s/rad", "back-EMF constant (> 0)", min=0.0, min_open=True),
                Parameter("J", 0.01, "kg.m2", "rotor inertia (> 0)", min=0.0, min_open=True),
                Parameter("b", 0.1, "N.m.s/rad", "viscous friction coefficient (0: none)", min=0.0)],
    inputs=[Input("voltage", "V", "armature voltage"),
            Input("load_torque", "N.m", "load torque opposing the rotation")],
    outputs=[Output("speed", "rad/s", "shaft angular speed", depends=()),
             Output("current", "A", "armature current", depends=())],
    default_experiment=(0.0, 3.0, 1e-3),
)
