"""Tests of moro.codegen (``robot.generate_code``): generated NumPy modules and C files.

Independent answer: the Pinocchio-backed numeric model ``robot.numeric(parameters)`` (``fk``,
``jacobian``, ``mass_matrix``, ``coriolis_matrix``, ``gravity``, ``rnea``, ``regressor``), at
seeded random states, to 1e-9; the regressor also through ``Y @ robot.dynamic_parameters_vector()
== rnea``. The generated NumPy module is imported from its file; the C file is compiled
with the machine's C compiler (``cc -shared -fPIC -O1 -std=c99 -Wall -Werror``) and called
through ``ctypes``; without a compiler those tests skip.
"""

from __future__ import annotations

import ast
import ctypes
import importlib.util
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import sympy

import moro
from moro.abc import a2, a3, d1, g, l1, l2, m1, m2, q1, q2, q3
from moro.codegen import FUNCTIONS, generate_code
from moro.errors import InvalidTypeError, InvalidValueError, MissingParameterError
from moro.robots import puma560
from moro.transformations import htmrot, htmtra

TOLERANCE = 1e-9
COMPILER = shutil.which("cc") or shutil.which("gcc")
ALL_BUT_REGRESSOR = ("T", "J", "M", "C", "G", "rnea")
ARITY = {"T": 1, "J": 1, "M": 1, "C": 2, "G": 1, "rnea": 3, "regressor": 3}


# --------------------------------------------------------------------------- robots
def planar_rr() -> moro.Robot:
    """Planar RR with symbolic lengths, masses and gravity (given through ``parameters``)."""
    robot = moro.robots.planar_2r(l1, l2)
    robot.masses = [m1, m2]
    robot.cm_positions = [(-l1 / 2, 0, 0), (-l2 / 2, 0, 0)]
    robot.inertia_tensors = [sympy.diag(0.01, m1 * l1**2 / 12, m1 * l1**2 / 12),
                             sympy.diag(0.02, m2 * l2**2 / 12, m2 * l2**2 / 12)]  # fmt: skip
    robot.gravity = (0, -g, 0)
    return robot


PLANAR_VALUES = {l1: 0.7, l2: 0.45, m1: 2.5, m2: 1.25, g: 9.81}


def anthropomorphic() -> moro.Robot:
    """Anthropomorphic RRR arm (Siciliano et al., 2.9.4) with symbolic lengths, numeric links."""
    robot = moro.Robot((0, sympy.pi / 2, d1, q1), (a2, 0, 0, q2), (a3, 0, 0, q3))
    robot.masses = [3.0, 2.0, 1.5]
    robot.cm_positions = [(0, -0.1, 0), (-0.2, 0.01, 0.02), (-0.15, 0, 0.01)]
    robot.inertia_tensors = [
        [[0.05, 0.001, 0], [0.001, 0.04, 0.002], [0, 0.002, 0.03]],
        [[0.02, 0, 0.001], [0, 0.06, 0], [0.001, 0, 0.06]],
        [[0.01, 0, 0], [0, 0.03, 0.001], [0, 0.001, 0.03]],
    ]
    robot.gravity = (0, 0, -9.81)
    return robot


ANTHROPOMORPHIC_VALUES = {d1: 0.4, a2: 0.5, a3: 0.35}


def prismatic_with_base_and_tool() -> moro.Robot:
    """RPR in modified DH with a base and a tool transform (gravity then acts in world axes)."""
    robot = moro.Robot(
        (0, 0, 0.3, q1, "r"),
        (0.1, -sympy.pi / 2, q2 + 0.2, 0, "p"),
        (0, sympy.pi / 2, 0.05, q3, "r"),
        convention="modified",
        base=htmtra(0.1, -0.2, 0.5) * htmrot(sympy.pi / 6, "x"),
        tool=htmtra(0, 0, 0.12) * htmrot(sympy.pi / 4, "z"),  # sqrt(2)/2: M_SQRT1_2 in SymPy's C
    )
    robot.masses = [2.0, 1.5, 0.7]
    robot.cm_positions = [(0.01, 0, 0.05), (0, 0.02, -0.1), (0.03, 0, 0.02)]
    robot.inertia_tensors = [sympy.diag(0.03, 0.02, 0.01), sympy.diag(0.02, 0.02, 0.005),
                             sympy.diag(0.004, 0.005, 0.003)]  # fmt: skip
    robot.gravity = (0, 0, -9.81)
    return robot


