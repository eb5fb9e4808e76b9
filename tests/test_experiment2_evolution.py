"""Evaluation backends give equal fitness; a killed worker is replaced; a killed evolution
resumes bit-identically; the command refuses bad input and existing runs; fitness rises."""
from __future__ import annotations

import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from sbot_drake.cli import main
from sbot_drake.experiment2.evaluation import EvaluationSettings, make_evaluator
from sbot_drake.experiment2.evolve import EvolutionSettings, evolve_ctrnn
from sbot_drake.experiment2.genotype import ENCODING

SMALL = EvaluationSettings(run_seed=3, trials=2, cycles=40, scenes=3)


def genotypes(count=5, seed=0):
    rng = np.random.default_rng(seed)
    return [ENCODING.random(rng) for _ in range(count)]


def test_same_fitness_with_every_backend_and_worker_count():
    population = genotypes()
    with make_evaluator("serial", SMALL) as serial:
        reference = serial.evaluate(population, 7).fitness
    with make_evaluator("process", SMALL, workers=2) as two:
        np.testing.assert_array_equal(two.evaluate(population, 7).fitness, reference)
    other_k = EvaluationSettings(run_seed=3, trials=2, cycles=40, scenes=2)
    with make_evaluator("serial", other_k) as serial:
        np.testing.assert_array_equal(serial.evaluate(population, 7).fitness, reference)
    with make_evaluator("serial", SMALL) as serial:  # another generation: other trials
        assert not np.array_equal(serial.evaluate(population, 8).fitness, reference)


def test_a_killed_worker_is_replaced_and_its_trials_rerun():
    population = genotypes(6, seed=1)
    slow = EvaluationSettings(run_seed=3, trials=2, cycles=200, scenes=2)
    with make_evaluator("serial", slow) as serial:
        reference = serial.evaluate(population, 0).fitness
    evaluator = make_evaluator("process", slow, workers=2)
    try:
        evaluator.evaluate(population[:1], 0)  # start the workers

        def kill_one():  # as soon as the evaluation's chunks are queued, whatever the host's speed
            executor = evaluator.pool._pool
            deadline = time.monotonic() + 60.0
            while not executor._pending_work_items and time.monotonic() < deadline:
                time.sleep(0.001)
            os.kill(next(iter(executor._processes)), signal.SIGKILL)

        killer = threading.Thread(target=kill_one)
        killer.start()
        result = evaluator.evaluate(population, 0).fitness
        killer.join()
        assert evaluator.restarts == 1
        np.testing.assert_array_equal(result, reference)
    finally:
        evaluator.close()


def _evolve_command(out: Path, generations: int, resume=False):
    return [sys.executable, "-m", "sbot_drake", "evolve-ctrnn", "--seed", "2", "--generations", str(generations),
            "--population", "6", "--parents", "2", "--trials", "2", "--cycles", "40", "--workers", "1",
            "--backend", "serial", "--scenes", "4", "--out", str(out)] + (["--resume"] if resume else [])


