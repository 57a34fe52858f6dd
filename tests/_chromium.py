"""Headless Chromium for the page tests: screenshots and the DOM after the scripts ran.

Chromium renders WebGL in software (SwiftShader) with ``--headless --no-sandbox --disable-gpu
--enable-unsafe-swiftshader``; networking features are off and every run gets a fresh profile.
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def chromium_binary() -> str | None:
    """The first Chromium-like browser on PATH, or None."""
    for name in CANDIDATES:
        path = shutil.which(name)
        if path:
            return path
    return None


def _run(page: Path, extra: list[str], timeout: float) -> subprocess.CompletedProcess:
    binary = chromium_binary()
    if binary is None:
        raise RuntimeError("no Chromium on PATH")
    with tempfile.TemporaryDirectory(prefix="moro-chromium-") as profile:
        command = [
            binary,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-unsafe-swiftshader",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--disable-extensions",
            "--hide-scrollbars",
            f"--user-data-dir={profile}",
            *extra,
            Path(page).resolve().as_uri(),
        ]
        return subprocess.run(command, capture_output=True, timeout=timeout, check=False)


def screenshot(
    page: Path,
    png: Path,
    width: int = 820,
    height: int = 680,
    *,
    wait_ms: int = 1500,
    timeout: float = 60,
) -> np.ndarray:
    """Render ``page`` from ``file://`` into ``png``; returns the RGB pixels ``(H, W, 3)`` uint8."""
    from PIL import Image

    png = Path(png)
    png.parent.mkdir(parents=True, exist_ok=True)
    if png.exists():
        png.unlink()
    result = _run(
        page,
        [
            f"--window-size={width},{height}",
            f"--virtual-time-budget={wait_ms}",
            f"--screenshot={png.resolve()}",
        ],
        timeout,
    )
    if not png.exists():
        raise RuntimeError(
            f"Chromium wrote no screenshot (exit {result.returncode}): {result.stderr[-2000:]!r}"
        )
    with Image.open(png) as image:
        return np.asarray(image.convert("RGB"))


def dump_dom(page: Path, *, wait_ms: int = 1500, timeout: float = 60) -> str:
    """The serialised DOM of ``page`` once its scripts have run."""
    result = _run(page, [f"--virtual-time-budget={wait_ms}", "--dump-dom"], timeout)
    return result.stdout.decode("utf-8", errors="replace")


def color_pixels(pixels: np.ndarray, color: str, tolerance: int = 12) -> np.ndarray:
    """Mask of the pixels within ``tolerance`` (per channel) of the hex ``color``."""
    rgb = np.array([int(color[i : i + 2], 16) for i in (1, 3, 5)])
    return np.abs(pixels.astype(int) - rgb).max(axis=-1) <= tolerance


NAMESPACE_URIS = {"http://www.w3.org/1999/xhtml", "http://www.w3.org/2000/svg"}


def remote_references(document: str) -> list[str]:
    """Network references in an HTML page: src/href/url()/import/fetch of http(s) or //host, and
    any other http(s) string than the XML namespace URIs."""
    import re

    found = re.findall(
        r"""(?:src|href|action)\s*=\s*["']?\s*(?:https?:)?//[^\s"'>]*""", document, re.IGNORECASE
    )
    found += re.findall(r"""url\(\s*["']?\s*(?:https?:)?//[^)]*""", document, re.IGNORECASE)
    found += re.findall(
        r"""(?:import|fetch)\s*\(?\s*["'](?:https?:)?//[^"']*""", document, re.IGNORECASE
    )
    found += sorted(set(re.findall(r"https?://[^\s\"'<>)]*", document)) - NAMESPACE_URIS)
    return found


# Shared by the page tests of every backend.
OUTPUT = Path(__file__).resolve().parents[1] / "test-output" / "visualization"
UR5_A = [0.3, -1.2, 1.5, -0.8, 1.2, 0.4]  # two UR5 configurations whose pictures must differ
UR5_B = [-1.4, -0.4, -1.0, 0.9, -0.6, 2.0]

needs_chromium = pytest.mark.skipif(
    chromium_binary() is None,
    reason="Chromium is not installed (apt-get install chromium): page rendering not checked",
)


@pytest.fixture(scope="module")
def output_folder() -> Path:
    """``test-output/visualization/``, created once per test module."""
    OUTPUT.mkdir(parents=True, exist_ok=True)
    return OUTPUT
