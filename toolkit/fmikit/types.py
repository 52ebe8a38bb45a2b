"""The one table of FMI variable types: every other type table of fmikit is derived from it.

One :class:`FmiType` row per type a variable may have. A row says, for its type:

* ``kind``: the name a spec gives it (``Parameter("k", 1.0, kind="real")``), also the key the binding, the
  master and the recorder use for it;
* ``fmi2`` / ``fmi3``: the element of the model description (``<Real>`` / ``<Float64 ...>``); ``fmi2`` is
  None for the FMI 3.0 types that FMI 2.0 does not have (an FMI 2.0 build of a spec that uses one is an
  error naming the variable);
* ``call2`` / ``call3``: the ``<T>`` of the fmi2Get<T>/fmi2Set<T> and fmi3Get<T>/fmi3Set<T> functions that read
  and set it (an FMI 2.0 Enumeration is read as an Integer, an FMI 3.0 one as an Int64);
* ``c2`` / ``c3``: the C type of one value in those calls (``fmi2Boolean`` is an int, ``fmi3Boolean`` a
  C bool); ``ctypes2`` / ``ctypes3``: the name of the matching :mod:`ctypes` type;
* ``python``: the Python type of a value (float, int, bool, str, bytes);
* ``dtype``: the numpy dtype of the master's buffers and of the recorder's columns (``"O"``: objects);
* ``bits``, ``signed``: the width of an integer (``lo``, ``hi``: its range) or of a float; 0 for the others;
* ``ordered``: values are numbers that may have ``min``/``max``;
* ``start``: the start value a spec gives an input that declares none (None: no default, as an
  Enumeration's, whose first item it is);
* ``native``: the type of the native layer's variable table (``FMIKIT_REAL``, ...: the rows of
  ``FMIKIT_TYPES`` in ``fmikit/native/cs/fmikit_model.h``, which say where the layer keeps its values).

Importers (:mod:`fmikit.binding`, the master, :mod:`fmikit.check`, the conformance suite) name a type by
:attr:`FmiType.name`: its FMI 2.0 name where FMI 2.0 has the type (a Float64 is a "Real", an Int32 an
"Integer"), else its FMI 3.0 name ("Float32", "UInt64", "Binary"), so that one name serves both versions.

The module imports nothing but the standard library: it is bundled into every Python FMU (with
:mod:`fmikit.spec`). The C twins of these rows (the native layer's and the Python binary's type lists) are
checked against it by the tests.
"""
import math
import numbers
from typing import NamedTuple

#: the largest finite float32 (C's FLT_MAX), as a double
FLT_MAX = float.fromhex("0x1.fffffep+127")


