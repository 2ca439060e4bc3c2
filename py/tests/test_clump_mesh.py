"""Clump templates from a surface mesh in Python (issue 11): a unit cube filled with inscribed pebbles
(dem-core's figures), the template fed back to ``Model.add_clump(s)`` with its mass as given, a clump
of it resting on a floor, and bad input naming the field."""

import math

import numpy as np
import pytest

import pavegrid

# The unit cube [0, 1]³ of dem-core's fill test (crates/dem-core/src/clump/fill.rs, `cuboid`): the
# same vertices and triangles, so the same samples and pebbles.
CUBE_V = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]]
CUBE_T = [
    [0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
    [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7],
]  # fmt: skip


def cube_obj(folder, skip=()):
    """The cube as an OBJ file (1-based faces), less the triangles in ``skip``."""
    lines = [f"v {x} {y} {z}" for x, y, z in CUBE_V]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for k, (a, b, c) in enumerate(CUBE_T) if k not in skip]
    path = folder / "cube.obj"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_a_unit_cube_is_filled_as_in_rust(tmp_path):
    t = pavegrid.clump_template_from_mesh(cube_obj(tmp_path))
    # dem-core's `a_cube_is_filled_from_its_centre_with_inscribed_pebbles` with the default options
    # (resolution 24, coverage 0.95, max_pebbles 20, min_radius 0.2, cap quadrature at 1e-6) prints
    # "cube: 20 pebbles, covered 0.732, volume ratio 0.722, 13824 samples" (measured again on this
    # branch); these are those figures at the printed precision.
    assert t["pebbles"].shape == (20, 4)
    assert t["samples"] == 13824
    assert t["covered"] == pytest.approx(0.732, abs=5e-4)
    assert t["volume_ratio"] == pytest.approx(0.722, abs=5e-4)
    assert t["mesh_volume"] == pytest.approx(1.0, rel=1e-12)
    assert t["source"] == "cap_quadrature"
    # The union's volume is the ratio times the cube's; the first pebble is the inscribed sphere
    # (radius 1/2 and centre (1/2, 1/2, 1/2) to the sample spacing 1/24).
    assert t["volume"] == pytest.approx(t["volume_ratio"] * 1.0, rel=1e-12)
    h = 1.0 / 24.0
    np.testing.assert_allclose(t["pebbles"][0], [0.5, 0.5, 0.5, 0.5], atol=h)
    # Every pebble is inside the cube.
    p = t["pebbles"]
    assert np.all(p[:, :3] - p[:, 3:] >= -1e-12)
    assert np.all(p[:, :3] + p[:, 3:] <= 1.0 + 1e-12)
    # The same mesh from arrays gives the same template, to the bit.
    a = pavegrid.clump_template_from_mesh(vertices=CUBE_V, triangles=CUBE_T)
    np.testing.assert_array_equal(a["pebbles"], t["pebbles"])
    assert (a["covered"], a["volume_ratio"], a["volume"]) == (t["covered"], t["volume_ratio"], t["volume"])


def test_fill_options_change_the_template_and_diameter_scales_it(tmp_path):
    few = pavegrid.clump_template_from_mesh(cube_obj(tmp_path), max_pebbles=6)
    assert few["pebbles"].shape == (6, 4)
    d = 10e-3
    small = pavegrid.clump_template_from_mesh(cube_obj(tmp_path), max_pebbles=6, diameter=d)
    assert small["equivalent_diameter"] == pytest.approx(d, rel=1e-14)
    s = small["pebbles"][0, 3] / few["pebbles"][0, 3]
    np.testing.assert_allclose(small["pebbles"], few["pebbles"] * s, rtol=1e-14)
    assert small["mesh_volume"] == pytest.approx(s**3, rel=1e-12)
    assert small["volume_ratio"] == few["volume_ratio"]
    # A coarser sampling stops at the coverage asked for, with fewer pebbles than the cap.
    coarse = pavegrid.clump_template_from_mesh(cube_obj(tmp_path), resolution=8, coverage=0.5)
    assert coarse["samples"] == 8**3
    assert coarse["covered"] >= 0.5
    assert len(coarse["pebbles"]) < 20