def test_killed_or_stopped_evolution_resumes_bit_identically(tmp_path):
    whole = tmp_path / "whole"
    subprocess.run(_evolve_command(whole, 5), check=True, capture_output=True)
    broken = tmp_path / "broken"
    process = subprocess.Popen(_evolve_command(broken, 5), stderr=subprocess.PIPE, text=True)
    for line in process.stderr:  # kill it (SIGKILL) during generation 3
        if "generation 2/5" in line:
            time.sleep(0.3)
            process.kill()
            break
    process.wait()
    assert json.loads((broken / "checkpoint.json").read_text())["generation"] < 4
    subprocess.run(_evolve_command(broken, 5, resume=True), check=True, capture_output=True)
    assert (whole / "fitness.csv").read_text() == (broken / "fitness.csv").read_text()
    assert json.loads((whole / "best_genotype.json").read_text())["bits"] == json.loads((broken / "best_genotype.json").read_text())["bits"]
    # SIGTERM (a session's or batch system's end): the command says so and exits 143; resume as before
    stopped = tmp_path / "stopped"
    process = subprocess.Popen(_evolve_command(stopped, 5), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for line in process.stderr:
        if "generation 2/5" in line:
            time.sleep(0.3)
            process.send_signal(signal.SIGTERM)
            break
    out, _ = process.communicate(timeout=120)
    assert process.returncode == 143 and "stopped by SIGTERM during a generation" in out and "--resume" in out
    assert 1 <= json.loads((stopped / "checkpoint.json").read_text())["generation"] < 4
    subprocess.run(_evolve_command(stopped, 5, resume=True), check=True, capture_output=True)
    assert (whole / "fitness.csv").read_text() == (stopped / "fitness.csv").read_text()


def test_refuses_existing_run_bad_options_and_mismatched_resume(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["evolve-ctrnn", "--seed", "1", "--generations", "1", "--population", "4", "--parents", "2", "--trials", "1",
            "--cycles", "10", "--backend", "serial", "--scenes", "2", "--out", str(out)]
    assert main(args) == 0
    before = (out / "checkpoint.json").read_text()
    assert main(args) == 2 and "already exists" in capsys.readouterr().err
    assert main(args[:-2] + ["--out", str(out), "--resume", "--trials", "2", "--generations", "2"]) == 2
    assert "cannot resume with other settings" in capsys.readouterr().err
    assert (out / "checkpoint.json").read_text() == before
    assert main(args[:-2] + ["--out", str(tmp_path / "x"), "--backend", "gpu"]) == 2
    assert "unknown backend" in capsys.readouterr().err
    assert main(args[:-2] + ["--out", str(tmp_path / "y"), "--population", "5"]) == 2
    (out / "checkpoint.json").write_text("{not json")
    assert main(args[:-2] + ["--out", str(out), "--resume", "--generations", "2"]) == 2
    assert "checkpoint" in capsys.readouterr().err


def test_a_small_evolution_improves(tmp_path):
    settings = EvolutionSettings(seed=4, generations=6, population=12, parents=3, trials=2, cycles=150)
    evolve_ctrnn(settings, tmp_path / "run", backend="serial", scenes=8, log=lambda *a, **k: None)
    rows = (tmp_path / "run" / "fitness.csv").read_text().splitlines()[1:]
    best = [float(row.split(",")[1]) for row in rows]
    assert max(best[3:]) > best[0] > 0
    assert (tmp_path / "run" / "fitness.png").stat().st_size > 1000


def test_ray_backend_gives_the_same_fitness():
    pytest.importorskip("ray")
    population = genotypes()
    with make_evaluator("serial", SMALL) as serial:
        reference = serial.evaluate(population, 7).fitness
    with make_evaluator("ray", SMALL, workers=2) as ray_evaluator:
        np.testing.assert_array_equal(ray_evaluator.evaluate(population, 7).fitness, reference)


def _cmaes(out, generations, resume=False):
    return main(["evolve-ctrnn", "--method", "cmaes", "--seed", "3", "--generations", str(generations), "--population", "6",
                 "--trials", "1", "--cycles", "30", "--backend", "serial", "--scenes", "3", "--out", str(out)]
                + (["--resume"] if resume else []))


@pytest.mark.parametrize("method", ["ga", "cmaes"])
def test_both_methods_report_diverged_trials_in_the_log_and_generations_csv(method, tmp_path, monkeypatch, capsys):
    from sbot_drake.experiment2 import evaluation
    from sbot_drake.evolution import trial_seeds

    real = evaluation._collect

    def one_diverged(outcomes, population, trials):  # as the engine reports a solver failure
        result = real(outcomes, population, trials)
        result.outcomes[0][0].update(status="diverged", failure="solver failed: injected by the test", fitness=0.0)
        return result

    monkeypatch.setattr(evaluation, "_collect", one_diverged)
    out = tmp_path / "run"
    args = ["evolve-ctrnn", "--method", method, "--seed", "3", "--population", "4", "--parents", "2", "--trials", "1",
            "--cycles", "20", "--backend", "serial", "--scenes", "2", "--out", str(out)]
    assert main([*args, "--generations", "2"]) == 0
    seed = trial_seeds(3, 1, 1)[0]
    assert (f"generation 1: 1 trial(s) diverged (fitness 0): genotype 0, trial seed {seed}: solver failed: injected by the "
            "test") in capsys.readouterr().err
    with open(out / "generations.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert [(r["generation"], r["diverged_trials"]) for r in rows] == [("0", "1"), ("1", "1")]
    # a run resumed from before generations.csv existed (CMA-ES runs until 2026-12-18) starts one
    (out / "generations.csv").unlink()
    assert main([*args, "--generations", "3", "--resume"]) == 0
    assert [line.split(",")[0] for line in (out / "generations.csv").read_text().splitlines()] == ["generation", "2"]


@pytest.mark.parametrize("method", ["ga", "cmaes"])
def test_run_file_lists_every_invocation_and_an_unreadable_one_stops_the_resume(method, tmp_path, capsys):
    out = tmp_path / "run"
    args = ["evolve-ctrnn", "--method", method, "--seed", "3", "--population", "4", "--parents", "2", "--trials", "1",
            "--cycles", "10", "--backend", "serial", "--scenes", "2", "--out", str(out)]
    assert main([*args, "--generations", "1"]) == 0
    assert main([*args, "--generations", "2", "--resume"]) == 0
    run = json.loads((out / "run.json").read_text())
    assert [i["command"].split("--generations ")[1][:1] for i in run["invocations"]] == ["1", "2"]
    assert run["command"] == run["invocations"][-1]["command"] and run["invocations"][0]["started_utc"]
    # a file from before the list (latest command only) keeps that command as the first entry
    old = {k: v for k, v in run.items() if k != "invocations"}
    (out / "run.json").write_text(json.dumps(old))
    assert main([*args, "--generations", "3", "--resume"]) == 0
    first, latest = json.loads((out / "run.json").read_text())["invocations"]
    assert first["command"] == old["command"] and "before run.json listed" in first["note"] and "--generations 3" in latest["command"]
    (out / "run.json").write_text("{broken")
    assert main([*args, "--generations", "4", "--resume"]) == 2
    assert "run.json: not a run file" in capsys.readouterr().err
    assert (out / "run.json").read_text() == "{broken"


def test_cmaes_runs_resumes_identically_and_is_post_evaluated(tmp_path):
    assert _cmaes(tmp_path / "whole", 4) == 0
    assert _cmaes(tmp_path / "split", 2) == 0
    assert _cmaes(tmp_path / "split", 4, resume=True) == 0
    whole, split = ((tmp_path / d / "fitness.csv").read_text() for d in ("whole", "split"))
    assert whole == split and len(whole.splitlines()) == 5
    best = json.loads((tmp_path / "whole" / "best_parameters.json").read_text())
    assert len(best["parameters"]) == 225 and best["provenance"]["method"] == "cmaes"
    assert _cmaes(tmp_path / "whole", 4) == 2  # refuses to overwrite
    assert main(["postevaluate-ctrnn", str(tmp_path / "whole"), "--out", str(tmp_path / "post"), "--trials", "2",
                 "--no-replays"]) == 0
    assert json.loads((tmp_path / "post" / "results.json").read_text())["provenance"]["method"] == "cmaes"
    from sbot_drake.experiment2.selection import candidates

    offered = candidates(tmp_path / "whole")  # CMA-ES: the best-ever point and the distribution's mean
    assert [c.label for c in offered] == ["best ever", "distribution mean after generation 3"]
    state = subprocess.run([sys.executable, str(Path(__file__).resolve().parent.parent / "experiments" / "cmaes_state.py"),
                            str(tmp_path / "whole")], capture_output=True, text=True, check=True).stdout
    assert "after generation 3 (4 cma iterations)" in state and "started at 0.25" in state and "of 225" in state


def _check_generation_times(log: str, tmp_path: Path) -> None:
    """experiments/generation_times.py on the log of two GA runs and a CMA-ES run: one row
    per (invocation, run), walls as printed; a progress line before any header is refused."""
    script = Path(__file__).resolve().parent.parent / "experiments" / "generation_times.py"
    path = tmp_path / "log.txt"
    path.write_text(log)
    printed = [float(wall) for wall in re.findall(r"trials/s, ([\d.]+) s, ETA", log)]
    output = subprocess.run([sys.executable, str(script), str(path)], capture_output=True, text=True, check=True).stdout
    rows = [line.split() for line in output.splitlines()[2:]]
    assert [row[:5] for row in rows] == [["1", "ga", "5", "0-1", "2"], ["1", "ga", "6", "0-1", "2"],
                                         ["2", "cmaes", "5", "0-1", "2"]]
    assert [float(row[5]) for row in rows] == [round(float(np.median(printed[k:k + 2])), 1) for k in (0, 2, 4)]
    path.write_text(log.split("\n", 1)[1])  # the GA's header cut off
    refused = subprocess.run([sys.executable, str(script), str(path)], capture_output=True, text=True)
    assert refused.returncode == 2 and "before any invocation's header" in refused.stderr


def test_report_joins_runs_and_post_evaluations(tmp_path, capsys):
    small = ["--generations", "2", "--population", "4", "--trials", "1", "--cycles", "20", "--backend", "serial",
             "--scenes", "2"]
    assert main(["evolve-ctrnn", "--seed", "5", "--runs", "2", "--parents", "2", *small, "--out", str(tmp_path / "ga")]) == 0
    assert main(["evolve-ctrnn", "--method", "cmaes", "--seed", "5", *small, "--out", str(tmp_path / "es" / "run5")]) == 0
    captured = capsys.readouterr()  # the headers on stdout, the progress lines on stderr: the log holds both
    headers = iter(line for line in captured.out.splitlines() if line.startswith("Experiment 2 evolution"))
    progress = iter(line for line in captured.err.splitlines() if "trials/s" in line)
    log = [next(headers), *(next(progress) for _ in range(4)), next(headers), *progress]  # GA runs 5, 6; CMA-ES
    _check_generation_times("\n".join(log) + "\n", tmp_path)
    assert main(["postevaluate-ctrnn", str(tmp_path / "ga" / "run5"), "--out", str(tmp_path / "post" / "run5"),
                 "--trials", "2", "--no-replays"]) == 0
    out = tmp_path / "report"
    assert main(["report-ctrnn", str(tmp_path / "ga"), str(tmp_path / "es"), "--post", str(tmp_path / "post"),
                 "--out", str(out)]) == 0
    report = json.loads((out / "report.json").read_text())
    runs = {(run["method"], run["seed"]): run for run in report["runs"]}
    assert set(runs) == {("ga", 5), ("ga", 6), ("cmaes", 5)}
    fitness = (tmp_path / "ga" / "run5" / "fitness.csv").read_text().splitlines()[1:]
    assert runs["ga", 5]["best_ever"] == max(float(row.split(",")[1]) for row in fitness)
    assert runs["ga", 5]["generations_done"] == 2 and runs["ga", 5]["post"]["profiles"]["fast"]["trials"] == 2
    assert "cycles" in runs["ga", 5]["post"]["profiles"]["fast"]["swarmbot"]  # carried into the report
    from sbot_drake.experiment2.phases import PHASES
    from sbot_drake.experiment2.report import _all_phases

    with open(tmp_path / "post" / "run5" / "trials_fast.csv", newline="") as stream:
        trial_rows = list(csv.DictReader(stream))
    whole_repertoire = np.mean([all(row[phase] == "1" for phase in PHASES) for row in trial_rows])
    assert runs["ga", 5]["post"]["profiles"]["fast"]["all_phases"] == whole_repertoire
    assert _all_phases(tmp_path / "post" / "run5" / "trials_fast.csv") == whole_repertoire
    hand_made = tmp_path / "trials_hand.csv"  # results.json from before "all_phases": counted from the trials
    hand_made.write_text("seed," + ",".join(PHASES) + "\n1,1,1,1,1\n2,1,1,1,0\n3,0,0,0,0\n4,1,1,1,1\n")
    assert _all_phases(hand_made) == 0.5 and _all_phases(tmp_path / "missing.csv") is None
    assert runs["ga", 5]["post"]["current"] is True  # the post-evaluated network is the run's best
    assert "yes (" in (out / "report.md").read_text() and "the run's current best" in (out / "report.md").read_text()
    assert runs["ga", 5]["verdict"].startswith("provisional") and runs["ga", 6]["verdict"] == "not post-evaluated"
    assert report["ga_vs_cmaes"][0]["generations"] == 2
    text = (out / "report.md").read_text()
    assert "| successful runs | 2 of 10 |" in text and "GA and CMA-ES" in text
    assert "| all four phases in one trial (best group) | yes (Fig. 13) | 0% of fresh trials; Fig. 13: no |" in text
    disassembly_row = next(line for line in text.splitlines() if line.startswith("| disassembly"))
    assert "Fig. 15: " in disassembly_row and "of 2 trials reached the second high area" in disassembly_row
    assert (out / "fig12_runs.png").stat().st_size > 1000
    # A transfer-only post-evaluation without figures: its trials only; the report takes it as
    # a transfer row and keeps Fig. 13/15 from the run's own post-evaluation.
    transfer = tmp_path / "post" / "run5_planar"
    assert main(["postevaluate-ctrnn", str(tmp_path / "ga" / "run5"), "--out", str(transfer), "--trials", "2",
                 "--profiles", "planar", "--no-figures"]) == 0
    assert "not made (--no-figures)" in capsys.readouterr().out
    written = json.loads((transfer / "results.json").read_text())
    assert list(written["profiles"]) == ["planar"] and "fig13" not in written and "fig15" not in written
    assert sorted(f.name for f in transfer.iterdir()) == ["network.json", "results.json", "trials_planar.csv"]
    assert main(["report-ctrnn", str(tmp_path / "ga"), "--post", str(tmp_path / "post"), "--out", str(out)]) == 0
    with_transfer = json.loads((out / "report.json").read_text())
    assert [t["folder"] for t in with_transfer["transfer_post_evaluations"]] == [str(transfer)]
    assert (out / "report.md").read_text().count("Fig. 15: ") == text.count("Fig. 15: ")
    shutil.rmtree(transfer)
    # Two post-evaluations of one run: the one of its latest genotype is reported,
    # whichever folder name sorts last.
    generation = runs["ga", 5]["post"]["generation"]
    for name, offset in (("a_later", 1), ("z_earlier", -1)):
        copy = json.loads((tmp_path / "post" / "run5" / "results.json").read_text())
        copy["provenance"]["generation"] = generation + offset
        copy["profiles"]["fast"]["trials"] = 50 + offset
        (tmp_path / "post" / name).mkdir()
        (tmp_path / "post" / name / "results.json").write_text(json.dumps(copy))
    assert main(["report-ctrnn", str(tmp_path / "ga"), "--post", str(tmp_path / "post"), "--out", str(out)]) == 0
    again = {run["seed"]: run for run in json.loads((out / "report.json").read_text())["runs"]}
    assert again[5]["post"]["generation"] == generation + 1 and again[5]["post"]["profiles"]["fast"]["trials"] == 51
    # A network from none of the runs (an archived run's, say) is listed on its own, not joined.
    copy = json.loads((tmp_path / "post" / "run5" / "results.json").read_text())
    copy["genotype"] = str(tmp_path / "archive" / "run5" / "network.json")
    (tmp_path / "post" / "elsewhere").mkdir()
    (tmp_path / "post" / "elsewhere" / "results.json").write_text(json.dumps(copy))
    assert main(["report-ctrnn", str(tmp_path / "ga"), "--post", str(tmp_path / "post"), "--out", str(out)]) == 0
    data = json.loads((out / "report.json").read_text())
    assert [o["folder"] for o in data["other_post_evaluations"]] == [str(tmp_path / "post" / "elsewhere")]
    assert {run["seed"]: run for run in data["runs"]}[5]["post"]["generation"] == generation + 1
    text = (out / "report.md").read_text()
    assert "## Post-evaluations of networks from outside these runs" in text and "post/elsewhere` |" in text
    # A post-evaluation without fast trials of a run's network (given as another
    # post-evaluation's network.json: its provenance names the run) adds transfer rows,
    # labelled with the 3d model, and leaves the run's verdict alone.
    copy = json.loads((tmp_path / "post" / "run5" / "results.json").read_text())
    copy.update(genotype=str(tmp_path / "post" / "run5" / "network.json"), model_3d_version=2,
                profiles={"3d": copy["profiles"]["fast"]})
    (tmp_path / "post" / "run5_3d").mkdir()
    (tmp_path / "post" / "run5_3d" / "results.json").write_text(json.dumps(copy))
    del copy["model_3d_version"]  # made before the field: the first 3d model
    (tmp_path / "post" / "run5_3d_old").mkdir()
    (tmp_path / "post" / "run5_3d_old" / "results.json").write_text(json.dumps(copy))
    assert main(["report-ctrnn", str(tmp_path / "ga"), "--post", str(tmp_path / "post"), "--out", str(out)]) == 0
    data = json.loads((out / "report.json").read_text())
    transfers = data["transfer_post_evaluations"]
    assert [(t["method"], t["seed"], t["model_3d_version"]) for t in transfers] == [("ga", 5, 2), ("ga", 5, 1)]
    assert {run["seed"]: run for run in data["runs"]}[5]["post"]["generation"] == generation + 1
    text = (out / "report.md").read_text()
    assert "| 3d (model 2), `" in text and "| 3d (model 1), `" in text
    # The chain is not followed through a post-evaluation of another engine version: an
    # archived one names the run's folder as it was then, now another run's.
    archived = json.loads((tmp_path / "post" / "run5" / "results.json").read_text())
    archived["engine_version"] = copy["engine_version"] - 1
    (tmp_path / "archived_post").mkdir()
    (tmp_path / "archived_post" / "results.json").write_text(json.dumps(archived))
    copy["genotype"] = str(tmp_path / "archived_post" / "network.json")
    (tmp_path / "post" / "run5_3d_old" / "results.json").write_text(json.dumps(copy))
    assert main(["report-ctrnn", str(tmp_path / "ga"), "--post", str(tmp_path / "post"), "--out", str(out)]) == 0
    data = json.loads((out / "report.json").read_text())
    assert [t["model_3d_version"] for t in data["transfer_post_evaluations"]] == [2]
    assert str(tmp_path / "post" / "run5_3d_old") in [o["folder"] for o in data["other_post_evaluations"]]
    shutil.rmtree(tmp_path / "post" / "run5_3d")
    shutil.rmtree(tmp_path / "post" / "run5_3d_old")
    # A failure is decided only by a post-evaluation made once the run had finished its
    # generations: run 6 has finished, but a post-evaluation from after its first generation
    # leaves it "unsuccessful so far".
    copy = json.loads((tmp_path / "post" / "run5" / "results.json").read_text())
    copy["genotype"] = str(tmp_path / "ga" / "run6")
    copy["profiles"]["fast"].update(trials=100, success_rate=0.1)
    for made_at, expected in ((1, "unsuccessful so far"), (2, "unsuccessful")):
        copy["provenance"]["generations_run"] = made_at
        (tmp_path / "post" / "run6").mkdir(exist_ok=True)
        (tmp_path / "post" / "run6" / "results.json").write_text(json.dumps(copy))
        assert main(["report-ctrnn", str(tmp_path / "ga"), "--post", str(tmp_path / "post"), "--out", str(out)]) == 0
        run6 = {run["seed"]: run for run in json.loads((out / "report.json").read_text())["runs"]}[6]
        assert run6["generations_done"] == 2 and run6["verdict"] == expected
        assert f"after {made_at} generations" in (out / "report.md").read_text()
    # Of two post-evaluations, the one made later in the run is joined, even of an older network.
    copy["provenance"].update(generations_run=1, generation=copy["provenance"]["generation"] + 1)
    copy["profiles"]["fast"]["trials"] = 77
    (tmp_path / "post" / "run6_early").mkdir()
    (tmp_path / "post" / "run6_early" / "results.json").write_text(json.dumps(copy))
    assert main(["report-ctrnn", str(tmp_path / "ga"), "--post", str(tmp_path / "post"), "--out", str(out)]) == 0
    run6 = {run["seed"]: run for run in json.loads((out / "report.json").read_text())["runs"]}[6]
    assert run6["post"]["folder"] == str(tmp_path / "post" / "run6") and run6["verdict"] == "unsuccessful"
    # A run stopped during its generation 0 (run.json, no fitness.csv or one without rows) is
    # listed as started, not an error; a fitness.csv that cannot be read is one.
    (tmp_path / "ga" / "run7").mkdir()
    (tmp_path / "ga" / "run7" / "run.json").write_text((tmp_path / "ga" / "run6" / "run.json").read_text())
    for header_only in (False, True):
        if header_only:
            (tmp_path / "ga" / "run7" / "fitness.csv").write_text("generation,best,mean,worst\n")
        assert main(["report-ctrnn", str(tmp_path / "ga"), "--post", str(tmp_path / "post"), "--out", str(out)]) == 0
        data = json.loads((out / "report.json").read_text())
        assert data["started_runs"] == [str(tmp_path / "ga" / "run7")] and len(data["runs"]) == 2
        assert "started, no generation finished yet" in (out / "report.md").read_text()
    (tmp_path / "ga" / "run7" / "fitness.csv").write_text("generation,best,mean,worst\n0,x,1,1\n")
    assert main(["report-ctrnn", str(tmp_path / "ga"), "--out", str(out)]) == 2
    assert "run7/fitness.csv: cannot read it" in capsys.readouterr().err
    shutil.rmtree(tmp_path / "ga" / "run7")
    capsys.readouterr()
    (tmp_path / "ga" / "run6" / "run.json").write_text("{broken")
    assert main(["report-ctrnn", str(tmp_path / "ga"), "--out", str(out)]) == 2
    assert "run6/run.json" in capsys.readouterr().err
    assert main(["report-ctrnn", str(tmp_path / "nothing"), "--out", str(out)]) == 2
    assert main(["report-ctrnn", str(tmp_path / "es"), "--post", str(tmp_path / "nothing"), "--out", str(out)]) == 2
    assert "nothing: not a folder of post-evaluations" in capsys.readouterr().err


def test_fig12_examples_take_decided_runs_only():
    from sbot_drake.experiment2.report import Report, RunSummary, fig12_examples

    def run(seed, verdict, best, generations, method="ga"):
        return RunSummary(f"r{seed}", method, seed, 1000, generations, best, 0, best, 0.0, verdict=verdict)

    report = Report([run(1, "successful", 0.5, 900), run(2, "successful", 0.7, 100), run(3, "unsuccessful", 0.9, 50),
                     run(4, "unsuccessful", 0.1, 800), run(5, "provisional: successful on 20 of 100 trials", 0.99, 999),
                     run(6, "successful", 0.95, 1000, method="cmaes")])
    examples = fig12_examples(report)
    assert examples["successful"].seed == 2 and examples["unsuccessful"].seed == 4
    assert fig12_examples(Report([run(5, "not post-evaluated", 0.3, 10)])) == {}
    # While no run has finished unsuccessful, the longest "unsuccessful so far" stands in.
    ongoing = Report([run(7, "unsuccessful so far", 0.2, 150), run(8, "unsuccessful so far", 0.3, 40)])
    assert fig12_examples(ongoing)["unsuccessful"].seed == 7
    assert fig12_examples(Report([*ongoing.runs, run(9, "unsuccessful", 0.1, 1000)]))["unsuccessful"].seed == 9
    # a decided CMA-ES failure before a GA run unsuccessful so far (2026-12-18: GA run 2 against CMA-ES run 1)
    assert fig12_examples(Report([*ongoing.runs, run(10, "unsuccessful", 0.1, 250, method="cmaes")]))["unsuccessful"].seed == 10


def test_a_failure_is_decided_only_when_the_run_has_finished():
    from sbot_drake.experiment2.report import verdict

    def post(rate, trials=100):
        return {"profiles": {"fast": {"success_rate": rate, "trials": trials}}}

    assert verdict(post(0.10), finished=True) == "unsuccessful"
    assert verdict(post(0.10), finished=False) == "unsuccessful so far"
    assert verdict(post(0.30), finished=False) == "successful"  # it has produced a network that self-assembles
    assert verdict(post(0.30, trials=20), finished=False).startswith("provisional: successful")
    assert verdict({"profiles": {}}) == "not post-evaluated in fast"


def test_time_limit_stops_cleanly_after_a_generation_and_resume_finishes_the_run(tmp_path, capsys):
    small = ["--seed", "4", "--population", "4", "--parents", "2", "--trials", "1", "--cycles", "20", "--backend",
             "serial", "--scenes", "2"]
    whole, split = tmp_path / "whole", tmp_path / "split"
    assert main(["evolve-ctrnn", *small, "--generations", "3", "--out", str(whole)]) == 0
    # --runs 2 with no time to spare: run 4 stops after its first generation, run 5 never starts.
    assert main(["evolve-ctrnn", *small, "--runs", "2", "--generations", "3", "--time-limit", "0", "--out", str(split)]) == 0
    assert "stopped at the time limit after generation 1 of run 4" in capsys.readouterr().out
    assert len((split / "run4" / "fitness.csv").read_text().splitlines()) == 2 and not (split / "run5").exists()
    assert main(["evolve-ctrnn", *small, "--runs", "2", "--generations", "3", "--resume", "--out", str(split)]) == 0
    assert (split / "run4" / "fitness.csv").read_text() == (whole / "fitness.csv").read_text()
    finished = capsys.readouterr().out  # one line per run this command evolved, then the whole batch's
    assert "run 4: best fitness" in finished and "run 5: best fitness" in finished
    assert f"runs 4..5 have 3 generations each; {split}" in finished
    assert main(["evolve-ctrnn", "--method", "cmaes", *small, "--generations", "2", "--time-limit", "0",
                 "--out", str(tmp_path / "es")]) == 0
    assert "after generation 1 of cmaes run 4" in capsys.readouterr().out
    assert main(["evolve-ctrnn", *small, "--generations", "2", "--time-limit", "-1", "--out", str(tmp_path / "bad")]) == 2
    assert "--time-limit" in capsys.readouterr().err


def test_screening_ranks_by_mean_fitness_or_by_success_rate_ties_to_the_earlier_candidate():
    from sbot_drake.experiment2.selection import choose

    rows = [{"screen_mean": 0.57, "screen_success": 0.35}, {"screen_mean": 0.18, "screen_success": 0.80},
            {"screen_mean": 0.20, "screen_success": 0.80}, {"screen_mean": 0.57, "screen_success": 0.10}]
    assert choose(rows, "fitness") == 0  # 0 and 3 tie on F: the earlier
    assert choose(rows, "success") == 2  # 1 and 2 tie on success: the higher F
    assert choose(rows[:2] + rows[1:2], "success") == 1  # a full tie: the earlier
    with pytest.raises(ValueError, match="'median' is not one of fitness, success"):
        choose(rows, "median")


def test_select_screens_the_best_ever_and_the_latest_elites_on_their_own_trials(tmp_path, capsys):
    from sbot_drake.evolution.checkpoint import load_checkpoint
    from sbot_drake.experiment2.engine import BatchedCorridor, TrialTask
    from sbot_drake.experiment2.genotype import decode_genotype, load_network
    from sbot_drake.experiment2.postevaluate import fresh_seeds
    from sbot_drake.experiment2.selection import candidates, choose, screening_seeds, select

    run = tmp_path / "ga" / "run7"
    assert main(["evolve-ctrnn", "--seed", "7", "--generations", "2", "--population", "6", "--parents", "3",
                 "--trials", "1", "--cycles", "20", "--backend", "serial", "--scenes", "3", "--out", str(run)]) == 0
    state = load_checkpoint(run / "checkpoint.json")
    offered = candidates(run)
    assert offered[0].label == "best ever"
    np.testing.assert_array_equal(offered[0].parameters, load_network(run)[0])
    # the latest generation's best 3 by their scores, the best-ever one not repeated
    top = [decode_genotype(state.population[k]).flat() for k in np.argsort(-np.asarray(state.fitness), kind="stable")[:3]]
    assert 2 <= len(offered) <= 4 and all(any(np.array_equal(c.parameters, t) for t in top) for c in offered[1:])
    assert all(c.label.endswith(f"of generation {state.generation}") for c in offered[1:])
    assert len({c.parameters.tobytes() for c in offered}) == len(offered)
    assert not set(screening_seeds(0, 20)) & set(fresh_seeds(0, 100))  # independent of the verdict's trials

    pick, rows = select(run, trials=2, backend="serial", workers=1, log=lambda line: None)
    assert len(rows) == len(offered) and sum(bool(r.get("chosen")) for r in rows) == 1
    chosen = next(r for r in rows if r.get("chosen"))
    assert chosen["screen_mean"] == max(r["screen_mean"] for r in rows) and chosen["candidate"] == pick.label
    engine = BatchedCorridor(scenes=2)  # the screening's number, recomputed on its own
    alone = engine.run([TrialTask(pick.parameters, s) for s in screening_seeds(0, 2)])
    assert chosen["screen_mean"] == np.mean([o.fitness for o in alone])

    post = tmp_path / "post" / "run7"
    assert main(["postevaluate-ctrnn", str(run), "--select", "2", "--out", str(post), "--trials", "2", "--no-replays"]) == 0
    results = json.loads((post / "results.json").read_text())
    assert results["selection"] == {"trials": 2, "candidates": len(rows), "chosen": pick.label, "rank": "fitness"}
    assert results["provenance"]["candidate"] == pick.label and "screening" in results["provenance"]["selected_by"]
    assert json.loads((post / "network.json").read_text())["parameters"] == [float(v) for v in pick.parameters]
    assert len((post / "selection.csv").read_text().splitlines()) == len(rows) + 1
    assert main(["report-ctrnn", str(tmp_path / "ga"), "--post", str(tmp_path / "post"), "--out", str(tmp_path / "report")]) == 0
    assert "chosen on screening trials by mean F" in (tmp_path / "report" / "report.md").read_text()
    capsys.readouterr()
    assert main(["postevaluate-ctrnn", str(run / "best_genotype.json"), "--select", "2", "--out", str(tmp_path / "p2")]) == 2
    assert "needs a run folder" in capsys.readouterr().err
    assert main(["postevaluate-ctrnn", str(run), "--select", "-1", "--out", str(tmp_path / "p3")]) == 2
    assert "--select" in capsys.readouterr().err and not (tmp_path / "p2").exists() and not (tmp_path / "p3").exists()
    assert main(["postevaluate-ctrnn", str(run), "--rank", "success", "--out", str(tmp_path / "p4")]) == 2
    assert "give --select N as well" in capsys.readouterr().err and not (tmp_path / "p4").exists()
    by_success = tmp_path / "post_success" / "run7"
    assert main(["postevaluate-ctrnn", str(run), "--select", "2", "--rank", "success", "--out", str(by_success),
                 "--trials", "1", "--no-replays"]) == 0
    with open(by_success / "selection.csv", newline="") as stream:
        table = list(csv.DictReader(stream))
    assert [r["screen_mean"] for r in table] == [f"{r['screen_mean']:.6f}" for r in rows]  # the same screening
    assert table[choose([{"screen_mean": float(r["screen_mean"]), "screen_success": float(r["screen_success"])}
                         for r in table], "success")]["chosen"] == "1"
    assert json.loads((by_success / "results.json").read_text())["provenance"]["rank"] == "success"
    # an analysis, not a verdict: listed on its own, the run's verdict still from the mean-F choice
    (tmp_path / "post" / "run7_success").mkdir()
    for name in ("results.json", "trials_fast.csv"):
        (tmp_path / "post" / "run7_success" / name).write_text((by_success / name).read_text())
    assert main(["report-ctrnn", str(tmp_path / "ga"), "--post", str(tmp_path / "post"), "--out",
                 str(tmp_path / "report_success")]) == 0
    data = json.loads((tmp_path / "report_success" / "report.json").read_text())
    assert data["runs"][0]["post"]["folder"] == str(post) and data["runs"][0]["post"]["rank"] == "fitness"
    assert [o["folder"] for o in data["other_post_evaluations"]] == [str(tmp_path / "post" / "run7_success")]
    text = (tmp_path / "report_success" / "report.md").read_text()
    assert "run7_success` |" in text and "chosen on screening trials by success rate) |" in text
    (tmp_path / "empty").mkdir()
    with pytest.raises(Exception, match="empty"):
        candidates(tmp_path / "empty")
