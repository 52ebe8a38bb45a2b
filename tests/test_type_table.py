"""fmikit.types, the one type table, against the FMI headers as fmpy declares them."""
import ctypes
import math
import random
import re
from pathlib import Path

import fmpy.fmi2
import fmpy.fmi3
import numpy as np
import pytest

from fmikit import types


def test_every_fmi3_type_once():
    assert [t.fmi3 for t in types.TYPES] == ["Float64", "Float32", "Int8", "UInt8", "Int16", "UInt16", "Int32",
                                            "UInt32", "Int64", "UInt64", "Boolean", "String", "Binary",
                                            "Enumeration"]
    assert len(types.BY_KIND) == len(types.BY_FMI3) == len(types.TYPES)
    assert sorted(types.BY_FMI2) == ["Boolean", "Enumeration", "Integer", "Real", "String"]


@pytest.mark.parametrize("row", types.TYPES, ids=lambda t: t.kind)
def test_c_types_are_the_headers(row):
    # fmpy declares each fmi3<T> / fmi2<T> typedef of the standard's headers as a ctypes type
    assert types.ctypes_type(row, 3) is getattr(fmpy.fmi3, row.c3)
    if row.fmi2:
        assert types.ctypes_type(row, 2) is getattr(fmpy.fmi2, row.c2)
    else:
        assert row.call2 is row.c2 is row.ctypes2 is None


@pytest.mark.parametrize("row", [t for t in types.TYPES if t.is_integer and t.kind != "enumeration"],
                         ids=lambda t: t.kind)
def test_integer_ranges_are_the_c_types(row):
    c = types.ctypes_type(row, 3)
    assert ctypes.sizeof(c) * 8 == row.bits
    assert c(row.hi).value == row.hi and c(row.lo).value == row.lo
    assert c(row.hi + 1).value != row.hi + 1      # one past the end wraps: the range is the C type's


@pytest.mark.parametrize("row", types.TYPES, ids=lambda t: t.kind)
def test_text_round_trip_of_samples(row):
    rng = random.Random(7)
    for _ in range(50):
        x = row.sample(rng)
        assert isinstance(x, row.python)
        assert row.parse(row.text(x)) == x
        if row.is_integer:
            assert row.lo <= x <= row.hi
    if row.ordered and not row.is_float:
        assert {row.sample(rng, 3, 4) for _ in range(40)} == {3, 4}


def test_float32_samples_are_float32_values():
    row, rng = types.BY_KIND["float32"], random.Random(3)
    for _ in range(50):
        x = row.sample(rng)
        assert ctypes.c_float(x).value == x


def test_unknown_kind_is_named():
    with pytest.raises(ValueError, match="'float16' must be one of 'real'"):
        types.by_kind("float16")
    assert types.of_variable(3, "Clock") is None and "Clock" in types.UNSUPPORTED_FMI3


@pytest.mark.parametrize("row", types.TYPES, ids=lambda t: t.kind)
def test_convert_and_contains_take_the_types_values_only(row):
    rng = random.Random(11)
    for _ in range(30):
        x = row.sample(rng)
        assert row.convert(x) == x and row.contains(row.convert(x)) if row.ordered else row.convert(x) == x
    others = {float: ("1.0", b"1", True), int: (0.5, True, "1", math.nan), bool: ("true", 2, None),
              str: (b"x", 1, None), bytes: ("00", 1, None)}[row.python]
    assert [row.convert(x) for x in others] == [None] * len(others)
    if row.is_integer:
        assert not row.contains(row.lo - 1) and not row.contains(row.hi + 1)
        assert row.bounds == (row.lo, row.hi)
    elif row.is_float:
        assert not row.contains(math.inf) and not row.contains(math.nan)
        top = float(np.finfo(np.float32).max) if row.bits == 32 else None
        assert row.bounds == ((-top if top else None), top)
        assert row.contains(3.5e38) == (row.bits == 64)
    else:
        assert row.bounds == (None, None)


