"""Experiment 2 (Sec. 5, Appendix A.2-A.3): three s-bots with an evolved 14-neuron CTRNN
decide when to aggregate, self-assemble, move together and disassemble in a corridor with
temperature zones.

Modules: `genotype` (the 1800-bit genotype and its CTRNN parameters), `fitness` (strength,
Eq. 1-3, and the evaluation function, Eq. 4-5), `corridor` (the world of each trial),
`fleet` (the batched controller system), `engine` (many trials in one diagram),
`evaluation` (serial, process and Ray backends), `evolve` (the GA runs) and `cmaes`
(CMA-ES, beyond the paper), `phases` (the four phases of Fig. 13), `postevaluate` (Sec. 5.2's
post-evaluations), `cluster` (a trial on the per-s-bot cluster diagram), `figures`,
`bench` (the evaluation benchmark), `commands` (the CLI).
"""
