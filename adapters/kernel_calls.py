"""Calling a compiled kernel that writes rows (:mod:`moro.adapters.compiled`) at the least cost
per call: NumPy arrays in by their bytes, rows out into a buffer of the calling thread; and its
batch twin, which writes the rows of many inputs into one new array.

A *rows kernel* is a C function::

    int f(const double *entries, const double *constants, int flag, double *out, int *marked)

reading ``entries`` (the float64 values of one NumPy array, C order) and ``constants`` (a fixed
array made once by :func:`constant_array`), writing up to ``capacity`` rows of ``width`` doubles
into ``out`` and an int into ``*marked``, and returning the number of rows written (negative:
``entries`` refused). Plain ``ctypes`` conversions cost more than the kernel (a NumPy array's
``ctypes.data`` or ``from_buffer`` several microseconds): the array goes in as a ``bytes`` copy
of its entries (``tobytes``, passed by pointer) and the outputs are one NumPy buffer and one int
per thread, their addresses read once (:func:`~moro.adapters.compiled.address`), so threads call
one kernel at once.

A *batch rows kernel* is a C function::

    int f(const double *entries, const double *constants, long count, double *out)

reading ``count`` inputs of ``size`` doubles each from ``entries`` and writing ``capacity`` rows
of ``width`` doubles per input into ``out`` (:class:`BatchRowsKernel`).
"""

from __future__ import annotations

import ctypes
import threading
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from moro.adapters.compiled import address, load_function

__all__ = [
    "BatchRowsKernel",
    "ConstantArray",
    "RowsKernel",
    "constant_array",
    "load_batch_rows_kernel",
    "load_rows_kernel",
]

_ARGTYPES = (ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p)
_BATCH_ARGTYPES = (ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long, ctypes.c_void_p)


class ConstantArray(NamedTuple):
    """Doubles kept for a kernel's ``constants``: the ctypes array and its address."""

    array: object
    address: int


def constant_array(values: Sequence[float]) -> ConstantArray:
    """``values`` (floats) as a :class:`ConstantArray`."""
    array = (ctypes.c_double * len(values))(*values)
    return ConstantArray(array, ctypes.addressof(array))


class _Outputs(threading.local):
    """One thread's ``out`` rows and ``marked`` int, with their addresses, as one tuple
    ``buffers`` (one attribute read per call)."""

    def __init__(self, capacity: int, width: int) -> None:
        rows, marked = np.empty((capacity, width)), ctypes.c_int()
        self.buffers = (rows, address(rows), marked, ctypes.addressof(marked))


class RowsKernel:
    """A loaded rows kernel (see the module docstring) called on NumPy arrays."""

    def __init__(self, function, capacity: int, width: int) -> None:
        self._function, self._outputs = function, _Outputs(capacity, width)

    def __call__(
        self, entries: np.ndarray, constants: ConstantArray, flag: bool
    ) -> tuple[np.ndarray, bool] | None:
        """The rows written for the float64 array ``entries`` (a new ``(k, width)`` array) and
        the ``marked`` int as a bool; None when the kernel refused ``entries``."""
        rows, rows_address, marked, marked_address = self._outputs.buffers
        count = self._function(
            entries.tobytes(), constants.address, flag, rows_address, marked_address
        )
        if count < 0:
            return None
        return rows[:count].copy(), marked.value != 0


def load_rows_kernel(source: str, name: str, capacity: int, width: int) -> RowsKernel | None:
    """The rows kernel ``name`` of the C99 ``source``, compiled and loaded by
    :func:`~moro.adapters.compiled.load_function`; None when no kernel can be had."""
    function = load_function(source, name, _ARGTYPES)
    return None if function is None else RowsKernel(function, capacity, width)


class BatchRowsKernel:
    """A loaded batch rows kernel (see the module docstring) called on NumPy arrays."""

    def __init__(self, function, capacity: int, width: int) -> None:
        self._function, self._shape = function, (capacity, width)

    def __call__(self, entries: np.ndarray, constants: ConstantArray) -> np.ndarray:
        """The rows of each of the ``len(entries)`` float64 inputs, ``(N, capacity, width)``."""
        entries = np.ascontiguousarray(entries, dtype=np.float64)
        out = np.empty((len(entries), *self._shape))
        self._function(address(entries), constants.address, len(entries), address(out))
        return out


def load_batch_rows_kernel(
    source: str, name: str, capacity: int, width: int
) -> BatchRowsKernel | None:
    """The batch rows kernel ``name`` of the C99 ``source`` (see :func:`load_rows_kernel`)."""
    function = load_function(source, name, _BATCH_ARGTYPES)
    return None if function is None else BatchRowsKernel(function, capacity, width)
