"""Benchmark of the evaluation engine (`sbot-drake bench --suite evaluation [--quick]`).

Cases (rows of the JSON list; times from one run on this machine, CPU time of this process
unless the case says wall):
  a_batched         trial-seconds per CPU-second of K-scene batches (3 s-bots, fast profile,
                    Experiment 2's sensors and a CTRNN with random genotypes), beside
  a_bare_plant      the same K scenes' plants alone, fixed servo set-points (the baseline)
  b_single          one trial alone (K = 1): real-time factor
  c_generation      one Experiment 2 generation (population x 5 trials x 60 s), wall time,
                    with 1 and 2 process workers (--quick: 10 genotypes)
  d_transport_30    Experiment 1's 30 trials (planar, 6 s-bots + prey) with 2 workers, wall,
                    on the per-s-bot cluster and on the batched engine (experiment1/engine.py)
  d_assembly_generation  one evolve-assembly generation (fast; 30 genotypes x 3 trials of
                    40 s, 4 s-bots), 1 worker, on both as well
  e_cost_per_robot  CPU microseconds per robot-step for K = 1, 4, 16, 64
"""
from __future__ import annotations

import time

import numpy as np

from sbot_drake import params
from sbot_drake.experiment2 import corridor
from sbot_drake.experiment2.genotype import ENCODING, decode_genotype

CYCLE_S = 0.1


def _tasks(count: int, cycles: int = corridor.CYCLES, seed: int = 0):
    from sbot_drake.experiment2.engine import TrialTask

    rng = np.random.default_rng(seed)
    return [TrialTask(decode_genotype(ENCODING.random(rng)).flat(), seed=1000 + k, cycles=cycles) for k in range(count)]


def _row(case, robots, scenes, workers, sim_s, wall_s, cpu_s, **extra) -> dict:
    return {"case": case, "robots": robots, "scenes": scenes, "workers": workers, "sim_s": sim_s, "wall_s": round(wall_s, 3),
            "cpu_s": round(cpu_s, 3), "trial_s_per_cpu_s": round(sim_s / cpu_s, 1) if cpu_s else None,
            "realtime_factor": round(sim_s / wall_s, 1) if wall_s else None, **extra}


def batched(scenes: int, trials: int, cycles: int = corridor.CYCLES, case: str = "a_batched") -> dict:
    from sbot_drake.experiment2.engine import BatchedCorridor

    engine = BatchedCorridor(scenes)
    tasks = _tasks(trials, cycles)
    engine.run(tasks[:1])  # compile the kernels, warm the caches
    wall, cpu = time.perf_counter(), time.process_time()
    engine.run(tasks)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    sim_s = trials * cycles * CYCLE_S
    return _row(case, corridor.ROBOTS, scenes, 1, sim_s, wall, cpu,
                us_per_robot_step=round(cpu / (trials * cycles * corridor.ROBOTS) * 1e6, 1))


