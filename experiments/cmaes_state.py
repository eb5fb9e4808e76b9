"""Where a CMA-ES run's search distribution stands (docs/EXPERIMENT2_NOTES.md, section 6).

    .venv/bin/python experiments/cmaes_state.py experiments/ctrnn_cmaes/run1

Reads the run's checkpoint.pkl (sbot_drake/experiment2/cmaes.py) and prints, after its
last finished generation: the step size sigma (SIGMA0 = 0.25 at the start), the range of
the per-coordinate standard deviations sigma * sqrt(C_ii), how many of the mean's 225
coordinates lie outside the [0, 1] box before cma's bound transform, and how many of the
transformed mean (the network the mean stands for) lie within 0.05 of a bound. All in
units of the box, where 1 spans a parameter's whole range (a weight's 12, a bias's 4).
Reads files only.
"""
from __future__ import annotations

import argparse
import pickle
import sys
from pathlib import Path

import numpy as np

from sbot_drake.experiment2.cmaes import SIGMA0


def describe(run_folder: Path) -> str:
    path = run_folder / "checkpoint.pkl"
    try:
        state = pickle.loads(path.read_bytes())
        es = state["es"]
    except (OSError, pickle.UnpicklingError, EOFError, KeyError, AttributeError, ImportError) as error:
        raise SystemExit(f"error: {path}: cannot read the CMA-ES checkpoint ({error})") from None
    mean = np.asarray(es.mean, dtype=float)
    network = np.asarray(es.boundary_handler.transform(mean), dtype=float)
    spread = es.sigma * np.sqrt(np.asarray(es.sm.variances, dtype=float))
    return "\n".join([
        f"{run_folder}: after generation {state['generation']} ({es.countiter} cma iterations)",
        f"step size sigma {es.sigma:.4f} (started at {SIGMA0})",
        f"per-coordinate standard deviation {spread.min():.4f} to {spread.max():.4f} (median {np.median(spread):.4f})",
        f"mean outside the [0, 1] box before the bound transform: {int(((mean < 0) | (mean > 1)).sum())} of {mean.size}",
        f"transformed mean within 0.05 of a bound: {int(((network < 0.05) | (network > 0.95)).sum())} of {network.size}",
        f"best ever: {state['best']['fitness']:.4f} (generation {state['best']['generation']})",
    ])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", type=Path, metavar="RUN_DIR", help="CMA-ES run folders")
    args = parser.parse_args(argv)
    for run in args.runs:
        print(describe(run))
    return 0


if __name__ == "__main__":
    sys.exit(main())
