"""The turret motor's set-point (kernels/turret.py): the commanded angle on the chassis,
reached the short way; the symbolic drive (actuators/drive.py) computes the same; and the
numba cache is named by the package's source digest (kernels/__init__.py)."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from sbot_drake.actuators.drive import make_drive
from sbot_drake.kernels import CACHE_DIR, source_digest
from sbot_drake.kernels.turret import motor_setpoint
from sbot_drake.signals import NUM_COMMANDS, Command

CASES = [(0.0, 1.0, 120.085), (0.0, 0.3, -47.2), (1.2, -5.0, 0.4), (-2.0, 2.9, 0.0), (0.0, 0.0, 0.0), (0.5, 0.49, 0.0)]


@pytest.mark.parametrize("command, motor, bearing", CASES)
def test_setpoint_puts_the_turret_at_the_command_the_short_way(command, motor, bearing):
    m_d = motor_setpoint(command, motor, bearing)
    assert math.remainder(m_d + bearing - command, 2 * math.pi) == pytest.approx(0.0, abs=1e-9)  # turret at c
    assert abs(m_d - motor) <= math.pi + 1e-12  # never more than half a turn


def test_setpoint_is_the_command_itself_when_the_bearing_never_turned():
    # Experiment 1 (turret never freed, motor tracking): bit for bit the command
    for command, motor in [(0.7, 0.65), (-3.0, -2.5), (12.0, 11.2), (0.0, 0.0)]:
        assert motor_setpoint(command, motor, 0.0) == command


def test_an_unwound_bearing_is_taken_the_short_way():
    # 19 turns and a bit on the bearing, motor at 1 rad: align by turning -1.70 rad, not -121
    assert motor_setpoint(0.0, 1.0, 120.085) == pytest.approx(1.0 - (1.0 + 120.085 - 19 * 2 * math.pi))


@pytest.mark.parametrize("servo_drive", [True, False])
def test_symbolic_drive_uses_the_same_setpoint(servo_drive):
    num_state = 8 if servo_drive else 6
    q_index = {"turret_joint": 0, "turret_release": 1, "yaw": 2}
    drive = make_drive(SimpleNamespace(q_index=q_index), servo_drive, num_state)
    context = drive.CreateDefaultContext()
    rng = np.random.default_rng(3)
    for command, motor, bearing in CASES + [tuple(rng.uniform(-40, 40, 3)) for _ in range(20)]:
        for free in (0.0, 1.0):
            u = np.zeros(NUM_COMMANDS + num_state)
            u[Command.TURRET_ANGLE], u[Command.TURRET_FREE] = command, free
            u[NUM_COMMANDS + 0], u[NUM_COMMANDS + 1] = motor, bearing
            drive.get_input_port(0).FixValue(context, u)
            expected = motor if free else motor_setpoint(command, motor, bearing)
            assert drive.get_output_port(0).Eval(context)[0] == pytest.approx(expected, abs=1e-12)


def test_numba_cache_is_named_by_the_source_digest(tmp_path):
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "b.py").write_text("y = 2\n")
    before = source_digest(tmp_path)
    assert source_digest(tmp_path) == before
    (tmp_path / "b.py").write_text("y = 3\n")  # a constant another kernel compiles in
    assert source_digest(tmp_path) != before
    assert CACHE_DIR.endswith(f"numba-{source_digest()}")


def test_stale_numba_caches_of_other_versions_are_pruned(tmp_path):
    import os
    import time

    from sbot_drake.kernels import prune_stale_caches

    current, old, recent = (tmp_path / f"numba-{c * 16}" for c in "abc")
    unrelated = tmp_path / "numba-not-a-digest"
    for path in (current, old, recent, unrelated):
        (path / "module").mkdir(parents=True)
    month_ago = time.time() - 30 * 86400
    for path in (current, old, unrelated):
        os.utime(path, (month_ago, month_ago))
    assert prune_stale_caches(str(current), max_age_days=7) == [str(old)]
    assert current.is_dir() and recent.is_dir() and unrelated.is_dir() and not old.exists()
