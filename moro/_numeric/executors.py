"""Batch work spread over an executor: array chunks in, results out in order, the model once.

One place recognises what ``executor=`` may be: ``None`` (serial), any
``concurrent.futures.Executor`` (a thread or process pool, ...), a ``dask.distributed.Client``
or the executor of a client (``client.get_executor()``, run through its client). Dask is never
imported here: its objects are recognised by the module of their class.

The numeric model travels once per worker, not once per chunk: a Dask client receives it
scattered to every worker (``client.scatter(..., broadcast=True)``); other executors receive a
:class:`ShippedModel`, whose pickled form is a few kB of bytes and a fingerprint, and which a
worker process unpickles and rebuilds only the first time it sees that fingerprint (a
per-process cache). Threads share the model itself. Chunks are consecutive row ranges of the
input arrays, a few per worker; results come back in chunk order, so a caller that
concatenates them gets the serial result bit for bit when its work on a row does not depend on
the other rows.

Large results need not travel back through the executor's pipes (some 6 ms a MB on a process
pool, in the caller): :func:`fill_chunks` lets each chunk write its rows of preallocated output
arrays in place. Threads write into the caller's arrays; the workers of a local process pool
write into a file of the shared-memory file system (``/dev/shm``) that the caller maps; other
executors (Dask, ...) return their rows, which the caller copies into place.
"""

from __future__ import annotations

import functools
import hashlib
import itertools
import mmap
import os
import pickle
import tempfile
import threading
import weakref
from collections import OrderedDict
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, ProcessPoolExecutor, ThreadPoolExecutor
from typing import Any

import numpy as np

from moro.errors import InvalidTypeError, InvalidValueError

CHUNKS_PER_WORKER = 4  # a few chunks per worker: balance and overlap of transfer and work
_CACHED_MODELS = 8  # models a worker process keeps (the most recently used)
_WORKER_MODELS: OrderedDict[str, Any] = OrderedDict()
_WORKER_LOCK = threading.Lock()
_SHARED_MEMORY_DIRECTORY = "/dev/shm"  # Linux tmpfs: its files are shared memory
_BYTES = 8  # of a float64


def _distributed_class(executor: Any) -> str | None:
    """``"Client"`` or ``"ClientExecutor"`` for those ``distributed`` objects, else ``None``."""
    for cls in type(executor).__mro__:
        if cls.__module__.partition(".")[0] == "distributed" and cls.__name__ in (
            "Client",
            "ClientExecutor",
        ):
            return cls.__name__
    return None


def dask_client(executor: Any) -> Any | None:
    """The ``dask.distributed.Client`` behind ``executor`` (itself or the client of its
    ``get_executor()``), or ``None`` for any other object."""
    kind = _distributed_class(executor)
    if kind == "Client":
        return executor
    if kind == "ClientExecutor":
        return executor._client  # the executor submits through this client
    return None


def checked_executor(executor: Any) -> Any | None:
    """``executor`` when it is ``None``, a ``concurrent.futures.Executor`` or a Dask client.

    Raises
    ------
    InvalidTypeError
        For any other object (a class instead of an instance included), naming ``executor``.
    """
    if executor is None or isinstance(executor, Executor) or dask_client(executor) is not None:
        return executor
    expected = "None, a concurrent.futures.Executor or a dask.distributed.Client"
    raise InvalidTypeError(
        "executor",
        executor,
        expected,
        "executor must be a concurrent.futures.Executor (a process or thread pool, a Dask "
        f"client's get_executor()), a dask.distributed.Client or None, got {executor!r}",
    )


def worker_count(executor: Any) -> int:
    """How many tasks ``executor`` runs at once (its workers' threads for Dask), at least 1."""
    client = dask_client(executor)
    if client is not None:
        return max(1, sum(client.nthreads().values()))
    workers = getattr(executor, "_max_workers", None)  # thread and process pools
    return max(1, int(workers) if isinstance(workers, int) else os.cpu_count() or 1)


