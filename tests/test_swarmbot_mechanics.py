"""A swarm-bot's mechanics across profiles (sbot_drake/experiment2/swarmbot_mechanics.py;
docs/EXPERIMENT2_NOTES.md, sections 3 and 7: the 3d transfer gap). Straight pulls agree
between `fast` and `3d`; members pulling across the swarm-bot's motion are resisted far
more by 3d's wheels (Coulomb friction sideways) than by the planar servos (the drive's
slope sideways). The second test pins that
known gap: if it fails, the gap has changed and that note must be measured again. The
third: fast-wheels' wheels close most of it (not the wide fan), at fast's time step."""
from __future__ import annotations

import numpy as np
import pytest

from sbot_drake import params
from sbot_drake.experiment2.swarmbot_mechanics import PATTERNS, assembled_motion, pull


@pytest.mark.parametrize("name", ["aligned", "dragged", "tug"])
def test_straight_pulls_agree_between_fast_and_3d(name):
    fast, three_d = pull(PATTERNS[name], "fast"), pull(PATTERNS[name], "3d")
    assert fast.connections == three_d.connections == 2
    assert three_d.speed == pytest.approx(fast.speed, rel=0.03)
    assert fast.speed > 0.05


def test_members_pulling_sideways_are_resisted_more_in_3d():
    fast, three_d = pull(PATTERNS["fan"], "fast"), pull(PATTERNS["fan"], "3d")
    np.testing.assert_allclose(three_d.headings, fast.headings, atol=3.0)  # the same formation in both
    assert fast.speed > 0.8 * params.MAX_LINEAR_SPEED
    assert three_d.speed < 0.8 * fast.speed


@pytest.mark.parametrize("name", ["fan", "dragged sideways"])
def test_fast_wheels_resists_sideways_pulls_as_3d_does(name):
    # fast-wheels' wheels hold sideways by Coulomb friction, as 3d's do, at fast's 0.1 s
    # step (docs/CHOICES.md, "How the planar model drives"): the fan that 3d slows to 0.092
    # m/s against fast's 0.133, and the s-bot dragged across its treels (0.078 against 0.100).
    wheels, three_d = pull(PATTERNS[name], "fast-wheels"), pull(PATTERNS[name], "3d")
    assert wheels.connections == three_d.connections == 2
    np.testing.assert_allclose(wheels.headings, three_d.headings, atol=3.0)
    assert wheels.speed == pytest.approx(three_d.speed, rel=0.06)


def hand_made_trace(T=6):
    """Three s-bots moving at 0.1 m/s along x, one swarm-bot from cycle 3, their treel axes
    10, 10 (driving backwards) and 60 deg off the corridor's axis."""
    x = np.tile(np.arange(T)[:, None] * 0.01, (1, 3)) - np.array([0.0, 0.12, 0.24])  # 0.1 m/s along x
    grips = np.full((T, 3), -1)
    grips[3:, 1], grips[3:, 2] = 0, 1  # one swarm-bot from cycle 3
    yaw = np.tile(np.radians([10.0, 170.0, -120.0]), (T, 1))
    return dict(x=x, y=np.full((T, 3), 0.5), yaw=yaw, grips=grips)


def test_assembled_motion_on_a_hand_made_trace():
    speed, angle = assembled_motion(hand_made_trace())
    np.testing.assert_allclose(speed, np.full(3, 0.1))
    np.testing.assert_allclose(angle, np.tile([10.0, 10.0, 60.0], 3), atol=1e-9)


def test_post_evaluation_summarises_and_reports_swarmbot_motion():
    from types import SimpleNamespace

    from sbot_drake.experiment2.postevaluate import swarmbot_motion
    from sbot_drake.experiment2.report import _swarmbot_cell

    apart = hand_made_trace()
    apart["grips"] = np.full((6, 3), -1)
    summary = swarmbot_motion([SimpleNamespace(trace=hand_made_trace()), SimpleNamespace(trace=apart)])
    assert summary["trials"] == 1 and summary["cycles"] == 3
    assert summary["mean_speed"] == pytest.approx(0.1) and summary["moving_share"] == 1.0
    assert summary["axis_median_deg"] == pytest.approx(10.0)
    assert _swarmbot_cell(summary) == "10.0 cm/s, 100% of its cycles, 10 deg (1 trials)"
    assert _swarmbot_cell(swarmbot_motion([SimpleNamespace(trace=apart)])) == "none formed"
    # a trial whose solver failed has no trace (engine._after_solver_failure): it counts as none
    assert swarmbot_motion([SimpleNamespace(trace={}), SimpleNamespace(trace=hand_made_trace())])["trials"] == 1
    assert _swarmbot_cell(None) == "-"  # a post-evaluation made before this was recorded
