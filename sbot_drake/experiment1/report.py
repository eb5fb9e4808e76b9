"""The paper's Experiment 1 figures (docs/PAPER.md, Experiment 1) next to ours, as Markdown and JSON.

`paper_table(rows)` compares one 30-trial run with Sec. 4.3; `rule_table(runs)` compares
configurations (start rules, a disabled s-bot) on the same start configurations.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from sbot_drake import params

CALIBRATION = Path(__file__).resolve().parents[2] / "experiments" / "results" / "prey_calibration.json"


def _finite(values) -> np.ndarray:
    a = np.asarray(values, dtype=float)
    return a[np.isfinite(a)]


def summarize(rows: list[dict]) -> dict:
    """Counts and statistics of one run (rows: metrics.TrialMetrics rows)."""
    n = len(rows)
    robots = int(rows[0]["working_robots"])
    full = [r for r in rows if r["connected"] == r["working_robots"]]
    assembly = _finite([r["assembly_time"] for r in full])
    speeds = _finite([r["transport_speed"] for r in rows if r["success"]])
    sbot = [int(r["sbot_connections"]) for r in rows]
    return {
        "trials": n, "robots": robots,
        "all_connected": len(full),
        "missing_connections": int(sum(robots - int(r["connected"]) for r in rows)),
        "required_connections": n * robots,
        "missed_grasps": int(sum(int(r["missed_grasps"]) for r in rows)),
        "sbot_connections_min": min(sbot), "sbot_connections_median": float(np.median(sbot)), "sbot_connections_max": max(sbot),
        "trials_with_2_sbot_connections": sum(1 for s in sbot if s >= 2),
        "assembled_within_83s": int((assembly <= 83).sum()), "assembled_within_167s": int((assembly <= 167).sum()),
        "assembly_time_median": float(np.median(assembly)) if len(assembly) else math.nan,
        "assembly_time_max": float(assembly.max()) if len(assembly) else math.nan,
        "transport_failures_after_assembly": sum(1 for r in full if not r["success"]),
        "successes": sum(1 for r in rows if r["success"]),
        "transport_speed_mean": float(speeds.mean()) if len(speeds) else math.nan,
        "transport_speed_sd": float(speeds.std()) if len(speeds) else math.nan,
        "blocked_trials": sum(1 for r in rows if int(r["blocked_waiting"]) > 0 and not r["success"]),
        "diverged": sum(1 for r in rows if r["status"] != "ok"),
    }


def _star_speed() -> str:
    """The planar star-of-four prey speed measured by experiments/prey_calibration.py."""
    try:
        rows = json.loads(CALIBRATION.read_text())["rows"]
        (row,) = [r for r in rows if r["formation"] == "star4" and r["profile"] == "planar"]
        return f"{row['speed_cm_s']:.2f} cm/s (planar; `python experiments/prey_calibration.py`)"
    except (OSError, ValueError, KeyError, TypeError):
        return "not measured (run experiments/prey_calibration.py)"


def paper_table(rows: list[dict]) -> tuple[str, dict]:
    """Markdown table: every figure of docs/PAPER.md's Experiment 1, the paper's value and ours."""
    s = summarize(rows)
    n = s["trials"]
    speed = s["transport_speed_mean"]
    ratio = speed / (100 * params.MAX_LINEAR_SPEED) if math.isfinite(speed) else math.nan
    lines = [
        ("trials with all 6 connected", "26 / 30", f"{s['all_connected']} / {n}"),
        ("failed connections", "5 / 180", f"{s['missing_connections']} / {s['required_connections']} "
         f"({s['missed_grasps']} failed grasps retried)"),
        ("s-bot-to-s-bot connections per trial", ">= 2 in every trial",
         f">= 2 in {s['trials_with_2_sbot_connections']} / {n} (min {s['sbot_connections_min']}, "
         f"median {s['sbot_connections_median']:g}, max {s['sbot_connections_max']})"),
        ("assembly time", "20 of 26 within 83 s; all 26 within 167 s",
         f"{s['assembled_within_83s']} of {s['all_connected']} within 83 s; {s['assembled_within_167s']} within 167 s "
         f"(median {s['assembly_time_median']:.0f} s, max {s['assembly_time_max']:.0f} s)"),
        ("transport failures after full assembly", "1 of 26", f"{s['transport_failures_after_assembly']} of {s['all_connected']}"),
        ("successful transports", "25 / 30", f"{s['successes']} / {n}"),
        ("mean transport speed", "8.20 cm/s, ~55% of one unloaded s-bot's 15 cm/s",
         f"{speed:.2f} +- {s['transport_speed_sd']:.2f} cm/s, {100 * ratio:.0f}%"),
        ("4 s-bots in star formation", "~1 cm/s (8x slower)", _star_speed()),
        ("trials blocked by an unconnected s-bot in view (Sec. 4.4)", "4 (trials 3, 12, 18, 29)", f"{s['blocked_trials']}"),
    ]
    table = "| figure | paper | ours |\n|---|---|---|\n" + "\n".join(f"| {a} | {b} | {c} |" for a, b, c in lines)
    return table + "\n", s


def rule_table(runs: dict[str, list[dict]]) -> tuple[str, dict]:
    """Markdown table comparing configurations (name -> rows) on the same starts."""
    summaries = {name: summarize(rows) for name, rows in runs.items()}
    header = "| configuration | successes | all connected | blocked (Sec. 4.4) | mean transport speed (cm/s) |\n|---|---|---|---|---|\n"
    body = "\n".join(
        f"| {name} | {s['successes']} / {s['trials']} | {s['all_connected']} / {s['trials']} | {s['blocked_trials']} | "
        f"{s['transport_speed_mean']:.2f} |" for name, s in summaries.items())
    return header + body + "\n", summaries
