"""The argument checks the visualization needs that :mod:`moro._model.checks` lacks yet.

Each raises a :mod:`moro.errors` error naming the argument, the value and what was expected,
like the checks there. TODO(checks): move to moro._model.checks.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, TypeVar

from moro._model import checks
from moro.errors import InvalidTypeError, InvalidValueError

T = TypeVar("T")


# TODO(checks): move to moro._model.checks
def instance(value: Any, name: str, kind: type[T], message: str | None = None) -> T:
    """``value`` when it is a ``kind``; else :class:`~moro.errors.InvalidTypeError`.

    ``message`` replaces the default one (``"<name> must be a <kind>, got <type>"``).
    """
    if not isinstance(value, kind):
        expected = f"a {kind.__name__}"
        default = f"{name} must be {expected}, got {type(value).__name__}"
        raise InvalidTypeError(name, value, expected, message or default)
    return value


# TODO(checks): move to moro._model.checks
def collection(value: Any, name: str, message: str) -> Any:
    """``value`` when it is a sized collection other than a string or a mapping.

    Anything else (a number, a string, a dict, a generator) is an
    :class:`~moro.errors.InvalidTypeError` with ``message``.
    """
    if isinstance(value, str | bytes | Mapping) or not hasattr(value, "__len__"):
        raise InvalidTypeError(name, value, "a sequence", message)
    return value


# TODO(checks): move to moro._model.checks (as a ``message=`` of checks.choice)
def option(value: Any, name: str, options: Sequence[str], message: str) -> str:
    """:func:`moro._model.checks.choice` (stripped, case-insensitive), refusing with ``message``.

    Any refusal, of a wrong kind of object too, is an :class:`~moro.errors.InvalidValueError`.
    """
    try:
        return checks.choice(value, name, options, wrong_type=InvalidValueError)
    except InvalidValueError as error:
        raise InvalidValueError(name, value, error.expected, message) from None