# --------------------------------------------------------------------------- helpers
def load(path):
    """Import the generated module at ``path``."""
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def compiled(source, tmp_path):
    """The shared library of the generated C ``source`` (skip without a C compiler)."""
    if COMPILER is None:
        pytest.skip("no C compiler (cc or gcc) on this machine")
    library = tmp_path / f"lib{source.stem}.so"
    flags = ["-shared", "-fPIC", "-O1", "-std=c99", "-Wall", "-Werror"]
    subprocess.run([COMPILER, *flags, "-o", str(library), str(source), "-lm"], check=True)
    return ctypes.CDLL(str(library))


def c_function(library, prefix, name, shape):
    """A Python wrapper of ``<prefix>_<name>`` for one state, returning an array of ``shape``."""
    function = getattr(library, f"{prefix}_{name}")
    function.restype = None
    pointer = ctypes.POINTER(ctypes.c_double)
    function.argtypes = [pointer] * (ARITY[name] + 1)

    def call(*states):
        out = np.full(shape, np.nan)
        inputs = [np.ascontiguousarray(s, dtype=float) for s in states]
        function(*(a.ctypes.data_as(pointer) for a in inputs), out.ctypes.data_as(pointer))
        return out

    return call


def references(numeric):
    """The numeric model's answer for each generated function."""
    return {
        "T": numeric.fk,
        "J": numeric.jacobian,
        "M": numeric.mass_matrix,
        "C": numeric.coriolis_matrix,
        "G": numeric.gravity,
        "rnea": numeric.rnea,
        "regressor": numeric.regressor,
    }


def random_states(dof, count, seed):
    """``(q, qd, qdd)``, each of shape ``(count, dof)``."""
    return np.random.default_rng(seed).uniform(-2.0, 2.0, (3, count, dof))


def assert_matches(generated, reference, states):
    np.testing.assert_allclose(generated(*states), reference(*states), rtol=0, atol=TOLERANCE)


# --------------------------------------------------------------------------- NumPy modules
@pytest.fixture(scope="module")
def arm():
    """One anthropomorphic arm for the module, so that its symbolic M and C are derived once."""
    return anthropomorphic()


@pytest.fixture(scope="module")
def arm_module(arm, tmp_path_factory):
    """The arm's generated NumPy module with every function but the regressor."""
    path = tmp_path_factory.mktemp("arm") / "arm.py"
    (written,) = arm.generate_code(path, ALL_BUT_REGRESSOR, parameters=ANTHROPOMORPHIC_VALUES)
    assert written == path
    return load(path)


@pytest.fixture(scope="module")
def puma():
    return puma560()


def check_module(module, robot, values, functions, seed):
    """Every function of ``module`` against the numeric model, for a batch and for one state."""
    expected = references(robot.numeric(values))
    states = random_states(robot.dof, 5, seed)
    for name in functions:
        generated, arity = getattr(module, name), ARITY[name]
        assert_matches(generated, expected[name], states[:arity])  # (N, dof)
        assert_matches(generated, expected[name], [s[3] for s in states[:arity]])  # (dof,)
    assert module.DOF == robot.dof


def test_numpy_module_equals_the_numeric_model(arm, arm_module):
    check_module(arm_module, arm, ANTHROPOMORPHIC_VALUES, ALL_BUT_REGRESSOR, seed=1)


