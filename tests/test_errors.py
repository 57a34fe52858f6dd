"""The moro error family: built-in bases, the facts as attributes, pickling."""

from __future__ import annotations

import pickle

import pytest
from sympy import Symbol

from moro import errors
from moro.errors import (
    EngineError,
    InvalidFileError,
    InvalidIndexError,
    InvalidTypeError,
    InvalidValueError,
    MissingParameterError,
    MoroError,
    UnsupportedRobotError,
)

BUILT_INS = [
    (InvalidValueError, ValueError),
    (InvalidTypeError, TypeError),
    (InvalidIndexError, IndexError),
    (InvalidFileError, ValueError),
    (MissingParameterError, ValueError),
    (UnsupportedRobotError, ValueError),
    (EngineError, RuntimeError),
]


@pytest.mark.parametrize(("cls", "built_in"), BUILT_INS)
def test_every_error_is_a_moro_error_and_its_built_in(cls, built_in):
    assert issubclass(cls, MoroError)
    assert issubclass(cls, built_in)


def test_public_names():
    warnings = ["UnphysicalInertiaWarning", "DroppedMassWarning"]
    names = ["MoroError", *warnings, *(cls.__name__ for cls, _ in BUILT_INS)]
    assert sorted(errors.__all__) == sorted(names)
    assert all(issubclass(getattr(errors, name), UserWarning) for name in warnings)


def test_default_message_names_argument_value_and_expected():
    error = InvalidValueError("tol", -1.0, "a finite real number > 0")
    assert str(error) == "tol must be a finite real number > 0, got -1.0"
    assert (error.argument, error.value, error.expected) == (
        "tol",
        -1.0,
        "a finite real number > 0",
    )


def test_given_message_is_kept_with_the_facts():
    error = InvalidTypeError(
        "q", "abc", "an array", "q must be an array of real numbers, got 'abc'"
    )
    assert str(error) == "q must be an array of real numbers, got 'abc'"
    assert error.value == "abc"


def test_huge_values_are_shortened_in_the_message_not_in_the_attribute():
    value = list(range(10_000))
    error = InvalidValueError("q", value, "finite")
    assert len(str(error)) < 300 and str(error).endswith("...")
    assert error.value is value


def test_missing_parameters_lists_every_symbol_sorted():
    b, a = Symbol("b"), Symbol("a")
    error = MissingParameterError({b, a})
    assert error.symbols == (a, b)
    assert "no numerical value for a, b" in str(error)
    assert error.argument == "parameters"


@pytest.mark.parametrize(
    "error",
    [
        InvalidValueError("tol", -1.0, "> 0"),
        InvalidTypeError("q", None, "an array", "q must be an array, got None"),
        MissingParameterError([Symbol("l1")]),
        EngineError("robot", "model", "a model Pinocchio accepts", "Pinocchio refused it"),
    ],
)
def test_errors_pickle_with_their_facts(error):
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is type(error)
    assert str(copy) == str(error)
    assert (copy.argument, copy.expected) == (error.argument, error.expected)
