"""WorkerPool: task order, independence of the worker count, errors, worker reuse."""
from __future__ import annotations

import os
import sys

import numpy as np
import pytest
from parallel_helpers import BatchWorker, failing_factory, make_worker

from sbot_drake.parallel import PARENT_CHECK_PERIOD, TaskError, WorkerPool, default_workers


def tasks(n: int, fail: int | None = None) -> list[dict]:
    return [{"seed": 1000 + i, "fail": i == fail} for i in range(n)]


def values(results: list[dict]) -> list[tuple[int, float]]:
    return [(r["seed"], r["value"]) for r in results]


def test_workers_must_be_positive():
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="workers must be an integer >= 1"):
            WorkerPool(make_worker, workers=bad)


def test_default_workers_is_at_least_one():
    assert default_workers() >= 1


def test_in_process_order_reuse_and_progress():
    seen = []
    with WorkerPool(make_worker, workers=1, init_args=(2.0,)) as pool:
        first = pool.map(tasks(5), progress=lambda done, total: seen.append((done, total)))
        second = pool.map(tasks(3))
    assert [r["seed"] for r in first] == [1000, 1001, 1002, 1003, 1004]
    assert seen == [(0, 5), (1, 5), (2, 5), (3, 5), (4, 5), (5, 5)]
    # one worker built lazily and reused across map calls
    assert [r["calls"] for r in first + second] == [1, 2, 3, 4, 5, 6, 7, 8]
    assert len({r["builds"] for r in first + second}) == 1
    assert pool.map is not None and WorkerPool(make_worker).map([]) == []


def test_in_process_error_names_task():
    with WorkerPool(make_worker, workers=1) as pool, \
            pytest.raises(TaskError, match=r"task 2 of 4 failed") as info:
        pool.map(tasks(4, fail=2))
    assert info.value.index == 2
    assert "ValueError: boom in task with seed 1002" in str(info.value)


def test_two_workers_equal_one_and_reuse_processes():
    """One spawned pool exercises order, determinism, reuse, progress and errors."""
    work = tasks(12)
    with WorkerPool(make_worker, workers=1, init_args=(3.0,)) as pool:
        serial = pool.map(work)
    seen = []
    with WorkerPool(make_worker, workers=2, init_args=(3.0,)) as pool:
        parallel = pool.map(work, progress=lambda done, total: seen.append((done, total)))
        again = pool.map(work)
        with pytest.raises(TaskError, match=r"task 3 of 6 failed") as info:
            pool.map([dict(t, fail=i in (3, 5)) for i, t in enumerate(tasks(6))])
        after_error = pool.map(work[:4])
    assert values(parallel) == values(serial) == values(again)
    assert values(after_error) == values(serial[:4])
    assert seen == [(i, 12) for i in range(13)]
    # each process built its worker once, in the initializer, and kept it across map calls
    pids = {r["pid"] for r in parallel + again + after_error}
    assert 1 <= len(pids) <= 2 and os.getpid() not in pids  # ran in the children
    assert all(r["builds"] == 1 for r in parallel + again + after_error)
    # Each process counts its calls; the failing map's results (up to 6 calls) are not
    # returned, so a process's last count seen may miss some of them: 28 <= sum <= 34.
    calls = sum(max(r["calls"] for r in parallel + again + after_error if r["pid"] == pid) for pid in pids)
    assert 12 + 12 + 4 <= calls <= 12 + 12 + 6 + 4
    assert "ValueError: boom in task with seed 1003" in str(info.value)
    assert "Traceback" in info.value.remote_traceback


def test_factory_failure_is_reported():
    with WorkerPool(failing_factory, workers=1) as pool, \
            pytest.raises(TaskError, match="worker factory failed"):
        pool.map(tasks(2))


def test_closed_pool_rejects_map():
    pool = WorkerPool(make_worker, workers=1)
    pool.close()
    with pytest.raises(RuntimeError, match="closed"):
        pool.map(tasks(1))


def test_spawned_factory_failure_and_interrupt_terminate_children():
    with WorkerPool(failing_factory, workers=2) as pool, \
            pytest.raises(TaskError, match="(?s)task 0 of 3 failed.*factory cannot build"):
        pool.map(tasks(3))

    def interrupt(done, total):
        if done == 1:
            raise KeyboardInterrupt

    pool = WorkerPool(make_worker, workers=2)
    with pytest.raises(KeyboardInterrupt):
        pool.map(tasks(6), progress=interrupt)
    assert pool._pool is None  # children terminated
    with pytest.raises(RuntimeError, match="closed"):
        pool.map(tasks(1))


