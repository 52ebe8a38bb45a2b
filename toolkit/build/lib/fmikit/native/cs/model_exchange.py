"""The Model Exchange part of a native FMU's model description (``fmi2_me.c`` implements it).

``add_model_exchange(xml, states)`` edits a co-simulation description in place (formatting kept):

* a ``<ModelExchange>`` element before ``<CoSimulation>`` (same model identifier: one binary for both);
* one local variable ``der(<state>)`` per continuous state, appended after the last variable in state
  order (so existing value references are unchanged and the layer finds the derivatives as the last
  n_states variables), ``variability="continuous"``, ``initial="calculated"``, with ``derivative=`` the
  state's index and the given unit;
* the derivatives' units in ``<UnitDefinitions>`` where missing (``fmikit.units.base_units``);
* ``<Derivatives>`` in ModelStructure (after ``<Outputs>``) and the derivatives in ``<InitialUnknowns>``.

FMI 2.0 requires every state derivative to be listed in Derivatives and to carry ``derivative=`` (of a
Real variable: the state); a local variable may be a derivative. InitialUnknowns then lists, besides the
calculated outputs, every state or derivative whose initial is approx or calculated (fmpy validate checks
exactly this set). The states here are outputs with initial="calculated", so they are listed already.
"""
from __future__ import annotations

import re
import xml.etree.ElementTree as ET

ME_ATTRIBUTES = {
    "completedIntegratorStepNotNeeded": "true",
    "canBeInstantiatedOnlyOncePerProcess": "false",
    "canNotUseMemoryManagementFunctions": "true",
    "canGetAndSetFMUstate": "false",
    "canSerializeFMUstate": "false",
    "providesDirectionalDerivative": "false",
}


class ModelExchangeError(ValueError):
    pass


def add_model_exchange(xml: str, states) -> str:
    """states: [(state variable name, unit of its derivative), ...] in state order."""
    root = ET.fromstring(xml.encode("utf-8"))
    variables = root.find("ModelVariables").findall("ScalarVariable")
    index = {sv.get("name"): i + 1 for i, sv in enumerate(variables)}
    units = {u.get("name") for u in root.iter("Unit")}
    if root.find("ModelExchange") is not None:
        raise ModelExchangeError("the description already has a ModelExchange element")
    cs = root.find("CoSimulation")
    if cs is None:
        raise ModelExchangeError("the description has no CoSimulation element")
    n = len(variables)
    rows, ders, new_units = [], [], []
    for k, (state, unit) in enumerate(states):
        sv = next((v for v in variables if v.get("name") == state), None)
        if sv is None or sv.find("Real") is None:
            raise ModelExchangeError(f"continuous state {state!r} is not a Real variable of the description")
        if unit not in units:
            new_units.append(unit)
            units.add(unit)
        rows.append(f'    <ScalarVariable name="der({state})" valueReference="{n + k}" causality="local" '
                    f'variability="continuous" initial="calculated" description="time derivative of {state}">\n'
                    f'      <Real unit="{unit}" derivative="{index[state]}" />\n'
                    f'    </ScalarVariable>\n')
        ders.append(n + k + 1)
    me_tag = "<ModelExchange " + " ".join(f'{k}="{v}"' for k, v in
                                           {"modelIdentifier": cs.get("modelIdentifier"), **ME_ATTRIBUTES}.items())
    out = re.sub(r"(\n?)(\s*)<CoSimulation ", lambda m: f"{m.group(1)}{m.group(2)}{me_tag} />{m.group(1)}"
                 f"{m.group(2)}<CoSimulation ", xml, count=1)
    if new_units:                                # units of the derivatives, in UnitDefinitions' sorted order
        from fmikit.units import base_units
        block = {}
        for u in new_units:
            try:
                block[u] = " ".join(f'{k}="{e}"' for k, e in base_units(u).items())
            except Exception as e:  # noqa: BLE001 - the unit parser's own error, reworded
                raise ModelExchangeError(f"derivative unit {u!r}: {e}") from e
        for u in sorted(block):
            text = f'    <Unit name="{u}">\n      <BaseUnit {block[u]} />\n    </Unit>\n'
            later = [m for m in re.finditer(r'    <Unit name="([^"]+)">', out) if m.group(1) > u]
            at = later[0].start() if later else out.index("  </UnitDefinitions>")
            out = out[:at] + text + out[at:]
    out = out.replace("  </ModelVariables>", "".join(rows) + "  </ModelVariables>", 1)
    der_block = "    <Derivatives>\n" + "".join(f'      <Unknown index="{i}" />\n' for i in ders) + "    </Derivatives>\n"
    if "</Outputs>" in out:
        out = re.sub(r"(</Outputs>\n)", lambda m: m.group(1) + der_block, out, count=1)
    else:
        out = out.replace("<ModelStructure>\n", "<ModelStructure>\n" + der_block, 1)
    unknowns = "".join(f'      <Unknown index="{i}" />\n' for i in ders)
    if "</InitialUnknowns>" in out:
        out = out.replace("    </InitialUnknowns>", unknowns + "    </InitialUnknowns>", 1)
    else:
        out = out.replace("  </ModelStructure>", "    <InitialUnknowns>\n" + unknowns + "    </InitialUnknowns>\n"
                          "  </ModelStructure>", 1)
    ET.fromstring(out.encode("utf-8"))          # still well-formed
    return out