def bare_plant(scenes: int, cycles: int = corridor.CYCLES) -> dict:
    """The same K plants with constant set-points (every s-bot driving a slow arc)."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    from sbot_drake.world import add_world, place_bodies, prepare_context

    builder = DiagramBuilder()
    worlds = []
    scenario = corridor.corridor_scenario()
    for s in range(scenes):
        world = add_world(builder, scenario, sampled_outputs=True)
        world.plant.set_name(f"scene{s}/plant")
        world.scene_graph.set_name(f"scene{s}/scene_graph")
        worlds.append(world)
        for robot in world.robots:
            source = builder.AddSystem(ConstantVectorSource(np.array([0, 0, 0, 0, 0, 0.05, 0.0, 0.5])))
            builder.Connect(source.get_output_port(0), world.plant.get_desired_state_input_port(robot.instance))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    setup = corridor.draw_trial(3)
    for world in worlds:
        prepare_context(world, context)
        place_bodies(world, context, setup.poses)
    simulator = Simulator(diagram, context)
    simulator.Initialize()
    wall, cpu = time.perf_counter(), time.process_time()
    for j in range(cycles):
        simulator.AdvanceTo((j + 0.5) * CYCLE_S)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return _row("a_bare_plant", corridor.ROBOTS, scenes, 1, scenes * cycles * CYCLE_S, wall, cpu)


def generation(workers: int, population: int) -> dict:
    from sbot_drake.experiment2.evaluation import EvaluationSettings, make_evaluator

    import resource

    rng = np.random.default_rng(5)
    genotypes = [ENCODING.random(rng) for _ in range(population)]
    children, own = resource.getrusage(resource.RUSAGE_CHILDREN), time.process_time()
    with make_evaluator("process", EvaluationSettings(run_seed=1), workers) as evaluator:  # 1 worker: in-process
        evaluator.evaluate(genotypes[:workers], 0)  # start the workers and compile
        wall = time.perf_counter()
        evaluator.evaluate(genotypes, 1)
        wall = time.perf_counter() - wall
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (children.ru_utime + children.ru_stime) + time.process_time() - own
    return _row("c_generation", corridor.ROBOTS, 16, workers, population * 5 * corridor.CYCLES * CYCLE_S, wall, cpu,
                population=population, note="cpu_s: this process and the workers' whole lives (start-up, warm-up included)")


class ClusterArenaWorker:
    """The reference the batched engine is measured against: Experiment 1's trials on the
    per-s-bot cluster (trial.TrialRunner), one trial per task, as before the batched engine.
    Task: (trial index, seed, perceptron weights or None) -> the trial's `_fingerprint`;
    `stop`: end trials when the prey reaches the target zone."""

    def __init__(self, scenario, stop: bool):
        from sbot_drake.experiment1.setup import stop_in_target_zone
        from sbot_drake.trial import TrialRunner

        self.runner = TrialRunner(scenario)
        self.stop = stop_in_target_zone if stop else None

    def __call__(self, task):
        trial, seed, weights = task
        if weights is not None:
            self.runner.set_controller_parameter("weights", weights)
        record = self.runner.run(seed=seed, stop=self.stop)
        return _fingerprint(record)


class BatchedArenaWorker:
    """The same tasks, chunked, on the batched engine (experiment1/engine.py, `scenes`
    scenes): a list of tasks -> the list of their fingerprints."""

    def __init__(self, scenario, stop: bool, scenes: int):
        from sbot_drake.experiment1.engine import BatchedArena
        from sbot_drake.experiment1.setup import prey_in_target_zone

        self.engine = BatchedArena(scenario, scenes, stop=(lambda scene: prey_in_target_zone(scene.prey_xy)) if stop else None)

    def __call__(self, tasks):
        from sbot_drake.experiment1.engine import ArenaTask

        outcomes = self.engine.run([ArenaTask(seed, None if w is None else tuple(w)) for _, seed, w in tasks])
        return [_fingerprint(o.record) for o in outcomes]


def _fingerprint(record) -> tuple:
    """What two runs of a trial must agree on: simulated seconds, events, the final poses."""
    return float(record.times[-1]), tuple(record.events), record.poses[-1].tobytes(), record.status


def _experiment1_case(case: str, scenario, tasks, workers: int, engine: str, stop: bool, scenes: int, **extra) -> tuple[dict, list]:
    import resource

    from sbot_drake.parallel import WorkerPool

    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    own = time.process_time()
    wall = time.perf_counter()
    if engine == "cluster":
        with WorkerPool(ClusterArenaWorker, workers, (scenario, stop)) as pool:
            prints = pool.map(tasks)
    else:
        with WorkerPool(BatchedArenaWorker, workers, (scenario, stop, scenes)) as pool:
            prints = pool.map_chunked(tasks)
    wall = time.perf_counter() - wall
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (children.ru_utime + children.ru_stime) + time.process_time() - own
    sim_s = round(sum(p[0] for p in prints), 1)
    row = _row(case, scenario.num_robots, scenes if engine == "batched" else 1, workers, sim_s, wall, cpu, engine=engine,
               trials=len(tasks), profile=scenario.profile, note="cpu_s and wall_s include the workers' start-up", **extra)
    return row, prints


def experiment1(quick: bool = False) -> list[dict]:
    """Experiment 1 on the per-s-bot cluster and on the batched engine, the same trials, in
    one run: (d) the 30 transport trials (planar, 2 workers) and (d) one evolve-assembly
    generation (fast, 30 genotypes x 3 trials of 40 s, 1 worker). Rows say whether both
    engines gave the same trials (simulated time, events, final poses)."""
    import numpy as np

    from sbot_drake.controllers.weights import ASSEMBLY_ENCODING
    from sbot_drake.evolution import trial_seeds
    from sbot_drake.experiment1.evolve import EVALUATION_SCENES, EVOLUTION_DURATION, EVOLUTION_PROFILE, EVOLUTION_ROBOTS
    from sbot_drake.experiment1.runner import TRANSPORT_SCENES, TransportConfig
    from sbot_drake.experiment1.setup import transport_scenario

    rows = []
    config = TransportConfig(trials=2 if quick else 30, seed=1, workers=2, duration=10.0 if quick else params.LIFESPAN)
    transport = [(k, seed, None) for k, seed in enumerate(config.seeds())]
    prints = {}
    for engine in ("cluster", "batched"):
        row, prints[engine] = _experiment1_case("d_transport_30", config.scenario(), transport, 2, engine, True, TRANSPORT_SCENES)
        rows.append(row)
    rows[-1]["same_trials_as_cluster"] = prints["cluster"] == prints["batched"]
    rng = np.random.default_rng(7)
    genotypes = [ASSEMBLY_ENCODING.decode(ASSEMBLY_ENCODING.random(rng)) for _ in range(4 if quick else 30)]
    seeds = trial_seeds(1, 0, 3)
    scenario = transport_scenario("hold", weights=np.zeros(15), profile=EVOLUTION_PROFILE,
                                  duration=5.0 if quick else EVOLUTION_DURATION, robots=EVOLUTION_ROBOTS)
    assembly = [(k, seed, np.asarray(w, dtype=float)) for k, w in enumerate(genotypes) for seed in seeds]
    for engine in ("cluster", "batched"):
        row, prints[engine] = _experiment1_case("d_assembly_generation", scenario, assembly, 1, engine, False, EVALUATION_SCENES,
                                                population=len(genotypes))
        rows.append(row)
    rows[-1]["same_trials_as_cluster"] = prints["cluster"] == prints["batched"]
    return rows


def experiment2(quick: bool = False, log=print) -> list[dict]:
    """Experiment 2's cases (a), (b), (c) and (e): the batched corridor engine."""
    rows = []
    best_k = 16
    log("bench: a_batched, a_bare_plant")
    rows.append(batched(best_k, best_k if quick else 2 * best_k))
    rows.append(bare_plant(best_k, 100 if quick else corridor.CYCLES))
    log("bench: b_single")
    rows.append(batched(1, 1 if quick else 3, case="b_single"))
    log("bench: e_cost_per_robot")
    for k in (1, 4, 16, 64):
        rows.append(batched(k, k, cycles=100 if quick else 300, case="e_cost_per_robot"))
    log("bench: c_generation")
    for workers in (1, 2):
        rows.append(generation(workers, 10 if quick else 100))
    return rows


