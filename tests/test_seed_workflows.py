"""The two seed documents run as written: every code snippet, in order, in one namespace.

``tests/seeds/`` holds the two seed documents as the project received them: they are the source,
kept in the repository, so the tests read nothing outside it. ``planar-2r-example.md`` is stored
on a single line (its line breaks were lost), so its ```` ```python ```` fences are compared after
collapsing whitespace; ``quick-start.md`` lost its fences, so its code lines are listed here by
hand and each snippet must be a verbatim substring of the document, in document order.
Visualization snippets are marked ``VISUAL``: they are left out of the kinematics run and
executed by :func:`test_visualization_snippets`.
"""

from __future__ import annotations

import ast
import re
import warnings
from pathlib import Path

import numpy as np
from sympy import Matrix, cos, sin

SEEDS = Path(__file__).parent / "seeds"
VISUAL = "visual"

PLANAR_SNIPPETS = [
    ("from moro import Robot\nfrom moro.abc import q1, q2, l1, l2", None),
    ('robot = Robot(\n    (l1, 0, 0, q1, "r"),\n    (l2, 0, 0, q2, "r"),\n)', None),
    ("robot", None),
    ("robot.dof", None),
    ("robot.qs", None),
    ("robot.dh_table", None),
    ("T = robot.T\nT", None),
    ("T10 = robot.T_i0(1)\nT20 = robot.T_i0(2)", None),
    ("T20 == robot.T", None),
    ("p = robot.T[:3, 3]\np", None),
    ("J = robot.J\nJ", None),
    ("Jv = J[:3, :]\nJv", None),
    ("Jw = J[3:, :]\nJw", None),
    (
        "from sympy import pi\n\nvalues = {\n    l1: 1.0,\n    l2: 0.8,\n"
        "    q1: pi / 4,\n    q2: -pi / 6,\n}",
        None,
    ),
    ("T_num = robot.T.subs(values).evalf()\nT_num", None),
    ("p_num = p.subs(values).evalf()\np_num", None),
    ("J_num = robot.J.subs(values).evalf()\nJ_num", None),
    (
        (
            "another_configuration = {\n    l1: 1.0,\n    l2: 0.8,\n"
            "    q1: 0,\n    q2: pi / 2,\n}\n\n"
            "robot.T.subs(another_configuration).evalf()"
        ),
        None,
    ),
    ("from moro.visualization import RobotVisualizer\n\nviz = RobotVisualizer(robot)", VISUAL),
    ('fig, ax = viz.plot(\n    values,\n    backend="matplotlib",\n)', VISUAL),
    ("import matplotlib.pyplot as plt\n\nplt.show()", VISUAL),
    ('viz.plot(\n    values,\n    backend="threejs",\n)', VISUAL),
    (
        (
            "viz.plot(\n    {\n        l1: 1.0,\n        l2: 0.8,\n"
            "        q1: pi / 2,\n        q2: -pi / 3,\n    },\n"
            '    backend="threejs",\n)'
        ),
        VISUAL,
    ),
    ("robot.T\nrobot.J", None),
    ("robot.T.subs(values)\nrobot.J.subs(values)", None),
    ("viz.plot(values)", VISUAL),
]

QUICK_START_SNIPPETS = [
    ("from moro import Robot\nfrom moro.abc import q1, q2, l1, l2", None),
    ("from moro.visualization import RobotVisualizer", VISUAL),
    ('robot = Robot(\n(l1, 0, 0, q1, "r"),\n(l2, 0, 0, q2, "r"),\n)', None),
    ("robot.dof", None),
    ("robot.qs", None),
    ("robot.dh_table", None),
    ("T = robot.T\nT", None),
    ("robot.T_i0(1)", None),
    ("J = robot.J\nJ", None),
    ("values = {\nl1: 1,\nl2: 1,\nq1: 0.5,\nq2: 0.8,\n}", None),
    ("T_num = T.subs(values)\nT_num", None),
    ("J_num = J.subs(values)\nJ_num", None),
    ("T_num.evalf()", None),
    ("J_num.evalf()", None),
    ("viz = RobotVisualizer(robot)", VISUAL),
    ("viz.plot(values)", VISUAL),
    ('viz.plot(values, backend="threejs")', VISUAL),
]


