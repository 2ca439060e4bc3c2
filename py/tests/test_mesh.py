"""Mesh walls from Python (issue 11): a ball resting on a mesh plate, the plate's load and moment,
motion, VTK, and bad input naming the field."""

import numpy as np
import pytest

import pavegrid

# A 1 m square plate of two triangles at z = 0.
VERTS = [[-0.5, -0.5, 0.0], [0.5, -0.5, 0.0], [0.5, 0.5, 0.0], [-0.5, 0.5, 0.0]]
TRIS = [[0, 1, 2], [0, 2, 3]]


def plate_model():
    m = pavegrid.Model(gravity=(0.0, 0.0, -9.81), local_damping=0.7)
    m.add_mesh_wall("plate", vertices=VERTS, triangles=TRIS, group="plate")
    m.set_contact_model("*", "plate", "linear", effective_modulus=1e7, friction=0.5)
    (bid,) = m.add_balls([0.2, 0.0, 0.01], 0.01, 2650.0)
    return m, bid


def test_a_ball_rests_on_a_mesh_plate_and_the_load_is_its_weight():
    m, bid = plate_model()
    assert m.mesh_names == ["plate"]
    m.cycle(20000)
    weight = m.masses[0] * 9.81
    load = m.mesh_load("plate")
    assert load["force"][2] == pytest.approx(-weight, rel=1e-6)
    # About the plate's centre (the mean of its vertices, the origin): (p - q) x F, p = (0.2, 0, 0).
    assert load["moment"][1] == pytest.approx(0.2 * weight, rel=1e-5)
    np.testing.assert_allclose(load["reference_point"], [0.0, 0.0, 0.0], atol=1e-15)
    assert load["contacts"] == 1


def test_a_moving_plate_lifts_the_ball_and_its_vertices_follow(tmp_path):
    m, bid = plate_model()
    m.cycle(20000)
    z0 = m.positions[0, 2]
    m.set_mesh_motion("plate", [0.0, 0.0, 0.05])
    t0 = m.time
    m.cycle(20000)
    rise = 0.05 * (m.time - t0)
    assert m.positions[0, 2] - z0 == pytest.approx(rise, rel=2e-2)
    np.testing.assert_allclose(m.mesh_vertices("plate")[:, 2], rise, rtol=1e-9)
    m.write_vtk(tmp_path / "b.vtp", meshes_path=tmp_path / "m.vtp")
    assert 'NumberOfPolys="2"' in (tmp_path / "m.vtp").read_text()


def test_a_mesh_file_is_read_and_placed(tmp_path):
    obj = tmp_path / "tri.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    m = pavegrid.Model()
    m.add_mesh_wall("t", obj, translation=(0.0, 0.0, 2.0), rotation_deg=(0.0, 0.0, 90.0))
    v = m.mesh_vertices("t")
    np.testing.assert_allclose(v[1], [0.0, 1.0, 2.0], atol=1e-12)


def test_bad_mesh_input_names_the_field(tmp_path):
    m = pavegrid.Model()
    with pytest.raises(pavegrid.ConfigError, match=r"triangles.*shape \(m, 3\)"):
        m.add_mesh_wall("a", vertices=VERTS, triangles=[[0, 1]])
    with pytest.raises(pavegrid.ConfigError, match=r"triangles\[0\].*vertex index 7"):
        m.add_mesh_wall("a", vertices=VERTS, triangles=[[0, 1, 7]])
    with pytest.raises(pavegrid.ConfigError, match="give a mesh file or vertices and triangles"):
        m.add_mesh_wall("a")
    with pytest.raises(pavegrid.ConfigError, match="weld_tolerance"):
        m.add_mesh_wall("a", vertices=VERTS, triangles=TRIS, weld_tolerance=-1.0)
    bad = tmp_path / "bad.stl"
    bad.write_text("solid x\n  facet normal 0 0 1\n    outer loop\n      vertex 0 0 zz\n")
    with pytest.raises(pavegrid.FileError, match="bad.stl"):
        m.add_mesh_wall("a", bad)
    m.add_mesh_wall("a", vertices=VERTS, triangles=TRIS)
    with pytest.raises(pavegrid.ConfigError, match="unique"):
        m.add_mesh_wall("a", vertices=VERTS, triangles=TRIS)
    with pytest.raises(pavegrid.ConfigError, match="unknown mesh wall `b`"):
        m.set_mesh_motion("b", [0.0, 0.0, 0.0])
