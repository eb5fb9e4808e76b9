"""Re-run a post-evaluation's Fig. 14 corridor trials (its fig15_trials.csv) with today's code
and say which rows changed; with --write, replace the file.

    .venv/bin/python experiments/regenerate_fig15_trials.py POST_DIR... [--write]

Why (2026-12-21): until then the batched engine left cycle 0 out of the trace of a trial
that started in a refilled scene (the 17th trial on in 16 scenes), so such a trace began one
cycle late and fig15_trials.csv's first_release_cycle of rows 17-20 was one cycle early
(docs/EXPERIMENT2_NOTES.md, section 11). Every other number of a post-evaluation (fitness,
success, the four phases, the swarm-bot's motion, the counts in results.json) does not read
a trace's first cycle, and fitness never reads the trace. This script re-runs only those
trials: the network from POST_DIR/network.json, the seeds from its results.json (the fresh
seeds of `--seed`, the first min(FIG15_TRIALS, --trials) of them), in the batched engine of
the network's own profile, as `postevaluate-ctrnn` makes them. A changed summary (reached,
released, all apart) is reported and never written: that would be more than the trace's
first row. results.json is not touched. One process.
"""
import argparse
import csv
import json
import sys
import tempfile
from pathlib import Path

from sbot_drake.evolution import GenotypeError
from sbot_drake.experiment2 import corridor
from sbot_drake.experiment2.genotype import load_network
from sbot_drake.experiment2.postevaluate import FIG15_TRIALS, fig14_corridor_trials, fresh_seeds


def regenerate(post: Path, write: bool) -> bool:
    """Re-run `post`'s corridor trials; True if the file is (or would be) unchanged or only
    rows' release cycles moved, False if the summary moved (then nothing is written)."""
    old_path = post / "fig15_trials.csv"
    results = json.loads((post / "results.json").read_text())
    parameters, provenance = load_network(post / "network.json")
    home = corridor.network_profile(provenance)
    trials = results["profiles"][next(iter(results["profiles"]))]["trials"]
    seeds = fresh_seeds(results.get("seed", 0), trials)[:FIG15_TRIALS]
    with tempfile.TemporaryDirectory() as scratch:
        new_path = Path(scratch) / "fig15_trials.csv"
        summary = fig14_corridor_trials(parameters, seeds, home, new_path, log=lambda *_: None)
        old = list(csv.reader(old_path.read_text().splitlines()))
        new = list(csv.reader(new_path.read_text().splitlines()))
        changed = [(k, a, b) for k, (a, b) in enumerate(zip(old, new)) if a != b]
        expected = {key: results["fig15"]["trials"][key] for key in summary if key in results["fig15"]["trials"]}
        same_summary = all(summary[key] == value for key, value in expected.items()) and len(old) == len(new)
        print(f"{post}: {len(changed)} row(s) changed" + ("" if same_summary else f"; SUMMARY CHANGED: {summary} against {expected}"))
        for k, a, b in changed:
            print(f"  row {k}: {','.join(a)}\n     -> {','.join(b)}")
        if write and changed and same_summary:
            old_path.write_bytes(new_path.read_bytes())
    return same_summary


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("posts", nargs="+", type=Path)
    parser.add_argument("--write", action="store_true", help="replace fig15_trials.csv where only rows changed")
    args = parser.parse_args(argv)
    status = 0
    for post in args.posts:
        try:
            status |= 0 if regenerate(post, args.write) else 1
        except (OSError, KeyError, ValueError, GenotypeError) as error:
            print(f"{post}: cannot regenerate: {error}", file=sys.stderr)
            status = 2
    return status


if __name__ == "__main__":
    sys.exit(main())
