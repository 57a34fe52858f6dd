"""Setting dynamic parameters: bad values raise errors that name the argument (contract 4.5)."""

from __future__ import annotations

import numpy as np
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


@pytest.mark.parametrize(
    ("attribute", "value", "fragments"),
    [
        ("masses", [1.0, -0.5], ["mass of link 2", ">= 0"]),
        ("masses", [1.0, 2j], ["mass of link 2", "real"]),
        (
            "inertia_tensors",
            [np.eye(3), [[1, 2, 0], [0, 1, 0], [0, 0, 1]]],
            ["link 2", "symmetric"],
        ),
        ("inertia_tensors", [np.eye(3), np.diag([1.0, 1.0, -1.0])], ["link 2", "semi-definite"]),
        ("cm_positions", [(0, 0, 0), (0, float("nan"), 0)], ["link 2", "finite"]),
        ("gravity", (0, 0, float("inf")), ["Gravity acceleration", "finite"]),
    ],
)
def test_unphysical_or_non_finite_parameters_are_refused_naming_the_link(
    attribute, value, fragments
):
    from moro.errors import InvalidValueError

    robot = robots.planar_2r()
    with pytest.raises(InvalidValueError) as info:
        setattr(robot, attribute, value)
    for fragment in fragments:
        assert fragment in str(info.value)


def test_published_inertia_data_that_breaks_the_triangle_inequality_is_kept():
    robot = robots.puma560()  # Armstrong et al. 1986: link 3 has 0.0125 + 0.066 < 0.086
    assert robot.inertia_tensors[2][1, 1] == pytest.approx(0.086)
