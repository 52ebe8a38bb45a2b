"""Hypothesis strategies of model descriptions, valid and invalid, packed as FMUs that run.

``descriptions(version)`` draws an FMI 2.0 or 3.0 modelDescription.xml of 0-8 variables: every type of the
version, a type that does not exist and (FMI 3.0) Clocks; causalities, variabilities and initials mostly
consistent, sometimes not; value references small, huge (2^31, 2^32 - 1) or negative; start values that
fit, that do not (out of range, of another type, an array's list of the wrong length), or none; min/max
sometimes inverted; FMI 3.0 arrays whose dimensions are fixed or set by a (structural) parameter; outputs in
ModelStructure with dependencies that exist or not; attributes left out (a variable's name, value
reference or causality, the model identifier, the GUID, the independent variable); a DefaultExperiment or
none, its numbers sound or not. :func:`pack` zips one with the binary of ``tests/foreign_fmus/generic2`` or
``generic3`` (any value reference of any type accepted and kept), renamed to the drawn model identifier; an
FMI 3.0 array's size goes to ``resources/sizes.txt`` for the binary. :func:`step_rules` draws what the
binary's doStep returns (every status, a request to end the simulation or not: ``resources/step.txt``).

The checks (tests/test_generated_descriptions.py) and the master's tests use it: whatever is drawn, a
tool must give a report or one clear line, never a traceback.
"""
import math
import zipfile
from pathlib import Path
from typing import NamedTuple
from xml.sax.saxutils import quoteattr

from hypothesis import strategies as st

from fmikit import types

#: the variable types of each version, from fmikit's one type table (FMI 3.0: with the types it does not run)
TYPES2 = tuple(t.fmi2 for t in types.TYPES if t.fmi2)
TYPES3 = tuple(t.fmi3 for t in types.TYPES) + tuple(types.UNSUPPORTED_FMI3)
#: a type no FMI version has
UNKNOWN_TYPE = "Complex"
CAUSALITIES = ("parameter", "input", "output", "local", "calculatedParameter")
VARIABILITY = {"parameter": ("fixed", "tunable"), "calculatedParameter": ("fixed", "tunable"),
               "input": ("continuous", "discrete"), "output": ("continuous", "discrete"),
               "local": ("continuous", "discrete"), "structuralParameter": ("fixed", "tunable"),
               "independent": ("continuous",)}
#: the element names of the integer types (Enumerations included) and of the float types, in either version
INTEGER_TYPES = {name for t in types.TYPES if t.is_integer for name in (t.fmi2, t.fmi3) if name}
FLOAT_TYPES = {name for t in types.TYPES if t.is_float for name in (t.fmi2, t.fmi3) if name}


class Generated(NamedTuple):
    """A drawn description: its FMI version, text, model identifier, {value reference: size} of arrays, its
    variables as (name or None, type, causality or None, start text or None), and its DefaultExperiment's
    {attribute: text} (None: it has none)."""
    version: int
    xml: str
    identifier: str
    sizes: dict
    variables: tuple = ()
    experiment: dict | None = None


def _number_text(draw, typ):
    if typ in FLOAT_TYPES:
        x = draw(st.one_of(st.floats(-1e6, 1e6), st.sampled_from([math.nan, math.inf, -math.inf, 1e308, 0.0])))
        return repr(float(x)).replace("nan", "NaN").replace("inf", "INF")
    if typ in INTEGER_TYPES:
        return str(draw(st.one_of(st.integers(-5, 5), st.sampled_from([2 ** 31, -2 ** 31 - 1, 2 ** 64, 255, 256]))))
    if typ == "Boolean":
        return draw(st.sampled_from(["true", "false", "1", "0", "maybe"]))
    if typ == "Binary":
        return draw(st.sampled_from(["00ff10", "", "zz"]))
    return draw(st.text(st.characters(min_codepoint=32, max_codepoint=126), max_size=8))


def _start(draw, typ, size):
    """A start attribute's text (None: no start), sometimes of the wrong length or type."""
    choice = draw(st.integers(0, 19))
    if choice == 0:
        return None
    if choice == 1:
        return "abc"                                   # not a value of a numeric type
    n = size if choice > 2 else max(0, size + draw(st.sampled_from([-1, 1])))
    return " ".join(_number_text(draw, typ) for _ in range(max(n, 1)))


