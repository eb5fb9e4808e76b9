"""Experiment 2 trials on the per-s-bot cluster diagram (sbot_drake.diagram): what users see,
export and replay, in any profile (`fast` or `fast-wheels` as in evolution, `planar`, `3d`
and the other of those two for transfer).

`ClusterCorridor(profile).run(parameters, seed)` runs the same trial as the batched engine
(same placement and x_Gamma from the seed, same counter-based noise) with one CtrnnController
per s-bot and returns the engine's `TrialOutcome`, so both can be compared and reported alike.
Not bit for bit: traction and the turret mode are read at other instants
(controllers/ctrnn.py), and an evolved network's paths part by 1 cm within a few seconds, so
on one seed the outcomes may differ; over many trials the rates agree within sampling error
(`experiments/cluster_vs_engine.py`; docs/EXPERIMENT2_NOTES.md, section 11).
"""
from __future__ import annotations

import numpy as np

from sbot_drake import params
from sbot_drake.actuators.gripper import GripperStatus
from sbot_drake.experiment2 import corridor
from sbot_drake.experiment2.engine import TrialOutcome
from sbot_drake.experiment2.fitness import INITIAL_STRENGTH, phototaxis, trial_fitness
from sbot_drake.kernels.gripper import NO_TARGET, largest_swarmbot
from sbot_drake.scenario import Ctrnn
from sbot_drake.signals import Command
from sbot_drake.trial import TrialRunner


def cluster_scenario(profile: str = corridor.PROFILE, genotype_file: str = "", zones=(), cycles: int = corridor.CYCLES,
                     seed: int = 0):
    """The corridor scenario with three CTRNN s-bots (the network from `genotype_file`, if
    given) and temperature `zones` [(x_from, x_to, T)] (empty: set per trial)."""
    scenario = corridor.corridor_scenario(profile=profile, zones=corridor.zone_specs(zones),
                                          duration=cycles * params.CONTROL_PERIOD, seed=seed)
    scenario.random_robots[0].controller = Ctrnn(genotype=str(genotype_file))
    return scenario


def _largest_group(edges, n: int) -> int:
    """c of Eq. 4 from the final (gripper, target) edges (targets >= n: not an s-bot),
    by the batched engine's kernel."""
    grips = np.full(n, NO_TARGET, dtype=np.int64)
    for gripper, target in edges:
        if target < n:
            grips[gripper] = target
    return int(largest_swarmbot(grips, 0, n))


class ClusterCorridor:
    """A TrialRunner of the cluster corridor in `profile`, built once; networks and zones are
    context data set per trial."""

    def __init__(self, profile: str = corridor.PROFILE, robots: int = corridor.ROBOTS):
        self.profile = profile
        self.n = robots
        self.runner = TrialRunner(cluster_scenario(profile))

    def _prepare(self, parameters, seed: int, zones):
        """Set the trial's zones (`zones`, or the seed's) and network; (its setup, the zones)."""
        setup = corridor.draw_trial(seed, self.n)
        areas = setup.zones() if zones is None else zones
        self.runner.set_zones([(a, b, -1.0, params.CORRIDOR_WIDTH + 1.0, t) for a, b, t in areas])
        self.runner.set_controller_parameter("ctrnn", np.asarray(parameters, dtype=float))
        return setup, areas

    def record(self, parameters, seed: int, cycles: int = corridor.CYCLES, zones=None):
        """The same trial as `run`, as the TrialRunner's whole record (poses, commands, gripper,
        events per control step), for analyses that need more than the outcome's trace."""
        self._prepare(parameters, seed, zones)
        return self.runner.run(seed=seed, duration=cycles * params.CONTROL_PERIOD)

    def run(self, parameters, seed: int, cycles: int = corridor.CYCLES, zones=None) -> TrialOutcome:
        """One trial with network `parameters` (225 numbers); zones [(x_from, x_to, T)] or None
        (the seed's: low from x_Gamma). The outcome's trace has x, y, yaw (chassis heading,
        rad, wrapped), turret (its angle on the chassis, rad, wrapped), e, grips, speaker,
        gripper_on, wheels and gamma per cycle, as the batched engine's."""
        setup, areas = self._prepare(parameters, seed, zones)
        strengths = []
        controllers = [s.controller for s in self.runner.simulation.sbots]

        def on_step(runner, k):
            # the controllers decided cycle k just before t_k: their strength is e_{k+1}
            strengths.append([c.GetOutputPort("strength").Eval(c.GetMyContextFromRoot(runner.context))[0] for c in controllers])

        record = self.runner.run(seed=seed, duration=cycles * params.CONTROL_PERIOD, on_step=on_step)
        e = np.vstack([np.full(self.n, INITIAL_STRENGTH), np.array(strengths)])[: len(record.times)]
        x = record.poses[:, :, 0]
        x_i = setup.poses[:, 0]
        diverged = not record.ok
        e_final = e[-1]
        d = phototaxis(x_i, x[-1], setup.x_gamma, corridor.X_M)
        c = _largest_group(record.final_edges, self.n)
        grips = np.where(record.gripper[:, :, 0] == GripperStatus.CONNECTED, record.gripper[:, :, 1], -1).astype(int)
        gamma = np.array([[next((t for a, b, t in reversed(areas) if a <= xi < b), 1) for xi in row] for row in x], dtype=float)
        yaw = record.poses[:, :, 2]
        turret = np.angle(np.exp(1j * (record.poses[:, :, 3] - yaw)))
        trace = dict(x=x, y=record.poses[:, :, 1], yaw=yaw, turret=turret, e=e, grips=grips,
                     speaker=record.commands[:, :, Command.SPEAKER] > 0.5,
                     gripper_on=record.commands[:, :, Command.GRIPPER_CLOSE] > 0.5,
                     wheels=record.commands[:, :, [Command.LEFT, Command.RIGHT]], gamma=gamma)
        fitness = 0.0 if diverged else trial_fitness(d, e_final, c)
        return TrialOutcome(seed, None, fitness, d, e_final, c, x_i, x[-1], setup.x_gamma,
                            record.status, record.failure, trace)
