"""Benchmark: speed, overhead over the bare plant, and memory of realistic trials.

`sbot-drake bench [--quick] [--json FILE]` (or `python -m sbot_drake.bench`) runs each case
below in its own fresh Python process (`python -m sbot_drake.bench --case NAME`), so that
its peak RSS is its own and no leaked diagram (docs/DRAKE_NOTES.md) weighs on the next one.

Cases (simulated seconds; `--quick` divides them by 20):
    a_fast_3          3 s-bots, profile `fast`, 60 s
    b_planar_6_prey   6 s-bots on a ring around the prey, transport arena, `planar`, 300 s
    c_planar_12/24/48 12, 24, 48 s-bots, `planar`, 30 s
    d_3d_3            3 s-bots, `3d`, 60 s
    memory_1000_trials  1000 trials of 1 s each (`--quick`: 50) of case a's scene in one
                      process: current RSS after trial 10 versus after the last, in MB

Every robot runs the scripted controller on a repeating 6 s schedule, phase-shifted per
robot: 2 s straight ahead at full speed, 1 s turning on the spot with the turret turned by
90 deg, 1.5 s forward with the gripper closing, LED red and loudspeaker on, 1.5 s reversing
with the gripper open and the turret back at 0 deg. Robots stand on a square grid 0.35 m
apart on the 'empty' arena, headed 0, 90, 180, 270 deg in turn (case b: on a ring of radius
0.35 m around the prey, facing it, on the transport arena); noise on, seed 1.

What is evaluated: `TrialRunner(scenario, record=RECORDED).run(seed, duration)`, i.e. the
full diagram (plant, scene snapshot, every robot's sensors, gripper, controller and drive)
stepped one 0.1 s control period at a time, with the gripper and turret actuation between
steps and, every control step (10 Hz), the outputs traction, proximity, camera_nearest
(hence the camera), light and sound of every robot evaluated and recorded, plus the runner's
own pose, command, gripper and divergence readings. The other sensors (temperature,
features, torques) are computed only when their outputs are pulled, which with a scripted
controller is never. `wall_s` is that call's wall time (build time is `build_s`, apart).

Bare plant: `build_bare_plant(scenario, record.times, record.commands)`: no sensors, no
controllers, no Python system; each robot's drive replays the trial's recorded commands from
a C++ zero-order-hold source, and the trial's gripper connections and releases are replayed
at the same control steps (actuators/gripper.Welds), so it does the same physics. Same
placement, welds off and jaw/turret-release joints locked as in a trial,
stepped one control period at a time; `bare_plant_wall_s` is the wall time of that loop,
measured in the same process after the full trial. `overhead_ratio` = wall_s /
bare_plant_wall_s. `peak_rss_mb` is the process's ru_maxrss after the full trial, before
the bare plant is built.

Experiment 1 (suite `transport`, sbot_drake/experiment1):
    e_transport_300s   one full 300 s transport trial (6 s-bots, modular controller with the
                       shipped weights, `planar`, no early stop): realtime factor, target 40x,
                       and the bare plant replaying it (as above)
    f_transport_30_w1  the 30-trial run of `sbot-drake transport` (trials stop when the prey
    f_transport_30_w2  reaches the target zone) with 1 and 2 worker processes: wall time
                       (target < 600 s with 2 workers) and speed-up (target >= 1.8x)
`--quick`: 30 s trial; 4 trials of 30 s.

Targets are reported beside the figures with PASS or MISS; nothing is asserted.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

RECORDED = ("traction", "proximity", "camera_nearest", "light", "sound")
SEED = 1
GRID_SPACING = 0.35  # m between robot centres: 0.23 m of free floor between bodies
SCHEDULE_PERIOD = 6.0  # s
QUICK_DIVISOR = 20
MEMORY_TRIALS = 1000
MEMORY_TRIALS_QUICK = 50
MEMORY_TRIAL_S = 1.0  # s simulated per memory trial
MEMORY_BASELINE_TRIAL = 10  # growth is measured from the RSS after this trial

TARGET_RTF = {"a_fast_3": 600.0, "b_planar_6_prey": 40.0}
TARGET_OVERHEAD = 1.3
TARGET_SCALING_EXPONENT = 1.1  # wall ~ robots^k; 1.0 is linear, the margin absorbs timing noise
TARGET_GROWTH_MB = 50.0
TARGET_TRANSPORT_RTF = 40.0
TARGET_TRANSPORT_30_S = 600.0  # with 2 workers
TARGET_SPEEDUP = 1.8
TRANSPORT_CASES = ("e_transport_300s", "f_transport_30_w1", "f_transport_30_w2")
SUITES = ("all", "core", "transport", "evaluation", "evaluation-experiment1", "evaluation-experiment2")


@dataclass(frozen=True)
class Case:
    name: str
    robots: int
    profile: str
    sim_s: float
    prey: bool = False


CASES = (
    Case("a_fast_3", 3, "fast", 60.0),
    Case("b_planar_6_prey", 6, "planar", 300.0, prey=True),
    Case("c_planar_12", 12, "planar", 30.0),
    Case("c_planar_24", 24, "planar", 30.0),
    Case("c_planar_48", 48, "planar", 30.0),
    Case("d_3d_3", 3, "3d", 60.0),
)
MEMORY_CASE = "memory_1000_trials"
SCALING_CASES = ("c_planar_12", "c_planar_24", "c_planar_48")


# --- scenes ---------------------------------------------------------------------------
def _schedule(i: int, sim_s: float):
    """Robot i's repeating schedule (see the module docstring), shifted by 0.5 s per robot
    modulo 3 and turning left or right by parity, so the robots do not move in lockstep."""
    from sbot_drake.scenario import ScheduleStep

    turn = 1.0 if i % 2 == 0 else -1.0
    t0 = 0.5 * (i % 3)
    steps = [ScheduleStep(t=0.0, left=6.5, right=6.5)] if t0 > 0 else []
    while t0 < sim_s:
        steps += [
            ScheduleStep(t=t0, left=6.5, right=6.5),
            ScheduleStep(t=t0 + 2.0, left=3.0 * turn, right=-3.0 * turn, turret_deg=90.0 * turn, led="green"),
            ScheduleStep(t=t0 + 3.0, left=5.0, right=5.0, turret_deg=90.0 * turn, gripper="close", led="red", speaker=True),
            ScheduleStep(t=t0 + 4.5, left=-4.0, right=-4.0, led="blue"),
        ]
        t0 += SCHEDULE_PERIOD
    return steps


def _poses(case: Case) -> list[tuple[float, float, float]]:
    """(x, y, yaw_deg) of each robot: a ring facing the prey, or a centred square grid."""
    if case.prey:
        return [
            (GRID_SPACING * math.cos(a), GRID_SPACING * math.sin(a), math.degrees(a) + 180.0)
            for a in (2 * math.pi * k / case.robots for k in range(case.robots))
        ]
    columns = math.ceil(math.sqrt(case.robots))
    offset = (columns - 1) / 2
    return [
        ((k % columns - offset) * GRID_SPACING, (k // columns - offset) * GRID_SPACING, 90.0 * (k % 4))
        for k in range(case.robots)
    ]


def scenario_for(case: Case, sim_s: float):
    """The case's Scenario, validated (no overlaps), lasting `sim_s` s."""
    from sbot_drake.scenario import PreySpec, RobotSpec, Scenario, Scripted, validate

    robots = [
        RobotSpec(x=x, y=y, yaw_deg=yaw, controller=Scripted(schedule=_schedule(i, sim_s)))
        for i, (x, y, yaw) in enumerate(_poses(case))
    ]
    scenario = Scenario(
        profile=case.profile,
        duration=sim_s,
        seed=SEED,
        noise=True,
        arena="transport" if case.prey else "empty",
        prey=PreySpec(0.0, 0.0) if case.prey else None,
        robots=robots,
    )
    validate(scenario, f"bench case {case.name}")
    return scenario


