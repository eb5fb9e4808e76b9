"""`sbot-drake evolve-assembly` and `sbot-drake transport`: tiny runs end to end, and bad
input (exit 2, the message names the option or file, nothing written or overwritten)."""
import csv
import json
import math
import os
import signal

import pytest

from sbot_drake.cli import main
from sbot_drake.controllers.weights import ASSEMBLY_ENCODING, load_weights_file
from sbot_drake.evolution import ga, load_genotype

HAND = "-2,4,0,0,1,4,-2,0,0,-0.5,3,3,0,0,-4"


def _hand_genotype(tmp_path):
    from sbot_drake.evolution import save_genotype

    values = [float(x) for x in HAND.split(",")]
    path = tmp_path / "hand.json"
    save_genotype(path, ASSEMBLY_ENCODING, ASSEMBLY_ENCODING.encode(values), {"note": "hand-made, for tests"})
    return path


def test_evolve_assembly_tiny_run_writes_genotype_with_provenance(tmp_path, capsys):
    out = tmp_path / "evo"
    assert main(["evolve-assembly", "--generations", "2", "--population", "4", "--parents", "2", "--trials", "1",
                 "--duration", "1", "--robots", "2", "--workers", "1", "--seed", "5", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.out.splitlines()[0].startswith("seed 5;")
    assert "generation 2/2" in captured.err  # progress
    for name in ("assembly_weights.json", "fitness.csv", "fitness.png", "run.json", "checkpoint.json"):
        assert (out / name).is_file(), name
    record = load_genotype(out / "assembly_weights.json", ASSEMBLY_ENCODING)
    assert record.provenance["seed"] == 5 and record.provenance["generations"] == 2
    assert len(load_weights_file(out / "assembly_weights.json")) == 15
    with open(out / "fitness.csv") as f:
        assert len(list(csv.DictReader(f))) == 2
    # The same command again refuses to overwrite the run ...
    before = (out / "checkpoint.json").read_text()
    assert main(["evolve-assembly", "--generations", "2", "--population", "4", "--parents", "2", "--out", str(out)]) == 2
    assert "--resume" in capsys.readouterr().err
    assert (out / "checkpoint.json").read_text() == before


def test_evolve_assembly_stopped_by_sigterm_says_so_and_resumes_to_the_same_run(tmp_path, monkeypatch, capsys):
    tiny = ["evolve-assembly", "--generations", "3", "--population", "4", "--parents", "2", "--trials", "1",
            "--duration", "1", "--robots", "2", "--workers", "1", "--seed", "5", "--backend", "serial"]
    assert main(tiny + ["--out", str(tmp_path / "whole")]) == 0
    saved = []

    def save_then_sigterm(*args, **kwargs):  # SIGTERM right after generation 0's checkpoint
        real_save(*args, **kwargs)
        saved.append(1)
        if len(saved) == 1:
            os.kill(os.getpid(), signal.SIGTERM)

    real_save = ga.save_checkpoint
    monkeypatch.setattr(ga, "save_checkpoint", save_then_sigterm)
    stopped = tmp_path / "stopped"
    capsys.readouterr()
    assert main(tiny + ["--out", str(stopped)]) == 143
    assert "stopped by SIGTERM during a generation" in capsys.readouterr().out
    assert json.loads((stopped / "checkpoint.json").read_text())["generation"] == 0
    monkeypatch.setattr(ga, "save_checkpoint", real_save)
    assert main(tiny + ["--out", str(stopped), "--resume"]) == 0
    assert (stopped / "fitness.csv").read_text() == (tmp_path / "whole" / "fitness.csv").read_text()


@pytest.mark.parametrize("argv, complaint", [
    (["--population", "7", "--parents", "2"], "--population (7) must be a multiple of --parents (2)"),
    (["--generations", "0"], "--generations"),
    (["--workers", "0"], "--workers"),
    (["--seed", "-1"], "--seed"),
    (["--duration", "0"], "--duration"),
])
def test_evolve_assembly_bad_options(tmp_path, capsys, argv, complaint):
    out = tmp_path / "evo"
    assert main(["evolve-assembly", "--out", str(out)] + argv) == 2
    assert complaint in capsys.readouterr().err
    assert not out.exists()


def test_evolve_assembly_corrupt_checkpoint_is_named(tmp_path, capsys):
    out = tmp_path / "evo"
    out.mkdir()
    (out / "checkpoint.json").write_text('{"format": "sbot')
    assert main(["evolve-assembly", "--resume", "--out", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "checkpoint.json" in err
    assert (out / "checkpoint.json").read_text() == '{"format": "sbot'


def test_transport_tiny_run_writes_tables_figures_and_replay(tmp_path, capsys):
    out = tmp_path / "tr"
    weights = _hand_genotype(tmp_path)
    assert main(["transport", "--trials", "2", "--workers", "1", "--duration", "3", "--profile", "fast",
                 "--seed", "3", "--weights", str(weights), "--out", str(out), "--html-trial", "1"]) == 0
    captured = capsys.readouterr()
    assert captured.out.startswith("seed 3;")
    assert "trial 2/2 done" in captured.err
    for name in ("trials.csv", "trials.json", "fig9a.png", "fig9b.png", "fig9c.png", "prey_paths.png", "fig6a.png",
                 "results.md", "summary.json", "replay_trial01.html", "trials/00/prey_path.csv", "trials/01/events.csv"):
        assert (out / name).is_file(), name
    data = json.loads((out / "trials.json").read_text())
    assert data["config"]["seed"] == 3 and len(data["seeds"]) == 2 and len(data["trials"]) == 2
    table = (out / "results.md").read_text()
    assert "| successful transports | 25 / 30 |" in table and "| mean transport speed |" in table
    assert (out / "replay_trial01.html").stat().st_size > 100_000


def test_transport_runs_in_fast_wheels_and_measures_its_model_there(tmp_path, capsys):
    # transfer: the same controller and starts in another physics; its model properties too
    from sbot_drake.experiment1.calibration import model_properties

    out = tmp_path / "wheels"
    assert main(["transport", "--trials", "1", "--workers", "1", "--duration", "2", "--profile", "fast-wheels",
                 "--seed", "3", "--out", str(out)]) == 0
    assert "(fast-wheels)" in capsys.readouterr().out
    assert json.loads((out / "trials.json").read_text())["config"]["profile"] == "fast-wheels"
    measured = json.loads((out / "summary.json").read_text())["model_properties"]
    assert measured == {**model_properties("fast-wheels"), "profile": "fast-wheels"}
    assert measured["star_speed"] != model_properties("fast")["star_speed"]  # another plant: other speeds
    assert main(["transport", "--profile", "2d", "--out", str(tmp_path / "x")]) == 2
    assert not (tmp_path / "x").exists()


def test_transport_compare_runs_four_configurations_on_the_same_starts(tmp_path, capsys):
    out = tmp_path / "cmp"
    weights = _hand_genotype(tmp_path)
    assert main(["transport", "--compare", "--trials", "1", "--workers", "1", "--duration", "1", "--profile", "fast",
                 "--weights", str(weights), "--out", str(out)]) == 0
    seeds = set()
    for name in ("paper", "collective", "paper_disabled", "collective_disabled"):
        data = json.loads((out / name / "trials.json").read_text())
        seeds.add(tuple(data["seeds"]))
        if name.endswith("disabled"):
            assert data["trials"][0]["working_robots"] == 5
    assert len(seeds) == 1
    assert "collective_disabled" in (out / "comparison.md").read_text()
    summary = json.loads((out / "comparison.json").read_text())
    assert set(summary) == {"paper", "collective", "paper_disabled", "collective_disabled"}
    assert not math.isnan(summary["paper"]["trials"])


@pytest.mark.parametrize("argv, complaint", [
    (["--trials", "0"], "--trials"),
    (["--workers", "0"], "--workers"),
    (["--trials", "2", "--html-trial", "2"], "--html-trial"),
    (["--duration", "-3"], "--duration"),
    (["--seed", "-4"], "--seed"),
])
def test_transport_bad_options(tmp_path, capsys, argv, complaint):
    out = tmp_path / "tr"
    assert main(["transport", "--out", str(out)] + argv) == 2
    assert complaint in capsys.readouterr().err
    assert not out.exists()


def test_transport_corrupt_weights_file_is_named(tmp_path, capsys):
    bad = tmp_path / "weights.json"
    bad.write_text('{"format": "sbot_drake.evolution.genotype", "version": 1, "bits": "0101"}')
    out = tmp_path / "tr"
    assert main(["transport", "--weights", str(bad), "--out", str(out)]) == 2
    assert "weights.json" in capsys.readouterr().err
    assert not out.exists()


def test_transport_unknown_option_exits_2(capsys):
    assert main(["transport", "--rules", "paper"]) == 2
