"""Compiled kernels (``moro.adapters.compiled``): compiled once, cached, and ``None`` whenever a
kernel cannot be had (switched off, no compiler, a compiler error, an unwritable cache), so
callers keep their Python path. Tests that need a compiler skip on a machine without one."""

from __future__ import annotations

import ctypes
import math
import os
import shutil
import stat
import subprocess

import pytest

from moro.adapters import compiled

HYPOTENUSE = """
#include <math.h>
int hypotenuse(const double *in, double *out) { out[0] = sqrt(in[0] * in[0] + in[1] * in[1]);
  return in[0] < 0; }
"""
ARGTYPES = (ctypes.POINTER(ctypes.c_double), ctypes.POINTER(ctypes.c_double))
needs_compiler = pytest.mark.skipif(
    not (shutil.which("cc") or shutil.which("gcc")), reason="no C compiler on this machine"
)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty cache directory and an empty in-process table of loaded libraries."""
    monkeypatch.setenv("MORO_CACHE_DIR", str(tmp_path / "kernels"))
    monkeypatch.delenv("MORO_COMPILE", raising=False)
    monkeypatch.setattr(compiled, "_LIBRARIES", {})
    return tmp_path / "kernels"


def _call(function, a: float, b: float) -> tuple[int, float]:
    values, out = (ctypes.c_double * 2)(a, b), (ctypes.c_double * 1)()
    return function(values, out), out[0]


@needs_compiler
def test_a_kernel_is_compiled_into_the_cache_and_computes(cache):
    function = compiled.load_function(HYPOTENUSE, "hypotenuse", ARGTYPES)
    assert _call(function, 3.0, 4.0) == (0, 5.0)
    assert _call(function, -1.0, 1.0) == (1, math.sqrt(2.0))
    assert [p.suffix for p in cache.iterdir()] == [".so"]
    assert stat.S_IMODE(os.stat(cache).st_mode) == 0o700


@needs_compiler
def test_a_cached_library_is_loaded_without_compiling(cache, monkeypatch):
    compiled.load_function(HYPOTENUSE, "hypotenuse", ARGTYPES)
    monkeypatch.setattr(compiled, "_LIBRARIES", {})  # as a new process would start

    def no_compiler(*args, **kwargs):
        raise AssertionError("compiled again")

    monkeypatch.setattr(subprocess, "run", no_compiler)
    assert _call(compiled.load_function(HYPOTENUSE, "hypotenuse", ARGTYPES), 6.0, 8.0)[1] == 10.0


def test_switched_off_gives_none(cache, monkeypatch):
    monkeypatch.setenv("MORO_COMPILE", "0")
    assert not compiled.compiled_kernels_enabled()
    assert compiled.load_function(HYPOTENUSE, "hypotenuse", ARGTYPES) is None


def test_no_compiler_gives_none(cache, monkeypatch):
    monkeypatch.setattr(compiled, "_compiler", lambda: None)
    assert compiled.load_function(HYPOTENUSE, "hypotenuse", ARGTYPES) is None


@needs_compiler
def test_a_compiler_error_gives_none_and_is_not_retried(cache, monkeypatch):
    broken = HYPOTENUSE.replace("sqrt(", "sqrt((")
    assert compiled.load_function(broken, "hypotenuse", ARGTYPES) is None
    monkeypatch.setattr(subprocess, "run", lambda *a, **k: pytest.fail("compiled twice"))
    assert compiled.load_function(broken, "hypotenuse", ARGTYPES) is None
    assert not list(cache.iterdir())  # nothing half-written is left


def test_a_failing_compiler_gives_none(cache, monkeypatch):
    monkeypatch.setattr(compiled, "_compiler", lambda: shutil.which("false") or "/bin/false")
    assert compiled.load_function(HYPOTENUSE, "hypotenuse", ARGTYPES) is None


@needs_compiler
def test_an_unwritable_cache_falls_back_to_a_private_directory(tmp_path, monkeypatch):
    blocked = tmp_path / "file"
    blocked.write_text("not a directory")
    monkeypatch.setenv("MORO_CACHE_DIR", str(blocked / "kernels"))
    monkeypatch.setattr(compiled, "_LIBRARIES", {})
    function = compiled.load_function(HYPOTENUSE, "hypotenuse", ARGTYPES)
    assert _call(function, 5.0, 12.0)[1] == 13.0
    assert compiled._FALLBACK_DIRECTORY and compiled._FALLBACK_DIRECTORY[0].is_dir()
