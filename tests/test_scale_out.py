"""Tests of executor= (moro._numeric.executors) on sample_workspace, solve_pose_ik_batch and
inverse_dynamics_batch: thread and process pools and a real dask.distributed LocalCluster.

Independent answer: the serial call of the same function, compared bit for bit
(``np.array_equal``). Every call runs under a watchdog, so a hung worker fails the test instead
of hanging the suite.
"""

from __future__ import annotations

import errno
import gc
import mmap
import multiprocessing
import os
import pickle
import threading
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import numpy as np
import pytest

from moro import robots
from moro._ik.batch import solve_pose_ik_batch
from moro._numeric import executors
from moro._numeric.executors import ShippedModel, checked_executor, dask_client, worker_count
from moro.dynamics import inverse_dynamics_batch
from moro.errors import InvalidTypeError
from moro.workspace import sample_workspace

distributed = pytest.importorskip("distributed")

WATCHDOG_SECONDS = 120
FIELDS = ("q", "converged", "iterations", "position_error", "orientation_error")


def within(function, *args, **kwargs):
    """``function(*args, **kwargs)`` in a daemon thread; fail if it takes over the watchdog."""
    outcome = {}

    def run():
        try:
            outcome["value"] = function(*args, **kwargs)
        except BaseException as error:  # re-raised in the test's thread
            outcome["error"] = error

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(WATCHDOG_SECONDS)
    if thread.is_alive():
        pytest.fail(f"{function.__name__} did not return within {WATCHDOG_SECONDS} s")
    if "error" in outcome:
        raise outcome["error"]
    return outcome["value"]


@pytest.fixture(scope="module")
def cluster_client():
    """A 2-worker, 1-thread-each LocalCluster in worker processes (pickling across processes)."""
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


@pytest.fixture(scope="module")
def process_pool():
    with ProcessPoolExecutor(max_workers=2) as pool:
        yield pool


def _workspace_points(executor):
    result = sample_workspace(robots.ur5(), samples=3000, seed=21, executor=executor)
    return result.points, result.configurations


def _batch_ik(executor):
    numeric = robots.ur5().numeric()
    lower, upper = numeric.joint_limits.T
    q = np.random.default_rng(3).uniform(lower, upper, (40, 6))
    targets = numeric.fk(q)
    targets[::8, :3, 3] *= 3.0  # out of reach: the iterative path, the others closed form
    result = solve_pose_ik_batch(numeric, targets, random_state=4, executor=executor)
    return tuple(getattr(result, name) for name in FIELDS)


def _torques(executor):
    rng = np.random.default_rng(5)
    q, qd, qdd = rng.uniform(-1, 1, (3, 500, 6))  # chunks above and below Pinocchio's 64 rows
    return (inverse_dynamics_batch(robots.puma560(), q, qd, qdd, executor=executor),)


CALLS = [_workspace_points, _batch_ik, _torques]


def assert_equal_to_serial(call, executor):
    serial = call(None)
    spread = within(call, executor)
    assert len(spread) == len(serial)
    for a, b in zip(spread, serial):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("call", CALLS)
def test_thread_pool_equals_serial(call):
    with ThreadPoolExecutor(max_workers=2) as pool:
        assert_equal_to_serial(call, pool)


@pytest.mark.parametrize("call", CALLS)
def test_process_pool_equals_serial(call, process_pool):
    assert_equal_to_serial(call, process_pool)


@pytest.mark.parametrize("call", CALLS)
def test_dask_client_equals_serial(call, cluster_client):
    assert_equal_to_serial(call, cluster_client)


@pytest.mark.parametrize("call", CALLS)
def test_dask_client_executor_equals_serial(call, cluster_client):
    assert_equal_to_serial(call, cluster_client.get_executor())


def test_hostile_input_b29_dask_executor_workspace(cluster_client):
    """Regression (hostile inputs B29-30): this call raised ``TypeError: object of type
    'itertools.repeat' has no len()`` though the docstring promised Dask."""
    robot = robots.ur5()
    spread = within(
        sample_workspace,
        robot,
        samples=200_000,
        seed=42,
        executor=cluster_client.get_executor(),
    )
    serial = sample_workspace(robot, samples=200_000, seed=42)
    assert np.array_equal(spread.points, serial.points)


def test_fresh_entropy_sampling_on_a_process_pool_pairs_each_point_with_its_row(process_pool):
    """seed=None: no serial twin to compare with, but every point must be the tool position
    of its own configuration (a worker writing another chunk's rows would break this)."""
    numeric = robots.ur5().numeric()
    result = within(sample_workspace, numeric, samples=30_000, executor=process_pool)
    assert result.seed is None and result.configurations.shape == (30_000, 6)
    lower, upper = numeric.joint_limits.T
    assert ((result.configurations >= lower) & (result.configurations <= upper)).all()
    assert len(np.unique(result.configurations[:, 0])) == 30_000  # drawn, not left zero
    np.testing.assert_array_equal(result.points, numeric.fk(result.configurations)[:, :3, 3])


