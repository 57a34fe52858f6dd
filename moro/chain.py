"""The engine-neutral chain: a serial robot as numbers only.

A :class:`Chain` lists its joints from the base outwards. Each :class:`Joint` is placed in the
frame of its parent joint (the world frame for the first one) by a 4x4 ``placement``; it then
rotates about, or slides along, its unit ``axis`` expressed in that placed frame. The link a
joint carries has an optional :class:`Inertial` in the joint frame. Named frames (the DH frames
{0..n} and the tool) hang on a joint (index 1..n) or on the world (index 0) with a fixed
placement. Units: metres, radians, kilograms; arrays are NumPy ``float64``.

DH rows become a chain with :func:`dh_chain`: standard DH row ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``
puts the joint first (``pre = I``, ``post = Rz(theta0) Tz(d0) Tx(a) Rx(alpha)``); modified DH
``Rx(alpha) Tx(a) Rz(theta) Tz(d)`` has ``pre = Rx(alpha) Tx(a)``, ``post = Rz(theta0) Tz(d0)``,
where ``theta0``/``d0`` are the constant parts (the joint offset for the joint's own entry).
Joint i is placed at ``post_{i-1} pre_i`` (``post_0`` is the base); frame {i} is ``post_i`` on
joint i; the tool is ``post_n tool`` on joint n.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from moro._model.dh_geometry import (
    ROTATION_X,
    ROTATION_Z,
    TRANSLATION_X,
    TRANSLATION_Z,
    Motion,
    row_motions,
    split_at_joint,
)
from moro.errors import InvalidValueError

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
MESH_KINDS = ("visual", "collision")  # what a mesh file on a link is for


@dataclass(frozen=True)
class Inertial:
    """Mass (kg), centre of mass (m) and inertia about the centre of mass (kg m^2), joint axes."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    def transformed(self, placement: np.ndarray) -> Inertial:
        """The same body seen from a frame in which the current frame sits at ``placement``.

        Parameters
        ----------
        placement : numpy.ndarray, shape (4, 4)
            The current frame's pose in the new frame.

        Returns
        -------
        Inertial
            Centre of mass and inertia (about the centre of mass) in the new frame's axes.
        """
        R, p = placement[:3, :3], placement[:3, 3]
        return Inertial(self.mass, R @ self.com + p, R @ self.inertia @ R.T)


@dataclass(frozen=True)
class Joint:
    """One actuated joint: its motion, placement in the parent joint frame, limits and link."""

    name: str
    kind: str
    placement: np.ndarray
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    lower: float = -np.inf
    upper: float = np.inf
    velocity: float = np.inf  # velocity limit, rad/s or m/s; inf: none
    effort: float = np.inf  # effort limit, N m or N; inf: none
    inertial: Inertial | None = None
    armature: float = 0.0  # reflected rotor inertia, kg m^2 (revolute) or kg (prismatic)
    viscous_friction: float = 0.0  # tau gains viscous_friction * qd: N m s/rad or N s/m
    coulomb_friction: float = 0.0  # tau gains coulomb_friction * sign(qd): N m or N


@dataclass(frozen=True)
class Frame:
    """A named frame fixed to joint ``parent`` (1-based; 0 is the world) at ``placement``."""

    name: str
    parent: int
    placement: np.ndarray


