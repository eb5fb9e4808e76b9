# One trial of Experiment 1 (Tuci et al. 2006, Sec. 4): six s-bots with the modular
# controller (assembly module with the shipped evolved weights, then transport module)
# start at 6 of 16 points around the 2310 g prey, facing one of 4 directions, and must
# pull the prey 1.25 m into the target zone around the beacon (2.25 m away on +x).
# `sbot-drake transport` runs 30 such trials in parallel and stops each one when the
# prey arrives; this file is the same scenario for `sbot-drake simulate`, written from
# sbot_drake.experiment1.setup.transport_scenario() by `python -m sbot_drake.experiment1.setup`
# (do not edit: a test keeps it equal to what that writes).
#   sbot-drake simulate experiments/scenarios/transport.yaml --seed 3 --html out/transport.html
# Set start_rule: collective for the collective decision of Sec. 4.4; list robot indices
# in disabled_robots for broken s-bots.
profile: planar
duration: 300.0
seed: 1
noise: true
noise_generator: philox
arena: transport
prey:
  x: 0.0
  y: 0.0
  colour: red
robots: []
random_robots:
- count: 6
  x_min: -1.0
  x_max: 1.0
  y_min: -1.0
  y_max: 1.0
  points:
  - x: 0.5
    y: 0.0
  - x: 0.4619
    y: 0.1913
  - x: 0.3536
    y: 0.3536
  - x: 0.1913
    y: 0.4619
  - x: 0.0
    y: 0.5
  - x: -0.1913
    y: 0.4619
  - x: -0.3536
    y: 0.3536
  - x: -0.4619
    y: 0.1913
  - x: -0.5
    y: 0.0
  - x: -0.4619
    y: -0.1913
  - x: -0.3536
    y: -0.3536
  - x: -0.1913
    y: -0.4619
  - x: 0.0
    y: -0.5
  - x: 0.1913
    y: -0.4619
  - x: 0.3536
    y: -0.3536
  - x: 0.4619
    y: -0.1913
  yaws_deg: [0.0, 90.0, 180.0, 270.0]
  controller: !Modular
    weights: []
    start_rule: paper
walls: []
lights: []
zones: []
disabled_robots: []
