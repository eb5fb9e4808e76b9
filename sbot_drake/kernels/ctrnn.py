"""The CTRNN of Experiment 2 (Sec. 5.1.2, Fig. 11b; Beer 1995), one forward-Euler step.

    tau_i dy_i/dt = -y_i + sum_j w_ji sigma(y_j + beta_j) + g I_i,   sigma(x) = 1 / (1 + e^-x)

integrated with step dt (0.1 s: the paper's "integration step size of 0.1"):

    y_i(t + dt) = y_i(t) + (dt / tau_i) (-y_i(t) + sum_j w_ji sigma(y_j(t) + beta_j) + g I_i(t))

y_i: cell potential (dimensionless), tau_i: decay constant (s), beta_j: bias, w_ji: weight
of the connection from neuron j to neuron i, I_i: sensory input in [0, 1] (0 for the motor
neurons), g: gain. Firing rate z_i = sigma(y_i + beta_i) in [0, 1].

Parameter layout (one row of 225 numbers per genotype, the genotype's group order):
    [0:196)   w[j, i] row-major, j the source neuron (w.reshape(14, 14)[j, i] = w_ji)
    [196:210) tau_i (s)          [210:224) beta_i          [224] g
"""
from __future__ import annotations

import math

import numpy as np

from sbot_drake.kernels import kernel

NEURONS = 14
NUM_PARAMETERS = NEURONS * NEURONS + 2 * NEURONS + 1  # 225
WEIGHTS = slice(0, NEURONS * NEURONS)
TAU = slice(NEURONS * NEURONS, NEURONS * NEURONS + NEURONS)
BIAS = slice(NEURONS * NEURONS + NEURONS, NEURONS * NEURONS + 2 * NEURONS)
GAIN = NUM_PARAMETERS - 1


def neutral_parameters() -> np.ndarray:
    """A network that does nothing (zero weights and biases, tau 1 s, gain 1): every firing
    rate stays 0.5, so wheels stand, loudspeaker and gripper stay off."""
    flat = np.zeros(NUM_PARAMETERS)
    flat[TAU] = 1.0
    flat[GAIN] = 1.0
    return flat


@kernel
def sigmoid(x: float) -> float:
    """The logistic function 1 / (1 + e^-x), in [0, 1]."""
    return 1.0 / (1.0 + math.exp(-x))


@kernel
def ctrnn_step_rows(y, inputs, parameters, parameter_row, dt, y_next):
    """One Euler step for robots r = 0..R-1 (robot index first).

    y (R, 14): potentials; inputs (R, 14): I_i in [0, 1]; parameters (P, 225): one row per
    network (layout in the module docstring); parameter_row (R,) int: the row robot r uses;
    dt (s); y_next (R, 14): written with the new potentials (may not alias y).
    """
    n = y.shape[1]
    rates = np.empty(n)
    for r in range(y.shape[0]):
        p = parameters[parameter_row[r]]
        for j in range(n):
            rates[j] = sigmoid(y[r, j] + p[n * n + n + j])
        gain = p[n * n + 2 * n]
        for i in range(n):
            total = 0.0
            for j in range(n):
                total += p[j * n + i] * rates[j]
            tau = p[n * n + i]
            y_next[r, i] = y[r, i] + (dt / tau) * (-y[r, i] + total + gain * inputs[r, i])


@kernel
def firing_rates(y, parameters, parameter_row, rates):
    """z_i = sigma(y_i + beta_i) for every robot: rates (R, 14) written."""
    n = y.shape[1]
    for r in range(y.shape[0]):
        p = parameters[parameter_row[r]]
        for i in range(n):
            rates[r, i] = sigmoid(y[r, i] + p[n * n + n + i])


def ctrnn_step(y, inputs, parameters, dt: float = 0.1) -> np.ndarray:
    """y_next = one Euler step of the CTRNN (module docstring) with `parameters` (a
    experiment2.genotype.CtrnnParameters, or the 225 numbers in the kernel's layout).

    y (14,) or (R, 14) potentials; inputs the same shape (I_i in [0, 1], zeros for the
    motor neurons, or (.., 10) sensor inputs N1..N10, padded with zeros); dt in s."""
    flat = np.asarray(parameters, dtype=float) if isinstance(parameters, np.ndarray) or not hasattr(parameters, "flat") else parameters.flat()
    y = np.asarray(y, dtype=float)
    rows = np.atleast_2d(y)
    stimulus = np.zeros_like(rows)
    given = np.atleast_2d(np.asarray(inputs, dtype=float))
    stimulus[:, : given.shape[1]] = given
    y_next = np.empty_like(rows)
    ctrnn_step_rows(np.ascontiguousarray(rows), stimulus, flat.reshape(1, -1), np.zeros(len(rows), dtype=np.int64), float(dt), y_next)
    return y_next.reshape(y.shape)
