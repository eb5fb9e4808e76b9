"""Controllers, by the name a scenario file gives them (`controller.kind`)."""
from sbot_drake.controllers.scripted import ScriptedController


def _scripted(robot_index, spec):
    return ScriptedController(robot_index, spec.schedule)


# kind -> factory(robot_index, ControllerSpec) -> Controller
REGISTRY = {"scripted": _scripted}
