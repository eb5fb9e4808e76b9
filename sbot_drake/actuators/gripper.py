"""The gripper: light barrier, open/close, and connections as runtime-activated welds.

Physics. world.py declares one weld constraint per (gripper, target ring) pair between the
gripper's `jaw` body and the target's turret (or the prey). The jaw hangs off the turret
on three locked joints (x, y, yaw). To connect, `Welds.connect` sets those joints
to the target's current pose relative to the gripping turret, so the weld is satisfied
where the bodies already are, then switches the weld on: no snap (docs/DRAKE_NOTES.md:
a weld switched on away from its declared pose jumps there at error/dt). Collisions
between the two connected bodies are filtered while they are connected, so the weld does
not fight a resting contact. Constraint status, joint positions and collision filters are
context data, changed between Simulator.AdvanceTo() calls as Drake requires.

Gripper status, per control step: OPEN, CONNECTED (closed on a ring: welded), or
CLOSED_EMPTY (closed on nothing: a failed grasp, reported for one control step, after
which the gripper is open again, as the paper's simulation does in Sec. 5.1.1; a
controller that keeps commanding "close" therefore retries every step).

Light barrier: a ray from the turret's centre along the gripper axis; a ring (another
s-bot's or the prey's) whose edge crosses it between GRIPPER_BARRIER_MIN and
GRIPPER_BARRIER_MAX beyond the s-bot's own edge, seen within GRIPPER_BARRIER_FIELD of the
gripper axis, is "between the teeth". The grasp itself holds only when the ring's centre
lies within GRIPPER_MAX_MISALIGNMENT of the axis (narrower): a ring met at a steeper angle
trips the barrier but the teeth slip off it, a failed grasp (CLOSED_EMPTY), which the
assembly module detects and answers by reopening (Sec. 4.2.1). With this module's window
and cone the geometry keeps every ring the barrier sees within 34 deg, so such failures do
not occur in practice (see params.GRIPPER_BARRIER_FIELD).
"""
from __future__ import annotations

import numpy as np
from pydrake.geometry import CollisionFilterDeclaration, GeometrySet
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.common.value import AbstractValue

from sbot_drake import params
from sbot_drake.forced import update_together
from sbot_drake.scene import Scene
from sbot_drake.signals import NO_TARGET, NUM_COMMANDS, PREY, Command, GripperStatus




def light_barrier(scene: Scene, i: int, max_misalignment: float = params.GRIPPER_BARRIER_FIELD) -> int:
    """Index of the ring between robot i's teeth (robot index, N for the prey), or -1.

    `max_misalignment` (rad): the largest angle between the gripper axis and the line to
    the ring's centre; the barrier's own field by default, GRIPPER_MAX_MISALIGNMENT for
    whether a grasp holds."""
    centres, radii, _ = scene.circles()
    origin = scene.robot_xy[i]
    heading = np.array([np.cos(scene.turret_yaw[i]), np.sin(scene.turret_yaw[i])])
    offsets = centres - origin
    along = offsets @ heading
    lateral = offsets[:, 0] * heading[1] - offsets[:, 1] * heading[0]
    reach = radii**2 - lateral**2
    hit = np.full(len(radii), np.inf)
    ok = reach >= 0
    hit[ok] = along[ok] - np.sqrt(reach[ok])  # distance along the axis to the ring's edge
    gap = hit - scene.robot_radius
    misalignment = np.abs(np.arctan2(lateral, along))
    candidates = (gap >= params.GRIPPER_BARRIER_MIN) & (gap <= params.GRIPPER_BARRIER_MAX)
    candidates &= misalignment <= max_misalignment
    candidates[i] = False
    if not candidates.any():
        return NO_TARGET
    return int(np.flatnonzero(candidates)[np.argmin(gap[candidates])])


