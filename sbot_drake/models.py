"""SDFormat models of the s-bot, the prey and the arenas, written from `sbot_drake.params`.

`python -m sbot_drake.models` (or `sbot-drake models`) rewrites `models/sdf/`; a test checks
that the committed files equal what this module writes, so the numbers have one home.

Frames (all models): the body frame's origin is on the ground under the body's vertical axis,
z up, x forward (the gripper's direction on the turret).

The s-bot (three variants of one description):
- `sbot_planar.sdf`: world -x-> base_x -y-> base_y -yaw-> chassis (prismatic, prismatic,
  revolute joints, each later given a velocity servo: the planar treels drive).
- `sbot_wheels.sdf`: the same planar base, unactuated, on the 3d s-bot's two axle wheels,
  which reach a fixed depth into the floor: a planar s-bot that drives and holds sideways
  through the wheels' friction.
- `sbot_3d.sdf`: chassis is a free body on two treels, each a driven wheel under the axle
  and two small end wheels (geared to it by coupler constraints that world.py adds), all
  thin ellipsoids that touch the ground with friction; standing level the s-bot rests on
  its axle wheels, tilting it puts its end wheels down.
- Both: chassis -turret_joint-> turret_base -turret_release-> turret (both revolute about z).
  turret_joint carries the turret motor; turret_release is a passive bearing kept locked
  except when the controller frees the turret (Exp. 2), so a free turret is a real free
  joint, not a motor with zero gains. The turret carries the T-ring's collision sphere,
  the LED ring visual and the gripper; turret -jaw_x-> jaw_link_x -jaw_y-> jaw_link_y -jaw_yaw-> jaw:
  three joints that stay locked. When the gripper closes on a ring they are set to the
  relative pose of the gripped body, so that the weld constraint declared between `jaw` and
  that body holds exactly where the bodies already are (no snap; see actuators/gripper.py).
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

from sbot_drake import params
from sbot_drake.arenas import ARENAS, Arena

# Where `sbot-drake models` writes by default: models/sdf/ under the current folder (in a
# checkout of the repository, the committed files; never inside an installed package).
SDF_DIR = Path("models") / "sdf"

# The s-bot's treels: one per side (+1 left, -1 right, along the chassis' y axis). In 3d each
# is an axle wheel and two end wheels (+1 front, -1 back, END_WHEEL_OFFSET along x). The
# wheels' names live here only; world.py gears them and lets them touch the floor by name.
TREEL_SIDES = (("left", 1), ("right", -1))
TREEL_ENDS = (("front", 1), ("back", -1))


def axle_wheel_link(side: str) -> str:
    """The link of a treel's driven wheel, under the axle ('left' or 'right')."""
    return f"wheel_{side}"


def end_wheel_link(side: str, end: str) -> str:
    """The link of one of a treel's end wheels ('front' or 'back'), geared to its axle wheel."""
    return f"wheel_{side}_{end}"


def treel_wheel_links() -> tuple[str, ...]:
    """Every wheel link of the 3d s-bot: the two axle wheels, then the four end wheels."""
    return tuple(axle_wheel_link(side) for side, _ in TREEL_SIDES) + tuple(
        end_wheel_link(side, end) for side, _ in TREEL_SIDES for end, _ in TREEL_ENDS)


TINY_MASS = 1e-3  # kg: bookkeeping links of the planar base and the jaw
TINY_INERTIA = 1e-7  # kg m^2


def _f(x: float) -> str:
    return f"{x:.6g}"


def _pose(x=0.0, y=0.0, z=0.0, roll=0.0, pitch=0.0, yaw=0.0) -> str:
    return f"<pose>{' '.join(_f(v) for v in (x, y, z, roll, pitch, yaw))}</pose>"


def _inertial(mass: float, ixx: float, iyy: float, izz: float, z: float = 0.0, roll: float = 0.0) -> str:
    return (
        f"<inertial>{_pose(z=z, roll=roll)}<mass>{_f(mass)}</mass><inertia><ixx>{_f(ixx)}</ixx>"
        f"<iyy>{_f(iyy)}</iyy><izz>{_f(izz)}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz>"
        f"</inertia></inertial>"
    )


