"""Common shape of the four controllers (a sampled-data law with adaptive state).

Contract, used by the FMU spec (controller_fmu) and by the direct loop alike:

* ``torque(q1, q2, dq1, dq2, qd1, qd2, dqd1, dqd2, ddqd1, ddqd2)`` returns
  (tau1, tau2) [N.m] computed from the measurements and the reference at the
  current sampling instant and the current adaptive estimates. It is a pure
  function of its arguments and of the state: calling it twice gives the same
  torque. It also stores the diagnostics (``diagnostics()``) and the rates of
  the adaptive estimates at that instant.
* ``advance(h)`` moves the adaptive estimates from t to t + h by one explicit
  Euler step with the rates of the last ``torque`` call (a sampled-data
  adaptation law evaluated at the sampling instants).
* ``get_state()`` / ``set_state(list)`` hold everything the controller
  remembers (JSON-serialisable floats).

Every law here is a computed-torque law on the nominal model (docs/PAPER_READING.md, R5):

    e = q - q_d,  de = q' - q_d',  tau = M0(q) a + C0(q, q') q' + G0(q)

``torque`` does that shared part once: the tracking errors, then the law's
``commanded_acceleration`` (a = q_d'' + v, with the law's diagnostics and rates),
then M0 a + (C0 q' + G0). A law with a torque term outside M0 (SFSMC [21])
adds it to the result of ``Controller.torque``. Do not reorder, merge or
reassociate any floating-point operation here or in a law: the results are
pinned bit for bit (tests/test_pinned_results.py) and compiled twins of the laws
must reproduce them.
"""

from ..arm import NOMINAL_ARM_SPEC, Arm
from ..params import validated


class Controller:
    #: short name used by the study ("proposed", "anftsmc16", ...)
    KEY = ""
    #: human title
    TITLE = ""
    #: law parameters (armcore.params.Param), excluding the nominal arm
    GAIN_SPEC = ()
    #: (name, unit, description) of each adaptive estimate; its initial value is
    #: the gain parameter named ``<name>_start``
    STATES = ()
    #: (name, unit, description) of each diagnostic output besides the estimates
    DIAGNOSTICS = ()

    def __init__(self, owner="", nominal=None, **gains):
        self.gains = validated(self.GAIN_SPEC, gains, owner)
        self.model = Arm(NOMINAL_ARM_SPEC, owner + "nominal.", **(nominal or {}))
        self.configure(self.gains)
        self.estimates = [0.0] * len(self.STATES)
        self.rates = [0.0] * len(self.STATES)
        self.diag = [0.0] * len(self.DIAGNOSTICS)
        self.reset()

    def configure(self, g):
        """Derive the constants of the law from the checked gains (override)."""

    def reset(self):
        for i, (name, _unit, _desc) in enumerate(self.STATES):
            self.estimates[i] = self.gains[name + "_start"]
            self.rates[i] = 0.0
        for i in range(len(self.diag)):
            self.diag[i] = 0.0

    def torque(self, q1, q2, dq1, dq2, qd1, qd2, dqd1, dqd2, ddqd1, ddqd2):
        """(tau1, tau2) = M0 a + C0 q' + G0 with a from ``commanded_acceleration``."""
        e1 = q1 - qd1
        e2 = q2 - qd2
        de1 = dq1 - dqd1
        de2 = dq2 - dqd2
        a1, a2, diag, rates = self.commanded_acceleration(q1, q2, dq1, dq2, e1, e2, de1, de2, ddqd1, ddqd2)
        # in place: callers may hold these lists (cosim.direct binds them once per run)
        self.diag[:] = diag
        self.rates[:] = rates
        model = self.model
        m1, m2 = model.mass_times(q2, a1, a2)
        b1, b2 = model.bias(q1, q2, dq1, dq2)
        return m1 + b1, m2 + b2

    def commanded_acceleration(self, q1, q2, dq1, dq2, e1, e2, de1, de2, ddqd1, ddqd2):
        """The law (override): (a1, a2, diagnostics, rates).

        a = q_d'' + v is the acceleration the nominal inertia M0 multiplies; ``diagnostics``
        has one value per DIAGNOSTICS entry, ``rates`` one time derivative per STATES entry,
        both at this instant. e = q - q_d and de = q' - q_d' per joint.
        """
        raise NotImplementedError

    def advance(self, h):
        est, rates = self.estimates, self.rates
        for i in range(len(est)):
            est[i] += h * rates[i]

    def get_state(self):
        return list(self.estimates)

    def set_state(self, state):
        if len(state) != len(self.estimates):
            raise ValueError(f"state has {len(state)} values, expected {len(self.estimates)}")
        for i, x in enumerate(state):
            self.estimates[i] = float(x)

    def diagnostics(self):
        """Diagnostic values of the last torque call, in DIAGNOSTICS order."""
        return self.diag
