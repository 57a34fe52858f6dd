"""``robot.interact()``: ipywidgets joint sliders that redraw a Matplotlib view.

Independent answer for the drawn pose: the numeric robot's forward kinematics at the sliders'
values (``robot.numeric(parameters).fk(q)``), read back from the drawn polyline of the links.
In a real kernel (nbclient), the widget displays and its ``Image`` holds the PNG.
"""

from __future__ import annotations

import base64
import sys
from concurrent.futures import ThreadPoolExecutor

import nbformat
import numpy as np
import pytest
from _kernels import notebook_client

from moro import robots
from moro.abc import l1, l2
from moro.errors import InvalidTypeError, InvalidValueError
from moro.transformations import htmrot, htmtra
from moro.visualization.interact import JointSliders, interact

PNG = b"\x89PNG\r\n\x1a\n"


def drawn_tool_position(view: JointSliders) -> np.ndarray:
    """The last point of the drawn links (the tool, or frame {n} without a tool)."""
    x, y, z = view.ax.lines[0].get_data_3d()
    return np.array([x[-1], y[-1], z[-1]])


def test_slider_moves_the_drawn_pose():
    robot = robots.planar_2r(l1, l2)
    parameters = {l1: 1.0, l2: 0.8}
    view = robot.interact(parameters=parameters)
    numeric = robot.numeric(parameters)
    np.testing.assert_allclose(drawn_tool_position(view), [1.8, 0, 0], atol=1e-12)
    first = view.image
    view.sliders[0].value = 0.7
    view.sliders[1].value = -1.2
    np.testing.assert_allclose(view.q, [0.7, -1.2])
    expected = numeric.fk(view.q)[:3, 3]  # (cos .7 + .8 cos(-.5), sin .7 + .8 sin(-.5), 0)
    np.testing.assert_allclose(expected[:2], [np.cos(0.7) + 0.8 * np.cos(-0.5), 0.2606], atol=2e-4)
    np.testing.assert_allclose(drawn_tool_position(view), expected, atol=1e-12)
    assert view.image.startswith(PNG) and view.image != first
    assert view.picture.value == view.image and view.widget.children[-1] is view.picture


def test_slider_ranges_are_the_joint_limits():
    puma = robots.puma560(base=htmtra(z=0.67183), tool=htmrot(0.3, "x") * htmtra(z=0.1))
    puma.continuous_joints = [6]
    view = interact(puma, q0=[0.1, 0.5, -0.4, 0.2, 0.3, 3.0])
    limits = np.array(puma.joint_limits, dtype=float)
    ranges = np.array([(s.min, s.max) for s in view.sliders])
    np.testing.assert_allclose(ranges[:5], limits[:5])
    np.testing.assert_allclose(ranges[5], [-np.pi, np.pi])  # continuous joint
    assert [s.description for s in view.sliders] == puma.joint_names
    view.sliders[2].value = 1.1
    np.testing.assert_allclose(
        drawn_tool_position(view), puma.numeric().fk(view.q)[:3, 3], atol=1e-12
    )
    stanford = interact(robots.stanford())
    assert (stanford.sliders[2].min, stanford.sliders[2].max) == (0.3048, 1.27)
    assert stanford.q[2] == 0.3048  # zero is below the prismatic range: its nearest limit


@pytest.mark.parametrize(
    ("arguments", "error", "words"),
    [
        ({"q0": [0, 5.0]}, InvalidValueError, ["q0[1]", "outside", "joint 2"]),
        ({"q0": [0, 0, 0]}, InvalidValueError, ["q0", "(2,)"]),
        ({"q0": [0, float("nan")]}, InvalidValueError, ["q0"]),
        ({"figsize": (6, -1)}, InvalidValueError, ["figsize"]),
        ({"view_init": (30,)}, InvalidValueError, ["view_init"]),
        ({"continuous_update": 1}, InvalidTypeError, ["continuous_update"]),
        ({"parameters": {"l1": 1}}, TypeError, ["l1"]),
    ],
)
def test_bad_arguments_are_refused_naming_them(arguments, error, words):
    robot = robots.planar_2r()
    with pytest.raises(error) as caught:
        robot.interact(**arguments)
    for word in words:
        assert word in str(caught.value)


def test_not_a_robot():
    with pytest.raises(InvalidTypeError, match="robot"):
        interact("planar_2r")


def test_missing_ipywidgets_says_which_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "ipywidgets", None)
    with pytest.raises(ImportError, match=r"moro\[widgets\]"):
        robots.planar_2r().interact()


def test_interact_in_a_kernel_shows_the_widget_and_its_picture(tmp_path):
    notebook = nbformat.v4.new_notebook()
    notebook.cells = [
        nbformat.v4.new_code_cell(
            "from moro import robots\n"
            "view = robots.planar_2r(1, 0.8).interact()\n"
            "view.sliders[0].value = 0.7\n"
            "view"
        )
    ]
    client = notebook_client(notebook, tmp_path, 300)
    with ThreadPoolExecutor(max_workers=1) as pool:  # its own event loop, as in test_notebooks
        pool.submit(client.execute).result()
    (result,) = [o for o in notebook.cells[0].outputs if o["output_type"] == "execute_result"]
    assert "application/vnd.jupyter.widget-view+json" in result["data"]
    states = notebook.metadata["widgets"]["application/vnd.jupyter.widget-state+json"]["state"]
    (picture,) = [s for s in states.values() if s["model_name"] == "ImageModel"]
    (buffer,) = picture["buffers"]
    assert buffer["path"] == ["value"] and base64.b64decode(buffer["data"]).startswith(PNG)
    sliders = [s["state"] for s in states.values() if s["model_name"] == "FloatSliderModel"]
    assert [s["value"] for s in sliders] == [0.7, 0.0]