@pytest.mark.parametrize(
    ("build", "values"),
    [(planar_rr, PLANAR_VALUES), (prismatic_with_base_and_tool, None)],
    ids=["planar RR, symbolic parameters", "RPR modified DH, base, tool"],
)
def test_numpy_modules_of_other_robots_equal_the_numeric_model(build, values, tmp_path):
    robot = build()
    (path,) = robot.generate_code(tmp_path / "model.py", ALL_BUT_REGRESSOR, parameters=values)
    check_module(load(path), robot, values, ALL_BUT_REGRESSOR, seed=2)


def test_puma560_numpy_module_equals_the_numeric_model(puma, tmp_path):
    functions = ("T", "J", "G", "rnea", "regressor")
    (path,) = generate_code(puma, tmp_path / "puma.py", functions)
    check_module(load(path), puma, None, functions, seed=3)


def test_numpy_module_imports_only_numpy_and_has_no_loop(arm_module):
    tree = ast.parse(Path(arm_module.__file__).read_text())
    imported = {
        alias.name
        for node in ast.walk(tree)
        if isinstance(node, ast.Import | ast.ImportFrom)
        for alias in node.names
    }
    assert imported == {"numpy"}
    assert not any(isinstance(node, ast.For | ast.While) for node in ast.walk(tree))
    names = [node.name for node in tree.body if isinstance(node, ast.FunctionDef)]
    assert names == ["_state", *ALL_BUT_REGRESSOR]


def test_numpy_functions_keep_the_batch_axis_even_when_empty(arm_module):
    empty = np.zeros((0, 3))
    assert arm_module.T(empty).shape == (0, 4, 4)
    assert arm_module.J(empty).shape == (0, 6, 3)
    assert arm_module.G(empty).shape == (0, 3)
    assert arm_module.C(empty, empty).shape == (0, 3, 3)
    assert arm_module.rnea(empty, empty, empty).shape == (0, 3)
    assert arm_module.T([0.1, 0.2, 0.3]).shape == (4, 4)


def test_numpy_functions_refuse_bad_states(arm_module):
    module = arm_module
    with pytest.raises(ValueError, match=r"q has shape \(2,\), expected \(3,\) or \(N, 3\)"):
        module.T([0.1, 0.2])
    with pytest.raises(ValueError, match=r"q has shape \(2, 2, 3\)"):
        module.T(np.zeros((2, 2, 3)))
    with pytest.raises(ValueError, match=r"qd has shape \(2, 3\), expected \(3,\) like q"):
        module.C(np.zeros(3), np.zeros((2, 3)))
    with pytest.raises(ValueError, match="q must be finite"):
        module.T([0.1, np.nan, 0.3])
    with pytest.raises(TypeError, match="q must be an array of real numbers"):
        module.T(["a", "b", "c"])
    with pytest.raises(TypeError, match="q must be an array of real numbers"):
        module.T([1j, 0, 0])
    with pytest.raises(ValueError, match="q must be an array of real numbers"):
        module.T([[0, 1, 2], [0, 1]])


# --------------------------------------------------------------------------- C files
def test_c_file_equals_the_numeric_model(arm, tmp_path):
    robot = arm
    source, header = robot.generate_code(
        tmp_path / "arm.c", ALL_BUT_REGRESSOR, "c", parameters=ANTHROPOMORPHIC_VALUES
    )
    assert header == tmp_path / "arm.h"
    library = compiled(source, tmp_path)
    expected = references(robot.numeric(ANTHROPOMORPHIC_VALUES))
    shapes = {"T": (4, 4), "J": (6, 3), "M": (3, 3), "C": (3, 3), "G": (3,), "rnea": (3,)}
    for q, qd, qdd in zip(*random_states(3, 4, seed=3)):
        for name in ALL_BUT_REGRESSOR:
            generated = c_function(library, "arm", name, shapes[name])
            assert_matches(generated, expected[name], (q, qd, qdd)[: ARITY[name]])