def _model_of_worker(numeric, rows):
    return os.getpid(), id(numeric), len(rows)


def test_model_is_rebuilt_once_per_worker_process(process_pool):
    """Eight chunks on two processes: each process unpickles the model once (its cache), so
    every chunk a process runs sees the same model object."""
    numeric = robots.ur5().numeric()
    rows = np.zeros((64, 1))
    for _ in range(2):  # a second call reuses the workers' cached models
        seen = within(
            lambda: list(executors.map_chunks(process_pool, _model_of_worker, numeric, [rows], 64))
        )
        models = {}
        for pid, model, count in seen:
            models.setdefault(pid, set()).add(model)
        assert sum(count for *_, count in seen) == 64 and len(seen) == 8
        assert all(len(ids) == 1 for ids in models.values())


def test_shipped_model_unpickles_through_the_cache():
    numeric = robots.planar_2r().numeric()
    payload = pickle.dumps(ShippedModel(numeric))
    first, second = pickle.loads(payload), pickle.loads(payload)
    assert first.model is second.model and first.model is not numeric
    assert first.model.dof == 2 and np.array_equal(
        first.model.fk([0.1, 0.2]), numeric.fk([0.1, 0.2])
    )


def test_dask_objects_are_recognised_and_workers_counted(cluster_client):
    assert dask_client(cluster_client) is cluster_client
    assert dask_client(cluster_client.get_executor()) is cluster_client
    assert worker_count(cluster_client) == 2
    assert dask_client(ThreadPoolExecutor(1)) is None
    with ProcessPoolExecutor(max_workers=3) as pool:
        assert worker_count(pool) == 3


def test_other_objects_are_refused_naming_executor():
    for value in ("pool", object(), ThreadPoolExecutor, 4):
        with pytest.raises(InvalidTypeError, match="executor must be") as error:
            checked_executor(value)
        assert error.value.argument == "executor"
    with pytest.raises(TypeError, match="executor"):
        inverse_dynamics_batch(
            robots.puma560(), np.zeros((2, 6)), np.zeros((2, 6)), np.zeros((2, 6)), executor="x"
        )


def test_a_shut_down_pool_is_refused_naming_executor():
    pool = ThreadPoolExecutor(max_workers=1)
    pool.shutdown()
    with pytest.raises(ValueError, match="executor .* refused the work") as error:
        sample_workspace(robots.planar_2r(), samples=10, executor=pool)
    assert error.value.argument == "executor"


def test_errors_of_a_worker_reach_the_caller(process_pool):
    def check(executor):
        numeric = robots.ur5().numeric()
        return list(executors.map_chunks(executor, _shape_error, numeric, [np.zeros((4, 1))], 4))

    with pytest.raises(ValueError, match="q has shape"):
        within(check, process_pool)


def _shape_error(numeric, rows):
    return numeric.fk(np.zeros((len(rows), 5)))  # a moro error raised on the worker


def _squares_and_pid(numeric, rows, squares, pairs):
    """A fill_chunks task: row r gets r**2 and (r, -r); returns the worker's process id."""
    r = np.arange(rows.start, rows.stop, dtype=float)
    squares[:] = r**2
    pairs[:] = np.stack([r, -r], axis=1)
    return os.getpid()


def _fill_with(executor, rows=1000):
    outputs, values = executors.fill_chunks(
        executor, _squares_and_pid, None, [range(rows)], [(), (2,)], 64
    )
    return outputs, list(values)


def _assert_filled(outputs, rows=1000):
    r = np.arange(rows, dtype=float)
    squares, pairs = outputs
    assert squares.shape == (rows,) and pairs.shape == (rows, 2)
    assert np.array_equal(squares, r**2) and np.array_equal(pairs, np.stack([r, -r], axis=1))


def _maps_shared_memory(array):
    """True when ``array`` is a view of a memory mapping (the shared-memory file)."""
    while isinstance(array, np.ndarray):
        array = array.base
    return isinstance(array, memoryview) and isinstance(array.obj, mmap.mmap)


@pytest.fixture
def shared_directory(tmp_path, monkeypatch):
    """The shared-memory files of fill_chunks go to a fresh directory, empty again after."""
    monkeypatch.setattr(executors, "_SHARED_MEMORY_DIRECTORY", str(tmp_path))
    return tmp_path


