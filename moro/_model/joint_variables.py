"""Joint variables as functions of time: ``q_1(t)``, the objects
``sympy.physics.vector.dynamicsymbols`` makes (an undefined function of the Symbol ``t``, equal
to them), without importing ``sympy.physics``, which loads SymPy's unit system (about 0.4 s of
every ``import moro``)."""

from __future__ import annotations

from sympy import Function, Symbol
from sympy.core.function import AppliedUndef

TIME = Symbol("t")  # the time of dynamicsymbols (``dynamicsymbols._t``)


def joint_variable(name: str) -> AppliedUndef:
    """``name(t)``, equal to ``dynamicsymbols(name)``."""
    return Function(name)(TIME)
