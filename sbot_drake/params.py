"""Every physical constant of the s-bot, the prey and the arenas, with its source.

This is the one place where the numbers live: the SDF models in `models/sdf/` are written
from it by `sbot_drake.models` (a test checks that the committed files match), and the
sensors, actuators and controllers read it. Sources:

- [paper]  Tuci et al. 2006, "Cooperation Through Self-Assembly in Multi-Robot Systems".
- [specs]  s-bot hardware (Mondada et al. 2004), as summarised in docs/PAPER.md.
- [choice] the paper is silent; the reason for the value is given beside it. These choices
           are also listed, with their justification, in docs/CHOICES.md.

Units: SI (m, kg, s, N, rad) unless a name says otherwise.
"""
from __future__ import annotations

import math

GRAVITY = 9.81  # m/s^2

# --- s-bot body -------------------------------------------------------------------------
SBOT_RADIUS = 0.058  # [specs] body diameter 0.116 m; also the T-ring's outer radius [choice]
SBOT_HEIGHT = 0.10  # [specs] without the camera mast
CHASSIS_MASS = 0.40  # [choice] of the ~0.66 kg total [specs]: the treels, motors, batteries
TURRET_MASS = 0.26  # [choice] the rest: turret, ring, gripper, camera
SBOT_MASS = CHASSIS_MASS + TURRET_MASS  # 0.66 kg [specs]
CHASSIS_HEIGHT = 0.04  # [choice] the treels' height
TURRET_HEIGHT = SBOT_HEIGHT - CHASSIS_HEIGHT
RING_HEIGHT = 0.045  # [choice] height of the T-ring's lip above the ground (where grippers bite)
CONTACT_HEIGHT = 0.05  # [choice] centre height of every collision sphere, so that sphere
#                        pairs meet in the horizontal plane like the cylinders they stand for
LED_RING_HEIGHT = 0.075  # [choice] visual only

