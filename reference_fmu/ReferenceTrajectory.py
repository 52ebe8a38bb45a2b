"""FMU spec of the reference: the desired joint trajectory of Eq. 50 with its analytic derivatives.

No inputs; the outputs are functions of time only, so the FMU state is the time alone.
"""
from armcore.about import ABOUT
from armcore.ports import REFERENCE
from armcore.reference import REFERENCE_SPEC, Reference
from fmikit.spec import FmuSpec, Output, Parameter


def _at(reference, time, inputs):
    return reference.evaluate(time)


SPEC = FmuSpec(
    "ReferenceTrajectory",
    description="Reference trajectory of Eq. 50: desired positions, velocities and accelerations of both joints",
    model=lambda parameters: Reference(**parameters),
    parameters=[Parameter.of(p) for p in REFERENCE_SPEC],
    outputs=[Output(n, u, d, depends=()) for n, u, d in REFERENCE],
    evaluate=_at,
    advance=None,   # the outputs are a function of time, which the slave advances
    eager_outputs=True,
    **ABOUT,
)
