# Experiment 2's world (Sec. 5.1.1) on the per-s-bot cluster: the 4 m x 1 m corridor, high
# temperature up to x_Gamma = 2.0 m and low beyond, three s-bots with the CTRNN controller
# placed at random in the start area. Give `genotype:` an evolved genotype file (e.g.
# experiments/ctrnn/run1/best_genotype.json) to watch it; without one the network stands
# still. Noise from the counter-based generator, as in the batched engine. Lengths in m.
profile: fast
duration: 60
seed: 1
arena: corridor
noise_generator: counter
zones:
  - {x_min: 2.0, x_max: 4.0, y_min: 0.0, y_max: 1.0, temperature: 0}
random_robots:
  - {count: 3, x_min: 0.1, x_max: 0.6, y_min: 0.1, y_max: 0.9, controller: !Ctrnn {}}