def test_puma560_c_file_equals_the_numeric_model(puma, tmp_path):
    robot = puma
    functions = ("T", "J", "G", "rnea")
    source, _ = generate_code(robot, tmp_path / "puma-560.c", functions, language="C")
    library = compiled(source, tmp_path)
    expected = references(robot.numeric())
    shapes = {"T": (4, 4), "J": (6, 6), "G": (6,), "rnea": (6,)}
    for q, qd, qdd in zip(*random_states(6, 3, seed=4)):
        for name in functions:
            generated = c_function(library, "puma_560", name, shapes[name])
            assert_matches(generated, expected[name], (q, qd, qdd)[: ARITY[name]])


def test_c_files_include_only_math_h_and_declare_every_function(tmp_path):
    robot = prismatic_with_base_and_tool()
    source, header = robot.generate_code(tmp_path / "rpr.c", ("J", "C", "rnea"), "c")
    includes = re.findall(r"^#include (.*)$", source.read_text(), flags=re.MULTILINE)
    assert includes == ["<math.h>", '"rpr.h"']
    text = header.read_text()
    assert "#include" not in text
    assert "#define RPR_DOF 3" in text
    assert "void rpr_J(const double *q, double *out);" in text
    assert "void rpr_C(const double *q, const double *qd, double *out);" in text
    assert "void rpr_rnea(const double *q, const double *qd, const double *qdd, double *out);" in (
        text
    )
    assert "row-major" in text
    # pi/2, sqrt(3)/2 and sqrt(2)/2 are plain numbers, not POSIX macros: strict C99 builds
    assert "M_" not in source.read_text()
    compiled(source, tmp_path)


def geared_arm() -> moro.Robot:
    """The anthropomorphic arm with armature, viscous and Coulomb friction on every joint."""
    robot = anthropomorphic()
    robot.armature = [0.1, 0.2, 0.05]
    robot.viscous_friction = [0.5, 0.3, 0.1]
    robot.coulomb_friction = [0.2, 0.1, 0.05]
    return robot


def test_armature_friction_and_the_regressor_follow_the_robot_model(tmp_path):
    robot, values = geared_arm(), ANTHROPOMORPHIC_VALUES
    functions = ("M", "rnea", "regressor")
    (path,) = robot.generate_code(tmp_path / "geared.py", functions, parameters=values)
    module = load(path)
    check_module(module, robot, values, functions, seed=5)
    numeric = robot.numeric(values)
    parameters = np.array(robot.dynamic_parameters_vector().xreplace(values), dtype=float)[:, 0]
    q, qd, qdd = random_states(3, 4, seed=6)
    qd[0] = 0  # sign(0) = 0 in both
    Y = module.regressor(q, qd, qdd)
    assert Y.shape == (4, 3, 39)
    np.testing.assert_allclose(Y @ parameters, numeric.rnea(q, qd, qdd), atol=TOLERANCE)
    np.testing.assert_allclose(module.regressor(q[1], qd[1], qdd[1]), Y[1], atol=TOLERANCE)
    source, _ = robot.generate_code(tmp_path / "geared.c", functions[1:], "c", parameters=values)
    library = compiled(source, tmp_path)
    rnea = c_function(library, "geared", "rnea", (3,))
    regressor = c_function(library, "geared", "regressor", (3, 39))
    for state in zip(q, qd, qdd):
        assert_matches(rnea, numeric.rnea, state)
        np.testing.assert_allclose(regressor(*state) @ parameters, numeric.rnea(*state), atol=1e-9)


def test_the_default_is_every_function_in_order(arm, tmp_path):
    (path,) = arm.generate_code(tmp_path / "all.py", parameters=ANTHROPOMORPHIC_VALUES)
    tree = ast.parse(path.read_text())
    names = [node.name for node in tree.body if isinstance(node, ast.FunctionDef)]
    assert names == ["_state", *FUNCTIONS]


