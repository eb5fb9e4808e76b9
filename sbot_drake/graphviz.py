"""Graphviz export of a scenario's diagram: the whole world, and one s-bot's cluster.

`export_diagrams(scenario, out_dir)` writes
    world.dot  the whole diagram as Drake draws it (`GetGraphvizString(max_depth=1)`, the
               plant split into an inputs node and an outputs node so that the robots'
               loops through it do not tangle): every system by its name (`plant`,
               `world/scene`, `sbot3/traction`, ...) with its ports and connections.
    sbot0.dot  robot 0's cluster alone, drawn here from the same diagram's connection map
               rather than by building a one-robot world: the `sbot0/*` systems with all
               their ports inside a box, plus `plant` and `world/scene` showing only the
               ports that connect to them, each split into an outputs node (left) and an
               inputs node (right) so that the figure reads from sensing to driving. Filtering Drake's own drawing would keep every
               robot's ports on the plant (about 100 rows for six s-bots); this keeps the
               figure to what one s-bot reads and drives.
and an .svg of each when Graphviz's `dot` is on the PATH. `export_engine_diagrams` draws
the two batched evaluation engines the same way (`sbot-drake diagram --engines`).
"""
from __future__ import annotations

import html
import shutil
import subprocess
from pathlib import Path

from sbot_drake.diagram import build_simulation
from sbot_drake.scenario import Scenario

NEIGHBOURS = ("plant", "world/scene")  # systems drawn beside the s-bot's cluster


def _type_name(system) -> str:
    """'drake::systems::Multiplexer<double>' -> 'Multiplexer'; 'sbot_drake.sensors.camera.Camera' -> 'Camera'."""
    return system.GetSystemType().split("<")[0].split("::")[-1].split(".")[-1]


def _node(node_id: str, system, inputs: list[int], outputs: list[int], note: str = "") -> str:
    """A Drake-style node: a header, then input ports (left) beside output ports (right)."""
    rows = []
    for k in range(max(len(inputs), len(outputs))):
        cells = []
        for ports, kind, get in ((inputs, "u", system.get_input_port), (outputs, "y", system.get_output_port)):
            if k < len(ports):
                cells.append(f'<TD PORT="{kind}{ports[k]}" BORDER="1">{html.escape(get(ports[k]).get_name())}</TD>')
            else:
                cells.append('<TD BORDER="0"></TD>')
        rows.append(f"<TR>{''.join(cells)}</TR>")
    header = f'<TR><TD BORDER="1" COLSPAN="2"><B>{_type_name(system)}</B><BR/>{html.escape(system.get_name())}{note}</TD></TR>'
    return f'{node_id} [shape=none, label=<<TABLE BORDER="0" CELLSPACING="0">{header}{"".join(rows)}</TABLE>>];'


def sbot_cluster_dot(diagram, robot: str = "sbot0") -> str:
    """Graphviz text of `robot`'s systems, their connections, and the neighbours' ports they use."""
    systems = diagram.GetSystems()
    members = [s for s in systems if s.get_name().startswith(f"{robot}/")]
    neighbours = [s for s in systems if s.get_name() in NEIGHBOURS]
    # Members are one node each; a neighbour is split into its outputs (drawn left of the
    # cluster) and its inputs (right), so that the figure reads left to right.
    senders = {s.get_name(): f"n{k}" for k, s in enumerate(members)}
    receivers = dict(senders)
    senders.update({s.get_name(): f"out{k}" for k, s in enumerate(neighbours)})
    receivers.update({s.get_name(): f"in{k}" for k, s in enumerate(neighbours)})
    member_names = {s.get_name() for s in members}
    edges, used_inputs, used_outputs = [], {}, {}
    for (receiver, input_index), (sender, output_index) in diagram.connection_map().items():
        a, b = sender.get_name(), receiver.get_name()
        if a in senders and b in receivers and (a in member_names or b in member_names):
            edges.append(f"{senders[a]}:y{int(output_index)}:e -> {receivers[b]}:u{int(input_index)}:w;")
            used_outputs.setdefault(a, set()).add(int(output_index))
            used_inputs.setdefault(b, set()).add(int(input_index))
    lines = [f"digraph {robot} {{", "rankdir=LR;", "node [fontsize=11];",
             f'subgraph cluster_{robot} {{ label="{robot}"; color=black;']
    for s in members:
        lines.append(_node(senders[s.get_name()], s, list(range(s.num_input_ports())), list(range(s.num_output_ports()))))
    lines.append("}")
    for s in neighbours:
        name = s.get_name()
        lines.append(_node(senders[name], s, [], sorted(used_outputs.get(name, ())), " (outputs)"))
        lines.append(_node(receivers[name], s, sorted(used_inputs.get(name, ())), [], " (inputs)"))
    lines += sorted(edges) + ["}"]
    return "\n".join(lines) + "\n"


def _sorted_edges(text: str) -> str:
    """Drake lists a diagram's edges in an order that varies from run to run; sort them in
    place so that a re-export of an unchanged diagram gives the same files."""
    lines = text.splitlines()
    positions = [k for k, line in enumerate(lines) if " -> " in line]
    for k, line in zip(positions, sorted(lines[k] for k in positions)):
        lines[k] = line
    return "\n".join(lines) + "\n"


def export_diagrams(scenario: Scenario, out_dir: str | Path) -> list[Path]:
    """Write world.dot and sbot0.dot (and their .svg when `dot` exists) into out_dir; returns the paths."""
    diagram = build_simulation(scenario).diagram
    return _write(out_dir, {"world": _world_dot(diagram), "sbot0": sbot_cluster_dot(diagram, "sbot0")})


ENGINE_SCENES = 2  # scenes drawn in the batched engines' figures (the structure repeats per scene)


def export_engine_diagrams(out_dir: str | Path) -> list[Path]:
    """Write the batched engines' diagrams with ENGINE_SCENES scenes: experiment1.dot
    (experiment1/engine.py: per scene its plant, prey anchor and drives, one fleet/modular)
    and experiment2.dot (experiment2/engine.py: per scene its plant, one fleet/ctrnn, one
    demultiplexer of set-points), and their .svg when `dot` exists."""
    from sbot_drake.experiment1.engine import BatchedArena
    from sbot_drake.experiment1.setup import transport_scenario
    from sbot_drake.experiment2.engine import BatchedCorridor

    return _write(out_dir, {"experiment1": _world_dot(BatchedArena(transport_scenario(), ENGINE_SCENES).diagram),
                            "experiment2": _world_dot(BatchedCorridor(ENGINE_SCENES).diagram)})


def _world_dot(diagram) -> str:
    return _sorted_edges(diagram.GetGraphvizString(max_depth=1, options={"plant/split": "I/O"}))


def _write(out_dir: str | Path, texts: dict) -> list[Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    dot = shutil.which("dot")
    for stem, text in texts.items():
        path = out / f"{stem}.dot"
        path.write_text(text)
        written.append(path)
        if dot is not None:
            svg = path.with_suffix(".svg")
            subprocess.run([dot, "-Tsvg", str(path), "-o", str(svg)], check=True)
            written.append(svg)
    return written
