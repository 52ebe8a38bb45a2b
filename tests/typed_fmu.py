"""A model with a variable of every FMI 2.0 type and causality fmikit offers (tests/test_types.py).

x' = rate * u (exact over a step, u held), y = x; the discrete outputs are functions of the inputs at
the same instant and of the step count: count_out = count_in + steps, switch_out = switch and enabled,
tag_out = label + ":" + tag, gear_out = gear_in. The local ``steps`` counts the steps; the calculated
parameter ``doubled_rate`` is 2 * rate.
"""
from fmikit.spec import (CalculatedParameter, Enumeration, FmuSpec, Input, Local, Output, Parameter)

GEAR = Enumeration("Gear", ["park", "reverse", "drive"], "Gear selector")


class TypedModel:
    def __init__(self, p):
        self.p = dict(p)
        self.x = p["x_start"]
        self.steps = 0

    def set_parameter(self, name, value):
        self.p[name] = value

    def calculated_parameters(self):
        return (2.0 * self.p["rate"],)

    def outputs(self, time, inputs):
        u, count_in, switch, tag, gear_in = inputs
        return (self.x, count_in + self.steps, bool(switch and self.p["enabled"]),
                f"{self.p['label']}:{tag}", gear_in,
                self.steps, self.p["rate"] * u)

    def step(self, time, step, inputs):
        self.x += step * self.p["rate"] * inputs[0]
        self.steps += 1

    def get_state(self):
        return [self.x, self.steps]

    def set_state(self, state):
        self.x, self.steps = float(state[0]), int(state[1])


class Rate:
    """y = rate * u, rate tunable, nothing else remembered (no get_state: its FMU state is the time and
    the values)."""

    def __init__(self, p):
        self.rate = p["rate"]

    def set_parameter(self, name, value):
        self.rate = value

    def outputs(self, time, inputs):
        return (self.rate * inputs[0],)

    def step(self, time, step, inputs):
        pass


STATELESS = FmuSpec("StatelessRate", model=Rate, parameters=[Parameter("rate", 1.0, "1/s", min=0.0, tunable=True)],
                    inputs=[Input("u")], outputs=[Output("y", "1/s")])


SPEC = FmuSpec(
    "TypedModel",
    description="A variable of every type: Real, Integer, Boolean, String and Enumeration",
    model=TypedModel,
    parameters=[
        Parameter("x_start", 0.0, "m", "initial value of x", min=-10.0, max=10.0),
        Parameter("rate", 1.0, "1/s", "rate of x (tunable, > 0)", min=0.0, max=10.0, min_open=True,
                  tunable=True),
        Parameter("n_max", 5, description="an Integer parameter", kind="integer", min=1, max=100),
        Parameter("enabled", True, description="a Boolean parameter", kind="bool"),
        Parameter("label", "typed", description="a String parameter", kind="string"),
        Parameter("gear", "drive", description="an Enumeration parameter", kind="enumeration",
                  enumeration=GEAR),
    ],
    calculated_parameters=[CalculatedParameter("doubled_rate", "1/s", "2 rate", tunable=True)],
    inputs=[
        Input("u", "m", "a Real input", min=-100.0, max=100.0),
        Input("count_in", description="an Integer input", kind="integer", min=0, max=1000),
        Input("switch", description="a Boolean input", kind="bool"),
        Input("tag", description="a String input", kind="string", start="a"),
        Input("gear_in", description="an Enumeration input", kind="enumeration", enumeration=GEAR),
    ],
    outputs=[
        Output("y", "m", "x", depends=()),
        Output("count_out", description="count_in + steps", kind="integer", depends=("count_in",)),
        Output("switch_out", description="switch and enabled", kind="bool", depends=("switch",)),
        Output("tag_out", description="label:tag", kind="string", depends=("tag",)),
        Output("gear_out", description="gear_in", kind="enumeration", enumeration=GEAR, depends=("gear_in",)),
    ],
    locals=[Local("steps", description="steps taken", kind="integer"),
            Local("dx", "m", "rate * u")],
    default_experiment=(0.0, 1.0, 0.1),
)
