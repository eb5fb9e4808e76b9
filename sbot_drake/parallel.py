"""A deterministic worker pool for simulator-driven evaluation, with three backends.

A Drake diagram cannot be pickled, and pydrake never frees a diagram that holds Python
systems (docs/DRAKE_NOTES.md). So a worker must build its simulator once and then run many
tasks with it. `WorkerPool` does exactly that, on one of three backends:

* ``serial`` (and any backend with ``workers == 1``): everything runs in the calling
  process; the worker is built lazily on the first task and reused by later `map` calls.
  The reference.
* ``process`` (the default): that many spawned processes (the only start method that is
  safe with pydrake); each builds its worker once, in its initializer, and keeps it for the
  life of the pool (the ``with`` block), across `map` calls. A process that dies (killed,
  out of memory) is replaced and the tasks it had not returned are rerun, up to
  `MAX_RESTARTS` times per `map` call (`restarts` counts them).
* ``ray``: one Ray actor per worker, each building its worker once in its constructor, on
  a local Ray instance or the cluster at ``address`` (``ray start --head`` on one machine,
  ``ray start --address=HEAD:6379`` on the others). Ray restarts lost actors and retries
  their tasks. Ray is an optional extra: ``pip install -e '.[ray]'``.

``factory(*init_args)`` builds one *worker*: any object with ``__call__(task) -> result``.
With several workers ``factory``, ``init_args``, tasks and results must be picklable and
``factory`` importable (a module-level callable).

Determinism: `map` returns results in task order and adds no randomness of its own; a task
carries its own seed. So results do not depend on the backend, the number of workers, or
which worker ran which task, nor on a worker's death and the rerun of its tasks.

Errors: an exception raised by a task (or by the factory) is re-raised in the parent as a
`TaskError` naming the task's index, with the original traceback text. `map` waits for the
other tasks of the call and then reports the failure with the lowest index, the same
failure a single worker would have reported. Ctrl-C (KeyboardInterrupt) or an error in the
progress callback stops the workers at once; the children themselves ignore SIGINT.
"""
from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures.process import BrokenProcessPool
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # typing.Self is Python >= 3.11; the package supports 3.10
    from typing import Self

ProgressFn = Callable[[int, int], None]
"""progress(done, total): called in the parent each time a task's result arrives."""

BACKENDS = ("serial", "process", "ray")
MAX_RESTARTS = 3  # replacements of dead worker processes per map call
_START_METHOD = "spawn"

# The worker object of a child process, built once by `_init_child`, and the traceback text
# of the factory's failure if building it failed (reported by every task instead).
_CHILD_WORKER: Any = None
_CHILD_INIT_ERROR: str | None = None


class TaskError(RuntimeError):
    """A task (or the worker factory) raised: ``index`` is the task's position in the list
    given to `WorkerPool.map`, ``remote_traceback`` the original traceback text."""

    def __init__(self, index: int, remote_traceback: str, total: int | None = None) -> None:
        self.index = index
        self.remote_traceback = remote_traceback
        of = f" of {total}" if total is not None else ""
        super().__init__(f"task {index}{of} failed:\n{remote_traceback.rstrip()}")


def default_workers() -> int:
    """The default number of workers: ``os.cpu_count()``, at least 1."""
    return max(1, os.cpu_count() or 1)


