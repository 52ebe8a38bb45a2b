"""A spec with a parameter, an input, an output and a local of every FMI 3.0 type, written in the compiler's
subset (fmikit.compiler), so that one Python core builds a Python and a native FMI 3.0 FMU
(tests/test_every_type.py compares them bit for bit).

With ``n`` the steps taken and p, u the parameter and the input of each type, every result lies in its
type's range for every value the variables' declarations allow (the conformance suite drives any of them):

* ``y_f64 = u * p + n``, ``y_f32 = u * p + n / 2`` (computed in double, as Python does; rounded to float32
  at the FMI boundary);
* integers wrap by Python's ``%``: ``y_i8 = (u + p + n) % 256 - 128``, ``y_u8 = (u - p + n) % 256``,
  ``y_i16 = (2 u + p) % 65536 - 32768``, ``y_u16 = (u + p - n) % 65536``, ``y_i32 = (u + p + n) % 2**32 -
  2**31``, ``y_u32 = (u + p) % 2**32``, ``y_i64 = u // 2 - p // 4 + n``, ``y_u64 = u // 2 + p // 4 + n``;
* ``y_b = u != p``, ``y_s = u``, ``y_bin = u`` (a String and a Binary are passed on), ``y_e = u if y_b
  else p``;
* the locals count: ``l_f64 = n / 4``, ``l_f32 = n / 8``, ``l_i8 = n % 100 - 3``, ``l_u8 = n % 256``,
  ``l_i16 = n % 30000``, the other integers ``n``, ``l_b = n odd``, ``l_s = p``, ``l_bin = p``,
  ``l_e = 1 + n % 3``.

The UInt64 parameter and input declare ``max = 2**63 - 1``: compiled models hold integers as 64-bit
signed ints (docs/COMPILER.md), and a UInt64 above it would stop the native model where the Python one
goes on. The Int8, Float32 and UInt16 variables declare bounds, so that a value outside them is refused
at fmi3Set* (an input) or at initialization (a parameter). ``p_i16``, ``p_f32``, ``p_u64`` and ``p_bin``
are tunable. ``WIDTHS`` (below) is the spec of an integer or Float32 result outside its type's range.

FMI 2.0 has none of FMI 3.0's Float32, Int8 ... UInt64 (but Int32) and Binary: an FMI 2.0 build of this
spec is refused, naming those variables.
"""
import struct

from fmikit.spec import Enumeration, FmuSpec, Input, Local, Output, Parameter

LEVEL = Enumeration("Level", ["low", "mid", "high"])
U64_MAX = 2 ** 63 - 1

#: (short name, kind, p start, u start, p bounds, u bounds, p tunable), in the FMI 3.0 standard's order
TYPES = (
    ("f64", "real", 1.5, 0.25, None, None, False),
    ("f32", "float32", 0.1, 0.2, (-1e3, 1e3), (-1e30, 1e30), True),
    ("i8", "int8", 20, 7, (-100, 100), (-100, 100), False),
    ("u8", "uint8", 5, 250, None, None, False),
    ("i16", "int16", -30000, -384, None, None, True),
    ("u16", "uint16", 1000, 0, (1, 60000), None, False),
    ("i32", "integer", 2147483000, 0, None, None, False),
    ("u32", "uint32", 4000000000, 200000000, None, None, False),
    ("i64", "int64", 9007199254740993, -2 ** 63, None, None, False),
    ("u64", "uint64", U64_MAX, 8, (0, U64_MAX), (0, U64_MAX), True),
    ("b", "bool", True, False, None, None, False),
    ("s", "string", "p", "u", None, None, False),
    ("bin", "binary", b"\x00\xff\x10", b"\xab\xcd", None, None, True),
    ("e", "enumeration", 2, 3, None, None, False),
)
SHORT = tuple(t[0] for t in TYPES)


