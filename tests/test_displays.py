"""Notebook displays: every public result object renders an HTML table with its key facts."""

from __future__ import annotations

import numpy as np

from moro import robots
from moro.dynamics import simulate
from moro.trajectory import joint_trajectory, pose_trajectory, position_trajectory
from moro.workspace import sample_workspace


def test_robot_shows_its_dh_table_with_types_and_convention():
    html = robots.panda()._repr_html_()
    assert "modified DH" in html and html.count("<tr>") == 1 + 7 and "revolute" in html
    assert "prismatic" in robots.stanford()._repr_html_()
    assert r"\begin{array}" in robots.puma560()._repr_latex_()


def test_numeric_robot_shows_joints_limits_and_masses():
    html = robots.puma560().numeric()._repr_html_()
    assert html.startswith("<table>") and html.count("<tr>") == 1 + 6
    assert "17.4" in html and "revolute" in html and "tool" in html
    assert "<td>-</td>" in robots.ur5().numeric()._repr_html_()  # no inertials given


def test_time_sampled_results_and_workspaces():
    t = np.linspace(0, 2, 11)
    shown = {
        "JointTrajectory": joint_trajectory([0, 0], [1, 2], t)._repr_html_(),
        "PositionTrajectory": position_trajectory([0, 0, 0], [1, 0, 0], t)._repr_html_(),
        "PoseTrajectory": pose_trajectory(np.eye(4), np.eye(4), t)._repr_html_(),
        "DynamicsSolution": simulate(robots.puma560(), (0, 0.05), np.zeros(6))._repr_html_(),
        "Workspace": sample_workspace(robots.planar_2r(), samples=20, seed=2)._repr_html_(),
    }
    for name, html in shown.items():
        assert f"<caption>{name}</caption>" in html
        assert "<td>samples</td>" in html
    assert "<td>2.0</td>" in shown["JointTrajectory"]  # duration
    assert "<td>success</td><td>True</td>" in shown["DynamicsSolution"]
    assert "<td>seed</td><td>2</td>" in shown["Workspace"]