def run(quick: bool = False, log=print) -> list[dict]:
    """Every case: Experiment 2's, then Experiment 1's (d)."""
    rows = experiment2(quick, log)
    log("bench: d_transport_30, d_assembly_generation (cluster, then batched)")
    return rows + experiment1(quick)


def report(rows: list[dict]) -> str:
    lines = ["case              K   workers  sim_s    wall_s   cpu_s   trial-s/cpu-s  realtime  us/robot-step"]
    for r in rows:
        lines.append(f"{r['case']:<17} {r['scenes']:>3} {r['workers']:>5} {r['sim_s']:>9.0f} {r['wall_s']:>8.2f} {r['cpu_s']:>8.2f} "
                     f"{r['trial_s_per_cpu_s'] or 0:>10.0f} {r['realtime_factor'] or 0:>10.0f} {r.get('us_per_robot_step', ''):>10}")
    gens = {r["workers"]: r["wall_s"] for r in rows if r["case"] == "c_generation"}
    if 1 in gens and 2 in gens:
        lines.append(f"generation: 2 workers {gens[1] / gens[2]:.2f}x faster than 1")
    for case in ("d_transport_30", "d_assembly_generation"):
        walls = {r["engine"]: r for r in rows if r["case"] == case}
        if {"cluster", "batched"} <= set(walls):
            b = walls["batched"]
            lines.append(f"{case}: batched {walls['cluster']['wall_s'] / b['wall_s']:.2f}x faster than the cluster (wall), "
                         f"{walls['cluster']['cpu_s'] / b['cpu_s']:.2f}x (CPU); same trials: {b['same_trials_as_cluster']}")
    costs = {r["scenes"]: r["us_per_robot_step"] for r in rows if r["case"] == "e_cost_per_robot"}
    if 4 in costs and 64 in costs:
        lines.append(f"cost per robot-step at K = 64: {costs[64] / costs[4]:.2f}x that at K = 4")
    return "\n".join(lines)
