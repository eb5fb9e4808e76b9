"""How much an idle Python LeafSystem costs per plant step (the README's per-system figure).

    .venv/bin/python experiments/idle_python_systems.py

Builds a plant stepped at dt = 0.01 s with 100 extra systems that nothing reads - Python
LeafSystems with a port, empty Python LeafSystems, or C++ PassThrough systems - and prints
the wall time per system per plant step over 1000 steps, each kind in the same run, once
with the plant's sampled output ports (Drake's default) and once without (what
sbot_drake/world.py uses).
"""
import time

from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource, PassThrough

STEPS = 1000
SYSTEMS = 100


class PortedPython(LeafSystem):
    def __init__(self):
        super().__init__()
        self.DeclareVectorInputPort("u", 1)
        self.DeclareVectorOutputPort("y", 1, lambda context, output: output.SetFromVector([0.0]))


class EmptyPython(LeafSystem):
    pass


def wall_per_step(make, count: int, sampled: bool) -> float:
    builder = DiagramBuilder()
    config = MultibodyPlantConfig(time_step=0.01, use_sampled_output_ports=sampled)
    plant, _ = AddMultibodyPlant(config, builder)
    plant.Finalize()
    source = builder.AddSystem(ConstantVectorSource([1.0]))
    for _ in range(count):
        system = builder.AddSystem(make())
        if system.num_input_ports():
            builder.Connect(source.get_output_port(0), system.get_input_port(0))
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    started = time.perf_counter()
    simulator.AdvanceTo(STEPS * 0.01)
    return (time.perf_counter() - started) / STEPS


def main() -> None:
    kinds = (("Python, with ports", PortedPython), ("Python, empty", EmptyPython), ("C++ PassThrough", lambda: PassThrough(1)))
    for sampled in (True, False):
        baseline = wall_per_step(EmptyPython, 0, sampled)
        for name, make in kinds:
            extra = wall_per_step(make, SYSTEMS, sampled) - baseline
            print(f"sampled output ports {str(sampled):5s} {name:20s} {extra / SYSTEMS * 1e6:6.2f} us per system per plant step")


if __name__ == "__main__":
    main()
