"""``RobotVisualizer``: draw a :class:`~moro.Robot` at configurations, with any backend.

Configurations are mappings ``{symbol: value}`` (joint variables and, optionally, geometry
symbols such as link lengths) or joint vectors in ``robot.qs`` order; ``parameters`` fills in
the other symbols. Frames come from the numeric robot, in the world frame, metres.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from moro.visualization._scene import (
    checked_style,
    configuration_list,
    evaluate_configurations,
    evaluate_robot,
    frame_indices,
    split_values,
)

__all__ = ["RobotVisualizer"]

BACKENDS = ("matplotlib", "threejs", "meshcat")
_PICTURE_SUFFIXES = (".png", ".svg", ".pdf", ".jpg", ".jpeg")


def _backend_name(backend) -> str:
    name = backend.strip().lower() if isinstance(backend, str) else backend
    if name not in BACKENDS:
        raise ValueError(
            f"Unknown backend {backend!r}: expected 'matplotlib', 'threejs' or 'meshcat'"
        )
    return name


def _is_sequence_of_configurations(values) -> bool:
    """True for animation input (many configurations), False for one configuration."""
    if isinstance(values, Mapping):
        return False
    if isinstance(values, np.ndarray):
        return values.ndim == 2
    if not isinstance(values, (list, tuple)):
        return hasattr(values, "q") or hasattr(values, "qs") or np.ndim(values) == 2
    return len(values) > 0 and (isinstance(values[0], Mapping) or np.ndim(values[0]) > 0)


class RobotVisualizer:
    """Draws ``robot`` (kept as ``.robot``) with Matplotlib, three.js or meshcat.

    ``plot`` shows one configuration, ``animate`` a sequence, ``save`` writes a picture (PNG,
    SVG, PDF), an animated GIF or an HTML page to a file. The meshcat backend takes
    ``live=True`` for a viewer served on 127.0.0.1 (closed by :meth:`close`), and ``urdf=path``
    to draw a URDF file's meshes instead of primitives.
    """

    def __init__(self, robot):
        from moro.core import Robot

        if not isinstance(robot, Robot):
            raise TypeError(f"Expected a Robot instance, got {type(robot).__name__}")
        self.robot = robot
        self._live = None

    def __repr__(self) -> str:
        return f"RobotVisualizer({self.robot})"

    # ------------------------------------------------------------------ drawing
    def plot(self, num_vals, backend="matplotlib", *, parameters=None, **kwargs):
        """Draw one configuration.

        Returns ``(fig, ax)`` for ``"matplotlib"`` (``kwargs`` go to ``MatplotlibBackend.render``),
        an ``IPython.display.HTML`` page for ``"threejs"`` (``ThreeJSBackend.render``), and for
        ``"meshcat"`` a ``MeshcatPage`` (static, offline) or, with ``live=True``, the live viewer.
        """
        from moro.visualization._matplotlib import MatplotlibBackend
        from moro.visualization._threejs import ThreeJSBackend

        name = _backend_name(backend)
        if name == "meshcat":
            return self._meshcat(
                [split_values(self.robot, num_vals, parameters)], animated=False, **kwargs
            )
        scene = evaluate_robot(self.robot, num_vals, parameters=parameters)
        if name == "matplotlib":
            return MatplotlibBackend.render(scene, **kwargs)
        return ThreeJSBackend.render(scene, **kwargs)

    def animate(self, num_vals_list, backend="matplotlib", *, parameters=None, **kwargs):
        """Animate a sequence of configurations.

        ``num_vals_list``: mappings or vectors, a ``(N, dof)`` array, or a result object with a
        ``.q`` array (joint trajectories, simulations) or a ``.qs`` list (IK paths). Returns a
        ``FuncAnimation`` (matplotlib), an ``IPython.display.HTML`` page (threejs) or a meshcat
        page or live viewer playing a meshcat animation.
        """
        from moro.visualization._matplotlib import MatplotlibBackend
        from moro.visualization._threejs import ThreeJSBackend

        name = _backend_name(backend)
        configurations = configuration_list(self.robot, num_vals_list, parameters)
        if name == "meshcat":
            return self._meshcat(configurations, animated=True, **kwargs)
        scenes = evaluate_configurations(self.robot, configurations)
        if name == "matplotlib":
            return MatplotlibBackend.animate(scenes, **kwargs)
        return ThreeJSBackend.animate(scenes, **kwargs)

    def save(self, path, num_vals, backend=None, *, parameters=None, **kwargs) -> str:
        """Write a picture, animation or page of ``num_vals`` to ``path``; returns the path.

        The suffix chooses the output: ``.png``/``.svg``/``.pdf``/``.jpg`` a Matplotlib picture
        of one configuration (``dpi`` in ``kwargs``), ``.gif`` a Matplotlib animation,
        ``.html`` a three.js page (or a meshcat page with ``backend="meshcat"``). ``num_vals``
        is one configuration or, for ``.gif`` and ``.html``, a sequence (see :meth:`animate`).
        """
        import matplotlib.pyplot as plt

        target = Path(path)
        suffix = target.suffix.lower()
        animated = _is_sequence_of_configurations(num_vals)
        name = None if backend is None else _backend_name(backend)
        if suffix in _PICTURE_SUFFIXES + (".gif",):
            if name not in (None, "matplotlib"):
                raise ValueError(
                    f"a {suffix} file is drawn with Matplotlib, got backend={backend!r}"
                )
            if suffix == ".gif":
                from matplotlib.animation import PillowWriter

                interval = kwargs.get("interval", 100)
                animation = self.animate(
                    num_vals if animated else [num_vals], parameters=parameters, **kwargs
                )
                animation.save(target, writer=PillowWriter(fps=1000.0 / interval))
                plt.close(animation._fig)
                return str(target)
            if animated:
                raise ValueError(
                    f"a {suffix} picture shows one configuration; save a sequence as .gif or .html"
                )
            dpi = kwargs.pop("dpi", 100)
            fig, _ = self.plot(num_vals, "matplotlib", parameters=parameters, **kwargs)
            fig.savefig(target, dpi=dpi)
            plt.close(fig)
            return str(target)
        if suffix in (".html", ".htm"):
            name = name or "threejs"
            if name == "matplotlib":
                raise ValueError(
                    "an .html page is drawn with 'threejs' or 'meshcat', got backend='matplotlib'"
                )
            if kwargs.get("live"):
                raise ValueError("save() writes a static page; live=True is not accepted")
            draw = self.animate if animated else self.plot
            result = draw(num_vals, name, parameters=parameters, **kwargs)
            document = result.html if name == "meshcat" else result.data
            target.write_text(document, encoding="utf-8")
            return str(target)
        raise ValueError(
            f"path must end in one of {', '.join(_PICTURE_SUFFIXES + ('.gif', '.html'))}, got {str(path)!r}"
        )

    # ------------------------------------------------------------------ meshcat
    def _meshcat(
        self,
        configurations,
        *,
        animated: bool,
        live=False,
        style=None,
        urdf=None,
        package_dirs=None,
        width=800,
        height=600,
        interval=100,
        autoplay=True,
        repetitions=1,
        title="moro robot",
    ):
        from moro._model.parameters import checked_parameters
        from moro.visualization import _meshcat

        style = checked_style(style)
        keys = {frozenset(checked_parameters(values).items()) for _, values in configurations}
        if len(keys) > 1:
            raise ValueError(
                "a meshcat animation needs one set of geometry parameters for every configuration"
            )
        scenes = evaluate_configurations(self.robot, configurations)
        numeric = self.robot.numeric(configurations[0][1])
        frame_names = [numeric.frame_names[i] for i in frame_indices(numeric)]
        dimension = max(scene.dimension for scene in scenes)
        if live:
            if self._live is None or self._live.closed:
                self._live = _meshcat.LiveMeshcatViewer()
            self._live.clear()
            viewer = self._live.viewer
        else:
            viewer, window = _meshcat.recording_viewer()
        scene = _meshcat.build_scene(
            viewer,
            self.robot.joint_names,
            numeric,
            frame_names,
            dimension,
            style,
            urdf,
            package_dirs,
        )
        qs = [q for q, _ in configurations]
        if animated:
            scene.animate(qs, fps=1000.0 / interval, play=autoplay, repetitions=repetitions)
        else:
            scene.show(qs[0])
        if live:
            self._live.scene = scene
            return self._live
        return _meshcat.static_page(window.commands, width=width, height=height, title=title)

    def close(self) -> None:
        """Close the live meshcat viewer, if one was started."""
        if self._live is not None:
            self._live.close()
            self._live = None