def test_every_backend_gives_the_same_results():
    work = tasks(8)
    with WorkerPool(make_worker, workers=1, init_args=(2.0,), backend="serial") as pool:
        reference = values(pool.map(work))
    with WorkerPool(make_worker, workers=2, init_args=(2.0,), backend="serial") as pool:
        assert values(pool.map(work)) == reference and pool.backend == "serial"
    pytest.importorskip("ray")
    with WorkerPool(make_worker, workers=2, init_args=(2.0,), backend="ray") as pool:
        assert values(pool.map(work)) == reference
        with pytest.raises(TaskError, match="task 2 of 4 failed"):
            pool.map(tasks(4, fail=2))


def test_a_killed_process_is_replaced_and_its_tasks_rerun():
    import signal
    import threading
    import time

    work = [dict(t, sleep=0.2) for t in tasks(10)]
    with WorkerPool(make_worker, workers=1) as pool:
        reference = values(pool.map(work))
    with WorkerPool(make_worker, workers=2) as pool:
        pool.map(tasks(2))  # start the processes

        def kill_one():
            time.sleep(0.3)
            os.kill(next(iter(pool._pool._processes)), signal.SIGKILL)

        killer = threading.Thread(target=kill_one)
        killer.start()
        result = values(pool.map(work))
        killer.join()
        assert result == reference and pool.restarts == 1
    with pytest.raises(ValueError, match="unknown backend"):
        WorkerPool(make_worker, backend="gpu")


def test_a_process_killed_between_calls_is_replaced():
    import signal
    import time

    with WorkerPool(make_worker, workers=2) as pool:
        reference = values(pool.map(tasks(4)))
        executor = pool._pool
        process = next(iter(executor._processes.values()))
        os.kill(process.pid, signal.SIGKILL)
        deadline = time.monotonic() + 10.0
        while not executor._broken and time.monotonic() < deadline:  # until the executor has noticed,
            time.sleep(0.01)  # so that the next submit raises BrokenProcessPool
        assert values(pool.map(tasks(4))) == reference and pool.restarts == 1


def test_workers_end_when_their_parent_is_killed():
    # A parent killed with SIGKILL cannot stop its workers; they notice and exit on their own
    # (a resumed evolution must not find the last run's workers still holding memory).
    import signal
    import subprocess
    import time
    from pathlib import Path

    script = (
        "import os, sys\n"
        "from parallel_helpers import make_worker\n"
        "from sbot_drake.parallel import WorkerPool\n"
        "pool = WorkerPool(make_worker, workers=2)\n"
        "pool.map([{'seed': 1}, {'seed': 2}])\n"
        "print(' '.join(str(pid) for pid in pool._pool._processes), flush=True)\n"
        "sys.stdin.read()\n"
    )
    here = Path(__file__).resolve().parent
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(here), os.environ.get("PYTHONPATH", "")])}
    parent = subprocess.Popen([sys.executable, "-c", script], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                              text=True, env=env)
    children = [int(pid) for pid in parent.stdout.readline().split()]
    assert len(children) == 2
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    deadline = time.monotonic() + 10 * PARENT_CHECK_PERIOD
    alive = children
    while alive and time.monotonic() < deadline:
        time.sleep(0.1)
        alive = [pid for pid in alive if _running(pid)]
    assert not alive, f"workers {alive} outlived their parent"


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie (exited, not yet reaped by init) counts as ended
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def test_map_chunked_deals_out_chunks_and_returns_items_in_order():
    seeds = list(range(10))
    expected = [float(np.random.default_rng(s).random()) for s in seeds]
    with WorkerPool(BatchWorker, 1) as pool:  # serial: one chunk
        calls = []
        results = pool.map_chunked(seeds, progress=lambda done, total: calls.append((done, total)))
        assert [r[0] for r in results] == seeds and [r[1] for r in results] == expected
        assert {r[2] for r in results} == {10} and calls[0] == (0, 10) and calls[-1] == (10, 10)
        sized = pool.map_chunked(seeds, chunk_size=3)
        assert [r[2] for r in sized] == [2, 2, 3, 3, 3, 3, 3, 3, 2, 2]  # 4 chunks of at most 3
        assert [r[1] for r in sized] == expected
        assert [r[2] for r in pool.map_chunked(seeds, chunk_size=1)] == [1] * 10
    with WorkerPool(BatchWorker, 2, backend="process") as pool:  # 2 workers x 4 chunks
        results = pool.map_chunked(seeds)
        assert [r[1] for r in results] == expected and max(r[2] for r in results) <= 2
