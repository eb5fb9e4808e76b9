"""The GA package: decoding, GA behaviour and determinism, checkpoints and genotype files."""
from __future__ import annotations

import json
import os
import stat

import numpy as np
import pytest

from sbot_drake.evolution import (
    CheckpointError,
    Encoding,
    GAConfig,
    GeneticAlgorithm,
    GenotypeError,
    ParamSpec,
    exp2_encoding,
    load_checkpoint,
    load_genotype,
    plot_fitness,
    read_fitness_csv,
    save_genotype,
    trial_seeds,
    write_fitness_csv,
)
from sbot_drake.evolution.checkpoint import atomic_write_text, save_checkpoint

TOY = Encoding([ParamSpec.linear("x", 4, -1.0, 3.0, bits=6),
                ParamSpec.exponential("tau", 2, 0.1, 10.0, bits=4)])
SMALL = {"population": 20, "parents": 4, "offspring_per_parent": 4, "generations": 8,
         "mutation_rate": 0.05}


def sum_of_x(genotypes, generation):
    """Maximise the decoded x's (deterministic)."""
    return [float(TOY.decode(g)[:4].sum()) for g in genotypes]


def run(seed=1, **kwargs):
    config = GAConfig(**{**SMALL, "seed": seed, **kwargs})
    return GeneticAlgorithm(TOY, config, sum_of_x)


# -- genome ---------------------------------------------------------------------------------
def test_decode_endpoints_and_layout():
    zeros = np.zeros(TOY.num_bits, np.uint8)
    ones = np.ones(TOY.num_bits, np.uint8)
    assert TOY.num_bits == 4 * 6 + 2 * 4 and TOY.num_params == 6
    np.testing.assert_allclose(TOY.decode(zeros), [-1, -1, -1, -1, 0.1, 0.1])
    np.testing.assert_allclose(TOY.decode(ones), [3, 3, 3, 3, 10, 10])
    # MSB first: 100000 -> k = 32 of 63; the exponent of 1000 (8 of 15) -> -1 + 2 * 8/15
    bits = np.zeros(TOY.num_bits, np.uint8)
    bits[0] = 1
    bits[24] = 1
    values = TOY.decode(bits)
    assert values[0] == pytest.approx(-1 + 4 * 32 / 63)
    assert values[4] == pytest.approx(10 ** (-1 + 2 * 8 / 15))
    named = TOY.decode_named(ones)
    assert list(named) == ["x", "tau"] and named["tau"].shape == (2,)


def test_encode_round_trip_and_bad_bits():
    values = np.array([-1.0, 0.5, 2.0, 3.0, 0.1, 1.0])
    decoded = TOY.decode(TOY.encode(values))
    np.testing.assert_allclose(decoded[:4], values[:4], atol=4 / 63 / 2 + 1e-12)
    np.testing.assert_allclose(np.log10(decoded[4:]), np.log10(values[4:]), atol=2 / 15 / 2 + 1e-12)
    with pytest.raises(ValueError, match="32 bits"):
        TOY.decode(np.zeros(31, np.uint8))
    with pytest.raises(ValueError, match="0 or 1"):
        TOY.decode(np.full(TOY.num_bits, 2))


def test_exp2_encoding_matches_the_paper():
    encoding = exp2_encoding()
    assert encoding.num_bits == 1800 and encoding.num_params == 225
    low = encoding.decode_named(np.zeros(1800, np.uint8))
    high = encoding.decode_named(np.ones(1800, np.uint8))
    assert (low["weights"].shape, low["weights"][0], high["weights"][0]) == ((196,), -6, 6)
    assert (low["biases"][0], high["biases"][0]) == (-2, 2)
    assert (low["gain"][0], high["gain"][0]) == (1, 13)
    assert low["decay_constants"][0] == pytest.approx(0.1)
    assert high["decay_constants"][0] == pytest.approx(10.0)


def test_param_spec_validation():
    with pytest.raises(ValueError, match="lo > 0"):
        ParamSpec.exponential("tau", 1, 0.0, 10.0)
    with pytest.raises(ValueError, match="unique"):
        Encoding([ParamSpec("a"), ParamSpec("a")])


# -- GA -------------------------------------------------------------------------------------
def test_config_defaults_and_mismatch():
    config = GAConfig()
    assert (config.population, config.parents, config.offspring_per_parent,
            config.elitism, config.mutation_rate) == (100, 20, 4, True, 0.05)
    with pytest.raises(ValueError, match=r"population \(90\).*parents \(20\).*= 100"):
        GAConfig(population=90)
    with pytest.raises(ValueError, match=r"= 80"):
        GAConfig(elitism=False)
    GAConfig(population=80, elitism=False)


def test_trial_seeds_deterministic_and_distinct():
    assert trial_seeds(7, 3, 5) == trial_seeds(7, 3, 5)
    assert trial_seeds(7, 3, 5) != trial_seeds(7, 4, 5)
    assert trial_seeds(7, 3, 5) != trial_seeds(8, 3, 5)
    assert len(set(trial_seeds(7, 3, 5))) == 5


