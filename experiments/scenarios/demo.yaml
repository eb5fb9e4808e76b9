# Demo: six scripted s-bots and the prey in the transport arena (Exp. 1's world), 25 s.
#
#   sbot2, sbot3, sbot4  a chain of three, head-on behind the prey: sbot2 grips the prey
#                        (t = 3.0 s), sbot3 grips sbot2 (4.5 s), sbot4 grips sbot3 (6.0 s)
#   sbot5                grips the prey from behind on the left (3.5 s)
#   all four             push the prey towards the beacon from t = 8 s: four s-bots can
#                        move the 2.31 kg prey, three cannot (Sec. 4.1)
#   sbot0                drives, turns once on the spot (LED green), approaches sbot1 and
#                        grips it (7.0 s), pulls it back (sbot1 helps at half speed,
#                        loudspeaker on), lets go at 14 s and turns away
#
# LEDs are blue while looking for a grip and red once connected, as in Algorithm I.
# A grip connects when the light barrier sees a ring between the teeth: the robots drive
# until they touch (gap 0) and close the gripper a little later.
# Lengths in metres, angles in degrees, wheel speeds in rad/s (+-6.5 is full speed).
profile: planar
duration: 25
seed: 1
arena: transport
prey: {x: 0.0, y: 0.0}
robots:
  - x: 0.9
    y: 0.9
    yaw_deg: 180
    controller:
      schedule:
        - {t: 0.0, left: 6.5, right: 6.5, led: blue}
        - {t: 2.0, left: -6.188, right: 6.188, led: green}  # 360 deg on the spot in 2.2 s
        - {t: 4.2, left: 6.5, right: 6.5, led: blue}  # touches sbot1 at about 6.2 s
        - {t: 7.0, gripper: close, led: red}
        - {t: 8.0, left: -6.5, right: -6.5, gripper: close, led: red}
        - {t: 13.0, gripper: close, led: red}
        - {t: 14.0, left: -3.0, right: -3.0, led: green}
        - {t: 15.0, left: 6.5, right: -6.5, led: green}  # half a turn on the spot
        - {t: 16.0, left: 6.5, right: 6.5, led: blue}
        - {t: 19.0, led: "off"}  # quoted: bare off is YAML for false
  - x: 0.2
    y: 0.9
    yaw_deg: 180
    controller:
      schedule:
        - {t: 0.0, led: blue}
        - {t: 8.0, left: -3.25, right: -3.25, led: blue, speaker: true}
        - {t: 13.0, led: blue}
  - x: -0.30
    y: 0.0
    controller:
      schedule:
        - {t: 0.0, left: 3.0, right: 3.0, led: blue}
        - {t: 3.0, gripper: close, led: red}
        - {t: 8.0, left: 6.5, right: 6.5, gripper: close, led: red, speaker: true}
  - x: -0.52
    y: 0.0
    controller:
      schedule:
        - {t: 0.0, left: 3.0, right: 3.0, led: blue}
        - {t: 4.5, gripper: close, led: red}
        - {t: 8.0, left: 6.5, right: 6.5, gripper: close, led: red, speaker: true}
  - x: -0.74
    y: 0.0
    controller:
      schedule:
        - {t: 0.0, left: 3.0, right: 3.0, led: blue}
        - {t: 6.0, gripper: close, led: red}
        - {t: 8.0, left: 6.5, right: 6.5, gripper: close, led: red, speaker: true}
  - x: -0.2263  # 0.32 m from the prey's centre at 135 deg, facing it
    y: 0.2263
    yaw_deg: -45
    controller:
      schedule:
        - {t: 0.0, left: 3.0, right: 3.0, led: blue}
        - {t: 3.5, gripper: close, led: red}
        - {t: 8.0, left: 6.5, right: 6.5, gripper: close, led: red, speaker: true}
