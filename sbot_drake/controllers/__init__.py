"""Controllers, by the name a scenario file gives them (`controller.kind`).

Factories import their module when called, so that importing this package stays cheap and
free of import cycles (the modular controller needs the gripper, which needs the commands).
"""


def _scripted(robot_index, spec):
    from sbot_drake.controllers.scripted import ScriptedController

    return ScriptedController(robot_index, spec.schedule)


def _modular(robot_index, spec):
    """Experiment 1's controller; kind 'disabled' is the same one, broken (never moves)."""
    from sbot_drake.controllers.modular import ModularController
    from sbot_drake.controllers.weights import assembly_weights

    return ModularController(robot_index, assembly_weights(spec.weights), spec.start_rule, disabled=spec.kind == "disabled")


def _ctrnn(robot_index, spec):
    """Experiment 2's CTRNN, from the genotype or parameters file the scenario names (or
    standing still)."""
    from sbot_drake.controllers.ctrnn import CtrnnController

    if not spec.genotype:
        return CtrnnController(robot_index)
    from sbot_drake.experiment2.genotype import load_network

    return CtrnnController(robot_index, load_network(spec.genotype)[0])


# kind -> factory(robot_index, ControllerSpec) -> Controller
REGISTRY = {"scripted": _scripted, "modular": _modular, "disabled": _modular, "ctrnn": _ctrnn}
