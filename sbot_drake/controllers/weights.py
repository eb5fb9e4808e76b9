"""The assembly perceptron's weights: given in a scenario, or the evolved ones shipped here.

The paper does not publish its 15 weights (docs/CHOICES.md); this project evolves them
(`sbot-drake evolve-assembly`) and ships the chosen genotype, with its provenance, in
`sbot_drake/data/assembly_weights.json` (a genotype file, `sbot_drake.evolution`).
Genotype: 15 parameters of 8 bits each, linear in [-PERCEPTRON_WEIGHT_RANGE, +...].
"""
from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np

from sbot_drake import params
from sbot_drake.controllers.assembly import NUM_WEIGHTS
from sbot_drake.evolution import Encoding, GenotypeError, ParamSpec, load_genotype

# Package data (pyproject's package-data), found through the package, wherever it is installed.
SHIPPED_WEIGHTS = Path(str(resources.files("sbot_drake") / "data" / "assembly_weights.json"))
ASSEMBLY_ENCODING = Encoding([ParamSpec.linear("weights", NUM_WEIGHTS, -params.PERCEPTRON_WEIGHT_RANGE,
                                               params.PERCEPTRON_WEIGHT_RANGE)])


class WeightsError(ValueError):
    """Weights that cannot drive the perceptron; the message names the file or the count."""


def load_weights_file(path: str | Path) -> np.ndarray:
    """The 15 weights of an assembly genotype file."""
    try:
        return np.asarray(load_genotype(path, ASSEMBLY_ENCODING).params, dtype=float)
    except GenotypeError as error:
        raise WeightsError(str(error)) from None


def assembly_weights(weights=()) -> np.ndarray:
    """`weights` when given (15 numbers), else the shipped evolved weights."""
    weights = np.asarray(weights, dtype=float).reshape(-1)
    if weights.size == 0:
        return load_weights_file(SHIPPED_WEIGHTS)
    if weights.size != NUM_WEIGHTS or not np.all(np.isfinite(weights)):
        raise WeightsError(f"the assembly perceptron needs {NUM_WEIGHTS} finite weights, not {weights.size}")
    return weights
