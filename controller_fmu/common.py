"""The FMU declaration every controller shares: same ports, so each replaces another.

Inputs: the measured joint state and the reference. Outputs: the torques (direct feedthrough from every
input: reading them evaluates the law at the inputs just set), the law's diagnostics (sliding variables
and gains, each depending on the inputs it reads) and its adaptive estimates (state: no feedthrough).
Parameters: the law's gains and the nominal arm model, as ``nominal.<name>``.
"""
from armcore.about import ABOUT
from armcore.arm import NOMINAL_ARM_SPEC
from armcore.ports import JOINT_TORQUE, MEASURED_STATE, REFERENCE
from fmikit.spec import FmuSpec, Input, Output, Parameter

_NOMINAL = "nominal."


def _diagnostic_dependencies(law, name):
    """Inputs a diagnostic depends on: as the law declares in DEPENDENCIES, else s_i on joint i's
    errors, anything else on every input."""
    declared = getattr(law, "DEPENDENCIES", {})
    if name in declared:
        return tuple(declared[name])
    if len(name) == 2 and name[0] == "s" and name[1] in "12":
        j = name[1]
        return (f"q{j}", f"dq{j}", f"qd{j}", f"dqd{j}")
    return None


def _torque_and_diagnostics(law, time, inputs):
    tau1, tau2 = law.torque(*inputs)
    return (tau1, tau2, *law.diag, *law.estimates)


def _advance(law, time, step, inputs):
    law.advance(step)


def controller_spec(law):
    """The FmuSpec of controller class ``law`` (model identifier: the class name)."""
    def make(parameters):
        gains = {k: v for k, v in parameters.items() if not k.startswith(_NOMINAL)}
        nominal = {k[len(_NOMINAL):]: v for k, v in parameters.items() if k.startswith(_NOMINAL)}
        return law(nominal=nominal, **gains)

    outputs = [Output(n, u, d) for n, u, d in JOINT_TORQUE]
    outputs += [Output(n, u, d, depends=_diagnostic_dependencies(law, n)) for n, u, d in law.DIAGNOSTICS]
    outputs += [Output(n, u, d, depends=()) for n, u, d in law.STATES]
    return FmuSpec(
        law.__name__,
        description=(f"{law.TITLE}: joint torques of the two-link arm from the measured state and the "
                     "reference (direct feedthrough, sampled-data adaptation)"),
        model=make,
        parameters=([Parameter.of(p) for p in law.GAIN_SPEC]
                    + [Parameter.of(p, _NOMINAL + p.name) for p in NOMINAL_ARM_SPEC]),
        inputs=[Input(n, u, d) for n, u, d in MEASURED_STATE + REFERENCE],
        outputs=outputs,
        evaluate=_torque_and_diagnostics,
        advance=_advance,
        # the law is evaluated when the torque is read (after the step's inputs are set), once per step
        eager_outputs=False,
        **ABOUT,
    )
