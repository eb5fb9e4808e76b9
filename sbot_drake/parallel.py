"""A deterministic worker pool for simulator-driven evaluation (no Drake in here).

A Drake diagram cannot be pickled, and pydrake never frees a diagram that holds Python
systems (REFERENCE.md sec. 5). So a worker must build its simulator once and then run many
tasks with it. `WorkerPool` does exactly that:

* ``factory(*init_args)`` builds one *worker* object: any object with
  ``__call__(task) -> result`` (e.g. a wrapper around a `TrialRunner`). ``factory``,
  ``init_args``, every task and every result must be picklable when ``workers > 1``, and
  ``factory`` must be importable (a module-level callable), because the children are
  started with the "spawn" method (the only start method that is safe with pydrake).
* ``workers == 1``: everything runs in the calling process; the worker is built lazily on
  the first task and reused by every later `map` call.
* ``workers > 1``: a `multiprocessing` pool of that many spawned processes; each builds its
  worker once, in the process initializer, and keeps it for the life of the pool (i.e. of
  the ``with`` block), across `map` calls.

Determinism: `map` returns results in task order, and the pool adds no randomness of its
own; a task must carry its own seed. So the results do not depend on the number of
workers, nor on which process ran which task.

Errors: an exception raised by a task (or by the factory) is re-raised in the parent as a
`TaskError` naming the task's index, with the original traceback text in the message. With
several workers, `map` waits for the other tasks of the call to finish and then reports the
failure with the lowest index, i.e. the same failure a single worker would have reported.
Ctrl-C (KeyboardInterrupt) in the parent terminates the children; the children themselves
ignore SIGINT so that only the parent decides.
"""
from __future__ import annotations

import multiprocessing
import multiprocessing.pool
import os
import signal
import traceback
from collections.abc import Callable, Iterable, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # typing.Self is Python >= 3.11; the package supports 3.10
    from typing import Self

ProgressFn = Callable[[int, int], None]
"""progress(done, total): called in the parent each time a task's result arrives."""

_START_METHOD = "spawn"

# The worker object of a child process, built once by `_init_child`, and the traceback text
# of the factory's failure if building it failed (a raising initializer would make
# multiprocessing.Pool respawn the process forever, so the failure is kept and reported
# by every task instead).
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
    """The default number of worker processes: ``os.cpu_count()``, at least 1."""
    return max(1, os.cpu_count() or 1)


def check_workers(workers: int) -> int:
    """``workers`` as an int, or ValueError unless it is an integer >= 1."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    return workers


def _init_child(factory: Callable[..., Any], init_args: tuple) -> None:
    """Process initializer: ignore Ctrl-C (the parent terminates us) and build the worker."""
    global _CHILD_WORKER, _CHILD_INIT_ERROR
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        _CHILD_WORKER = factory(*init_args)
    except BaseException:  # noqa: BLE001 - reported to the parent by every task
        _CHILD_INIT_ERROR = traceback.format_exc()


def _run_in_child(item: tuple[int, Any]) -> tuple[int, bool, Any]:
    """Run one task in a child: (index, ok, result or traceback text)."""
    index, task = item
    if _CHILD_INIT_ERROR is not None:
        return index, False, "worker factory failed:\n" + _CHILD_INIT_ERROR
    try:
        return index, True, _CHILD_WORKER(task)
    except Exception:  # noqa: BLE001 - sent back as text, re-raised in the parent
        return index, False, traceback.format_exc()


class WorkerPool:
    """Evaluate tasks with worker objects built once per process (see the module docstring).

    Use as a context manager::

        with WorkerPool(make_runner, workers=4, init_args=(scenario,)) as pool:
            fitnesses = pool.map(tasks, progress=lambda done, total: ...)

    ``chunksize`` is how many tasks a child takes at a time (1 suits long tasks such as
    simulated trials; larger values cut the overhead of very short tasks).
    """

    def __init__(
        self,
        factory: Callable[..., Any],
        workers: int = 1,
        init_args: Sequence[Any] = (),
        chunksize: int = 1,
    ) -> None:
        self.workers = check_workers(workers)
        if isinstance(chunksize, bool) or not isinstance(chunksize, int) or chunksize < 1:
            raise ValueError(f"chunksize must be an integer >= 1, got {chunksize!r}")
        self.factory = factory
        self.init_args = tuple(init_args)
        self.chunksize = chunksize
        self._worker: Any = None  # the in-process worker (workers == 1)
        self._pool: multiprocessing.pool.Pool | None = None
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
        """Let the children finish and exit; the pool cannot be used afterwards."""
        self._closed = True
        if self._pool is not None:
            self._pool.close()
            self._pool.join()
            self._pool = None
        self._worker = None

    def terminate(self) -> None:
        """Stop the children at once; the pool cannot be used afterwards."""
        self._closed = True
        if self._pool is not None:
            self._pool.terminate()
            self._pool.join()
            self._pool = None
        self._worker = None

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
        if self.workers == 1:
            return self._map_here(items, progress)
        return self._map_children(items, progress)

    def _map_here(self, items: list[Any], progress: ProgressFn | None) -> list[Any]:
        total = len(items)
        if self._worker is None:
            try:
                self._worker = self.factory(*self.init_args)
            except Exception as error:
                raise TaskError(
                    0, "worker factory failed:\n" + traceback.format_exc(), total
                ) from error
        results = []
        for index, task in enumerate(items):
            try:
                results.append(self._worker(task))
            except Exception as error:
                raise TaskError(index, traceback.format_exc(), total) from error
            if progress is not None:
                progress(index + 1, total)
        return results

    def _ensure_pool(self) -> multiprocessing.pool.Pool:
        if self._pool is None:
            context = multiprocessing.get_context(_START_METHOD)
            self._pool = context.Pool(
                processes=self.workers,
                initializer=_init_child,
                initargs=(self.factory, self.init_args),
            )
        return self._pool

    def _map_children(self, items: list[Any], progress: ProgressFn | None) -> list[Any]:
        total = len(items)
        pool = self._ensure_pool()
        results: list[Any] = [None] * total
        failures: dict[int, str] = {}
        done = 0
        try:
            for index, ok, value in pool.imap_unordered(
                _run_in_child, enumerate(items), chunksize=self.chunksize
            ):
                if ok:
                    results[index] = value
                else:
                    failures[index] = value
                done += 1
                if progress is not None:
                    progress(done, total)
        except BaseException:
            # Ctrl-C, a result that cannot be unpickled, an error in progress(): the
            # children may be busy with tasks nobody will collect, so stop them.
            self.terminate()
            raise
        if failures:
            first = min(failures)
            raise TaskError(first, failures[first], total)
        return results
