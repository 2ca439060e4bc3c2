"""Clumps from Python (issue 11): a clump resting on a plane, a template's mass properties, the
state and setters of a clump, checkpoints, and bad input naming the field."""

import math

import numpy as np
import pytest

import pavegrid

# Two unequal overlapping pebbles whose lowest points lie at z = 0 in the template's axes.
LYING_PAIR = [[-0.5, 0.0, 1.0, 1.0], [0.7, 0.0, 0.6, 0.6]]
D = 10e-3  # volume-equivalent diameter (m)


def qmul(a, b):
    """The quaternion product a ⊗ b, (w, x, y, z)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


def plane_model():
    m = pavegrid.Model(gravity=(0.0, 0.0, -9.81), local_damping=0.7)
    m.add_plane("floor", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    m.set_contact_model("grain", "wall", "linear", effective_modulus=1e8, stiffness_ratio=1.5, friction=0.5)
    return m


def test_a_two_pebble_clump_rests_on_a_plane_and_the_wall_force_is_its_weight():
    m = plane_model()
    cid = m.add_clump(LYING_PAIR, 2650.0, [0.0, 0.0, 0.0], group="grain", diameter=D)
    assert m.clump_count == 1
    np.testing.assert_array_equal(m.clump_ids(), [cid])
    pebbles = m.clump_pebbles(cid)
    assert len(pebbles) == 2
    assert m.ball_count == 2
    assert m.clump_of_ball(int(pebbles[1])) == cid
    m.cycle(40000)
    state = m.clump_state(cid)
    # The mass is the density times the union's volume, π d³ / 6 at the volume-equivalent d.
    assert state["mass"] == pytest.approx(2650.0 * math.pi * D**3 / 6, rel=1e-14)
    # Both pebbles stand on the floor, which carries the whole weight (the Rust test checks the
    # lever-rule split to 1e-9 W; the damped oscillation has decayed far below 1e-6 here).
    weight = state["mass"] * 9.81
    assert m.wall_force("floor")[2] == pytest.approx(-weight, rel=1e-6)
    assert m.contacts()["wall"].tolist() == ["floor", "floor"]
    assert state["kinetic_energy"] < 1e-15


def test_clump_template_mass_of_two_spheres_is_closed_form():
    # Two unit spheres apart: volume and inertia are both spheres' (parallel axes for y and z).
    mp = pavegrid.clump_template_mass([[-2.0, 0.0, 0.0, 1.0], [2.0, 0.0, 0.0, 1.0]])
    v = 4.0 / 3.0 * math.pi
    assert mp["source"] == "closed_form"
    assert mp["error_estimate"] == 0.0
    assert mp["volume"] == pytest.approx(2 * v, rel=1e-14)
    np.testing.assert_allclose(mp["centroid"], [0.0, 0.0, 0.0], atol=1e-15)
    i0 = 2 * (2.0 / 5.0) * v
    np.testing.assert_allclose(mp["principal_moments"], [i0, i0 + 2 * v * 4, i0 + 2 * v * 4], rtol=1e-14)
    np.testing.assert_allclose(np.diag(mp["inertia_per_density"]), [i0, i0 + 8 * v, i0 + 8 * v], rtol=1e-14)
    assert mp["bounding_radius"] == pytest.approx(3.0, rel=1e-15)
    # Scaled to a diameter: lengths × s, volume × s³, inertia × s⁵.
    scaled = pavegrid.clump_template_mass(LYING_PAIR, diameter=D)
    assert scaled["equivalent_diameter"] == pytest.approx(D, rel=1e-14)
    assert scaled["volume"] == pytest.approx(math.pi * D**3 / 6, rel=1e-14)
    raw = pavegrid.clump_template_mass(LYING_PAIR)
    s = scaled["pebbles"][0, 3] / raw["pebbles"][0, 3]
    np.testing.assert_allclose(
        scaled["principal_moments"], np.array(raw["principal_moments"]) * s**5, rtol=1e-13
    )
    # The ray quadrature (the independent check) agrees with the closed form.
    ray = pavegrid.clump_template_mass(LYING_PAIR, mass_method="ray_quadrature", tolerance=1e-8)
    assert ray["source"] == "ray_quadrature"
    assert ray["volume"] == pytest.approx(raw["volume"], rel=1e-6)
    np.testing.assert_allclose(ray["principal_moments"], raw["principal_moments"], rtol=1e-6)


def test_a_free_clump_moves_and_its_setters_reach_the_pebbles():
    m = pavegrid.Model()
    q = np.array([math.cos(0.3), 0.0, math.sin(0.3), 0.0])
    cid = m.add_clump(
        LYING_PAIR,
        2000.0,
        [1.0, 2.0, 3.0],
        orientation=q,
        velocity=[0.1, 0.0, 0.0],
        spin=[0.0, 0.0, 5.0],
        diameter=D,
    )
    s0 = m.clump_state(cid)
    mp = pavegrid.clump_template_mass(LYING_PAIR, diameter=D)
    # The reported orientation is the placed one times the template's principal axes.
    np.testing.assert_allclose(s0["orientation"], qmul(q, mp["principal_axes"]), atol=1e-15)
    np.testing.assert_allclose(
        s0["principal_inertia"], np.array(mp["principal_moments"]) * 2000.0, rtol=1e-14
    )
    np.testing.assert_array_equal(s0["velocity"], [0.1, 0.0, 0.0])
    np.testing.assert_array_equal(s0["spin"], [0.0, 0.0, 5.0])
    m.cycle(100)
    s1 = m.clump_state(cid)
    # Torque-free: the angular momentum is constant to the bit, the centre moves at v.
    np.testing.assert_array_equal(s1["angular_momentum"], s0["angular_momentum"])
    np.testing.assert_allclose(s1["position"] - s0["position"], [0.1 * m.time, 0.0, 0.0], atol=1e-13)
    assert s1["kinetic_energy"] == pytest.approx(s0["kinetic_energy"], rel=1e-11)
    # Setters: every pebble moves as the rigid body, v + ω × (x_k − x).
    m.set_clump_velocity(cid, [0.0, 0.0, -1.0])
    m.set_clump_spin([cid], [[1.0, 0.0, 0.0]])
    s2 = m.clump_state(cid)
    for k in range(2):
        r = m.positions[k] - s2["position"]
        rigid = np.array([0.0, 0.0, -1.0]) + np.cross([1.0, 0.0, 0.0], r)
        np.testing.assert_allclose(m.velocities[k], rigid, atol=1e-15)
        np.testing.assert_array_equal(m.spins[k], [1.0, 0.0, 0.0])
    m.set_clump_fixity(cid, translation=True, rotation=False)
    m.cycle(10)
    np.testing.assert_array_equal(m.clump_state(cid)["velocity"], [0.0, 0.0, -1.0])
    # A pebble's motion belongs to its clump.
    pebble = int(m.clump_pebbles(cid)[0])
    with pytest.raises(pavegrid.ConfigError, match=f"is a pebble of clump {cid}"):
        m.set_velocity(pebble, [0.0, 0.0, 0.0])
    with pytest.raises(pavegrid.ConfigError, match=f"is a pebble of clump {cid}"):
        m.delete_balls(pebble)
    m.delete_clumps(cid)
    assert m.clump_count == 0
    assert m.ball_count == 0


def test_add_clumps_places_many_of_one_template():
    m = pavegrid.Model()
    origins = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]]
    h = math.sqrt(0.5)
    qs = [[1.0, 0.0, 0.0, 0.0], [h, 0.0, 0.0, h], [0.0, 1.0, 0.0, 0.0]]
    ids = m.add_clumps(LYING_PAIR, 2650.0, origins, orientations=qs, group="g", diameter=D)
    assert ids.dtype == np.uint64
    assert ids.tolist() == [1, 2, 3]
    assert len(m.group_ids("g")) == 6
    mp = pavegrid.clump_template_mass(LYING_PAIR, diameter=D)
    for k, cid in enumerate(ids):
        s = m.clump_state(int(cid))
        np.testing.assert_allclose(s["orientation"], qmul(qs[k], mp["principal_axes"]), atol=1e-15)
        # The first pebble sits at origin + q · p_0.
        p0 = m.positions[2 * k]
        w, x, y, z = qs[k]
        rot = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )
        np.testing.assert_allclose(p0, np.array(origins[k]) + rot @ mp["pebbles"][0, :3], atol=1e-15)
    m.delete_clumps(ids[:2])
    assert m.clump_ids().tolist() == [3]
    assert m.ball_count == 2


def test_a_checkpoint_keeps_the_clumps_and_continues_bitwise(tmp_path):
    m = plane_model()
    m.add_clumps(LYING_PAIR, 2650.0, [[0.0, 0.0, 0.002], [0.02, 0.0, 0.004]], group="grain", diameter=D)
    m.add_balls([0.01, 0.0, 0.02], 3e-3, 2650.0, group="grain")
    m.set_contact_model("grain", "grain", "linear", effective_modulus=1e8, friction=0.5)
    m.cycle(3000)
    path = tmp_path / "clumps.h5"
    m.save(path)
    r = pavegrid.Model.load(path)
    assert r.clump_ids().tolist() == m.clump_ids().tolist()
    for cid in m.clump_ids():
        cid = int(cid)
        assert r.clump_pebbles(cid).tolist() == m.clump_pebbles(cid).tolist()
        a, b = m.clump_state(cid), r.clump_state(cid)
        for key in a:
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert r.clump_of_ball(5) is None
    m.cycle(3000)
    r.cycle(3000)
    np.testing.assert_array_equal(m.positions, r.positions)
    np.testing.assert_array_equal(m.clump_state(2)["orientation"], r.clump_state(2)["orientation"])


@pytest.mark.parametrize(
    ("kwargs", "field", "match"),
    [
        (
            {"pebbles": [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, -1.0]]},
            "pebbles[1].radius",
            r"= -1: must be finite and > 0",
        ),
        ({"pebbles": [[0.0, 0.0, 0.0]]}, "pebbles", r"shape \(1, 3\): must have shape \(n, 4\)"),
        ({"pebbles": np.zeros((0, 4))}, "pebbles", "at least one pebble"),
        ({"pebbles": [[0.0, math.nan, 0.0, 1.0]]}, "pebbles[0].centre", "finite"),
        ({"density": -1.0}, "density", r"= -1: must be finite and > 0"),
        ({"origin": [0.0, 0.0]}, "origin", r"shape \(2,\)"),
        ({"orientation": [0.0, 0.0, 0.0, 0.0]}, "orientation", "non-zero quaternion"),
        ({"orientation": [1.0, 0.0, 0.0]}, "orientation", r"shape \(4,\) or \(1, 4\)"),
        ({"velocity": [0.0, math.inf, 0.0]}, "velocity", "finite"),
        ({"group": ""}, "group", "non-empty"),
        ({"diameter": 0.0}, "diameter", r"= 0: must be finite and > 0"),
        ({"mass_method": "exact"}, "mass_method", '"auto", "cap_quadrature" or "ray_quadrature"'),
        (
            {"mass_method": "ray_quadrature", "tolerance": 0.5},
            "tolerance",
            r"= 0.5: must be in \[1e-14, 1e-2\]",
        ),
        ({"tolerance": 0.0}, "tolerance", r"= 0: must be in \[1e-14, 1e-2\]"),
    ],
)
def test_bad_clump_input_names_the_field(kwargs, field, match):
    m = pavegrid.Model()
    args = {"pebbles": LYING_PAIR, "density": 2650.0, "origin": [0.0, 0.0, 0.0]} | kwargs
    with pytest.raises(pavegrid.ConfigError, match=match) as e:
        m.add_clump(**args)
    assert e.value.field == field
    assert m.clump_count == 0
    assert m.ball_count == 0


def test_bad_clump_ids_and_arrays_are_named():
    m = pavegrid.Model()
    cid = m.add_clump(LYING_PAIR, 2650.0, [0.0, 0.0, 0.0])
    with pytest.raises(pavegrid.ConfigError, match="unknown clump id `99`"):
        m.clump_state(99)
    with pytest.raises(pavegrid.ConfigError, match="unknown clump id `99`"):
        m.set_clump_velocity([cid, 99], [1.0, 0.0, 0.0])
    # The bad id changed nothing.
    np.testing.assert_array_equal(m.clump_state(cid)["velocity"], [0.0, 0.0, 0.0])
    with pytest.raises(pavegrid.ConfigError, match="unknown clump id `7`"):
        m.delete_clumps([7])
    with pytest.raises(pavegrid.ConfigError, match="ball id"):
        m.clump_of_ball(42)
    with pytest.raises(pavegrid.ConfigError, match=r"origins.*shape \(n, 3\)"):
        m.add_clumps(LYING_PAIR, 2650.0, [[0.0, 0.0]])
    with pytest.raises(pavegrid.ConfigError, match=r"spins.*shape \(3,\) or \(2, 3\)"):
        m.add_clumps(LYING_PAIR, 2650.0, [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], spins=np.zeros((3, 3)))
    with pytest.raises(pavegrid.ConfigError, match="density_scaling"):
        pavegrid.Model(density_scaling=True, time_step=1e-6).add_clump(LYING_PAIR, 2650.0, [0.0, 0.0, 0.0])
    with pytest.raises(pavegrid.ConfigError, match=r"pebbles\[0\].radius"):
        pavegrid.clump_template_mass([[0.0, 0.0, 0.0, 0.0]])