# --- differential treels drive ------------------------------------------------------------
WHEEL_SPEED_LIMIT = 6.5  # rad/s [paper] Sec. 5.1.2
MAX_LINEAR_SPEED = 0.15  # m/s [paper] Sec. 4.3: 8.2 cm/s is "about 55%" of it
WHEEL_RADIUS = MAX_LINEAR_SPEED / WHEEL_SPEED_LIMIT  # 0.0231 m: effective treel radius
AXLE_TRACK = 0.10  # m [choice] distance between the treels' contact lines; on-the-spot
#                    turning rate at full speed 2 * 0.15 / 0.10 = 3 rad/s
TRACTION_FRICTION = 0.6  # [choice] treel/ground friction coefficient (rubber on a floor)
DRIVE_FORCE_LIMIT = TRACTION_FRICTION * SBOT_MASS * GRAVITY  # 3.88 N: the most one s-bot can
#   push or pull with; beyond it the treels slip (the planar model saturates the drive here)
# The drive behaves like a DC motor with a linear force/speed curve: F = K_v (v_cmd - v),
# saturated at DRIVE_FORCE_LIMIT. K_v is chosen so that six s-bots pulling the prey
# together in one direction settle near 55% of top speed [paper Sec. 4.3]:
# 6 K_v (0.45 v_max) = F_prey  =>  K_v = F_prey / (6 * 0.45 * v_max).
WHEEL_MASS = 0.02  # kg [choice] 3d profile: each driven wheel, part of CHASSIS_MASS
DRIVE_ROTOR_INERTIA = 0.0  # kg m^2 [choice] wheel profiles: the reflected inertia of each axle
#   wheel's motor and gears (JointActuator rotor inertia, gear ratio 1); none. SAP regularises
#   friction by max(stiction tolerance, mu sigma w_t n0), w_t from the wheel's light rolling
#   direction, so a heavier drive train creeps less at walls (experiments/wall_pivot.py
#   --drive-inertia; docs/EXPERIMENT2_NOTES.md, section 9). Decided 2026-12-21: stays 0, the
#   s-bot's is not known (docs/CHOICES.md, "How the planar model drives", the decision)
WHEEL_WIDTH = 0.015  # m [choice] 3d profile: the wheel's width; its collision shape is an
#   ellipsoid of radii (WHEEL_RADIUS, WHEEL_WIDTH / 2, WHEEL_RADIUS), so it reaches 0.0577 m
#   from the centre, inside the 0.058 m body (a sphere of the wheel's radius reached 0.073 m
#   and a puller's turret pressed on it: traction 2.37 N against 3.79 N in a pulled pair);
#   the wheels collide with the floor only (world.py)
END_WHEEL_RADIUS = 0.008  # m [choice] 3d profile: each treel is its driven wheel under the axle
#   and two small end wheels geared to it (coupler constraints, world.py: the same rim speed,
#   as a track's wheels have), so every contact that can carry weight also drives. Until
#   2026-12-18 they were two frictionless ball casters on the chassis' axis; pressed into a
#   wall, the s-bot tilted its weight onto the back one and pushed 2.71 N instead of 3.88 N
#   (docs/CHOICES.md, "3d profile")
END_WHEEL_OFFSET = 0.04  # m [choice] ... in front of and behind the axle
END_WHEEL_CLEARANCE = 1.0e-4  # m [choice] ... whose lowest points sit this much above the axle
#   wheels': standing, the s-bot rests on its axle wheels alone (0.065 mm deep, REST_SINK_3D),
#   as a real treel pivots on its central wheel, and spins on the spot without skidding the
#   end wheels; tilting by 0.05 deg puts an end wheel down. With 0.3 mm the chassis rocked
#   enough to read 0.015 N of traction spinning freely (tests/test_traction.py: < 0.01 N)
END_WHEEL_MASS = 0.005  # kg [choice] ... each, part of CHASSIS_MASS
MODEL_3D_VERSION = 2  # the 3d profile's s-bot: 1, on two frictionless casters (until
#   2026-12-18); 2, on treels with geared end wheels. A post-evaluation in 3d records it in its
#   results.json (older ones have none: version 1), and report-ctrnn labels 3d rows with it
WHEEL_STIFFNESS_3D = 1.0e5  # N/m [choice] 3d profile: every wheel's point-contact stiffness
#   (in series with the floor's GROUND_STIFFNESS: 5e4 N/m)
WHEEL_FRICTION_3D = 1.0  # [choice] 3d profile only: the wheels' own mu; against the floor's
#   0.6 Drake's combination 2 mu_a mu_b / (mu_a + mu_b) gives 0.75, so that, as in the planar
#   model, the motor's force limit (3.88 N) bounds the push before the wheels slip (at
#   0.75 x 6.47 N = 4.85 N; at 0.6 the two would coincide)
END_WHEEL_FRICTION_3D = WHEEL_FRICTION_3D  # [choice] 3d profile: the end wheels' mu, the
#   axle wheels' (one rubber track along its length; docs/CHOICES.md, "3d profile", and
#   experiments/wall_pivot.py, which varies it: pressed into a wall, it is what resists turning)
PREY_MASS = 2.310  # kg [paper] Sec. 4.1
PREY_FRICTION = TRACTION_FRICTION  # [choice] same floor: the prey resists like 3.5 s-bots
#   (2.31 / 0.66 = 3.5), so three cannot move it and four can [paper Sec. 4.1]
PREY_FRICTION_FORCE = PREY_FRICTION * PREY_MASS * GRAVITY  # 13.6 N
DRIVE_VELOCITY_GAIN = PREY_FRICTION_FORCE / (6 * 0.45 * MAX_LINEAR_SPEED)  # 33.6 N/(m/s)
# Turning: the same per-treel force limit acting at +-AXLE_TRACK/2.
DRIVE_TORQUE_LIMIT = DRIVE_FORCE_LIMIT * AXLE_TRACK / 2  # 0.19 N m
DRIVE_YAW_GAIN = DRIVE_VELOCITY_GAIN * (AXLE_TRACK / 2) ** 2  # N m/(rad/s): each treel
#   carries K_v/2 at +-AXLE_TRACK/2, so tau = K_v (L/2)^2 (omega_cmd - omega)

