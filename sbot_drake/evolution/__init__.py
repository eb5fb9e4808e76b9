"""A generational genetic algorithm on bit-string genotypes (pure Python + numpy).

Used by the evolutionary experiments: `genome` (bit strings and their decoding), `ga`
(the algorithm of Exp. 2 and the trial seeds), `checkpoint` (resumable runs), `history`
(fitness curves, CSV and PNG) and `genotype_file` (evolved genotypes with provenance).
"""
from __future__ import annotations

from sbot_drake.evolution.checkpoint import (
    CheckpointError,
    CheckpointState,
    load_checkpoint,
    save_checkpoint,
)
from sbot_drake.evolution.ga import (
    GAConfig,
    GeneticAlgorithm,
    generation_rng,
    reproduce,
    select_ranking,
    trial_seeds,
)
from sbot_drake.evolution.genome import (
    Encoding,
    ParamSpec,
    bits_to_string,
    exp2_encoding,
    string_to_bits,
)
from sbot_drake.evolution.genotype_file import (
    GenotypeError,
    GenotypeRecord,
    load_genotype,
    save_genotype,
)
from sbot_drake.evolution.history import (
    GenerationStats,
    History,
    plot_fitness,
    read_fitness_csv,
    write_fitness_csv,
)

__all__ = [
    "CheckpointError", "CheckpointState", "Encoding", "GAConfig", "GenerationStats",
    "GeneticAlgorithm", "GenotypeError", "GenotypeRecord", "History", "ParamSpec",
    "bits_to_string", "exp2_encoding", "generation_rng", "load_checkpoint", "load_genotype",
    "plot_fitness", "read_fitness_csv", "reproduce", "save_checkpoint", "save_genotype",
    "select_ranking", "string_to_bits", "trial_seeds", "write_fitness_csv",
]
