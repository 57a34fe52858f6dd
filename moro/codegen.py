"""Code generation: a robot's kinematics and dynamics as a standalone NumPy module or C file.

``generate_code(robot, path, functions, language)`` (also ``robot.generate_code``) writes one
function per requested name: ``T(q)`` (4x4 tool pose in the world frame, base and tool
included), ``J(q)`` (6 x dof geometric Jacobian of the tool origin, rows ``[vx, vy, vz, wx, wy,
wz]``, world axes), ``M(q)``, ``C(q, qd)``, ``G(q)`` (the robot's symbolic ``inertia_matrix``,
``coriolis_matrix`` and ``gravity_vector``), ``rnea(q, qd, qdd)`` (the symbolic recursive
Newton-Euler ``inverse_dynamics_expression``) and ``regressor(q, qd, qdd)`` (the
``dynamic_regressor``). They equal ``robot.numeric(parameters)``'s ``fk``, ``jacobian``,
``mass_matrix``, ``coriolis_matrix``, ``gravity`` and ``rnea``.

Parameters: every symbol other than the joint variables (lengths, masses, ``g``, ...) must get a
number from ``parameters`` (the mapping ``robot.numeric`` takes), which is baked into the code;
a symbol left without one raises :class:`~moro.errors.MissingParameterError` naming all of them.

``language="numpy"``: ``path`` is a ``.py`` module that imports only ``numpy``; its functions take
arrays of shape ``(dof,)`` or ``(N, dof)`` and return e.g. ``(4, 4)`` or ``(N, 4, 4)``, vectorised
over ``N``; a wrong shape or a non-finite value raises ``ValueError``. ``language="c"``: ``path``
is a ``.c`` file (C99, CSE'd, only ``#include <math.h>`` and its header) and the header ``.h``
is written beside it; each function is ``void <prefix>_<name>(const double *q, ..., double
*out)`` with ``<prefix>`` the file's stem made a C identifier, inputs of ``dof`` doubles and a
caller-allocated output written row-major (entry ``(i, j)`` of an ``r x c`` result at
``out[i * c + j]``). Every file is written atomically.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from moro._io.files import write_atomically
from moro._model import checks
from moro._symbolic.codegen import FUNCTIONS
from moro.errors import InvalidValueError

__all__ = ["FUNCTIONS", "LANGUAGES", "generate_code"]

LANGUAGES = ("numpy", "c")
_SUFFIXES = {"numpy": ".py", "c": ".c"}


def generate_code(
    robot: Any,
    path: str | os.PathLike,
    functions: Sequence[str] = FUNCTIONS,
    language: str = "numpy",
    *,
    parameters: Any = None,
) -> tuple[Path, ...]:
    """Write ``functions`` of ``robot`` as a standalone NumPy module or C file (module docstring).

    Parameters
    ----------
    robot : Robot
        The robot; its symbolic model gives the expressions.
    path : str or os.PathLike
        The file to write: a ``.py`` module (``"numpy"``) or a ``.c`` file (``"c"``, the header
        ``.h`` is written beside it).
    functions : sequence of str
        Names among ``"T"``, ``"J"``, ``"M"``, ``"C"``, ``"G"``, ``"rnea"``, ``"regressor"``
        (each once), in the order of the file.
    language : str
        ``"numpy"`` or ``"c"``.
    parameters : mapping, optional
        Numbers for every non-joint symbol of the robot, ``{symbol: value}``, baked into the code.

    Returns
    -------
    tuple of pathlib.Path
        The files written: ``(module,)`` or ``(source, header)``.

    Raises
    ------
    InvalidValueError
        For an unknown or repeated function, an unknown language, a path with the wrong suffix
        or in a folder that does not exist, rate-dependent functions of a robot whose joint
        variables are not functions of ``t``, or dynamic parameters that are not defined.
    InvalidTypeError
        For a ``functions``, ``language``, ``path`` or ``parameters`` of the wrong kind.
    MissingParameterError
        When a symbol other than the joint variables has no value in ``parameters``.
    """
    from moro._symbolic import code_printers
    from moro._symbolic.codegen import robot_programs
    from moro.core import Robot

    checks.instance(robot, "robot", Robot)
    names = _function_names(functions)
    language = checks.choice(language, "language", LANGUAGES)
    target = _target(path, language)
    header = checks.output_path(target.with_suffix(".h"), "path") if language == "c" else None
    programs = robot_programs(robot, names, parameters)
    label = f"{robot} ({robot.dof} joints)"
    if header is None:
        return (write_atomically(target, code_printers.numpy_module(label, robot.dof, programs)),)
    prefix = _c_identifier(target.stem)
    source, header_text = code_printers.c_files(label, prefix, header.name, programs)
    return write_atomically(target, source), write_atomically(header, header_text, name="path")


def _function_names(functions: Any) -> tuple[str, ...]:
    """``functions`` as distinct names of :data:`FUNCTIONS`, in the order given."""
    if isinstance(functions, str):
        functions = (functions,)
    checks.collection(functions, "functions")
    names = tuple(
        checks.choice(name, "functions", FUNCTIONS, wrong_type=InvalidValueError)
        for name in functions
    )
    if not names or len(set(names)) != len(names):
        raise InvalidValueError(
            "functions",
            tuple(functions),
            "at least one of " + ", ".join(FUNCTIONS) + ", each once",
        )
    return names


def _target(path: Any, language: str) -> Path:
    """``path`` checked as an output file with the suffix of ``language``."""
    target = checks.output_path(path, "path")
    suffix = _SUFFIXES[language]
    if target.suffix != suffix:
        raise InvalidValueError(
            "path",
            str(path),
            f"a {suffix} file for language {language!r}",
            f"path {str(path)!r} must end in {suffix} for language {language!r}",
        )
    if language == "c" and re.search(r'["\\\n]', target.name):
        raise InvalidValueError(
            "path",
            str(path),
            "a file name without quotes, backslashes or line breaks",
            f"path {str(path)!r}: the C source includes its header by name, which cannot hold "
            "quotes, backslashes or line breaks",
        )
    return target


def _c_identifier(stem: str) -> str:
    """The file stem as a C identifier: other characters become ``_``, a digit first gets ``_``."""
    identifier = re.sub(r"[^0-9A-Za-z_]", "_", stem)
    return "_" + identifier if identifier[:1].isdigit() else identifier
