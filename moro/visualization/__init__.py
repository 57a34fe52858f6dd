"""Drawing robots: Matplotlib figures, offline three.js pages and meshcat scenes.

``RobotVisualizer(robot).plot(values, backend=...)`` draws one configuration and ``animate``
a sequence; the backends draw :class:`SceneData` made by :func:`evaluate_robot` from the
numeric robot. Poses are in the world frame, z up, metres. Matplotlib, IPython and meshcat are
imported only when a backend is used.
"""

from moro.visualization._matplotlib import MatplotlibBackend
from moro.visualization._scene import FrameData, SceneData, VisualizationStyle, evaluate_robot
from moro.visualization._threejs import ThreeJSBackend
from moro.visualization.visualizer import RobotVisualizer
from moro.visualization.workspace import plot_workspace

__all__ = [  # the contract's order  # noqa: RUF022
    "RobotVisualizer",
    "MatplotlibBackend",
    "ThreeJSBackend",
    "evaluate_robot",
    "SceneData",
    "FrameData",
    "VisualizationStyle",
    "plot_workspace",
]