def test_the_template_round_trips_into_add_clump_and_rests_on_a_floor(tmp_path):
    d, rho = 10e-3, 2650.0
    t = pavegrid.clump_template_from_mesh(cube_obj(tmp_path), max_pebbles=6, diameter=d)
    # Its mass properties are taken as given: clump_template_mass of the dict gives them back.
    again = pavegrid.clump_template_mass(t)
    assert again["source"] == "given"
    assert again["volume"] == t["volume"]
    np.testing.assert_allclose(again["principal_moments"], t["principal_moments"], rtol=1e-12)
    np.testing.assert_array_equal(again["pebbles"], t["pebbles"])

    m = pavegrid.Model(gravity=(0.0, 0.0, -9.81), local_damping=0.7)
    m.add_plane("floor", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    m.set_contact_model("grain", "wall", "linear", effective_modulus=1e8, stiffness_ratio=1.5, friction=0.5)
    p = t["pebbles"]
    lift = -np.min(p[:, 2] - p[:, 3]) + 1e-5  # the lowest pebble 10 µm above the floor
    cid = m.add_clump(t, rho, [0.0, 0.0, lift], group="grain")
    assert m.ball_count == 6
    state = m.clump_state(cid)
    # The mass is the density times the union's volume, the volume-equivalent sphere's π d³ / 6.
    assert state["mass"] == pytest.approx(rho * math.pi * d**3 / 6, rel=1e-14)
    np.testing.assert_allclose(state["principal_inertia"], rho * np.array(t["principal_moments"]), rtol=1e-12)
    m.cycle(40000)
    # Resting: the floor carries the whole weight (as the two-pebble clump in test_clumps.py).
    weight = state["mass"] * 9.81
    assert m.wall_force("floor")[2] == pytest.approx(-weight, rel=1e-6)
    assert m.clump_state(cid)["kinetic_energy"] < 1e-15
    # add_clumps takes the dict too; each clump has the same mass.
    ids = m.add_clumps(t, rho, [[0.05, 0.0, 0.02], [0.1, 0.0, 0.02]], group="grain")
    assert [m.clump_state(int(i))["mass"] for i in ids] == [state["mass"]] * 2


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"resolution": 3}, "resolution"),
        ({"resolution": -1}, "resolution"),
        ({"coverage": 0.0}, "coverage"),
        ({"max_pebbles": 0}, "max_pebbles"),
        ({"max_pebbles": -2}, "max_pebbles"),
        ({"min_radius": 1.0}, "min_radius"),
        ({"tolerance": 1.0}, "tolerance"),
        ({"diameter": -1.0}, "diameter"),
        ({"mass_method": "exact"}, "mass_method"),
        ({"weld_tolerance": -1.0}, "mesh.weld_tolerance"),
    ],
)
def test_bad_fill_options_name_the_field(tmp_path, kwargs, field):
    with pytest.raises(pavegrid.ConfigError) as e:
        pavegrid.clump_template_from_mesh(cube_obj(tmp_path), **kwargs)
    assert e.value.field == field, str(e.value)


def test_bad_meshes_are_named(tmp_path):
    with pytest.raises(pavegrid.ConfigError, match="closed surface") as e:
        pavegrid.clump_template_from_mesh(cube_obj(tmp_path, skip=(2, 3)))  # the cube less its top
    assert e.value.field == "mesh"
    with pytest.raises(pavegrid.FileError, match=r"stone\.stl") as f:
        pavegrid.clump_template_from_mesh(tmp_path / "stone.stl")
    assert f.value.path == str(tmp_path / "stone.stl")
    with pytest.raises(pavegrid.ConfigError, match="give a mesh file or vertices and triangles"):
        pavegrid.clump_template_from_mesh()


def test_a_bad_template_dict_names_the_field_and_adds_nothing(tmp_path):
    t = pavegrid.clump_template_from_mesh(cube_obj(tmp_path), max_pebbles=3)
    m = pavegrid.Model()
    cases = [
        (({k: v for k, v in t.items() if k != "volume"},), {}, "pebbles"),
        (({**t, "volume": -1.0},), {}, 'pebbles["volume"]'),
        (({**t, "inertia_per_density": np.eye(3)[:2]},), {}, 'pebbles["inertia_per_density"]'),
        (({**t, "inertia_per_density": np.diag([1.0, 1.0, 3.0])},), {}, 'pebbles["inertia_per_density"]'),
        (({**t, "pebbles": t["pebbles"] * [1, 1, 1, -1]},), {}, 'pebbles["pebbles"][0].radius'),
        (({**t, "pebbles": t["pebbles"][:, :3]},), {}, 'pebbles["pebbles"]'),
        ((t,), {"mass_method": "ray_quadrature"}, "mass_method"),
        ((t,), {"tolerance": 1e-8}, "tolerance"),
        ((t,), {"diameter": 0.0}, "diameter"),
    ]
    for args, kwargs, field in cases:
        with pytest.raises(pavegrid.ConfigError) as e:
            m.add_clump(*args, 2650.0, [0.0, 0.0, 0.0], **kwargs)
        assert e.value.field == field, str(e.value)
    assert m.clump_count == 0
    assert m.ball_count == 0
