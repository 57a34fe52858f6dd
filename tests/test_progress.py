"""Progress bars: shown on standard error only with ``progress=True``, ending at total/total."""

from __future__ import annotations

import io
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from moro import robots
from moro._display.progress import ProgressBar
from moro.workspace import sample_workspace


def test_bar_counts_to_the_total_and_ends_the_line():
    stream = io.StringIO()
    with ProgressBar(4, "work", True, stream) as bar:
        for _ in range(4):
            bar.update()
    text = stream.getvalue()
    assert text.endswith("\n")
    assert "work [" in text and "4/4" in text.splitlines()[-1].split("\r")[-1]
    assert "#" * ProgressBar.WIDTH in text


def test_disabled_bar_writes_nothing():
    stream = io.StringIO()
    with ProgressBar(4, "work", False, stream) as bar:
        bar.update(4)
    assert stream.getvalue() == ""


def test_progress_must_be_a_bool():
    with pytest.raises(TypeError, match="progress must be True or False"):
        ProgressBar(3, "work", "yes")


def test_sample_workspace_progress(capsys):
    quiet = sample_workspace(robots.planar_2r(), samples=25_000, seed=3)
    assert capsys.readouterr().err == ""
    shown = sample_workspace(robots.planar_2r(), samples=25_000, seed=3, progress=True)
    err = capsys.readouterr().err
    assert "sampling 25000 configurations" in err and "3/3" in err
    assert (shown.points == quiet.points).all()


def test_symbolic_dynamics_progress_counts_links_rows_and_gravity(capsys):
    robot = robots.puma560()
    model = robot.dynamic_model(progress=True)
    err = capsys.readouterr().err
    assert "dynamic model of Robot RRRRRR" in err and "13/13" in err
    assert model == robots.puma560().dynamic_model()
    robot.inertia_matrix(progress=True)  # cached: the bar completes at once
    assert "inertia matrix of Robot RRRRRR" in capsys.readouterr().err


def test_sample_workspace_progress_on_a_process_pool(capsys):
    """One step per chunk: 4 chunks per worker of a 2-worker pool."""
    serial = sample_workspace(robots.planar_2r(), samples=25_000, seed=3)
    with ProcessPoolExecutor(max_workers=2) as pool:
        shown = sample_workspace(
            robots.planar_2r(), samples=25_000, seed=3, executor=pool, progress=True
        )
    err = capsys.readouterr().err
    assert "sampling 25000 configurations" in err and "8/8" in err
    assert np.array_equal(shown.points, serial.points)