def seed_text(name: str) -> str:
    return (SEEDS / name).read_text(encoding="utf-8")


def collapsed(text: str) -> str:
    return " ".join(text.split())


def run_snippets(snippets, namespace: dict, include_visual: bool = False) -> dict:
    """Execute the snippets in order; map each snippet's code to its last expression's value."""
    outputs = {}
    for code, kind in snippets:
        if kind == VISUAL and not include_visual:
            # run by test_visualization_snippets
            continue
        tree = ast.parse(code)
        last = tree.body.pop() if tree.body and isinstance(tree.body[-1], ast.Expr) else None
        exec(compile(tree, f"<snippet {code.splitlines()[0]!r}>", "exec"), namespace)  # noqa: S102
        if last is not None:
            value = eval(compile(ast.Expression(last.value), "<snippet>", "eval"), namespace)
            outputs[code] = value
    return outputs


# ---------------------------------------------------------------------------- the documents
def test_planar_snippets_are_every_python_fence_in_order():
    fences = re.findall(r"```python (.*?) ```", seed_text("planar-2r-example.md"), flags=re.DOTALL)
    assert [collapsed(f) for f in fences] == [collapsed(code) for code, _ in PLANAR_SNIPPETS]


def test_quick_start_snippets_are_verbatim_and_in_order():
    text = seed_text("quick-start.md")
    position = 0
    for code, _ in QUICK_START_SNIPPETS:
        found = text.find(code, position)
        assert found >= 0, f"{code!r} is not in quick-start.md after position {position}"
        position = found + len(code)


# ---------------------------------------------------------------------------- the runs
def closed_forms(namespace: dict) -> tuple[Matrix, Matrix]:
    """The 2R closed forms the documents state, in the documents' own symbols."""
    q1, q2, l1, l2 = (namespace[name] for name in ("q1", "q2", "l1", "l2"))
    c1, s1, c12, s12 = cos(q1), sin(q1), cos(q1 + q2), sin(q1 + q2)
    T = Matrix(
        [
            [c12, -s12, 0, l1 * c1 + l2 * c12],
            [s12, c12, 0, l1 * s1 + l2 * s12],
            [0, 0, 1, 0],
            [0, 0, 0, 1],
        ]
    )
    Jv = Matrix([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12], [0, 0]])
    return T, Jv


def as_array(matrix) -> np.ndarray:
    return np.array(matrix, dtype=float)


def test_planar_2r_example_runs_and_states_the_truth():
    text = seed_text("planar-2r-example.md")
    namespace: dict = {}
    out = run_snippets(PLANAR_SNIPPETS, namespace)
    q1, q2 = namespace["q1"], namespace["q2"]
    T_closed, Jv_closed = closed_forms(namespace)
    robot = namespace["robot"]

    assert "```python robot ``` which returns: ```text Robot RR ```" in text
    assert repr(out["robot"]) == "Robot RR"
    assert "```python robot.dof ``` which returns: ```text 2 ```" in text
    assert out["robot.dof"] == 2
    assert out["robot.qs"] == [q1, q2]
    assert out["robot.dh_table"].shape == (3, 5)
    assert out["T = robot.T\nT"] == T_closed  # "the transformation has the structure"
    assert out["T20 == robot.T"] is True  # "evaluates to `True`"
    assert namespace["T10"] == robot.T_i0(1)
    assert out["p = robot.T[:3, 3]\np"] == T_closed[:3, 3]
    assert out["J = robot.J\nJ"].shape == (6, 2)  # "the result is a 6x2 matrix"
    assert out["Jv = J[:3, :]\nJv"] == Jv_closed
    assert out["Jw = J[3:, :]\nJw"] == Matrix([[0, 0], [0, 0], [1, 1]])

    expected_p = [
        np.cos(np.pi / 4) + 0.8 * np.cos(np.pi / 12),
        np.sin(np.pi / 4) + 0.8 * np.sin(np.pi / 12),
        0,
    ]
    T_num = out["T_num = robot.T.subs(values).evalf()\nT_num"]
    assert not T_num.free_symbols
    np.testing.assert_allclose(as_array(T_num)[:3, 3], expected_p, atol=1e-12)
    np.testing.assert_allclose(
        as_array(T_num)[:2, :2],
        [[np.cos(np.pi / 12), -np.sin(np.pi / 12)], [np.sin(np.pi / 12), np.cos(np.pi / 12)]],
        atol=1e-12,
    )
    np.testing.assert_allclose(
        as_array(out["p_num = p.subs(values).evalf()\np_num"]).ravel(), expected_p, atol=1e-12
    )
    J_num = as_array(out["J_num = robot.J.subs(values).evalf()\nJ_num"])
    np.testing.assert_allclose(
        J_num[:3], as_array(Jv_closed.subs(namespace["values"]).evalf()), atol=1e-12
    )
    np.testing.assert_allclose(J_num[3:], [[0, 0], [0, 0], [1, 1]], atol=0)
    another = as_array(out[PLANAR_SNIPPETS[17][0]])  # q1 = 0, q2 = pi/2: "no new Robot instance"
    np.testing.assert_allclose(
        another, [[0, -1, 0, 1.0], [1, 0, 0, 0.8], [0, 0, 1, 0], [0, 0, 0, 1]], atol=1e-12
    )

    assert out["robot.T\nrobot.J"] == robot.J
    assert out["robot.T.subs(values)\nrobot.J.subs(values)"] == robot.J.subs(namespace["values"])


