"""The paper's Experiment 1 figures (docs/PAPER.md, Experiment 1) next to ours, as Markdown and JSON.

`paper_table(rows)` compares one 30-trial run with Sec. 4.3; `rule_table(runs)` compares
configurations (start rules, a disabled s-bot) on the same start configurations.
"""
from __future__ import annotations

import math

import numpy as np

from sbot_drake import params

# Rows whose value follows from how the model was built rather than from the trials: what
# the README's analysis says about each (issue: tables that say what was measured).
BY_CONSTRUCTION = {
    "failed connections": "by construction: with this gripper's barrier window and grasp cone every grasp "
                          "the barrier allows holds (params.GRIPPER_BARRIER_FIELD), so no connection fails",
    "transport failures after full assembly": "helped by construction: stalled s-bots resume together on a 2 s beat of "
                                              "the trial clock (params.RECOVERY_BEAT), which real s-bots lack",
    "mean transport speed": "partly by construction: the drive gain K_v is calibrated so that six s-bots pulling "
                            "in line settle at 55% of top speed; the shortfall is the outcome",
}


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
        ("trials blocked by an unconnected s-bot in view (Sec. 4.4)", "4 (trials 3, 12, 18, 29)", f"{s['blocked_trials']}"),
    ]
    table = "| figure | paper | ours | how ours arises |\n|---|---|---|---|\n" + "\n".join(
        f"| {a} | {b} | {c} | {BY_CONSTRUCTION.get(a, 'outcome of the trials')} |" for a, b, c in lines)
    return table + "\n", s


def model_table(star_speed: float, line6_speed: float, line3_displacement: float, profile: str) -> str:
    """Markdown table of model properties measured by the same command on scripted teams
    (experiment1/calibration.py), kept apart from the trials' outcomes. Speeds in m/s,
    displacement in m."""
    v_max = params.MAX_LINEAR_SPEED
    rows = [
        ("4 s-bots in a star pull the prey", "~1 cm/s (8x slower than six)", f"{100 * star_speed:.2f} cm/s",
         "measured: no loss from a formation's geometry in this model"),
        ("6 s-bots in line pull the prey", "(8.20 cm/s self-assembled, ~55%)",
         f"{100 * line6_speed:.2f} cm/s ({100 * line6_speed / v_max:.0f}%)", "by construction: K_v calibrated on this team"),
        ("3 s-bots in line, 30 s", "cannot move the prey", f"moved it {1000 * line3_displacement:.1f} mm",
         "measured: friction 13.6 N against 3 x 3.88 N"),
    ]
    return (f"Model properties ({profile} profile, scripted teams gripping the prey, measured by this command; not "
            "outcomes of the trials above)\n\n| property | paper | ours | note |\n|---|---|---|---|\n"
            + "\n".join(f"| {a} | {b} | {c} | {d} |" for a, b, c, d in rows) + "\n")


def rule_table(runs: dict[str, list[dict]]) -> tuple[str, dict]:
    """Markdown table comparing configurations (name -> rows) on the same starts."""
    summaries = {name: summarize(rows) for name, rows in runs.items()}
    header = "| configuration | successes | all connected | blocked (Sec. 4.4) | mean transport speed (cm/s) |\n|---|---|---|---|---|\n"
    body = "\n".join(
        f"| {name} | {s['successes']} / {s['trials']} | {s['all_connected']} / {s['trials']} | {s['blocked_trials']} | "
        f"{s['transport_speed_mean']:.2f} |" for name, s in summaries.items())
    return header + body + "\n", summaries
