"""Counter-based uniform noise for Experiment 2: a pure function of (trial seed, control
step, robot, channel), so a trial sees the same noise whatever else runs beside it (other
scenes of a batch, another worker process) and whenever it is replayed.

Each draw is SplitMix64 (Steele et al. 2014) applied to the counter, chained through the
seed, the step and the (robot, channel) index, mapped to [-1, 1) with 53 bits. About 20 ns
a draw, against ~18 us for one numpy Philox generator per step (scene.draw_noise, which
Experiment 1 keeps so that its committed results stay as they were).
"""
from __future__ import annotations

import numpy as np

from sbot_drake.kernels import kernel

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)


@kernel
def splitmix64(x):
    """SplitMix64's finaliser of x + golden ratio (uint64 in, uint64 out)."""
    z = x + _GOLDEN
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    return z ^ (z >> np.uint64(31))


@kernel
def uniform_draw(seed, step, index):
    """One uniform number in [-1, 1) from (seed, step, index), all non-negative ints."""
    h = splitmix64(np.uint64(seed))
    h = splitmix64(h ^ np.uint64(step))
    h = splitmix64(h ^ np.uint64(index))
    return (h >> np.uint64(11)) * (2.0 / 9007199254740992.0) - 1.0


@kernel
def fill_draws(seeds, steps, robots_per_scene, first_robot, out):
    """out (R, W): draw (r, c) = uniform_draw(seeds[s], steps[s], (first_robot[s] + r mod n) W + c)
    for robot r of scene s = r // robots_per_scene: robot i of a trial draws the same
    numbers in every slot. seeds, steps (S,) ints; first_robot (S,) usually 0."""
    width = out.shape[1]
    for r in range(out.shape[0]):
        s = r // robots_per_scene
        robot = first_robot[s] + r % robots_per_scene
        for c in range(width):
            out[r, c] = uniform_draw(seeds[s], steps[s], robot * width + c)


def draw_counter_noise(seed: int, step: int, num_robots: int, width: int) -> np.ndarray:
    """(num_robots, width) draws in [-1, 1) of one trial at control step `step`."""
    out = np.empty((num_robots, width))
    fill_draws(np.array([seed], dtype=np.uint64), np.array([step], dtype=np.uint64), max(num_robots, 1),
               np.zeros(1, dtype=np.int64), out)
    return out
