"""Eq. 1-5 of Appendix A.2-A.3, the genotype map and the CTRNN step, against hand calculations."""
from __future__ import annotations

import math

import numpy as np
import pytest

from sbot_drake.experiment2.fitness import can_move, phototaxis, strength_step, trial_fitness
from sbot_drake.experiment2.genotype import ENCODING, NUM_BITS, CtrnnParameters, decode_genotype
from sbot_drake.kernels.ctrnn import NEURONS, ctrnn_step


def test_strength_equations_1_to_3():
    e = np.array([0.5, 0.5, 0.5, 0.5, 0.5, 0.5])
    temperature = np.array([1, 0, 1, 0, 1, 0])
    assembled = np.array([True, True, False, False, False, False])
    speaker = np.array([False, False, True, True, False, False])
    got = strength_step(e, temperature, assembled, speaker)
    tau, k = 0.2, 0.1
    expected = [0.5 + tau * ((1 - 1) - 0.5), 0.5 + tau * ((1 - 0) - 0.5),  # Eq. 1
                0.5 + tau * (k * (1 - 1) - 0.5), 0.5 + tau * (k * (1 - 0) - 0.5),  # Eq. 2
                0.5 + tau * (1 - 0.5), 0.5 + tau * (0 - 0.5)]  # Eq. 3
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-15)
    # assembled wins over the loudspeaker (Eq. 2 is for unconnected s-bots only)
    assert strength_step(0.5, 0, True, True) == pytest.approx(0.6)


def test_strength_converges_and_epsilon_stops_motion():
    e = np.ones(1)
    for _ in range(100):  # unconnected, silent, low temperature: Eq. 3 drives e to 0
        e = strength_step(e, 0, False, False)
    assert e[0] < 0.01 and not can_move(e)[0]
    for _ in range(200):  # unconnected, loudspeaker on, low temperature: to k = 0.1
        e = strength_step(e, 0, False, True)
    assert e[0] == pytest.approx(0.1) and can_move(e)[0]


def test_phototaxis_equation_5():
    x_gamma, x_m = 2.0, 4.0
    d = phototaxis([0.5, 0.5, 0.5, 0.5, 0.5], [0.5, 1.25, 2.0, 3.0, 4.5], x_gamma, x_m)
    np.testing.assert_allclose(d, [0.0, 0.1 * 0.75 / 1.5, 0.1, 0.1 + 0.9 * 0.5, 1.0])


def test_trial_fitness_equation_4():
    d, e = [0.1, 0.55, 1.0], [1.0, 0.5, 0.25]
    assert trial_fitness(d, e, 2) == pytest.approx(1.65 * 1.75 * 2 / 27)
    assert trial_fitness([1, 1, 1], [1, 1, 1], 3) == pytest.approx(1.0)


def test_genotype_map_ranges_and_bit_order():
    assert NUM_BITS == 1800 and ENCODING.num_params == 225
    zeros = decode_genotype(np.zeros(NUM_BITS, np.uint8))
    ones = decode_genotype(np.ones(NUM_BITS, np.uint8))
    assert zeros.weights.min() == -6 and ones.weights.max() == 6
    assert zeros.tau[0] == pytest.approx(0.1) and ones.tau[0] == pytest.approx(10.0)
    assert zeros.bias[0] == -2 and ones.bias[0] == 2
    assert zeros.gain == 1 and ones.gain == 13
    bits = np.zeros(NUM_BITS, np.uint8)
    bits[8 * (14 * 2 + 5): 8 * (14 * 2 + 5) + 8] = [1, 0, 0, 0, 0, 0, 0, 0]  # w_{2,5} = -6 + 12 * 128 / 255
    bits[1568 + 8 * 3: 1568 + 8 * 4] = [0, 1, 1, 1, 1, 1, 1, 1]  # tau_3: k = 127
    bits[1792:1800] = [0, 0, 0, 0, 0, 0, 1, 1]  # g: k = 3
    p = decode_genotype(bits)
    assert p.weights[2, 5] == pytest.approx(-6 + 12 * 128 / 255)
    assert p.tau[3] == pytest.approx(10 ** (-1 + 2 * 127 / 255))
    assert p.gain == pytest.approx(1 + 12 * 3 / 255)
    np.testing.assert_array_equal(CtrnnParameters.from_flat(p.flat()).weights, p.weights)
    with pytest.raises(ValueError, match="1800"):
        decode_genotype(np.zeros(1799, np.uint8))


def test_ctrnn_single_neuron_decays_exponentially():
    # No weights, no input: tau dy/dt = -y; Euler with dt gives y_k = y_0 (1 - dt / tau)^k
    n = NEURONS
    parameters = CtrnnParameters(np.zeros((n, n)), np.full(n, 2.0), np.zeros(n), 1.0)
    y = np.zeros(n)
    y[0] = 1.0
    for _ in range(50):
        y = ctrnn_step(y, np.zeros(10), parameters)
    assert y[0] == pytest.approx((1 - 0.1 / 2.0) ** 50, rel=1e-12)
    assert y[0] == pytest.approx(math.exp(-50 * 0.1 / 2.0), rel=0.07)  # the continuous solution


def test_ctrnn_step_matches_the_equation():
    rng = np.random.default_rng(4)
    p = decode_genotype(ENCODING.random(rng))
    y = rng.normal(size=NEURONS)
    inputs = rng.uniform(size=10)
    I = np.zeros(NEURONS)
    I[:10] = inputs
    z = 1 / (1 + np.exp(-(y + p.bias)))
    expected = y + 0.1 / p.tau * (-y + p.weights.T @ z + p.gain * I)
    np.testing.assert_allclose(ctrnn_step(y, inputs, p), expected, rtol=1e-12)
    # many robots at once: each row the same as alone
    rows = np.vstack([y, y * 0.5])
    stepped = ctrnn_step(rows, np.vstack([inputs, inputs]), p)
    np.testing.assert_array_equal(stepped[0], ctrnn_step(y, inputs, p))
