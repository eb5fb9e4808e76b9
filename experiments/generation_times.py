"""Time per generation of Experiment 2's evolutions, per invocation (docs/EXPERIMENT2_NOTES.md, section 1).

    .venv/bin/python experiments/generation_times.py experiments/ctrnn/log.txt experiments/ctrnn_cmaes/log.txt

Reads the logs that `sbot-drake evolve-ctrnn ... >> log.txt` appends to (the commands in the
README) and prints one row per invocation and run: the method, the run seed, the
generations it finished (0-based, as in generations.csv), how many, and the median,
minimum and maximum of the evaluation's wall seconds per generation (the "N s" of each
progress line, also in generations.csv's wall_s). An invocation starts at its header line
("Experiment 2 evolution (ga): ..."). What else ran beside an invocation (the other method,
tests, post-evaluations) is not in the logs: the closing notes of the sessions say it.
Reads files only.
"""
from __future__ import annotations

import argparse
import re
import statistics
import sys
from pathlib import Path

HEADER = re.compile(r"^Experiment 2 evolution \(\w+\):")
PROGRESS = re.compile(r"^(cmaes )?run (\d+) generation (\d+)/\d+: .*?, [\d.]+ trials/s, ([\d.]+) s, ETA")


def invocations(text: str, source: str = "log") -> list[dict]:
    """One dict per (invocation, run) with at least one finished generation, in log order:
    method, run, first and last generation (0-based), count, median/min/max wall s."""
    rows, current, invocation = [], None, 0
    for number, line in enumerate(text.splitlines(), 1):
        if HEADER.match(line):
            invocation += 1
            current = None
            continue
        progress = PROGRESS.match(line)
        if not progress:
            continue
        if invocation == 0:
            raise ValueError(f"{source}, line {number}: a progress line before any invocation's header")
        method = "cmaes" if progress.group(1) else "ga"
        run, generation, wall = int(progress.group(2)), int(progress.group(3)) - 1, float(progress.group(4))
        if current is None or (current["run"], current["method"]) != (run, method):
            current = {"invocation": invocation, "method": method, "run": run, "first": generation, "walls": []}
            rows.append(current)
        current["last"] = generation
        current["walls"].append(wall)
    for row in rows:
        walls = row.pop("walls")
        row.update(count=len(walls), median_s=statistics.median(walls), min_s=min(walls), max_s=max(walls))
    return rows


def table(rows: list[dict], source: str) -> str:
    lines = [f"{source}", "invocation method run generations  count median_s  min_s  max_s"]
    for r in rows:
        lines.append(f"{r['invocation']:>10} {r['method']:<6} {r['run']:>3} {r['first']:>5}-{r['last']:<5} "
                     f"{r['count']:>6} {r['median_s']:>8.1f} {r['min_s']:>6.1f} {r['max_s']:>6.1f}")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("logs", nargs="+", type=Path, metavar="LOG", help="an evolution's log.txt")
    args = parser.parse_args(argv)
    for path in args.logs:
        try:
            rows = invocations(path.read_text(), str(path))
        except (OSError, UnicodeDecodeError, ValueError) as error:
            print(f"error: {path}: {error}", file=sys.stderr)
            return 2
        print(table(rows, str(path)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