def next_gripper_state(status: GripperStatus, target: int, close: bool, scene: Scene, i: int) -> tuple[GripperStatus, int]:
    """Robot i's gripper [status, target] after one control instant's decision (the
    `Gripper` docstring): CLOSED_EMPTY opens again; "close" while open connects to the ring
    the closing teeth hold (or closes on nothing); "open" while connected releases."""
    if status == GripperStatus.CLOSED_EMPTY:  # reported for one step: open and ready again
        status, target = GripperStatus.OPEN, NO_TARGET
    if close and status == GripperStatus.OPEN:
        target = light_barrier(scene, i, params.GRIPPER_MAX_MISALIGNMENT)
        status = GripperStatus.CLOSED_EMPTY if target == NO_TARGET else GripperStatus.CONNECTED
    elif not close and status == GripperStatus.CONNECTED:
        status, target = GripperStatus.OPEN, NO_TARGET
    return status, target


def refuse_mutual_grips(before: np.ndarray, after: np.ndarray, active) -> list[int]:
    """No two s-bots grip each other (docs/CHOICES.md, Experiment 2's gripper row; the
    batched engine's fleet kernel applies the same rule): going through the grippers
    `active` (indices, in order), a new connection of gripper i to a robot j that holds i
    is refused. j's hold is its decision of this instant if j came before i, else its
    state before (`before`, `after`: (N, 2) [status, target] around this instant's
    decisions; a target N is the prey, which grips nothing). A refused gripper closes on
    nothing (CLOSED_EMPTY) and is open and ready again at the next instant. `after` is
    corrected in place; returns the refused indices."""
    refused = []
    n = len(after)
    for i in active:
        status, target = int(after[i, 0]), int(after[i, 1])
        if status != GripperStatus.CONNECTED or not 0 <= target < n or int(before[i, 0]) == GripperStatus.CONNECTED:
            continue
        holder = after[target] if target < i else before[target]
        if int(holder[0]) == GripperStatus.CONNECTED and int(holder[1]) == i:
            after[i] = (float(GripperStatus.CLOSED_EMPTY), float(NO_TARGET))
            refused.append(i)
    return refused


def idle_grippers(statuses: np.ndarray, commands: np.ndarray) -> np.ndarray:
    """(N,) bool: grippers whose update would change nothing (open and told to stay open);
    `statuses` (N, 2) [status, target], `commands` (N, NUM_COMMANDS)."""
    return (statuses[:, 0] == GripperStatus.OPEN) & (commands[:, Command.GRIPPER_CLOSE] <= 0.5)


def weld_request(status: GripperStatus, target: int) -> int:
    """The body a gripper in [status, target] holds welded (robot index, N for the prey), or -1."""
    return int(target) if status == GripperStatus.CONNECTED else NO_TARGET


class Gripper(LeafSystem):
    """`sbot{i}/gripper`: inputs "scene" and "commands" (the robot's controller); outputs
    "gripper" = [status, target, barrier] and "weld_request" = [the body to weld the jaw to
    (robot index, N for the prey) or -1].

    Discrete state [status, target], changed by the gripper's own update, a forced event
    the trial runner triggers at each control instant right after the controllers decided
    (`decide`): "close" commanded and open -> connected to the ring the closing teeth hold
    (the light barrier with the grasp's narrower cone), or closed on nothing for one control
    step (CLOSED_EMPTY, then open again and ready); "open" commanded while connected ->
    open. The weld itself (constraint status, jaw pose, collision filters) is context data
    that Drake lets only code outside the diagram change: `GripperPhysics` copies the
    requests into the plant. barrier is 1 when `light_barrier` sees a ring between the teeth.
    """

    def __init__(self, robot_index: int):
        super().__init__()
        self.robot_index = robot_index
        self._scene = self.DeclareAbstractInputPort("scene", AbstractValue.Make(None))
        self._commands = self.DeclareVectorInputPort("commands", NUM_COMMANDS)
        self.state_index = self.DeclareDiscreteState(BasicVector([float(GripperStatus.OPEN), float(NO_TARGET)]))
        self.DeclareVectorOutputPort("gripper", 3, self._CalcOutput)
        self.DeclareVectorOutputPort("weld_request", 1, self._CalcRequest, prerequisites_of_calc={self.xd_ticket()})
        self.DeclareForcedUnrestrictedUpdateEvent(self._Update)

    def decide(self, root_context) -> None:
        """Run this control instant's update (after the controllers')."""
        update_together([self], root_context)

    def barrier_target(self, context) -> int:
        """What the light barrier sees between the teeth (index or NO_TARGET)."""
        return light_barrier(self._scene.Eval(context), self.robot_index)

    def status(self, context) -> tuple[GripperStatus, int]:
        """[status, target] in this gripper's `context`."""
        status, target = context.get_discrete_state(self.state_index).value()
        return GripperStatus(int(status)), int(target)

    def _Update(self, context, state):
        status, target = self.status(context)
        close = self._commands.Eval(context)[Command.GRIPPER_CLOSE] > 0.5
        status, target = next_gripper_state(status, target, close, self._scene.Eval(context), self.robot_index)
        state.get_mutable_discrete_state(self.state_index).SetFromVector([float(status), float(target)])

    def _CalcOutput(self, context, output):
        status, target = context.get_discrete_state(self.state_index).value()
        output.SetFromVector([status, target, float(self.barrier_target(context) != NO_TARGET)])

    def _CalcRequest(self, context, output):
        output.SetFromVector([float(weld_request(*self.status(context)))])