# --- measurements (run inside the case's own process) ---------------------------------
def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # Linux: kB


def _current_rss_mb() -> float:
    with open("/proc/self/statm") as f:
        resident_pages = int(f.read().split()[1])
    return resident_pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def _bare_plant_wall_s(scenario, record) -> tuple[float, float]:
    """(build_s, wall_s) of the bare plant of `scenario` replaying `record`'s commands and
    gripper connections."""
    import numpy as np
    from pydrake.systems.analysis import Simulator

    from sbot_drake.actuators.gripper import Welds
    from sbot_drake.diagram import build_bare_plant
    from sbot_drake.params import CONTROL_PERIOD
    from sbot_drake.scenario import draw_placement
    from sbot_drake.world import place_bodies, prepare_context

    started = time.perf_counter()
    diagram, world = build_bare_plant(scenario, record.times, record.commands)
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    # The trial runner's own context preparation and placement, applied to this diagram.
    prepare_context(world, context)
    place_bodies(world, context, draw_placement(scenario, np.random.default_rng(SEED)).poses)
    welds = Welds(world)
    events = {}
    for t, robot, kind, target in record.events:
        if kind in ("connect", "release"):
            events.setdefault(int(round(t / CONTROL_PERIOD)), []).append((robot, kind, welds.target_key(target)))
    simulator.Initialize()
    build_s = time.perf_counter() - started
    started = time.perf_counter()
    for k in range(len(record.times) - 1):
        for robot, kind, key in events.get(k, ()):
            (welds.connect if kind == "connect" else welds.release)(context, robot, key)
        simulator.AdvanceTo(round((k + 1) * CONTROL_PERIOD, 9))
    return build_s, time.perf_counter() - started