def _cylinder_inertial(mass: float, radius: float, height: float, z: float, roll: float = 0.0) -> str:
    side = mass * (3 * radius**2 + height**2) / 12
    return _inertial(mass, side, side, mass * radius**2 / 2, z, roll)


def _tiny_inertial() -> str:
    return _inertial(TINY_MASS, TINY_INERTIA, TINY_INERTIA, TINY_INERTIA)


def _material(rgba: tuple[float, float, float, float]) -> str:
    colour = " ".join(_f(c) for c in rgba)
    return f"<material><diffuse>{colour}</diffuse><ambient>{colour}</ambient></material>"


def _visual(name: str, geometry: str, pose: str, rgba) -> str:
    return f'<visual name="{name}">{pose}<geometry>{geometry}</geometry>{_material(rgba)}</visual>'


def _cylinder(radius: float, length: float) -> str:
    return f"<cylinder><radius>{_f(radius)}</radius><length>{_f(length)}</length></cylinder>"


def _box(x: float, y: float, z: float) -> str:
    return f"<box><size>{_f(x)} {_f(y)} {_f(z)}</size></box>"


def _sphere(radius: float) -> str:
    return f"<sphere><radius>{_f(radius)}</radius></sphere>"


def _ellipsoid(a: float, b: float, c: float) -> str:
    return f"<ellipsoid><radii>{_f(a)} {_f(b)} {_f(c)}</radii></ellipsoid>"


def _collision(name: str, geometry: str, pose: str, mu: float, stiffness: float = params.CONTACT_STIFFNESS) -> str:
    return (
        f'<collision name="{name}">{pose}<geometry>{geometry}</geometry>'
        f"<drake:proximity_properties>"
        f"<drake:point_contact_stiffness>{_f(stiffness)}</drake:point_contact_stiffness>"
        f"<drake:hunt_crossley_dissipation>{_f(params.CONTACT_DISSIPATION)}</drake:hunt_crossley_dissipation>"
        f"<drake:mu_dynamic>{_f(mu)}</drake:mu_dynamic><drake:mu_static>{_f(mu)}</drake:mu_static>"
        f"</drake:proximity_properties></collision>"
    )


def _joint(name: str, kind: str, parent: str, child: str, axis: tuple, damping: float = 0.0) -> str:
    # effort 0: no actuator from the parser; world.py adds the ones it wants.
    ax = " ".join(_f(a) for a in axis)
    return (
        f'<joint name="{name}" type="{kind}"><parent>{parent}</parent><child>{child}</child>'
        f"<axis><xyz>{ax}</xyz><limit><lower>-1e10</lower><upper>1e10</upper><effort>0</effort></limit>"
        f"<dynamics><damping>{_f(damping)}</damping></dynamics></axis></joint>"
    )


GREY = (0.55, 0.55, 0.58, 1.0)
DARK = (0.15, 0.15, 0.15, 1.0)
RING_GREY = (0.75, 0.75, 0.78, 1.0)
LED_OFF = (0.2, 0.2, 0.2, 1.0)
PREY_RED = (0.85, 0.1, 0.1, 1.0)


