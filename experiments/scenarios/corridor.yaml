# Exp. 2's world (Sec. 5.1.1, Fig. 10): the 4 m x 1 m corridor (origin at its bottom-left
# corner), light bulbs at the far end (x = 4 m), high temperature up to x_Gamma = 2.2 m and
# low beyond. Three s-bots at the near end run a scripted stand-in for the evolved
# controller: all drive towards the light with the loudspeaker on; sbot0, ahead, stops in
# the low temperature area; sbot1 grips it from behind, its LED turning red; sbot2 turns on
# the spot and follows. Lengths in metres, angles in degrees, wheel speeds in rad/s.
profile: planar
duration: 20
seed: 0
arena: corridor
zones:
  - {x_min: 2.2, x_max: 4.0, y_min: 0.0, y_max: 1.0, temperature: 0}
robots:
  - x: 0.6
    y: 0.5
    controller:
      schedule:
        - {t: 0.0, left: 6.5, right: 6.5, speaker: true}
        - {t: 12.0, speaker: false}
  - x: 0.3
    y: 0.5
    controller:
      schedule:
        - {t: 0.0, left: 6.5, right: 6.5, speaker: true}
        - {t: 14.0, left: 6.5, right: 6.5, gripper: close, led: red}
        - {t: 15.0, gripper: close, led: red}
  - x: 0.2
    y: 0.2
    yaw_deg: 180
    controller:
      schedule:
        - {t: 0.0, left: 6.5, right: -6.5, speaker: true}  # half a turn on the spot
        - {t: 1.0, left: 6.5, right: 6.5, speaker: true}
        - {t: 16.0, led: green}