# --- turret motor -------------------------------------------------------------------------
TURRET_KP = 2.0  # N m/rad [choice] stiff enough to hold alignment against a pulling s-bot
TURRET_KD = 0.05  # N m/(rad/s) [choice] critically damped-ish for the turret's inertia
TURRET_TORQUE_LIMIT = 0.5  # N m [choice] the turret motor's stall torque
TURRET_FREE_DAMPING = 0.002  # N m/(rad/s) [choice] bearing friction when released (Exp. 2)

# --- gripper -----------------------------------------------------------------------------
GRIPPER_REACH = 0.025  # m [choice] how far the open teeth reach beyond the body's edge
GRIPPER_BARRIER_MIN = -0.004  # m [choice] the light barrier sees a ring lip from 4 mm
#   inside the body's edge (contact compliance) ...
GRIPPER_BARRIER_MAX = 0.020  # m ... to 20 mm in front of it (the "large acceptance area")
GRIPPER_MAX_MISALIGNMENT = math.radians(35)  # [choice] largest angle between the gripper's
#   axis and the line to the ring's centre at which a grasp still holds (Sec. 3: "grasp at
#   a wide angle range")
GRIPPER_BARRIER_FIELD = math.radians(45)  # [choice] the light barrier sees a ring up to
#   this angle; beyond 35 deg the barrier trips but the grasp fails (Sec. 4.2.1: failures
#   "detected by monitoring the aperture of the grasping device"). Geometry limits this:
#   a ring whose edge crosses the gripper axis within the barrier window lies at most 29
#   deg (an s-bot's) or 34 deg (the prey's) off the axis, so in practice every grasp the
#   barrier allows holds; failed grasps do not occur in the physics (docs/CHOICES.md)

# --- prey ---------------------------------------------------------------------------------
PREY_RADIUS = 0.10  # m [choice] diameter not in the text; Fig. 5 shows it about 1.7x an s-bot
PREY_HEIGHT = 0.12  # m [choice]
PREY_YAW_FRICTION_TORQUE = PREY_FRICTION_FORCE * PREY_RADIUS * 2 / 3  # N m: uniform disc
#   of Coulomb friction, torque = mu m g (2/3) R
# Planar profiles: Coulomb friction with the floor as SAP PD actuators on the prey's x, y and
# yaw joints, saturated at the friction force (torque), pulling towards a stick-slip anchor
# that follows the prey whenever the spring would exceed the limit (world.make_prey_anchor).
PREY_STICTION_TRAVEL = 1.0e-3  # m [choice] elastic travel before the prey slips: under any
#   pull below the friction force it yields by less than 1 mm and stays there (springing
#   back when released), where a velocity servo alone creeps (SAP caps a PD's stiffness at
#   its near-rigid limit: a pure damper let 3 s-bots creep at 0.13 mm/s, ~8 mm a minute, in
#   the fast profile whatever the gain). 0.1 mm made SAP fail to converge at dt = 0.01 s
#   when a sliding prey came to rest; 0.3 mm passed; 1 mm keeps a margin
PREY_ANCHOR_STIFFNESS = PREY_FRICTION_FORCE / PREY_STICTION_TRAVEL  # 1.36e4 N/m [choice]:
#   saturates exactly at the friction force at PREY_STICTION_TRAVEL
PREY_YAW_STICTION_TRAVEL = PREY_YAW_FRICTION_TORQUE / (PREY_ANCHOR_STIFFNESS * PREY_RADIUS**2)  # rad:
#   6.7 mrad, the yaw spring's stiffness being PREY_ANCHOR_STIFFNESS R^2
PREY_VELOCITY_GAIN = 2000.0  # N/(m/s) [choice] the actuators' damping: overdamps the anchor
#   spring on the prey's mass (ratio 2000 / (2 sqrt(1.36e4 * 2.31)) = 5.7); while sliding the
#   spring alone saturates the force, so the sliding friction is exactly mu m g
# 3d profile: real Coulomb friction (PREY_FRICTION) of the free prey's feet on the floor.
PREY_FEET_3D = 8  # [choice] small spheres under the prey's base, the only part of it that
#   touches the floor (its cylinder is filtered from the floor). Resting on its cylinder the
#   prey touched the floor at one point of its rim (Drake's point contact), rocked on it and
#   walked: pushed alone with 11.6 N < 13.6 N it slid at 2.8 cm/s; on its feet it holds
PREY_FOOT_CIRCLE_3D = PREY_RADIUS * 2 / 3  # m [choice] the feet's circle: their friction
#   torque when the prey turns is mu m g 2R/3, the planar model's uniform disc
#   (PREY_YAW_FRICTION_TORQUE); the octagon holds the prey upright against a push at ring
#   height up to 22.7 N x 0.062 m / 0.045 m = 31 N
PREY_FOOT_RADIUS_3D = 0.005  # m [choice]; their stiffness, PREY_FOOT_STIFFNESS_3D, is below