def _turret_and_jaw() -> str:
    """The turret link, its joint to the chassis and the locked jaw chain."""
    r = params.SBOT_RADIUS
    t_bottom, t_height = params.CHASSIS_HEIGHT, params.TURRET_HEIGHT
    jaw_x = r + params.GRIPPER_REACH / 2
    turret = (
        '<link name="turret">'
        + _cylinder_inertial(params.TURRET_MASS, 0.8 * r, t_height, t_bottom + t_height / 2)
        + _visual("body", _cylinder(0.8 * r, t_height), _pose(z=t_bottom + t_height / 2), GREY)
        + _visual("t_ring", _cylinder(r, 0.01), _pose(z=params.RING_HEIGHT), RING_GREY)
        + _visual("led_ring", _cylinder(0.82 * r, 0.012), _pose(z=params.LED_RING_HEIGHT), LED_OFF)
        + _visual(
            "gripper",
            _box(params.GRIPPER_REACH + 0.01, 0.03, 0.012),
            _pose(x=jaw_x, z=params.RING_HEIGHT),
            DARK,
        )
        + _visual("camera_mast", _cylinder(0.006, 0.08), _pose(z=params.SBOT_HEIGHT + 0.04), DARK)
        + _collision("ring", _sphere(r), _pose(z=params.CONTACT_HEIGHT), params.CONTACT_FRICTION)
        + "</link>"
    )
    tiny_links = "".join(
        f'<link name="{n}">{_tiny_inertial()}</link>' for n in ("turret_base", "jaw_link_x", "jaw_link_y", "jaw")
    )

    joints = (
        _joint("turret_joint", "revolute", "chassis", "turret_base", (0, 0, 1))
        + _joint("turret_release", "revolute", "turret_base", "turret", (0, 0, 1), params.TURRET_FREE_DAMPING)
        + _joint("jaw_x", "prismatic", "turret", "jaw_link_x", (1, 0, 0))
        + _joint("jaw_y", "prismatic", "jaw_link_x", "jaw_link_y", (0, 1, 0))
        + _joint("jaw_yaw", "revolute", "jaw_link_y", "jaw", (0, 0, 1))
    )
    return turret + tiny_links + joints


def _planar_base(child: str) -> str:
    """world -x-> base_x -y-> base_y -yaw-> child: the planar profiles' base joints."""
    return (
        f'<link name="base_x">{_tiny_inertial()}</link><link name="base_y">{_tiny_inertial()}</link>'
        + _joint("x", "prismatic", "world", "base_x", (1, 0, 0))
        + _joint("y", "prismatic", "base_x", "base_y", (0, 1, 0))
        + _joint("yaw", "revolute", "base_y", child, (0, 0, 1))
    )


def _chassis_visuals() -> str:
    h = params.CHASSIS_HEIGHT
    track = params.AXLE_TRACK
    return _visual("chassis", _cylinder(0.7 * params.SBOT_RADIUS, h), _pose(z=h / 2), DARK) + "".join(
        _visual(f"treel_{side}", _box(0.09, 0.02, h), _pose(y=sign * track / 2, z=h / 2), DARK)
        for side, sign in TREEL_SIDES
    )


def _wheel(link: str, collision: str, x: float, side: int, radius: float, mass: float, clearance: float,
           mu: float) -> str:
    """One wheel of the 3d (or wheels) s-bot's treels: its link (x m ahead of the axle, on the
    left (side 1) or right (-1) treel's contact line, its lowest point `clearance` m above the
    chassis frame's origin, on the floor; below it if negative), an ellipsoid of the wheel's
    radius and half its width with friction coefficient mu, and its revolute joint about the
    chassis' y axis."""
    return (
        f'<link name="{link}">{_pose(x=x, y=side * params.AXLE_TRACK / 2, z=radius + clearance)}'
        + _cylinder_inertial(mass, radius, params.WHEEL_WIDTH, 0.0, roll=math.pi / 2)
        + _visual("wheel", _cylinder(radius, params.WHEEL_WIDTH), _pose(roll=math.pi / 2), DARK)
        + _collision(collision, _ellipsoid(radius, params.WHEEL_WIDTH / 2, radius), _pose(), mu, params.WHEEL_STIFFNESS_3D)
        + "</link>"
        + _joint(f"{link}_joint", "revolute", "chassis", link, (0, 1, 0))
    )


