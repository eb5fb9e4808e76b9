"""Graphviz export (graphviz.py): the whole world and one s-bot's cluster, by system name."""
import shutil
from pathlib import Path

import pytest

from conftest import scenario
from sbot_drake.graphviz import export_diagrams
from sbot_drake.scenario import load_scenario

SMALL = """
    profile: fast
    arena: empty
    prey: {x: 0.5, y: 0}
    robots:
      - {x: 0, y: 0, controller: !Modular {}}
      - {x: -0.5, y: 0, controller: !Ctrnn {}}
"""


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("diagrams")
    return out, export_diagrams(scenario(SMALL), out)


def test_world_diagram_names_every_system(exported):
    out, _ = exported
    text = (out / "world.dot").read_text()
    assert text.startswith("digraph")
    for name in ("plant", "world/scene", "sbot1/traction", "sbot0/controller", "sbot1/gripper", "sbot0/turret",
                 "prey/friction_setpoint"):
        assert f"name={name}" in text, name
    # each cluster holds only the sensors its controller reads
    assert "name=sbot0/traction" not in text and "name=sbot1/camera" not in text


def test_sbot_diagram_is_robot_zero_and_its_neighbours(exported):
    out, _ = exported
    text = (out / "sbot0.dot").read_text()
    assert text.startswith("digraph sbot0")
    for name in ("sbot0/camera", "sbot0/features", "sbot0/torques", "sbot0/controller", "sbot0/drive", "plant", "world/scene"):
        assert name in text, name
    assert "sbot1" not in text  # neither robot 1's systems nor its plant ports
    # The drive feeds the plant's desired state, the controller feeds the scene's commands.
    assert "sbot0_desired_state" in text and "sbot0_commands" in text and "sbot0_net_actuation" in text


def test_svg_written_when_dot_exists(exported):
    out, written = exported
    names = {path.name for path in written}
    assert {"world.dot", "sbot0.dot"} <= names
    if shutil.which("dot") is None:
        pytest.skip("Graphviz dot not installed")
    for stem in ("world", "sbot0"):
        svg = out / f"{stem}.svg"
        assert svg in written and svg.read_text().lstrip().startswith("<?xml")


@pytest.mark.parametrize("scenario_name, folder", [("demo.yaml", ""), ("transport.yaml", "transport"),
                                                   ("corridor_ctrnn.yaml", "experiment2")])
def test_committed_sbot_diagram_is_the_export(tmp_path, scenario_name, folder):
    """diagrams/ holds the demo's export (`sbot-drake diagram`) and diagrams/transport/
    Experiment 1's (`sbot-drake diagram experiments/scenarios/transport.yaml --out
    diagrams/transport`), diagrams/experiment2/ Experiment 2's (corridor_ctrnn.yaml). Only sbot0.dot is compared: world.dot carries Drake's system ids,
    which depend on what the process built before."""
    root = Path(__file__).resolve().parent.parent
    export_diagrams(load_scenario(root / "experiments" / "scenarios" / scenario_name), tmp_path)
    assert (tmp_path / "sbot0.dot").read_text() == (root / "diagrams" / folder / "sbot0.dot").read_text()


def test_batched_engines_are_exported(tmp_path):
    from sbot_drake.graphviz import ENGINE_SCENES, export_engine_diagrams

    export_engine_diagrams(tmp_path)
    one, two = ((tmp_path / f"experiment{k}.dot").read_text() for k in (1, 2))
    assert "name=fleet/modular" in one and "name=fleet/commands" in one and "name=scene1/prey/friction_setpoint" in one
    assert "name=fleet/ctrnn" in two and "name=fleet/setpoints" in two
    for text in (one, two):
        assert all(f"name=scene{s}/plant" in text for s in range(ENGINE_SCENES))
