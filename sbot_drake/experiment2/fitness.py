"""Strength (Appendix A.2, Eq. 1-3) and the evaluation function (Appendix A.3, Eq. 4-5).

Vectorised over s-bots; the `_kernel` functions are the same arithmetic compiled for the
batched engine's fleet system (sbot_drake.experiment2.fleet), which calls them every cycle.

Strength e_s (dimensionless, e_s(0) = 1), per cycle t (0.1 s), Gamma_s(t) the temperature
at the s-bot (1 high, 0 low, noise-free), tau = 0.2, k = 0.1:
    Eq. 1, assembled:                    e(t+1) = e(t) + tau ((1 - Gamma) - e(t))
    Eq. 2, unconnected, loudspeaker on:  e(t+1) = e(t) + tau (k (1 - Gamma) - e(t))
    Eq. 3, otherwise:                    e(t+1) = e(t) + tau (Gamma - e(t))
An s-bot moves only while e_s > epsilon = 0.01 (its wheels stop; it can still be dragged).
"""
from __future__ import annotations

import numpy as np

from sbot_drake.kernels import kernel

STRENGTH_TAU = 0.2  # [paper] A.2: time constant of the strength's variation (per cycle)
STRENGTH_K = 0.1  # [paper] A.2, Eq. 2
STRENGTH_EPSILON = 0.01  # [paper] A.2: an s-bot can move only while e_s > epsilon
INITIAL_STRENGTH = 1.0  # [paper] A.2: e_s = 1 at the start of a trial


@kernel
def strength_kernel(e, temperature, assembled, speaker_on):
    """One s-bot's e(t+1) from e(t), Gamma(t) in {0, 1}, assembled(t), loudspeaker(t)."""
    if assembled:
        target = 1.0 - temperature  # Eq. 1
    elif speaker_on:
        target = STRENGTH_K * (1.0 - temperature)  # Eq. 2
    else:
        target = temperature  # Eq. 3
    return e + STRENGTH_TAU * (target - e)


def strength_step(e, temperature, assembled, speaker_on) -> np.ndarray:
    """e(t+1) for every s-bot (Eq. 1-3). Arrays of one value per s-bot: e (float),
    temperature (1 high, 0 low), assembled and speaker_on (bool)."""
    e, temperature, assembled, speaker_on = np.broadcast_arrays(
        np.asarray(e, float), np.asarray(temperature, float), np.asarray(assembled, bool), np.asarray(speaker_on, bool))
    return np.array([strength_kernel(a, b, c, d) for a, b, c, d in zip(e.ravel(), temperature.ravel(),
                                                                      assembled.ravel(), speaker_on.ravel())]).reshape(e.shape)


def can_move(e) -> np.ndarray:
    """Whether each s-bot's strength lets it move (e > epsilon)."""
    return np.asarray(e, float) > STRENGTH_EPSILON


@kernel
def phototaxis_kernel(x_i, x_f, x_gamma, x_m):
    """Eq. 5 for one s-bot: d_s from its initial and final x (m), x_Gamma and x_M (m)."""
    if x_f <= x_gamma:
        return 0.1 * (x_f - x_i) / (x_gamma - x_i)
    if x_f <= x_m:
        return 0.1 + 0.9 * (x_f - x_gamma) / (x_m - x_gamma)
    return 1.0


def phototaxis(x_i, x_f, x_gamma, x_m) -> np.ndarray:
    """d_s of Eq. 5 for every s-bot: x_i, x_f initial and final x (m, arrays), x_gamma the
    x where the temperature drops (m), x_m the light bulbs' x (m). d_s is 0.1 at x_Gamma,
    1 at x_M and beyond; it is negative for an s-bot that ends behind its start."""
    x_i, x_f = np.broadcast_arrays(np.asarray(x_i, float), np.asarray(x_f, float))
    return np.array([phototaxis_kernel(a, b, float(x_gamma), float(x_m)) for a, b in zip(x_i.ravel(), x_f.ravel())]).reshape(x_i.shape)


def trial_fitness(d, e, c) -> float:
    """F_theta of Eq. 4: (1 / n^3) (sum_s d_s) (sum_s e_s) c, with d_s from Eq. 5, e_s the
    final strengths and c the size of the largest swarm-bot at the end (1..n)."""
    d, e = np.asarray(d, float), np.asarray(e, float)
    n = len(d)
    return float(d.sum() * e.sum() * c / n**3)
