"""The outcome of one check on one FMU, judged at a level (``fmikit.check`` reports the same objects)."""
from __future__ import annotations

from pathlib import Path

from .rules import LEVELS, STANDARD, STRICT


class Result:
    """One check on one FMU: what failed against the standard (``failures``: (clause, text), the clause as
    "FMI 2.0 §2.1.3"), the house rules that do not hold (``advice``: (rule, text)), what the check did not do
    (``not_checked``: the reason, or None) and a one-line ``summary`` of what held.

    ``status`` is judged at ``level``: "fail" when the standard fails (at ``strict`` also when a house rule
    does), "not checked" when the check could not run, "pass" otherwise.
    """

    def __init__(self, fmu, check, summary="", failures=(), advice=(), not_checked=None, seconds=0.0, title=None,
                 level=STANDARD, more=None):
        if level not in LEVELS:
            raise ValueError(f"level {level!r} must be one of {', '.join(LEVELS)}")
        self.fmu, self.check, self.summary = str(fmu), check, summary
        self.failures = [tuple(f) for f in failures]
        self.advice = [tuple(a) for a in advice]
        self.not_checked, self.seconds, self.level = not_checked, seconds, level
        self.title = title or check
        self.more = dict(more or {})

    def at(self, level) -> "Result":
        """The same result judged at ``level``."""
        return Result(self.fmu, self.check, self.summary, self.failures, self.advice, self.not_checked,
                      self.seconds, self.title, level, self.more)

    @property
    def status(self) -> str:
        if self.failures or (self.level == STRICT and self.advice):
            return "fail"
        if self.not_checked is not None and not self.advice:
            return "not checked"
        return "pass"

    @property
    def ok(self) -> bool:
        return self.status != "fail"

    @property
    def message(self) -> str:
        """The failures (and at ``strict`` the house rules broken), else the summary."""
        parts = [f"{c}: {m}" for c, m in self.failures]
        if self.level == STRICT:
            parts += [f"house rule {r}: {m}" for r, m in self.advice]
        if parts:
            return "; ".join(parts)
        if self.not_checked is not None:
            return f"not checked: {self.not_checked}"
        return self.summary

    def lines(self) -> list[str]:
        """The report lines of this result: its verdict, then each failure and each advice line."""
        head = f"  {self.status.upper():11} {self.title}"
        if self.seconds:
            head += f" ({self.seconds:.1f} s)"
        if self.not_checked is not None:
            head += f": not checked: {self.not_checked}"
        elif not self.failures and not (self.level == STRICT and self.advice):
            head += f": {self.summary}" if self.summary else ""
        out = [head]
        out += [f"      FAIL {c}: {m}" for c, m in self.failures]
        word = "FAIL house rule" if self.level == STRICT else "advice (house rule"
        close = "" if self.level == STRICT else ")"
        out += [f"      {word} {r}{close}: {m}" for r, m in self.advice]
        out += [f"      ... {n} more on {r}" for r, n in self.more.items()]
        return out

    def as_dict(self):
        return {"fmu": self.fmu, "check": self.check, "title": self.title, "level": self.level,
                "status": self.status, "ok": self.ok, "message": self.message, "summary": self.summary,
                "failures": [list(f) for f in self.failures], "advice": [list(a) for a in self.advice],
                "not_checked": self.not_checked, "seconds": self.seconds}

    @classmethod
    def from_dict(cls, d, fmu=None, level=STANDARD):
        return cls(fmu or d.get("fmu", ""), d["check"], d.get("summary", ""), d.get("failures", ()),
                   d.get("advice", ()), d.get("not_checked"), d.get("seconds", 0.0), d.get("title"), level,
                   d.get("more"))

    def __repr__(self):
        return f"Result({Path(self.fmu).name}, {self.title}, {self.status}: {self.message})"

