"""Bit-string genotypes and their decoding into real-valued parameters.

A genotype is a 1-D numpy ``uint8`` array of 0s and 1s. An `Encoding` is an ordered list
of `ParamSpec` groups (e.g. 196 weights, 14 biases, 14 decay constants, 1 gain); each
parameter takes ``bits`` consecutive bits, most significant bit first, and the groups
follow one another in the order given.

Decoding of one parameter of b bits: the plain binary integer k in [0, 2^b - 1] (no Gray
code: the paper does not say it used one, and it is not needed) is mapped linearly,

    linear:       value = lo + (hi - lo) * k / (2^b - 1)            (all 0s -> lo, all 1s -> hi)
    exponential:  x = log10(lo) + (log10(hi) - log10(lo)) * k / (2^b - 1),  value = 10**x

The exponential map is the one of the decay constants of Exp. 2 (Tuci et al. 2006, sec.
5.1.2): "mapped onto the range [-1, 1] and then exponentially mapped onto [10^-1, 10]",
i.e. `ParamSpec.exponential(name, count, 0.1, 10.0)`.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

LINEAR = "linear"
EXPONENTIAL = "exponential"
MAPPINGS = (LINEAR, EXPONENTIAL)


@dataclass(frozen=True)
class ParamSpec:
    """A group of ``count`` parameters sharing a range and a mapping.

    ``lo``/``hi`` are the decoded values of the all-0 and all-1 bit patterns, in the
    parameter's own units; for ``mapping == "exponential"`` both must be > 0.
    """

    name: str
    count: int = 1
    lo: float = 0.0
    hi: float = 1.0
    bits: int = 8
    mapping: str = LINEAR

    def __post_init__(self) -> None:
        if not self.name:
            raise ValueError("a parameter group needs a name")
        if isinstance(self.count, bool) or not isinstance(self.count, int) or self.count < 1:
            raise ValueError(f"{self.name}: count must be an integer >= 1, got {self.count!r}")
        if isinstance(self.bits, bool) or not isinstance(self.bits, int) or not 1 <= self.bits <= 52:
            raise ValueError(f"{self.name}: bits must be an integer in [1, 52], got {self.bits!r}")
        if self.mapping not in MAPPINGS:
            raise ValueError(f"{self.name}: mapping must be one of {MAPPINGS}, got {self.mapping!r}")
        if not (np.isfinite(self.lo) and np.isfinite(self.hi)):
            raise ValueError(f"{self.name}: lo and hi must be finite, got {self.lo}, {self.hi}")
        if self.mapping == EXPONENTIAL and (self.lo <= 0 or self.hi <= 0):
            raise ValueError(
                f"{self.name}: an exponential map needs lo > 0 and hi > 0, got {self.lo}, {self.hi}"
            )

    @classmethod
    def linear(cls, name: str, count: int, lo: float, hi: float, bits: int = 8) -> ParamSpec:
        """``count`` parameters mapped linearly onto [lo, hi]."""
        return cls(name, count, float(lo), float(hi), bits, LINEAR)

    @classmethod
    def exponential(
        cls, name: str, count: int, lo: float = 0.1, hi: float = 10.0, bits: int = 8
    ) -> ParamSpec:
        """``count`` parameters mapped linearly onto [log10 lo, log10 hi], then 10**x."""
        return cls(name, count, float(lo), float(hi), bits, EXPONENTIAL)

    @property
    def num_bits(self) -> int:
        return self.count * self.bits

    def describe(self) -> dict[str, Any]:
        """A JSON-able description (`from_description` inverts it)."""
        return {"name": self.name, "count": self.count, "lo": self.lo, "hi": self.hi,
                "bits": self.bits, "mapping": self.mapping}

    @classmethod
    def from_description(cls, data: dict[str, Any]) -> ParamSpec:
        return cls(str(data["name"]), int(data["count"]), float(data["lo"]), float(data["hi"]),
                   int(data["bits"]), str(data["mapping"]))


class Encoding:
    """The layout of a genotype: parameter groups in order (see the module docstring)."""

    def __init__(self, specs: Sequence[ParamSpec]) -> None:
        self.specs = tuple(specs)
        if not self.specs:
            raise ValueError("an encoding needs at least one parameter group")
        names = [spec.name for spec in self.specs]
        duplicates = sorted({name for name in names if names.count(name) > 1})
        if duplicates:
            raise ValueError(f"parameter group names must be unique, repeated: {duplicates}")
        self.num_bits = sum(spec.num_bits for spec in self.specs)
        self.num_params = sum(spec.count for spec in self.specs)

    def __repr__(self) -> str:
        return f"Encoding({list(self.specs)!r})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Encoding) and self.specs == other.specs

    def __hash__(self) -> int:
        return hash(self.specs)

    # -- bits -----------------------------------------------------------------------------
    def check_bits(self, bits: Any) -> np.ndarray:
        """``bits`` as a uint8 array of 0/1 of length `num_bits`, or ValueError."""
        array = np.asarray(bits)
        if array.ndim != 1 or array.shape[0] != self.num_bits:
            raise ValueError(f"genotype must be a 1-D array of {self.num_bits} bits, "
                             f"got shape {array.shape}")
        if not np.all((array == 0) | (array == 1)):
            raise ValueError("genotype bits must be 0 or 1")
        return array.astype(np.uint8)

    def random(self, rng: np.random.Generator) -> np.ndarray:
        """A genotype of independent fair random bits."""
        return rng.integers(0, 2, size=self.num_bits, dtype=np.uint8)

    # -- decoding -------------------------------------------------------------------------
    def decode(self, bits: Any) -> np.ndarray:
        """All `num_params` parameters as float64, groups in order."""
        return np.concatenate(list(self.decode_named(bits).values()))

    def decode_named(self, bits: Any) -> dict[str, np.ndarray]:
        """Parameters by group name: {name: float64 array of its ``count`` values}."""
        array = self.check_bits(bits)
        out: dict[str, np.ndarray] = {}
        start = 0
        for spec in self.specs:
            chunk = array[start:start + spec.num_bits].reshape(spec.count, spec.bits)
            start += spec.num_bits
            weights = 2.0 ** np.arange(spec.bits - 1, -1, -1)
            fraction = (chunk @ weights) / (2.0 ** spec.bits - 1.0)
            if spec.mapping == LINEAR:
                out[spec.name] = spec.lo + (spec.hi - spec.lo) * fraction
            else:
                lo, hi = np.log10(spec.lo), np.log10(spec.hi)
                out[spec.name] = 10.0 ** (lo + (hi - lo) * fraction)
        return out

    def encode(self, values: Sequence[float]) -> np.ndarray:
        """The genotype whose decoding is nearest to ``values`` (clipped to each range);
        `decode(encode(v))` equals v up to the resolution of the bits."""
        values = np.asarray(values, dtype=float)
        if values.shape != (self.num_params,):
            raise ValueError(f"expected {self.num_params} values, got shape {values.shape}")
        pieces = []
        start = 0
        for spec in self.specs:
            v = values[start:start + spec.count]
            start += spec.count
            if spec.mapping == LINEAR:
                lo, hi = spec.lo, spec.hi
            else:
                lo, hi = np.log10(spec.lo), np.log10(spec.hi)
                v = np.log10(np.clip(v, min(spec.lo, spec.hi), max(spec.lo, spec.hi)))
            top = 2 ** spec.bits - 1
            fraction = (v - lo) / (hi - lo) if hi != lo else np.zeros_like(v)
            k = np.clip(np.rint(fraction * top), 0, top).astype(np.int64)
            shifts = np.arange(spec.bits - 1, -1, -1)
            pieces.append(((k[:, None] >> shifts) & 1).astype(np.uint8).ravel())
        return np.concatenate(pieces)

    # -- descriptions ---------------------------------------------------------------------
    def describe(self) -> list[dict[str, Any]]:
        """A JSON-able description, stored in checkpoints and genotype files."""
        return [spec.describe() for spec in self.specs]

    @classmethod
    def from_description(cls, data: Sequence[dict[str, Any]]) -> Encoding:
        return cls([ParamSpec.from_description(item) for item in data])


def bits_to_string(bits: Any) -> str:
    """A genotype as a string of '0'/'1' characters."""
    return "".join("1" if b else "0" for b in np.asarray(bits).ravel())


def string_to_bits(text: str, num_bits: int | None = None) -> np.ndarray:
    """The inverse of `bits_to_string`; ValueError for other characters or a wrong length."""
    if not isinstance(text, str):
        # ValueError like every other malformed genotype: file readers catch just that.
        raise ValueError(f"a genotype must be a string of 0/1, got {type(text).__name__}")  # noqa: TRY004
    bad = sorted(set(text) - {"0", "1"})
    if bad:
        raise ValueError(f"a genotype may contain only '0' and '1', found {bad[:5]}")
    if num_bits is not None and len(text) != num_bits:
        raise ValueError(f"a genotype must have {num_bits} bits, got {len(text)}")
    return (np.frombuffer(text.encode("ascii"), dtype=np.uint8) - ord("0")).astype(np.uint8)


def exp2_encoding(neurons: int = 14, bits: int = 8) -> Encoding:
    """The genotype of Exp. 2 (sec. 5.1.2), groups in the order the paper lists them:
    for 14 neurons 196 connection weights in [-6, 6], 14 decay constants in [0.1, 10]
    (exponential), 14 biases in [-2, 2], 1 gain in [1, 13]; 225 parameters, 1800 bits.
    (The paper does not give the order of the bits; the controller reads the groups by
    name with `Encoding.decode_named`.)"""
    return Encoding([
        ParamSpec.linear("weights", neurons * neurons, -6.0, 6.0, bits),
        ParamSpec.exponential("decay_constants", neurons, 0.1, 10.0, bits),
        ParamSpec.linear("biases", neurons, -2.0, 2.0, bits),
        ParamSpec.linear("gain", 1, 1.0, 13.0, bits),
    ])
