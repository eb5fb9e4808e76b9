"""Checkpoints of a genetic algorithm run: JSON, written atomically after every generation.

A checkpoint holds everything needed to continue a run exactly as if it had never
stopped: the last evaluated generation's index, population (bit strings of '0'/'1') and
fitness, the fitness history and the best genotype so far. The GA's random numbers are
drawn from a stream per generation (see `ga.generation_rng`), so no generator state needs
to be stored.

Format (``version`` 1)::

    {"format": "sbot_drake.evolution.checkpoint", "version": 1,
     "config": {GAConfig fields}, "encoding": [ParamSpec descriptions], "num_bits": N,
     "generation": g, "population": ["0110...", ...], "fitness": [f, ...],
     "history": {"generation": [0..g], "best": [...], "mean": [...], "worst": [...]},
     "best": {"fitness": f, "generation": g_best, "bits": "0110..."}}

`save_checkpoint` writes a temporary file in the same directory and renames it over the
old one with os.replace, so a crash leaves either the old or the new checkpoint, never a
half-written one. `load_checkpoint` raises `CheckpointError` (a ValueError) naming the
file and the problem, and never writes anything.
"""
from __future__ import annotations

import json
import math
import os
import stat
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sbot_drake.evolution.genome import Encoding, bits_to_string, string_to_bits
from sbot_drake.evolution.history import History

FORMAT = "sbot_drake.evolution.checkpoint"
VERSION = 1

# Config fields that may differ between a checkpoint and the run resuming it: a run can
# be extended to more generations (the result equals an uninterrupted longer run).
RESUMABLE_CHANGES = ("generations",)


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: the message names the file and the problem."""


@dataclass
class CheckpointState:
    """A loaded checkpoint: ``generation`` is the last evaluated generation, ``population``
    and ``fitness`` are that generation's, ``history`` holds the curves and the best."""

    path: Path
    config: dict[str, Any]
    encoding: list[dict[str, Any]]
    generation: int
    population: list[np.ndarray]
    fitness: list[float]
    history: History


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically (`atomic_write_bytes`)."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same directory and
    os.replace (atomic on POSIX and Windows); the temporary file is removed on failure.
    The file gets the permissions an ordinary write would give it (those of the file it
    replaces, else 0666 less the umask), not mkstemp's owner-only 0600."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = _file_mode(path)
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        if hasattr(os, "fchmod"):
            os.fchmod(handle, mode)
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        try:
            os.unlink(temporary)
        except FileNotFoundError:
            pass
        raise
    return path


def _file_mode(path: Path) -> int:
    """The permission bits `open(path, "w")` would leave: the existing file's, or 0666 & ~umask."""
    try:
        return stat.S_IMODE(path.stat().st_mode)
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def _config_dict(config: Any) -> dict[str, Any]:
    return dict(config) if isinstance(config, Mapping) else config.to_dict()


def save_checkpoint(
    path: str | Path,
    config: Any,
    encoding: Encoding,
    generation: int,
    population: Sequence[np.ndarray],
    fitness: Sequence[float],
    history: History,
) -> Path:
    """Write the state after evaluating ``generation`` (``config``: a GAConfig or its dict)."""
    best = history.best_genotype
    data = {
        "format": FORMAT,
        "version": VERSION,
        "config": _config_dict(config),
        "encoding": encoding.describe(),
        "num_bits": encoding.num_bits,
        "generation": int(generation),
        "population": [bits_to_string(bits) for bits in population],
        "fitness": [float(f) for f in fitness],
        "history": {
            "generation": [int(g) for g in history.generation],
            "best": [float(v) for v in history.best],
            "mean": [float(v) for v in history.mean],
            "worst": [float(v) for v in history.worst],
        },
        "best": {
            "fitness": float(history.best_fitness),
            "generation": int(history.best_generation),
            "bits": bits_to_string(best) if best is not None else None,
        },
    }
    return atomic_write_text(path, json.dumps(data, indent=1) + "\n")