class ConnectionGraph(LeafSystem):
    """`world/connections`: inputs "sbot{i}_gripper" (each Gripper's output); outputs
    "targets" (N: what robot i grips, a robot index, N for the prey, or -1), "edges"
    (list of (gripper robot, target) pairs) and "sbot{i}_gripped" (how many grippers hold
    robot i), at every control step."""

    def __init__(self, robot_names: list[str]):
        super().__init__()
        self._inputs = [self.DeclareVectorInputPort(f"{name}_gripper", 3) for name in robot_names]
        self.DeclareVectorOutputPort("targets", len(robot_names), self._CalcTargets)
        self.DeclareAbstractOutputPort("edges", lambda: AbstractValue.Make([(0, 0)]), self._CalcEdges)
        for i, name in enumerate(robot_names):
            self.DeclareVectorOutputPort(f"{name}_gripped", 1, lambda context, output, i=i: output.SetFromVector(
                [float(np.count_nonzero(self.targets(context) == i))]))

    def targets(self, context) -> np.ndarray:
        rows = np.array([port.Eval(context) for port in self._inputs]).reshape(-1, 3)
        return np.where(rows[:, 0] == GripperStatus.CONNECTED, rows[:, 1], NO_TARGET)

    def _CalcTargets(self, context, output):
        output.SetFromVector(self.targets(context))

    def _CalcEdges(self, context, output):
        output.set_value([(i, int(t)) for i, t in enumerate(self.targets(context)) if t != NO_TARGET])


