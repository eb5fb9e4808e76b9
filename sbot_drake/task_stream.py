"""The task bookkeeping of a batched engine's run (experiment1/engine.py, experiment2/engine.py):
a list of trials streamed through K scene slots, each slot given the next pending task when
it starts and whenever its trial ends, and the outcomes collected in task order.

The engines differ in when a trial ends and how a scene is loaded; this holds only what
they share: which task each slot holds, the pending tasks, the outcomes, the progress
calls, and the recovery after a solver failure with several trials in flight (each rerun
alone, in the same engine, to find the one that failed).
"""
from __future__ import annotations

from collections import deque
from typing import Callable, Generic, Sequence, TypeVar

Task = TypeVar("Task")
Outcome = TypeVar("Outcome")


class TaskStream(Generic[Task, Outcome]):
    """`tasks` run through `slots` scene slots; `progress(done, total)` after each outcome."""

    def __init__(self, tasks: Sequence[Task], slots: int, progress: Callable[[int, int], None] | None = None):
        self.tasks = list(tasks)
        self.outcomes: list[Outcome | None] = [None] * len(self.tasks)
        self._pending = deque(range(len(self.tasks)))
        self._owner: list[int | None] = [None] * slots
        self._progress = progress
        self._done = 0

    def next_task(self, slot: int) -> Task | None:
        """The task `slot` runs next (None: nothing pending, the slot parks)."""
        index = self._pending.popleft() if self._pending else None
        self._owner[slot] = index
        return None if index is None else self.tasks[index]

    def task_of(self, slot: int) -> Task:
        return self.tasks[self._index_held(slot)]

    def finish(self, slot: int, outcome: Outcome) -> None:
        """Store the outcome of the trial `slot` holds (the slot then needs `next_task`)."""
        index = self._index_held(slot)
        self._owner[slot] = None
        self._store(index, outcome)

    def _index_held(self, slot: int) -> int:
        index = self._owner[slot]
        if index is None:
            raise ValueError(f"slot {slot} holds no task")
        return index

    def sole_trial(self) -> int | None:
        """The slot of the only trial left (in flight, nothing pending), else None."""
        in_flight = [s for s, index in enumerate(self._owner) if index is not None]
        return in_flight[0] if len(in_flight) == 1 and not self._pending else None

    def rerun_alone(self, run: Callable[[list[Task]], list[Outcome]]) -> list[Outcome | None]:
        """After a solver failure with several trials in flight: each in-flight trial rerun
        alone with `run`, then the pending ones together; returns the outcomes."""
        in_flight = [index for index in self._owner if index is not None]
        self._owner = [None] * len(self._owner)
        for index in in_flight:
            self._store(index, run([self.tasks[index]])[0])
        rest = list(self._pending)
        self._pending.clear()
        if rest:
            for index, outcome in zip(rest, run([self.tasks[k] for k in rest])):
                self._store(index, outcome)
        return self.outcomes

    def _store(self, index: int, outcome: Outcome) -> None:
        self.outcomes[index] = outcome
        self._done += 1
        if self._progress is not None:
            self._progress(self._done, len(self.tasks))