def sbot_sdf(profile: str) -> str:
    """The s-bot of a base model: 'planar' (the `planar` and `fast` profiles), 'wheels'
    (`fast-wheels`) or '3d' (scenario.PROFILES)."""
    if profile == "planar":
        chassis_mass = params.CHASSIS_MASS
        base = _planar_base("chassis")
    elif profile == "wheels":
        # The planar base on the 3d s-bot's two axle wheels, PLANAR_WHEEL_SINK deep in the
        # floor. With no z joint the sink, and so each wheel's load, stays fixed, and the
        # floor's Coulomb friction both drives the s-bot and holds it sideways, as in 3d;
        # world.py drives the wheels and lets them touch only the floor.
        chassis_mass = params.CHASSIS_MASS - 2 * params.WHEEL_MASS
        base = _planar_base("chassis") + "".join(
            _wheel(axle_wheel_link(side), "wheel", 0.0, sign, params.WHEEL_RADIUS, params.WHEEL_MASS,
                   -params.PLANAR_WHEEL_SINK, params.WHEEL_FRICTION_3D)
            for side, sign in TREEL_SIDES
        )
    elif profile == "3d":
        chassis_mass = params.CHASSIS_MASS - 2 * params.WHEEL_MASS - 4 * params.END_WHEEL_MASS
        # The axle wheels: an ellipsoid, round (radius r) in the wheel's plane and as thin as
        # the wheel across it, touches the floor at one point under the axle like a sphere (a
        # cylinder would rock between its rim edges and make the traction sensor chatter) and
        # stays inside the body's 0.058 m radius (a sphere of radius r reached 0.073 m).
        # Each treel's two end wheels, geared to its axle wheel (world.py), sit
        # END_WHEEL_CLEARANCE above the floor while the chassis stands level and catch it,
        # still driving, when it tilts (pressed into a wall, pulled, accelerating). world.py
        # lets every wheel touch only the floor.
        base = "".join(
            _wheel(axle_wheel_link(side), "wheel", 0.0, sign, params.WHEEL_RADIUS, params.WHEEL_MASS, 0.0,
                   params.WHEEL_FRICTION_3D)
            for side, sign in TREEL_SIDES
        ) + "".join(
            _wheel(end_wheel_link(side, end), "end_wheel", ahead * params.END_WHEEL_OFFSET, sign,
                   params.END_WHEEL_RADIUS, params.END_WHEEL_MASS, params.END_WHEEL_CLEARANCE,
                   params.END_WHEEL_FRICTION_3D)
            for side, sign in TREEL_SIDES
            for end, ahead in TREEL_ENDS
        )
    else:
        raise ValueError(f"unknown model profile {profile!r}")
    chassis = (
        '<link name="chassis">'
        + _cylinder_inertial(chassis_mass, 0.7 * params.SBOT_RADIUS, params.CHASSIS_HEIGHT, params.CHASSIS_HEIGHT / 2)
        + _chassis_visuals()
        + "</link>"
    )
    body = chassis + base + _turret_and_jaw()
    return _document(f'<model name="sbot">{body}</model>')


def prey_sdf(profile: str) -> str:
    """The prey (Sec. 4.1): a 2310 g cylinder with the s-bots' T-ring, red LEDs. Planar: one
    sphere at the rings' height on x, y, yaw joints; 3d: a free body, its cylinder for the
    sides and small feet under its base for the floor."""
    r, h = params.PREY_RADIUS, params.PREY_HEIGHT
    visuals = (
        _visual("body", _cylinder(0.9 * r, h), _pose(z=h / 2), GREY)
        + _visual("t_ring", _cylinder(r, 0.01), _pose(z=params.RING_HEIGHT), RING_GREY)
        + _visual("led_ring", _cylinder(0.92 * r, 0.012), _pose(z=params.LED_RING_HEIGHT), PREY_RED)
    )
    inertial = _cylinder_inertial(params.PREY_MASS, r, h, h / 2)
    if profile == "planar":
        body = (
            '<link name="prey">'
            + inertial
            + visuals
            + _collision("ring", _sphere(r), _pose(z=params.CONTACT_HEIGHT), params.CONTACT_FRICTION)
            + "</link>"
            + _planar_base("prey")
        )
    elif profile == "3d":
        # The sides (a cylinder, what s-bots bump into and grip) and the feet it stands on
        # (world.py lets only the feet touch the floor).
        rho, foot = params.PREY_FOOT_CIRCLE_3D, params.PREY_FOOT_RADIUS_3D
        feet = "".join(
            _collision(f"foot{k}", _sphere(foot),
                       _pose(rho * math.cos(2 * math.pi * k / params.PREY_FEET_3D),
                             rho * math.sin(2 * math.pi * k / params.PREY_FEET_3D), foot), params.PREY_FRICTION,
                       params.PREY_FOOT_STIFFNESS_3D)
            for k in range(params.PREY_FEET_3D)
        )
        body = (
            '<link name="prey">'
            + inertial
            + visuals
            + _collision("body", _cylinder(r, h), _pose(z=h / 2), params.CONTACT_FRICTION)
            + feet
            + "</link>"
        )
    else:
        raise ValueError(f"unknown model profile {profile!r}")
    return _document(f'<model name="prey">{body}</model>')


