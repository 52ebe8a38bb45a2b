"""A model with a variable of every type and causality, written in the compiler's subset
(fmikit.native.compiler), so that one Python core builds both a Python FMU and a native one
(tests/test_native_types.py compares them).

x' = rate * u (exact over a step for u held: Euler of a constant rate), y = x. The discrete outputs are
functions of the inputs, the parameters and the step count, with CPython's integer semantics (floor
division and modulo of negative numbers):

* count_out = min(count_in // 3 + count_in % 7 + steps, n_max)       (Integer)
* switch_out = switch and enabled                                   (Boolean)
* label_out = label                                                 (String: a String parameter passed on)
* is_fast = label == "fast" or tag != "a"                            (Boolean from String comparisons)
* gear_out = gear_in if enabled else gear                           (Enumeration)

the local ``steps`` counts the steps, the local ``dx`` is rate * u; the calculated parameter
``doubled_rate`` is 2 * rate; ``rate`` is tunable (the model is told with set_parameter).
"""
from fmikit.spec import CalculatedParameter, Enumeration, FmuSpec, Input, Local, Output, Parameter

GEAR = Enumeration("Gear", ["park", "reverse", "drive"], "Gear selector")


class TypedCore:
    def __init__(self, x_start, rate, n_max, enabled, label, gear):
        self.x = x_start
        self.rate = rate
        self.n_max = n_max
        self.enabled = enabled
        self.label = label
        self.gear = gear
        self.fast = label == "fast"
        self.steps = 0

    def set_parameter(self, name, value):
        if name == "rate":
            self.rate = value

    def calculated_parameters(self):
        return (2.0 * self.rate,)

    # what an FMU state must keep (the native FMU keeps the whole struct; the Python one keeps this)
    def get_state(self):
        return [self.x, self.steps]

    def set_state(self, state):
        self.x, self.steps = float(state[0]), int(state[1])


def make(p):
    return TypedCore(p["x_start"], p["rate"], p["n_max"], p["enabled"], p["label"], p["gear"])


def evaluate(m, time, inputs):
    u, count_in, switch, tag, gear_in = inputs
    count_out = min(count_in // 3 + count_in % 7 + m.steps, m.n_max)
    gear_out = gear_in if m.enabled else m.gear
    return (m.x, count_out, switch and m.enabled, m.label, m.fast or tag != "a", gear_out,
            m.steps, m.rate * u)


def advance(m, time, step, inputs):
    m.x = m.x + step * m.rate * inputs[0]
    m.steps += 1


SPEC = FmuSpec(
    "TypedNative",
    description="A variable of every type (Real, Integer, Boolean, String, Enumeration), compiled to C",
    model=make,
    evaluate=evaluate,
    advance=advance,
    parameters=[
        Parameter("x_start", 0.0, "m", "initial value of x", min=-10.0, max=10.0),
        Parameter("rate", 1.0, "1/s", "rate of x (tunable, > 0)", min=0.0, max=10.0, min_open=True,
                  tunable=True),
        Parameter("n_max", 50, description="an Integer parameter: the cap of count_out", kind="integer",
                  min=1, max=100),
        Parameter("enabled", True, description="a Boolean parameter", kind="bool"),
        Parameter("label", "typed", description="a String parameter", kind="string"),
        Parameter("gear", "drive", description="an Enumeration parameter", kind="enumeration",
                  enumeration=GEAR),
    ],
    calculated_parameters=[CalculatedParameter("doubled_rate", "1/s", "2 rate", tunable=True)],
    inputs=[
        Input("u", "m", "a Real input", min=-100.0, max=100.0),
        Input("count_in", description="an Integer input", kind="integer", min=-1000, max=1000),
        Input("switch", description="a Boolean input", kind="bool"),
        Input("tag", description="a String input", kind="string", start="a"),
        Input("gear_in", description="an Enumeration input", kind="enumeration", enumeration=GEAR),
    ],
    outputs=[
        Output("y", "m", "x", depends=()),
        Output("count_out", description="min(count_in // 3 + count_in % 7 + steps, n_max)", kind="integer",
               depends=("count_in",)),
        Output("switch_out", description="switch and enabled", kind="bool", depends=("switch",)),
        Output("label_out", description="label", kind="string", depends=()),
        Output("is_fast", description="label == 'fast' or tag != 'a'", kind="bool", depends=("tag",)),
        Output("gear_out", description="gear_in if enabled else gear", kind="enumeration", enumeration=GEAR,
               depends=("gear_in",)),
    ],
    locals=[Local("steps", description="steps taken", kind="integer"),
            Local("dx", "m/s", "rate * u")],
    default_experiment=(0.0, 1.0, 0.1),
)
