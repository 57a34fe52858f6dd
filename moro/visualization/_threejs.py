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
from functools import cache
from importlib import resources

import numpy as np

from moro.visualization._scene import SceneData, check_topology, checked_style, end_effector_path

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


def _check_size(value, name: str) -> int:
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, np.integer))
        or not 16 <= value <= 8192
    ):
        raise ValueError(f"{name} must be an integer number of pixels in 16..8192, got {value!r}")
    return int(value)


def page(
    scenes: list[SceneData],
    *,
    animated: bool,
    width=800,
    height=600,
    style=None,
    interval=100,
    autoplay=True,
    camera="orthographic",
    title="moro robot",
) -> str:
    """The HTML document showing ``scenes``: a still (one scene) or an animation with a player."""
    for scene in scenes:
        if not isinstance(scene, SceneData):
            raise TypeError(f"scene_data must be a SceneData, got {type(scene).__name__}")
    check_topology(scenes)
    style = checked_style(style)
    width, height = _check_size(width, "width"), _check_size(height, "height")
    if camera not in ("orthographic", "perspective"):
        raise ValueError(f"camera must be 'orthographic' or 'perspective', got {camera!r}")
    if isinstance(interval, bool) or not isinstance(interval, (int, float)) or not interval > 0:
        raise ValueError(f"interval must be a positive number of milliseconds, got {interval!r}")
    uid = secrets.token_hex(6)
    if not animated and len(scenes) != 1:
        raise ValueError(f"a still page shows exactly one scene, got {len(scenes)}")
    data = _scene_data(scenes, style, width, height, interval, autoplay, camera, animated)
    payload = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    ident = f"moro-{uid}"
    selected = {
        kind: " selected" if kind == camera else "" for kind in ("orthographic", "perspective")
    }
    controls = (
        f'<button type="button" id="{ident}-front">Front</button>'
        f'<button type="button" id="{ident}-top">Top</button>'
        f'<button type="button" id="{ident}-isometric">Isometric</button>'
        f'<button type="button" id="{ident}-reset">Reset</button>'
        f'<select id="{ident}-camera" title="camera">'
        f'<option value="orthographic"{selected["orthographic"]}>Orthographic</option>'
        f'<option value="perspective"{selected["perspective"]}>Perspective</option></select>'
    )
    player = ""
    if animated:
        player = (
            f'<div class="moro-player"><button type="button" id="{ident}-play">Play</button>'
            f'<input type="range" id="{ident}-slider" min="0" max="{len(scenes) - 1}" step="1" value="0" '
            f'style="width:{max(width - 160, 60)}px">'
            f'<span id="{ident}-label">1 / {len(scenes)}</span></div>'
        )
    viewer = f'(function (THREE, uid) {{\n{_asset("threejs_viewer.js")}\n}})(window.{_LIBRARY_GLOBAL}, "{uid}");'
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title></head>
<body style="margin:0">
<div id="{ident}" class="moro-viewer" data-status="loading" style="width:{width}px;font:13px sans-serif">
<div class="moro-toolbar" style="padding:4px 0">{controls}</div>
<div id="{ident}-canvas" style="width:{width}px;height:{height}px"></div>
{player}
</div>
<script>{_library_script()}</script>
<script type="application/json" id="{ident}-data">{payload}</script>
<script>{viewer}</script>
</body></html>
"""


def _html(document: str):
    from IPython.display import HTML

    return HTML(document)


class ThreeJSBackend:
    """Static methods returning ``IPython.display.HTML`` pages (see the module docstring)."""

    @staticmethod
    def render(scene_data: SceneData, width=800, height=600, style=None, **options):
        """A page showing one scene; ``options``: ``camera`` (``"orthographic"``), ``title``."""
        return _html(
            page([scene_data], animated=False, width=width, height=height, style=style, **options)
        )

    @staticmethod
    def animate(scene_data_list, width=800, height=600, style=None, **options):
        """A page animating the scenes with Play/Pause and a slider ``0..N-1``.

        ``options``: ``interval`` (ms between frames, 100), ``autoplay`` (True), ``camera``, ``title``.
        """
        scenes = list(scene_data_list)
        if not scenes:
            raise ValueError("scene_data_list must hold at least one scene, got an empty list")
        return _html(
            page(scenes, animated=True, width=width, height=height, style=style, **options)
        )
