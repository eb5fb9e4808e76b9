"""Controllers by the type of their scenario spec (scenario.Scripted, Modular, Ctrnn): the
`model_drivers` pattern, a typed union dispatched on type.

Factories import their module when called, so that importing this package stays cheap.
"""
from sbot_drake.scenario import Ctrnn, Modular, Scripted


def _scripted(robot_index, spec: Scripted):
    from sbot_drake.controllers.scripted import ScriptedController

    return ScriptedController(robot_index, spec.schedule)


def _modular(robot_index, spec: Modular, disabled: bool = False):
    from sbot_drake.controllers.modular import ModularController
    from sbot_drake.controllers.weights import assembly_weights

    return ModularController(robot_index, assembly_weights(spec.weights), spec.start_rule, disabled=disabled)


def _ctrnn(robot_index, spec: Ctrnn):
    """Experiment 2's CTRNN, from the genotype or parameters file the scenario names (or
    standing still)."""
    from sbot_drake.controllers.ctrnn import CtrnnController

    if not spec.genotype:
        return CtrnnController(robot_index)
    from sbot_drake.experiment2.genotype import load_network

    return CtrnnController(robot_index, load_network(spec.genotype)[0])


FACTORIES = {Scripted: _scripted, Modular: _modular, Ctrnn: _ctrnn}


def make_controller(robot_index: int, spec, disabled: bool = False):
    """The controller system of robot `robot_index` for its scenario spec. A disabled robot
    (scenario.disabled_robots, the Sec. 4.4 variant) gets Experiment 1's modular controller,
    broken: whatever its spec, it never moves and keeps its ring blue."""
    if disabled:
        return _modular(robot_index, spec if isinstance(spec, Modular) else Modular(), disabled=True)
    try:
        factory = FACTORIES[type(spec)]
    except KeyError:
        raise TypeError(f"no controller for a {type(spec).__name__} spec; use one of {', '.join(t.__name__ for t in FACTORIES)}") from None
    return factory(robot_index, spec)
