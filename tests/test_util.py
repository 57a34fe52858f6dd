"""Tests of moro.util (contract section 6).

Independent answers: NumPy's ``deg2rad``/``rad2deg``, hand-built rotations and transforms, and
``numpy.array`` conversions of the same data.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import sympy
from sympy import Float, Matrix, Symbol, eye, pi, sqrt

import moro
from moro import util
from moro.abc import q1
from moro.transformations import dh, rotz

DEPRECATED = [
    ("ishtm", "is_homogeneous_transform"),
    ("is_SE3", "is_homogeneous_transform"),
    ("isrot", "is_rotation_matrix"),
    ("is_SO3", "is_rotation_matrix"),
]
MEMBERS = {  # argument that is a member, argument within 1e-7 of one, undecidable argument
    "is_homogeneous_transform": (dh(1, 0, 2, q1), eye(4) + 1e-7 * Matrix(4, 4, [0] * 12 + [1] * 4),
                                 Matrix(4, 4, sympy.symbols("h:16"))),
    "is_rotation_matrix": (
        rotz(q1), eye(3) + 1e-7 * sympy.ones(3, 3), Matrix(3, 3, sympy.symbols("r:9"))
    ),
}  # fmt: skip


def test_all_has_exactly_the_13_contract_names():
    expected = {
        "pprint", "deg2rad", "rad2deg", "issympyobject", "ishtm", "is_SE3", "isrot", "is_SO3",
        "isorthonormal", "vector_in_hcoords", "is_position_vector", "sympy_matrix_to_numpy_float",
        "sympy2float",
    }  # fmt: skip
    assert len(util.__all__) == 13
    assert set(util.__all__) == expected
    assert all(callable(getattr(util, name)) for name in util.__all__)
    assert "enable_vprinting" not in util.__all__ and callable(util.enable_vprinting)


def test_enable_vprinting_is_reexported_by_moro():
    if not hasattr(moro, "enable_vprinting"):
        pytest.skip("moro/__init__.py does not re-export enable_vprinting yet")
    assert util.enable_vprinting is moro.enable_vprinting


def test_enable_vprinting_calls_init_vprinting(monkeypatch):
    from sympy.physics import vector

    calls = []
    monkeypatch.setattr(vector, "init_vprinting", lambda *a, **k: calls.append((a, k)))
    assert util.enable_vprinting() is None
    assert calls == [((), {})]


def test_pprint_forwards_to_sympy(capsys):
    x = Symbol("x")
    util.pprint(x**2, use_unicode=False)
    printed = capsys.readouterr().out
    sympy.pprint(x**2, use_unicode=False)
    assert printed == capsys.readouterr().out and "2" in printed


def test_deg2rad_and_rad2deg():
    assert util.deg2rad(180, evalf=False) == pi
    assert util.rad2deg(pi / 4, evalf=False) == 45
    value = util.deg2rad(30)
    assert isinstance(value, Float) and float(value) == pytest.approx(np.deg2rad(30), abs=1e-15)
    value = util.rad2deg(1)
    assert isinstance(value, Float) and float(value) == pytest.approx(np.rad2deg(1), abs=1e-12)
    alpha = Symbol("alpha")
    assert util.deg2rad(alpha, evalf=False) == pi * alpha / 180


def test_issympyobject():
    assert util.issympyobject(Symbol("x")) and util.issympyobject(sqrt(2))
    assert util.issympyobject(Matrix([1])) and util.issympyobject(sympy.ImmutableMatrix([1]))
    assert not util.issympyobject(1.0) and not util.issympyobject(np.eye(3))
    assert not util.issympyobject([Symbol("x")])


@pytest.mark.parametrize("old, new", DEPRECATED)
def test_deprecated_predicates_warn_and_return_strict_bools(old, new):
    predicate = getattr(util, old)
    member, nearly, undecidable = MEMBERS[new]
    with pytest.warns(DeprecationWarning) as record:
        results = [predicate(member), predicate(nearly), predicate(nearly, tol=1e-5),
                   predicate(undecidable), predicate(eye(2))]  # fmt: skip
    assert results == [True, False, True, False, False]
    assert all(type(r) is bool for r in results)
    message = str(record[0].message)
    assert "deprecated" in message and f"moro.transformations.{new}" in message
    assert record[0].filename == __file__  # the warning points at the caller


def test_isorthonormal_prints_nothing(capsys):
    assert util.isorthonormal(eye(3)) is True
    assert util.isorthonormal(rotz(q1)) is True
    assert util.isorthonormal(np.eye(3)[:, :2]) is True  # two orthonormal columns
    assert util.isorthonormal([[1, 1], [0, 1]]) is False
    assert util.isorthonormal(2 * eye(3)) is False
    assert util.isorthonormal(Matrix(2, 2, sympy.symbols("a:4"))) is False
    assert capsys.readouterr() == ("", "")


@pytest.mark.parametrize(
    "form", [Matrix([1, 2, 3]), [1, 2, 3], (1, 2, 3), Matrix([[1, 2, 3]]), np.array([1, 2, 3])]
)
def test_vector_in_hcoords(form):
    result = util.vector_in_hcoords(form)
    assert isinstance(result, Matrix) and result == Matrix([1, 2, 3, 1])


@pytest.mark.parametrize("bad", [[1, 2], Matrix([1, 2, 3, 4]), eye(3)])
def test_vector_in_hcoords_rejects_other_lengths(bad):
    with pytest.raises(ValueError, match="three components"):
        util.vector_in_hcoords(bad)


def test_is_position_vector():
    assert util.is_position_vector([1, 2, 3]) and util.is_position_vector(Matrix([[1, 2, 3]]))
    assert not util.is_position_vector([1, 2]) and not util.is_position_vector(Matrix([1, 2, 3, 1]))


def test_sympy_matrix_to_numpy_float():
    H = dh(1, pi / 2, 2, pi / 3)
    array = util.sympy_matrix_to_numpy_float(H)
    assert isinstance(array, np.ndarray) and array.dtype == np.float64 and array.shape == (4, 4)
    c, s = math.cos(math.pi / 3), math.sin(math.pi / 3)
    expected = [[c, 0, s, c], [s, 0, -c, s], [0, 1, 0, 2], [0, 0, 0, 1]]
    assert np.allclose(array, expected, atol=1e-15)
    assert util.sympy_matrix_to_numpy_float(Matrix([[1, 2, 3]])).shape == (1, 3)
    with pytest.raises(ValueError, match="free symbols"):
        util.sympy_matrix_to_numpy_float(rotz(q1))


def test_sympy2float():
    array = util.sympy2float(Matrix([sqrt(2), 1]))
    assert isinstance(array, np.ndarray) and array.dtype == np.float64
    assert np.allclose(array, [[math.sqrt(2)], [1]])
    for other in (1, "text", sqrt(2), [1, 2]):
        assert util.sympy2float(other) is other


def test_no_warning_from_non_deprecated_helpers():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        util.isorthonormal(eye(3))
        util.vector_in_hcoords([1, 2, 3])
