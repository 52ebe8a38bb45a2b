"""External torque disturbance, Eq. 49 (docs/PAPER_READING.md, R3).

tau_d,i(t) = A_i sin(2 pi f t) + B_i sin(w_i t + phi_i), with the paper's
A = (0.5, 0.5), f = 100 Hz, B = (2, 1), w = (1, 2) rad/s, phi = (0, pi/2)
(so joint 2's slow term is cos 2t).
"""

from math import pi, sin

from .params import Param, free, nonnegative, validated

DISTURBANCE_SPEC = (
    Param("disturbance_on", True, "", "Apply the external disturbance of Eq. 49", kind="bool"),
    free("hf_amplitude1", 0.5, "N.m", "Amplitude of the high-frequency disturbance on joint 1"),
    free("hf_amplitude2", 0.5, "N.m", "Amplitude of the high-frequency disturbance on joint 2"),
    nonnegative("hf_frequency", 100.0, "Hz", "Frequency of the high-frequency disturbance"),
    free("lf_amplitude1", 2.0, "N.m", "Amplitude of the low-frequency disturbance on joint 1"),
    free("lf_amplitude2", 1.0, "N.m", "Amplitude of the low-frequency disturbance on joint 2"),
    nonnegative("lf_angular_frequency1", 1.0, "rad/s", "Angular frequency of the low-frequency disturbance on joint 1"),
    nonnegative("lf_angular_frequency2", 2.0, "rad/s", "Angular frequency of the low-frequency disturbance on joint 2"),
    free("lf_phase1", 0.0, "rad", "Phase of the low-frequency disturbance on joint 1"),
    free("lf_phase2", pi / 2, "rad", "Phase of the low-frequency disturbance on joint 2 (pi/2: cos)"),
)


class Disturbance:
    __slots__ = ("on", "a1", "a2", "w_hf", "b1", "b2", "w1", "w2", "p1", "p2")

    def __init__(self, owner="", **values):
        v = validated(DISTURBANCE_SPEC, values, owner)
        self.on = v["disturbance_on"]
        self.a1, self.a2 = v["hf_amplitude1"], v["hf_amplitude2"]
        self.w_hf = 2.0 * pi * v["hf_frequency"]
        self.b1, self.b2 = v["lf_amplitude1"], v["lf_amplitude2"]
        self.w1, self.w2 = v["lf_angular_frequency1"], v["lf_angular_frequency2"]
        self.p1, self.p2 = v["lf_phase1"], v["lf_phase2"]

    def torque(self, t):
        """(tau_d1, tau_d2) at time t [s]."""
        if not self.on:
            return 0.0, 0.0
        hf = sin(self.w_hf * t)
        return (self.a1 * hf + self.b1 * sin(self.w1 * t + self.p1),
                self.a2 * hf + self.b2 * sin(self.w2 * t + self.p2))