def float32(x):
    """``x`` rounded to the nearest float32 (a C float)."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


class EveryType:
    def __init__(self, f64, f32, i8, u8, i16, u16, i32, u32, i64, u64, b, s, binary, e):
        self.f64 = f64
        self.f32 = f32
        self.i8 = i8
        self.u8 = u8
        self.i16 = i16
        self.u16 = u16
        self.i32 = i32
        self.u32 = u32
        self.i64 = i64
        self.u64 = u64
        self.b = b
        self.s = s
        self.binary = binary
        self.e = e
        self.steps = 0

    def set_parameter(self, name, value):
        if name == "p_f32":
            self.f32 = value
        if name == "p_i16":
            self.i16 = value
        if name == "p_u64":
            self.u64 = value
        if name == "p_bin":
            self.binary = value

    def get_state(self):
        return self.steps

    def set_state(self, state):
        self.steps = state


def make(p):
    return EveryType(p["p_f64"], p["p_f32"], p["p_i8"], p["p_u8"], p["p_i16"], p["p_u16"], p["p_i32"], p["p_u32"],
                     p["p_i64"], p["p_u64"], p["p_b"], p["p_s"], p["p_bin"], p["p_e"])


def evaluate(m, time, inputs):
    f64, f32, i8, u8, i16, u16, i32, u32, i64, u64, b, s, binary, e = inputs
    n = m.steps
    differ = b != m.b
    return (f64 * m.f64 + n, f32 * m.f32 + n / 2, (i8 + m.i8 + n) % 256 - 128, (u8 - m.u8 + n) % 256,
            (2 * i16 + m.i16) % 65536 - 32768, (u16 + m.u16 - n) % 65536, (i32 + m.i32 + n) % 4294967296 - 2147483648,
            (u32 + m.u32) % 4294967296, i64 // 2 - m.i64 // 4 + n, u64 // 2 + m.u64 // 4 + n, differ, s, binary,
            e if differ else m.e,
            # the locals
            n / 4, n / 8, n % 100 - 3, n % 256, n % 30000, n, n, n, n, n, n % 2 == 1, m.s, m.binary, 1 + n % 3)


def advance(m, time, step, inputs):
    m.steps += 1


def _bounds(b):
    return {} if b is None else {"min": b[0], "max": b[1]}


def _enumeration(kind):
    return {"enumeration": LEVEL} if kind == "enumeration" else {}


SPEC = FmuSpec(
    "EveryType",
    description="a parameter, input, output and local of every FMI 3.0 type, compiled to C",
    model=make,
    evaluate=evaluate,
    advance=advance,
    parameters=[Parameter(f"p_{short}", p, description=f"{kind} parameter", kind=kind, tunable=tunable,
                          **_bounds(pb), **_enumeration(kind))
                for short, kind, p, _u, pb, _ub, tunable in TYPES],
    inputs=[Input(f"u_{short}", description=f"{kind} input", kind=kind, start=u, **_bounds(ub), **_enumeration(kind))
            for short, kind, _p, u, _pb, ub, _t in TYPES],
    outputs=[Output(f"y_{short}", description=f"{kind} output", kind=kind, depends=(f"u_{short}",) +
                    (("u_b",) if short == "e" else ()), **_enumeration(kind)) for short, kind, *_ in TYPES],
    locals=[Local(f"l_{short}", description=f"{kind} local", kind=kind, **_enumeration(kind))
            for short, kind, *_ in TYPES],
    default_experiment=(0.0, 1.0, 0.1),
)


# --- the integer types' edges ----------------------------------------------------------------------------

#: the integer types (Int32 is the spec's "integer") and Float32, in the FMI 3.0 standard's order
INTEGERS = tuple((short, kind) for short, kind, *_ in TYPES if kind not in ("real", "float32", "bool", "string",
                                                                            "binary", "enumeration"))
BOUNDED = (("f32", "float32"),) + INTEGERS


class Widths:
    def __init__(self):
        self.unused = 0


def widths(m, time, inputs):
    (a_f32, b_f32, a_i8, b_i8, a_u8, b_u8, a_i16, b_i16, a_u16, b_u16, a_i32, b_i32, a_u32, b_u32, a_i64, b_i64,
     a_u64, b_u64) = inputs
    return (a_f32 + b_f32, a_f32 - b_f32, a_i8 + b_i8, a_i8 - b_i8, a_u8 + b_u8, a_u8 - b_u8, a_i16 + b_i16, a_i16 - b_i16, a_u16 + b_u16,
            a_u16 - b_u16, a_i32 + b_i32, a_i32 - b_i32, a_u32 + b_u32, a_u32 - b_u32, a_i64 + b_i64, a_i64 - b_i64,
            a_u64 + b_u64, a_u64 - b_u64)


def _no_step(m, time, step, inputs):
    m.unused = 0


#: s_T = a + b and d_T = a - b of each integer type T and of Float32: a result outside T's range stops the model
WIDTHS = FmuSpec(
    "IntegerWidths",
    description="the sum and the difference of two inputs of each integer type and of Float32",
    model=lambda p: Widths(),
    evaluate=widths,
    advance=_no_step,
    inputs=[Input(f"{c}_{short}", description=f"{kind} input", kind=kind) for short, kind in BOUNDED for c in "ab"],
    outputs=[Output(f"{c}_{short}", description=f"a {'+' if c == 's' else '-'} b", kind=kind,
                    depends=(f"a_{short}", f"b_{short}")) for short, kind in BOUNDED for c in "sd"],
    default_experiment=(0.0, 1.0, 0.1),
)
