"""Proposed adaptive nonsingular fast terminal sliding mode controller
(Eq. 16-17, 28-33, 39-41, 47 of the paper; Table 1), as read in docs/PAPER_READING.md, R6-R11
(R6 h and h~, R7 surface and Theta, R8 rho(x)/x, R9 the law, R10 adaptation, R11 Table 1).

Per joint i, with e = q - q_d, de = q' - q_d':

    s_i   = h(e_i) e_i + sig^r2(de_i)                                   (Eq. 17)
    x_i   = |de_i|^(r2-1),  theta_i = r2 x_i
    v_i   = -(1/r2) (h(e_i) + ht(e_i)) sig^(2-r2)(de_i)
            -(1/r2) [rho(x_i)/x_i] (lambda1 sig^r4(s_i) + lambda2 sig^r5(s_i))
            - theta_i s_i / (||Theta s|| + epsilon) eta_hat                (Eq. 30-32, 47)
    tau   = M0 (q_d'' + v) + C0 q' + G0
    eta_hat = phi0_hat + phi1_hat ||q|| + phi2_hat ||q'||^2
    d phi0_hat/dt = ||Theta s||, d phi1_hat/dt = ||Theta s|| ||q||,
    d phi2_hat/dt = ||Theta s|| ||q'||^2                                   (Eq. 41)

ht(x) = x h'(x) (Eq. 33 with a3 in its second term, R6). rho(x)/x is evaluated as
one bounded function (limit pi/(2 mu) at x = 0, R8). epsilon = 0 gives Eq. 40 (pure
unit vector, taken as 0 at Theta s = 0, R9).
"""

from math import copysign, pi, sin, sqrt

from ..params import Param, nonnegative, positive
from .base import Controller

#: below this value of c*x (c = pi/(2 mu)) sin(c x)/x is taken from its series
_SINC_SERIES = 1e-4


