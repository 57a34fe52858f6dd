"""The serial arms of the ``example-robot-data`` package, located through its installed metadata.

The package has no Python module: its URDF files live under the distribution's
``cmeel.prefix/share/example-robot-data/robots/``. They are found from the distribution's file
list (``importlib.metadata``), never from a hard-coded path. Each entry names the file and the
default ``base_link`` and ``tip_link`` of the arm's serial chain.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from pathlib import Path, PurePosixPath

from moro.errors import InvalidValueError

DISTRIBUTION = "example-robot-data"
ROBOTS_FOLDER = "share/example-robot-data/robots/"


@dataclass(frozen=True)
class ExampleRobot:
    """A serial chain in an example-robot-data URDF: file (relative to ``robots/``), base, tip."""

    file: str
    base_link: str
    tip_link: str
    description: str


def _ur(model: str, variant: str, note: str) -> ExampleRobot:
    return ExampleRobot(
        f"ur_description/urdf/{model}_{variant}.urdf",
        "base",
        "tool0",
        f"Universal Robots {model.upper()}{note}, base to tool0",
    )


ROBOTS: dict[str, ExampleRobot] = {
    "ur3": _ur("ur3", "robot", ""),
    "ur5": _ur("ur5", "robot", ""),
    "ur10": _ur("ur10", "robot", ""),
    "ur3_limited": _ur("ur3", "joint_limited_robot", " (joint-limited)"),
    "ur5_limited": _ur("ur5", "joint_limited_robot", " (joint-limited)"),
    "ur10_limited": _ur("ur10", "joint_limited_robot", " (joint-limited)"),
    "ur3_gripper": _ur("ur3", "gripper", " (gripper variant)"),
    "ur5_gripper": _ur("ur5", "gripper", " (gripper variant)"),
    "panda": ExampleRobot(
        "panda_description/urdf/panda.urdf",
        "panda_link0",
        "panda_link8",
        "Franka Emika Panda, link0 to the flange link8",
    ),
    "kinova": ExampleRobot(
        "kinova_description/robots/kinova.urdf",
        "base",
        "j2s6s200_end_effector",
        "Kinova Jaco j2s6s200 (3 continuous joints)",
    ),
    "z1": ExampleRobot(
        "z1_description/urdf/z1.urdf",
        "world",
        "gripperStator",
        "Unitree Z1 arm, without the gripper joint",
    ),
    "xarm7": ExampleRobot(
        "xarm_description/urdf/xarm7.urdf", "world", "link_eef", "UFactory xArm 7"
    ),
    "so100": ExampleRobot(
        "so_arm_description/urdf/so100.urdf", "base", "gripper", "SO-ARM100, without the jaw joint"
    ),
    "so101": ExampleRobot(
        "so_arm_description/urdf/so101.urdf",
        "base_link",
        "gripper_frame_link",
        "SO-101, without the jaw joint",
    ),
    "double_pendulum": ExampleRobot(
        "double_pendulum_description/urdf/double_pendulum.urdf",
        "base_link",
        "link2",
        "double pendulum",
    ),
    "double_pendulum_continuous": ExampleRobot(
        "double_pendulum_description/urdf/double_pendulum_continuous.urdf",
        "base_link",
        "link2",
        "double pendulum, continuous joints",
    ),
    "double_pendulum_simple": ExampleRobot(
        "double_pendulum_description/urdf/double_pendulum_simple.urdf",
        "base_link",
        "link3",
        "double pendulum, simple geometry",
    ),
    "asr_twodof": ExampleRobot(
        "asr_twodof_description/urdf/TwoDofs.urdf", "world", "Tip", "ASR planar two-joint arm"
    ),
    "finger_edu": ExampleRobot(
        "finger_edu_description/robots/finger_edu.urdf",
        "base_link",
        "finger_tip_link",
        "TriFinger edu finger (axis -x)",
    ),
    "borinot_flying_arm_2": ExampleRobot(
        "borinot_description/urdf/borinot_flying_arm_2.urdf",
        "borinot__base_link",
        "flying_arm_2__ee",
        "Borinot 2-joint flying arm (axes -z)",
    ),
    "hextilt_flying_arm_5": ExampleRobot(
        "hextilt_description/urdf/hextilt_flying_arm_5.urdf",
        "hextilt__base_link",
        "flying_arm_5__gripper",
        "Hextilt 5-joint flying arm",
    ),
    "talos_left_arm": ExampleRobot(
        "talos_data/robots/talos_left_arm.urdf",
        "arm_left_1_link",
        "gripper_left_base_link",
        "TALOS left arm (6 joints)",
    ),
    "baxter_left_arm": ExampleRobot(
        "baxter_description/urdf/baxter.urdf",
        "torso",
        "left_hand_link",
        "Baxter left arm, from the torso",
    ),
    "baxter_right_arm": ExampleRobot(
        "baxter_description/urdf/baxter.urdf",
        "torso",
        "right_hand_link",
        "Baxter right arm, from the torso",
    ),
    "tiago_arm": ExampleRobot(
        "tiago_description/robots/tiago_no_hand.urdf",
        "base_footprint",
        "arm_tool_link",
        "TIAGo prismatic torso and 7-joint arm",
    ),
}


@cache
def robots_directory() -> Path:
    """The installed ``.../share/example-robot-data/robots`` directory (package metadata)."""
    from importlib.metadata import PackageNotFoundError, distribution

    try:
        files = distribution(DISTRIBUTION).files or []
    except PackageNotFoundError:
        raise ImportError(
            f"the {DISTRIBUTION} package is not installed: pip install {DISTRIBUTION}"
        ) from None
    for file in files:
        text = file.as_posix()
        if ROBOTS_FOLDER in text:
            inside = PurePosixPath(text[text.index(ROBOTS_FOLDER) + len(ROBOTS_FOLDER) :])
            return Path(file.locate()).parents[len(inside.parts) - 1]
    raise ImportError(f"the {DISTRIBUTION} distribution lists no file under {ROBOTS_FOLDER!r}")


def package_directory() -> Path:
    """The ``share`` directory, ``package_dirs`` of ``package://example-robot-data/...`` meshes."""
    return robots_directory().parents[1]


def example_robot(name: str) -> ExampleRobot:
    """The catalogue entry ``name``; ``ValueError`` listing the names when it is unknown."""
    if not isinstance(name, str) or name not in ROBOTS:  # exact names (choice() ignores case)
        raise InvalidValueError(
            "name",
            name,
            f"one of {', '.join(ROBOTS)}",
            f"{name!r} is not an example-robot-data arm; expected one of {', '.join(ROBOTS)}",
        )
    return ROBOTS[name]


def urdf_path(name: str) -> Path:
    """Path of the URDF file of the example-robot-data arm ``name``."""
    path = robots_directory() / example_robot(name).file
    if not path.is_file():
        raise ImportError(
            f"the {DISTRIBUTION} file {example_robot(name).file!r} is missing from "
            f"{robots_directory()}"
        )
    return path
