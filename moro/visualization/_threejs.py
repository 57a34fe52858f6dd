"""three.js backend: one self-contained HTML document per scene or animation.

The page inlines the vendored three.js (``vendor/three.viewer.min.js``, MIT) and the viewer
script, and embeds the scene as JSON, so it works from ``file://`` without network. The viewer
is z-up, with orbit controls, Front / Top / Isometric views, a Reset button, an orthographic
(default) or perspective camera, a grid on the XY plane, and for animations Play/Pause and a
frame slider. Every element id and script-level name carries a fresh random id.
"""

from __future__ import annotations

import html
import json
import secrets
from collections.abc import Iterable
from functools import cache
from importlib import resources
from typing import Any

import numpy as np

from moro._model import checks
from moro._model.checks import choice, instance
from moro.errors import InvalidValueError
from moro.visualization._scene import (
    SceneData,
    VisualizationStyle,
    check_topology,
    checked_style,
    end_effector_path,
)

__all__ = ["ThreeJSBackend", "page"]

_LIBRARY_GLOBAL = "__moroThree_r187"


@cache
def _asset(name: str) -> str:
    return resources.files("moro.visualization").joinpath(name).read_text(encoding="utf-8")


def _library_script() -> str:
    """The vendored three.js, defined once per page even when several viewers share it."""
    bundle = _asset("vendor/three.viewer.min.js")
    return (
        f"if (!window.{_LIBRARY_GLOBAL}) {{ window.{_LIBRARY_GLOBAL} = (function () {{\n"
        f"{bundle}\nreturn MoroThree; }})(); }}"
    )


def _frame_json(frame) -> dict:
    T = frame.T
    return {
        "origin": T[:3, 3].tolist(),
        "x": T[:3, 0].tolist(),
        "y": T[:3, 1].tolist(),
        "z": T[:3, 2].tolist(),
    }


def _scene_data(scenes, style, width, height, interval, autoplay, camera, animated) -> dict:
    dimension = max(s.dimension for s in scenes)
    frame_scale, joint_size, base_size = style.resolved(dimension)
    points = np.array([p for s in scenes for p in s.joints], dtype=float).reshape(-1, 3)
    low, high = points.min(axis=0), points.max(axis=0)
    center = (low + high) / 2
    radius = float(np.linalg.norm(points - center, axis=1).max()) + frame_scale
    return {
        "width": int(width),
        "height": int(height),
        "dimension": float(dimension),
        "center": center.tolist(),
        "radius": 1.15 * max(radius, 0.1),
        "camera": camera,
        "interval": float(interval),
        "autoplay": bool(autoplay),
        "style": {
            "show_frames": bool(style.show_frames),
            "show_links": bool(style.show_links),
            "show_joints": bool(style.show_joints),
            "show_base": bool(style.show_base),
            "show_grid": bool(style.show_grid),
            "link_color": style.link_color,
            "joint_color": style.joint_color,
            "base_color": style.base_color,
            "frame_scale": frame_scale,
            "joint_size": joint_size,
            "base_size": base_size,
            "link_linewidth": float(style.link_linewidth),
            "show_trajectory": bool(style.show_trajectory),
            "trajectory_color": style.trajectory_color,
            "trajectory_linewidth": float(style.trajectory_linewidth),
            "trajectory_mode": style.trajectory_mode,
        },
        "scenes": [
            {
                "joints": [np.asarray(p, float).tolist() for p in s.joints],
                "frames": [_frame_json(f) for f in s.frames],
            }
            for s in scenes
        ],
        "trajectory": end_effector_path(scenes).tolist() if animated else [],
    }


def _toolbar(ident: str, camera: str) -> str:
    """The view buttons and the camera selector, ``camera`` selected."""
    selected = {
        kind: " selected" if kind == camera else "" for kind in ("orthographic", "perspective")
    }
    return (
        f'<button type="button" id="{ident}-front">Front</button>'
        f'<button type="button" id="{ident}-top">Top</button>'
        f'<button type="button" id="{ident}-isometric">Isometric</button>'
        f'<button type="button" id="{ident}-reset">Reset</button>'
        f'<select id="{ident}-camera" title="camera">'
        f'<option value="orthographic"{selected["orthographic"]}>Orthographic</option>'
        f'<option value="perspective"{selected["perspective"]}>Perspective</option></select>'
    )


def _player(ident: str, count: int, width: int) -> str:
    """Play/Pause, a slider over the ``count`` frames and a ``k / count`` label."""
    return (
        f'<div class="moro-player"><button type="button" id="{ident}-play">Play</button>'
        f'<input type="range" id="{ident}-slider" min="0" max="{count - 1}" step="1" '
        f'value="0" style="width:{max(width - 160, 60)}px">'
        f'<span id="{ident}-label">1 / {count}</span></div>'
    )


