"""The ``moro`` command line (also ``python -m moro``).

``moro info ROBOT`` prints the DH table, limits, base, tool and masses; ``moro urdf ROBOT -o
FILE`` writes the URDF (to standard output without ``-o``), ``moro mjcf ROBOT -o FILE`` the
MJCF (MuJoCo XML) likewise; ``moro fk ROBOT --q Q1 Q2 ...`` prints the pose of the tool (or
``--frame``) in the world frame; ``moro codegen ROBOT -o FILE [--functions ...] [--language
...]`` writes ``robot.generate_code`` (a NumPy module, or a C file and header for ``.c``);
``moro list`` lists the robots.
ROBOT is a name of the DH catalogue (``moro.robots``), the name of an example-robot-data arm
(write ``erd:NAME`` when the catalogue has the same name, e.g. ``erd:ur5``) or a URDF file (a
name wins over a file of that name in the working folder: write ``./NAME`` for the file);
``--base-link``, ``--tip-link`` and ``--convention`` choose the chain of a URDF. Angles are in
radians (``--deg`` for degrees), lengths in metres. ``-o FILE`` is written all at once or not at
all (a temporary file renamed over it; a link there is replaced, not written through); a device
or a pipe (``/dev/stdout``, a FIFO) is written into.

Every failure is one line ``moro: error: ...`` on standard error, never a traceback, with exit
status 1 (2 for a bad command line). When the reader of standard output goes away early
(``moro list | head -1``) the command ends silently: status 141, as if killed by SIGPIPE, when
a write failed, else 0.
"""

from __future__ import annotations

import argparse
import os
import stat
import sys
from pathlib import Path
from typing import NoReturn

import numpy as np

from moro._io.files import write_atomically
from moro._model import checks
from moro.errors import InvalidFileError, InvalidValueError, MoroError

__all__ = ["main"]

ERD_PREFIX = "erd:"


class _Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _load(spec: str, args) -> tuple[object, str]:
    """The robot named by ``spec`` and a short name for it.

    A catalogue name wins over an example-robot-data name, which wins over a file of the same
    name (write ``./NAME`` for the file); a spec that looks like a path and names no file is
    "no such file", anything else "unknown robot".
    """
    from moro import robots
    from moro._io.example_robot_data import ROBOTS
    from moro.urdf import robot_from_urdf

    options = {
        "base_link": args.base_link,
        "tip_link": args.tip_link,
        "convention": args.convention or "standard",
    }
    if spec in robots.CATALOGUE:
        if (args.base_link, args.tip_link, args.convention) != (None, None, None):
            raise InvalidValueError(
                "--base-link, --tip-link, --convention",
                spec,
                "a URDF robot",
                "--base-link, --tip-link and --convention apply to URDF robots, not to the "
                f"catalogue robot {spec!r}",
            )
        return robots.CATALOGUE[spec](), spec
    name = spec.removeprefix(ERD_PREFIX)
    if name in ROBOTS and (spec.startswith(ERD_PREFIX) or not _looks_like_a_path(spec)):
        return robot_from_urdf(name, **options), name
    path = Path(spec)
    if path.is_file():
        return robot_from_urdf(path, **options), path.stem
    if path.exists():
        raise InvalidFileError("ROBOT", spec, "a URDF file", f"{spec!r} is not a file")
    if _looks_like_a_path(spec):
        raise InvalidFileError("ROBOT", spec, "an existing URDF file", f"no such file {spec!r}")
    raise InvalidValueError(
        "ROBOT",
        spec,
        "a catalogue name, an example-robot-data arm or a URDF file",
        f"unknown robot {spec!r}: expected a catalogue name ({', '.join(robots.CATALOGUE)}), an "
        "example-robot-data arm (erd:NAME; see 'moro list') or a URDF file",
    )


def _looks_like_a_path(spec: str) -> bool:
    """Whether ``spec`` is written as a file path (a folder part or a file extension)."""
    return "/" in spec or os.sep in spec or bool(Path(spec).suffix) or spec.startswith("~")


def _number(x) -> str:
    """A SymPy value as text: exact multiples of pi stay exact, other numbers get 6 digits."""
    from sympy import pi, sympify

    x = sympify(x)
    if not x.is_number:
        return str(x)
    if x != 0 and (x / pi).is_rational:
        return str(x)
    return f"{float(x):.6g}"


def _variable_entry(row, k: int) -> str:
    offset = row.offset
    if offset == 0:
        return f"q{k}"
    text = _number(-offset if offset.is_number and offset < 0 else offset)
    return f"q{k} {'-' if offset.is_number and offset < 0 else '+'} {text}"


def _transform_text(H) -> str:
    from sympy import eye

    if eye(4) == H:
        return "identity"
    rows = ["[" + ", ".join(_number(x) for x in H.row(i)) + "]" for i in range(3)]
    return "[" + ", ".join(rows) + ", [0, 0, 0, 1]]"


