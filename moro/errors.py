"""The errors moro raises: one family under :class:`MoroError`, each also a Python built-in.

Every class derives from :class:`MoroError` and from the built-in a Python user expects, so
``except ValueError`` and ``except TypeError`` keep working and ``except moro.errors.MoroError``
catches the whole family. Each error carries the facts of its message as attributes:
``argument`` (the name of the argument or setting at fault), ``value`` (what was given) and
``expected`` (what would have been accepted).

Examples
--------
>>> from moro.errors import InvalidValueError, MoroError
>>> try:
...     raise InvalidValueError("tol", -1.0, "a finite real number > 0")
... except ValueError as error:
...     print(error, "|", error.argument, "|", isinstance(error, MoroError))
tol must be a finite real number > 0, got -1.0 | tol | True
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "DroppedMassWarning",
    "EngineError",
    "InvalidFileError",
    "InvalidIndexError",
    "InvalidTypeError",
    "InvalidValueError",
    "MissingParameterError",
    "MoroError",
    "UnphysicalInertiaWarning",
    "UnsupportedRobotError",
]


def shown(value: Any, limit: int = 200) -> str:
    """``repr(value)`` cut to ``limit`` characters (a huge array must not flood a message).

    Parameters
    ----------
    value : object
        What a message shows.
    limit : int
        The longest text returned.

    Returns
    -------
    str
    """
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


class MoroError(Exception):
    """Base class of every error moro raises on purpose.

    Parameters
    ----------
    argument : str
        Name of the argument, setting or attribute at fault (e.g. ``"q"``, ``"masses[2]"``).
    value : object
        What was given.
    expected : str
        What would have been accepted, as a phrase (``"a finite real number > 0"``).
    message : str, optional
        The full message; by default ``"<argument> must be <expected>, got <value>"``. A given
        message should still name the argument, the value and what was expected.
    """

    def __init__(
        self, argument: str, value: Any, expected: str, message: str | None = None
    ) -> None:
        self.argument = argument
        self.value = value
        self.expected = expected
        if message is None:
            message = f"{argument} must be {expected}, got {shown(value)}"
        super().__init__(message)

    def __reduce__(self):
        return (_rebuild, (type(self), self.argument, self.value, self.expected, str(self)))


def _rebuild(cls: type, argument: str, value: Any, expected: str, message: str) -> MoroError:
    """Unpickle an error (``Exception`` pickles ``args`` only, which is just the message)."""
    return cls(argument, value, expected, message)


class InvalidValueError(MoroError, ValueError):
    """A value of the right kind but out of range, of the wrong shape, NaN, inf or unphysical."""


class InvalidTypeError(MoroError, TypeError):
    """An object of the wrong kind (a string where a number goes, a bool where an int goes)."""


class InvalidIndexError(MoroError, IndexError):
    """A link, joint or frame index outside its range."""


class InvalidFileError(MoroError, ValueError):
    """A file or document (URDF, mesh) that is missing, malformed or that an engine cannot read;
    ``argument`` names it and ``__cause__`` keeps the engine's own error, if any."""


class MissingParameterError(MoroError, ValueError):
    """Symbols left without a numerical value; ``symbols`` lists all of them, sorted by name."""

    def __init__(self, symbols, message: str | None = None) -> None:
        self.symbols = tuple(sorted(symbols, key=str))
        names = ", ".join(str(s) for s in self.symbols)
        if message is None:
            message = f"no numerical value for {names}: pass them in parameters={{symbol: value}}"
        super().__init__("parameters", names, "a value for every symbol", message)

    def __reduce__(self):
        return (type(self), (self.symbols, str(self)))


class UnsupportedRobotError(MoroError, ValueError):
    """A robot outside what a function supports (a joint type, a structure, a family)."""


class EngineError(MoroError, RuntimeError):
    """A numerical engine (Pinocchio, an XML parser, a viewer) refused a request moro passed on.

    The adapters translate the engine's own exception into this one; ``argument`` names the
    input that led to it and ``__cause__`` keeps the original.
    """


class UnphysicalInertiaWarning(UserWarning):
    """Inertia data no rigid body can have (principal moments violating ``I1 + I2 >= I3``),
    kept as given: published tables (the Puma 560's, Armstrong et al. 1986) contain such values."""


class DroppedMassWarning(UserWarning):
    """Links with mass that a URDF import leaves out: they hang on a moving link of the chain
    behind a movable joint that is not on it (the Panda's fingers when the tip is ``panda_link8``,
    links beyond the tip). The message names them; the DH robot's dynamics lack their mass."""