def run_case(case: Case, quick: bool) -> dict:
    """Build, run one full trial, then the bare plant; returns the case's JSON row."""
    from sbot_drake.trial import TrialRunner

    sim_s = case.sim_s / QUICK_DIVISOR if quick else case.sim_s
    scenario = scenario_for(case, sim_s)
    started = time.perf_counter()
    runner = TrialRunner(scenario, record=RECORDED)
    build_s = time.perf_counter() - started
    record = runner.run(seed=SEED, duration=sim_s)
    peak_rss_mb = _peak_rss_mb()
    simulated = float(record.times[-1])
    bare_build_s, bare_wall_s = _bare_plant_wall_s(scenario, record)
    return {
        "case": case.name,
        "robots": case.robots,
        "profile": case.profile,
        "prey": case.prey,
        "sim_s": simulated,
        "wall_s": record.wall_s,
        "realtime_factor": simulated / record.wall_s,
        "build_s": build_s,
        "bare_plant_wall_s": bare_wall_s,
        "bare_plant_build_s": bare_build_s,
        "bare_plant_realtime_factor": simulated / bare_wall_s,
        "overhead_ratio": record.wall_s / bare_wall_s,
        "cost_per_robot_ms_per_sim_s": 1000 * record.wall_s / simulated / case.robots,
        "peak_rss_mb": peak_rss_mb,
        "status": record.status,
        "failure": record.failure,
        "recorded": list(RECORDED),
    }