# --------------------------------------------------------------------------- parameters
def test_missing_parameters_are_all_named_and_nothing_is_written(tmp_path):
    target = tmp_path / "model.py"
    target.write_text("old")
    with pytest.raises(MissingParameterError, match="no numerical value for g, l_1, l_2, m_1"):
        planar_rr().generate_code(target, ("T", "G"), parameters={m2: 1.0})
    k = sympy.Symbol("k", real=True)
    with pytest.raises(MissingParameterError, match="no numerical value for k:"):
        planar_rr().generate_code(target, ("T",), parameters={**PLANAR_VALUES, l1: 2 * k})
    assert target.read_text() == "old"


def test_parameters_are_baked_in_and_joint_variables_among_them_ignored(tmp_path):
    robot = planar_rr()
    values = {**PLANAR_VALUES, q1: 5.0}
    (path,) = robot.generate_code(tmp_path / "rr.py", ("T", "G"), parameters=values)
    module = load(path)
    q = np.array([0.3, -0.4])
    np.testing.assert_allclose(module.T(q), robot.numeric(PLANAR_VALUES).fk(q), atol=TOLERANCE)
    assert not re.search(r"\b(l_1|l_2|m_1|m_2|g)\b", path.read_text().split("import numpy")[1])


def test_a_parameter_with_other_assumptions_is_refused(tmp_path):
    values = {m1: 1, m2: 1, g: 9.81, l1: 1, sympy.Symbol("l_2"): 1}  # not the robot's real l_2
    with pytest.raises(InvalidValueError, match=r"parameters key l_2 .* other assumptions"):
        planar_rr().generate_code(tmp_path / "rr.py", ("T",), parameters=values)


# --------------------------------------------------------------------------- bad arguments
@pytest.mark.parametrize(
    ("arguments", "error", "pattern"),
    [
        ({"functions": ("T", "K")}, InvalidValueError, "functions"),
        ({"functions": ("T", "T")}, InvalidValueError, "each once"),
        ({"functions": ()}, InvalidValueError, "at least one"),
        ({"functions": 3}, InvalidTypeError, "functions"),
        ({"functions": ("T", 1)}, InvalidValueError, "functions"),
        ({"language": "fortran"}, InvalidValueError, "language"),
        ({"language": None}, InvalidTypeError, "language"),
        ({"path": "model.c"}, InvalidValueError, r"must end in \.py"),
        ({"path": "model.py", "language": "c"}, InvalidValueError, r"must end in \.c"),
        ({"path": "missing/model.py"}, InvalidValueError, "does not exist"),
        ({"path": 3}, InvalidTypeError, "path"),
        ({"path": 'a"b.c', "language": "c"}, InvalidValueError, "includes its header by name"),
        ({"parameters": [1, 2]}, InvalidTypeError, "parameters"),
    ],
)
def test_bad_arguments_are_refused_naming_them(arguments, error, pattern, tmp_path):
    arguments = {
        "functions": ("T",),
        "path": "model.py",
        "parameters": ANTHROPOMORPHIC_VALUES,
        **arguments,
    }
    if isinstance(arguments["path"], str):
        arguments["path"] = tmp_path / arguments["path"]
    robot = anthropomorphic()
    with pytest.raises(error, match=pattern):
        robot.generate_code(**arguments)
    assert list(tmp_path.iterdir()) == []


def test_a_header_that_cannot_be_written_is_refused_before_anything_is_written(tmp_path):
    (tmp_path / "arm.h").mkdir()
    with pytest.raises(InvalidValueError, match="is a directory"):
        anthropomorphic().generate_code(
            tmp_path / "arm.c", ("T",), "c", parameters=ANTHROPOMORPHIC_VALUES
        )
    assert [p.name for p in tmp_path.iterdir()] == ["arm.h"]


def test_a_robot_that_is_not_a_robot_is_refused(tmp_path):
    with pytest.raises(InvalidTypeError, match="robot"):
        generate_code("RRR", tmp_path / "model.py", ("T",))


