"""A test-only model using every construct of the compilable subset (docs/COMPILER.md), at any input:
the compiler tests drive it with special values (+-0, +-inf, NaN, huge, tiny, negative bases of **)."""
import math

from fmikit.spec import FmuSpec, Input, Output, Parameter

SCALE = 2.5                 # module constants
COUNTS = (1, 2, 3)
LIMIT = 1e300


class OutOfRange(ArithmeticError):
    """A model error of this model."""


def clamp(x, lo, hi):
    return min(max(x, lo), hi)


def sign_and_size(x):
    if x > 0.0:
        return 1, abs(x)
    elif x < 0.0:
        return -1, abs(x)
    return 0, 0.0


class Base:
    def __init__(self, gain, offset, hysteresis):
        for name, x in (("gain", gain), ("offset", offset)):
            if not math.isfinite(x):
                raise ValueError(f"{name} = {x!r} is not finite")
        if not (math.isfinite(hysteresis) and hysteresis >= 0):
            raise ValueError(f"hysteresis = {hysteresis!r} must be >= 0")
        self.gain, self.offset, self.hysteresis = gain, offset, hysteresis
        self.on = False
        self.count = 0
        self.history = [0.0] * len(COUNTS)

    def law(self, x, y):
        return self.gain * x + self.offset

    # the model's state for FMU state save/restore (not compiled: the native FMU saves its whole struct)
    def get_state(self):
        return [self.on, self.count, list(self.history)]

    def set_state(self, state):
        self.on, self.count, self.history = bool(state[0]), int(state[1]), [float(v) for v in state[2]]

    def outputs(self, time, inputs):
        x, y, z = inputs
        s, size = sign_and_size(x)
        a = self.law(x, y)
        b = x ** y if x > 0.0 or y == math.floor(clamp(y, -1e15, 1e15)) else -(abs(x) ** y)
        c = x % y if y != 0.0 else (x // 3 if x == x else 0.0)
        d = math.sqrt(size) if size < LIMIT else math.sin(z) + math.cos(z)
        e = math.exp(clamp(z, -700.0, 700.0)) - math.copysign(1.0, x)
        total = 0.0
        for k in range(len(self.history)):
            total += self.history[k] * COUNTS[k]
        i = 0
        while i < 10:
            i += 1
            if i % 2 == 0:
                continue
            if i > 7:
                break
        f = float(s * self.count) + i / 4 + (1 if self.on else 0) + total
        g = max(a, b, -1e308) if not (math.isnan(a) or math.isnan(b)) else 0.0
        h = int(clamp(z, -1e6, 1e6)) // 7 + int(abs(y) < 1e15 and y > -1e15) ** 2
        return (clamp(a, -LIMIT, LIMIT), clamp(g, -LIMIT, LIMIT) if math.isfinite(g) else 0.0,
                clamp(c, -LIMIT, LIMIT) if math.isfinite(c) else -0.0, d if math.isfinite(d) else 1.0,
                clamp(e, -LIMIT, LIMIT), f, float(h) * SCALE)

    def step(self, time, step, inputs):
        x = inputs[0]
        if self.on and x < -self.hysteresis:
            self.on = False
        elif not self.on and x > self.hysteresis:
            self.on = True
        self.count += 1
        self.history[self.count % 3] = x * step if math.isfinite(x) else 0.0
        if x == 1234.5:
            raise OutOfRange(f"x = {x!r} at t = {time!r} s (count {self.count}, on {self.on})")
        if x == -1234.5:
            q = [1.0, 2.0]
            k = self.count + 5
            self.history[0] = q[k - 4]   # IndexError: an internal error with Python's message
        if step > 1e3:
            self.history[1] = 1.0 / (step - step)


class Constructs(Base):
    def law(self, x, y):
        return Base.law(self, x, y) * SCALE - y


SPEC = FmuSpec(
    "CompilerConstructs",
    description="test-only model of the compiler tests",
    model=lambda p: Constructs(**p),
    parameters=[Parameter("gain", 1.5, "1", "gain"), Parameter("offset", -0.25, "1", "offset"),
                Parameter("hysteresis", 0.5, "1", "switching hysteresis")],
    inputs=[Input("x", "1", "x"), Input("y", "1", "y", start=2.0), Input("z", "1", "z")],
    outputs=[Output(n, "1", n) for n in ("a", "g", "c", "d", "e", "f", "h")],
    eager_outputs=False,
)
