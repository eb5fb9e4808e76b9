"""The benchmark runs end to end in --quick mode and writes every case with finite,
positive figures. Speed is reported by the benchmark, never asserted here."""
import json
import math

import pytest

from sbot_drake import bench

CASE_KEYS = ("case", "robots", "profile", "sim_s", "wall_s", "realtime_factor", "bare_plant_wall_s",
             "overhead_ratio", "peak_rss_mb", "build_s", "cost_per_robot_ms_per_sim_s")
POSITIVE = ("sim_s", "wall_s", "realtime_factor", "bare_plant_wall_s", "overhead_ratio", "peak_rss_mb", "build_s",
            "cost_per_robot_ms_per_sim_s")


def _positive_finite(value) -> bool:
    return isinstance(value, (int, float)) and math.isfinite(value) and value > 0


def test_scenes_are_valid_and_do_not_overlap():
    for case in bench.CASES:
        scenario = bench.scenario_for(case, 1.0)  # validate() raises on overlaps
        assert scenario.num_robots == case.robots
        assert (scenario.prey is not None) == case.prey
        assert scenario.noise


def test_quick_benchmark_writes_every_case(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert bench.main(["--quick", "--json", str(out), "--suite", "core"]) == 0
    rows = {row["case"]: row for row in json.loads(out.read_text())}
    assert set(rows) == {case.name for case in bench.CASES} | {bench.MEMORY_CASE}
    for case in bench.CASES:
        row = rows[case.name]
        assert all(key in row for key in CASE_KEYS), row
        assert (row["robots"], row["profile"]) == (case.robots, case.profile)
        assert all(_positive_finite(row[key]) for key in POSITIVE), row
        assert row["sim_s"] == pytest.approx(case.sim_s / bench.QUICK_DIVISOR)
        assert row["status"] == "ok", row["failure"]
    memory = rows[bench.MEMORY_CASE]
    assert memory["trials"] == bench.MEMORY_TRIALS_QUICK
    assert math.isfinite(memory["growth_mb"])
    assert _positive_finite(memory["peak_rss_mb"])
    printed = capsys.readouterr().out
    assert all(case.name in printed for case in bench.CASES) and "growth" in printed


def test_quick_transport_suite_reports_trial_and_workers(tmp_path, capsys, monkeypatch):
    # Experiment 1 cases: one trial and the multi-trial run with 1 and 2 workers.
    out = tmp_path / "bench.json"
    assert bench.main(["--quick", "--json", str(out), "--suite", "transport"]) == 0
    rows = {row["case"]: row for row in json.loads(out.read_text())}
    assert set(rows) == set(bench.TRANSPORT_CASES)
    assert all(_positive_finite(r["wall_s"]) and r["status"] == "ok" for r in rows.values())
    assert rows["f_transport_30_w1"]["sim_s"] == rows["f_transport_30_w2"]["sim_s"]  # the same trials
    printed = capsys.readouterr().out
    assert "speed-up with 2 workers" in printed and "e_transport_300s" in printed


def test_evaluation_suites_of_one_experiment_run_only_its_cases(tmp_path, monkeypatch):
    """The cases themselves are measured in the test below (suite `evaluation` runs both)."""
    from sbot_drake.experiment2 import bench as evaluation_bench

    ran = []
    row = dict(case="x", robots=3, scenes=1, workers=1, sim_s=1.0, wall_s=1.0, cpu_s=1.0, trial_s_per_cpu_s=1.0, realtime_factor=1.0)
    monkeypatch.setattr(evaluation_bench, "experiment1", lambda quick: ran.append(("1", quick)) or [row])
    monkeypatch.setattr(evaluation_bench, "experiment2", lambda quick, log: ran.append(("2", quick)) or [row])
    out = tmp_path / "e2.json"
    assert bench.main(["--quick", "--json", str(out), "--suite", "evaluation-experiment2"]) == 0
    assert ran == [("2", True)] and json.loads(out.read_text()) == [row]
    assert bench.main(["--suite", "evaluation-experiment1"]) == 0
    assert ran == [("2", True), ("1", False)]


def test_quick_evaluation_benchmark_writes_every_case(tmp_path):
    out = tmp_path / "evaluation.json"
    assert bench.main(["--quick", "--json", str(out), "--suite", "evaluation"]) == 0
    rows = json.loads(out.read_text())
    cases = {r["case"] for r in rows}
    assert cases == {"a_batched", "a_bare_plant", "b_single", "c_generation", "d_transport_30", "d_assembly_generation",
                     "e_cost_per_robot"}
    for r in rows:
        for key in ("robots", "scenes", "workers", "sim_s", "wall_s", "cpu_s", "trial_s_per_cpu_s", "realtime_factor"):
            assert _positive_finite(r[key]), (r["case"], key)
    assert sorted(r["scenes"] for r in rows if r["case"] == "e_cost_per_robot") == [1, 4, 16, 64]
    assert sorted(r["workers"] for r in rows if r["case"] == "c_generation") == [1, 2]
    for case in ("d_transport_30", "d_assembly_generation"):  # both engines, the same trials
        engines = {r["engine"]: r for r in rows if r["case"] == case}
        assert set(engines) == {"cluster", "batched"} and engines["batched"]["same_trials_as_cluster"] is True