class FmiType(NamedTuple):
    kind: str
    fmi2: "str | None"
    fmi3: str
    call2: "str | None"
    call3: str
    c2: "str | None"
    c3: str
    ctypes2: "str | None"
    ctypes3: str
    python: type
    dtype: str
    bits: int
    signed: bool
    ordered: bool
    start: object
    native: "str | None" = None

    def text(self, value):
        """``value`` as a model description writes it (a Real by ``repr``, a Boolean as ``true``/``false``,
        a Binary in hexadecimal)."""
        if self.python is float:
            return repr(float(value))
        if self.python is bool:
            return "true" if value else "false"
        if self.python is bytes:
            return bytes(value).hex()
        return value if self.python is str else str(int(value))

    def parse(self, text):
        """The value of one model-description text of this type (the inverse of :meth:`text`; a Boolean
        also as ``1``/``0``); ValueError when it is not one."""
        if self.python is float:
            return float(text)
        if self.python is bool:
            if text in ("true", "1"):
                return True
            if text in ("false", "0"):
                return False
            raise ValueError(f"{text!r} is not a Boolean (true or false)")
        if self.python is bytes:
            return bytes.fromhex(text)
        return text if self.python is str else int(text)

    def sample(self, rng, lower=None, upper=None):
        """A value of this type drawn with ``rng`` (a :class:`random.Random`) within ``[lower, upper]`` (None:
        the type's own range; a float type's default range is [-1e3, 1e3], finite)."""
        if self.python is bool:
            return rng.random() < 0.5
        if self.python is str:
            return "".join(rng.choice("abcxyz _-.019") for _ in range(rng.randrange(12)))
        if self.python is bytes:
            return bytes(rng.randrange(256) for _ in range(rng.randrange(12)))
        if self.python is int:
            lo = self.lo if lower is None else max(self.lo, int(lower))
            hi = self.hi if upper is None else min(self.hi, int(upper))
            return rng.randint(lo, hi)
        lo = -1e3 if lower is None else float(lower)
        hi = 1e3 if upper is None else float(upper)
        x = lo + (hi - lo) * rng.random()
        return self.rounded(x) if self.bits == 32 else x

    def rounded(self, x):
        """``x`` as a value of this float type holds it (a Float32 rounds to the nearest float32)."""
        if self.bits == 32:
            import struct
            return struct.unpack("<f", struct.pack("<f", x))[0]
        return float(x)

    def convert(self, value):
        """``value`` in this type's Python type, or None when it is not a value of this type's sort: a float
        type takes a number (not a bool, not a text), an integer type an integral number (not a bool), a
        Boolean a bool or 0/1, a String a str, a Binary bytes (or a bytearray, memoryview). The type's range
        is :meth:`contains`' concern, so a float is returned unrounded. Numbers of other libraries that
        say what they are (:mod:`numbers`: a numpy int64 is an Integral) are taken as such."""
        if self.python is float:
            if isinstance(value, (bool, str, bytes)):
                return None
            try:
                return float(value)
            except (TypeError, ValueError, OverflowError):
                return None
        if self.python is int:
            if isinstance(value, bool) or not isinstance(value, numbers.Real) or value != value \
                    or value in (math.inf, -math.inf) or int(value) != value:
                return None
            return int(value)
        if self.python is bool:
            try:
                ok = not isinstance(value, (str, bytes)) and bool(value in (0, 1))
            except (TypeError, ValueError):
                ok = False
            return bool(value) if ok else None
        if self.python is bytes:
            return bytes(value) if isinstance(value, (bytes, bytearray, memoryview)) else None
        return value if isinstance(value, str) else None

    def contains(self, x):
        """True when ``x`` (a value :meth:`convert` gave) lies within the type's own range: a float is finite
        (a Float32 within +-FLT_MAX), an integer within [:attr:`lo`, :attr:`hi`]."""
        if self.python is float:
            return -FLT_MAX <= x <= FLT_MAX if self.bits == 32 else x - x == 0.0
        return self.lo <= x <= self.hi if self.python is int else True

    @property
    def bounds(self):
        """(lower, upper): the type's own range as a spec's bounds write it, None for an end that no finite
        value passes (a Float64's: finiteness alone); (None, None) for the types without an order."""
        if self.python is float:
            return (-FLT_MAX, FLT_MAX) if self.bits == 32 else (None, None)
        return (self.lo, self.hi)

    @property
    def stored(self):
        """Where the native layer keeps a value of this type (the storage column of ``FMIKIT_TYPES`` in
        ``fmikit/native/cs/fmikit_model.h``): "double" (its table of doubles: the floats, the Boolean, the
        32-bit Integer and the Enumeration), "cell" (a 64-bit integer cell: Int8 ... UInt64), "text" (a
        String) or "bytes" (a Binary)."""
        if self.python in (str, bytes):
            return "text" if self.python is str else "bytes"
        return "cell" if self.is_integer and self.fmi2 is None else "double"

    @property
    def name(self):
        """The importers' name of the type: FMI 2.0's where FMI 2.0 has it, else FMI 3.0's."""
        return self.fmi2 or self.fmi3

    @property
    def is_float(self):
        return self.python is float

    @property
    def is_integer(self):
        """An integer type of a fixed width (Enumerations included: their values are integers)."""
        return self.python is int

    @property
    def lo(self):
        """The smallest value of an integer type (None for the others)."""
        if not self.is_integer:
            return None
        return -(1 << (self.bits - 1)) if self.signed else 0

    @property
    def hi(self):
        """The largest value of an integer type (None for the others)."""
        if not self.is_integer:
            return None
        return (1 << (self.bits - 1)) - 1 if self.signed else (1 << self.bits) - 1


def _float(kind, fmi2, fmi3, c2, c3, ctypes_, dtype, bits, native=None):
    return FmiType(kind, fmi2, fmi3, fmi2, fmi3, c2, c3, ctypes_ if fmi2 else None, ctypes_, float, dtype,
                   bits, True, True, 0.0, native)


def _int(kind, fmi3, bits, signed, fmi2=None, c2=None, ctypes2=None, native=None):
    c3 = f"fmi3{fmi3}"
    return FmiType(kind, fmi2, fmi3, fmi2, fmi3, c2, c3, ctypes2, f"c_{'' if signed else 'u'}int{bits}", int,
                   f"{'i' if signed else 'u'}{bits // 8}", bits, signed, True, 0, native)