class ShippedModel:
    """A numeric model for the workers of an executor, rebuilt once per worker process.

    ``model`` is the model. Pickling gives its pickled bytes and their SHA-256 fingerprint; the
    receiving process looks the fingerprint up in its cache of recent models and unpickles the
    bytes only on a miss, so a worker rebuilds a model once however many chunks it runs.
    """

    def __init__(self, model: Any, payload: bytes | None = None, key: str | None = None):
        self.model, self._payload, self._key = model, payload, key

    def __reduce__(self) -> tuple:
        if self._payload is None:
            self._payload = pickle.dumps(self.model, protocol=pickle.HIGHEST_PROTOCOL)
            self._key = hashlib.sha256(self._payload).hexdigest()
        return (_restored_model, (self._key, self._payload))


def _restored_model(key: str, payload: bytes) -> ShippedModel:
    """The worker side of :class:`ShippedModel`: the cached model of ``key``, built on a miss."""
    with _WORKER_LOCK:
        model = _WORKER_MODELS.get(key)
        if model is not None:
            _WORKER_MODELS.move_to_end(key)
    if model is None:
        model = pickle.loads(payload)
        with _WORKER_LOCK:
            _WORKER_MODELS[key] = model
            while len(_WORKER_MODELS) > _CACHED_MODELS:
                _WORKER_MODELS.popitem(last=False)
    return ShippedModel(model, payload, key)


def _call(function: Callable, shipped: ShippedModel, *arrays: Any) -> Any:
    """One chunk's task: ``function(model, *arrays)`` on the worker."""
    return function(shipped.model, *arrays)


def row_chunks(rows: int, chunks: int) -> list[slice]:
    """``chunks`` (at most ``rows``, at least 1) consecutive slices of near-equal size."""
    chunks = max(1, min(chunks, rows))
    bounds = np.linspace(0, rows, chunks + 1).round().astype(int).tolist()
    return [slice(start, stop) for start, stop in itertools.pairwise(bounds)]


