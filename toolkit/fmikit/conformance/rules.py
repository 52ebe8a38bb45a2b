"""What the checks judge by: the two levels, the clauses of the FMI standards, fmikit's house rules, and the
findings a check records.

``standard`` judges what FMI 2.0 / FMI 3.0 require: each failure names its clause ("FMI 2.0 §2.1.3"). ``strict``
adds fmikit's house rules (:data:`HOUSE_RULES`): at ``standard`` a house rule that does not hold is advice, at
``strict`` a failure. A check records both in one run; the level only decides the verdict.
"""
from __future__ import annotations

from typing import NamedTuple

STANDARD, STRICT = "standard", "strict"
LEVELS = (STANDARD, STRICT)


class Clause(NamedTuple):
    """A section of FMI 2.0 (2.0.x) and its FMI 3.0 counterpart, with the FMI 2.0 title."""
    fmi2: str
    fmi3: str
    title: str


#: the clauses the checks enforce, by key
CLAUSES = {
    "status": Clause("2.1.3", "2.2.3", "Status Returned by Functions"),
    "instantiate": Clause("2.1.5", "2.3.1", "Creation, Destruction and Logging of FMU Instances"),
    "initialize": Clause("2.1.6", "2.3.2", "Initialization, Termination, and Resetting an FMU"),
    "values": Clause("2.1.7", "2.2.6.2", "Getting and Setting Variable Values"),
    "fmu-state": Clause("2.1.8", "2.2.6.3", "Getting and Setting the Complete FMU State"),
    "description": Clause("2.2", "2.4", "FMI Description Schema"),
    "model-variables": Clause("2.2.7", "2.4.7", "Definition of Model Variables"),
    "model-structure": Clause("2.2.8", "2.4.8", "Definition of the Model Structure"),
    "default-experiment": Clause("2.2.5", "2.4.5", "Definition of a Default Experiment"),
    "distribution": Clause("2.3", "2.5", "FMU Distribution"),
    "do-step": Clause("4.2.2", "4.2.1", "Computation (fmi2DoStep; FMI 3.0: Step Mode)"),
    "capabilities": Clause("4.3.1", "4.4", "Description Schema of Co-Simulation (capability flags)"),
    "state-machine": Clause("4.2.4", "4.2", "State Machine of Calling Sequence from Master to Slave"),
    "me-evaluation": Clause("3.2.1", "3.2.1", "Providing Independent Variables (Model Exchange; FMI 3.0: "
                                              "Continuous-Time Mode)"),
    "me-events": Clause("3.2.2", "2.3", "Evaluation of Model Equations: the event iteration (FMI 3.0: Event Mode)"),
    "me-state-machine": Clause("3.2.3", "3.2", "State Machine of Calling Sequence (Model Exchange)"),
}


def clause(key: str, version: int) -> str:
    """``key``'s section in FMI ``version``: "FMI 2.0 §2.1.3"."""
    c = CLAUSES[key]
    return f"FMI {version}.0 §{c.fmi2 if version == 2 else c.fmi3}"


#: fmikit's house rules, beyond what the standards require (their key: what they ask)
HOUSE_RULES = {
    "units-descriptions": "every Real (FMI 3.0: float) variable declares a unit and every variable a description",
    "invalid-values-refused": "a NaN, infinite or out-of-range parameter or input is refused with an error "
                              "status and a message naming the variable, the value and the violated bound",
    "usable-after-refusal": "a refused call changes nothing: the values stay and the instance goes on",
    "bad-steps-refused": "a communication step that is zero, negative or not finite is refused with an error "
                         "status and a message, and returns",
    "wrong-calls-refused": "calls the state machine does not allow, setting an output or a fixed parameter "
                           "after initialization, unknown value references and calls to an instance whose "
                           "initialization failed are refused with an error status",
    "foreign-states-refused": "an FMU state that is not one of this FMU (another FMU's, garbage, truncated) is "
                              "refused with an error status and a message, and changes nothing",
    "finite-outputs": "an output read with an OK status is finite",
    "exact-dependencies": "every dependency ModelStructure declares shows in the outputs",
}


class Failure(AssertionError):
    """A requirement of the standard does not hold (``clause``: a key of :data:`CLAUSES`)."""

    def __init__(self, message, clause="status"):
        super().__init__(message)
        self.clause = clause


class Advice(Exception):
    """A house rule does not hold (``rule``: a key of :data:`HOUSE_RULES`)."""

    def __init__(self, message, rule):
        super().__init__(message)
        self.rule = rule


class NotChecked(Exception):
    """What a check cannot do here (the reason says why): "not checked: <reason>"."""


class FatalStatus(Exception):
    """The FMU returned fatal: no function of any of its instances may be called any more in this process."""


def expect(condition, message, clause="status"):
    """A requirement of the standard (:class:`Failure` when it does not hold)."""
    if not condition:
        raise Failure(message, clause)


def expect_house(condition, message, rule):
    """A house rule (:class:`Advice` when it does not hold)."""
    if not condition:
        raise Advice(message, rule)


class Findings:
    """What one check found: failures (clause key, text), advice (rule, text), and what it did not check."""

    #: advice lines kept per rule (the rest is counted)
    MAX_PER_RULE = 4

    def __init__(self):
        self.failures: list[tuple[str, str]] = []
        self.advice: list[tuple[str, str]] = []
        self.not_checked: list[str] = []
        self._more: dict[str, int] = {}

    def advise(self, rule: str, message: str):
        if rule not in HOUSE_RULES:
            raise KeyError(f"unknown house rule {rule!r}")
        if (rule, message) in self.advice:
            return
        if sum(r == rule for r, _ in self.advice) >= self.MAX_PER_RULE:
            self._more[rule] = self._more.get(rule, 0) + 1
            return
        self.advice.append((rule, message))

    def fail(self, clause_key: str, message: str):
        self.failures.append((clause_key, message))

    def more(self):
        """{rule: advice lines left out}."""
        return dict(self._more)