def run_memory(quick: bool) -> dict:
    """Many short trials of case a's scene on one runner; RSS growth after the baseline trial."""
    from sbot_drake.trial import TrialRunner

    trials = MEMORY_TRIALS_QUICK if quick else MEMORY_TRIALS
    case = CASES[0]
    runner = TrialRunner(scenario_for(case, MEMORY_TRIAL_S), record=RECORDED)
    rss_first = rss_baseline = 0.0
    statuses = []
    started = time.perf_counter()
    for k in range(1, trials + 1):
        statuses.append(runner.run(seed=k, duration=MEMORY_TRIAL_S).status)
        if k == 1:
            rss_first = _current_rss_mb()
        if k == MEMORY_BASELINE_TRIAL:
            rss_baseline = _current_rss_mb()
    wall_s = time.perf_counter() - started
    rss_last = _current_rss_mb()
    return {
        "case": MEMORY_CASE,
        "robots": case.robots,
        "profile": case.profile,
        "trials": trials,
        "trial_sim_s": MEMORY_TRIAL_S,
        "wall_s": wall_s,
        "rss_after_trial_1_mb": rss_first,
        f"rss_after_trial_{MEMORY_BASELINE_TRIAL}_mb": rss_baseline,
        "rss_after_last_trial_mb": rss_last,
        "growth_mb": rss_last - rss_baseline,
        "peak_rss_mb": _peak_rss_mb(),
        "trials_ok": statuses.count("ok"),
    }


def run_transport_trial(quick: bool) -> dict:
    """One Experiment 1 trial of 300 s (quick: 30 s) on a built runner."""
    from sbot_drake.experiment1.setup import transport_scenario
    from sbot_drake.trial import TrialRunner

    sim_s = 30.0 if quick else 300.0
    started = time.perf_counter()
    runner = TrialRunner(transport_scenario(duration=sim_s))
    build_s = time.perf_counter() - started
    scenario = runner.scenario
    record = runner.run(seed=SEED)
    peak = _peak_rss_mb()
    _, bare_s = _bare_plant_wall_s(scenario, record)
    return {"case": "e_transport_300s", "robots": record.num_robots, "profile": "planar", "sim_s": sim_s,
            "build_s": build_s, "wall_s": record.wall_s, "realtime_factor": sim_s / record.wall_s,
            "bare_plant_wall_s": bare_s, "bare_plant_realtime_factor": sim_s / bare_s,
            "overhead_ratio": record.wall_s / bare_s, "status": record.status, "peak_rss_mb": peak}


def run_transport_trials(workers: int, quick: bool) -> dict:
    """The 30-trial run (quick: 4 trials of 30 s) with `workers` processes, spawn included."""
    from sbot_drake.experiment1.runner import TransportConfig, run_trials

    config = TransportConfig(trials=4 if quick else 30, seed=SEED, workers=workers, duration=30.0 if quick else 300.0)
    started = time.perf_counter()
    results = run_trials(config)
    wall_s = time.perf_counter() - started
    sim_s = sum(r.metrics.sim_s for r in results)
    return {"case": f"f_transport_30_w{workers}", "workers": workers, "trials": config.trials,
            "sim_s": sim_s, "wall_s": wall_s, "realtime_factor": sim_s / wall_s,
            "successes": sum(r.metrics.success for r in results),
            "status": "ok" if all(r.metrics.status == "ok" for r in results) else "diverged",
            "peak_rss_mb": _peak_rss_mb()}


def _run_in_process(name: str, quick: bool) -> dict:
    """Measure case `name` in this process."""
    if name == MEMORY_CASE:
        return run_memory(quick)
    if name == "e_transport_300s":
        return run_transport_trial(quick)
    if name.startswith("f_transport_30_w"):
        return run_transport_trials(int(name.rsplit("w", 1)[1]), quick)
    by_name = {case.name: case for case in CASES}
    if name not in by_name:
        raise SystemExit(f"unknown case {name!r}; choose one of {', '.join(list(by_name) + [MEMORY_CASE])}")
    return run_case(by_name[name], quick)


def _run_in_fresh_process(name: str, quick: bool) -> dict:
    """Measure case `name` in a new interpreter; its stdout's last line is the JSON row."""
    command = [sys.executable, "-m", "sbot_drake.bench", "--case", name] + (["--quick"] if quick else [])
    env = dict(os.environ)
    package_root = str(Path(__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [package_root, env.get("PYTHONPATH")]))
    done = subprocess.run(command, stdout=subprocess.PIPE, text=True, env=env)
    lines = done.stdout.strip().splitlines()
    if done.returncode != 0 or not lines:
        raise RuntimeError(f"bench case {name} failed (exit code {done.returncode}); see its stderr above")
    return json.loads(lines[-1])


