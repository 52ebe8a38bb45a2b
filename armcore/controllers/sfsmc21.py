"""SFSMC of reference [21] (Eq. 53 of the paper; Table 2), as read in
docs/PAPER_READING.md, R14.

With x1 = e, x2 = de:

    s    = x2 + C1 F(x1) + C2 sig^beta(x1)
    tau  = tau0 + tau1 + tau2
    tau0 = M0 q_d'' + C0 q' + G0 - C1 M0 A(x1) x2 - C2 M0 B^(beta-1)(x1) x2
    tau1 = -K1 sig^gamma1(s) - K2 sig^gamma2(s)                 (torque units, no M0)
    tau2 = -b(s) (b0 + b1 ||q'||^2 + sigma ||tau0 + tau1||) / (1 - sigma)
    f(x) = sig^alpha(x) for |x| >= delta, Ka sig^r(x) + Kb x for |x| < delta,
    A(x1) = diag f'(x1_i), B^(beta-1)(x1) = beta diag |x1_i|^(beta-1),
    b(s) = s/||s|| (0 at s = 0).

Ka, Kb make f C1 at |x| = delta:
    Ka = (1 - alpha)/(1 - r) delta^(alpha - r),  Kb = (alpha - r)/(1 - r) delta^(alpha - 1).
C1, C2 (= c I) and K1, K2 (= k I) are scalars (diagonal matrices with equal entries).
sigma is not given in the paper: default 0.35 (docs/PAPER_READING.md, R14).
"""

from math import copysign, sqrt

from ..params import Param, nonnegative, positive
from .base import Controller


class SFSMC21(Controller):
    KEY = "sfsmc21"
    TITLE = "Sliding mode control of [21] (SFSMC)"

    GAIN_SPEC = (
        Param("alpha", 0.7, "1", "Exponent alpha of the outer branch of f, 0 < alpha < 1",
              lower=0.0, upper=1.0, lower_open=True, upper_open=True),
        Param("beta", 1.9, "1", "Exponent beta of the surface, beta > 1", lower=1.0, lower_open=True),
        Param("gamma1", 2.5, "1", "Exponent gamma1 of the reaching law, gamma1 > 1", lower=1.0, lower_open=True),
        Param("gamma2", 0.5, "1", "Exponent gamma2 of the reaching law, 0 < gamma2 < 1",
              lower=0.0, upper=1.0, lower_open=True, upper_open=True),
        positive("C1", 3.0, "1/s", "Gain C1 of the surface (C1 = c I)"),
        positive("C2", 3.0, "1/s", "Gain C2 of the surface (C2 = c I)"),
        positive("K1", 5.0, "N.m", "Gain K1 of the reaching law (K1 = k I)"),
        positive("K2", 5.0, "N.m", "Gain K2 of the reaching law (K2 = k I)"),
        Param("r", 1.7, "1", "Exponent r of the inner branch of f, r > 1", lower=1.0, lower_open=True),
        positive("delta", 0.3, "rad", "Switching threshold delta of f"),
        nonnegative("b0", 12.0, "N.m", "Known uncertainty bound b0"),
        nonnegative("b1", 2.2, "N.m.s2/rad2", "Known uncertainty bound b1"),
        Param("sigma", 0.35, "1",
              "Relative model error bound sigma, 0 <= sigma < 1 (not given in the paper; 0.35 reproduces "
              "its SFSMC row)", lower=0.0, upper=1.0, upper_open=True),
    )
    STATES = ()
    DIAGNOSTICS = (
        ("s1", "rad/s", "Sliding variable of joint 1"),
        ("s2", "rad/s", "Sliding variable of joint 2"),
    )

    def configure(self, g):
        alpha, r, delta = g["alpha"], g["r"], g["delta"]
        self._alpha, self._r, self._delta = alpha, r, delta
        self._am1 = alpha - 1.0
        self._rm1 = r - 1.0
        self._Ka = (1.0 - alpha) / (1.0 - r) * delta ** (alpha - r)
        self._Kb = (alpha - r) / (1.0 - r) * delta ** (alpha - 1.0)
        self._Kar = self._Ka * r
        self._beta = g["beta"]
        self._bm1 = g["beta"] - 1.0
        self._g1, self._g2 = g["gamma1"], g["gamma2"]
        self._C1, self._C2 = g["C1"], g["C2"]
        self._K1, self._K2 = g["K1"], g["K2"]
        self._b0, self._b1 = g["b0"], g["b1"]
        self._sigma = g["sigma"]
        self._inv_1ms = 1.0 / (1.0 - g["sigma"])

    def f_terms(self, x):
        """(f(x), f'(x))."""
        ax = abs(x)
        if ax >= self._delta:
            p = ax ** self._am1
            return copysign(p * ax, x), self._alpha * p
        p = ax ** self._rm1
        return self._Ka * copysign(p * ax, x) + self._Kb * x, self._Kar * p + self._Kb

    def commanded_acceleration(self, q1, q2, dq1, dq2, x11, x12, x21, x22, ddqd1, ddqd2):
        # x1 = e, x2 = de in the notation of [21]; a = q_d'' - (C1 A(x1) + C2 B^(beta-1)(x1)) x2 (tau0)
        beta, bm1, C1, C2 = self._beta, self._bm1, self._C1, self._C2
        f1, fp1 = self.f_terms(x11)
        f2, fp2 = self.f_terms(x12)
        ax11, ax12 = abs(x11), abs(x12)
        pb1 = ax11 ** bm1
        pb2 = ax12 ** bm1
        s1 = x21 + C1 * f1 + C2 * copysign(pb1 * ax11, x11)
        s2 = x22 + C1 * f2 + C2 * copysign(pb2 * ax12, x12)
        return (ddqd1 - (C1 * fp1 + C2 * beta * pb1) * x21,
                ddqd2 - (C1 * fp2 + C2 * beta * pb2) * x22, (s1, s2), ())

    def torque(self, q1, q2, dq1, dq2, qd1, qd2, dqd1, dqd2, ddqd1, ddqd2):
        """tau0 (Controller.torque) + tau1 + tau2, the terms of [21] outside M0."""
        t01, t02 = Controller.torque(self, q1, q2, dq1, dq2, qd1, qd2, dqd1, dqd2, ddqd1, ddqd2)
        s1, s2 = self.diag
        as1, as2 = abs(s1), abs(s2)
        g1, g2, K1, K2 = self._g1, self._g2, self._K1, self._K2
        t11 = -K1 * copysign(as1 ** g1, s1) - K2 * copysign(as1 ** g2, s1)
        t12 = -K1 * copysign(as2 ** g1, s2) - K2 * copysign(as2 ** g2, s2)
        ns = sqrt(s1 * s1 + s2 * s2)
        if ns > 0.0:
            u1 = t01 + t11
            u2 = t02 + t12
            k = self._inv_1ms * (self._b0 + self._b1 * (dq1 * dq1 + dq2 * dq2)
                                 + self._sigma * sqrt(u1 * u1 + u2 * u2)) / ns
            t21 = -k * s1
            t22 = -k * s2
        else:
            t21 = t22 = 0.0
        return t01 + t11 + t21, t02 + t12 + t22
