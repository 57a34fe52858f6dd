"""Chain -> Pinocchio model: joints, bodies with their inertials, DH frames and the tool frame.

Revolute and prismatic joints about a coordinate axis use Pinocchio's aligned joint models
(``JointModelRZ``, ``JointModelPX``, ...); other axes use the unaligned ones. Every named frame of
the chain becomes an ``OP_FRAME``, every joint also gets its joint frame. Gravity is the chain's;
each joint's ``armature`` (reflected rotor inertia) is Pinocchio's ``model.armature``, which
``crba``, ``rnea`` and ``aba`` add to the diagonal of the mass matrix. Friction is not part of
the Pinocchio model: the numeric robot adds it.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from moro.chain import PRISMATIC, REVOLUTE, Chain, Joint
from moro.errors import EngineError, InvalidValueError

ENGINE_ERRORS = (RuntimeError, ValueError)  # what Pinocchio (Boost.Python, eigenpy) raises

_ALIGNED = {
    (REVOLUTE, 0): pin.JointModelRX,
    (REVOLUTE, 1): pin.JointModelRY,
    (REVOLUTE, 2): pin.JointModelRZ,
    (PRISMATIC, 0): pin.JointModelPX,
    (PRISMATIC, 1): pin.JointModelPY,
    (PRISMATIC, 2): pin.JointModelPZ,
}


def _joint_model(joint: Joint):
    axis = np.asarray(joint.axis, dtype=float)
    for index in range(3):
        unit = np.zeros(3)
        unit[index] = 1.0
        if np.allclose(axis, unit, atol=1e-12):
            return _ALIGNED[(joint.kind, index)]()
    if joint.kind == REVOLUTE:
        return pin.JointModelRevoluteUnaligned(axis)
    return pin.JointModelPrismaticUnaligned(axis)


def _inertia(joint: Joint) -> pin.Inertia:
    """The Pinocchio inertia of the link ``joint`` carries; ``InvalidValueError`` if refused."""
    if joint.inertial is None:
        return pin.Inertia.Zero()
    inertial = joint.inertial
    try:
        return pin.Inertia(
            float(inertial.mass),
            np.asarray(inertial.com, float),
            np.asarray(inertial.inertia, float),
        )
    except ENGINE_ERRORS as error:
        raise InvalidValueError(
            f"inertial of joint {joint.name}",
            inertial,
            "a mass, centre of mass and inertia tensor Pinocchio accepts",
            f"Pinocchio refused the inertial of the link of joint {joint.name}: {error}",
        ) from error


def build_model(chain: Chain) -> tuple[pin.Model, dict[str, int]]:
    """The Pinocchio model of ``chain`` and the frame ids of its named frames.

    Raises
    ------
    InvalidValueError
        When Pinocchio refuses the inertial of a link (named in the message).
    EngineError
        When Pinocchio refuses a joint or a frame of the chain.
    """
    model = pin.Model()
    model.name = "moro"
    joint_ids = [0]
    try:
        for joint in chain.joints:
            joint_id = model.addJoint(
                joint_ids[-1],
                _joint_model(joint),
                pin.SE3(np.asarray(joint.placement, dtype=float)),
                joint.name,
                np.array([joint.effort]),
                np.array([joint.velocity]),
                np.array([joint.lower]),
                np.array([joint.upper]),
            )
            model.appendBodyToJoint(joint_id, _inertia(joint), pin.SE3.Identity())
            model.addJointFrame(joint_id)
            joint_ids.append(joint_id)
        frame_ids = {}
        for frame in chain.frames:
            placement = pin.SE3(np.asarray(frame.placement, dtype=float))
            frame_ids[frame.name] = model.addFrame(
                pin.Frame(frame.name, joint_ids[frame.parent], placement, pin.FrameType.OP_FRAME)
            )
        model.gravity = pin.Motion(np.asarray(chain.gravity, dtype=float), np.zeros(3))
        model.armature = np.array([float(joint.armature) for joint in chain.joints])
    except InvalidValueError:
        raise
    except ENGINE_ERRORS as error:
        raise EngineError(
            "chain", chain, "a chain Pinocchio accepts", f"Pinocchio refused the chain: {error}"
        ) from error
    return model, frame_ids
