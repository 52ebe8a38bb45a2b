"""FNTSMC of reference [17] (Eq. 52 of the paper; Table 2), as read in
docs/PAPER_READING.md, R13 ((xi + K1) where Eq. 52 prints (xi + s)).

With x1 = e, x2 = de:

    s   = x1 + sig^gamma1(x1) + sig^gamma2(x2)
    tau = -M0 [K2 s + (xi + K1) s/||s|| + F2
               + (1/gamma2) (I + gamma1 D^(gamma1-1)(x1)) sig^(2-gamma2)(x2)]
    xi  = ||M0^-1|| (b0 + b1 ||q|| + b2 ||q'||^2)      (spectral norm)
    F2  = -M0^-1 (C0 q' + G0) - q_d''

so tau = M0 (q_d'' - K2 s - (xi + K1) s/||s|| - ...) + C0 q' + G0.
s/||s|| is 0 at s = 0.
"""

from math import copysign, sqrt

from ..params import Param, nonnegative, positive
from .base import Controller


class FNTSMC17(Controller):
    KEY = "fntsmc17"
    TITLE = "Fast nonsingular terminal sliding mode control of [17]"

    GAIN_SPEC = (
        Param("gamma1", 2.0, "1", "Exponent gamma1 of the position term of the surface, gamma1 >= 1 "
              "(nonsingular at e = 0)", lower=1.0),
        Param("gamma2", 5.0 / 3.0, "1", "Exponent gamma2 of the velocity term of the surface, 1 < gamma2 < 2",
              lower=1.0, upper=2.0, lower_open=True, upper_open=True),
        positive("K1", 1.0, "rad/s2", "Gain K1 of the unit-vector term"),
        positive("K2", 2.0, "1/s2", "Proportional reaching gain K2"),
        nonnegative("b0", 12.0, "N.m", "Known uncertainty bound b0"),
        nonnegative("b1", 2.2, "N.m/rad", "Known uncertainty bound b1"),
        nonnegative("b2", 2.8, "N.m.s2/rad2", "Known uncertainty bound b2"),
    )
    STATES = ()
    DIAGNOSTICS = (
        ("s1", "rad", "Sliding variable of joint 1"),
        ("s2", "rad", "Sliding variable of joint 2"),
        ("xi", "rad/s2", "Switching gain xi = ||M0^-1|| (b0 + b1 ||q|| + b2 ||dq||^2)"),
    )
    #: inputs each diagnostic depends on (default: s_i on joint i's errors)
    DEPENDENCIES = {"xi": ("q1", "q2", "dq1", "dq2")}

    def configure(self, g):
        self._g1, self._g2 = g["gamma1"], g["gamma2"]
        self._g1m1 = g["gamma1"] - 1.0
        self._tmg2 = 2.0 - g["gamma2"]
        self._inv_g2 = 1.0 / g["gamma2"]
        self._K1, self._K2 = g["K1"], g["K2"]
        self._b0, self._b1, self._b2 = g["b0"], g["b1"], g["b2"]

    def commanded_acceleration(self, q1, q2, dq1, dq2, x11, x12, x21, x22, ddqd1, ddqd2):
        # x1 = e, x2 = de in the notation of [17]
        g1, g2 = self._g1, self._g2
        ax11, ax12, ax21, ax22 = abs(x11), abs(x12), abs(x21), abs(x22)
        s1 = x11 + copysign(ax11 ** g1, x11) + copysign(ax21 ** g2, x21)
        s2 = x12 + copysign(ax12 ** g1, x12) + copysign(ax22 ** g2, x22)
        xi = self.model.inverse_mass_spectral_norm(q2) * (
            self._b0 + self._b1 * sqrt(q1 * q1 + q2 * q2) + self._b2 * (dq1 * dq1 + dq2 * dq2))
        ns = sqrt(s1 * s1 + s2 * s2)
        ku = (xi + self._K1) / ns if ns > 0.0 else 0.0
        K2, ig2, g1m1, tmg2 = self._K2, self._inv_g2, self._g1m1, self._tmg2
        u1 = -K2 * s1 - ku * s1 - ig2 * (1.0 + g1 * ax11 ** g1m1) * copysign(ax21 ** tmg2, x21)
        u2 = -K2 * s2 - ku * s2 - ig2 * (1.0 + g1 * ax12 ** g1m1) * copysign(ax22 ** tmg2, x22)
        return ddqd1 + u1, ddqd2 + u2, (s1, s2, xi), ()
