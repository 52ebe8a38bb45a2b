"""ANFTSMC of reference [16] (Eq. 51 of the paper; Table 2), as read in
docs/PAPER_READING.md, R12 (alpha = 2 where Table 2 prints 0.2; omega2_hat where Eq. 51 prints omega1_hat).

With x1 = e, x2 = de:

    s   = x1 + k1 sig^alpha(x1) + k2 sig^beta(x2)
    tau = M0 q_d'' + C0 q' + G0
          - M0/(beta k2) |x2|^(2-beta) (1 + alpha k1 |x1|^(alpha-1)) sign(x2)
          - M0 [k s + (w1_hat + w2_hat ||q|| + w3_hat ||q'||^2 + eta) sign(s)]
    d w1_hat/dt = rho0 ||s|| ||x2||^(beta-1)
    d w2_hat/dt = rho1 ||s|| ||x2||^(beta-1) ||q||
    d w3_hat/dt = rho2 ||s|| ||x2||^(beta-1) ||q'||^2

sign is elementwise with sign(0) = 0; powers are componentwise.
"""

from math import copysign, sqrt

from ..params import Param, nonnegative, positive
from .base import Controller


def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


class ANFTSMC16(Controller):
    KEY = "anftsmc16"
    TITLE = "Adaptive nonsingular fast terminal sliding mode control of [16]"

    GAIN_SPEC = (
        Param("alpha", 2.0, "1",
              "Exponent alpha of the position term of the surface (Table 2 prints 0.2, read as 2); alpha >= 1 "
              "keeps the law nonsingular at e = 0", lower=1.0),
        Param("beta", 5.0 / 3.0, "1", "Exponent beta of the velocity term of the surface, 1 < beta < 2",
              lower=1.0, upper=2.0, lower_open=True, upper_open=True),
        positive("k1", 1.0, "1", "Gain k1 of the surface"),
        positive("k2", 1.0, "1", "Gain k2 of the surface"),
        nonnegative("eta", 250.0, "rad/s2", "Constant switching gain eta"),
        positive("k", 250.0, "1/s2", "Proportional reaching gain k"),
        nonnegative("rho0", 0.01, "1", "Adaptation gain rho0"),
        nonnegative("rho1", 0.01, "1", "Adaptation gain rho1"),
        nonnegative("rho2", 0.01, "1", "Adaptation gain rho2"),
        Param("omega1_hat_start", 0.0, "rad/s2", "Initial estimate omega1_hat(0) (Table 2)"),
        Param("omega2_hat_start", 0.0, "1/s2", "Initial estimate omega2_hat(0) (Table 2)"),
        Param("omega3_hat_start", 0.0, "1/rad", "Initial estimate omega3_hat(0) (Table 2)"),
    )
    STATES = (
        ("omega1_hat", "rad/s2", "Adaptive estimate omega1_hat of the uncertainty bound"),
        ("omega2_hat", "1/s2", "Adaptive estimate omega2_hat of the uncertainty bound"),
        ("omega3_hat", "1/rad", "Adaptive estimate omega3_hat of the uncertainty bound"),
    )
    DIAGNOSTICS = (
        ("s1", "rad", "Sliding variable of joint 1"),
        ("s2", "rad", "Sliding variable of joint 2"),
    )

    def configure(self, g):
        self._alpha, self._beta = g["alpha"], g["beta"]
        self._am1 = g["alpha"] - 1.0
        self._bm1 = g["beta"] - 1.0
        self._tmb = 2.0 - g["beta"]
        self._k1, self._k2 = g["k1"], g["k2"]
        self._ak1 = g["alpha"] * g["k1"]
        self._inv_bk2 = 1.0 / (g["beta"] * g["k2"])
        self._eta, self._k = g["eta"], g["k"]
        self._rho0, self._rho1, self._rho2 = g["rho0"], g["rho1"], g["rho2"]

    def commanded_acceleration(self, q1, q2, dq1, dq2, x11, x12, x21, x22, ddqd1, ddqd2):
        # x1 = e, x2 = de in the notation of [16]
        alpha, beta, k1, k2 = self._alpha, self._beta, self._k1, self._k2
        ax11, ax12, ax21, ax22 = abs(x11), abs(x12), abs(x21), abs(x22)
        s1 = x11 + k1 * copysign(ax11 ** alpha, x11) + k2 * copysign(ax21 ** beta, x21)
        s2 = x12 + k1 * copysign(ax12 ** alpha, x12) + k2 * copysign(ax22 ** beta, x22)
        nq = sqrt(q1 * q1 + q2 * q2)
        ndq2 = dq1 * dq1 + dq2 * dq2
        est = self.estimates
        sw = est[0] + est[1] * nq + est[2] * ndq2 + self._eta
        ak1, am1, tmb, ibk2, k = self._ak1, self._am1, self._tmb, self._inv_bk2, self._k
        u1 = (-ibk2 * ax21 ** tmb * (1.0 + ak1 * ax11 ** am1) * _sign(x21)
              - k * s1 - sw * _sign(s1))
        u2 = (-ibk2 * ax22 ** tmb * (1.0 + ak1 * ax12 ** am1) * _sign(x22)
              - k * s2 - sw * _sign(s2))
        g = sqrt(s1 * s1 + s2 * s2) * sqrt(x21 * x21 + x22 * x22) ** self._bm1
        return (ddqd1 + u1, ddqd2 + u2, (s1, s2),
                (self._rho0 * g, self._rho1 * g * nq, self._rho2 * g * ndq2))