@pytest.mark.parametrize("pool", [None, ThreadPoolExecutor])
def test_fill_chunks_in_this_process_writes_the_arrays_themselves(pool, shared_directory):
    if pool is None:
        outputs, pids = _fill_with(None)
        assert len(pids) == 16  # chunks of serial_rows = 64
    else:
        with pool(max_workers=2) as executor:
            outputs, pids = within(_fill_with, executor)
        assert len(pids) == 8  # 4 chunks per worker
    _assert_filled(outputs)
    assert set(pids) == {os.getpid()} and not any(map(_maps_shared_memory, outputs))
    assert not list(shared_directory.iterdir())


def test_fill_chunks_on_a_process_pool_writes_shared_memory(process_pool, shared_directory):
    outputs, pids = within(_fill_with, process_pool)
    _assert_filled(outputs)
    assert len(pids) == 8 and os.getpid() not in pids  # the rows were written by the workers
    assert all(map(_maps_shared_memory, outputs))
    assert not list(shared_directory.iterdir())  # unlinked: the arrays keep the memory
    child = multiprocessing.get_context("fork").Process(target=_overwrite, args=(outputs,))
    child.start()
    child.join(WATCHDOG_SECONDS)
    assert child.exitcode == 0
    _assert_filled(outputs)  # the mapping is private: a forked process's writes are its own
    outputs[0][0] = -1.0
    assert outputs[0][0] == -1.0


def _overwrite(outputs):
    for output in outputs:
        output[...] = -1.0


def test_fill_chunks_without_room_in_shared_memory_returns_the_rows(
    process_pool, shared_directory, monkeypatch
):
    real_statvfs = os.statvfs

    def nearly_full(path):
        room = real_statvfs(path)
        return os.statvfs_result((*room[:4], 1, *room[5:]))  # f_bavail: 1 block

    monkeypatch.setattr(os, "statvfs", nearly_full)
    outputs, pids = within(_fill_with, process_pool)
    _assert_filled(outputs)
    assert os.getpid() not in pids and not any(map(_maps_shared_memory, outputs))
    assert not list(shared_directory.iterdir())
    monkeypatch.setattr(executors, "_SHARED_MEMORY_DIRECTORY", str(shared_directory / "none"))
    outputs, _ = within(_fill_with, process_pool)
    _assert_filled(outputs)
    assert not any(map(_maps_shared_memory, outputs))


def _full_shared_memory():
    """A pool worker's initializer: every space reservation fails as on a full tmpfs."""

    def full(descriptor, offset, length):
        raise OSError(errno.ENOSPC, "No space left on device")

    os.posix_fallocate = full


def test_a_worker_that_finds_shared_memory_full_raises_oserror(shared_directory):
    """The workers reserve their rows before writing: a full /dev/shm is an OSError reaching
    the caller, not a worker killed by SIGBUS (a broken pool)."""
    with ProcessPoolExecutor(max_workers=1, initializer=_full_shared_memory) as pool:
        with pytest.raises(OSError, match="No space left"):
            within(_fill_with, pool)
        assert pool.submit(os.getpid).result() != os.getpid()  # the worker lives on
    assert not list(shared_directory.iterdir())


def test_fill_chunks_on_dask_returns_the_rows(cluster_client):
    outputs, pids = within(_fill_with, cluster_client)
    _assert_filled(outputs)
    assert os.getpid() not in pids and not any(map(_maps_shared_memory, outputs))


def _fails_on_row_500(numeric, rows, squares):
    if 500 in rows:
        raise ValueError("row 500 fails")
    squares[:] = 0.0


def test_an_unread_result_iterator_leaves_no_shared_file(process_pool, shared_directory):
    """Regression: the file was removed only by the iterator's finally, which an iterator
    dropped before its first value never runs."""
    outputs, values = executors.fill_chunks(
        process_pool, _squares_and_pid, None, [range(1000)], [(), (2,)], 64
    )
    assert list(shared_directory.iterdir())
    del outputs, values
    gc.collect()
    assert not list(shared_directory.iterdir())


def test_a_failing_chunk_or_a_shut_down_pool_leaves_no_shared_file(process_pool, shared_directory):
    def fill():
        _, values = executors.fill_chunks(
            process_pool, _fails_on_row_500, None, [range(1000)], [()], 64
        )
        return list(values)

    with pytest.raises(ValueError, match="row 500 fails"):
        within(fill)
    assert not list(shared_directory.iterdir())
    pool = ProcessPoolExecutor(max_workers=1)
    pool.shutdown()
    with pytest.raises(ValueError, match="executor .* refused the work"):
        executors.fill_chunks(pool, _squares_and_pid, None, [range(10)], [(), (2,)], 64)
    assert not list(shared_directory.iterdir())