class ProposedANFTSMC(Controller):
    KEY = "proposed"
    TITLE = "Proposed adaptive nonsingular fast terminal sliding mode control (ANFTSMC)"

    GAIN_SPEC = (
        positive("a", 1.8, "1", "Gain a of the outer branch of h (Eq. 16)"),
        positive("a3", 1.55, "1", "Gain a3 of the outer branch of h (Eq. 16)"),
        positive("beta", 2.4, "1", "Constant beta of h (Eq. 16)"),
        Param("delta", 0.001, "rad", "Switching threshold delta of the piecewise h (Eq. 16), 0 < delta < 1",
              lower=0.0, upper=1.0, lower_open=True, upper_open=True),
        positive("mu", 0.1, "1", "Parameter mu of rho (Eq. 28)"),
        Param("r1", 1.2, "1", "Exponent r1 of h (Eq. 16), r1 > 1", lower=1.0, lower_open=True),
        Param("r2", 1.25, "1", "Exponent r2 of the sliding surface (Eq. 16-17), 1 < r2 < 2",
              lower=1.0, upper=2.0, lower_open=True, upper_open=True),
        Param("r3", 1.25, "1", "Exponent r3 of h (Eq. 16), r3 > 1", lower=1.0, lower_open=True),
        Param("r4", 18.0 / 24.0, "1", "Exponent r4 of the reaching law (Eq. 31), 0 < r4 < 1",
              lower=0.0, upper=1.0, lower_open=True, upper_open=True),
        Param("r5", 1.6, "1", "Exponent r5 of the reaching law (Eq. 31), r5 > 1", lower=1.0, lower_open=True),
        positive("lambda1", 0.6, "1", "Gain lambda1 of the reaching law (Eq. 31)"),
        positive("lambda2", 0.6, "1", "Gain lambda2 of the reaching law (Eq. 31)"),
        nonnegative("epsilon", 0.0005, "1",
                    "Boundary layer of the adaptive term (Eq. 47); 0 gives the pure unit vector of Eq. 40"),
        Param("phi0_hat_start", 11.0, "N.m", "Initial estimate phi0_hat(0) (Table 1)"),
        Param("phi1_hat_start", 2.1, "N.m/rad", "Initial estimate phi1_hat(0) (Table 1)"),
        Param("phi2_hat_start", 2.7, "N.m.s2/rad2", "Initial estimate phi2_hat(0) (Table 1)"),
    )

    STATES = (
        ("phi0_hat", "N.m", "Adaptive estimate phi0_hat of the disturbance bound (Eq. 41)"),
        ("phi1_hat", "N.m/rad", "Adaptive estimate phi1_hat of the disturbance bound (Eq. 41)"),
        ("phi2_hat", "N.m.s2/rad2", "Adaptive estimate phi2_hat of the disturbance bound (Eq. 41)"),
    )
    DIAGNOSTICS = (
        ("s1", "rad", "Sliding variable of joint 1 (Eq. 17)"),
        ("s2", "rad", "Sliding variable of joint 2 (Eq. 17)"),
        ("eta_hat", "N.m", "Estimated bound phi0_hat + phi1_hat ||q|| + phi2_hat ||dq||^2 (Eq. 47)"),
    )
    #: inputs each diagnostic depends on (default: s_i on joint i's errors)
    DEPENDENCIES = {"eta_hat": ("q1", "q2", "dq1", "dq2")}

    def configure(self, g):
        a, a3, r1, r2, r3, delta = g["a"], g["a3"], g["r1"], g["r2"], g["r3"], g["delta"]
        p = 1.0 / r2
        self._a, self._a3, self._beta, self._delta = a, a3, g["beta"], delta
        # Eq. 16: the inner coefficients make h(x) x C1 at |x| = delta
        self._a1 = a * (2.0 - r1) * delta ** (r1 - 1.0) + a3 * (2.0 - r3) * delta ** (r3 - 1.0)
        self._a2 = a * (r1 - 1.0) * delta ** (r1 - 2.0) + a3 * (r3 - 1.0) * delta ** (r3 - 2.0)
        self._r2 = r2
        self._inv_r2 = p
        # exponents of the outer (|x| >= delta) and inner branches of P = h^(1/r2)
        self._eo1, self._eo3 = r1 - p, r3 - p
        self._ei1, self._ei2 = 1.0 - p, 2.0 - p
        self._r2m1 = r2 - 1.0
        self._two_m_r2 = 2.0 - r2
        self._r4, self._r5 = g["r4"], g["r5"]
        self._lambda1, self._lambda2 = g["lambda1"], g["lambda2"]
        self._mu = g["mu"]
        self._c = pi / (2.0 * g["mu"])
        self._eps = g["epsilon"]

    # --- pieces of the law (also used by the tests) ------------------------------
    def h_terms(self, x):
        """(h(x), h(x) + ht(x)) with ht(x) = x h'(x) (Eq. 16, 33)."""
        ax = abs(x)
        if ax >= self._delta:
            u = self._a * ax ** self._eo1
            w = self._a3 * ax ** self._eo3
            du = self._eo1 * u + self._eo3 * w
        else:
            u = self._a1 * ax ** self._ei1
            w = self._a2 * ax ** self._ei2
            du = self._ei1 * u + self._ei2 * w
        P = u + w + self._beta
        h = P ** self._r2
        return h, h + self._r2 * h / P * du

    def h(self, x):
        """h(x) of Eq. 16."""
        return self.h_terms(x)[0]

    def rho_over_x(self, x):
        """rho(x)/x for x >= 0 as one bounded function (Eq. 28); pi/(2 mu) at 0."""
        if x >= self._mu:
            return 1.0 / x
        cx = self._c * x
        if cx < _SINC_SERIES:
            return self._c * (1.0 - cx * cx / 6.0)
        return sin(cx) / x

    def commanded_acceleration(self, q1, q2, dq1, dq2, e1, e2, de1, de2, ddqd1, ddqd2):
        r2 = self._r2
        inv_r2 = self._inv_r2
        r2m1 = self._r2m1
        tmr = self._two_m_r2
        r4, r5, lambda1, lambda2 = self._r4, self._r5, self._lambda1, self._lambda2
        h1, hs1 = self.h_terms(e1)
        h2, hs2 = self.h_terms(e2)
        ade1 = abs(de1)
        ade2 = abs(de2)
        x1 = ade1 ** r2m1
        x2 = ade2 ** r2m1
        s1 = h1 * e1 + copysign(ade1 ** r2, de1)
        s2 = h2 * e2 + copysign(ade2 ** r2, de2)
        as1 = abs(s1)
        as2 = abs(s2)
        th1 = r2 * x1
        th2 = r2 * x2
        ts1 = th1 * s1
        ts2 = th2 * s2
        nts = sqrt(ts1 * ts1 + ts2 * ts2)
        nq = sqrt(q1 * q1 + q2 * q2)
        ndq2 = dq1 * dq1 + dq2 * dq2
        est = self.estimates
        eta = est[0] + est[1] * nq + est[2] * ndq2
        den = nts + self._eps
        k = eta / den if den > 0.0 else 0.0
        v1 = (-inv_r2 * hs1 * copysign(ade1 ** tmr, de1)
              - inv_r2 * self.rho_over_x(x1) * (lambda1 * copysign(as1 ** r4, s1)
                                                + lambda2 * copysign(as1 ** r5, s1))
              - ts1 * k)
        v2 = (-inv_r2 * hs2 * copysign(ade2 ** tmr, de2)
              - inv_r2 * self.rho_over_x(x2) * (lambda1 * copysign(as2 ** r4, s2)
                                                + lambda2 * copysign(as2 ** r5, s2))
              - ts2 * k)
        return ddqd1 + v1, ddqd2 + v2, (s1, s2, eta), (nts, nts * nq, nts * ndq2)