def read_json(path: Path, error: type[ValueError], what: str) -> Any:
    """The JSON content of ``path``, or ``error`` naming the file for a missing, unreadable,
    truncated or non-JSON file."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(f"{path}: {what} file does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(f"{path}: cannot read {what} file: {exc}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        # Text that ends inside a value (or inside a string) is a cut-off file.
        if exc.pos >= len(text.rstrip()) or exc.msg.startswith("Unterminated string"):
            raise error(f"{path}: {what} file is truncated or empty (JSON ends early: {exc.msg})"
                        ) from None
        raise error(f"{path}: {what} file is not valid JSON (line {exc.lineno}, "
                    f"column {exc.colno}: {exc.msg})") from None


def _number_list(path: Path, value: Any, name: str, length: int) -> list[float]:
    if not isinstance(value, list) or len(value) != length:
        size = len(value) if isinstance(value, list) else type(value).__name__
        raise CheckpointError(f"{path}: '{name}' must be a list of {length} numbers, got {size}")
    out = []
    for item in value:
        if isinstance(item, bool) or not isinstance(item, (int, float)) or math.isnan(item):
            raise CheckpointError(f"{path}: '{name}' holds a non-number {item!r}")
        out.append(float(item))
    return out


def _genotype(path: Path, text: Any, num_bits: int, where: str) -> np.ndarray:
    try:
        return string_to_bits(text, num_bits)
    except ValueError as exc:
        raise CheckpointError(f"{path}: {where}: {exc}") from None


def load_checkpoint(
    path: str | Path,
    config: Any = None,
    encoding: Encoding | None = None,
) -> CheckpointState:
    """Read and check a checkpoint. With ``config`` (a GAConfig or dict) and ``encoding``
    given, also check that it belongs to that run (every config field but those in
    `RESUMABLE_CHANGES` must match, and the encoding exactly). Raises `CheckpointError`."""
    path = Path(path)
    data = read_json(path, CheckpointError, "checkpoint")
    if not isinstance(data, dict):
        raise CheckpointError(f"{path}: a checkpoint must be a JSON object")
    if data.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not a GA checkpoint (format {data.get('format')!r}, "
                              f"expected {FORMAT!r})")
    if data.get("version") != VERSION:
        raise CheckpointError(f"{path}: unsupported checkpoint version {data.get('version')!r} "
                              f"(this code reads version {VERSION})")
    required = ("config", "encoding", "num_bits", "generation", "population", "fitness",
                "history", "best")
    missing = [key for key in required if key not in data]
    if missing:
        raise CheckpointError(f"{path}: missing keys {missing}")

    stored_config = data["config"]
    if not isinstance(stored_config, dict):
        raise CheckpointError(f"{path}: 'config' must be an object")
    if config is not None:
        wanted = _config_dict(config)
        different = sorted(
            key for key in set(wanted) | set(stored_config)
            if key not in RESUMABLE_CHANGES and wanted.get(key) != stored_config.get(key)
        )
        if different:
            detail = ", ".join(f"{key}: checkpoint {stored_config.get(key)!r} vs run "
                               f"{wanted.get(key)!r}" for key in different)
            raise CheckpointError(f"{path}: checkpoint belongs to another run configuration "
                                  f"({detail})")
    try:
        stored_encoding = Encoding.from_description(data["encoding"])
    except (TypeError, KeyError, ValueError) as exc:
        raise CheckpointError(f"{path}: invalid encoding description: {exc!r}") from None
    if encoding is not None and stored_encoding != encoding:
        raise CheckpointError(f"{path}: checkpoint encoding {stored_encoding!r} differs from "
                              f"the run's encoding {encoding!r}")
    num_bits = stored_encoding.num_bits
    if data["num_bits"] != num_bits:
        raise CheckpointError(f"{path}: num_bits {data['num_bits']!r} does not match the "
                              f"encoding ({num_bits} bits)")

    generation = data["generation"]
    if isinstance(generation, bool) or not isinstance(generation, int) or generation < 0:
        raise CheckpointError(f"{path}: 'generation' must be an integer >= 0, got {generation!r}")
    population_size = stored_config.get("population")
    raw_population = data["population"]
    if not isinstance(raw_population, list) or (
        population_size is not None and len(raw_population) != population_size
    ):
        size = len(raw_population) if isinstance(raw_population, list) else "no list"
        raise CheckpointError(f"{path}: 'population' must list {population_size} genotypes, "
                              f"got {size}")
    population = [_genotype(path, text, num_bits, f"genotype {i}")
                  for i, text in enumerate(raw_population)]
    fitness = _number_list(path, data["fitness"], "fitness", len(population))

    raw_history = data["history"]
    if not isinstance(raw_history, dict):
        raise CheckpointError(f"{path}: 'history' must be an object")
    curves = {}
    for key in ("generation", "best", "mean", "worst"):
        curves[key] = _number_list(path, raw_history.get(key), f"history.{key}", generation + 1)
    if curves["generation"] != list(range(generation + 1)):
        raise CheckpointError(f"{path}: history.generation must be 0..{generation}")

    raw_best = data["best"]
    if not isinstance(raw_best, dict) or not {"fitness", "generation", "bits"} <= set(raw_best):
        raise CheckpointError(f"{path}: 'best' must hold fitness, generation and bits")
    best_fitness = _number_list(path, [raw_best["fitness"]], "best.fitness", 1)[0]
    best_generation = raw_best["generation"]
    if not isinstance(best_generation, int) or not 0 <= best_generation <= generation:
        raise CheckpointError(f"{path}: best.generation must be in [0, {generation}], "
                              f"got {best_generation!r}")
    best_bits = _genotype(path, raw_best["bits"], num_bits, "best genotype")

    history = History(
        generation=[int(g) for g in curves["generation"]],
        best=curves["best"], mean=curves["mean"], worst=curves["worst"],
        best_fitness=best_fitness, best_generation=best_generation,
        best_genotype=best_bits, best_params=stored_encoding.decode(best_bits),
        final_population=population, final_fitness=fitness,
    )
    return CheckpointState(path, stored_config, data["encoding"], generation, population,
                           fitness, history)
