"""The ``moro`` command line: every command on a catalogue name, an example-robot-data arm and a
URDF file, and on bad arguments (one error line, non-zero exit status, nothing written).

Expected numbers come from ``shared/spec/reference-robots.md`` (UR5, Panda) and from
Pinocchio's own parse of the written URDF.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import _reference_values as ref
import numpy as np
import pinocchio as pin
import pytest

import moro.cli
from moro.cli import main

ROOT = Path(__file__).resolve().parents[1]


def _run(capsys, *argv) -> tuple[int, str, str]:
    try:
        status = main(list(argv))
    except SystemExit as stop:  # argparse usage errors and --help
        status = stop.code
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture
def ur5_file(tmp_path, capsys) -> Path:
    path = tmp_path / "ur5.urdf"
    assert main(["urdf", "ur5", "-o", str(path)]) == 0
    capsys.readouterr()
    return path


def test_info_on_a_catalogue_robot_prints_the_dh_table_limits_and_masses(capsys):
    status, out, err = _run(capsys, "info", "puma560")
    assert status == 0 and err == ""
    lines = out.splitlines()
    assert lines[0] == "puma560: Robot RRRRRR, 6 joints, standard DH"
    assert lines[1].split() == ["j", "name", "type", "a", "alpha", "d", "theta", "limits"]
    assert lines[4].split() == [
        "3",
        "joint3",
        "R",
        "0.0203",
        "-pi/2",
        "0.15005",
        "q3",
        "[-3*pi/4,",
        "3*pi/4]",
    ]
    assert "base: identity" in lines and "tool: identity" in lines
    assert lines[-1] == "masses (kg): 0, 17.4, 4.8, 0.82, 0.34, 0.09"


def test_info_on_an_example_robot_data_arm_and_on_a_urdf_file(capsys, ur5_file):
    status, out, _ = _run(capsys, "info", "erd:ur5")
    assert status == 0
    assert out.splitlines()[2].split()[:7] == [
        "1",
        "shoulder_pan_joint",
        "R",
        "0",
        "pi/2",
        "0.089159",
        "q1",
    ]
    status, out, _ = _run(capsys, "info", "kinova")
    assert status == 0 and out.count("continuous") == 3 and "masses (kg): 0.7477" in out
    status, out, _ = _run(capsys, "info", str(ur5_file))
    assert status == 0 and out.startswith("ur5: Robot RRRRRR, 6 joints, standard DH")
    status, out, _ = _run(capsys, "info", "panda", "--convention", "modified")
    assert status == 1  # the catalogue Panda takes no URDF options
    status, out, _ = _run(capsys, "info", "erd:panda", "--convention", "modified")
    assert (
        status == 0 and "tool: [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.107], [0, 0, 0, 1]]" in out
    )


def test_urdf_writes_a_file_pinocchio_reads(capsys, tmp_path):
    target = tmp_path / "stanford.urdf"
    status, out, err = _run(capsys, "urdf", "stanford", "-o", str(target), "--name", "arm")
    assert status == 0 and err == "" and out == f"wrote {target}: 6 joints, robot 'arm'\n"
    model = pin.buildModelFromUrdf(str(target))
    assert model.name == "arm" and model.nq == 6
    assert [p.name for p in tmp_path.iterdir()] == ["stanford.urdf"]


def test_urdf_to_standard_output_and_from_a_urdf_file(capsys, ur5_file):
    status, out, _ = _run(capsys, "urdf", "erd:so101")
    assert status == 0 and out.startswith("<?xml") and '<robot name="so101">' in out
    assert pin.buildModelFromXML(out).nq == 5
    status, out, _ = _run(capsys, "urdf", str(ur5_file))
    assert status == 0 and '<robot name="ur5">' in out


def _printed_pose(out: str) -> np.ndarray:
    return np.array([[float(x) for x in line.split()] for line in out.splitlines()[1:5]])


def test_fk_prints_the_published_ur5_pose(capsys, ur5_file):
    q = ["0", "-1.5707963267948966", "0", "-1.5707963267948966", "0", "0"]
    for robot in ("ur5", "erd:ur5", str(ur5_file)):
        status, out, _ = _run(capsys, "fk", robot, "--q", *q)
        assert status == 0
        pose = _printed_pose(out)
        _, rotation, position = ref.UR5_POSES["upright"]
        np.testing.assert_allclose(pose[:3, :3], rotation, atol=1e-6)
        np.testing.assert_allclose(pose[:3, 3], position, atol=5e-6)
        assert out.splitlines()[-1] == "position (m): 0.000000 -0.191450 1.001059"


def test_fk_in_degrees_with_commas_and_of_a_dh_frame(capsys):
    status, out, _ = _run(capsys, "fk", "panda", "--q", "0,-45,0,-135,0,90,45", "--deg")
    assert status == 0
    np.testing.assert_allclose(
        _printed_pose(out)[:3, 3], ref.PANDA_POSES["ready"][2], atol=ref.PUBLISHED_TOLERANCE
    )
    status, out, _ = _run(capsys, "fk", "planar_2r", "--q", "0.5", "0.25", "--frame", "1")
    assert status == 0 and "pose of the frame 1" in out
    np.testing.assert_allclose(_printed_pose(out)[:2, 3], [np.cos(0.5), np.sin(0.5)], atol=1e-6)


def test_list_names_both_kinds(capsys):
    status, out, _ = _run(capsys, "list")
    assert status == 0 and "  puma560" in out and "kinova" in out and "erd:NAME" in out


@pytest.mark.parametrize(
    "argv, status, message",
    [
        (["info", "no_such_robot"], 1, "moro: error: unknown robot 'no_such_robot'"),
        (["fk", "ur5", "--q", "1", "2"], 1, "moro: error: --q has 2 values, expected 6"),
        (["fk", "ur5", "--q", "a", "b"], 1, "moro: error: --q must be numbers"),
        (
            ["fk", "ur5", "--q", "0", "0", "0", "0", "0", "0", "--frame", "elbow"],
            1,
            "moro: error: frame 'elbow'",
        ),
        (["fk", "ur5"], 2, "moro fk: error: the following arguments are required: --q"),
        (["info"], 2, "moro info: error: the following arguments are required: ROBOT"),
        (["launch", "ur5"], 2, "moro: error: argument COMMAND: invalid choice: 'launch'"),
        (
            ["info", "ur5", "--base-link", "base"],
            1,
            "apply to URDF robots, not to the catalogue robot 'ur5'",
        ),
        (["info", "erd:ur5", "--tip-link", "nowhere"], 1, "tip_link 'nowhere' is not a link"),
        (["info", "erd:ur5", "--convention", "craig"], 2, "invalid choice: 'craig'"),
    ],
)
def test_bad_arguments_print_one_line_and_exit_non_zero(capsys, argv, status, message):
    code, out, err = _run(capsys, *argv)
    assert code == status and out == ""
    assert err.count("\n") == 1 and message in err


def test_a_branching_urdf_file_without_tip_lists_the_tips(capsys, tmp_path):
    from moro._io.example_robot_data import urdf_path

    code, _, err = _run(capsys, "info", str(urdf_path("ur5")))
    assert code == 1 and err.count("\n") == 1 and "'base', 'ee_link', 'tool0'" in err
    code, out, _ = _run(
        capsys, "info", str(urdf_path("ur5")), "--base-link", "base", "--tip-link", "tool0"
    )
    assert code == 0 and "shoulder_pan_joint" in out


def test_a_urdf_written_into_a_missing_directory_is_an_error_and_writes_nothing(capsys, tmp_path):
    code, _, err = _run(capsys, "urdf", "ur5", "-o", str(tmp_path / "missing" / "ur5.urdf"))
    assert code == 1 and "does not exist" in err and list(tmp_path.iterdir()) == []


def test_python_dash_m_moro_runs_the_command_line():
    done = subprocess.run(
        [sys.executable, "-m", "moro", "fk", "planar_2r", "--q", "0", "0"],
        check=False,
        capture_output=True,
        text=True,
    )
    assert (
        done.returncode == 0
        and done.stdout.splitlines()[-1] == "position (m): 2.000000 0.000000 0.000000"
    )
    done = subprocess.run(
        [sys.executable, "-m", "moro", "fk", "planar_2r", "--q", "0"],
        check=False,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 1 and done.stderr.count("\n") == 1


def test_the_console_script_is_declared_and_runs_where_installed():
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts == {"moro": "moro.cli:main"}
    executable = shutil.which("moro")
    if executable is None:
        pytest.skip("the moro script appears after pip install -e .")
    done = subprocess.run(
        [executable, "info", "planar_2r"], check=False, capture_output=True, text=True
    )
    assert done.returncode == 0 and done.stdout.startswith("planar_2r: Robot RR")


@pytest.fixture
def hostile_files(tmp_path, capsys) -> dict[str, str]:
    """Placeholders of the failure table: a folder, unparsable files, a URDF Pinocchio refuses."""
    (tmp_path / "folder").mkdir()
    (tmp_path / "text.urdf").write_text("not XML at all\n")
    (tmp_path / "binary.urdf").write_bytes(bytes(range(256)) * 4)
    assert main(["urdf", "puma560", "-o", str(tmp_path / "puma.urdf")]) == 0
    capsys.readouterr()
    text = (tmp_path / "puma.urdf").read_text()
    (tmp_path / "negative.urdf").write_text(re.sub(r'ixx="[^"]*"', 'ixx="-5"', text, count=2))
    names = ("folder", "text.urdf", "binary.urdf", "negative.urdf")
    return {f"{{{name}}}": str(tmp_path / name) for name in names}


Q6 = ["--q", "0", "0", "0", "0", "0", "0"]


# fmt: off
FAILURES = [
    # (argv, status, what the one line must contain)
    (["info", "missing.urdf"], 1, "moro: error: no such file 'missing.urdf'"),
    (["fk", "nowhere/arm", *Q6], 1, "moro: error: no such file 'nowhere/arm'"),
    (["info", "{folder}"], 1, "is not a file"),
    (["info", "{text.urdf}"], 1, "is not well-formed XML"),
    (["info", "{binary.urdf}"], 1, "is not well-formed XML"),
    (["fk", "{negative.urdf}", *Q6], 1, "an inertia no body can have"),
    (["urdf", "ur5", "--name", ""], 1, "moro: error: --name must be a non-empty string, got ''"),
    (["urdf", "ur5", "--name", " "], 1, "--name must be a non-empty string"),
    (["info", "erd:ur5", "--tip-link", ""], 1, "--tip-link must be a non-empty string"),
    (["info", "ur5", "--base-link", ""], 1, "--base-link must be a non-empty string"),
    (["fk", "planar_2r", "--q", "0", "0", "--frame", ""], 1, "--frame must be a non-empty"),
    (["fk", "planar_2r", "--q", "nan", "0"], 1, "moro: error: q must be finite"),
    (["urdf", "ur5", "-o", "/dev/full"], 1,
     "moro: error: cannot write '/dev/full': No space left on device"),
    (["urdf", "ur5", "-o", "{folder}"], 1, "is a directory"),
    (["info", "erd:no_such_arm"], 1, "unknown robot 'erd:no_such_arm'"),
    (["fk", "ur5", "--q"], 2, "moro fk: error: argument --q: expected at least one argument"),
    (["urdf"], 2, "moro urdf: error: the following arguments are required: ROBOT"),
    ([], 2, "moro: error: the following arguments are required: COMMAND"),
    (["list", "--all"], 2, "moro: error: unrecognized arguments: --all"),
]
# fmt: on


@pytest.mark.parametrize("argv, status, message", FAILURES, ids=lambda x: None)
def test_every_failure_is_one_line_and_a_status(capsys, hostile_files, argv, status, message):
    argv = [hostile_files.get(token, token) for token in argv]
    code, out, err = _run(capsys, *argv)
    assert code == status, err
    assert out == "" and err.count("\n") == 1 and err.endswith("\n"), err
    assert message in err and "Traceback" not in err
    assert err.startswith("moro: error: ") or err.startswith(f"moro {argv[0]}: error: "), err


@pytest.mark.parametrize(
    "error, line",
    [
        (RuntimeError("The 3d inertia should be\n  positive"), "RuntimeError: The 3d inertia"),
        (KeyError("joint\x1b[31m"), "KeyError: 'joint\\x1b[31m'"),
        (MemoryError(), "moro: error: MemoryError: MemoryError"),
        (OSError(5, "Input/output error", "arm.urdf"), "moro: error: arm.urdf: Input/output error"),
    ],
)
def test_an_unexpected_exception_is_one_line_naming_its_type(capsys, monkeypatch, error, line):
    def fail(*args):
        raise error

    monkeypatch.setattr(moro.cli, "_fk", fail)
    code, out, err = _run(capsys, "fk", "planar_2r", "--q", "0", "0")
    assert code == 1 and out == "" and err.count("\n") == 1 and line in err, err
    assert "\x1b" not in err  # no terminal control characters from a message


def test_an_output_file_is_written_atomically(capsys, monkeypatch, tmp_path):
    old = tmp_path / "old.urdf"
    old.write_text("old content")
    target = tmp_path / "target.urdf"
    target.write_text("the link's target")
    link = tmp_path / "link.urdf"
    link.symlink_to(target)
    code, _, _ = _run(capsys, "urdf", "planar_2r", "-o", str(link))
    assert code == 0 and not link.is_symlink() and "<robot" in link.read_text()
    assert target.read_text() == "the link's target"  # never written through the link

    def full_disk(descriptor):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full_disk)
    code, out, err = _run(capsys, "urdf", "planar_2r", "-o", str(old))
    assert code == 1 and out == "" and err.count("\n") == 1
    assert f"cannot write {str(old)!r}: No space left on device" in err
    assert old.read_text() == "old content"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.urdf", "old.urdf", "target.urdf"]


def test_a_device_output_is_written_into_not_replaced(capsys):
    code, out, _ = _run(capsys, "urdf", "planar_2r", "-o", os.devnull)
    assert code == 0 and out.startswith(f"wrote {os.devnull}")
    assert Path(os.devnull).is_char_device()


def test_a_closed_standard_output_ends_quietly():
    """``moro list | head -1``: no "Broken pipe", no traceback, status 0 or 141 (SIGPIPE)."""
    done = subprocess.run(
        f"{shlex.quote(sys.executable)} -m moro list | head -1; echo status=${{PIPESTATUS[0]}}",
        shell=True,
        executable="/bin/bash",
        capture_output=True,
        text=True,
        check=True,
    )
    assert done.stderr == "" and done.stdout.startswith("catalogue (DH tables):\n")
    assert done.stdout.splitlines()[-1] in ("status=0", "status=141")
    # the reader gone before the first write: the broken pipe for sure
    for argv, status in ((["urdf", "ur5"], 141), (["--help"], 0)):
        process = subprocess.Popen(
            [sys.executable, "-m", "moro", *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE
        )
        process.stdout.close()
        _, err = process.communicate(timeout=60)
        assert process.returncode == status and err == b"", (argv, err)