def chunk_count(
    executor: Any, rows: int, serial_rows: int, per_worker: int = CHUNKS_PER_WORKER
) -> int:
    """How many chunks :func:`map_chunks` makes of ``rows`` rows (at least 1)."""
    if executor is None:
        return max(1, -(-rows // serial_rows))
    return max(1, min(rows, per_worker * worker_count(executor)))


def map_chunks(
    executor: Any,
    function: Callable,
    model: Any,
    arrays: Sequence[Any],
    serial_rows: int,
    per_worker: int = CHUNKS_PER_WORKER,
) -> Iterator[Any]:
    """``function(model, *chunk)`` over consecutive row chunks of ``arrays``, in chunk order.

    ``arrays`` share their first dimension and slice by rows (NumPy arrays, or a ``range`` of
    row numbers, which pickles in a few bytes); an entry ``None`` is passed to every chunk as
    ``None``. Serially (``executor=None``) the chunks have at most ``serial_rows`` rows and run
    as the results are read; on an executor every chunk is submitted before this returns, a
    ``per_worker`` per worker (one for work whose cost per chunk has a fixed part, such as the
    last iterations of a lockstep solve), so the caller can work while they run. ``function``
    must be picklable (a module-level function or a ``functools.partial`` of one) for
    process-based executors. An exception of a chunk is raised when its result is read.
    """
    rows = next(len(array) for array in arrays if array is not None)
    parts = row_chunks(rows, chunk_count(executor, rows, serial_rows, per_worker))
    if executor is None:
        return (function(model, *(None if a is None else a[p] for a in arrays)) for p in parts)
    columns = [[None if a is None else a[part] for part in parts] for a in arrays]
    return _results(_submitted(executor, function, model, columns))


def fill_chunks(
    executor: Any,
    function: Callable,
    model: Any,
    arrays: Sequence[Any],
    row_shapes: Sequence[tuple[int, ...]],
    serial_rows: int,
    per_worker: int = CHUNKS_PER_WORKER,
) -> tuple[list[np.ndarray], Iterator[Any]]:
    """Float64 output arrays filled in place by ``function`` over row chunks, as in
    :func:`map_chunks`.

    ``function(model, *chunk, *outputs)`` gets the chunk's rows of ``arrays`` and, after them,
    one writable C-contiguous ``(rows, *row_shape)`` float64 array per entry of
    ``row_shapes`` to fill; it returns a small value (a few numbers: it travels back pickled).
    Returns the output arrays ``(N, *row_shape)`` and an iterator of the chunks' values in
    chunk order: the arrays hold every row once the iterator is exhausted (a chunk's rows once
    its value is read). Where the rows are written: serially and on a thread pool in the
    arrays themselves; on a local process pool in a shared-memory file the arrays map
    (unlinked at the end: the memory is released with the arrays); elsewhere (Dask, other
    executors, or no room in ``/dev/shm``) in arrays the chunk returns, copied into place as
    they arrive.
    """
    rows = next(len(array) for array in arrays if array is not None)
    shapes = [(rows, *shape) for shape in row_shapes]
    parts = row_chunks(rows, chunk_count(executor, rows, serial_rows, per_worker))
    columns = [[None if a is None else a[part] for part in parts] for a in arrays]
    shared = _shared_file(shapes) if isinstance(executor, ProcessPoolExecutor) else None
    if shared is not None:
        outputs = shared.arrays()
        targets = [_SharedRows(shared.path, shapes, part) for part in parts]
    else:
        outputs = [np.empty(shape) for shape in shapes]
        if executor is None or isinstance(executor, ThreadPoolExecutor):
            targets = [_LocalRows([output[part] for output in outputs]) for part in parts]
        else:
            targets = [_ReturnedRows([output[part].shape for output in outputs]) for part in parts]
    fill = functools.partial(_fill, function)
    if executor is None:
        values = (fill(model, *chunk) for chunk in zip(targets, *columns))
    else:
        try:
            futures = _submitted(executor, fill, model, [targets, *columns])
        except BaseException:
            if shared is not None:
                shared.unlink()
            raise
        values = _results(futures)
    return outputs, _landed(values, targets, outputs, parts, shared)


class _LocalRows:
    """The output rows of a chunk run in this process: views of the caller's arrays."""

    def __init__(self, views: list[np.ndarray]):
        self.views = views

    def arrays(self) -> list[np.ndarray]:
        return self.views

    def result(self, value: Any, outputs: list[np.ndarray]) -> Any:
        return value

    def landed(self, result: Any, views: list[np.ndarray]) -> Any:
        """The chunk's value, in the caller (its rows are in place already)."""
        return result


class _ReturnedRows:
    """The output rows of a chunk run elsewhere: new arrays of ``shapes``, returned with the
    value, which the caller copies into its own arrays."""

    def __init__(self, shapes: list[tuple[int, ...]]):
        self.shapes = shapes

    def arrays(self) -> list[np.ndarray]:
        return [np.empty(shape) for shape in self.shapes]

    def result(self, value: Any, outputs: list[np.ndarray]) -> tuple[Any, list[np.ndarray]]:
        return value, outputs

    def landed(self, result: tuple[Any, list[np.ndarray]], views: list[np.ndarray]) -> Any:
        """The chunk's value, in the caller, once its returned rows are copied to ``views``."""
        value, outputs = result
        for view, output in zip(views, outputs):
            view[...] = output
        return value


class _SharedFile:
    """A file of ``/dev/shm`` holding float64 arrays of ``shapes`` back to back (C order),
    mapped (privately) in this process; the workers reserve the space of their rows and write
    them (:class:`_SharedRows`)."""

    def __init__(self, path: str, shapes: list[tuple[int, ...]], mapping: mmap.mmap):
        self.path, self.shapes, self.mapping = path, shapes, mapping
        # unlink() removes the file's name (its memory lives on while an array maps it), once;
        # also when this object is collected unread (a result iterator dropped before its
        # first value never runs its finally) and at exit
        self.unlink = weakref.finalize(self, os.unlink, path)

    def arrays(self) -> list[np.ndarray]:
        return _mapped_arrays(self.mapping, self.shapes)


def _shared_file(shapes: list[tuple[int, ...]]) -> _SharedFile | None:
    """A new :class:`_SharedFile` for ``shapes``, or ``None`` without ``/dev/shm``, without
    room in it or without ``posix_fallocate`` (the file is sparse until the workers reserve
    their rows, in parallel: reserving all of it here would cost this process some 35 ms a
    100 MB before any worker starts)."""
    size = _BYTES * sum(int(np.prod(shape)) for shape in shapes)
    directory = _SHARED_MEMORY_DIRECTORY
    if size == 0 or not hasattr(os, "posix_fallocate") or not os.path.isdir(directory):
        return None
    room = os.statvfs(directory)
    if room.f_bavail * room.f_frsize < size:
        return None
    descriptor, path = tempfile.mkstemp(prefix="moro-rows-", dir=directory)
    try:
        os.ftruncate(descriptor, size)
        # a private mapping: it shows the workers' writes (pages this process has not written
        # are the file's), and the arrays then behave as private memory (copy on write, also
        # in a process forked later), not as memory shared with whoever maps the file
        mapping = mmap.mmap(descriptor, size, access=mmap.ACCESS_COPY)
    except OSError:
        os.unlink(path)
        return None
    finally:
        os.close(descriptor)
    return _SharedFile(path, shapes, mapping)


def _offsets(shapes: list[tuple[int, ...]]) -> list[int]:
    """Byte offsets of float64 arrays of ``shapes`` laid back to back."""
    sizes = [_BYTES * int(np.prod(shape)) for shape in shapes]
    return [0, *itertools.accumulate(sizes)][:-1]


def _mapped_arrays(mapping: mmap.mmap, shapes: list[tuple[int, ...]]) -> list[np.ndarray]:
    """Float64 arrays of ``shapes`` laid back to back in ``mapping``."""
    return [
        np.frombuffer(mapping, float, int(np.prod(shape)), offset).reshape(shape)
        for shape, offset in zip(shapes, _offsets(shapes))
    ]


class _SharedRows(_LocalRows):
    """The output rows ``part`` of a chunk run in a worker process of this machine: it maps
    the caller's :class:`_SharedFile` at ``path``, reserves the file's space for its rows
    (a full ``/dev/shm`` raises ``OSError`` here, where writing to an unreserved page would
    kill the worker with SIGBUS) and writes there; only the name travels."""

    def __init__(self, path: str, shapes: list[tuple[int, ...]], part: slice):
        self.path, self.shapes, self.part = path, shapes, part

    def arrays(self) -> list[np.ndarray]:
        with open(self.path, "r+b") as file:
            for shape, offset in zip(self.shapes, _offsets(self.shapes)):
                row = _BYTES * int(np.prod(shape[1:]))
                start, stop, _ = self.part.indices(shape[0])
                if stop > start and row > 0:
                    os.posix_fallocate(file.fileno(), offset + start * row, (stop - start) * row)
            mapping = mmap.mmap(file.fileno(), 0)  # lives while the views do
        return [array[self.part] for array in _mapped_arrays(mapping, self.shapes)]


def _fill(function: Callable, model: Any, target: Any, *chunk: Any) -> Any:
    """One chunk of :func:`fill_chunks`: ``function`` writes into the rows of ``target``."""
    outputs = target.arrays()
    return target.result(function(model, *chunk, *outputs), outputs)


def _landed(
    results: Iterator[Any],
    targets: list,
    outputs: list[np.ndarray],
    parts: list[slice],
    shared: _SharedFile | None,
) -> Iterator[Any]:
    """The chunks' values in order, each chunk's rows in ``outputs`` first; the shared file (if
    any) unlinked at the end, also when reading stops early or fails."""
    try:
        for result, target, part in zip(results, targets, parts):
            yield target.landed(result, [output[part] for output in outputs])
    finally:
        if shared is not None:
            shared.unlink()


def _submitted(executor: Any, function: Callable, model: Any, columns: list[list]) -> list:
    """Futures of ``function(model, *chunk)`` (:func:`_call` on the shipped model) for each
    chunk of ``columns`` (one list of per-chunk arguments per column), the model sent once per
    worker."""
    shipped, client = ShippedModel(model), dask_client(executor)
    if client is not None:
        [remote] = client.scatter([shipped], broadcast=True, hash=False)
        columns = [  # chunks go to the workers as data, not inside the task graph
            column if column[0] is None else client.scatter(column, hash=False)
            for column in columns
        ]
        count = len(columns[0])
        return client.map(_call, [function] * count, [remote] * count, *columns, pure=False)
    try:
        return [executor.submit(_call, function, shipped, *chunk) for chunk in zip(*columns)]
    except RuntimeError as error:  # a pool that was shut down (or broke) takes no work
        message = f"executor {executor!r} refused the work: {error}"
        raise InvalidValueError("executor", executor, "a running executor", message) from None


def _results(futures: list) -> Iterator[Any]:
    """The results of ``futures`` in order; the rest are cancelled if reading stops early."""
    try:
        for future in futures:
            yield future.result()
    finally:
        for future in futures:
            future.cancel()
