"""FMU spec of the plant: the true two-link arm (Eq. 48) with the disturbance of Eq. 49, RK4-integrated.

Inputs: the joint torques, held over each communication step. Outputs: the joint state, which depends on
no input at the same instant (a new torque acts over the next step only). The joint state is the
plant's continuous state: Co-Simulation integrates it with the plant's own RK4 step, Model Exchange gives
the importer its derivatives (fmikit.continuous).
"""
from armcore.about import ABOUT
from armcore.plant import PLANT_SPEC, Plant
from armcore.ports import JOINT_STATE, JOINT_TORQUE
from fmikit.spec import ContinuousState, FmuSpec, Input, Output, Parameter


def _state(plant, time, torque):
    return (plant.q1, plant.q2, plant.dq1, plant.dq2)


def _step(plant, time, step, torque):
    plant.step(time, step, torque[0], torque[1])


def _derivatives(plant, time, states, torque):
    """d/dt (q1, q2, dq1, dq2) at ``states`` under the torque plus the disturbance at ``time``."""
    q1, q2, dq1, dq2 = states
    d1, d2 = plant.disturbance.torque(time)
    a1, a2 = plant.arm.forward_dynamics(q1, q2, dq1, dq2, torque[0] + d1, torque[1] + d2)
    return dq1, dq2, a1, a2


SPEC = FmuSpec(
    "RobotArmPlant",
    description=("Two-link robot arm (Eq. 48) driven by the joint torques plus the external disturbance "
                 "of Eq. 49, integrated by fixed-step RK4 with substeps no longer than max_step"),
    model=lambda parameters: Plant(**parameters),
    parameters=[Parameter.of(p) for p in PLANT_SPEC],
    inputs=[Input(n, u, d) for n, u, d in JOINT_TORQUE],
    outputs=[Output(n, u, d, depends=()) for n, u, d in JOINT_STATE],
    evaluate=_state,
    advance=_step,
    eager_outputs=True,
    states=[ContinuousState(n) for n, _u, _d in JOINT_STATE],
    derivatives=_derivatives,
    **ABOUT,
)