class Welds:
    """The physics of a grasp in one root context: set the jaw joints to the target's
    relative pose, switch the (gripper, target) weld on and filter the pair's collisions;
    and undo it. Used by GripperPhysics, and by the benchmark's bare plant to replay a
    trial's connections without any gripper system."""

    def __init__(self, world):
        self.world = world
        self._filters = {}  # (i, target key) -> collision filter id in the current context

    def reset(self) -> None:
        """Forget the filters: the context was reset from a template that has none."""
        self._filters.clear()

    def target_key(self, index: int):
        """World.welds' key of a target: a robot index, or PREY for index N."""
        return PREY if index == self.world.num_robots else index

    def connect(self, root_context, i: int, key) -> None:
        world, plant = self.world, self.world.plant
        plant_context = plant.GetMyMutableContextFromRoot(root_context)
        robot = world.robots[i]
        X_WT = plant.EvalBodyPoseInWorld(plant_context, robot.turret)
        X_WB = plant.EvalBodyPoseInWorld(plant_context, world.target_body(key))
        X_TB = X_WT.InvertAndCompose(X_WB)
        R = X_TB.rotation().matrix()
        jaw_x, jaw_y, jaw_yaw = robot.jaw_joints
        jaw_x.set_translation(plant_context, X_TB.translation()[0])
        jaw_y.set_translation(plant_context, X_TB.translation()[1])
        jaw_yaw.set_angle(plant_context, float(np.arctan2(R[1, 0], R[0, 0])))
        plant.SetConstraintActiveStatus(plant_context, world.welds[(i, key)], True)
        scene_graph = world.scene_graph
        manager = scene_graph.collision_filter_manager(scene_graph.GetMyMutableContextFromRoot(root_context))
        declaration = CollisionFilterDeclaration().ExcludeBetween(
            GeometrySet(list(world.collision_geometries[i])), GeometrySet(list(world.collision_geometries[key]))
        )
        self._filters[(i, key)] = manager.ApplyTransient(declaration)

    def release(self, root_context, i: int, key) -> None:
        world, plant = self.world, self.world.plant
        plant.SetConstraintActiveStatus(plant.GetMyMutableContextFromRoot(root_context), world.welds[(i, key)], False)
        scene_graph = world.scene_graph
        manager = scene_graph.collision_filter_manager(scene_graph.GetMyMutableContextFromRoot(root_context))
        filter_id = self._filters.pop((i, key), None)
        if filter_id is not None:
            manager.RemoveDeclaration(filter_id)


class GripperPhysics:
    """Copies the grippers' weld requests into the plant of one root context (owned by the
    trial runner): the part of a grasp Drake wants changed outside the diagram."""

    def __init__(self, world, grippers: list[Gripper]):
        self.world = world
        self.grippers = grippers
        self.welds = Welds(world)
        self._applied = [NO_TARGET] * len(grippers)  # welded target per gripper in the context

    def reset(self) -> None:
        """The context was reset from a template: no welds, every gripper open."""
        self.welds.reset()
        self._applied = [NO_TARGET] * len(self.grippers)

    def statuses(self, root_context) -> np.ndarray:
        """(N, 2) array of [status, target] for every gripper."""
        return np.array([g.GetMyContextFromRoot(root_context).get_discrete_state(g.state_index).value()
                         for g in self.grippers]).reshape(-1, 2)

    def decide_and_copy(self, root_context, commands: np.ndarray) -> list[tuple]:
        """Run the grippers' updates, then weld and release as they request. `commands`
        (N x NUM_COMMANDS) are the controllers' commands of this instant: an open gripper
        told to stay open is left alone (its update would change nothing). Returns the
        events (i, 'connect'|'release'|'miss', target)."""
        before = self.statuses(root_context)
        active = np.flatnonzero(~idle_grippers(before, commands)).tolist()
        update_together([self.grippers[i] for i in active], root_context)
        after = self.statuses(root_context)
        for i in refuse_mutual_grips(before, after, active):
            gripper = self.grippers[i]
            gripper.GetMyMutableContextFromRoot(root_context).get_mutable_discrete_state(gripper.state_index).SetFromVector(after[i])
        return copy_requests(self.welds, root_context, self._applied, before, after, active)


def copy_requests(welds: Welds, root_context, applied: list, before: np.ndarray, after: np.ndarray, active) -> list[tuple]:
    """Weld and release in one world as its grippers now request: `before`, `after` (N, 2)
    [status, target] around this instant's decisions of the grippers `active` (indices, in
    order); `applied` (N,) the target welded per gripper in the context, updated in place.
    Returns the events (i, 'connect'|'release'|'miss', target)."""
    events = []
    for i in active:
        request = weld_request(after[i, 0], after[i, 1])
        if after[i, 0] == GripperStatus.CLOSED_EMPTY:
            events.append((i, "miss", NO_TARGET))
        if request == applied[i]:
            continue
        if applied[i] != NO_TARGET:
            welds.release(root_context, i, welds.target_key(applied[i]))
            events.append((i, "release", int(before[i, 1])))
        if request != NO_TARGET:
            welds.connect(root_context, i, welds.target_key(request))
            events.append((i, "connect", request))
        applied[i] = request
    return events
