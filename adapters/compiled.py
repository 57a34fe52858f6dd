"""Compiled kernels: C99 source that moro writes, compiled once by the machine's C compiler
and loaded with ``ctypes``.

The one place moro runs a C compiler and loads a shared library. A kernel is optional by
design: :func:`load_function` returns ``None`` when compiled kernels are switched off
(environment ``MORO_COMPILE=0``), when no compiler is found (``$CC``, else ``cc``, else
``gcc``), or when compiling or loading fails (a full or read-only disk, a compiler error); the
caller then keeps its Python path, which gives the same results to rounding.

A library's file name is the SHA-256 of its source and the compiler command, in the cache
directory: ``$MORO_CACHE_DIR``, else ``$XDG_CACHE_HOME/moro``, else ``~/.cache/moro``, and a
private temporary directory when that one cannot be written. Each library is compiled to a
temporary name and renamed into place, so processes compiling the same kernel at once never
load half a file; a library already in the cache is loaded without compiling.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
import threading
from collections.abc import Sequence
from pathlib import Path

__all__ = ["address", "compiled_kernels_enabled", "load_function"]

FLAGS = ("-O2", "-std=c99", "-fPIC", "-shared")  # ISO C: no contraction into FMA
COMPILE_TIMEOUT = 120.0  # s

_LOCK = threading.Lock()
_LIBRARIES: dict[tuple, ctypes.CDLL | None] = {}  # (command, source) -> library (None: failed)
_MISSING = object()
_FALLBACK_DIRECTORY: list[Path] = []


def compiled_kernels_enabled() -> bool:
    """Whether moro may compile kernels: a C compiler is found and ``MORO_COMPILE`` is not 0."""
    return os.environ.get("MORO_COMPILE", "1") != "0" and _compiler() is not None


def load_function(
    source: str, name: str, argtypes: Sequence, restype=ctypes.c_int
) -> ctypes._CFuncPtr | None:
    """The C function ``name`` of ``source`` (C99, ``math.h`` only), compiled and loaded once
    per process, with its ``argtypes`` and ``restype`` set; ``None`` when no kernel can be had
    (see the module docstring).

    The ``ctypes`` call releases the GIL, so threads may call one function at once: a kernel
    must keep no state between calls.
    """
    compiler = _compiler()
    if os.environ.get("MORO_COMPILE", "1") == "0" or compiler is None:
        return None
    command = (compiler, *FLAGS)
    with _LOCK:  # a str caches its hash: a loaded library costs no SHA-256 of its source
        library = _LIBRARIES.get((command, source), _MISSING)
        if library is _MISSING:
            library = _LIBRARIES[command, source] = _compiled_library(source, command)
    if library is None:
        return None
    function = getattr(library, name)
    function.argtypes, function.restype = list(argtypes), restype
    return function


def address(array) -> int:
    """The address of a C-contiguous NumPy array's data, for a kernel argument (cheaper than
    ``ndarray.ctypes``): the array must live until the call returns."""
    return array.__array_interface__["data"][0]


def _compiler() -> str | None:
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")


def _compiled_library(source: str, command: tuple) -> ctypes.CDLL | None:
    """The library of ``source``, from the cache or compiled into it; None when that fails."""
    key = hashlib.sha256(repr(command).encode() + b"\0" + source.encode()).hexdigest()[:32]
    try:
        directory = _cache_directory()
        library = directory / f"moro_{key}.so"
        if not library.exists():
            _compile(source, command, directory, library)
        return ctypes.CDLL(str(library))
    except (OSError, subprocess.SubprocessError):
        return None


def _compile(source: str, command: tuple, directory: Path, library: Path) -> None:
    """Compile ``source`` into ``library`` through a temporary file and an atomic rename."""
    with tempfile.TemporaryDirectory(dir=directory) as work:
        c_file, built = Path(work) / "kernel.c", Path(work) / "kernel.so"
        c_file.write_text(source, encoding="utf-8")
        subprocess.run(
            [*command, str(c_file), "-o", str(built), "-lm"],
            check=True,
            capture_output=True,
            timeout=COMPILE_TIMEOUT,
        )
        os.replace(built, library)


def _cache_directory() -> Path:
    """The first writable of the configured cache directory and a private temporary one."""
    configured = os.environ.get("MORO_CACHE_DIR")
    if configured is None:
        base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
        configured = Path(base) / "moro"
    directory = Path(configured)
    try:
        directory.mkdir(mode=0o700, parents=True, exist_ok=True)
        if os.access(directory, os.W_OK | os.X_OK):
            return directory
    except OSError:
        pass
    if not _FALLBACK_DIRECTORY:
        _FALLBACK_DIRECTORY.append(Path(tempfile.mkdtemp(prefix="moro-kernels-")))
    return _FALLBACK_DIRECTORY[0]