def test_ga_improves_monotonically_and_is_deterministic():
    history = run(seed=1).run()
    assert history.generation == list(range(8))
    assert all(b2 >= b1 for b1, b2 in zip(history.best, history.best[1:]))
    assert history.best[-1] > history.best[0]
    assert all(w <= m <= b for b, m, w in zip(history.best, history.mean, history.worst))
    assert history.best_fitness == max(history.best)
    np.testing.assert_allclose(history.best_params, TOY.decode(history.best_genotype))
    assert len(history.final_population) == 20
    same = run(seed=1).run()
    other = run(seed=2).run()
    assert same.best == history.best and same.mean == history.mean
    assert all(np.array_equal(a, b) for a, b in zip(same.final_population,
                                                   history.final_population))
    assert other.mean != history.mean


def test_elites_are_copied_unchanged():
    config = GAConfig(**{**SMALL, "generations": 2, "seed": 3})
    seen = {}

    def evaluate(genotypes, generation):
        seen[generation] = [g.copy() for g in genotypes]
        return sum_of_x(genotypes, generation)

    GeneticAlgorithm(TOY, config, evaluate).run()
    fitness = sum_of_x(seen[0], 0)
    best = np.argsort(-np.asarray(fitness), kind="stable")[:4]
    for rank, index in enumerate(best):
        assert np.array_equal(seen[1][rank], seen[0][index])


def test_evaluate_errors():
    config = GAConfig(**{**SMALL, "generations": 1})
    with pytest.raises(ValueError, match="returned 1 fitness values for 20"):
        GeneticAlgorithm(TOY, config, lambda g, n: [0.0]).run()
    with pytest.raises(ValueError, match="NaN"):
        GeneticAlgorithm(TOY, config, lambda g, n: [float("nan")] * len(g)).run()


def test_resume_equals_uninterrupted_run(tmp_path):
    full = run(seed=5).run()
    path = tmp_path / "run.json"
    progress = []
    first = run(seed=5, generations=3).run(progress=progress.append, checkpoint_path=path)
    assert [s.generation for s in progress] == [0, 1, 2]
    assert first.best == full.best[:3]
    resumed = run(seed=5).run(checkpoint_path=path, resume=True)
    assert resumed.best == full.best and resumed.mean == full.mean
    assert resumed.worst == full.worst
    assert np.array_equal(resumed.best_genotype, full.best_genotype)
    assert all(np.array_equal(a, b) for a, b in zip(resumed.final_population,
                                                   full.final_population))
    assert load_checkpoint(path).generation == 7
    # a fresh run does not clobber an existing checkpoint
    with pytest.raises(CheckpointError, match="already exists"):
        run(seed=5).run(checkpoint_path=path)


def test_history_csv_and_plot(tmp_path):
    history = run(seed=1, generations=3).run()
    csv_path = write_fitness_csv(history, tmp_path / "fitness.csv")
    assert csv_path.read_text().splitlines()[0] == "generation,best,mean,worst"
    back = read_fitness_csv(csv_path)
    assert back.best == history.best and back.generation == [0, 1, 2]
    png = plot_fitness(history, tmp_path / "fitness.png", "toy run")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# -- checkpoint errors ---------------------------------------------------------------------
@pytest.fixture
def checkpoint(tmp_path):
    path = tmp_path / "ckpt.json"
    run(seed=4, generations=2).run(checkpoint_path=path)
    return path


def rewrite(path, change):
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def set_key(key, value):
    return lambda data: data.__setitem__(key, value)


def set_genotype(text):
    return lambda data: data["population"].__setitem__(0, text)


@pytest.mark.parametrize("change, message", [
    (set_key("version", 99), "unsupported checkpoint version 99"),
    (set_key("format", "other"), "not a GA checkpoint"),
    (lambda d: d.pop("history"), "missing keys"),
    (set_genotype("0101"), "genotype 0: a genotype must have 32 bits, got 4"),
    (set_genotype("2" * 32), "genotype 0: a genotype may contain only '0' and '1'"),
    (lambda d: d["population"].pop(), "must list 20 genotypes, got 19"),
    (lambda d: d["fitness"].pop(), "'fitness' must be a list of 20 numbers"),
    (lambda d: d["history"]["best"].pop(), "history.best"),
    (lambda d: d["best"].__setitem__("bits", "x"), "best genotype"),
])
def test_corrupt_checkpoint(checkpoint, change, message):
    rewrite(checkpoint, change)
    before = checkpoint.read_bytes()
    with pytest.raises(CheckpointError, match=message) as info:
        load_checkpoint(checkpoint)
    assert str(checkpoint) in str(info.value)
    with pytest.raises(CheckpointError, match=message):
        run(seed=4, generations=4).run(checkpoint_path=checkpoint, resume=True)
    assert checkpoint.read_bytes() == before  # nothing overwritten


