"""`evolve-ctrnn --profile fast-wheels`: a run evolves, resumes, is screened, post-evaluated
and judged in the profile it was given, and in no other; runs from before the option are
`fast` runs."""
from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from sbot_drake.cli import main
from sbot_drake.evolution.checkpoint import load_checkpoint
from sbot_drake.experiment2.engine import BatchedCorridor, TrialTask
from sbot_drake.experiment2.evaluation import EvaluationSettings, make_evaluator
from sbot_drake.experiment2.genotype import load_network

SMALL = ["--generations", "2", "--population", "4", "--trials", "1", "--cycles", "30", "--backend", "serial",
         "--scenes", "2"]


def _evolve(out, *extra, method="ga", seed=3):
    parents = ["--parents", "2"] if method == "ga" else []
    return main(["evolve-ctrnn", "--method", method, "--seed", str(seed), *SMALL, *parents, "--out", str(out), *extra])


@pytest.mark.parametrize("method", ["ga", "cmaes"])
def test_a_run_evolves_in_its_profile_and_resumes_only_in_it(method, tmp_path, capsys):
    run = tmp_path / "run"
    assert _evolve(run, "--profile", "fast-wheels", method=method) == 0
    assert "cycles in fast-wheels" in capsys.readouterr().out
    assert json.loads((run / "run.json").read_text())["settings"]["profile"] == "fast-wheels"
    network, provenance = load_network(run)
    assert provenance["profile"] == "fast-wheels"
    fitness = (run / "fitness.csv").read_text()
    assert _evolve(tmp_path / "in_fast", method=method) == 0  # the same run in fast: other numbers
    assert (tmp_path / "in_fast" / "fitness.csv").read_text() != fitness
    if method == "ga":  # the checkpoint's scores are the fast-wheels engine's
        state = load_checkpoint(run / "checkpoint.json")
        settings = EvaluationSettings(run_seed=3, trials=1, cycles=30, scenes=2, profile="fast-wheels")
        with make_evaluator("serial", settings) as evaluator:
            again = evaluator.evaluate(state.population, state.generation).fitness
        np.testing.assert_array_equal(again, state.fitness)
    checkpoint = run / ("checkpoint.json" if method == "ga" else "checkpoint.pkl")
    before = checkpoint.read_bytes()
    capsys.readouterr()
    assert _evolve(run, "--resume", "--generations", "3", method=method) == 2  # asked fast, the default
    assert "profile: run has 'fast-wheels', asked 'fast'" in capsys.readouterr().err
    assert checkpoint.read_bytes() == before
    assert _evolve(tmp_path / "x", "--profile", "3d", method=method) == 2
    assert "not a profile evolution runs in" in capsys.readouterr().err and not (tmp_path / "x").exists()
    assert _evolve(run, "--resume", "--profile", "fast-wheels", "--generations", "3", method=method) == 0
    assert len((run / "fitness.csv").read_text().splitlines()) == 4


def test_a_run_file_without_a_profile_is_a_fast_run(tmp_path, capsys):
    # run.json of every run until 2026-12-18 has no "profile": those runs evolved in fast
    run = tmp_path / "run"
    assert _evolve(run) == 0
    path = run / "run.json"
    data = json.loads(path.read_text())
    del data["settings"]["profile"]
    path.write_text(json.dumps(data))
    capsys.readouterr()
    assert _evolve(run, "--resume", "--profile", "fast-wheels", "--generations", "3") == 2
    assert "profile: run has 'fast', asked 'fast-wheels'" in capsys.readouterr().err
    assert _evolve(run, "--resume", "--generations", "3") == 0


def test_a_fast_wheels_run_is_screened_post_evaluated_and_judged_in_fast_wheels(tmp_path, capsys):
    from sbot_drake.experiment2.postevaluate import fresh_seeds
    from sbot_drake.experiment2.selection import screening_seeds, select

    runs = tmp_path / "wheels"
    assert _evolve(runs / "run3", "--profile", "fast-wheels") == 0
    pick, rows = select(runs / "run3", trials=2, backend="serial", workers=1, log=lambda line: None)
    chosen = next(r for r in rows if r.get("chosen"))
    wheels = BatchedCorridor(scenes=2, profile="fast-wheels")
    alone = wheels.run([TrialTask(pick.parameters, s) for s in screening_seeds(0, 2)])
    assert chosen["screen_mean"] == np.mean([o.fitness for o in alone])  # screened in fast-wheels
    assert pick.provenance["profile"] == "fast-wheels" and pick.provenance["selected_by"].endswith("in fast-wheels")

    post = tmp_path / "post" / "run3"
    assert main(["postevaluate-ctrnn", str(runs / "run3"), "--select", "2", "--out", str(post), "--trials", "2",
                 "--no-replays"]) == 0
    results = json.loads((post / "results.json").read_text())
    assert results["evolved_in"] == "fast-wheels" and list(results["profiles"]) == ["fast-wheels"]
    assert results["fig15"]["trials"]["profile"] == "fast-wheels"
    with open(post / "trials_fast-wheels.csv", newline="") as stream:
        table = list(csv.DictReader(stream))
    fresh = wheels.run([TrialTask(pick.parameters, s) for s in fresh_seeds(0, 2)])  # the engine, as evolution's
    assert [row["fitness"] for row in table] == [f"{o.fitness:.6f}" for o in fresh]

    assert main(["report-ctrnn", str(runs), "--post", str(tmp_path / "post"), "--out", str(tmp_path / "report")]) == 0
    data = json.loads((tmp_path / "report" / "report.json").read_text())
    (run,) = data["runs"]
    assert run["profile"] == "fast-wheels" and run["post"]["folder"] == str(post)
    assert run["verdict"].startswith("provisional:") and run["verdict"].endswith("on 2 of 100 trials")
    text = (tmp_path / "report" / "report.md").read_text()
    assert "| ga | 3 | fast-wheels | 2 / 2 |" in text and "- ga in fast-wheels: 1 run(s)" in text
    assert "| runs x generations | 10 x 1000 | none (GA) |" in text  # not one of the reproduction's runs
    assert "| ga 3 (evolved in fast-wheels) | " in text


def test_the_engine_and_a_network_file_name_only_evolution_profiles():
    from sbot_drake.experiment2.corridor import network_profile

    with pytest.raises(ValueError, match="the batched engine runs fast, fast-wheels"):
        BatchedCorridor(scenes=1, profile="3d")
    assert network_profile({}) == "fast"  # files from before runs had a profile
    assert network_profile({"profile": "fast-wheels"}) == "fast-wheels"
    with pytest.raises(ValueError, match="'planar': no evolution runs in it"):
        network_profile({"profile": "planar"})


def test_post_evaluating_a_network_of_no_evolution_profile_is_refused(tmp_path, capsys):
    from sbot_drake.experiment2.cmaes import save_parameters

    network = tmp_path / "network.json"
    save_parameters(network, np.zeros(225), {"profile": "planar"})
    assert main(["postevaluate-ctrnn", str(network), "--out", str(tmp_path / "post"), "--trials", "1"]) == 2
    assert "'planar': no evolution runs in it" in capsys.readouterr().err and not (tmp_path / "post").exists()