# --- contact ------------------------------------------------------------------------------
CONTACT_STIFFNESS = 2.0e4  # N/m [choice] point-contact stiffness: ~1 mm for a 20 N push
GROUND_STIFFNESS = 1.0e5  # N/m [choice] 3d floor, stiffer than body contacts: an s-bot's
#   6.5 N weight on its axle wheels sinks it by 0.065 mm (REST_SINK_3D)
REST_SINK_3D = SBOT_MASS * GRAVITY / 2 / (1 / (1 / WHEEL_STIFFNESS_3D + 1 / GROUND_STIFFNESS))
#   m: 0.065 mm, how deep an s-bot standing on its two axle wheels rests in the 3d floor
PLANAR_WHEEL_SINK = REST_SINK_3D  # m [choice] `fast-wheels` profile: how deep its two axle
#   wheels reach into the floor. Its chassis has no z joint, so the sink stays fixed and with
#   it each wheel's load: the 3d s-bot's at rest, W/2 (docs/CHOICES.md, "How the planar model
#   drives")
PREY_FOOT_STIFFNESS_3D = 1 / (REST_SINK_3D / (PREY_MASS * GRAVITY / PREY_FEET_3D) - 1 / GROUND_STIFFNESS)
#   N/m [choice] 7.7e4: each of the prey's feet carries 2.83 N; this stiffness rests it at the
#   s-bots' depth, so a weld made between them carries none of the prey's weight. At the
#   wheels' 1e5 (right while casters took 9% of an s-bot's weight) a star of four hung on the
#   prey and moved it at 4.53 cm/s, not 4.79; at CONTACT_STIFFNESS the prey sank 0.1 mm
#   deeper, the welds held 1.4 N of its weight up and four moved it at 5.3 cm/s (hand 4.9)
CONTACT_DISSIPATION = 0.1  # s [choice] Hunt-Crossley dissipation, well damped
CONTACT_FRICTION = 0.3  # [choice] body-to-body and body-to-wall friction
STICTION_TOLERANCE_3D = 1.0e-5  # m/s [choice] 3d profile only (MultibodyPlantConfig;
#   planar keeps Drake's 1e-4): SAP regularises friction, so a body held below its friction
#   limit creeps at a speed of the order of this. Three s-bots against the prey: 4.8 mm in
#   30 s at 1e-4 (2.9 cm in 3 minutes), 0.5 mm at 1e-5; wall time unchanged
MAX_PENETRATION = 0.01  # m: a trial with deeper penetration than this plus the step's closing
#   travel (max_penetration below) is flagged as diverged
MAX_SPEED = 2.0  # m/s: a body moving faster than this (13x top speed) flags divergence


