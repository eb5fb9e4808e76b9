"""The SDF models (models.py): the committed files are exactly what params.py writes, and
every one loads into a MultibodyPlant with the masses and joints params.py gives.
"""
from pathlib import Path

import pytest
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from sbot_drake import params
from sbot_drake.models import TINY_MASS, all_model_files, write_models

SDF_DIR = Path(__file__).resolve().parent.parent / "models" / "sdf"  # the committed files

FILES = all_model_files()


def test_committed_models_are_written_from_params():
    # params.py is the one source: `python -m sbot_drake.models` must leave models/sdf/
    # unchanged, and there are no stale files besides.
    assert sorted(p.name for p in SDF_DIR.glob("*.sdf")) == sorted(FILES)
    for name, text in FILES.items():
        assert (SDF_DIR / name).read_text() == text, f"models/sdf/{name} differs from models.py's output: rerun it"


def test_write_models_round_trips(tmp_path):
    written = write_models(tmp_path)
    assert sorted(p.name for p in written) == sorted(FILES)
    assert all(p.read_text() == FILES[p.name] for p in written)


def _load(name: str) -> MultibodyPlant:
    plant = MultibodyPlant(time_step=0.01)
    Parser(plant).AddModels(str(SDF_DIR / name))
    plant.Finalize()
    return plant


# File -> total mass (kg): the s-bot's 0.66 kg [specs] (chassis 0.40 + turret 0.26; the
# chassis gives 2 x 0.02 kg to its axle wheels, in 3d also 4 x 0.005 kg to its end wheels)
# plus TINY_MASS bookkeeping links (planar base_x, base_y; turret_base and the three-link jaw
# chain), the prey's 2.31 kg [paper].
MASSES = {
    "sbot_planar.sdf": params.SBOT_MASS + 6 * TINY_MASS,
    "sbot_wheels.sdf": params.SBOT_MASS + 6 * TINY_MASS,
    "sbot_3d.sdf": params.SBOT_MASS + 4 * TINY_MASS,
    "prey_planar.sdf": params.PREY_MASS + 2 * TINY_MASS,
    "prey_3d.sdf": params.PREY_MASS,
}


@pytest.mark.parametrize("name", sorted(FILES))
def test_every_model_loads_into_a_plant(name):
    plant = _load(name)
    assert plant.num_model_instances() == 3  # world, default, the model
    if name in MASSES:
        assert plant.CalcTotalMass(plant.CreateDefaultContext()) == pytest.approx(MASSES[name], rel=1e-6)


TREEL_JOINTS = ["wheel_left_joint", "wheel_right_joint"] + [
    f"wheel_{side}_{end}_joint" for side in ("left", "right") for end in ("front", "back")]  # axle and end wheels


@pytest.mark.parametrize("profile, drive_joints", [("planar", ["x", "y", "yaw"]), ("3d", TREEL_JOINTS),
                                                   ("wheels", ["x", "y", "yaw", "wheel_left_joint", "wheel_right_joint"])])
def test_sbot_joints(profile, drive_joints):
    plant = _load(f"sbot_{profile}.sdf")
    names = {plant.get_joint(j).name() for j in plant.GetJointIndices(plant.GetModelInstanceByName("sbot"))}
    assert names >= set(drive_joints) | {"turret_joint", "turret_release", "jaw_x", "jaw_y", "jaw_yaw"}
    assert plant.num_actuators() == 0  # world.py adds the actuators it wants
    assert plant.GetJointByName("turret_release").default_damping() == pytest.approx(params.TURRET_FREE_DAMPING)
    if profile == "3d":
        assert plant.GetBodyByName("chassis").is_floating_base_body()


def test_corridor_walls_enclose_the_corridor():
    # Four walls welded to the world, each WALL_THICKNESS thick, on the corridor's edges.
    plant = _load("corridor_arena.sdf")
    walls = [plant.GetBodyByName(f"wall{k}") for k in range(4)]
    context = plant.CreateDefaultContext()
    centres = sorted(tuple(round(c, 6) for c in plant.EvalBodyPoseInWorld(context, w).translation()[:2]) for w in walls)
    L, W = params.CORRIDOR_LENGTH, params.CORRIDOR_WIDTH
    assert centres == sorted([(L / 2, 0.0), (L, W / 2), (L / 2, W), (0.0, W / 2)])
