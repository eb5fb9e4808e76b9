"""How hard one s-bot pushes at stall, by profile and heading (docs/CHOICES.md, "How the
planar model drives"; docs/EXPERIMENT2_NOTES.md, sections 2 and 3: the 3d transfer gap).

    .venv/bin/python experiments/stall_push.py

One scripted s-bot drives at full speed (6.5 rad/s on both treels) into a wall across its
path, 0.3 m ahead, heading 90 deg (along the world's y axis) and 45 deg (diagonal to both
world axes). Printed over the last of 4 s, noise off: the traction force on the chassis
(fx, fy in the chassis frame, N; |F|) and the two treel forces from the motor readings (N).
The drive's force limit is params.DRIVE_FORCE_LIMIT (3.88 N). Then, in 3d, where the
weight rests (axle and end wheels: vertical force, N) and how fast the wheels slip (m/s), at
rest and pushing.
"""
import math

import numpy as np

from sbot_drake.scenario import parse_scenario
from sbot_drake.trial import TrialRunner


def stall_push(profile: str, yaw_deg: float) -> tuple[np.ndarray, np.ndarray]:
    yaw = math.radians(yaw_deg)
    cx, cy = 0.3 * math.cos(yaw), 0.3 * math.sin(yaw)  # the wall's middle, 0.3 m ahead
    px, py = -math.sin(yaw), math.cos(yaw)  # along the wall
    text = f"""
profile: {profile}
duration: 4
noise: false
walls: [{{x0: {cx - px}, y0: {cy - py}, x1: {cx + px}, y1: {cy + py}}}]
robots:
  - {{x: 0, y: 0, yaw_deg: {yaw_deg}, controller: {{schedule: [{{t: 0, left: 6.5, right: 6.5}}]}}}}
"""
    runner = TrialRunner(parse_scenario(text, "<stall push>"), record=("traction", "torques"))
    record = runner.run()
    last = record.times >= record.times[-1] - 1.0
    traction = np.asarray(record.signals["traction"])[last, 0].mean(axis=0)
    torques = np.asarray(record.signals["torques"])[last, 0].mean(axis=0)
    return traction, torques, runner


def contact_loads(runner) -> list[str]:
    """The point contacts at the end of the runner's last trial: geometry names, the contact
    force's vertical and horizontal parts (N, world frame) and the slip speed (m/s)."""
    plant = runner.plant
    results = plant.get_contact_results_output_port().Eval(plant.GetMyContextFromRoot(runner.context))
    inspector = runner.world.scene_graph.model_inspector()
    rows = []
    for k in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(k)
        names = sorted(inspector.GetName(g) for g in (info.point_pair().id_A, info.point_pair().id_B))
        f = info.contact_force()
        rows.append(f"{' / '.join(names)}: vertical {abs(f[2]):.3f} N, horizontal {np.hypot(f[0], f[1]):.3f} N, "
                    f"slip {info.slip_speed():.4f} m/s")
    return rows


def main() -> None:
    for profile in ("fast", "planar", "fast-wheels", "3d"):
        for yaw in (90, 45):
            traction, torques, runner = stall_push(profile, yaw)
            print(f"{profile:6s} heading {yaw:2d} deg: traction (fx, fy) = ({traction[0]:.3f}, {traction[1]:.3f}) N, "
                  f"|F| = {traction[2]:.3f} N; treels {torques[0]:.3f} + {torques[1]:.3f} = {torques[0] + torques[1]:.3f} N")
    print("3d, pushing (heading 45 deg, the last run): " + "; ".join(contact_loads(runner)))
    rest = TrialRunner(parse_scenario("profile: 3d\nduration: 2\nnoise: false\nrobots:\n  - {x: 0, y: 0}\n", "<rest>"))
    rest.run()
    print("3d, at rest: " + "; ".join(contact_loads(rest)))


if __name__ == "__main__":
    main()