# --- report ---------------------------------------------------------------------------
def _verdict(ok: bool) -> str:
    return "PASS" if ok else "MISS"


def scaling_exponent(rows: list[dict]) -> float:
    """Least-squares k in wall_s ~ robots^k over the scaling cases (1.0 = linear)."""
    points = [(math.log(r["robots"]), math.log(r["wall_s"] / r["sim_s"])) for r in rows if r["case"] in SCALING_CASES]
    mean_x = sum(x for x, _ in points) / len(points)
    mean_y = sum(y for _, y in points) / len(points)
    return sum((x - mean_x) * (y - mean_y) for x, y in points) / sum((x - mean_x) ** 2 for x, _ in points)


def transport_report(rows: list[dict]) -> list[str]:
    """Lines for the Experiment 1 cases present in `rows`."""
    by = {r["case"]: r for r in rows}
    lines = []
    if "e_transport_300s" in by:
        r = by["e_transport_300s"]
        lines.append(f"e_transport_300s: one {r['sim_s']:g} s transport trial (6 s-bots + prey, planar) in {r['wall_s']:.1f} s: "
                     f"{r['realtime_factor']:.1f}x real time (target >= {TARGET_TRANSPORT_RTF:g}x: "
                     f"{_verdict(r['realtime_factor'] >= TARGET_TRANSPORT_RTF)}), {r['status']}; its bare plant "
                     f"{r['bare_plant_wall_s']:.1f} s ({r['bare_plant_realtime_factor']:.1f}x), overhead {r['overhead_ratio']:.2f}")
    for w in (1, 2):
        r = by.get(f"f_transport_30_w{w}")
        if r:
            target = (f" (target < {TARGET_TRANSPORT_30_S:g} s: {_verdict(r['wall_s'] < TARGET_TRANSPORT_30_S)})"
                      if w == 2 else "")
            lines.append(f"f_transport_30_w{w}: {r['trials']} trials ({r['sim_s']:.0f} s simulated, {r['successes']} "
                         f"successes) with {w} worker(s) in {r['wall_s']:.1f} s{target}")
    if "f_transport_30_w1" in by and "f_transport_30_w2" in by:
        speedup = by["f_transport_30_w1"]["wall_s"] / by["f_transport_30_w2"]["wall_s"]
        lines.append(f"speed-up with 2 workers: {speedup:.2f}x (target >= {TARGET_SPEEDUP:g}x: {_verdict(speedup >= TARGET_SPEEDUP)})")
    return lines