def test_a_target_holds_a_source_exactly_where_the_table_says():
    """types.holds over every pair of types: true exactly where each of many sampled values of the source
    is a value of the target unchanged (a Float32 into a Float64, an integer into a wider range)."""
    rng, allowed = random.Random(5), []
    for source in types.TYPES:
        for target in types.TYPES:
            samples = [source.sample(rng) for _ in range(200)]
            if source.is_integer:
                samples += [source.lo, source.hi]
            exact = source.kind != "enumeration" and target.kind != "enumeration" and \
                target.python is source.python and all(_kept(target, x) for x in samples)
            assert types.holds(target, source) == (exact or source is target), (source.kind, target.kind)
            if types.holds(target, source) and source is not target:
                allowed.append((source.fmi3, target.fmi3))
    assert ("Float32", "Float64") in allowed and ("Float64", "Float32") not in allowed
    assert ("UInt8", "Int16") in allowed and ("UInt64", "Int64") not in allowed and ("Int8", "UInt64") not in allowed
    # Float32 -> Float64; Int8, Int16, Int32 into the 3, 2, 1 wider signed; UInt8, UInt16, UInt32 into 6, 4, 2
    assert len(allowed) == 1 + 6 + 12


def _kept(target, x):
    """True when ``x`` is a value of ``target``'s type, unchanged (not rounded, not out of range)."""
    v = target.convert(x)
    if v is None or (target.ordered and not target.contains(v)):
        return False
    return (target.rounded(v) if target.is_float else v) == x


_CS = Path(types.__file__).parent / "native" / "cs"


def test_the_native_column_is_the_native_layers_type_list():
    """fmikit_model.h's FMIKIT_TYPES, one row per type: its enum name (the row's ``native``), its FMI 2.0 and
    FMI 3.0 names and where the layer keeps its values (the row's ``stored``)."""
    header = (_CS / "fmikit_model.h").read_text()
    body = re.search(r"#define FMIKIT_TYPES\(X\)(.*?)\n\n", header, re.S).group(1)
    rows = re.findall(r'X\((FMIKIT_\w+), (\d+), "(\w+)", "(\w+)", FMIKIT_IN_(\w+)\)', body)
    assert len(rows) == len(types.TYPES) == 14
    by_native = {t.native: t for t in types.TYPES}
    assert [int(value) for _n, value, *_ in rows] == list(range(14))
    assert [n for n, *_ in rows[:5]] == ["FMIKIT_REAL", "FMIKIT_BOOLEAN", "FMIKIT_INTEGER", "FMIKIT_ENUMERATION",
                                         "FMIKIT_STRING"]          # the values the tables had before the others
    for name, _value, fmi2, fmi3, stored in rows:
        row = by_native[name]
        assert (fmi2, fmi3, stored.lower()) == (row.name, row.fmi3, row.stored), name


def test_the_native_fmi3_accessors_are_the_cell_types():
    """fmi3_cs.c's CELL_TYPES: one row per integer type kept in a 64-bit cell, its FMI 3.0 call and C type."""
    source = (_CS / "fmi3_cs.c").read_text()
    body = re.search(r"#define CELL_TYPES\(X\)(.*?)\n\n", source, re.S).group(1)
    rows = re.findall(r"X\((\w+), (\w+), ([^,]+), ([iu])\)", body)
    cells = [t for t in types.TYPES if t.stored == "cell"]
    assert [(call, c) for call, c, *_ in rows] == [(t.call3, t.c3) for t in cells]
    assert [m for *_, m in rows] == ["u" if t.kind == "uint64" else "i" for t in cells]
    assert len(rows) == 7 and "FMIKIT_ENUMERATION" in rows[5][2]      # fmi3GetInt64 reads an Enumeration too


def test_the_native_sizes_are_the_header_generators():
    from fmikit.native import model_header
    header = (_CS / "fmikit_model.h").read_text()
    assert int(re.search(r"#define FMIKIT_TEXT_SIZE (\d+)", header).group(1)) == model_header.TEXT_SIZE
    assert int(re.search(r"#define FMIKIT_BINARY_SIZE (\d+)", header).group(1)) == model_header.BINARY_SIZE


def test_the_article_rule():
    assert [types.article(t.name) for t in types.BY_KIND.values() if t.kind in ("real", "integer", "uint8", "int8")] \
        == ["a Real", "an Int8", "a UInt8", "an Integer"]
    # the native layer's words follow the same rule: its letters are those of types.article
    letters = re.search(r'strchr\("([A-Z]+)", word\[0\]\) \? "an" : "a"', (_CS / "fmikit_layer.c").read_text()).group(1)
    names = {t.fmi3 for t in types.TYPES} | {t.name for t in types.TYPES}
    assert {n: ("an " if n[0] in letters else "a ") + n for n in names} == {n: types.article(n) for n in names}
