"""Port names of the arm's models, one place: (name, unit, description) of each signal.

The plant's outputs are the controllers' measured-state inputs, the reference's outputs their
reference inputs, and the controllers' torques the plant's inputs, under the same names, so that the
study can connect instances by matching names.
"""

JOINT_STATE = (
    ("q1", "rad", "Position of joint 1"),
    ("q2", "rad", "Position of joint 2"),
    ("dq1", "rad/s", "Velocity of joint 1"),
    ("dq2", "rad/s", "Velocity of joint 2"),
)
MEASURED_STATE = tuple((n, u, "Measured " + d[0].lower() + d[1:]) for n, u, d in JOINT_STATE)
REFERENCE = (
    ("qd1", "rad", "Desired position of joint 1"),
    ("qd2", "rad", "Desired position of joint 2"),
    ("dqd1", "rad/s", "Desired velocity of joint 1"),
    ("dqd2", "rad/s", "Desired velocity of joint 2"),
    ("ddqd1", "rad/s2", "Desired acceleration of joint 1"),
    ("ddqd2", "rad/s2", "Desired acceleration of joint 2"),
)
JOINT_TORQUE = (
    ("tau1", "N.m", "Torque applied at joint 1"),
    ("tau2", "N.m", "Torque applied at joint 2"),
)

STATE_NAMES = tuple(n for n, _u, _d in JOINT_STATE)
REFERENCE_NAMES = tuple(n for n, _u, _d in REFERENCE)
TORQUE_NAMES = tuple(n for n, _u, _d in JOINT_TORQUE)
