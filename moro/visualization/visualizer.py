"""``RobotVisualizer``: draw a :class:`~moro.Robot` at configurations, with any backend.

Configurations are mappings ``{symbol: value}`` (joint variables and, optionally, geometry
symbols such as link lengths) or joint vectors in ``robot.qs`` order; ``parameters`` fills in
the other symbols. Frames come from the numeric robot, in the world frame, metres.
"""

from __future__ import annotations

import io
import os
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from moro._io.files import write_atomically
from moro._model.checks import choice, instance
from moro.errors import InvalidValueError
from moro.visualization._scene import (
    configuration_list,
    evaluate_configurations,
    evaluate_robot,
    split_values,
)

__all__ = ["RobotVisualizer"]

BACKENDS = ("matplotlib", "threejs", "meshcat")
_PICTURE_SUFFIXES = (".png", ".svg", ".pdf", ".jpg", ".jpeg")
_SUFFIXES = (*_PICTURE_SUFFIXES, ".gif", ".html")


def _backend_name(backend: Any) -> str:
    return choice(
        backend,
        "backend",
        BACKENDS,
        wrong_type=InvalidValueError,
        message=f"Unknown backend {backend!r}: expected 'matplotlib', 'threejs' or 'meshcat'",
    )


def _is_sequence_of_configurations(values: Any) -> bool:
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

    Parameters
    ----------
    robot : moro.Robot
        The robot to draw; poses come from its numeric model (world frame, metres).

    Raises
    ------
    TypeError
        When ``robot`` is not a ``moro.Robot``.
    """

    def __init__(self, robot: Any) -> None:
        from moro.core import Robot

        message = f"Expected a Robot instance for the argument robot, got {type(robot).__name__}"
        self.robot = instance(robot, "robot", Robot, message)
        self._live = None

    def __repr__(self) -> str:
        return f"RobotVisualizer({self.robot})"

    # ------------------------------------------------------------------ drawing
    def plot(
        self, num_vals: Any, backend: str = "matplotlib", *, parameters: Any = None, **kwargs: Any
    ) -> Any:
        """Draw one configuration (world frame, z up, metres).

        Parameters
        ----------
        num_vals : mapping or array_like, shape (dof,)
            ``{symbol: value}`` or the joint values in ``robot.qs`` order (rad or m).
        backend : str
            ``"matplotlib"``, ``"threejs"`` or ``"meshcat"`` (case-insensitive).
        parameters : mapping, optional
            Values of the robot's other symbols (link lengths, ...).
        **kwargs
            Options of ``MatplotlibBackend.render``, ``ThreeJSBackend.render`` or, for meshcat,
            ``live``, ``style``, ``urdf``, ``package_dirs``, ``width``, ``height``, ``title``.

        Returns
        -------
        object
            ``(fig, ax)`` (matplotlib), an ``IPython.display.HTML`` page (threejs), a
            ``MeshcatPage`` (static, offline) or, with ``live=True``, the live viewer.

        Raises
        ------
        TypeError
            For a wrong kind of configuration or an unknown option.
        ValueError
            For an unknown backend or configuration values that are not finite and real.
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

    def animate(
        self,
        num_vals_list: Any,
        backend: str = "matplotlib",
        *,
        parameters: Any = None,
        **kwargs: Any,
    ) -> Any:
        """Animate a sequence of configurations (world frame, z up, metres).

        Parameters
        ----------
        num_vals_list : sequence, array_like of shape (N, dof), or result
            Mappings or vectors, an ``(N, dof)`` array, or a result object with a ``.q`` array
            (joint trajectories, simulations) or a ``.qs`` list (IK paths).
        backend : str
            ``"matplotlib"``, ``"threejs"`` or ``"meshcat"`` (case-insensitive).
        parameters : mapping, optional
            Values of the robot's other symbols.
        **kwargs
            Options of the backend's ``animate`` (``interval`` in ms, ``style``, ...); meshcat
            also takes ``live``, ``urdf``, ``autoplay`` and ``repetitions``.

        Returns
        -------
        object
            A ``FuncAnimation`` (matplotlib), an ``IPython.display.HTML`` page (threejs), or a
            meshcat page or live viewer playing a meshcat animation.

        Raises
        ------
        TypeError
            For a wrong kind of sequence or an unknown option.
        ValueError
            For an empty sequence, configurations of the wrong shape or unknown backend.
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

    def save(
        self,
        path: str | os.PathLike,
        num_vals: Any,
        backend: str | None = None,
        *,
        parameters: Any = None,
        **kwargs: Any,
    ) -> str:
        """Write a picture, animation or page of ``num_vals`` to ``path``; returns the path.

        Parameters
        ----------
        path : str or path-like
            The suffix chooses the output: ``.png``/``.svg``/``.pdf``/``.jpg`` a Matplotlib
            picture of one configuration (``dpi`` in ``kwargs``), ``.gif`` a Matplotlib
            animation, ``.html`` a three.js page (or a meshcat page with ``backend="meshcat"``).
        num_vals : configuration or sequence
            One configuration or, for ``.gif`` and ``.html``, a sequence (see :meth:`animate`).
        backend : str, optional
            ``"threejs"`` (default for ``.html``) or ``"meshcat"``; pictures are Matplotlib's.
        parameters : mapping, optional
            Values of the robot's other symbols.
        **kwargs
            Options of :meth:`plot` or :meth:`animate`.

        Returns
        -------
        str

        Raises
        ------
        ValueError
            For an unknown suffix, a backend that cannot write it, a sequence as a picture.
        """
        target = Path(path)
        suffix = target.suffix.lower()
        animated = _is_sequence_of_configurations(num_vals)
        name = None if backend is None else _backend_name(backend)
        options = {"parameters": parameters, **kwargs}
        if suffix in (".html", ".htm"):
            return self._save_page(target, num_vals, name or "threejs", animated, options)
        if suffix in (*_PICTURE_SUFFIXES, ".gif"):
            return self._save_matplotlib(target, name, num_vals, animated, options)
        raise InvalidValueError(
            "path",
            path,
            f"a path ending in one of {', '.join(_SUFFIXES)}",
            f"path must end in one of {', '.join(_SUFFIXES)}, got {str(path)!r}",
        )

    def _save_matplotlib(
        self, target: Path, name: str | None, num_vals: Any, animated: bool, options: dict
    ) -> str:
        """A picture of one configuration, or an animated GIF (``target.suffix``)."""
        suffix = target.suffix.lower()
        if name not in (None, "matplotlib"):
            raise InvalidValueError(
                "backend",
                name,
                "'matplotlib'",
                f"a {suffix} file is drawn with Matplotlib, got backend={name!r}",
            )
        if suffix == ".gif":
            return self._save_gif(target, num_vals if animated else [num_vals], options)
        if animated:
            raise InvalidValueError(
                "num_vals",
                num_vals,
                "one configuration",
                f"a {suffix} picture shows one configuration; save a sequence as .gif or .html",
            )
        return self._save_picture(target, num_vals, options)

    def _save_gif(self, target: Path, sequence: Any, options: dict) -> str:
        import matplotlib.pyplot as plt
        from matplotlib.animation import PillowWriter

        animation = self.animate(sequence, **options)
        with tempfile.TemporaryDirectory() as folder:  # Pillow writes a file; it is then copied
            draft = Path(folder) / "animation.gif"
            animation.save(draft, writer=PillowWriter(fps=1000.0 / options.get("interval", 100)))
            plt.close(animation._fig)
            write_atomically(target, draft.read_bytes())
        return str(target)

    def _save_picture(self, target: Path, num_vals: Any, options: dict) -> str:
        import matplotlib.pyplot as plt

        dpi = options.pop("dpi", 100)
        fig, _ = self.plot(num_vals, "matplotlib", **options)
        buffer = io.BytesIO()
        fig.savefig(buffer, dpi=dpi, format=target.suffix.lower().lstrip("."))
        plt.close(fig)
        write_atomically(target, buffer.getvalue())
        return str(target)

    def _save_page(self, target: Path, num_vals: Any, name: str, animated: bool, options: dict):
        if name == "matplotlib":
            raise InvalidValueError(
                "backend",
                name,
                "'threejs' or 'meshcat'",
                "an .html page is drawn with 'threejs' or 'meshcat', got backend='matplotlib'",
            )
        if options.get("live"):
            raise InvalidValueError(
                "live", True, "False", "save() writes a static page; live=True is not accepted"
            )
        draw = self.animate if animated else self.plot
        result = draw(num_vals, name, **options)
        document = result.html if name == "meshcat" else result.data
        write_atomically(target, document)  # a temporary file renamed over the target
        return str(target)

    # ------------------------------------------------------------------ meshcat
    def _meshcat(
        self,
        configurations: list,
        *,
        animated: bool,
        live: bool = False,
        style: Any = None,
        width: int = 800,
        height: int = 600,
        title: str = "moro robot",
        **scene_options: Any,
    ):
        """A meshcat page, or the live viewer, showing ``configurations``; ``scene_options``
        are those of :func:`moro.visualization._meshcat.play` (``urdf``, ``interval``, ...)."""
        from moro.visualization import _meshcat

        drawing = _meshcat.robot_drawing(self.robot, configurations, style)
        if live:
            if self._live is None or self._live.closed:
                self._live = _meshcat.LiveMeshcatViewer()
            self._live.clear()
            self._live.scene = _meshcat.play(
                self._live.viewer, drawing, animated=animated, **scene_options
            )
            return self._live
        viewer, window = _meshcat.recording_viewer()
        _meshcat.play(viewer, drawing, animated=animated, **scene_options)
        return _meshcat.static_page(window.commands, width=width, height=height, title=title)

    def close(self) -> None:
        """Close the live meshcat viewer, if one was started.

        Raises
        ------
        moro.errors.EngineError
            When the server's ports are still open 5 s after it ended.
        """
        if self._live is not None:
            self._live.close()
            self._live = None
