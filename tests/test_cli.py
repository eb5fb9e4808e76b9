"""The sbot-drake command (cli.py), run in process through `main(argv)`.

Exit status 0 done, 1 diverged (log saved, marked), 2 bad input (message names the field or
robot, nothing written); argparse's own usage errors exit 2 as well.
"""
import csv
import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from sbot_drake.cli import main
from sbot_drake.scenario import load_scenario
from sbot_drake.trial import TrialRunner

ROOT = Path(__file__).resolve().parent.parent
DEMO = ROOT / "experiments" / "scenarios" / "demo.yaml"
LOG_FILES = ("summary.json", "poses.csv", "trial.npz", "events.csv", "scenario.yaml", "seed.txt")


def _write(tmp_path: Path, text: str, name: str = "bad.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_simulate_demo_writes_the_log_and_replay(tmp_path, capsys):
    out, html = tmp_path / "run", tmp_path / "replay.html"
    assert main(["simulate", str(DEMO), "--duration", "4", "--seed", "3", "--out", str(out), "--html", str(html),
                 "--record", "traction, torques"]) == 0
    stdout = capsys.readouterr().out
    assert stdout.splitlines()[0] == "seed 3"
    for name in LOG_FILES:
        assert (out / name).is_file(), name
    assert html.stat().st_size > 100_000
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "ok" and summary["seed"] == 3 and summary["sim_s"] == pytest.approx(4.0)
    assert summary["signals"] == ["torques", "traction"]
    assert (out / "seed.txt").read_text().strip() == "3"
    assert (out / "scenario.yaml").read_text() == DEMO.read_text()
    with open(out / "events.csv") as f:
        events = list(csv.DictReader(f))
    # The demo's first grips: sbot2 onto the prey (t = 3.1 s), then sbot5 (t = 3.6 s).
    assert [(e["robot"], e["event"], e["target"]) for e in events] == [("2", "connect", "6"), ("5", "connect", "6")]
    with open(out / "poses.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 41 * 6  # 0 .. 4 s at 10 Hz, six s-bots


def test_simulate_default_out_dir_is_named_after_the_scenario(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    path = _write(tmp_path, """
        profile: fast
        robots: [{x: 0, y: 0, controller: {schedule: [{t: 0, left: 6.5, right: 6.5}]}}]
    """, "tiny.yaml")
    assert main(["simulate", str(path), "--duration", "1", "--no-noise"]) == 0
    summary = json.loads((tmp_path / "out" / "tiny" / "summary.json").read_text())
    assert summary["noise"] is False and summary["duration"] == 1.0


BAD_SCENARIOS = {
    "unknown field": ("robots: [{x: 0, y: 0, z: 1}]", "z"),
    "wrong type": ("robots: [{x: abc, y: 0}]", "x"),
    "negative count": ("robots: [{x: 0, y: 0}]\nrandom_robots: [{count: -2}]", "random_robots[0].count"),
    "overlapping robots": ("robots: [{x: 0, y: 0}, {x: 0.05, y: 0}]", "robots[0] (sbot0) overlaps robots[1] (sbot1)"),
    "unknown controller": ("robots: [{x: 0, y: 0, controller: !Neural {}}]", "robots[0].controller: unknown controller !Neural"),
    "unknown profile": ("profile: 2d\nrobots: [{x: 0, y: 0}]", "profile"),
}


@pytest.mark.parametrize("case", sorted(BAD_SCENARIOS))
def test_bad_scenario_exits_2_naming_the_problem_and_writes_nothing(case, tmp_path, capsys):
    text, named = BAD_SCENARIOS[case]
    path = _write(tmp_path, text)
    out = tmp_path / "out"
    assert main(["simulate", str(path), "--out", str(out), "--html", str(tmp_path / "r.html")]) == 2
    stderr = capsys.readouterr().err
    assert stderr.startswith("error: ") and named in stderr, stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]


def test_missing_scenario_file(tmp_path, capsys):
    assert main(["simulate", str(tmp_path / "nowhere.yaml"), "--out", str(tmp_path / "out")]) == 2
    assert "nowhere.yaml: no such scenario file" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("options, named", [
    (["--record", "traction,smell"], "--record: unknown signal 'smell'"),
    (["--duration", "0"], "--duration"),
    (["--duration", "-5"], "--duration"),
    (["--duration", "nan"], "--duration"),
    (["--seed", "-1"], "--seed"),
])
def test_bad_option_values_exit_2_and_leave_an_existing_out_dir_alone(options, named, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "summary.json").write_text("earlier run")
    assert main(["simulate", str(DEMO), "--out", str(out), *options]) == 2
    assert named in capsys.readouterr().err
    assert [p.name for p in out.iterdir()] == ["summary.json"]
    assert (out / "summary.json").read_text() == "earlier run"


def test_diverged_trial_exits_1_and_saves_the_log_marked(tmp_path, monkeypatch, capsys):
    calls = []

    def diverge_at_step_5(runner):
        calls.append(1)
        return "forced by the test" if len(calls) > 5 else ""

    monkeypatch.setattr(TrialRunner, "check_divergence", diverge_at_step_5)
    path = _write(tmp_path, "profile: fast\nrobots: [{x: 0, y: 0}]", "ok.yaml")
    out = tmp_path / "out"
    assert main(["simulate", str(path), "--duration", "2", "--out", str(out)]) == 1
    assert "diverged: forced by the test" in capsys.readouterr().err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged" and summary["failure"] == "forced by the test"
    assert summary["sim_s"] == pytest.approx(0.5)


@pytest.mark.parametrize("stop, status", [("SIGTERM", 143), ("SIGINT", 130)])
def test_a_stopped_command_says_so_and_exits_128_plus_the_signal(stop, status, tmp_path, monkeypatch, capsys):
    # SIGTERM (a batch system's or a session's end) takes Ctrl-C's path in every command
    calls = []

    def stop_at_step_5(runner):
        calls.append(1)
        if len(calls) == 5:
            os.kill(os.getpid(), signal.SIGTERM) if stop == "SIGTERM" else signal.raise_signal(signal.SIGINT)
        return ""

    monkeypatch.setattr(TrialRunner, "check_divergence", stop_at_step_5)
    # a shell's background job starts with SIGINT ignored, so Ctrl-C would never arrive:
    # give this test Python's own SIGINT handler whatever started pytest
    interrupt_handler = signal.signal(signal.SIGINT, signal.default_int_handler)
    before = signal.getsignal(signal.SIGTERM)
    path = _write(tmp_path, "profile: fast\nrobots: [{x: 0, y: 0}]", "ok.yaml")
    out = tmp_path / "out"
    try:
        exit_status = main(["simulate", str(path), "--duration", "2", "--out", str(out)])
    finally:
        signal.signal(signal.SIGINT, interrupt_handler)
    assert exit_status == status
    assert f"stopped by {stop}: sbot-drake simulate did not finish" in capsys.readouterr().err
    assert len(calls) == 5 and not (out / "summary.json").exists()
    assert signal.getsignal(signal.SIGTERM) is before


def test_unknown_options_and_commands_exit_2(capsys):
    assert main(["simulate", str(DEMO), "--bogus"]) == 2
    assert main(["frobnicate"]) == 2
    assert main([]) == 2
    assert "usage: sbot-drake" in capsys.readouterr().err


@pytest.mark.parametrize("command", [[], ["simulate"], ["diagram"], ["bench"], ["models"]])
def test_help_of_every_command(command, capsys):
    assert main([*command, "--help"]) == 0
    assert capsys.readouterr().out.startswith("usage: sbot-drake")


def test_diagram_command_bad_scenario_writes_nothing(tmp_path, capsys):
    path = _write(tmp_path, "robots: [{x: 0, y: 0, colour: red}]")
    assert main(["diagram", str(path), "--out", str(tmp_path / "d")]) == 2
    assert "colour" in capsys.readouterr().err
    assert not (tmp_path / "d").exists()


def test_models_command_writes_the_sdf_files(tmp_path, capsys):
    assert main(["models", "--out", str(tmp_path)]) == 0
    committed = ROOT / "models" / "sdf"
    for path in committed.glob("*.sdf"):
        assert (tmp_path / path.name).read_text() == path.read_text(), path.name


def test_python_dash_m_entry_point():
    result = subprocess.run([sys.executable, "-m", "sbot_drake", "--help"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and "simulate" in result.stdout


def test_example_scenarios_load():
    paths = sorted((ROOT / "experiments" / "scenarios").glob("*.yaml"))
    assert DEMO in paths
    for path in paths:
        load_scenario(path)


def test_demo_shows_a_chain_a_pull_and_a_transport():
    record = TrialRunner(load_scenario(DEMO)).run()
    assert record.ok, record.failure
    prey = record.num_robots
    events = [(i, kind, target) for _, i, kind, target in record.events]
    assert events == [(2, "connect", prey), (5, "connect", prey), (3, "connect", 2), (4, "connect", 3),
                      (0, "connect", 1), (0, "release", 1)]
    assert sorted(record.final_edges) == [(2, prey), (3, 2), (4, 3), (5, prey)]  # the chain 4 -> 3 -> 2 -> prey
    assert record.prey[-1, 0] - record.prey[0, 0] > 0.3  # four s-bots move the prey (m)
    pulled = record.poses[:, 1, 0]
    assert pulled[130] - pulled[70] > 0.3  # sbot0 pulls sbot1 back between 7 and 13 s (m)