def _info(robot, name: str) -> str:
    continuous = robot.continuous_joints
    header = ("j", "name", "type", "a", "alpha", "d", "theta", "limits")
    table = [header]
    for k, (row, joint, limits) in enumerate(
        zip(robot.dh_rows, robot.joint_names, robot.joint_limits), start=1
    ):
        entries = [_number(x) for x in (row.a, row.alpha, row.d, row.theta)]
        entries[3 if row.joint_type == "r" else 2] = _variable_entry(row, k)
        bounds = (
            "continuous" if k in continuous else f"[{_number(limits[0])}, {_number(limits[1])}]"
        )
        table.append((str(k), joint, row.joint_type.upper(), *entries, bounds))
    widths = [max(len(line[i]) for line in table) for i in range(len(header))]
    lines = [f"{name}: {robot}, {robot.dof} joints, {robot.convention} DH"]
    lines += [
        "  " + "  ".join(cell.ljust(width) for cell, width in zip(line, widths)).rstrip()
        for line in table
    ]
    lines.append(f"base: {_transform_text(robot.base)}")
    lines.append(f"tool: {_transform_text(robot.tool)}")
    try:
        masses = ", ".join(_number(m) for m in robot.masses)
    except ValueError:
        masses = "not set"
    lines.append(f"masses (kg): {masses}")
    return "\n".join(lines)


def _joint_values(tokens: list[str], robot, degrees: bool) -> np.ndarray:
    try:
        values = np.array([float(x) for token in tokens for x in token.replace(",", " ").split()])
    except ValueError:
        raise InvalidValueError(
            "--q", tokens, "numbers", f"--q must be numbers, got {' '.join(tokens)!r}"
        ) from None
    if values.shape != (robot.dof,):
        raise InvalidValueError(
            "--q",
            tokens,
            f"{robot.dof} values",
            f"--q has {values.size} values, expected {robot.dof} for this {robot.dof}-joint robot",
        )
    if degrees:
        revolute = np.array([kind == "r" for kind in robot.joint_types])
        values = np.where(revolute, np.radians(values), values)
    return values


def _fk(robot, name: str, args) -> str:
    q = _joint_values(args.q, robot, args.deg)
    frame = args.frame
    if frame is not None and frame.isdigit():
        frame = int(frame)
    pose = robot.numeric().fk(q, frame)
    pose = np.where(np.abs(pose) < 5e-13, 0.0, pose)  # print rounding noise as 0, not -0
    label = "tool" if frame is None else f"frame {frame}"
    at = np.array2string(q, precision=6)
    lines = [f"pose of the {label} of {name} in the world frame at q = {at}:"]
    lines += ["  " + " ".join(f"{x:10.6f}" for x in row) for row in pose]
    lines.append("position (m): " + " ".join(f"{x:.6f}" for x in pose[:3, 3]))
    return "\n".join(lines)


def _list() -> str:
    from moro import robots
    from moro._io.example_robot_data import ROBOTS

    lines = ["catalogue (DH tables):"] + [f"  {name}" for name in robots.CATALOGUE]
    lines.append("example-robot-data arms (URDF; erd:NAME when the name is also in the catalogue):")
    lines += [f"  {name:28s} {entry.description}" for name, entry in ROBOTS.items()]
    return "\n".join(lines)


def _parser() -> _Parser:
    parser = _Parser(
        prog="moro", description="Kinematics of serial robots: DH tables, URDF, forward kinematics."
    )
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    robot_options = _Parser(add_help=False)
    robot_options.add_argument(
        "robot", metavar="ROBOT", help="catalogue name, example-robot-data arm or URDF file"
    )
    robot_options.add_argument(
        "--base-link", help="URDF link of the base (default: the root, or the arm's own)"
    )
    robot_options.add_argument(
        "--tip-link", help="URDF link of the tip (needed where the tree branches)"
    )
    robot_options.add_argument(
        "--convention", choices=("standard", "modified"), help="DH convention of a URDF import"
    )
    commands.add_parser(
        "info", parents=[robot_options], help="DH table, limits, base, tool, masses"
    )
    urdf = commands.add_parser("urdf", parents=[robot_options], help="write the robot as URDF")
    urdf.add_argument("-o", "--output", help="file to write (default: standard output)")
    urdf.add_argument("--name", help="URDF robot name (default: the robot's name)")
    mjcf = commands.add_parser(
        "mjcf", parents=[robot_options], help="write the robot as MJCF (MuJoCo XML)"
    )
    mjcf.add_argument("-o", "--output", help="file to write (default: standard output)")
    mjcf.add_argument("--name", help="MJCF model name (default: the robot's name)")
    fk = commands.add_parser("fk", parents=[robot_options], help="pose at the joint values --q")
    fk.add_argument(
        "--q", nargs="+", required=True, metavar="Q", help="joint values, rad or m (commas allowed)"
    )
    fk.add_argument("--deg", action="store_true", help="revolute joint values in degrees")
    fk.add_argument("--frame", help="DH frame index 0..n or a frame name (default: the tool)")
    codegen = commands.add_parser(
        "codegen", parents=[robot_options], help="write T, J, M, ... as a NumPy module or C file"
    )
    codegen.add_argument("-o", "--output", required=True, help="the .py module or .c file")
    codegen.add_argument(
        "--functions", nargs="+", metavar="NAME", help="T J M C G rnea regressor (default: all)"
    )
    codegen.add_argument(
        "--language", choices=("numpy", "c"), help="default: c for a .c file, else numpy"
    )
    commands.add_parser("list", help="list the robots by name")
    return parser


