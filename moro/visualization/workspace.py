"""Scatter plot of a sampled :class:`~moro.workspace.Workspace` (points in metres, world frame)."""

from __future__ import annotations

from typing import Any

import numpy as np

from moro._model import checks
from moro._model.checks import choice, instance
from moro.errors import InvalidValueError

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


def _axes(ax: Any, projection: str, figsize: tuple[float, float]) -> tuple[Any, Any]:
    """``(fig, ax)``: the given axes when they match ``projection``, else new ones."""
    if ax is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=figsize)
        return fig, fig.add_subplot(projection="3d") if projection == "3d" else fig.add_subplot()
    is_3d = getattr(ax, "name", None) == "3d"
    if is_3d != (projection == "3d"):
        kind, needed = ("3-D" if is_3d else "2-D"), ("3-D" if projection == "3d" else "2-D")
        raise InvalidValueError(
            "ax",
            ax,
            f"a {needed} Axes",
            f"ax is a {kind} Axes but projection {projection!r} needs a {needed} one",
        )
    return ax.figure, ax


def _scatter_3d(ax: Any, points: np.ndarray, marker_size: float, alpha: float) -> None:
    """Points in a cubic box around their centre, axes labelled X, Y, Z."""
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


def _scatter_2d(
    ax: Any, points: np.ndarray, projection: str, marker_size: float, alpha: float
) -> None:
    """The two coordinates of ``projection`` (``"xz"``: x across, z up), equal aspect."""
    first, second = _AXES[projection[0]], _AXES[projection[1]]
    ax.scatter(points[:, first], points[:, second], s=marker_size, alpha=alpha)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(projection[0].upper())
    ax.set_ylabel(projection[1].upper())


def _checked_options(projection: Any, marker_size: Any, alpha: Any) -> str:
    """The projection's name (lower case), once ``marker_size > 0`` and ``0 <= alpha <= 1``."""
    name = choice(
        projection,
        "projection",
        _PROJECTIONS,
        wrong_type=InvalidValueError,
        message=f"projection must be one of {', '.join(map(repr, _PROJECTIONS))}, "
        f"got {projection!r}",
    )
    checks.positive_number(marker_size, "marker_size", wrong_type=InvalidValueError)
    if not 0 <= checks.real_number(alpha, "alpha", wrong_type=InvalidValueError) <= 1:
        raise InvalidValueError("alpha", alpha, "a number in [0, 1]")
    return name


def plot_workspace(
    workspace: Any,
    *,
    projection: str = "auto",
    ax: Any = None,
    figsize: tuple[float, float] = (8, 6),
    marker_size: float = 8,
    alpha: float = 0.5,
) -> tuple[Any, Any]:
    """Scatter the workspace points (world frame, m) on a 2-D projection or in 3-D.

    Parameters
    ----------
    workspace : moro.workspace.Workspace
        From :func:`moro.workspace.sample_workspace`.
    projection : str
        ``"auto"`` (the plane the points lie in, else 3-D), ``"xy"``, ``"xz"``, ``"yz"`` or
        ``"3d"``, case-insensitive. 2-D projections have an equal aspect ratio, ``"3d"`` a
        cubic box.
    ax : matplotlib.axes.Axes, optional
        Axes matching the projection (2-D or 3-D); a new figure of ``figsize`` when ``None``.
    figsize : tuple of float
        Size of a new figure, inches.
    marker_size : float
        Marker area, points^2, > 0.
    alpha : float
        Marker opacity in [0, 1].

    Returns
    -------
    tuple
        ``(fig, ax)``.

    Raises
    ------
    TypeError
        When ``workspace`` is not a ``Workspace``.
    ValueError
        For an unknown projection, axes of the other kind, or sizes out of range.
    """
    from moro.workspace import Workspace

    instance(
        workspace,
        "workspace",
        Workspace,
        f"workspace must be a Workspace (from sample_workspace), got {type(workspace).__name__}",
    )
    name = _checked_options(projection, marker_size, alpha)
    points = workspace.points
    if name == "auto":
        name = _auto_projection(points)
    fig, ax = _axes(ax, name, figsize)
    if name == "3d":
        _scatter_3d(ax, points, marker_size, alpha)
    else:
        _scatter_2d(ax, points, name, marker_size, alpha)
    ax.set_title(f"Workspace ({workspace.samples} samples, {name})")
    return fig, ax
