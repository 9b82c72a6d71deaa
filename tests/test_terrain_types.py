"""Ramps, stairs, rough ground, patches and courses: read from TOML with every bad value named,
built into the plant where the ground's profile says, and a patch's friction and stiffness
are the ones its contacts get. The controller is never told (tests/test_terrain.py).
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np
import pytest

from compliant_walk.errors import ConfigError
from compliant_walk.plant.ground_shape import height_at
from compliant_walk.plant.plant import MujocoPlant
from compliant_walk.scenarios import load_scenario, scenario_from_dict, scenario_key_docs
from compliant_walk.scenarios.terrain import RampSpec, StairsSpec, TerrainSpec, placements
from compliant_walk.sim.closed_loop import plant_options, terrain_of
from compliant_walk.sim.standing_pose import start_pose

TOL = 1e-12
RAY_TOL_M = 1e-6   # a ray onto a plane face lands where the profile says
HFIELD_TOL_M = 2e-3  # MuJoCo's heightfield is triangles; the profile interpolates bilinearly

COURSE = {"type": "course", "segments": [
    {"type": "ramp", "angle_deg": 5.0, "position": 0.6, "length": 0.8},
    {"type": "stairs", "steps": 2, "rise": 0.05, "run": 0.3},
    {"type": "rough", "amplitude": 0.015, "length": 1.2, "seed": 4},
    {"type": "rocker", "axis": "across", "length": 1.0},
]}


def terrain(table: dict) -> TerrainSpec:
    return scenario_from_dict({"terrain": table}, source=None).terrain


def config_error(tmp_path: Path, text: str) -> ConfigError:
    path = tmp_path / "my.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    return info.value


def plant_of(table: dict) -> MujocoPlant:
    scenario = scenario_from_dict({"terrain": table}, source=None)
    plant = MujocoPlant(plant_options(scenario), terrain=terrain_of(scenario)[0])
    plant.reset(*start_pose(plant.model, scenario.gait, scenario.controller, robot=plant.names))
    return plant


def ground_by_ray(plant: MujocoPlant, x: float, y: float) -> float:
    """The height of the highest ground surface under (x, y) [m]: a ray cast down onto every
    geom of the world body that takes contacts (the floor, the terrain)."""
    m, d = plant.model, plant.data
    mujoco.mj_forward(m, d)
    start, down = np.array([x, y, 2.0]), np.array([0.0, 0.0, -1.0])
    best = math.inf
    for g in range(m.ngeom):
        if m.geom_conaffinity[g] == 0 or m.geom_bodyid[g] != 0:
            continue
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_HFIELD:
            dist = mujoco.mj_rayHfield(m, d, g, start, down)
        else:
            dist = mujoco.mju_rayGeom(d.geom_xpos[g], d.geom_xmat[g], m.geom_size[g], start, down, m.geom_type[g])
        if dist >= 0:
            best = min(best, dist)
    return 2.0 - best


def test_each_new_type_fills_its_defaults_and_is_described() -> None:
    assert terrain({"type": "ramp"}).ramp == RampSpec()
    assert terrain({"type": "stairs", "rise": -0.05}).stairs == StairsSpec(rise=-0.05)
    rough = terrain({"type": "rough", "seed": 7}).rough
    assert (rough.amplitude, rough.seed, rough.length) == (0.02, 7, None)
    zones = terrain({"type": "patches", "zones": [{"position": 1.0, "length": 1.0, "friction": 0.3}]}).patches.zones
    assert len(zones) == 1 and zones[0].friction == pytest.approx(0.3, abs=TOL) and zones[0].stiffness is None
    keys = {key for key, *_ in scenario_key_docs()}
    assert {"terrain.angle_deg", "terrain.steps", "terrain.rise", "terrain.run", "terrain.amplitude",
            "terrain.wavelength", "terrain.seed", "terrain.zones.friction", "terrain.zones.stiffness",
            "terrain.segments"} <= keys
    kinds = next(valid for key, _, valid, _ in scenario_key_docs() if key == "terrain.type")
    for kind in ("ramp", "stairs", "rough", "patches", "course"):
        assert f'"{kind}"' in kinds


def test_a_course_puts_its_segments_end_to_end_each_at_the_height_the_one_before_reached() -> None:
    placed = placements(terrain(COURSE))
    assert [p.spec.type for p in placed] == ["ramp", "stairs", "rough", "rocker"]
    ramp_x = 0.8 * math.cos(math.radians(5.0))
    ramp_z = 0.8 * math.sin(math.radians(5.0))
    assert placed[0].x1 == pytest.approx(0.6 + ramp_x, abs=TOL) and placed[0].z1 == pytest.approx(ramp_z, abs=TOL)
    for before, after in zip(placed, placed[1:], strict=False):
        assert after.x0 == pytest.approx(before.x1, abs=TOL) and after.z0 == pytest.approx(before.z1, abs=TOL)
    assert placed[1].z1 == pytest.approx(ramp_z + 0.1, abs=TOL)
    assert placed[3].spec.rocker.position[0] == pytest.approx(placed[3].x0 + 0.5, abs=TOL)


@pytest.mark.parametrize(("text", "key", "expected"), [
    ('type = "ramp"\nangle_deg = 30', "terrain.angle_deg", "[-20.0, 20.0] deg"),
    ('type = "ramp"\nsteps = 3', "terrain.steps", "Valid keys: angle_deg, length, position, type"),
    ('type = "stairs"\nrise = 0.0', "terrain.rise", "need a rise"),
    ('type = "stairs"\nsteps = 2.5', "terrain.steps", "integer"),
    ('type = "rough"\namplitude = 0.0', "terrain.amplitude", "(0.0, 0.1] m"),
    ('type = "rough"\nwavelength = 0.5\nlength = 0.8', "terrain.length", "shorter than two wavelengths"),
    ('type = "patches"', "terrain.zones", "[[terrain.zones]]"),
    ('type = "patches"\n[[terrain.zones]]\nfriction = 0.0', "terrain.zones[0].friction", "(0.0, 3.0]"),
    ('type = "patches"\n[[terrain.zones]]\nposition = 1.0\n[[terrain.zones]]\nposition = 1.5',
     "terrain.zones[1].position", "overlaps"),
    ('type = "patches"\n[[terrain.zones]]\ncolour = 1', "terrain.zones[0].colour", "Valid keys here"),
    ('type = "course"', "terrain.segments", "[[terrain.segments]]"),
    ('type = "course"\n[[terrain.segments]]\ntype = "step"', "terrain.segments[0].type", '"ramp", "stairs"'),
    ('type = "course"\n[[terrain.segments]]\ntype = "ramp"\nangle_deg = 40', "terrain.segments[0].angle_deg",
     "[-20.0, 20.0] deg"),
    ('type = "course"\n[[terrain.segments]]\ntype = "ramp"\nposition = 2.0\n[[terrain.segments]]\ntype = "stairs"\n'
     "position = 1.0", "terrain.segments[1].position", "starts before the segment before ends"),
    ('type = "course"\n[[terrain.segments]]\ntype = "rough"\n[[terrain.segments]]\ntype = "rocker"\n'
     '[[terrain.segments]]\ntype = "rocker"', "terrain.segments", "at most one rocker board"),
])
def test_a_bad_terrain_value_is_named_with_its_key_and_valid_range(tmp_path: Path, text: str, key: str,
                                                                    expected: str) -> None:
    err = config_error(tmp_path, "[terrain]\n" + text + "\n")
    assert err.key == key and expected in str(err) and "my.toml" in str(err)


@pytest.mark.parametrize("table", [
    {"type": "ramp", "angle_deg": 8.0, "position": 0.5, "length": 1.0},
    {"type": "ramp", "angle_deg": -5.0, "position": 0.5, "length": 1.0},
    {"type": "stairs", "steps": 3, "rise": 0.1, "run": 0.3, "position": 0.5},
    {"type": "stairs", "steps": 3, "rise": -0.05, "run": 0.3, "position": 0.5},
    {"type": "patches", "zones": [{"position": 0.5, "length": 1.0, "friction": 0.3}]},
    COURSE,
], ids=["ramp-up", "ramp-down", "stairs-up", "stairs-down", "patches", "course"])
def test_the_plants_ground_lies_where_the_profile_says(table: dict) -> None:
    """Rays cast down onto the built ground meet it at the profile's height, within 1 um on
    planes and 2 mm on the heightfield (the rocker board's tilt excluded: it rests tipped)."""
    plant, spec = plant_of(table), terrain(table)
    board = spec.board
    for x in np.linspace(-0.5, 5.0, 56) + 0.0123:  # off the edges, where two faces meet
        if board is not None and abs(x - board.position[0]) < board.length / 2 + 0.05:
            continue
        for y in (-0.1, 0.1):
            rough = any(p.spec.type == "rough" and p.x0 <= x < p.x1 for p in placements(spec))
            tol = HFIELD_TOL_M if rough else RAY_TOL_M
            assert ground_by_ray(plant, x, y) == pytest.approx(float(height_at(spec, x, y)), abs=tol), (x, y)


def test_rough_ground_reaches_its_amplitude_and_is_the_same_for_a_seed() -> None:
    """Heights within +-amplitude (1e-9 m), the largest |height| the amplitude, the same seed
    the same ground, another seed other ground (differences of at least 1 mm somewhere)."""
    x = np.linspace(0.5, 10.5, 2001)
    one = height_at(terrain({"type": "rough", "amplitude": 0.02, "seed": 1, "position": 0.5}), x, 0.1)
    again = height_at(terrain({"type": "rough", "amplitude": 0.02, "seed": 1, "position": 0.5}), x, 0.1)
    other = height_at(terrain({"type": "rough", "amplitude": 0.02, "seed": 2, "position": 0.5}), x, 0.1)
    assert np.max(np.abs(one)) <= 0.02 + 1e-9 and np.max(np.abs(one)) > 0.01
    assert np.array_equal(one, again) and np.max(np.abs(one - other)) > 1e-3
    assert abs(one[0]) < 1e-9  # it fades in from the level ground


def test_a_patch_gives_its_contacts_its_own_friction_and_stiffness() -> None:
    """The robot standing on a patch of friction 0.3 and solref 0.05 s: every sole contact
    has them (the robot's own geoms say 1.0 and 0.02 s); off the patch, the plant's."""
    on = plant_of({"type": "patches", "zones": [{"position": -1.0, "length": 2.0, "friction": 0.3,
                                                 "stiffness": 0.05}]})
    off = plant_of({"type": "patches", "zones": [{"position": 1.0, "length": 2.0, "friction": 0.3}]})
    for plant, friction, solref in ((on, 0.3, 0.05), (off, 1.0, 0.02)):
        mujoco.mj_forward(plant.model, plant.data)
        contacts = [plant.data.contact[i] for i in range(plant.data.ncon)]
        assert len(contacts) == 8
        for c in contacts:
            assert c.friction[0] == pytest.approx(friction, abs=TOL) and c.solref[0] == pytest.approx(solref, abs=TOL)
