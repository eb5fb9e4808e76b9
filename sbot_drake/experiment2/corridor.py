"""The world of one Experiment 2 trial (Sec. 5.1.1, Fig. 10): the 4 m x 1 m corridor with
the light bulbs at its far end, high temperature from the start up to x_Gamma and low
temperature beyond, three s-bots placed at random in the start area.

Our choices where the paper is silent (also in docs/CHOICES.md, "Experiment 2"):
- x_Gamma is drawn uniformly in X_GAMMA_RANGE = [1.5, 2.5] m per trial ("redefined randomly
  within certain limits"): at least 0.9 m of high temperature ahead of the start area, so
  individual phototaxis comes first, and at least 1.5 m of low temperature before the
  bulbs, so that crossing it unassembled costs strength.
- Start area x in [0.1, 0.6] m, y in [0.1, 0.9] m ("at one end of the corridor"), headings
  uniform in [-pi, pi), no two s-bots closer than 1 cm edge to edge, from the trial seed.
- x_M (Eq. 5) is the bulbs' x, 3.98 m (1 cm in front of the end wall's inner face).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sbot_drake import params
from sbot_drake.arenas import corridor_arena
from sbot_drake.scenario import RandomRobots, Scenario, ZoneSpec, draw_placement

ROBOTS = 3  # [paper] s-bots per trial
CYCLES = 600  # [paper] 60 s of 0.1 s cycles per trial
X_GAMMA_RANGE = (1.5, 2.5)  # m [choice]
START_AREA = (0.1, 0.6, 0.1, 0.9)  # m [choice] x_min, x_max, y_min, y_max
PROFILE = "fast"  # evolution runs in the fast profile (dt = 0.1 s) unless told otherwise
# The profiles an evolution can run in (`evolve-ctrnn --profile`): those the batched engine
# builds, both at fast's 0.1 s step; fast-wheels grips sideways as treels do (docs/CHOICES.md,
# "How the planar model drives"). A run, its screening, its post-evaluation's own trials and
# Fig. 13-15 and its verdict are all in the profile it was evolved in (`network_profile`).
EVOLUTION_PROFILES = ("fast", "fast-wheels")
X_M = corridor_arena().lights[0].x  # m: the light bulbs' x


def corridor_scenario(profile: str = PROFILE, robots: int = ROBOTS, zones=(), duration: float = CYCLES * params.CONTROL_PERIOD,
                      seed: int = 0) -> Scenario:
    """The corridor scenario with `robots` s-bots at random in the start area and the
    given temperature `zones` (ZoneSpec list; the low area of a trial is added per trial)."""
    x0, x1, y0, y1 = START_AREA
    return Scenario(profile=profile, duration=duration, seed=seed, noise=True, arena="corridor",
                    random_robots=[RandomRobots(count=robots, x_min=x0, x_max=x1, y_min=y0, y_max=y1)],
                    zones=list(zones), noise_generator="counter")


@dataclass(frozen=True)
class TrialSetup:
    """What a trial's seed decides: start poses (N, 3) [x (m), y (m), yaw (rad)], x_Gamma (m)."""

    seed: int
    poses: np.ndarray
    x_gamma: float

    def zones(self) -> list[tuple[float, float, int]]:
        """Temperature areas along x, (x_from, x_to, temperature): high, then low from x_Gamma."""
        return [(self.x_gamma, params.CORRIDOR_LENGTH, 0)]


def draw_trial(seed: int, robots: int = ROBOTS) -> TrialSetup:
    """Start poses and x_Gamma of the trial with `seed` (placement first, then x_Gamma)."""
    rng = np.random.default_rng(seed)
    poses = draw_placement(corridor_scenario(robots=robots), rng).poses
    return TrialSetup(int(seed), poses, float(rng.uniform(*X_GAMMA_RANGE)))


def zone_specs(zones) -> list[ZoneSpec]:
    """(x_from, x_to, temperature) areas as scenario zones spanning the corridor's width."""
    return [ZoneSpec(x_min=a, x_max=b, y_min=0.0, y_max=params.CORRIDOR_WIDTH, temperature=int(t)) for a, b, t in zones]


def network_profile(provenance: dict) -> str:
    """The profile a network was evolved in, from its provenance (a genotype's, parameters
    file's or run's settings): "profile", or `fast` for files written before runs had one
    (every run until 2026-12-18 evolved in fast). ValueError for a profile no evolution runs in."""
    profile = (provenance or {}).get("profile", PROFILE)
    if profile not in EVOLUTION_PROFILES:
        raise ValueError(f"profile {profile!r}: no evolution runs in it; the evolution profiles are "
                         f"{', '.join(EVOLUTION_PROFILES)}")
    return profile
