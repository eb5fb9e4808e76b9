"""Compiled kernels: every per-step sensor and controller computation of both experiments
as a pure function over arrays of robots (robot index first), compiled with numba.

- sensors.py: Experiment 2's traction (4 directions), microphones, light, temperature;
- vision.py: Experiment 1's camera (occlusion), IR proximity, feature extraction (A.1);
- modular.py: the assembly perceptron (Fig. 7) and Algorithm II's alignment arithmetic;
- ctrnn.py: the 14-neuron CTRNN step (Sec. 5.1.2);
- gripper.py: the gripper's acceptance test, swarm-bot sizes;
- noise.py: counter-based sensor noise.

They are the one implementation: the per-s-bot systems of a cluster (`sbot_drake.sensors`,
`sbot_drake.controllers`) call them for a whole scene or one robot, the batched evaluation
engine (`sbot_drake.experiment2.fleet`) with every robot of every scene at once.

Why numba: the pip `drake` wheel ships no C++ headers (no C++ LeafSystems), and the
measured cost of one LeafSystem calling a numba kernel for all robots is 13 us for 3 robots
and 26 us for 48 (numpy in one system: 58 and 77 us; measured in a study of the code before this engine existed; README, "Evaluation at scale", has today's figures).
numba compiles plain numpy-style loops, caches the machine code on disk (`cache=True`) so
worker processes do not recompile, and stays readable Python.
"""
from numba import njit

# Compile once, cache on disk, no Python objects inside, no fast-math: results must equal,
# bit for bit, whatever the number of robots passed (each robot's arithmetic is the same).
kernel = njit(cache=True, nogil=True)
