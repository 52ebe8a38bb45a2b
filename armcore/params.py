"""The arm's parameter tables are :class:`fmikit.spec.Parameter` declarations; this module only spells them
the study's way (``default``, ``lower``/``upper`` and their open ends) and re-exports the toolkit's
check. Bounds, the check and its message live once, in fmikit.spec."""

from fmikit.spec import BoundError as ParameterError
from fmikit.spec import Parameter, validated

__all__ = ["Param", "ParameterError", "free", "nonnegative", "positive", "validated"]


class Param(Parameter):
    """One scalar parameter of the study: ``lower``/``upper`` are bounds (None = unbounded),
    ``lower_open``/``upper_open`` make them strict; ``kind`` is "real" or "bool"."""

    __slots__ = ()

    def __init__(self, name, default, unit, description, lower=None, upper=None,
                 lower_open=False, upper_open=False, kind="real"):
        super().__init__(name, default, unit, description, min=lower, max=upper, kind=kind,
                         min_open=lower_open, max_open=upper_open)

    # the study's names of the declaration
    default = property(lambda self: self.start)
    lower = property(lambda self: self.min)
    upper = property(lambda self: self.max)
    lower_open = property(lambda self: self.min_open)
    upper_open = property(lambda self: self.max_open)


def positive(name, default, unit, description):
    return Param(name, default, unit, description, lower=0.0, lower_open=True)


def nonnegative(name, default, unit, description):
    return Param(name, default, unit, description, lower=0.0)


def free(name, default, unit, description):
    return Param(name, default, unit, description)
