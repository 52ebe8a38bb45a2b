"""The plant: the true arm of Eq. 48 driven by tau + tau_d (Eq. 49), integrated
by fixed-step RK4 (docs/PAPER_READING.md, R2-R4).

A macro step of length h under a constant input torque is covered by
n = ceil(h / max_step) equal substeps; the disturbance is evaluated at every
RK4 stage time, so its 100 Hz line is resolved by the integrator, not sampled
at the communication step.
"""

from math import ceil, isfinite

from .arm import TRUE_ARM_SPEC, Arm
from .disturbance import DISTURBANCE_SPEC, Disturbance
from .params import Param, free, validated


class ModelError(ArithmeticError):
    """The model cannot go on (non-finite input or state)."""


#: Section 4: q(0) = [1, 1.5] rad, q'(0) = 0 (docs/PAPER_READING.md, R4)
INITIAL_STATE_SPEC = (
    free("q1_start", 1.0, "rad", "Initial position of joint 1, q1(0)"),
    free("q2_start", 1.5, "rad", "Initial position of joint 2, q2(0)"),
    free("dq1_start", 0.0, "rad/s", "Initial velocity of joint 1, dq1(0)"),
    free("dq2_start", 0.0, "rad/s", "Initial velocity of joint 2, dq2(0)"),
)

INTEGRATOR_SPEC = (
    Param("max_step", 1e-4, "s", "Maximum internal RK4 step; a macro step is split into equal substeps no longer than this",
          lower=0.0, lower_open=True),
)

PLANT_SPEC = TRUE_ARM_SPEC + INITIAL_STATE_SPEC + DISTURBANCE_SPEC + INTEGRATOR_SPEC

_ARM_NAMES = tuple(p.name for p in TRUE_ARM_SPEC)
_DIST_NAMES = tuple(p.name for p in DISTURBANCE_SPEC)


class Plant:
    """State (q1, q2, dq1, dq2) of the true arm and its RK4 integrator."""

    __slots__ = ("arm", "disturbance", "max_step", "q1", "q2", "dq1", "dq2")

    def __init__(self, owner="", **values):
        v = validated(PLANT_SPEC, values, owner)
        self.arm = Arm(TRUE_ARM_SPEC, owner, **{k: v[k] for k in _ARM_NAMES})
        self.disturbance = Disturbance(owner, **{k: v[k] for k in _DIST_NAMES})
        self.max_step = v["max_step"]
        self.q1, self.q2, self.dq1, self.dq2 = v["q1_start"], v["q2_start"], v["dq1_start"], v["dq2_start"]

    def get_state(self):
        return [self.q1, self.q2, self.dq1, self.dq2]

    def set_state(self, state):
        self.q1, self.q2, self.dq1, self.dq2 = (float(x) for x in state)

    def substeps(self, h):
        """Number of equal RK4 substeps used for a macro step h."""
        return max(1, int(ceil(h / self.max_step - 1e-9)))

    def step(self, t, h, tau1, tau2):
        """Advance the state from t to t + h under a constant torque (tau1, tau2).

        Raises ModelError if the torque or the resulting state is not finite.
        """
        if not (isfinite(tau1) and isfinite(tau2)):
            raise ModelError(f"non-finite input torque tau1 = {tau1!r}, tau2 = {tau2!r} at t = {t!r} s")
        n = self.substeps(h)
        dt = h / n
        half = 0.5 * dt
        f = self.arm.forward_dynamics
        dist = self.disturbance
        dist_on = dist.on
        q1, q2, dq1, dq2 = self.q1, self.q2, self.dq1, self.dq2
        for k in range(n):
            ts = t + k * dt
            if dist_on:
                d1a, d2a = dist.torque(ts)
                d1b, d2b = dist.torque(ts + half)
                d1c, d2c = dist.torque(ts + dt)
                u1a, u2a = tau1 + d1a, tau2 + d2a
                u1b, u2b = tau1 + d1b, tau2 + d2b
                u1c, u2c = tau1 + d1c, tau2 + d2c
            else:
                u1a = u1b = u1c = tau1
                u2a = u2b = u2c = tau2
            a1, a2 = f(q1, q2, dq1, dq2, u1a, u2a)
            v1, v2 = dq1 + half * a1, dq2 + half * a2
            b1, b2 = f(q1 + half * dq1, q2 + half * dq2, v1, v2, u1b, u2b)
            w1, w2 = dq1 + half * b1, dq2 + half * b2
            c1, c2 = f(q1 + half * v1, q2 + half * v2, w1, w2, u1b, u2b)
            x1, x2 = dq1 + dt * c1, dq2 + dt * c2
            e1, e2 = f(q1 + dt * w1, q2 + dt * w2, x1, x2, u1c, u2c)
            q1 += dt / 6.0 * (dq1 + 2.0 * v1 + 2.0 * w1 + x1)
            q2 += dt / 6.0 * (dq2 + 2.0 * v2 + 2.0 * w2 + x2)
            dq1 += dt / 6.0 * (a1 + 2.0 * b1 + 2.0 * c1 + e1)
            dq2 += dt / 6.0 * (a2 + 2.0 * b2 + 2.0 * c2 + e2)
        if not (isfinite(q1) and isfinite(q2) and isfinite(dq1) and isfinite(dq2)):
            raise ModelError(f"plant state became non-finite during the step from t = {t!r} s "
                             f"(q = ({q1!r}, {q2!r}), dq = ({dq1!r}, {dq2!r}))")
        self.q1, self.q2, self.dq1, self.dq2 = q1, q2, dq1, dq2
