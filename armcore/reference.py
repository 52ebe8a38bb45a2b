"""Reference trajectory, Eq. 50, with analytic derivatives (docs/PAPER_READING.md, R4).

qd_i(t) = c0_i + c1_i exp(-k1 t) + c2_i exp(-k2 t); the paper has
c0 = (1.25, 1.25), c1 = (-1.4, 1), c2 = (0.35, -0.25), k1 = 1/s, k2 = 4/s.
"""

from math import exp

from .params import free, nonnegative, validated

REFERENCE_SPEC = (
    free("qd1_offset", 1.25, "rad", "Constant term c0 of the joint 1 reference"),
    free("qd1_slow", -1.4, "rad", "Coefficient c1 of exp(-k1 t) in the joint 1 reference"),
    free("qd1_fast", 0.35, "rad", "Coefficient c2 of exp(-k2 t) in the joint 1 reference"),
    free("qd2_offset", 1.25, "rad", "Constant term c0 of the joint 2 reference"),
    free("qd2_slow", 1.0, "rad", "Coefficient c1 of exp(-k1 t) in the joint 2 reference"),
    free("qd2_fast", -0.25, "rad", "Coefficient c2 of exp(-k2 t) in the joint 2 reference"),
    nonnegative("slow_rate", 1.0, "1/s", "Decay rate k1 of the slow exponential"),
    nonnegative("fast_rate", 4.0, "1/s", "Decay rate k2 of the fast exponential"),
)


class Reference:
    __slots__ = ("c10", "c11", "c12", "c20", "c21", "c22", "k1", "k2")

    def __init__(self, owner="", **values):
        v = validated(REFERENCE_SPEC, values, owner)
        self.c10, self.c11, self.c12 = v["qd1_offset"], v["qd1_slow"], v["qd1_fast"]
        self.c20, self.c21, self.c22 = v["qd2_offset"], v["qd2_slow"], v["qd2_fast"]
        self.k1, self.k2 = v["slow_rate"], v["fast_rate"]

    def evaluate(self, t):
        """(qd1, qd2, dqd1, dqd2, ddqd1, ddqd2) at time t [s]."""
        k1, k2 = self.k1, self.k2
        e1 = exp(-k1 * t)
        e2 = exp(-k2 * t)
        a1, b1 = self.c11 * e1, self.c12 * e2
        a2, b2 = self.c21 * e1, self.c22 * e2
        return (self.c10 + a1 + b1, self.c20 + a2 + b2,
                -k1 * a1 - k2 * b1, -k1 * a2 - k2 * b2,
                k1 * k1 * a1 + k2 * k2 * b1, k1 * k1 * a2 + k2 * k2 * b2)
