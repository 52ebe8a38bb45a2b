"""A spec with a parameter, an input, an output and a local of every FMI 3.0 type (tests/test_fmi3_types.py).

The model is the Python twin of the corpus FMU tests/foreign_fmus/all_types3 (the same names, start
values and equations, bit for bit): with ``n`` the steps taken, for each type T

* numbers: ``y_T = u_T + p_T + n`` (integers wrap at their width), floats ``u + p + n/2`` in their own
  precision (a Float32 sum rounded to float32 at each operation, as C computes it); ``l_T = n``
  (floats ``n/4``);
* Boolean ``y = u xor p``, ``l = n odd``; String ``y = p:u``, ``l = "step n"``; Binary ``y = p`` followed
  by ``u``, ``l`` = n as 8 bytes little-endian; Enumeration ``y = u``, ``l = 1 + n mod 3``.

FMI 2.0 has none of the FMI 3.0-only types: an FMI 2.0 build of this spec is refused, naming them.
"""
import struct

from fmikit.spec import Enumeration, FmuSpec, Input, Local, Output, Parameter

LEVEL = Enumeration("Level", ["low", "mid", "high"])

#: (short name, kind, p start, u start, p bounds), in the order of tests/foreign_fmus/all_types3
TYPES = (
    ("f64", "real", 1.5, 0.25, None),
    ("f32", "float32", 0.1, 0.2, None),
    ("i8", "int8", 120, 7, (-100, 120)),
    ("u8", "uint8", 250, 5, None),
    ("i16", "int16", -32000, -768, None),
    ("u16", "uint16", 1000, 0, (1, 1000)),
    ("i32", "integer", 2147483647, 0, None),
    ("u32", "uint32", 4000000000, 294967295, None),
    ("i64", "int64", 9007199254740993, 0, None),
    ("u64", "uint64", 18446744073709551615, 0, None),
    ("b", "bool", True, False, None),
    ("s", "string", "p", "u", None),
    ("bin", "binary", b"\x00\xff\x10", b"\xab\xcd", None),
    ("e", "enumeration", 2, 3, None),
)
#: the integer kinds' (bits, signed)
WIDTHS = {"int8": (8, True), "uint8": (8, False), "int16": (16, True), "uint16": (16, False),
          "integer": (32, True), "uint32": (32, False), "int64": (64, True), "uint64": (64, False)}


def wrapped(x, kind):
    """``x`` modulo 2^bits, in the range of integer ``kind`` (two's complement for the signed ones)."""
    bits, signed = WIDTHS[kind]
    x %= 1 << bits
    return x - (1 << bits) if signed and x >= 1 << (bits - 1) else x


def float32(x):
    """``x`` rounded to the nearest float32 (a C float)."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def output(kind, p, u, n):
    if kind == "real":
        return u + p + n * 0.5
    if kind == "float32":
        return float32(float32(u + p) + float32(n * 0.5))
    if kind in WIDTHS:
        return wrapped(u + p + n, kind)
    return {"bool": lambda: u != p, "string": lambda: f"{p}:{u}", "binary": lambda: p + u,
            "enumeration": lambda: u}[kind]()


def local(kind, n):
    if kind == "real":
        return n * 0.25
    if kind == "float32":
        return float32(n * 0.25)
    if kind in WIDTHS:
        return wrapped(n, kind)
    return {"bool": lambda: n % 2 == 1, "string": lambda: f"step {n}", "binary": lambda: n.to_bytes(8, "little"),
            "enumeration": lambda: 1 + n % 3}[kind]()


class AllTypesModel:
    def __init__(self, p):
        self.p = [p[f"p_{short}"] for short, *_ in TYPES]
        self.steps = 0

    def outputs(self, time, inputs):
        ys = [output(kind, p, u, self.steps) for (_, kind, *_), p, u in zip(TYPES, self.p, inputs)]
        return ys + [local(kind, self.steps) for _, kind, *_ in TYPES]

    def step(self, time, step, inputs):
        self.steps += 1

    def get_state(self):
        return self.steps

    def set_state(self, state):
        self.steps = int(state)


def _enumeration(kind):
    return {"enumeration": LEVEL} if kind == "enumeration" else {}


SPEC = FmuSpec(
    "AllTypes",
    description="a parameter, input, output and local of every FMI 3.0 type",
    model=AllTypesModel,
    parameters=[Parameter(f"p_{short}", p, description=f"{kind} parameter", kind=kind,
                          min=bounds and bounds[0], max=bounds and bounds[1], **_enumeration(kind))
                for short, kind, p, _u, bounds in TYPES],
    inputs=[Input(f"u_{short}", description=f"{kind} input", kind=kind, start=u, **_enumeration(kind))
            for short, kind, _p, u, _b in TYPES],
    outputs=[Output(f"y_{short}", description=f"{kind} output", kind=kind, depends=(f"u_{short}",),
                    **_enumeration(kind)) for short, kind, *_ in TYPES],
    locals=[Local(f"l_{short}", description=f"{kind} local", kind=kind, **_enumeration(kind))
            for short, kind, *_ in TYPES],
    default_experiment=(0.0, 1.0, 0.1),
)
