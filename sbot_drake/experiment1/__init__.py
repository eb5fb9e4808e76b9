"""Experiment 1 (Tuci et al. 2006, Sec. 4): self-assembly for cooperative transport.

- `setup`: the arena's 16 start points x 4 orientations (Fig. 6a) and the trial scenario;
- `metrics`: what a trial measured (connections, assembly and transport times, success);
- `runner`: many trials in worker processes, per-trial files and the results table;
- `figures`: Fig. 6a and Fig. 9 (a), (b), (c) as PNGs;
- `evolve`: evolution of the assembly perceptron's 15 weights (Sec. 4.2.1).
"""