@dataclass(frozen=True)
class Mesh:
    """A mesh file fixed to joint ``parent`` (1-based; 0 is the world) at ``placement``.

    ``kind`` is ``"visual"`` or ``"collision"``; ``filename`` the mesh as a URDF writes it,
    ``path`` the file found for it (``None``: not found or not trusted, never read); ``scale``
    the factors along the mesh's axes.
    """

    kind: str
    filename: str
    path: str | None
    parent: int
    placement: np.ndarray
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class Chain:
    """A serial robot in numbers: joints base-to-tip, named frames, gravity (m/s^2, world),
    mesh files on the links."""

    joints: tuple[Joint, ...]
    frames: tuple[Frame, ...]
    tool_frame: str
    gravity: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -9.81]))
    has_inertials: bool = False
    meshes: tuple[Mesh, ...] = ()

    @property
    def dof(self) -> int:
        """Number of joints."""
        return len(self.joints)

    def frame(self, name: str) -> Frame:
        """The named frame (``KeyError`` for a name the chain lacks, as a mapping would).

        Parameters
        ----------
        name : str
            A name of :attr:`frames`.

        Returns
        -------
        Frame
        """
        for frame in self.frames:
            if frame.name == name:
                return frame
        raise KeyError(name)


def rot_x(angle: float) -> np.ndarray:
    """4x4 homogeneous rotation about x by ``angle`` (rad).

    Parameters
    ----------
    angle : float
        Rotation angle, rad.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
    """
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def rot_z(angle: float) -> np.ndarray:
    """4x4 homogeneous rotation about z by ``angle`` (rad).

    Parameters
    ----------
    angle : float
        Rotation angle, rad.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
    """
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def translation(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> np.ndarray:
    """4x4 homogeneous pure translation by ``(x, y, z)`` (m).

    Parameters
    ----------
    x, y, z : float
        Components of the translation, m.

    Returns
    -------
    numpy.ndarray, shape (4, 4)
    """
    H = np.eye(4)
    H[:3, 3] = (x, y, z)
    return H


@dataclass(frozen=True)
class NumericDHRow:
    """A DH row in numbers: ``a``, ``alpha``, the constant parts ``d0``/``theta0``, joint type."""

    a: float
    alpha: float
    d0: float
    theta0: float
    joint_type: str  # "r" or "p"


def motion_matrix(kind: str, value: float) -> np.ndarray:
    """4x4 homogeneous matrix of one elementary DH motion (the kinds of ``dh_geometry``).

    Parameters
    ----------
    kind : str
        ``"Rx"`` or ``"Rz"`` (rotation by ``value`` rad), ``"Tx"`` or ``"Tz"`` (translation by
        ``value`` m).
    value : float
        Angle (rad) or length (m).

    Returns
    -------
    numpy.ndarray, shape (4, 4)

    Raises
    ------
    InvalidValueError
        For another ``kind``.
    """
    if kind == ROTATION_X:
        return rot_x(value)
    if kind == ROTATION_Z:
        return rot_z(value)
    if kind == TRANSLATION_X:
        return translation(x=value)
    if kind == TRANSLATION_Z:
        return translation(z=value)
    raise InvalidValueError("kind", kind, "one of 'Rx', 'Rz', 'Tx', 'Tz'")


def _composed(motions: tuple[Motion, ...]) -> np.ndarray:
    """The product, left to right, of the matrices of ``motions`` (identity when empty)."""
    H = np.eye(4)
    for motion in motions:
        H = H @ motion_matrix(motion.kind, motion.value)
    return H


def row_pre_post(row: NumericDHRow, convention: str) -> tuple[np.ndarray, np.ndarray]:
    """Constant 4x4 transforms before and after the joint motion of one row.

    Parameters
    ----------
    row : NumericDHRow
        The row, with the constant parts ``d0``/``theta0`` of its ``d``/``theta``.
    convention : str
        ``"standard"`` or ``"modified"``.

    Returns
    -------
    pre, post : numpy.ndarray, shape (4, 4)
        ``T_i^{i-1} = pre @ joint_motion(q) @ post`` with ``q`` the joint variable's part of the
        row: standard DH ``pre = I``, ``post = Rz(theta0) Tz(d0) Tx(a) Rx(alpha)``; modified DH
        ``pre = Rx(alpha) Tx(a)``, ``post = Rz(theta0) Tz(d0)``.
    """
    motions = row_motions(row.a, row.alpha, row.d0, row.theta0, row.joint_type, convention)
    before_joint, from_joint = split_at_joint(motions)
    return _composed(before_joint), _composed(from_joint)


def dh_chain(
    rows: list[NumericDHRow],
    convention: str,
    *,
    base: np.ndarray,
    tool: np.ndarray,
    names: list[str],
    limits: list[tuple[float, float]],
    inertials: list[Inertial] | None,
    gravity: np.ndarray,
    joint_coefficients: list[tuple[float, float, float]] | None = None,
    velocity_limits: list[float] | None = None,
    effort_limits: list[float] | None = None,
    meshes: list[Mesh] | None = None,
) -> Chain:
    """The chain of numeric DH rows, base to tip; inertials are given in the DH link frames {i}.

    Parameters
    ----------
    rows : list of NumericDHRow
        The DH rows, joint 1 first.
    convention : str
        ``"standard"`` or ``"modified"``.
    base, tool : numpy.ndarray, shape (4, 4)
        Frame {0} in the world and the tool in frame {n}.
    names : list of str
        Joint names, one per row.
    limits : list of (float, float)
        Lower and upper joint limits (rad or m), infinite for continuous joints.
    inertials : list of Inertial or None
        Per link, in DH frame {i}; ``None`` for a chain without dynamics.
    gravity : numpy.ndarray, shape (3,)
        Gravitational acceleration in the world frame, m/s^2.
    joint_coefficients : list of (float, float, float), optional
        Per joint ``(armature, viscous_friction, coulomb_friction)`` (the :class:`Joint`
        fields); zeros by default.
    velocity_limits, effort_limits : list of float, optional
        Per joint, rad/s or m/s and N m or N; ``inf`` (the default) for none.
    meshes : list of Mesh, optional
        Given in the DH frames: ``parent`` 0 with its ``placement`` in frame {0} (the base),
        ``parent`` k in frame {k}; the chain holds them on the world and the joints.

    Returns
    -------
    Chain
        Joints ``names``, frames ``frame0``..``frame{n}`` and ``tool`` (the tool frame).
    """
    n = len(rows)
    per_joint = zip(
        joint_coefficients or [(0.0, 0.0, 0.0)] * n,
        velocity_limits or [np.inf] * n,
        effort_limits or [np.inf] * n,
    )
    joints, frames = _dh_joints(rows, convention, base, names, limits, inertials, per_joint)
    frames.append(Frame("tool", n, frames[-1].placement @ tool))
    dh_frames = [frame.placement for frame in frames[:-1]]  # {k} on its joint (or the world)
    on_joints = (replace(m, placement=dh_frames[m.parent] @ m.placement) for m in meshes or ())
    gravity = np.asarray(gravity, dtype=float)
    return Chain(joints, tuple(frames), "tool", gravity, inertials is not None, tuple(on_joints))


def _dh_joints(rows, convention, base, names, limits, inertials, per_joint):
    """The joints of ``dh_chain`` and the frames ``frame0``..``frame{n}``, each joint with its
    ``((armature, viscous, coulomb), velocity, effort)`` of ``per_joint``."""
    joints, frames = [], [Frame("frame0", 0, base)]
    previous_post = base
    for i, (row, ((armature, viscous, coulomb), velocity, effort)) in enumerate(
        zip(rows, per_joint)
    ):
        pre, post = row_pre_post(row, convention)
        inertial = inertials[i].transformed(post) if inertials is not None else None
        kind = REVOLUTE if row.joint_type == "r" else PRISMATIC
        (lower, upper), placement = limits[i], previous_post @ pre
        joint = Joint(
            names[i], kind, placement, lower=lower, upper=upper, velocity=velocity, effort=effort,
            inertial=inertial, armature=armature, viscous_friction=viscous,
            coulomb_friction=coulomb,
        )  # fmt: skip
        joints.append(joint)
        frames.append(Frame(f"frame{i + 1}", i + 1, post))
        previous_post = post
    return tuple(joints), frames
