"""Two-link planar arm, Eq. 48 of the paper (M q'' + C q' + G = tau + tau_d), as read in
docs/PAPER_READING.md, R2 (C12 = -h q2').

All functions take plain floats and return tuples of floats; no numpy.
"""

from math import cos, sin

from .params import Param, positive, validated

# Section 4: the true arm, and the nominal model every controller uses (docs/PAPER_READING.md, R2).
TRUE_ARM = dict(l1=1.0, l2=0.8, m1=0.5, m2=1.5, J1=5.0, J2=5.0, g=9.8)
NOMINAL_ARM = dict(l1=1.0, l2=0.8, m1=0.6, m2=1.8, J1=6.0, J2=6.0, g=9.8)


def arm_spec(defaults, what):
    """Parameter table of an arm model; ``what`` says whose parameters these are."""
    return (
        positive("l1", defaults["l1"], "m", f"Length of link 1 ({what})"),
        positive("l2", defaults["l2"], "m", f"Length of link 2 ({what})"),
        positive("m1", defaults["m1"], "kg", f"Mass of link 1 ({what})"),
        positive("m2", defaults["m2"], "kg", f"Mass of link 2 ({what})"),
        positive("J1", defaults["J1"], "kg.m2", f"Inertia of joint 1 ({what})"),
        positive("J2", defaults["J2"], "kg.m2", f"Inertia of joint 2 ({what})"),
        Param("g", defaults["g"], "m/s2", f"Gravitational acceleration ({what})", lower=0.0),
    )


TRUE_ARM_SPEC = arm_spec(TRUE_ARM, "true plant")
NOMINAL_ARM_SPEC = arm_spec(NOMINAL_ARM, "nominal model of the controller")


class Arm:
    """Parameters of a two-link arm with the derived constants of Eq. 48."""

    __slots__ = ("l1", "l2", "m1", "m2", "J1", "J2", "g",
                 "_a", "_b", "_c", "_d", "_g1", "_g2")

    def __init__(self, spec=TRUE_ARM_SPEC, owner="", **values):
        v = validated(spec, values, owner)
        self.l1, self.l2, self.m1, self.m2 = v["l1"], v["l2"], v["m1"], v["m2"]
        self.J1, self.J2, self.g = v["J1"], v["J2"], v["g"]
        l1, l2, m1, m2 = self.l1, self.l2, self.m1, self.m2
        # M11 = a + 2 b cos q2, M12 = c + b cos q2, M22 = c + J2 ... with
        self._a = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + self.J1   # M11 without the cos term
        self._b = m2 * l1 * l2                                  # coupling constant
        self._c = m2 * l2 * l2                                  # M12 without the cos term
        self._d = m2 * l2 * l2 + self.J2                        # M22
        self._g1 = (m1 + m2) * self.g * l1
        self._g2 = m2 * self.g * l2

    # --- terms of Eq. 48 -------------------------------------------------------
    def mass_matrix(self, q2):
        """(M11, M12, M22) of the symmetric inertia matrix."""
        bc = self._b * cos(q2)
        return self._a + 2.0 * bc, self._c + bc, self._d

    def coriolis_matrix(self, q2, dq1, dq2):
        """(C11, C12, C21, C22) in Christoffel form, for which dM/dt - 2C is skew.

        Its product C q' equals the paper's (with C12 = -h q2', docs/PAPER_READING.md, R2):
        see docs/DECISIONS.md, "Coriolis matrix".
        """
        h = self._b * sin(q2)
        return -h * dq2, -h * (dq1 + dq2), h * dq1, 0.0

    def coriolis_torque(self, q2, dq1, dq2):
        """C(q, q') q' as a vector."""
        h = self._b * sin(q2)
        return -h * (2.0 * dq1 + dq2) * dq2, h * dq1 * dq1

    def gravity(self, q1, q2):
        """(G1, G2)."""
        p2 = self._g2 * cos(q1 + q2)
        return self._g1 * cos(q1) + p2, p2

    def bias(self, q1, q2, dq1, dq2):
        """C q' + G."""
        h = self._b * sin(q2)
        p2 = self._g2 * cos(q1 + q2)
        return (-h * (2.0 * dq1 + dq2) * dq2 + self._g1 * cos(q1) + p2,
                h * dq1 * dq1 + p2)

    def inverse_dynamics(self, q1, q2, dq1, dq2, ddq1, ddq2):
        """tau = M q'' + C q' + G."""
        bc = self._b * cos(q2)
        h = self._b * sin(q2)
        p2 = self._g2 * cos(q1 + q2)
        m11 = self._a + 2.0 * bc
        m12 = self._c + bc
        return (m11 * ddq1 + m12 * ddq2 - h * (2.0 * dq1 + dq2) * dq2 + self._g1 * cos(q1) + p2,
                m12 * ddq1 + self._d * ddq2 + h * dq1 * dq1 + p2)

    def mass_times(self, q2, x1, x2):
        """M(q) x."""
        bc = self._b * cos(q2)
        m12 = self._c + bc
        return (self._a + 2.0 * bc) * x1 + m12 * x2, m12 * x1 + self._d * x2

    def forward_dynamics(self, q1, q2, dq1, dq2, tau1, tau2):
        """q'' = M^-1 (tau - C q' - G)."""
        bc = self._b * cos(q2)
        h = self._b * sin(q2)
        p2 = self._g2 * cos(q1 + q2)
        r1 = tau1 + h * (2.0 * dq1 + dq2) * dq2 - self._g1 * cos(q1) - p2
        r2 = tau2 - h * dq1 * dq1 - p2
        m11 = self._a + 2.0 * bc
        m12 = self._c + bc
        m22 = self._d
        det = m11 * m22 - m12 * m12
        return (m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det

    def inverse_mass_spectral_norm(self, q2):
        """||M(q)^-1||_2 = 1 / smallest eigenvalue of M (M is SPD)."""
        m11, m12, m22 = self.mass_matrix(q2)
        half_tr = 0.5 * (m11 + m22)
        disc = (0.25 * (m11 - m22) ** 2 + m12 * m12) ** 0.5
        return 1.0 / (half_tr - disc)

    def energy(self, q1, q2, dq1, dq2):
        """Kinetic + potential energy (potential zero at q1 = q2 = 0 height of the base)."""
        m11, m12, m22 = self.mass_matrix(q2)
        kinetic = 0.5 * (m11 * dq1 * dq1 + 2.0 * m12 * dq1 * dq2 + m22 * dq2 * dq2)
        potential = self._g1 * sin(q1) + self._g2 * sin(q1 + q2)
        return kinetic + potential