def test_quick_start_runs_and_states_the_truth():
    text = seed_text("quick-start.md")
    namespace: dict = {}
    out = run_snippets(QUICK_START_SNIPPETS, namespace)
    q1, q2, l1, l2 = (namespace[name] for name in ("q1", "q2", "l1", "l2"))
    T_closed, Jv_closed = closed_forms(namespace)

    assert "robot.dof\nwhich returns:\n2\n" in text
    assert out["robot.dof"] == 2
    assert "the result corresponds to:\n[q1, q2]\n" in text
    assert out["robot.qs"] == [q1, q2]
    assert out["robot.dh_table"].shape == (3, 5)
    T = out["T = robot.T\nT"]
    assert T.shape == (4, 4) and {l1, l2} <= T.free_symbols and T.has(q1, q2)
    assert T == T_closed
    assert out["robot.T_i0(1)"] == T_closed.subs({q2: 0, l2: 0})
    J = out["J = robot.J\nJ"]
    assert J.shape == (6, 2)  # "the Jacobian has two columns"
    assert J[:3, :] == Jv_closed and J[3:, :] == Matrix([[0, 0], [0, 0], [1, 1]])

    values = {l1: 1, l2: 1, q1: 0.5, q2: 0.8}
    assert namespace["values"] == values
    expected_T = T_closed.subs(values)
    np.testing.assert_allclose(
        as_array(out["T_num = T.subs(values)\nT_num"]), as_array(expected_T), atol=1e-12
    )
    np.testing.assert_allclose(
        as_array(out["T_num.evalf()"])[:2, 3],
        [np.cos(0.5) + np.cos(1.3), np.sin(0.5) + np.sin(1.3)],
        atol=1e-12,
    )
    J_num = as_array(out["J_num.evalf()"])
    assert J_num.shape == (6, 2)
    np.testing.assert_allclose(J_num[:3], as_array(Jv_closed.subs(values)), atol=1e-12)
    np.testing.assert_allclose(as_array(out["J_num = J.subs(values)\nJ_num"]), J_num, atol=1e-12)


def test_visualization_snippets():
    """The visualization lines of both documents, in each document's namespace."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from moro import visualization

    try:
        for snippets in (PLANAR_SNIPPETS, QUICK_START_SNIPPETS):
            namespace: dict = {}
            with warnings.catch_warnings():
                warnings.filterwarnings(
                    "ignore", "FigureCanvasAgg is non-interactive"
                )  # plt.show()
                run_snippets(snippets, namespace, include_visual=True)
            assert isinstance(namespace["viz"], visualization.RobotVisualizer)
        assert plt.get_fignums()
    finally:
        plt.close("all")
