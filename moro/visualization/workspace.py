"""Scatter plot of a sampled :class:`~moro.workspace.Workspace` (points in metres, world frame)."""

from __future__ import annotations

import numpy as np

__all__ = ["plot_workspace"]

_PROJECTIONS = ("auto", "xy", "xz", "yz", "3d")
_AXES = {"x": 0, "y": 1, "z": 2}


def _auto_projection(points: np.ndarray) -> str:
    """``xy`` when the z span is zero (to floating tolerance), else ``xz``/``yz``, else ``3d``."""
    spans = np.ptp(points, axis=0)
    tolerance = 1e-9 * max(float(np.abs(points).max()), 1.0)
    for projection, axis in (("xy", 2), ("xz", 1), ("yz", 0)):
        if spans[axis] <= tolerance:
            return projection
    return "3d"


def plot_workspace(
    workspace, *, projection="auto", ax=None, figsize=(8, 6), marker_size=8, alpha=0.5
):
    """Scatter the workspace points on a 2-D projection or in 3-D; returns ``(fig, ax)``.

    ``projection``: ``"auto"``, ``"xy"``, ``"xz"``, ``"yz"`` or ``"3d"`` (case-insensitive).
    2-D projections have an equal aspect ratio, ``"3d"`` a cubic box. ``ax`` must match the
    projection (2-D or 3-D axes).
    """
    from moro.workspace import Workspace

    if not isinstance(workspace, Workspace):
        raise TypeError(
            f"workspace must be a Workspace (from sample_workspace), got {type(workspace).__name__}"
        )
    name = projection.lower() if isinstance(projection, str) else projection
    if name not in _PROJECTIONS:
        raise ValueError(
            f"projection must be one of {', '.join(map(repr, _PROJECTIONS))}, got {projection!r}"
        )
    if (
        isinstance(marker_size, bool)
        or not isinstance(marker_size, (int, float))
        or not marker_size > 0
    ):
        raise ValueError(f"marker_size must be a positive number, got {marker_size!r}")
    if isinstance(alpha, bool) or not isinstance(alpha, (int, float)) or not 0 <= alpha <= 1:
        raise ValueError(f"alpha must be a number in [0, 1], got {alpha!r}")
    points = workspace.points
    if name == "auto":
        name = _auto_projection(points)
    if ax is not None:
        is_3d = getattr(ax, "name", None) == "3d"
        if is_3d != (name == "3d"):
            kind = "3-D" if is_3d else "2-D"
            raise ValueError(
                f"ax is a {kind} Axes but projection {name!r} needs a {'3-D' if name == '3d' else '2-D'} one"
            )
        fig = ax.figure
    else:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=figsize)
        ax = fig.add_subplot(projection="3d") if name == "3d" else fig.add_subplot()
    if name == "3d":
        ax.scatter(points[:, 0], points[:, 1], points[:, 2], s=marker_size, alpha=alpha)
        center = (points.min(axis=0) + points.max(axis=0)) / 2
        half = max(float(np.ptp(points, axis=0).max()) / 2, 1e-3)
        ax.set_xlim(center[0] - half, center[0] + half)
        ax.set_ylim(center[1] - half, center[1] + half)
        ax.set_zlim(center[2] - half, center[2] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("X")
        ax.set_ylabel("Y")
        ax.set_zlabel("Z")
    else:
        first, second = _AXES[name[0]], _AXES[name[1]]
        ax.scatter(points[:, first], points[:, second], s=marker_size, alpha=alpha)
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(name[0].upper())
        ax.set_ylabel(name[1].upper())
    ax.set_title(f"Workspace ({workspace.samples} samples, {name})")
    return fig, ax
