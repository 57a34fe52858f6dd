"""Test session set-up: compiled kernels go to a cache of this session, not the user's."""

from __future__ import annotations

import os
import tempfile


def pytest_configure(config) -> None:
    """Point ``MORO_CACHE_DIR`` at a fresh directory (inherited by notebook kernels and
    subprocesses), so no test reads a kernel that an earlier run left behind."""
    os.environ["MORO_CACHE_DIR"] = tempfile.mkdtemp(prefix="moro-test-kernels-")