def _document(uid: str, data: dict, title: str, animated: bool) -> str:
    """The page of the scene ``data``: toolbar, canvas, player (``animated``), scripts, data."""
    ident, width, height = f"moro-{uid}", data["width"], data["height"]
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    player = _player(ident, len(data["scenes"]), width) if animated else ""
    viewer = (
        f"(function (THREE, uid) {{\n{_asset('threejs_viewer.js')}\n}})"
        f'(window.{_LIBRARY_GLOBAL}, "{uid}");'
    )
    box = f"width:{width}px;font:13px sans-serif"
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title></head>
<body style="margin:0">
<div id="{ident}" class="moro-viewer" data-status="loading" style="{box}">
<div class="moro-toolbar" style="padding:4px 0">{_toolbar(ident, data["camera"])}</div>
<div id="{ident}-canvas" style="width:{width}px;height:{height}px"></div>
{player}
</div>
<script>{_library_script()}</script>
<script type="application/json" id="{ident}-data">{payload}</script>
<script>{viewer}</script>
</body></html>
"""


def page(
    scenes: list[SceneData],
    *,
    animated: bool,
    width: int = 800,
    height: int = 600,
    style: VisualizationStyle | None = None,
    interval: float = 100,
    autoplay: bool = True,
    camera: str = "orthographic",
    title: str = "moro robot",
) -> str:
    """The HTML document showing ``scenes``: a still (one scene) or an animation with a player."""
    for scene in scenes:
        instance(scene, "scene_data", SceneData)
    check_topology(scenes)
    style = checked_style(style)
    width = checks.integer(width, "width", minimum=16, maximum=8192, wrong_type=InvalidValueError)
    height = checks.integer(
        height, "height", minimum=16, maximum=8192, wrong_type=InvalidValueError
    )
    camera = choice(
        camera,
        "camera",
        ("orthographic", "perspective"),
        wrong_type=InvalidValueError,
        message=f"camera must be 'orthographic' or 'perspective', got {camera!r}",
    )
    checks.positive_number(interval, "interval", wrong_type=InvalidValueError)
    if not animated and len(scenes) != 1:
        raise InvalidValueError(
            "scene_data",
            scenes,
            "one scene",
            f"a still page shows exactly one scene, got {len(scenes)}",
        )
    data = _scene_data(scenes, style, width, height, interval, autoplay, camera, animated)
    return _document(secrets.token_hex(6), data, title, animated)


def _html(document: str) -> Any:
    from IPython.display import HTML

    return HTML(document)


class ThreeJSBackend:
    """Static methods returning ``IPython.display.HTML`` pages (see the module docstring)."""

    @staticmethod
    def render(
        scene_data: SceneData,
        width: int = 800,
        height: int = 600,
        style: VisualizationStyle | None = None,
        **options: Any,
    ) -> Any:
        """A page showing one scene (world frame, z up, metres), ``width`` x ``height`` px.

        Parameters
        ----------
        scene_data : SceneData
            The scene, from :func:`evaluate_robot`.
        width, height : int
            Canvas size in pixels, 16..8192.
        style : VisualizationStyle, optional
            Drawing options (the default style when ``None``).
        **options
            ``camera`` (``"orthographic"`` or ``"perspective"``), ``title``.

        Returns
        -------
        IPython.display.HTML
            The self-contained page (``.data`` is the HTML text).

        Raises
        ------
        TypeError
            For a ``scene_data`` that is not a ``SceneData``, or an unknown option.
        ValueError
            For a size, camera or style out of range.
        """
        return _html(
            page([scene_data], animated=False, width=width, height=height, style=style, **options)
        )

    @staticmethod
    def animate(
        scene_data_list: Iterable[SceneData],
        width: int = 800,
        height: int = 600,
        style: VisualizationStyle | None = None,
        **options: Any,
    ) -> Any:
        """A page animating the scenes (world frame, metres) with Play/Pause and a slider.

        Parameters
        ----------
        scene_data_list : iterable of SceneData
            The frames of the animation, all of one topology (joints and frames counts).
        width, height : int
            Canvas size in pixels, 16..8192.
        style : VisualizationStyle, optional
            Drawing options; ``show_trajectory`` adds the end-effector path.
        **options
            ``interval`` (ms between frames, 100), ``autoplay`` (True), ``camera``, ``title``.

        Returns
        -------
        IPython.display.HTML

        Raises
        ------
        TypeError
            For an entry that is not a ``SceneData``, or an unknown option.
        ValueError
            For no scenes, scenes of different topologies, or options out of range.
        """
        return _html(
            page(
                list(scene_data_list),
                animated=True,
                width=width,
                height=height,
                style=style,
                **options,
            )
        )
