"""Mesh servos and wall removal from Python (issue 11): a servo presses a mesh plate onto a ball on a
floor to its target force, servos are listed and removed, walls are removed, and bad input names the
field."""

import numpy as np
import pytest

import pavegrid

TARGET = 5.0  # N


def square(origin, u, v, n):
    """The flat rectangle origin + s u + t v (s, t in [0, 1]) in n × n quads of two triangles each,
    as dem-core's ``MeshWall::grid_rectangle`` builds it (same vertex and triangle order)."""
    o, u, v = (np.asarray(a, dtype=float) for a in (origin, u, v))
    verts = [o + (i / n) * u + (j / n) * v for j in range(n + 1) for i in range(n + 1)]

    def vid(i, j):
        return j * (n + 1) + i

    tris = []
    for j in range(n):
        for i in range(n):
            tris.append([vid(i, j), vid(i + 1, j), vid(i + 1, j + 1)])
            tris.append([vid(i, j), vid(i + 1, j + 1), vid(i, j + 1)])
    return np.array(verts), np.array(tris)


def pressed_ball():
    """dem-core's `a_mesh_servo_presses_a_plate_to_its_target_force` (crates/dem-core/src/mesh/
    model_tests.rs), the same numbers: a ball (r = 10 mm, 2650 kg/m³) on a plane floor, a 0.1 m
    square plate of 4 × 4 quads 0.5 mm above its top, linear contacts (E* = 1e8 Pa, κ* = 1, no
    friction), no gravity, local damping 0.7, the servo along (0, 0, -2) to 5 N capped at 0.1 m/s."""
    m = pavegrid.Model(local_damping=0.7)
    m.add_plane("floor", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    m.add_balls([0.0, 0.0, 0.01], 0.01, 2650.0)
    verts, tris = square([-0.05, -0.05, 0.0205], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0], 4)
    m.add_mesh_wall("plate", vertices=verts, triangles=tris, group="plate")
    for other in ("wall", "plate"):
        m.set_contact_model("ball", other, "linear", effective_modulus=1e8, stiffness_ratio=1.0, friction=0.0)
    m.set_mesh_servo("plate", [0.0, 0.0, -2.0], TARGET, max_velocity=0.1)
    return m


def test_a_mesh_servo_presses_a_plate_on_a_ball_to_its_target_force():
    m = pressed_ball()
    assert m.mesh_servos == [
        {
            "mesh": "plate",
            "axis": [0.0, 0.0, -2.0],
            "target_force": TARGET,
            "gain": 0.5,  # the core's default (gain=None)
            "max_velocity": 0.1,
            "enabled": True,
        }
    ]
    m.cycle(10000)
    # The Rust test's figures and tolerances (10,000 cycles there too, 3,000 + 7,000 across a
    # restart): the plate's load, the floor's reaction and the ball's net force, all to 1e-6 of 5 N.
    load = m.mesh_load("plate")
    assert load["force"][2] == pytest.approx(TARGET, rel=1e-6)
    assert abs(m.wall_force("floor")[2]) == pytest.approx(TARGET, rel=1e-6)
    assert np.linalg.norm(m.forces[0]) < 1e-6 * TARGET
    assert load["contacts"] == 1
    # Removed, the plate keeps the servo's last velocity (~0: it has converged), so the load stays.
    assert m.remove_mesh_servo("plate") is True
    assert m.mesh_servos == []
    assert m.remove_mesh_servo("plate") is False
    m.cycle(100)
    assert m.mesh_load("plate")["force"][2] == pytest.approx(TARGET, rel=1e-6)


def test_set_mesh_servo_replaces_the_servo_of_the_same_mesh():
    m = pressed_ball()
    m.set_mesh_servo("plate", [0.0, 0.0, -1.0], 2.0, gain=0.25, max_velocity=0.5)
    (s,) = m.mesh_servos
    assert (s["axis"], s["target_force"], s["gain"], s["max_velocity"]) == ([0.0, 0.0, -1.0], 2.0, 0.25, 0.5)


