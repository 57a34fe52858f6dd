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
"""

from __future__ import annotations

import hashlib
import itertools
import os
import pickle
import threading
from collections import OrderedDict
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor
from typing import Any

import numpy as np

from moro.errors import InvalidTypeError, InvalidValueError

CHUNKS_PER_WORKER = 4  # a few chunks per worker: balance and overlap of transfer and work
_CACHED_MODELS = 8  # models a worker process keeps (the most recently used)
_WORKER_MODELS: OrderedDict[str, Any] = OrderedDict()
_WORKER_LOCK = threading.Lock()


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
    shipped, client = ShippedModel(model), dask_client(executor)
    if client is not None:
        [remote] = client.scatter([shipped], broadcast=True, hash=False)
        columns = [  # chunks go to the workers as data, not inside the task graph
            column if column[0] is None else client.scatter(column, hash=False)
            for column in columns
        ]
        futures = client.map(
            _call, [function] * len(parts), [remote] * len(parts), *columns, pure=False
        )
    else:
        try:
            futures = [executor.submit(_call, function, shipped, *chunk) for chunk in zip(*columns)]
        except RuntimeError as error:  # a pool that was shut down (or broke) takes no work
            message = f"executor {executor!r} refused the work: {error}"
            raise InvalidValueError("executor", executor, "a running executor", message) from None
    return _results(futures)


def _results(futures: list) -> Iterator[Any]:
    """The results of ``futures`` in order; the rest are cancelled if reading stops early."""
    try:
        for future in futures:
            yield future.result()
    finally:
        for future in futures:
            future.cancel()
