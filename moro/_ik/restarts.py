"""The restart policy of the inverse-kinematics solvers (``restarts=k``), as stated in the
docstring of :mod:`moro.inverse_kinematics`; the numbers are the constants below and the
``GIVE_UP_*`` constants of :mod:`moro._ik.solvers`.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from typing import Any

import numpy as np

from moro._ik.settings import IKSettings
from moro._ik.solvers import Attempt, JointBox, Kernel, Task
from moro._model.checks import random_generator, random_state

POLISH_BELOW = 1e-2  # an attempt ending below this error (not converged) is polished
POLISH_ITERATIONS = 10
MAX_POLISHES = 2
FIRST_RESTART_GUESSES = 5
PROBE_GUESSES = 20
PROBES = 3
PROBE_ITERATIONS = 5
RESTART_DAMPING = 0.1  # restart attempts and probes of LM start at damping * RESTART_DAMPING


class Guesses:
    """Random initial guesses from ``numpy.random.default_rng(random_state)``, made on first use."""

    def __init__(self, seed: Any) -> None:
        self._state, self._rng = random_state(seed), None

    def _generator(self) -> np.random.Generator:
        if self._rng is None:
            self._rng = random_generator(self._state)
        return self._rng

    def draw(self, box: JointBox) -> np.ndarray:
        """One uniform guess within the limits (see :meth:`JointBox.sample`)."""
        return box.sample(self._generator())

    def draw_many(self, box: JointBox, count: int) -> np.ndarray:
        """``count`` guesses, ``(count, dof)``: the numbers of ``count`` calls of :meth:`draw`."""
        return box.sample_many(self._generator(), count)


def _closest(task: Task, guesses: np.ndarray, count: int) -> list[np.ndarray]:
    """The ``count`` guesses whose tool position is nearest to the task's target position."""
    distances = task.position_distances(guesses)
    order = np.argsort(np.where(np.isfinite(distances), distances, np.inf), kind="stable")
    return [guesses[k] for k in order[:count]]


class _Run:
    """One solve with restarts: the best attempt so far and the iterations spent."""

    def __init__(self, kernel: Kernel, task: Task, box: JointBox, settings: IKSettings) -> None:
        self.kernel, self.task, self.box = kernel, task, box
        self.settings = settings
        self.restart_settings = settings.adjusted(damping=settings.damping * RESTART_DAMPING)
        self.best: Attempt | None = None
        self.total = 0

    @functools.cached_property
    def probe_settings(self) -> IKSettings:
        """Probes run like restart attempts, for at most ``PROBE_ITERATIONS`` iterations."""
        max_iter = min(PROBE_ITERATIONS, self.settings.max_iter)
        return self.restart_settings.adjusted(max_iter=max_iter)

    @functools.cached_property
    def polish_settings(self) -> IKSettings:
        """A polish runs at most ``POLISH_ITERATIONS`` iterations."""
        return self.settings.adjusted(max_iter=min(POLISH_ITERATIONS, self.settings.max_iter))

    def attempt(
        self, kernel: Kernel, q: np.ndarray, settings: IKSettings, give_up: bool
    ) -> Attempt | None:
        """Run ``kernel`` from ``q``; ``None`` when the model is not finite at ``q``."""
        try:
            attempt = kernel(self.task, q, self.box, settings, give_up)
        except ValueError:
            return None
        self.total += attempt.iterations
        best = self.best
        if best is None or attempt.converged or attempt.error < best.error:
            self.best = attempt
        return attempt

    def probe_seed(self, guesses: Guesses) -> np.ndarray | None:
        """Where the best of the probes ended (``None`` if a probe converged or none ran)."""
        settings = self.probe_settings
        seed, error = None, math.inf
        for guess in _closest(self.task, guesses.draw_many(self.box, PROBE_GUESSES), PROBES):
            probe = self.attempt(self.kernel, guess, settings, False)
            if probe is None:
                continue
            if probe.converged:
                return None
            if probe.error < error:
                seed, error = probe.q, probe.error
        return seed


def solve_with_restarts(
    kernel: Kernel,
    polish: Kernel | None,
    task: Task,
    q: np.ndarray,
    box: JointBox,
    settings: IKSettings,
    guesses: Guesses,
) -> Attempt:
    """The first attempt from ``q``, then up to ``settings.restarts`` more by this module's policy.

    ``polish`` is the Newton kernel for LM and Newton solves, ``None`` for CCD. Overflow and
    invalid operations are reported through the result's message, so NumPy's warnings are
    silenced. ``ValueError`` only if the model is not finite at ``q``.
    """
    restarts = settings.restarts
    with np.errstate(all="ignore"):
        first = kernel(task, q, box, settings, restarts > 0)
        if restarts == 0 or first.converged:
            return first
        run = _Run(kernel, task, box, settings)
        run.best, run.total = first, first.iterations
        last, polishes = first, 0  # last: the latest attempt that was not a polish
        for restart in range(1, restarts + 1):
            give_up = restart < restarts
            if (
                polish is not None
                and polishes < MAX_POLISHES
                and last is not None
                and last.error < POLISH_BELOW
            ):
                polishes += 1
                run.attempt(polish, last.q, run.polish_settings, give_up=False)
                last = None
            else:
                if restart == 1:
                    seed = _closest(task, guesses.draw_many(box, FIRST_RESTART_GUESSES), 1)[0]
                else:
                    seed = run.probe_seed(guesses)
                    if run.best.converged:
                        break
                    if seed is None:
                        continue
                last = run.attempt(kernel, seed, run.restart_settings, give_up)
            if run.best.converged:
                break
        return dataclasses.replace(run.best, iterations=run.total)