@st.composite
def _variable(draw, version, index, structural_vrs):
    types = TYPES2 if version == 2 else TYPES3
    # mostly what a description may hold; now and then (a variable in 30 or so), what it may not
    typ = draw(st.sampled_from(types)) if draw(st.integers(0, 29)) else UNKNOWN_TYPE
    causalities = CAUSALITIES + (("structuralParameter",) if version == 3 else ())
    causality = draw(st.sampled_from(causalities)) if draw(st.integers(0, 29)) else "sideways"
    variability = draw(st.sampled_from(VARIABILITY.get(causality, ("continuous",)))) if draw(st.integers(0, 19)) \
        else draw(st.sampled_from(["constant", "fixed", "discrete", "continuous"]))
    if typ in ("Boolean", "String", "Binary", "Enumeration", "Clock") or typ in INTEGER_TYPES:
        variability = "discrete" if variability == "continuous" else variability
    vr = draw(st.integers(1, 30)) if draw(st.integers(0, 9)) else draw(st.sampled_from([2 ** 31, 2 ** 32 - 1, -1]))
    attrs = {"name": f"v{index}", "valueReference": str(vr), "causality": causality, "variability": variability}
    if causality == "output":
        attrs["initial"] = draw(st.sampled_from(["exact", "calculated"]))
    if not draw(st.integers(0, 29)):
        attrs.pop(draw(st.sampled_from(["name", "valueReference", "causality"])))
    dims, size = [], 1
    if version == 3 and typ != "Clock" and draw(st.integers(0, 3)) == 0:
        for _ in range(draw(st.integers(1, 2))):
            if structural_vrs and draw(st.booleans()):
                dims.append(f'<Dimension valueReference="{draw(st.sampled_from(structural_vrs))}"/>')
                size = 0                               # set by a parameter: the binary is told 1 per vr
            else:
                n = draw(st.integers(1, 3))
                dims.append(f'<Dimension start="{n}"/>')
                size *= n
    start = _start(draw, typ, size or 1) if causality != "independent" else None
    if start is not None and not (causality in ("output", "local", "calculatedParameter")
                                  and attrs.get("initial") == "calculated"):
        attrs["start"] = start
    if (typ in FLOAT_TYPES or typ in INTEGER_TYPES) and draw(st.integers(0, 2)) == 0:
        lo, hi = sorted([draw(st.integers(-10, 10)), draw(st.integers(-10, 10))])
        if draw(st.integers(0, 4)) == 0:
            lo, hi = hi + 1, lo                        # inverted
        attrs["min"], attrs["max"] = str(lo), str(hi)
    if typ == "Enumeration":
        attrs["declaredType"] = "Missing" if draw(st.integers(0, 9)) == 9 else "Mode"    # now and then undefined
    if typ == "Clock":
        attrs.pop("start", None)
        attrs["intervalVariability"] = "triggered"
    return typ, attrs, dims, vr, size


def _default_experiment(draw):
    """A DefaultExperiment's {attribute: text} (or None: no element): its times and step numbers that run,
    or not (zero, negative, not finite, not a number, a step that does not divide the interval)."""
    # (hypothesis draws small integers most: 0 is the likeliest choice, so it is an element, a sound number)
    if draw(st.integers(0, 3)) == 3:
        return None
    attrs = {}
    for name, texts in (("startTime", ["0", "-1", "0.25", "abc"]),
                        ("stopTime", ["1", "0.5", "2", "0", "-1", "abc", "INF", "NaN"]),
                        ("stepSize", ["0.1", "0.05", "0.3", "0", "-0.1", "abc", "NaN", "INF"]),
                        ("tolerance", ["1e-6", "abc"])):
        choice = draw(st.integers(0, 9))
        if choice == 9:
            continue                                   # left out
        attrs[name] = texts[0] if choice < 5 else draw(st.sampled_from(texts))     # mostly the sound one
    return attrs


ITEMS = '<Item name="a" value="1"/><Item name="b" value="3"/>'
_TYPES = {2: f'  <TypeDefinitions><SimpleType name="Mode"><Enumeration>{ITEMS}</Enumeration></SimpleType>'
             '</TypeDefinitions>',
          3: f'  <TypeDefinitions><EnumerationType name="Mode">{ITEMS}</EnumerationType></TypeDefinitions>'}


def _attrs(attrs):
    return " ".join(f"{k}={quoteattr(v)}" for k, v in attrs.items())


def _element2(typ, attrs):
    outer = {k: v for k, v in attrs.items() if k in ("name", "valueReference", "causality", "variability",
                                                    "initial")}
    inner = {k: v for k, v in attrs.items() if k not in outer}
    return f"    <ScalarVariable {_attrs(outer)}>\n      <{typ} {_attrs(inner)}/>\n    </ScalarVariable>"


def _element3(typ, attrs, dims):
    body = "".join(dims)
    return f"    <{typ} {_attrs(attrs)}>{body}</{typ}>" if body else f"    <{typ} {_attrs(attrs)}/>"


def _structure(version, variables):
    outs = []
    for k, (typ, attrs, _dims, vr, _size) in enumerate(variables):
        if attrs.get("causality") != "output":
            continue
        inputs = [str(j + 1 if version == 2 else v[3]) for j, v in enumerate(variables)
                  if v[1].get("causality") == "input"]
        deps = f' dependencies="{" ".join(inputs[:1] + ["99"] * (k % 3 == 2))}"' if k % 2 else ""
        outs.append(f'<Unknown index="{k + 1}"{deps}/>' if version == 2 else f'<Output valueReference="{vr}"{deps}/>')
    if version == 2:
        return f"  <ModelStructure>\n    <Outputs>{''.join(outs)}</Outputs>\n  </ModelStructure>" if outs else \
            "  <ModelStructure/>"
    return "  <ModelStructure>" + "".join(outs) + "</ModelStructure>"


