"""Genotype files: one evolved genotype as JSON, with its decoded parameters and provenance.

Format (``version`` 1)::

    {"format": "sbot_drake.evolution.genotype", "version": 1,
     "encoding": [ParamSpec descriptions], "num_bits": N, "bits": "0110...",
     "parameters": {group name: [decoded values]},
     "provenance": {"seed": ..., "generations": ..., "fitness": ..., "command": ...}}

The bit string is authoritative; "parameters" is there for people reading the file (it is
recomputed from the bits on loading). Provenance is free-form (JSON-able values).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sbot_drake.evolution.checkpoint import atomic_write_text, read_json
from sbot_drake.evolution.genome import Encoding, bits_to_string, string_to_bits

FORMAT = "sbot_drake.evolution.genotype"
VERSION = 1


class GenotypeError(ValueError):
    """A genotype file that cannot be used: the message names the file and the problem."""


@dataclass
class GenotypeRecord:
    """A loaded genotype: its bits, the decoded parameters (in encoding order, and by
    group name) and the provenance stored with it."""

    path: Path
    bits: np.ndarray
    params: np.ndarray
    named: dict[str, np.ndarray]
    provenance: dict[str, Any]


def save_genotype(path: str | Path, encoding: Encoding, bits: Any,
                  provenance: dict[str, Any] | None = None) -> Path:
    """Write a genotype file (atomically); ``provenance`` e.g. seed, generations, fitness,
    command. Raises ValueError for bits that do not fit the encoding."""
    bits = encoding.check_bits(bits)
    data = {
        "format": FORMAT,
        "version": VERSION,
        "encoding": encoding.describe(),
        "num_bits": encoding.num_bits,
        "bits": bits_to_string(bits),
        "parameters": {name: [float(v) for v in values]
                       for name, values in encoding.decode_named(bits).items()},
        "provenance": dict(provenance or {}),
    }
    return atomic_write_text(path, json.dumps(data, indent=1) + "\n")


def load_genotype(path: str | Path, encoding: Encoding) -> GenotypeRecord:
    """Read a genotype file written for ``encoding``; `GenotypeError` naming the file for a
    missing, truncated or non-JSON file, missing keys, another format/version or encoding,
    a bit string of the wrong length or with characters other than 0/1."""
    path = Path(path)
    data = read_json(path, GenotypeError, "genotype")
    if not isinstance(data, dict):
        raise GenotypeError(f"{path}: a genotype file must be a JSON object")
    missing = [key for key in ("format", "version", "bits") if key not in data]
    if missing:
        raise GenotypeError(f"{path}: missing keys {missing}")
    if data["format"] != FORMAT:
        raise GenotypeError(f"{path}: not a genotype file (format {data['format']!r})")
    if data["version"] != VERSION:
        raise GenotypeError(f"{path}: unsupported genotype file version {data['version']!r} "
                            f"(this code reads version {VERSION})")
    if "encoding" in data:
        try:
            stored = Encoding.from_description(data["encoding"])
        except (TypeError, KeyError, ValueError) as exc:
            raise GenotypeError(f"{path}: invalid encoding description: {exc!r}") from None
        if stored != encoding:
            raise GenotypeError(f"{path}: genotype was written for encoding {stored!r}, "
                                f"not {encoding!r}")
    try:
        bits = string_to_bits(data["bits"], encoding.num_bits)
    except ValueError as exc:
        raise GenotypeError(f"{path}: bits: {exc}") from None
    provenance = data.get("provenance", {})
    if not isinstance(provenance, dict):
        raise GenotypeError(f"{path}: 'provenance' must be an object")
    return GenotypeRecord(path, bits, encoding.decode(bits), encoding.decode_named(bits),
                          provenance)
