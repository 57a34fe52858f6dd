"""Setting dynamic parameters: bad values raise errors that name the argument (contract 4.5)."""

from __future__ import annotations

import pytest

from moro import robots


@pytest.mark.parametrize(
    ("attribute", "value", "error", "fragment"),
    [
        ("masses", 5, TypeError, "masses must be a sequence"),
        ("masses", "12", TypeError, "masses must be a sequence"),
        ("cm_positions", None, TypeError, "cm_positions must be a sequence"),
        ("inertia_tensors", 3.0, TypeError, "inertia_tensors must be a sequence"),
        ("inertia_tensors", [5, 5], ValueError, "got shape ()"),
        ("inertia_tensors", [[1, 2], [3]], ValueError, "got shape (2, 1)"),
        ("inertia_tensors", [[[1, 2], [3]], [[1, 2], [3]]], ValueError, "link 1"),
        ("masses", [1.0], ValueError, "Number of masses"),
        ("cm_positions", [(0, 0), (0, 0, 0)], ValueError, "three components"),
        ("gravity", (0, 9.81), ValueError, "Gravity acceleration"),
    ],
)
def test_bad_dynamic_parameters_name_the_argument(attribute, value, error, fragment):
    robot = robots.planar_2r()
    with pytest.raises(error) as info:
        setattr(robot, attribute, value)
    assert fragment in str(info.value)
