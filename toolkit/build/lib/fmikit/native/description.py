"""The native FMU's modelDescription.xml, derived from the source model's description.

Everything is kept (variables, value references, units, bounds, ModelStructure, DefaultExperiment)
except what the binary changes: the GUID (a hash of the description and the native sources), the
generation tool and the CoSimulation capability flags. The source document is edited in place (its
formatting is kept) so a diff of the two descriptions shows exactly these attributes.
"""
from __future__ import annotations

import hashlib
import re
import uuid
import xml.etree.ElementTree as ET

GENERATION_TOOL = "fmikit native (FMI 2.0 Co-Simulation layer in C)"

#: CoSimulation attributes of a native FMU
CAPABILITIES = {
    "needsExecutionTool": "false",
    "canHandleVariableCommunicationStepSize": "true",
    "canInterpolateInputs": "false",
    "canBeInstantiatedOnlyOncePerProcess": "false",
    "canNotUseMemoryManagementFunctions": "true",
    "canGetAndSetFMUstate": "true",
    "canSerializeFMUstate": "true",
    "providesDirectionalDerivative": "false",
}


def _set_attribute(tag_text: str, name: str, value: str) -> str:
    pattern = re.compile(r'(\s' + re.escape(name) + r'=")[^"]*(")')
    if pattern.search(tag_text):
        return pattern.sub(lambda m: m.group(1) + value + m.group(2), tag_text, count=1)
    end = len(tag_text) - (2 if tag_text.endswith("/>") else 1)
    return tag_text[:end] + f' {name}="{value}"' + tag_text[end:]


def _edit_tag(xml: str, tag: str, attributes: dict) -> str:
    m = re.search(r"<" + tag + r"\b[^>]*>", xml)
    if not m:
        raise ValueError(f"no <{tag}> element in the model description")
    text = m.group(0)
    for k, v in attributes.items():
        text = _set_attribute(text, k, v)
    return xml[:m.start()] + text + xml[m.end():]


def native_model_description(source_xml: str, native_sources: dict[str, bytes]) -> str:
    """modelDescription.xml of the native FMU (``native_sources``: file name -> content of every source
    compiled into the binary; they enter the GUID)."""
    ET.fromstring(source_xml)   # well-formed
    xml = _edit_tag(source_xml, "fmiModelDescription", {"guid": "", "generationTool": GENERATION_TOOL})
    xml = _edit_tag(xml, "CoSimulation", CAPABILITIES)
    digest = hashlib.sha256(xml.encode("utf-8"))
    for name in sorted(native_sources):
        digest.update(name.encode() + b"\0" + native_sources[name] + b"\0")
    guid = "{" + str(uuid.UUID(bytes=digest.digest()[:16], version=5)) + "}"
    return _edit_tag(xml, "fmiModelDescription", {"guid": guid})