@st.composite
def descriptions(draw, version=None):
    """A :class:`Generated` description (FMI ``version``, or either)."""
    version = version or draw(st.sampled_from([2, 3]))
    structural_vrs = []
    variables = []
    for index in range(draw(st.integers(0, 8))):
        v = draw(_variable(version, index, structural_vrs))
        variables.append(v)
        if v[1].get("causality") == "structuralParameter" and v[0] in INTEGER_TYPES:
            structural_vrs.append(v[3])
    identifier = draw(st.sampled_from(["generated", "generated_model"]))
    cs = {"modelIdentifier": identifier,
          "canHandleVariableCommunicationStepSize": draw(st.sampled_from(["true", "false"])),
          "canGetAndSetFMU" + ("state" if version == 2 else "State"): draw(st.sampled_from(["true", "false"])),
          "canSerializeFMU" + ("state" if version == 2 else "State"): draw(st.sampled_from(["true", "false"]))}
    root = {"fmiVersion": f"{version}.0", "modelName": "generated",
            ("guid" if version == 2 else "instantiationToken"): "{generated}"}
    dropped = draw(st.sampled_from([None] * 8 + ["modelIdentifier", "guid", "time"]))
    if dropped == "modelIdentifier":
        cs.pop("modelIdentifier")
    elif dropped == "guid":
        root.pop("guid" if version == 2 else "instantiationToken")
    experiment = _default_experiment(draw)
    lines = [f'<?xml version="1.0" encoding="UTF-8"?>', f"<fmiModelDescription {_attrs(root)}>",
             f"  <CoSimulation {_attrs(cs)}/>", _TYPES[version]] + \
        ([f"  <DefaultExperiment {_attrs(experiment)}/>"] if experiment is not None else []) + ["  <ModelVariables>"]
    if version == 3 and dropped != "time":
        lines.append('    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>')
    for typ, attrs, dims, _vr, _size in variables:
        lines.append(_element2(typ, attrs) if version == 2 else _element3(typ, attrs, dims))
    lines += ["  </ModelVariables>", _structure(version, variables), "</fmiModelDescription>", ""]
    sizes = {vr: size for _typ, _a, dims, vr, size in variables if dims and size > 1 and vr >= 0}
    declared = tuple((a.get("name"), typ, a.get("causality"), a.get("start")) for typ, a, _d, _vr, _s in variables)
    return Generated(version, "\n".join(lines), identifier, sizes, declared, experiment)


def _binary(version):
    """The generic binary of FMI ``version`` (tests/foreign_fmus/generic2 or generic3), as bytes."""
    import foreign_fmus
    fmu = foreign_fmus.build(f"generic{version}")
    folder = "linux64" if version == 2 else "x86_64-linux"
    with zipfile.ZipFile(fmu) as z:
        return z.read(f"binaries/{folder}/generic{version}.so")


class StepRule(NamedTuple):
    """What the generic binary's doStep does from the first step at t >= ``start`` on (resources/step.txt):
    return ``status`` (0 OK ... 4 Fatal; a warning's step is done, a discard's, an error's and a fatal's
    are not), and ask to end the simulation (fmi2Terminated after a discard; FMI 3.0 terminateSimulation)
    when ``terminate``."""
    start: float
    status: int
    terminate: bool

    def text(self):
        return f"{self.start!r} {self.status} {int(self.terminate)}\n"


@st.composite
def step_rules(draw):
    """None (every step OK) or a :class:`StepRule` of each status, asking to end or not (hypothesis draws the
    first of a list most: a discard first, the status that may end the simulation in either version)."""
    status = draw(st.sampled_from([2, 3, None, 1, 4, 0]))
    if status is None:
        return None
    return StepRule(draw(st.sampled_from([0.0, 0.2, 0.35])), status, draw(st.integers(0, 2)) < 2)  # 2 in 3 ask


def pack(generated, out, step_rule=None):
    """Zip ``generated`` with the generic binary (named after its model identifier) into ``out``, with
    ``step_rule`` (a :class:`StepRule`) for its doStep."""
    out = Path(out)
    folder = "linux64" if generated.version == 2 else "x86_64-linux"
    with zipfile.ZipFile(out, "w") as z:
        z.writestr("modelDescription.xml", generated.xml)
        z.writestr(f"binaries/{folder}/{generated.identifier}.so", _binary(generated.version))
        if generated.sizes:
            z.writestr("resources/sizes.txt", "".join(f"{vr} {n}\n" for vr, n in generated.sizes.items()))
        if step_rule is not None:
            z.writestr("resources/step.txt", step_rule.text())
    return out