def report(rows: list[dict], quick: bool) -> str:
    """The printed table: one line per case with its targets and verdicts."""
    cases = [r for r in rows if r["case"] != MEMORY_CASE and r["case"] not in TRANSPORT_CASES]
    header = (f"{'case':<16} {'robots':>6} {'profile':<7} {'sim_s':>6} {'build_s':>7} {'wall_s':>8} {'RTF':>8} "
              f"{'target':>11} {'bare_s':>7} {'bare RTF':>8} {'overhead':>8} {'target':>11} {'ms/robot/s':>10} "
              f"{'peak MB':>7} {'status':<8}")
    lines = [f"sbot-drake benchmark{' (--quick: sim times / 20, memory trials 50)' if quick else ''}", header,
             "-" * len(header)]
    for r in cases:
        target = TARGET_RTF.get(r["case"])
        rtf_target = f">={target:g} {_verdict(r['realtime_factor'] >= target)}" if target else ""
        overhead_target = f"<={TARGET_OVERHEAD:g} {_verdict(r['overhead_ratio'] <= TARGET_OVERHEAD)}"
        lines.append(
            f"{r['case']:<16} {r['robots']:>6} {r['profile']:<7} {r['sim_s']:>6.1f} {r['build_s']:>7.2f} "
            f"{r['wall_s']:>8.2f} {r['realtime_factor']:>7.1f}x {rtf_target:>11} {r['bare_plant_wall_s']:>7.2f} "
            f"{r['bare_plant_realtime_factor']:>7.1f}x {r['overhead_ratio']:>8.2f} {overhead_target:>11} "
            f"{r['cost_per_robot_ms_per_sim_s']:>10.2f} {r['peak_rss_mb']:>7.0f} {r['status']:<8}"
        )
    scaling = [r for r in cases if r["case"] in SCALING_CASES]
    if len(scaling) >= 2:
        k = scaling_exponent(rows)
        costs = ", ".join(f"{r['robots']}: {r['cost_per_robot_ms_per_sim_s']:.2f}" for r in scaling)
        lines.append(f"cost_per_robot_ms_per_sim_s (planar) {costs}; wall ~ robots^{k:.3f} "
                     f"(target k <= {TARGET_SCALING_EXPONENT:g}: {_verdict(k <= TARGET_SCALING_EXPONENT)})")
    for r in rows:
        if r["case"] == MEMORY_CASE:
            baseline = r[f"rss_after_trial_{MEMORY_BASELINE_TRIAL}_mb"]
            lines.append(
                f"memory: {r['trials']} trials of {r['trial_sim_s']:g} s ({r['robots']} s-bots, {r['profile']}) in "
                f"{r['wall_s']:.1f} s; RSS after trial 1: {r['rss_after_trial_1_mb']:.1f} MB, after trial "
                f"{MEMORY_BASELINE_TRIAL}: {baseline:.1f} MB, after trial {r['trials']}: "
                f"{r['rss_after_last_trial_mb']:.1f} MB; growth {r['growth_mb']:.1f} MB "
                f"(target < {TARGET_GROWTH_MB:g} MB: {_verdict(r['growth_mb'] < TARGET_GROWTH_MB)})"
            )
    return "\n".join(lines + transport_report(rows))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="sbot-drake bench", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="sim times / 20 and 50 memory trials (< 1 min)")
    parser.add_argument("--json", metavar="FILE", help="also write the results as a JSON list")
    parser.add_argument("--case", metavar="NAME", help="measure one case in this process and print its JSON row")
    parser.add_argument("--suite", choices=SUITES, default="all",
                        help="core: the simulator cases a-d and memory; transport: Experiment 1 (e, f); all (default); "
                        "evaluation: the batched engines (sbot_drake/experiment2/bench.py); evaluation-experiment1: "
                        "only its Experiment 1 cases (cluster against batched engine); evaluation-experiment2: only its "
                        "Experiment 2 cases (a, b, c, e)")
    args = parser.parse_args(argv)
    if args.case:
        print(json.dumps(_run_in_process(args.case, args.quick)))
        return 0
    rows = []
    names = []
    if args.suite in ("all", "core"):
        names += [case.name for case in CASES] + [MEMORY_CASE]
    if args.suite in ("all", "transport"):
        names += list(TRANSPORT_CASES)
    if args.suite.startswith("evaluation"):
        from sbot_drake.experiment2 import bench as evaluation_bench

        log = lambda line: print(line, file=sys.stderr, flush=True)  # noqa: E731
        if args.suite == "evaluation":
            rows = evaluation_bench.run(args.quick, log=log)
        elif args.suite == "evaluation-experiment2":
            rows = evaluation_bench.experiment2(args.quick, log=log)
        else:
            log("bench: d_transport_30, d_assembly_generation (cluster, then batched)")
            rows = evaluation_bench.experiment1(args.quick)
        print(evaluation_bench.report(rows))
        if args.json:
            Path(args.json).parent.mkdir(parents=True, exist_ok=True)
            Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")
        return 0
    for name in names:
        print(f"bench: {name}", file=sys.stderr, flush=True)
        rows.append(_run_in_fresh_process(name, args.quick))
    print(report(rows, args.quick))
    if args.json:
        path = Path(args.json)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(rows, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
