"""SI unit strings and their FMI 2.0 BaseUnit exponents.

Grammar: ``num[/den]`` where each side is ``1`` or ``.``-separated symbols with an
optional integer power, e.g. ``N.m``, ``rad/s2``, ``N.m.s2/rad2``, ``1/s``, ``V.s/rad``.
Symbols: the SI base units kg, m, s, A, K, mol, cd, the radian, and the derived
units N, J, W, V, Ohm, Hz.
"""

import re

_SYMBOLS = {
    "kg": {"kg": 1},
    "m": {"m": 1},
    "s": {"s": 1},
    "rad": {"rad": 1},
    "A": {"A": 1},
    "K": {"K": 1},
    "mol": {"mol": 1},
    "cd": {"cd": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "J": {"kg": 1, "m": 2, "s": -2},
    "W": {"kg": 1, "m": 2, "s": -3},
    "V": {"kg": 1, "m": 2, "s": -3, "A": -1},
    "Ohm": {"kg": 1, "m": 2, "s": -3, "A": -2},
    "Hz": {"s": -1},
}
_TOKEN = re.compile(r"^([A-Za-z]+)(\d*)$")
_ORDER = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def base_units(unit):
    """BaseUnit exponents of ``unit`` (ordered dict without zero entries)."""
    num, _, den = unit.partition("/")
    exps = {}
    for side, sign in ((num, 1), (den, -1)):
        if side in ("", "1"):
            continue
        for tok in side.split("."):
            m = _TOKEN.match(tok)
            if not m or m.group(1) not in _SYMBOLS:
                raise ValueError(f"unit {unit!r}: unknown symbol {tok!r}")
            power = int(m.group(2) or 1) * sign
            for base, e in _SYMBOLS[m.group(1)].items():
                exps[base] = exps.get(base, 0) + e * power
    return {b: exps[b] for b in _ORDER if exps.get(b)}
