"""The genotype of Experiment 2 (Sec. 5.1.2) and the CTRNN parameters it encodes.

1800 bits = 225 parameters x 8 bits. Bit order (our choice; the paper does not give one):
the groups in the order the paper lists them in the genotype, then each parameter's 8 bits
most significant first:
    bits [0, 1568)      196 weights w_ji, j (source neuron) major: parameter 14 j + i
    bits [1568, 1680)   14 decay constants tau_i
    bits [1680, 1792)   14 biases beta_i
    bits [1792, 1800)   the gain g
Integer-to-range map of a parameter's integer k in [0, 255] (plain binary, no Gray code):
    w = -6 + 12 k / 255,  beta = -2 + 4 k / 255,  g = 1 + 12 k / 255,
    tau = 10^x with x = -1 + 2 k / 255 (mapped onto [-1, 1], then exponentially onto
    [0.1, 10] s, as the paper says).
Neurons (Fig. 11a): N1-N4 traction (front, right, back, left), N5-N7 microphones, N8-N9
light (chassis front, back), N10 temperature; N11, N12 the left and right wheels, N13 the
loudspeaker, N14 the gripper (0-based indices 0..13 in the code).
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sbot_drake.evolution.genome import exp2_encoding
from sbot_drake.kernels.ctrnn import NEURONS, NUM_PARAMETERS

ENCODING = exp2_encoding(NEURONS, 8)
NUM_BITS = ENCODING.num_bits  # 1800
NUM_INPUTS = 10  # N1..N10
LEFT_WHEEL, RIGHT_WHEEL, SPEAKER, GRIPPER = 10, 11, 12, 13  # motor neurons N11..N14


@dataclass(frozen=True)
class CtrnnParameters:
    """weights (14, 14): weights[j, i] = w_ji from neuron j to neuron i; tau (14,) decay
    constants (s); bias (14,) beta_i; gain g."""

    weights: np.ndarray
    tau: np.ndarray
    bias: np.ndarray
    gain: float

    def flat(self) -> np.ndarray:
        """The 225 numbers in the kernel's layout (kernels/ctrnn.py), the genotype's order."""
        return np.concatenate([np.asarray(self.weights, float).reshape(-1), self.tau, self.bias, [self.gain]])

    @classmethod
    def from_flat(cls, values) -> "CtrnnParameters":
        values = np.asarray(values, dtype=float)
        if values.shape != (NUM_PARAMETERS,):
            raise ValueError(f"a CTRNN has {NUM_PARAMETERS} parameters, not {values.size}")
        n = NEURONS
        return cls(values[: n * n].reshape(n, n).copy(), values[n * n: n * n + n].copy(),
                   values[n * n + n: n * n + 2 * n].copy(), float(values[-1]))


def decode_genotype(bits) -> CtrnnParameters:
    """The CTRNN parameters of an 1800-bit genotype (ValueError for anything else)."""
    named = ENCODING.decode_named(bits)
    return CtrnnParameters(named["weights"].reshape(NEURONS, NEURONS), named["decay_constants"],
                           named["biases"], float(named["gain"][0]))


def load_network(path) -> tuple[np.ndarray, dict]:
    """(225 CTRNN parameters, provenance) from a genotype file, a parameters file (CMA-ES's
    best_parameters.json) or a run folder (its best). GenotypeError / CheckpointError naming
    the file when it cannot be used."""
    # imported here: cmaes and checkpoint sit above this module (cmaes -> engine -> fleet -> genotype)
    from sbot_drake.evolution import load_genotype
    from sbot_drake.evolution.checkpoint import load_checkpoint
    from sbot_drake.experiment2.cmaes import PARAMETERS_FORMAT, load_parameters_file

    path = Path(path)
    if path.is_dir():
        for name in ("best_genotype.json", "best_parameters.json"):
            if (path / name).exists():
                return load_network(path / name)
        from sbot_drake.experiment2.evolve import run_profile

        state = load_checkpoint(path / "checkpoint.json")
        return decode_genotype(state.history.best_genotype).flat(), {"run": str(path), "generation": state.history.best_generation,
                                                                     "profile": run_profile(path)}
    if path.is_file() and PARAMETERS_FORMAT in path.read_text(errors="replace")[:200]:
        return load_parameters_file(path)
    record = load_genotype(path, ENCODING)
    return decode_genotype(record.bits).flat(), dict(record.provenance, file=str(path))


def load_network_or_exit(path, program: str) -> tuple[np.ndarray, dict]:
    """load_network for a command-line script: on a file it cannot use (missing, unreadable,
    not a genotype, parameters file or run folder) print "<program>: <what is wrong>" to
    stderr and exit with status 2, argparse's status for bad input."""
    try:
        return load_network(path)
    except (OSError, ValueError) as error:  # GenotypeError and CheckpointError are ValueErrors
        print(f"{program}: {error}", file=sys.stderr)
        raise SystemExit(2) from None