def check_workers(workers: int) -> int:
    """``workers`` as an int, or ValueError unless it is an integer >= 1."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    return workers


def check_backend(backend: str) -> str:
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")
    return backend


PARENT_CHECK_PERIOD = 1.0  # s between a child's checks that its parent is alive


def _exit_when_orphaned(parent: int) -> None:
    """Child thread: end this process once its parent has died (SIGKILL, SIGTERM: no chance
    to stop us). The task queue's pipe does not tell a spawned child (its siblings hold the
    pipe open too), so without this check orphaned workers would sleep forever."""
    while os.getppid() == parent:
        time.sleep(PARENT_CHECK_PERIOD)
    os._exit(1)


def _init_child(factory: Callable[..., Any], init_args: tuple, parent: int | None = None) -> None:
    """Process initializer: ignore Ctrl-C (the parent stops us), end with the parent
    (`parent`: its pid), and build the worker."""
    global _CHILD_WORKER, _CHILD_INIT_ERROR
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent is not None:
        threading.Thread(target=_exit_when_orphaned, args=(parent,), daemon=True).start()
    try:
        _CHILD_WORKER = factory(*init_args)
    except BaseException:  # noqa: BLE001 - reported to the parent by every task
        _CHILD_INIT_ERROR = traceback.format_exc()


def _run_in_child(index: int, task: Any) -> tuple[int, bool, Any]:
    """Run one task in a child: (index, ok, result or traceback text)."""
    if _CHILD_INIT_ERROR is not None:
        return index, False, "worker factory failed:\n" + _CHILD_INIT_ERROR
    try:
        return index, True, _CHILD_WORKER(task)
    except Exception:  # noqa: BLE001 - sent back as text, re-raised in the parent
        return index, False, traceback.format_exc()


class _RayWorker:
    """A Ray actor holding one worker object."""

    def __init__(self, factory, init_args):
        self.error = None
        try:
            self.worker = factory(*init_args)
        except BaseException:  # noqa: BLE001 - reported by every task
            self.error = "worker factory failed:\n" + traceback.format_exc()

    def run(self, index, task):
        if self.error is not None:
            return index, False, self.error
        try:
            return index, True, self.worker(task)
        except Exception:  # noqa: BLE001
            return index, False, traceback.format_exc()


def split_chunks(items: list, count: int) -> list[list]:
    """`items` in `count` contiguous chunks of near-equal size (none empty)."""
    import numpy as np

    count = max(1, min(count, len(items)))
    bounds = np.linspace(0, len(items), count + 1).round().astype(int).tolist()
    return [items[a:b] for a, b in zip(bounds[:-1], bounds[1:]) if b > a]


class WorkerPool:
    """Evaluate tasks with worker objects built once per worker (see the module docstring).

    Use as a context manager::

        with WorkerPool(make_runner, workers=4, init_args=(scenario,)) as pool:
            fitnesses = pool.map(tasks, progress=lambda done, total: ...)
    """

    def __init__(
        self,
        factory: Callable[..., Any],
        workers: int = 1,
        init_args: Sequence[Any] = (),
        backend: str = "process",
        address: str | None = None,
    ) -> None:
        self.workers = check_workers(workers)
        self.backend = check_backend(backend)
        if self.backend == "process" and self.workers == 1:
            self.backend = "serial"
        self.factory = factory
        self.init_args = tuple(init_args)
        self.address = address
        self.restarts = 0
        self._worker: Any = None  # the in-process worker (serial)
        self._pool: concurrent.futures.ProcessPoolExecutor | None = None
        self._actors: list = []
        self._closed = False

    # -- life cycle ---------------------------------------------------------------------
    def __enter__(self) -> Self:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.terminate()

    def close(self) -> None:
        """Let the workers finish and exit; the pool cannot be used afterwards."""
        self._closed = True
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None
        self._stop_actors()
        self._worker = None

    def terminate(self) -> None:
        """Stop the workers at once; the pool cannot be used afterwards."""
        self._closed = True
        self._kill_processes()
        self._stop_actors()
        self._worker = None

    def _kill_processes(self) -> None:
        if self._pool is None:
            return
        processes = list(getattr(self._pool, "_processes", {}).values())
        self._pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            if process.is_alive():
                process.kill()
        for process in processes:
            process.join()
        self._pool = None

    def _stop_actors(self) -> None:
        if self._actors:
            import ray

            for actor in self._actors:
                ray.kill(actor)
            self._actors = []

    # -- evaluation ---------------------------------------------------------------------
    def map(self, tasks: Iterable[Any], progress: ProgressFn | None = None) -> list[Any]:
        """Results of ``worker(task)`` for every task, in task order.

        ``progress(done, total)`` is called in this process after each result arrives
        (and once with ``(0, total)`` before the first). Raises `TaskError` if a task
        failed (the lowest failing index when several did).
        """
        if self._closed:
            raise RuntimeError("WorkerPool is closed")
        items = list(tasks)
        total = len(items)
        if progress is not None:
            progress(0, total)
        if total == 0:
            return []
        if self.backend == "serial":
            return self._map_here(items, progress)
        try:
            if self.backend == "ray":
                outcomes = self._map_ray(items, progress)
            else:
                outcomes = self._map_processes(items, progress)
        except BaseException:
            # Ctrl-C, an error in progress(), a result that cannot be unpickled: the
            # workers may be busy with tasks nobody will collect, so stop them.
            self.terminate()
            raise
        failures = {i: text for i, (ok, text) in outcomes.items() if not ok}
        if failures:
            first = min(failures)
            raise TaskError(first, failures[first], total)
        return [outcomes[i][1] for i in range(total)]

    def map_chunked(self, items: Iterable[Any], chunks_per_worker: int = 4, progress: ProgressFn | None = None,
                    chunk_size: int | None = None) -> list[Any]:
        """`map` for workers that take a list of tasks and return a list of results (the
        batched engines): `items` are dealt out in contiguous chunks (`chunk_size` items
        each if given; else one chunk on the serial backend and `chunks_per_worker` per
        worker otherwise) and the results come back flat, in item order. Chunking changes
        no result when the worker's results do not depend on which tasks share its batch
        (the engines' guarantee). `progress(done, total)` counts items, as chunks finish
        (estimated evenly within them)."""
        items = list(items)
        if chunk_size is not None:
            count = -(-len(items) // max(1, chunk_size))
        else:
            count = 1 if self.backend == "serial" else self.workers * chunks_per_worker
        chunks = split_chunks(items, count)
        report = None
        if progress is not None:
            def report(done: int, total: int) -> None:
                progress(len(items) if done == total else round(done * len(items) / max(total, 1)), len(items))
        return [result for chunk in self.map(chunks, progress=report) for result in chunk]

    def _map_here(self, items: list[Any], progress: ProgressFn | None) -> list[Any]:
        total = len(items)
        if self._worker is None:
            try:
                self._worker = self.factory(*self.init_args)
            except Exception as error:
                raise TaskError(0, "worker factory failed:\n" + traceback.format_exc(), total) from error
        results = []
        for index, task in enumerate(items):
            try:
                results.append(self._worker(task))
            except Exception as error:
                raise TaskError(index, traceback.format_exc(), total) from error
            if progress is not None:
                progress(index + 1, total)
        return results

    def _executor(self) -> concurrent.futures.ProcessPoolExecutor:
        if self._pool is None:
            self._pool = concurrent.futures.ProcessPoolExecutor(
                max_workers=self.workers, mp_context=multiprocessing.get_context(_START_METHOD),
                initializer=_init_child, initargs=(self.factory, self.init_args, os.getpid()))
        return self._pool

    def _map_processes(self, items: list[Any], progress: ProgressFn | None) -> dict[int, tuple[bool, Any]]:
        total = len(items)
        outcomes: dict[int, tuple[bool, Any]] = {}
        for _ in range(MAX_RESTARTS + 1):
            pool = self._executor()
            broken = False
            try:
                futures = [pool.submit(_run_in_child, i, items[i]) for i in range(total) if i not in outcomes]
            except BrokenProcessPool:  # a worker died while the pool was idle, between two calls
                futures, broken = [], True
            for future in concurrent.futures.as_completed(futures):
                try:
                    index, ok, value = future.result()
                except BrokenProcessPool:
                    broken = True
                    continue
                outcomes[index] = (ok, value)
                if progress is not None:
                    progress(len(outcomes), total)
            if not broken:
                return outcomes
            # A worker process died: start fresh ones and rerun what did not come back.
            self._kill_processes()
            self.restarts += 1
        raise RuntimeError(f"worker processes died {MAX_RESTARTS + 1} times in one map call; giving up")

    def _map_ray(self, items: list[Any], progress: ProgressFn | None) -> dict[int, tuple[bool, Any]]:
        try:
            import ray
            from ray.util import ActorPool
        except ImportError:
            raise RuntimeError("the ray backend needs Ray: pip install -e '.[ray]'") from None
        if not self._actors:
            if not ray.is_initialized():
                # A local instance's workers import what this process imports (its sys.path);
                # a cluster's machines bring their own installation.
                runtime_env = None if self.address else {"env_vars": {"PYTHONPATH": os.pathsep.join(p for p in sys.path if p)}}
                ray.init(address=self.address, include_dashboard=False, log_to_driver=False, runtime_env=runtime_env)
            actor = ray.remote(max_restarts=MAX_RESTARTS, max_task_retries=MAX_RESTARTS)(_RayWorker)
            self._actors = [actor.remote(self.factory, self.init_args) for _ in range(self.workers)]
        pool = ActorPool(self._actors)
        outcomes: dict[int, tuple[bool, Any]] = {}
        for index, ok, value in pool.map_unordered(lambda a, item: a.run.remote(*item), list(enumerate(items))):
            outcomes[index] = (ok, value)
            if progress is not None:
                progress(len(outcomes), len(items))
        return outcomes