def test_rate_functions_need_time_dependent_joint_variables(tmp_path):
    x, y = sympy.symbols("x y", real=True)
    robot = moro.Robot((1, 0, 0, x), (1, 0, 0, y))
    robot.masses, robot.cm_positions = [1, 1], [(0, 0, 0), (0, 0, 0)]
    robot.inertia_tensors = [sympy.eye(3) / 10, sympy.eye(3) / 10]
    with pytest.raises(InvalidValueError, match=r"C, rnea depend on the joint rates.*x, y"):
        robot.generate_code(tmp_path / "static.py", ("T", "C", "rnea"))
    (path,) = robot.generate_code(tmp_path / "static.py", ("T", "M"))
    np.testing.assert_allclose(load(path).M([0.3, 0.2]), robot.numeric().mass_matrix([0.3, 0.2]))


def test_dynamics_need_the_dynamic_parameters(tmp_path):
    robot = moro.Robot((1, 0, 0, q1), (1, 0, 0, q2))
    with pytest.raises(InvalidValueError, match="not defined"):
        robot.generate_code(tmp_path / "rr.py", ("T", "M"))
    (path,) = robot.generate_code(tmp_path / "rr.py", ("T", "J"))
    np.testing.assert_allclose(load(path).J([0.3, 0.2]), robot.numeric().jacobian([0.3, 0.2]))


def test_a_one_joint_robot_and_a_single_function_name(tmp_path):
    robot = moro.Robot((0.5, 0, 0, q1, "r"))
    (path,) = robot.generate_code(tmp_path / "one.py", "J")
    np.testing.assert_allclose(
        load(path).J([[0.3], [0.4]]), robot.numeric().jacobian([[0.3], [0.4]])
    )
    source, _ = robot.generate_code(tmp_path / "one.c", ["T"], "c")
    pose = c_function(compiled(source, tmp_path), "one", "T", (4, 4))
    np.testing.assert_allclose(pose([0.3]), robot.numeric().fk([0.3]), atol=TOLERANCE)


def test_the_default_functions_are_every_function():
    import inspect

    default = inspect.signature(moro.Robot.generate_code).parameters["functions"].default
    assert default == FUNCTIONS


# --------------------------------------------------------------------------- command line
def test_command_line_writes_a_module_and_a_c_file(capsys, tmp_path):
    from moro.cli import main

    target = tmp_path / "puma.py"
    assert main(["codegen", "puma560", "-o", str(target), "--functions", "T,J", "G"]) == 0
    assert capsys.readouterr().out == f"wrote {target}: T, J, G of puma560 (6 joints)\n"
    module = load(target)
    q = random_states(6, 3, seed=7)[0]
    np.testing.assert_allclose(module.G(q), puma560().numeric().gravity(q), atol=TOLERANCE)
    source = tmp_path / "puma.c"
    assert main(["codegen", "puma560", "-o", str(source), "--functions", "T"]) == 0
    assert f"wrote {source}, {tmp_path / 'puma.h'}: T of" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("argv", "status", "message"),
    [
        (["codegen", "puma560", "--functions", "T"], 2, "required: -o/--output"),
        (["codegen", "puma560", "-o", "p.py", "--functions", "K"], 1, "functions"),
        (["codegen", "puma560", "-o", "p.txt", "--functions", "T"], 1, r"must end in .py"),
        (["codegen", "ur5", "-o", "u.py", "--functions", "M"], 1, "not defined"),
    ],
)
def test_command_line_errors_are_one_line(capsys, tmp_path, monkeypatch, argv, status, message):
    from moro.cli import main

    monkeypatch.chdir(tmp_path)
    try:
        code = main(argv)
    except SystemExit as stop:
        code = stop.code
    out, err = capsys.readouterr()
    assert code == status and out == "" and err.count("\n") == 1 and message in err
    assert list(tmp_path.iterdir()) == []