def arena_sdf(arena: Arena) -> str:
    """Walls (boxes with collision) and beacon visuals of an arena, welded to the world."""
    walls = arena.walls
    links = []
    for k, wall in enumerate(walls):
        cx, cy, length, yaw = wall.box()
        pose = _pose(cx, cy, params.WALL_HEIGHT / 2, yaw=yaw)
        geometry = _box(length, params.WALL_THICKNESS, params.WALL_HEIGHT)
        links.append(
            f'<link name="wall{k}">{pose}'
            + _visual("wall", geometry, _pose(), (0.8, 0.75, 0.65, 1.0))
            + _collision("wall", geometry, _pose(), params.CONTACT_FRICTION)
            + f'</link><joint name="wall{k}_weld" type="fixed"><parent>world</parent><child>wall{k}</child></joint>'
        )
    for k, light in enumerate(arena.lights):
        links.append(
            f'<link name="beacon{k}">{_pose(light.x, light.y, params.BEACON_HEIGHT / 2)}'
            + _visual("pole", _cylinder(0.01, params.BEACON_HEIGHT), _pose(), DARK)
            + _visual("bulb", _sphere(0.03), _pose(z=params.BEACON_HEIGHT / 2), (1.0, 0.95, 0.4, 1.0))
            + f'</link><joint name="beacon{k}_weld" type="fixed"><parent>world</parent><child>beacon{k}</child></joint>'
        )
    gx, gy = arena.ground_size
    cx, cy = arena.ground_centre
    links.append(
        f'<link name="floor">{_pose(cx, cy, -0.005)}'
        + _visual("floor", _box(gx, gy, 0.01), _pose(), (0.93, 0.93, 0.9, 1.0))
        + '</link><joint name="floor_weld" type="fixed"><parent>world</parent><child>floor</child></joint>'
    )
    return _document(f'<model name="{arena.name}">{"".join(links)}</model>')


def _document(model: str) -> str:
    # Pretty enough to read: one element per line at the top level of the model.
    body = model.replace("><link", ">\n  <link").replace("><joint", ">\n  <joint").replace("</model>", "\n</model>")
    return f'<?xml version="1.0"?>\n<!-- Written by sbot_drake/models.py from sbot_drake/params.py: do not edit. -->\n<sdf version="1.9" xmlns:drake="http://drake.mit.edu">\n{body}\n</sdf>\n'


def all_model_files() -> dict[str, str]:
    """File name -> SDF text of every committed model."""
    files = {f"sbot_{p}.sdf": sbot_sdf(p) for p in ("planar", "wheels", "3d")}
    files.update({f"prey_{p}.sdf": prey_sdf(p) for p in ("planar", "3d")})
    files.update({f"{name}_arena.sdf": arena_sdf(make()) for name, make in ARENAS.items()})
    return files


def write_models(directory: Path = SDF_DIR) -> list[Path]:
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, text in all_model_files().items():
        path = directory / name
        path.write_text(text)
        written.append(path)
    return written


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description="Rewrite models/sdf/ from sbot_drake/params.py.")
    parser.add_argument("--out", type=Path, default=SDF_DIR)
    args = parser.parse_args(argv)
    for path in write_models(args.out):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
