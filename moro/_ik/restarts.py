"""The restart policy of the inverse-kinematics solvers (``restarts=k``), as stated in the
docstring of :mod:`moro.inverse_kinematics`; the numbers are the constants below and the
``GIVE_UP_*`` constants of :mod:`moro._ik.solvers`.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import math
import time
from typing import Any

import numpy as np

from moro._ik.codebook import CodebookStarts
from moro._ik.results import MSG_TIME_BUDGET, MSG_UNREACHABLE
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
# The target looks unreachable (the lowest error stalls at the distance to the workspace
# boundary) when over the last UNREACHABLE_WINDOW restarts the lowest error dropped by less
# than the fraction UNREACHABLE_RTOL and at least UNREACHABLE_REPEATS attempts of them ended
# within the fraction UNREACHABLE_NEAR of it, or when it dropped by less than UNREACHABLE_RTOL
# over the last UNREACHABLE_LONG_WINDOW restarts (Newton wanders about an unreachable target
# instead of settling on the boundary): restarting then stops early.
UNREACHABLE_WINDOW = 16
UNREACHABLE_LONG_WINDOW = 64
UNREACHABLE_RTOL = 1e-3
UNREACHABLE_NEAR = 1e-2
UNREACHABLE_REPEATS = 4
_NO_CONTEXT = contextlib.nullcontext()  # stateless: threads may share it


class Guesses:
    """Random initial guesses from ``numpy.random.default_rng(random_state)``, made on first use."""

    def __init__(self, seed: Any) -> None:
        plain = seed is None or (type(seed) is int and seed >= 0)  # the common cases, checked
        self._state, self._rng = seed if plain else random_state(seed), None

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

    def __init__(
        self,
        kernel: Kernel,
        task: Task,
        box: JointBox,
        settings: IKSettings,
        starts: CodebookStarts | None = None,
    ) -> None:
        self.kernel, self.task, self.box, self.starts = kernel, task, box, starts
        self.settings = settings
        self.restart_settings = settings.adjusted(damping=settings.damping * RESTART_DAMPING)
        self.best: Attempt | None = None
        self.last: Attempt | None = None  # the latest attempt that was not a polish
        self.polishes = 0
        self.total = 0
        self.latest = math.inf  # the error of the latest attempt, probe or polish
        self.best_errors: list[float] = []  # the lowest error after each restart
        self.endings: list[float] = []  # the error each restart ended at (inf: no attempt)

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
        self.latest = attempt.error
        best = self.best
        if best is None or attempt.converged or attempt.error < best.error:
            self.best = attempt
        return attempt

    def stalled(self) -> bool:
        """Record the restart that just ran; whether the target now looks unreachable (the
        UNREACHABLE_* rule above)."""
        best = self.best.error
        self.best_errors.append(best)
        self.endings.append(self.latest)
        self.latest = math.inf
        n, errors, keep = len(self.best_errors), self.best_errors, 1 - UNREACHABLE_RTOL
        if n <= UNREACHABLE_WINDOW or not best > 0:
            return False
        if best < errors[n - 1 - UNREACHABLE_WINDOW] * keep:
            return False
        if n > UNREACHABLE_LONG_WINDOW and best >= errors[n - 1 - UNREACHABLE_LONG_WINDOW] * keep:
            return True
        near = best * (1 + UNREACHABLE_NEAR)
        window = self.endings[n - UNREACHABLE_WINDOW :]
        return sum(error <= near for error in window) >= UNREACHABLE_REPEATS

    def finish(self) -> None:
        """Run the kernel to the end (no giving up) from the best attempt before stopping."""
        self.attempt(self.kernel, self.best.q, self.restart_settings, False)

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


def _step(run: _Run, restart: int, polish: Kernel | None, guesses: Guesses) -> None:
    """Restart number ``restart``: a polish where the last attempt ended, or a new attempt from
    the next codebook start (when the solve has codebook starts) or from random guesses
    (restart 1: the nearest of a few; later ones: the best of the probes)."""
    settings, last = run.settings, run.last
    give_up = restart < settings.restarts
    polishing = polish is not None and run.polishes < MAX_POLISHES and last is not None
    if polishing and last.error < POLISH_BELOW:
        run.polishes += 1
        run.attempt(polish, last.q, run.polish_settings, give_up=False)
        run.last = None
        return
    seed = None if run.starts is None else run.starts.next()
    if seed is None and restart == 1:
        seed = _closest(run.task, guesses.draw_many(run.box, FIRST_RESTART_GUESSES), 1)[0]
    elif seed is None:
        seed = run.probe_seed(guesses)
        if seed is None or run.best.converged:
            return
    run.last = run.attempt(run.kernel, seed, run.restart_settings, give_up)


def solve_with_restarts(
    kernel: Kernel,
    polish: Kernel | None,
    task: Task,
    q: np.ndarray,
    box: JointBox,
    settings: IKSettings,
    guesses: Guesses,
    starts: CodebookStarts | None = None,
) -> Attempt:
    """The first attempt from ``q``, then up to ``settings.restarts`` more by this module's policy.

    With codebook ``starts`` the restarts start from its next configurations (random guesses
    once they run out), and ``q=None`` starts the first attempt from its first one, with the
    damping of the restart attempts. ``polish`` is the Newton kernel for LM and Newton solves,
    ``None`` for CCD. The solve stops
    when ``settings.max_time`` has passed (``MSG_TIME_BUDGET``) and, after
    ``UNREACHABLE_WINDOW`` restarts, when the target looks unreachable (:meth:`_Run.stalled`,
    ``MSG_UNREACHABLE``), returning the best attempt. Overflow and invalid operations are
    reported through the result's message, so NumPy's warnings are silenced (except around
    the first attempt of a kernel whose ``quiet`` attribute is True: it makes none).
    ``ValueError`` only if the model is not finite at ``q``.
    """
    deadline = None if settings.max_time is None else time.monotonic() + settings.max_time
    first_settings = settings
    if deadline is not None or q is None:  # a codebook start: the damping of restart attempts
        first_damping = settings.damping * RESTART_DAMPING if q is None else None
        first_settings = settings.adjusted(damping=first_damping, deadline=deadline)
    # a kernel marked quiet (compiled) makes no NumPy floating-point warnings to silence; the
    # codebook's scores silence their own
    with _NO_CONTEXT if getattr(kernel, "quiet", False) else np.errstate(all="ignore"):
        if q is None:
            q = starts.next()
        first = kernel(task, q, box, first_settings, settings.restarts > 0)
    if settings.restarts == 0 or first.converged or first.message == MSG_TIME_BUDGET:
        return first
    with np.errstate(all="ignore"):
        if deadline is not None:
            settings = settings.adjusted(deadline=deadline)
        run = _Run(kernel, task, box, settings, starts)
        run.best, run.total, run.last = first, first.iterations, first
        message = None
        for restart in range(1, settings.restarts + 1):
            if deadline is not None and time.monotonic() >= deadline:
                message = MSG_TIME_BUDGET
                break
            _step(run, restart, polish, guesses)
            if run.best.converged:
                break
            if run.stalled():
                run.finish()
                message = None if run.best.converged else MSG_UNREACHABLE
                break
        best = run.best
        if message is not None and not best.converged:
            best = dataclasses.replace(best, message=message)
        return dataclasses.replace(best, iterations=run.total)