def max_penetration(time_step: float) -> float:
    """Deepest penetration (m) a sound trial may show with plant step `time_step` (s):
    MAX_PENETRATION plus 2 v_max dt. Point contacts act only once bodies overlap, so in one
    step two s-bots closing at full speed overlap by up to 2 v_max dt (3 cm in the fast
    profile's 0.1 s, 3 mm at 0.01 s) before the contact pushes them apart."""
    return MAX_PENETRATION + 2 * MAX_LINEAR_SPEED * time_step

# --- sensors ------------------------------------------------------------------------------
CONTROL_PERIOD = 0.1  # s [paper] Sec. 5.1.2: 10 Hz, Euler step 0.1
NOISE_FRACTION = 0.05  # [paper] Sec. 5.1.1: uniform within 5% of the saturation value
CAMERA_RANGE = 0.90  # m [choice] LED rings seen up to here; light beacons at any range
#   (a bright bulb is seen across the arena, Sec. 4.2.2 and 5.1.1)
CAMERA_OCCLUSION_RAYS = 5  # [choice] rays across a body's angular extent for occlusion
FEATURE_RED_FIELD = math.radians(45)  # [paper] App. A.1: red objects count only within 45 deg
#   left and right of the heading
FEATURE_COLLISION_DISTANCE = 0.25  # m [choice] App. A.1's D, the distance under which there
#   is a high risk of collision: about two body diameters between centres
FEATURE_BLUE_ANGLE = math.radians(45)  # [choice] App. A.1 / Fig. 16: a blue object nearer than
#   the red one hides it (N1, N2) = (0, 0) when within this angle beta of the red one's
#   direction, or nearer than D inside the +-45 deg field ahead
FEATURE_AHEAD_FAR = math.radians(10)  # [choice] App. A.1 / Fig. 17: a red object farther than
#   D counts as straight ahead, (N1, N2) = (1, 1), within this angle of the heading ...
FEATURE_AHEAD_NEAR = math.radians(30)  # [choice] ... and within this one when nearer than D:
#   near the ring the gripper's large acceptance area (Sec. 3) tolerates more misalignment
PROXIMITY_COUNT = 15  # [specs] IR sensors around the turret
PROXIMITY_RANGE = 0.15  # m [choice] the s-bot's IR sensors see obstacles up to ~15 cm
PROXIMITY_FRONT_LEFT = 1  # index of N3: 24 deg left of the gripper [choice]
PROXIMITY_FRONT_RIGHT = PROXIMITY_COUNT - 1  # index of N4: 24 deg right
LIGHT_COUNT = 8  # [specs] light sensors around the turret
LIGHT_SATURATION = 1.0  # sensor units: readings are clipped here
SOUND_COUNT = 3  # [paper] Sec. 5.1.1: three directional microphones
SOUND_RANGE = 1.5  # m [choice] a tone is heard up to here (falls linearly to 0)
SOUND_DIRECTIONS = (0.0, 2 * math.pi / 3, -2 * math.pi / 3)  # rad in the chassis frame [choice]
TRACTION_SATURATION = 2 * DRIVE_FORCE_LIMIT  # N [choice] two s-bots pulling against each other