@pytest.mark.parametrize(
    ("args", "kwargs", "field"),
    [
        (("plate", [0.0, 0.0, 0.0], 1.0), {}, "mesh_servo.axis"),
        (("plate", [0.0, np.nan, 1.0], 1.0), {}, "mesh_servo.axis"),
        (("plate", [0.0, 0.0], 1.0), {}, "axis"),
        (("plate", [0.0, 0.0, -1.0], 1.0), {"gain": -0.5}, "mesh_servo.gain"),
        (("plate", [0.0, 0.0, -1.0], 1.0), {"gain": 1.5}, "mesh_servo.gain"),
        (("plate", [0.0, 0.0, -1.0], -1.0), {}, "mesh_servo.target_force"),
        (("plate", [0.0, 0.0, -1.0], 1.0), {"max_velocity": 0.0}, "mesh_servo.max_velocity"),
        (("nope", [0.0, 0.0, -1.0], 1.0), {}, "mesh wall"),
    ],
)
def test_bad_mesh_servos_name_the_field_and_change_nothing(args, kwargs, field):
    m = pressed_ball()
    before = m.mesh_servos
    with pytest.raises(pavegrid.ConfigError) as e:
        m.set_mesh_servo(*args, **kwargs)
    assert e.value.field == field, str(e.value)
    assert m.mesh_servos == before


def test_remove_mesh_servo_of_an_unknown_mesh_raises():
    m = pressed_ball()
    with pytest.raises(pavegrid.ConfigError, match="unknown mesh wall `lid`") as e:
        m.remove_mesh_servo("lid")
    assert e.value.field == "mesh wall"
    assert len(m.mesh_servos) == 1


def test_remove_wall_drops_it_with_its_servo_and_contacts_and_keeps_the_others_in_order():
    # A fixed step, so that the free fall below is g t to round-off.
    m = pavegrid.Model(gravity=(0.0, 0.0, -9.81), local_damping=0.7, time_step=1e-5)
    names = m.add_cuboid_vessel([-0.05, -0.05, 0.0], [0.05, 0.05, 0.1])
    m.add_balls([0.0, 0.0, 0.01], 0.01, 2650.0)
    m.set_contact_model("ball", "wall", "linear", effective_modulus=1e8)
    m.set_servo("z_hi", 1e3)
    m.cycle(2000)
    assert m.contacts()["wall"].tolist() == ["z_lo"]
    top = m.remove_wall("z_hi")
    assert top["name"] == "z_hi"
    assert top["shape"]["type"] == "plane"
    assert top["shape"]["normal"] == [0.0, 0.0, -1.0]
    # Its servo (no ball reaches it, the stress is 0) moved it down from z = 0.1 m.
    assert top["shape"]["point"][2] < 0.1
    assert top["velocity"][2] < 0.0
    assert top["area"]["rule"] == "cuboid_face"
    assert m.wall_names == [n for n in names if n != "z_hi"]
    with pytest.raises(pavegrid.ConfigError, match="unknown wall `z_hi`"):
        m.remove_servo("z_hi")  # the servo went with the wall
    floor = m.remove_wall("z_lo")
    assert floor["name"] == "z_lo"
    assert m.wall_names == ["x_lo", "x_hi", "y_lo", "y_hi"]
    # Without its floor the ball falls freely (undamped, to compare with g t): no wall contact
    # left, and each cycle adds g Δt to its speed (the contact force would have held it).
    m.set_params(local_damping=0.0)
    t0, v0 = m.time, m.velocities[0, 2]
    m.cycle(100)
    assert m.contacts()["wall"].tolist() == []
    assert m.velocities[0, 2] - v0 == pytest.approx(-9.81 * (m.time - t0), rel=1e-9)


def test_remove_wall_of_an_unknown_name_raises_and_changes_nothing():
    m = pavegrid.Model()
    m.add_plane("floor", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    verts, tris = square([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1)
    m.add_mesh_wall("lid", vertices=verts, triangles=tris)
    for name in ("roof", "lid"):
        with pytest.raises(pavegrid.ConfigError, match=f"unknown wall `{name}`") as e:
            m.remove_wall(name)
        assert e.value.field == "wall"
        assert e.value.allowed == "(known: floor)"
    assert m.wall_names == ["floor"]
    assert m.mesh_names == ["lid"]
