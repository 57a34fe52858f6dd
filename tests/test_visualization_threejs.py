"""three.js backend: the offline page, its embedded scene, and what headless Chromium renders.

Screenshots go to ``test-output/visualization/``. The link colour check counts pixels of the
exact link colour (links are unlit, so they keep it); the configuration check compares the link
pixels of two configurations. Chromium tests skip only when no Chromium is installed.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from _chromium import (  # noqa: F401 (output_folder is a fixture)
    OUTPUT,
    UR5_A,
    UR5_B,
    color_pixels,
    dump_dom,
    needs_chromium,
    output_folder,
    remote_references,
    screenshot,
)
from IPython.display import HTML

import moro.robots
from moro.visualization import RobotVisualizer, ThreeJSBackend, VisualizationStyle, evaluate_robot
from moro.visualization._scene import SceneData

VENDOR = Path(moro.visualization.__file__).parent / "vendor"
pytestmark = pytest.mark.usefixtures("output_folder")  # screenshots are written there


def uid_of(document: str) -> str:
    return re.search(r'id="moro-([0-9a-f]+)"', document).group(1)


def embedded_data(document: str) -> dict:
    uid = uid_of(document)
    text = re.search(
        rf'<script type="application/json" id="moro-{uid}-data">(.*?)</script>', document, re.DOTALL
    ).group(1)
    return json.loads(text)


def assert_offline(document: str) -> None:
    assert remote_references(document) == []


def save(name: str, document: str) -> Path:
    path = OUTPUT / f"{name}.html"
    path.write_text(document, encoding="utf-8")
    return path


def test_vendored_three_js_and_licence():
    licence = (VENDOR / "LICENSE").read_text(encoding="utf-8")
    assert "The MIT License" in licence and "three.js authors" in licence
    bundle = (VENDOR / "three.viewer.min.js").read_text(encoding="utf-8")
    assert 200_000 < len(bundle) < 1_300_000
    assert "SPDX-License-Identifier: MIT" in bundle and "var MoroThree=" in bundle
    assert_offline(bundle)


def test_page_is_self_contained_html():
    viz = RobotVisualizer(moro.robots.planar_2r())
    output = viz.plot([0.4, 0.3], backend="threejs")
    assert isinstance(output, HTML)
    document = output.data
    assert (
        "<html" in document
        and (VENDOR / "three.viewer.min.js").read_text(encoding="utf-8") in document
    )
    assert_offline(document)
    for name in ("front", "top", "isometric", "reset", "camera"):
        assert f'id="moro-{uid_of(document)}-{name}"' in document
    assert '<option value="orthographic" selected>' in document and "Perspective" in document


def test_ids_are_fresh_per_output():
    viz = RobotVisualizer(moro.robots.planar_2r())
    first, second = (viz.plot([0, 0], backend="threejs").data for _ in range(2))
    assert uid_of(first) != uid_of(second)
    uid = uid_of(first)
    assert all(uid in ident for ident in re.findall(r'\bid="([^"]+)"', first))
    assert 'window["moroViewer_" + uid]' in first and f'"{uid}");' in first


def test_embedded_scene_and_style():
    robot = moro.robots.ur5()
    style = VisualizationStyle(link_color="#123456", show_grid=False, frame_scale=0.3)
    document = ThreeJSBackend.render(
        evaluate_robot(robot, UR5_A), width=640, height=480, style=style
    ).data
    data = embedded_data(document)
    scene = evaluate_robot(robot, UR5_A)
    (shown,) = data["scenes"]
    np.testing.assert_allclose(shown["joints"], np.array(scene.joints), atol=1e-12)
    for frame, expected in zip(shown["frames"], scene.frames):
        np.testing.assert_allclose(
            np.column_stack([frame["x"], frame["y"], frame["z"], frame["origin"]]),
            expected.T[:3],
            atol=1e-12,
        )
    assert data["dimension"] == pytest.approx(scene.dimension)
    assert (data["width"], data["height"]) == (640, 480)
    assert data["style"]["link_color"] == "#123456" and data["style"]["show_grid"] is False
    assert data["style"]["frame_scale"] == 0.3 and data["style"]["joint_size"] == pytest.approx(0.1)
    assert "-slider" not in document and "-play" not in document


def test_animation_page_data():
    robot = moro.robots.planar_2r()
    qs = np.column_stack([np.linspace(0, 1, 9), np.linspace(0, -1, 9)])
    document = (
        RobotVisualizer(robot)
        .animate(qs, backend="threejs", style=VisualizationStyle(show_trajectory=True))
        .data
    )
    data = embedded_data(document)
    assert len(data["scenes"]) == 9
    tips = [evaluate_robot(robot, q).joints[-1] for q in qs]
    np.testing.assert_allclose(data["trajectory"], tips, atol=1e-12)
    assert re.search(r'type="range" id="moro-[0-9a-f]+-slider" min="0" max="8"', document)
    assert data["style"]["show_trajectory"] is True and data["autoplay"] is True


def test_backend_errors():
    scene = evaluate_robot(moro.robots.planar_2r(), [0, 0])
    with pytest.raises(ValueError, match="at least one scene"):
        ThreeJSBackend.animate([])
    other = SceneData(scene.joints[:2], scene.frames[:2], scene.dimension)
    with pytest.raises(ValueError, match="topology"):
        ThreeJSBackend.animate([scene, other])
    with pytest.raises(TypeError):
        ThreeJSBackend.render(scene, colour="red")
    with pytest.raises(ValueError, match="width"):
        ThreeJSBackend.render(scene, width=0)
    with pytest.raises(TypeError, match="SceneData"):
        ThreeJSBackend.render({"joints": []})


# ---------------------------------------------------------------------------- in Chromium
def link_mask(pixels: np.ndarray) -> np.ndarray:
    return color_pixels(pixels, VisualizationStyle().link_color, tolerance=12)


@needs_chromium
@pytest.mark.parametrize(
    "name, robot, config_a, config_b",
    [
        ("planar_2r", moro.robots.planar_2r(), [0.4, 0.9], [2.2, -1.7]),
        ("ur5", moro.robots.ur5(), UR5_A, UR5_B),
    ],
)
def test_screenshots_show_the_links_and_follow_the_configuration(name, robot, config_a, config_b):
    viz = RobotVisualizer(robot)
    masks = []
    for label, q in (("a", config_a), ("b", config_b)):
        page = Path(viz.save(OUTPUT / f"threejs_{name}_{label}.html", q))
        pixels = screenshot(page, OUTPUT / f"threejs_{name}_{label}.png")
        mask = link_mask(pixels)
        assert 800 < mask.sum() < 0.2 * mask.size, f"{mask.sum()} link-coloured pixels in {page}"
        masks.append(mask)
    changed = np.logical_xor(*masks).sum()
    assert changed > 0.5 * max(m.sum() for m in masks)


# Clicks every control of every viewer on the page, then reports each viewer's state as JSON.
DRIVE_CONTROLS = """<script>
window.addEventListener("load", function () {
  var report = {};
  document.querySelectorAll(".moro-viewer").forEach(function (root) {
    var element = function (name) { return document.getElementById(root.id + "-" + name); };
    var api = window["moroViewer_" + root.id.slice(5)], seen = {};
    try {
      ["front", "top", "isometric"].forEach(function (name) { element(name).click(); });
      element("camera").value = "perspective";
      element("camera").dispatchEvent(new Event("change"));
      seen.switched = api.state().camera;
      element("reset").click();
      seen.reset = api.state().camera;
      if (element("slider")) {
        element("slider").value = "2";
        element("slider").dispatchEvent(new Event("input"));
        seen.frame = api.state().frame;
        element("play").click();
        seen.playing = api.state().playing;
        seen.button = element("play").textContent;
      }
      seen.error = null;
    } catch (error) { seen.error = String(error); }
    report[root.id] = seen;
  });
  var out = document.createElement("pre");
  out.id = "test-report";
  out.textContent = JSON.stringify(report);
  document.body.appendChild(out);
});
</script>"""


@needs_chromium
def test_animation_and_two_viewers_run_in_one_page():
    viz = RobotVisualizer(moro.robots.planar_2r())
    animation = viz.animate(
        [[0, 0], [0.5, 0.2], [1.0, 0.4], [1.5, 0.6]], backend="threejs", autoplay=False
    ).data
    still = viz.plot([0.3, 0.3], backend="threejs", width=400, height=300).data
    page = save(
        "threejs_two_viewers", animation + still + DRIVE_CONTROLS
    )  # as a notebook shows two outputs
    dom = dump_dom(page)
    assert dom.count('data-status="ready"') == 2, re.findall(r'data-status="[^"]*"', dom)
    assert "<pre>moro viewer:" not in dom
    assert re.search(rf'id="moro-{uid_of(animation)}-slider" min="0" max="3"', dom)
    assert dom.count("<canvas") == 2
    for label in ("Front", "Top", "Isometric", "Reset"):
        assert dom.count(f">{label}</button>") == 2
    report = json.loads(
        re.search(r'<pre id="test-report">(.*?)</pre>', dom, re.DOTALL)
        .group(1)
        .replace("&quot;", '"')
    )
    animated, static = report[f"moro-{uid_of(animation)}"], report[f"moro-{uid_of(still)}"]
    assert static == {"switched": "perspective", "reset": "orthographic", "error": None}
    assert animated == {
        "switched": "perspective",
        "reset": "orthographic",
        "frame": 2,
        "playing": True,
        "button": "Pause",
        "error": None,
    }