# --- arenas -------------------------------------------------------------------------------
BEACON_DISTANCE = 2.25  # m [paper] Sec. 4.1: prey to light beacon
TARGET_ZONE_RADIUS = 1.00  # m [paper] 225 - 125 cm
TRANSPORT_ARENA_SIZE = 4.0  # m [choice] square arena holding prey, beacon and starts
CORRIDOR_LENGTH = 4.0  # m [paper] Sec. 5.1.1
CORRIDOR_WIDTH = 1.0  # m [paper]
WALL_THICKNESS = 0.02  # m [choice]
WALL_HEIGHT = 0.15  # m [choice] taller than an s-bot: walls block cameras and IR
BEACON_INTENSITY = 1.0  # sensor units at 1 m [choice]: an s-bot 1 m away reads 1 (saturated)
CORRIDOR_LIGHT_INTENSITY = 2.0  # sensor units at 1 m [choice] Exp. 2's bulbs: a front sensor
#   at the start area (3.5 m away) reads 0.16, three times the noise's 0.05, so the bulbs are
#   "perceived from anywhere within the corridor" (Sec. 5.1.1); saturated within 1.4 m
BEACON_HEIGHT = 0.30  # m [choice] visual only

# --- Experiment 1 controllers (Sec. 4.2) ----------------------------------------------------
LIFESPAN = 300.0  # s [paper] Algorithm I line 19 and Algorithm II line 15: an s-bot stops
#   if it has not connected (assembly) or brought the prey home (transport) by then
PERCEPTRON_WEIGHT_RANGE = 10.0  # [choice] evolved weights and biases lie in [-10, 10]: wide
#   enough to saturate the logistic outputs from binary inputs
STAGNATION_TRACTION_FORCE = 0.95 * DRIVE_FORCE_LIMIT  # N [choice] Algorithm II line 4: an
#   s-bot whose treels push with 95% of the drive's force limit (3.69 N) is stalled; one of
#   a structure that moves the prey (4 or more pulling) stays below it (4 in line: 3.39 N)
STAGNATION_TURRET_TORQUE = 0.95 * TURRET_TORQUE_LIMIT  # N m [choice] likewise for the turret
STAGNATION_STEPS = 5  # [choice] control steps (0.5 s) the readings must stay above threshold:
#   longer than the start-up transient of a pull (the prey is under way within ~0.1 s)
RECOVERY_STEPS = 5  # [choice] Algorithm II line 6: the recovery move lasts 0.5 s ...
RECOVERY_WHEEL_SPEED = -0.5 * WHEEL_SPEED_LIMIT  # rad/s ... backing off at half speed, ...
RECOVERY_BEAT = 2.0  # s [choice] ... then standing until the next multiple of this on the
#   trial clock: the s-bots of a stalled structure resume together. (Without it, s-bots
#   that stalled at different times kept backing off while the others pulled, and a fully
#   assembled structure could stay stuck for the whole trial.)
HARD_ALIGNMENT_ANGLE = math.radians(45)  # [choice] Algorithm II line 7: "risk of stagnation"
#   when the chassis is more than this off the light's direction: turn on the spot
HARD_ALIGNMENT_GAIN = 2 * WHEEL_SPEED_LIMIT / math.pi  # rad/s per rad [choice] on-the-spot
#   turning speed per radian of mismatch (full speed at 90 deg), so it does not overshoot
PROBE_PERIOD = 20.0  # s [choice] collective start rule (Sec. 4.4's proposal, our design):
#   every PROBE_PERIOD s of trial time, connected s-bots that still wait for blue ones try
#   a pull together ...
PROBE_DURATION = 3.0  # s ... for this long; if none of their treels stalls (the structure
#   moves the prey), they keep transporting; otherwise they wait for the next probe

# --- Experiment 1 arena (Sec. 4.1, Fig. 6a) -------------------------------------------------
START_POINT_COUNT = 16  # [paper] starting points around the prey
START_RADIUS = 0.50  # m [choice] Fig. 6a's coordinates are not in the text: the 16 points lie
#   on a circle of this radius around the prey's centre, every 22.5 deg (34 cm from the
#   prey's edge, 8 cm between neighbouring s-bots), all within camera range of the prey
START_YAWS_DEG = (0.0, 90.0, 180.0, 270.0)  # [paper] 4 directions; [choice] the world's
#   axes (+x points at the beacon), so a robot may start facing away from the prey
TRANSPORT_ROBOTS = 6  # [paper] s-bots per trial
