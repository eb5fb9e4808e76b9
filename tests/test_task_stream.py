"""The task bookkeeping both batched engines share (task_stream.py): tasks through slots,
outcomes in task order, parking, progress, and the rerun-alone recovery."""
from __future__ import annotations

import pytest

from sbot_drake.task_stream import TaskStream


def test_tasks_fill_slots_in_order_and_outcomes_come_back_in_task_order():
    calls = []
    stream = TaskStream(["a", "b", "c"], slots=2, progress=lambda done, total: calls.append((done, total)))
    assert [stream.next_task(0), stream.next_task(1)] == ["a", "b"]
    stream.finish(1, "B")  # slot 1 ends first and is refilled with the next task
    assert stream.next_task(1) == "c"
    assert stream.task_of(1) == "c"
    stream.finish(0, "A")
    assert stream.next_task(0) is None  # nothing pending: slot 0 parks
    assert stream.sole_trial() == 1
    stream.finish(1, "C")
    assert stream.outcomes == ["A", "B", "C"]
    assert calls == [(1, 3), (2, 3), (3, 3)]


def test_sole_trial_needs_one_in_flight_and_none_pending():
    stream = TaskStream([1, 2, 3], slots=2)
    stream.next_task(0)
    assert stream.sole_trial() is None  # two still pending
    stream.next_task(1)
    assert stream.sole_trial() is None  # two in flight, one pending


def test_a_parked_slot_cannot_finish():
    stream = TaskStream([1], slots=2)
    stream.next_task(0)
    assert stream.next_task(1) is None
    with pytest.raises(ValueError, match="slot 1 holds no task"):
        stream.finish(1, "x")
    with pytest.raises(ValueError, match="slot 1 holds no task"):
        stream.task_of(1)


def test_rerun_alone_runs_each_in_flight_task_alone_then_the_pending_together():
    runs = []

    def run(tasks):
        runs.append(list(tasks))
        return [t * 10 for t in tasks]

    calls = []
    stream = TaskStream([1, 2, 3, 4, 5], slots=2, progress=lambda done, total: calls.append(done))
    stream.next_task(0)
    stream.next_task(1)
    stream.finish(0, 10)
    stream.next_task(0)  # slots hold tasks 3 and 2; 4 and 5 pending
    assert stream.rerun_alone(run) == [10, 20, 30, 40, 50]
    assert runs == [[3], [2], [4, 5]]
    assert calls == [1, 2, 3, 4, 5]
