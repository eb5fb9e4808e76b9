"""The four behavioural phases of Sec. 5.2 (Fig. 13), recognised in a trial's trace.

The paper names them from the curves of Fig. 13; these are our operational definitions
(docs/CHOICES.md), computed from a trace (x, y, grips, speaker, gamma per cycle, as the
batched engine and the cluster record them):

1. individual phototaxis: every s-bot reaches the low temperature area (gamma 0) while
   still unconnected, having moved at least 0.5 m along the corridor from its start;
2. aggregation: after the first s-bot enters the low area, some s-bot in it sounds its
   loudspeaker and all three come within 0.4 m of each other (centre to centre, largest
   pairwise distance);
3. self-assembly: all three s-bots are joined in one swarm-bot (c = n) at some cycle while
   at least one of them is in the low area;
4. collective phototaxis: while all are joined, the swarm-bot's centre advances at least
   0.25 m along the corridor.
Distances in metres.
"""
from __future__ import annotations

import numpy as np

from sbot_drake.kernels.gripper import largest_swarmbot

PHASES = ("individual_phototaxis", "aggregation", "self_assembly", "collective_phototaxis")
MIN_INDIVIDUAL_ADVANCE = 0.5  # m
AGGREGATION_DISTANCE = 0.4  # m
MIN_COLLECTIVE_ADVANCE = 0.25  # m


def swarm_sizes(grips: np.ndarray) -> np.ndarray:
    """(T,) the largest swarm-bot at each cycle from grips (T, n) (gripped robot or -1)."""
    n = grips.shape[1]
    return np.array([largest_swarmbot(np.asarray(row, dtype=np.int64), 0, n) for row in grips])


FAR_END = 3.6  # m: "at the far end" of the corridor (the bulbs' wall stops a chassis' centre at 3.93 m)


def first_cycle(flags) -> int | None:
    """For (T,) per-cycle flags: the first cycle whose flag is true, or None if none is."""
    flags = np.asarray(flags, dtype=bool)
    return int(flags.argmax()) if flags.any() else None


def first_cycle_all(flags) -> int | None:
    """For (T, n) per-cycle, per-s-bot flags: the first cycle by which every s-bot's flag
    has been true at least once (the last s-bot's first such cycle), or None if one's never is."""
    flags = np.asarray(flags, dtype=bool)
    if not flags.any(axis=0).all():
        return None
    return int(flags.argmax(axis=0).max())


def has_cycles(trace) -> bool:
    """Whether `trace` (a TrialOutcome's) recorded any cycle: a trial whose solver failed
    before its first cycle was recorded has none (engine._after_solver_failure)."""
    return bool(trace) and len(trace.get("x", ())) > 0


def phases(trace: dict) -> dict[str, bool]:
    """Which of the four phases the trial shows (module docstring); none for a trial without
    a trace (one that diverged before its first cycle was recorded)."""
    if not has_cycles(trace):
        return dict.fromkeys(PHASES, False)
    x, y, grips, speaker, gamma = (np.asarray(trace[k]) for k in ("x", "y", "grips", "speaker", "gamma"))
    n = x.shape[1]
    sizes = swarm_sizes(grips)
    connected = grips >= 0
    for i in range(n):  # gripped robots are connected too
        connected[:, i] |= (grips == i).any(axis=1)
    cold = gamma < 0.5
    result = dict.fromkeys(PHASES, False)
    entries = [np.flatnonzero(cold[:, i]) for i in range(n)]
    if all(len(e) for e in entries):
        result["individual_phototaxis"] = all(
            not connected[: e[0] + 1, i].any() and x[e[0], i] - x[0, i] >= MIN_INDIVIDUAL_ADVANCE for i, e in enumerate(entries))
    if any(len(e) for e in entries):
        first = min(e[0] for e in entries if len(e))
        spread = np.max(np.hypot(x[:, :, None] - x[:, None, :], y[:, :, None] - y[:, None, :]), axis=(1, 2))
        signalling = (speaker & cold).any(axis=1)
        result["aggregation"] = bool(signalling[first:].any() and (spread[first:] <= AGGREGATION_DISTANCE).any())
    joined = sizes >= n
    result["self_assembly"] = bool((joined & cold.any(axis=1)).any())
    if joined.any():
        centre = x.mean(axis=1)
        runs = np.flatnonzero(joined)
        # advance of the centre over the cycles spent joined (from the first joined cycle)
        result["collective_phototaxis"] = bool(centre[runs].max() - centre[runs[0]] >= MIN_COLLECTIVE_ADVANCE)
    return result


def transitions(trace: dict) -> dict[str, list[list[int]]]:
    """Per s-bot, the cycles at which it enters a low ('to_low') or a high ('to_high') area."""
    gamma = np.asarray(trace["gamma"]) >= 0.5
    change = np.diff(gamma.astype(int), axis=0)
    return {"to_low": [list(map(int, np.flatnonzero(change[:, i] < 0) + 1)) for i in range(gamma.shape[1])],
            "to_high": [list(map(int, np.flatnonzero(change[:, i] > 0) + 1)) for i in range(gamma.shape[1])]}