def test_checkpoint_file_errors(tmp_path, checkpoint):
    missing = tmp_path / "missing.json"
    with pytest.raises(CheckpointError, match="does not exist") as info:
        run(seed=4).run(checkpoint_path=missing, resume=True)
    assert str(missing) in str(info.value) and not missing.exists()
    text = checkpoint.read_text()
    truncated = tmp_path / "truncated.json"
    truncated.write_text(text[: len(text) // 2])
    with pytest.raises(CheckpointError, match="truncated") as info:
        load_checkpoint(truncated)
    assert str(truncated) in str(info.value)
    garbage = tmp_path / "garbage.json"
    garbage.write_text("this is not json {}")
    with pytest.raises(CheckpointError, match="not valid JSON") as info:
        load_checkpoint(garbage)
    assert str(garbage) in str(info.value)


def test_checkpoint_mismatch(checkpoint):
    before = checkpoint.read_bytes()
    with pytest.raises(CheckpointError, match=r"another run configuration \(seed: checkpoint 4"):
        run(seed=9, generations=4).run(checkpoint_path=checkpoint, resume=True)
    with pytest.raises(CheckpointError, match="mutation_rate") as info:
        run(seed=4, generations=4, mutation_rate=0.1).run(checkpoint_path=checkpoint,
                                                          resume=True)
    assert str(checkpoint) in str(info.value)
    other = Encoding([ParamSpec.linear("x", 32, 0.0, 1.0, bits=1)])
    config = GAConfig(**{**SMALL, "seed": 4, "generations": 4})
    with pytest.raises(CheckpointError, match="encoding"):
        GeneticAlgorithm(other, config, sum_of_x).run(checkpoint_path=checkpoint, resume=True)
    assert checkpoint.read_bytes() == before


def test_checkpoint_is_written_atomically(tmp_path, checkpoint):
    state = load_checkpoint(checkpoint)
    save_checkpoint(checkpoint, GAConfig(**{**SMALL, "seed": 4, "generations": 2}), TOY,
                    state.generation, state.population, state.fitness, state.history)
    assert [p.name for p in tmp_path.iterdir()] == [checkpoint.name]  # no temp file left
    assert load_checkpoint(checkpoint).fitness == state.fitness



def test_atomic_writes_get_ordinary_file_permissions(tmp_path):
    # mkstemp makes owner-only files; results and checkpoints must stay readable like any
    # other file the command writes (0666 less the umask, or the replaced file's mode).
    umask = os.umask(0o022)
    try:
        fresh = atomic_write_text(tmp_path / "fresh.json", "{}")
        assert stat.S_IMODE(fresh.stat().st_mode) == 0o644
        kept = tmp_path / "kept.json"
        kept.write_text("old")
        kept.chmod(0o640)
        atomic_write_text(kept, "new")
        assert stat.S_IMODE(kept.stat().st_mode) == 0o640 and kept.read_text() == "new"
    finally:
        os.umask(umask)


# -- genotype files ------------------------------------------------------------------------
def test_genotype_round_trip(tmp_path):
    bits = TOY.encode([0.0, 1.0, 2.0, 3.0, 0.5, 5.0])
    provenance = {"seed": 3, "generations": 8, "fitness": 1.5, "command": "sbot-drake evolve"}
    path = save_genotype(tmp_path / "best.json", TOY, bits, provenance)
    data = json.loads(path.read_text())
    assert data["parameters"]["x"] == list(TOY.decode_named(bits)["x"])
    record = load_genotype(path, TOY)
    assert np.array_equal(record.bits, bits) and record.provenance == provenance
    np.testing.assert_allclose(record.params, TOY.decode(bits))


@pytest.mark.parametrize("change, message", [
    (set_key("bits", "01"), "must have 32 bits, got 2"),
    (set_key("bits", "0a" * 16), "only '0' and '1'"),
    (lambda d: d.pop("bits"), r"missing keys \['bits'\]"),
    (set_key("version", 2), "unsupported genotype file version"),
    (lambda d: d["encoding"][0].__setitem__("hi", 4.0), "written for encoding"),
    (set_key("provenance", [1]), "provenance"),
])
def test_corrupt_genotype(tmp_path, change, message):
    path = save_genotype(tmp_path / "g.json", TOY, np.zeros(TOY.num_bits, np.uint8), {})
    rewrite(path, change)
    with pytest.raises(GenotypeError, match=message) as info:
        load_genotype(path, TOY)
    assert str(path) in str(info.value)


def test_genotype_file_errors(tmp_path):
    for name, text, message in [("missing.json", None, "does not exist"),
                                ("cut.json", '{"format": "sbot_drake.evolu', "truncated"),
                                ("junk.json", "0101 hello", "not valid JSON")]:
        path = tmp_path / name
        if text is not None:
            path.write_text(text)
        with pytest.raises(GenotypeError, match=message) as info:
            load_genotype(path, TOY)
        assert str(path) in str(info.value)