#: every type, in the order of the FMI 3.0 standard's list (Float64 first)
TYPES = (
    _float("real", "Real", "Float64", "fmi2Real", "fmi3Float64", "c_double", "f8", 64, "FMIKIT_REAL"),
    _float("float32", None, "Float32", None, "fmi3Float32", "c_float", "f4", 32, "FMIKIT_FLOAT32"),
    _int("int8", "Int8", 8, True, native="FMIKIT_INT8"),
    _int("uint8", "UInt8", 8, False, native="FMIKIT_UINT8"),
    _int("int16", "Int16", 16, True, native="FMIKIT_INT16"),
    _int("uint16", "UInt16", 16, False, native="FMIKIT_UINT16"),
    _int("integer", "Int32", 32, True, fmi2="Integer", c2="fmi2Integer", ctypes2="c_int", native="FMIKIT_INTEGER"),
    _int("uint32", "UInt32", 32, False, native="FMIKIT_UINT32"),
    _int("int64", "Int64", 64, True, native="FMIKIT_INT64"),
    _int("uint64", "UInt64", 64, False, native="FMIKIT_UINT64"),
    FmiType("bool", "Boolean", "Boolean", "Boolean", "Boolean", "fmi2Boolean", "fmi3Boolean", "c_int", "c_bool",
            bool, "?", 0, False, False, False, "FMIKIT_BOOLEAN"),
    FmiType("string", "String", "String", "String", "String", "fmi2String", "fmi3String", "c_char_p", "c_char_p",
            str, "O", 0, False, False, "", "FMIKIT_STRING"),
    FmiType("binary", None, "Binary", None, "Binary", None, "fmi3Binary", None, "POINTER(c_uint8)", bytes, "O", 0, False,
            False, b"", "FMIKIT_BINARY"),
    # an FMI 2.0 Enumeration is read as an fmi2Integer, an FMI 3.0 one as an fmi3Int64; its item values are
    # kept within 32 bits (``bits``), so that one spec builds both versions
    FmiType("enumeration", "Enumeration", "Enumeration", "Integer", "Int64", "fmi2Integer", "fmi3Int64", "c_int",
            "c_int64", int, "i8", 32, True, True, None, "FMIKIT_ENUMERATION"),
)

#: kind -> row
BY_KIND = {t.kind: t for t in TYPES}
#: FMI 2.0 element name -> row (the types FMI 2.0 has)
BY_FMI2 = {t.fmi2: t for t in TYPES if t.fmi2}
#: FMI 3.0 element name -> row
BY_FMI3 = {t.fmi3: t for t in TYPES}
#: the importers' name (:attr:`FmiType.name`: "Real", "Integer", ..., "Float32", "Binary") -> row
BY_NAME = {t.name: t for t in TYPES}

#: FMI 3.0 variable types fmikit does not read or set, with the reason given where one is met
UNSUPPORTED_FMI3 = {"Clock": "Clock variables belong to Scheduled Execution and clocked partitions, which "
                              "fmikit does not run"}


def article(type_name):
    """A type name with its article: "an Integer", "a Real", "a UInt8" (said "you-int"): the one rule of
    every type message of fmikit (the slave's; the native layer words it alike)."""
    return ("an " if type_name[:1] in "AEIO" else "a ") + type_name


def holds(target, source):
    """True when every value of type ``source`` is a value of type ``target``, exactly: the same type, a
    Float32 into a Float64, an integer into one of a range that contains the source's (an Int8 into an
    Int16, a UInt8 into an Int16, a UInt32 into an Int64, ...). An Enumeration, a Boolean, a String and a
    Binary go only into their own type. The master connects an output to an input when this holds."""
    if target is source:
        return True
    if "enumeration" in (source.kind, target.kind):
        return False
    if source.is_float and target.is_float:
        return source.bits <= target.bits
    if source.is_integer and target.is_integer:
        return target.lo <= source.lo and source.hi <= target.hi
    return False


def by_kind(kind):
    """The row of a spec's ``kind`` (a ValueError listing the kinds otherwise)."""
    try:
        return BY_KIND[kind]
    except KeyError:
        raise ValueError(f"kind {kind!r} must be one of {', '.join(map(repr, BY_KIND))}") from None


def of_variable(fmi_version, element):
    """The row of a model-description variable of type ``element`` ("Real", "Float32", ...) in FMI version
    ``fmi_version`` (2 or 3); None for a type fmikit does not read or set."""
    return (BY_FMI2 if int(fmi_version) == 2 else BY_FMI3).get(element)


def element(row, fmi_version):
    """The model-description element of ``row`` in FMI version ``fmi_version`` (None: FMI 2.0 lacks it)."""
    return row.fmi2 if int(fmi_version) == 2 else row.fmi3


def call(row, fmi_version):
    """The ``<T>`` of the fmi<v>Get<T>/Set<T> functions of ``row`` (None: FMI 2.0 lacks the type)."""
    return row.call2 if int(fmi_version) == 2 else row.call3


def c_type(row, fmi_version):
    """The C type of one value of ``row`` in the get/set calls of FMI version ``fmi_version``."""
    return row.c2 if int(fmi_version) == 2 else row.c3


def ctypes_type(row, fmi_version):
    """The :mod:`ctypes` type of one value of ``row`` in the get/set calls of ``fmi_version``."""
    import ctypes
    name = row.ctypes2 if int(fmi_version) == 2 else row.ctypes3
    if name is None:
        return None
    if name.startswith("POINTER("):          # a Binary value is a pointer to its bytes
        return ctypes.POINTER(getattr(ctypes, name[len("POINTER("):-1]))
    return getattr(ctypes, name)