def _codegen(robot, name: str, args) -> str:
    """Write the generated code (``moro.codegen``) and say what was written."""
    from moro.codegen import FUNCTIONS

    functions = FUNCTIONS
    if args.functions is not None:
        functions = [x for token in args.functions for x in token.replace(",", " ").split()]
    language = args.language or ("c" if args.output.endswith(".c") else "numpy")
    paths = robot.generate_code(args.output, functions, language)
    written = ", ".join(str(path) for path in paths)
    return f"wrote {written}: {', '.join(functions)} of {name} ({robot.dof} joints)"


def _write(path: str, content: str) -> None:
    """Write ``content`` to ``path``: atomically for a file (a link there is replaced, the old
    file kept on failure), straight into a device or a pipe (``/dev/stdout``, a FIFO), which
    must not be renamed over."""
    try:
        mode = os.stat(path, follow_symlinks=False).st_mode
    except OSError:
        mode = 0
    try:
        if stat.S_ISCHR(mode) or stat.S_ISFIFO(mode):
            with open(path, "w", encoding="utf-8") as stream:
                stream.write(content)
        else:
            write_atomically(path, content, name="-o")
    except OSError as error:
        raise OSError(error.errno, f"cannot write {path!r}: {error.strerror or error}") from error


def _checked_names(args) -> None:
    """Refuse empty names: ``--name ""`` would otherwise silently mean the default."""
    for option in ("name", "base_link", "tip_link", "frame"):
        value = getattr(args, option, None)
        if value is not None:
            checks.text(value, f"--{option.replace('_', '-')}")


def _run(args) -> None:
    """Carry out the parsed command, printing its result."""
    if args.command == "list":
        print(_list())
        return
    _checked_names(args)
    robot, name = _load(args.robot, args)
    if args.command == "info":
        print(_info(robot, name))
    elif args.command == "fk":
        print(_fk(robot, name, args))
    elif args.command == "codegen":
        print(_codegen(robot, name, args))
    else:
        name = name if args.name is None else args.name
        text = robot.to_mjcf(name=name) if args.command == "mjcf" else robot.to_urdf(name=name)
        if args.output is None:
            print(text, end="")
        else:
            _write(args.output, text)
            print(f"wrote {args.output}: {robot.dof} joints, robot {name!r}")


def _one_line(error: BaseException, named: bool = False) -> str:
    """The error as one printable line (no line breaks, no terminal control characters)."""
    if isinstance(error, OSError) and not isinstance(error, MoroError) and error.strerror:
        text = error.strerror if error.filename is None else f"{error.filename}: {error.strerror}"
    else:
        text = str(error) or type(error).__name__
    if named:
        text = f"{type(error).__name__}: {text}"
    text = " ".join(text.split())
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)[:2000]


def _quiet_broken_pipe() -> int:
    """After the reader of standard output went away (``moro list | head -1``): point the
    standard output at /dev/null, so that the flush at exit fails no more, and give the status
    of a process ended by SIGPIPE (128 + 13), printing nothing."""
    with_devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(with_devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # no real file descriptor (captured output)
        pass
    finally:
        os.close(with_devnull)
    return 141


def main(argv: list[str] | None = None) -> int:
    """Run the command line on ``argv`` (default ``sys.argv[1:]``); return the exit status.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name.

    Returns
    -------
    int
        0 on success; 1 after an error, printed as one line ``moro: error: ...`` on standard
        error (never a traceback; an unexpected exception is named by its type); 141, silently,
        when the reader of standard output closes it early; 130 on Ctrl-C.

    Raises
    ------
    SystemExit
        With status 2 for a bad command line, or 0 after ``--help``.
    """
    args = _parser().parse_args(argv)
    try:
        _run(args)
        sys.stdout.flush()
    except BrokenPipeError:
        return _quiet_broken_pipe()
    except (MoroError, OSError) as error:
        print(f"moro: error: {_one_line(error)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("moro: error: interrupted", file=sys.stderr)
        return 130
    except Exception as error:  # an engine's own error: still one line, never a traceback
        print(f"moro: error: {_one_line(error, named=True)}", file=sys.stderr)
        return 1
    return 0
