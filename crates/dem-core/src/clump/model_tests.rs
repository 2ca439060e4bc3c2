//! Clumps in a model: resting on a plane, spinning free, in a packing (determinism, restart,
//! no contact inside a clump), editing rules.

use super::{ClumpTemplate, MassMethod, Pebble};
use crate::contact_model::{HillProps, LinearProps, ModelProps};
use crate::model::ClumpSpec;
use crate::wall::Wall;
use crate::{BallSpec, Fixity, Model, SimParams};
use std::sync::Arc;

/// Two unequal overlapping pebbles whose lowest points lie in one plane (z = 0 in template axes),
/// scaled to a 10 mm volume-equivalent diameter.
fn lying_pair() -> Arc<ClumpTemplate> {
    let t = ClumpTemplate::new(
        vec![
            Pebble::new([-0.5, 0.0, 1.0], 1.0),
            Pebble::new([0.7, 0.0, 0.6], 0.6),
        ],
        MassMethod::Auto,
    )
    .unwrap();
    let s = 10e-3 / t.equivalent_diameter();
    Arc::new(t.scaled(s).unwrap())
}

fn three() -> Arc<ClumpTemplate> {
    let t = ClumpTemplate::new(
        vec![
            Pebble::new([0.0, 0.0, 0.0], 1.0),
            Pebble::new([1.1, 0.2, 0.0], 0.8),
            Pebble::new([0.3, 0.9, 0.5], 0.7),
        ],
        MassMethod::Auto,
    )
    .unwrap();
    Arc::new(t.scaled_to_diameter(8e-3).unwrap())
}

/// Issue 11: "a two-pebble clump resting on a plane gives the reaction = weight and the analytic
/// pebble forces". The clump starts with both pebbles touching the floor and settles under
/// gravity with local damping. The normal forces are vertical through the pebble centres, so the
/// statics are the lever rule about the union's centre of mass: F₁ = W (x₂ − x_c)/(x₂ − x₁),
/// F₂ = W − F₁, with the positions at the end (the overlaps tilt the clump by ~1e-5 rad).
/// Tolerance 1e-9 × W: the damped oscillation decays far below it in 40,000 cycles.
#[test]
fn a_two_pebble_clump_rests_on_a_plane_with_the_lever_rule_forces() {
    let mut m = Model::new(SimParams {
        gravity: [0.0, 0.0, -9.81],
        local_damping: 0.7,
        ..Default::default()
    })
    .unwrap();
    m.add_wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0]))
        .unwrap();
    m.set_contact_model(
        "grain",
        "wall",
        ModelProps::Linear(LinearProps::new(1e8, 1.5).friction(0.5)),
    )
    .unwrap();
    let t = lying_pair();
    let id = m
        .add_clump(&ClumpSpec::new(t.clone(), 2650.0, [0.0; 3]).group("grain"))
        .unwrap();
    let pebbles = m.clump_pebbles(id).unwrap().to_vec();
    assert_eq!(pebbles.len(), 2);
    // The pebbles' lowest points start on the floor.
    for &p in &pebbles {
        let i = m.index_of(p).unwrap();
        let b = m.balls();
        assert!((b.pos[i].z - b.radius[i]).abs() < 1e-15, "{}", b.pos[i].z);
    }
    m.cycle(40_000).unwrap();
    let c = m.clump(id).unwrap();
    let w = c.mass() * 9.81;
    assert!((c.mass() - 2650.0 * t.mass_properties().volume).abs() < 1e-12 * c.mass());
    // Reaction = weight.
    let r = m.wall_force(0);
    assert!(
        (r.z.abs() - w).abs() < 1e-9 * w,
        "reaction {r:?} vs weight {w}"
    );
    assert!(r.x.abs() + r.y.abs() < 1e-9 * w, "{r:?}");
    // Pebble forces: the lever rule.
    let (i1, i2) = (
        m.index_of(pebbles[0]).unwrap(),
        m.index_of(pebbles[1]).unwrap(),
    );
    let b = m.balls();
    let (x1, x2, xc) = (b.pos[i1].x, b.pos[i2].x, c.position().x);
    let f1 = w * (x2 - xc) / (x2 - x1);
    let f2 = w - f1;
    assert!(
        (b.force[i1].z - f1).abs() < 1e-9 * w,
        "{} vs {f1}",
        b.force[i1].z
    );
    assert!(
        (b.force[i2].z - f2).abs() < 1e-9 * w,
        "{} vs {f2}",
        b.force[i2].z
    );
    // Not a trivial split: the unequal pebbles carry different shares.
    assert!((f1 - f2).abs() > 0.1 * w, "{f1} {f2}");
    // At rest: no spin, no drift, and the clump counts as one balanced body.
    assert!(
        c.velocity().norm() < 1e-9 && c.spin().norm() < 1e-6,
        "{c:?}"
    );
    let ratio = m.unbalanced_ratio();
    assert!(ratio < 1e-8, "unbalanced ratio {ratio}");
}

/// A clump spinning free inside a model (no gravity, no contact): the model's clump pass keeps
/// the angular momentum to the bit and the energy to round-off, and carries the pebbles rigidly.
#[test]
fn a_free_clump_in_a_model_keeps_its_angular_momentum_and_shape() {
    let mut m = Model::new(SimParams {
        time_step: crate::TimeStep::Fixed(1e-5),
        ..Default::default()
    })
    .unwrap();
    let mut spec = ClumpSpec::new(three(), 2650.0, [0.1, 0.2, 0.3]);
    spec.spin = [30.0, -70.0, 100.0];
    spec.velocity = [0.5, 0.0, -0.2];
    let id = m.add_clump(&spec).unwrap();
    let l0 = m.clump(id).unwrap().angular_momentum();
    let e0 = m.kinetic_energy();
    let peb: Vec<usize> = m
        .clump_pebbles(id)
        .unwrap()
        .iter()
        .map(|&p| m.index_of(p).unwrap())
        .collect();
    let dist = |m: &Model| {
        let b = m.balls();
        [
            (b.pos[peb[0]] - b.pos[peb[1]]).norm(),
            (b.pos[peb[1]] - b.pos[peb[2]]).norm(),
            (b.pos[peb[0]] - b.pos[peb[2]]).norm(),
        ]
    };
    let d0 = dist(&m);
    let p0 = m.clump(id).unwrap().position();
    m.cycle(10_000).unwrap();
    let c = m.clump(id).unwrap();
    assert_eq!(c.angular_momentum(), l0);
    let e = m.kinetic_energy();
    assert!((e - e0).abs() < 1e-11 * e0, "{e} vs {e0}");
    for (a, b) in dist(&m).iter().zip(d0) {
        assert!((a - b).abs() < 1e-14, "{a} vs {b}");
    }
    // A measurement sphere holding the whole clump counts its union's volume once.
    let v = c.mass() / 2650.0;
    let r = 0.05;
    let got = m
        .measure(crate::math::arr(&c.position()), r)
        .unwrap()
        .porosity;
    let want = 1.0 - v / (4.0 / 3.0 * std::f64::consts::PI * r * r * r);
    assert!((got - want).abs() < 1e-14, "{got} vs {want}");
    let moved = c.position() - p0;
    assert!((moved - nalgebra::Vector3::new(0.5, 0.0, -0.2) * 0.1).norm() < 1e-12);
    // The pebbles' velocities are the rigid-body field v + ω × (x_k − x).
    let b = m.balls();
    for &i in &peb {
        let want = c.velocity() + c.spin().cross(&(b.pos[i] - c.position()));
        assert!(
            (b.vel[i] - want).norm() < 1e-12,
            "{:?} vs {want:?}",
            b.vel[i]
        );
        assert_eq!(b.spin[i], c.spin());
    }
}

/// A settling packing in a box: clumps of two and three pebbles among single balls, hill with
/// friction, automatic time step.
fn packing() -> Model {
    let mut m = Model::new(SimParams {
        gravity: [0.0, 0.0, -9.81],
        local_damping: 0.7,
        ..Default::default()
    })
    .unwrap();
    m.add_cuboid_vessel([0.0; 3], [0.05, 0.05, 0.12]).unwrap();
    let (two, three) = (lying_pair(), three());
    let mut specs = Vec::new();
    let mut balls = Vec::new();
    let mut k = 0;
    for iz in 0..5 {
        for iy in 0..4 {
            for ix in 0..4 {
                let o = [
                    6e-3 + 12e-3 * ix as f64,
                    6e-3 + 12e-3 * iy as f64,
                    8e-3 + 14e-3 * iz as f64,
                ];
                k += 1;
                match k % 3 {
                    0 => balls.push(BallSpec::new(o, 4e-3, 2650.0).group("grain")),
                    1 => specs.push(
                        ClumpSpec::new(two.clone(), 2650.0, [o[0], o[1], o[2] - 4e-3])
                            .group("grain")
                            .orientation([0.9, 0.1 * k as f64 % 0.3, 0.2, -0.1]),
                    ),
                    _ => specs.push(
                        ClumpSpec::new(three.clone(), 2650.0, [o[0] - 2e-3, o[1] - 2e-3, o[2]])
                            .group("grain")
                            .orientation([0.5, -0.3, 0.7, 0.1 * (k % 5) as f64]),
                    ),
                }
            }
        }
    }
    m.add_clumps(&specs).unwrap();
    m.add_balls(&balls).unwrap();
    let hill = HillProps::new(29e9, 0.15)
        .friction(0.4)
        .damping_constant(0.3);
    m.set_contact_model("grain", "grain", ModelProps::Hill(hill.clone()))
        .unwrap();
    m.set_contact_model("grain", "wall", ModelProps::Hill(hill))
        .unwrap();
    m
}

fn bits(m: &Model) -> Vec<u64> {
    let b = m.balls();
    let mut v = Vec::new();
    for i in 0..b.len() {
        for x in [&b.pos[i], &b.vel[i], &b.spin[i], &b.force[i], &b.moment[i]] {
            v.extend(x.iter().map(|c| c.to_bits()));
        }
    }
    for c in m.clumps() {
        let q = c.orientation().into_inner().coords;
        for x in [c.position(), c.velocity(), c.spin(), c.angular_momentum()] {
            v.extend(x.iter().map(|c| c.to_bits()));
        }
        v.extend(q.iter().map(|c| c.to_bits()));
    }
    v
}

/// Issue 11: "bitwise determinism at 1, 2 and 8 threads and across restart"; and "pebble-pebble
/// contacts of the same clump never formed".
#[test]
fn a_clump_packing_is_bitwise_the_same_on_any_thread_count_and_across_a_restart() {
    let run = |threads: usize, cycles: u64| {
        let mut m = packing();
        m.set_threads(Some(threads)).unwrap();
        m.cycle(cycles).unwrap();
        m
    };
    let one = run(1, 3000);
    assert!(one.kinetic_energy() > 0.0);
    // The clumps fell, touch each other and the floor.
    let b = one.balls();
    let low = (0..b.len())
        .map(|i| b.pos[i].z)
        .fold(f64::INFINITY, f64::min);
    assert!(low < 6e-3, "lowest centre {low}");
    let (mut contacts, mut between_clumps) = (0, 0);
    crate::for_each_contact_array_ref!(one.contacts(), |a, bb, L| {
        if bb {
            for &(i, j) in &a.keys {
                let (ci, cj) = (b.clump[i as usize], b.clump[j as usize]);
                assert!(
                    ci == crate::body::NO_CLUMP || ci != cj,
                    "contact inside clump {ci}"
                );
                contacts += 1;
                if ci != crate::body::NO_CLUMP && cj != crate::body::NO_CLUMP {
                    between_clumps += 1;
                }
            }
        }
    });
    assert!(
        contacts > 20 && between_clumps > 5,
        "{contacts} ball-ball contacts, {between_clumps} between clumps"
    );
    let reference = bits(&one);
    for t in [2, 8] {
        assert!(bits(&run(t, 3000)) == reference, "{t} threads differ");
    }
    // Restart: 1500 cycles, checkpoint, load, 1500 more.
    let dir = std::env::temp_dir().join(format!("pavegrid-clump-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("half.h5");
    let m = run(2, 1500);
    m.save(&path).unwrap();
    let mut r = Model::load(&path).unwrap();
    assert_eq!(r.clump_ids(), m.clump_ids());
    r.cycle(1500).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert!(bits(&r) == reference, "the restart differs");
}

/// The automatic step sees a clump's mass against its pebbles' summed stiffness, and names the
/// clump's first pebble.
#[test]
fn the_time_step_counts_a_clump_against_its_pebbles_summed_stiffness() {
    let mut m = Model::new(SimParams {
        gravity: [0.0, 0.0, -9.81],
        ..Default::default()
    })
    .unwrap();
    m.add_wall(Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0]))
        .unwrap();
    m.set_contact_model(
        "ball",
        "wall",
        ModelProps::Linear(LinearProps::new(1e8, 1.0)),
    )
    .unwrap();
    // Sunk 1 µm so both pebbles touch.
    let id = m
        .add_clump(&ClumpSpec::new(lying_pair(), 2650.0, [0.0, 0.0, -1e-6]))
        .unwrap();
    m.prepare().unwrap();
    m.cycle(1).unwrap();
    let (limit, who) = m.stable_time_step();
    let c = m.clump(id).unwrap();
    let b = m.balls();
    // k_n = π r E* for each pebble against the wall (deformability method: A = π r², L = r).
    let kn: f64 = b
        .radius
        .iter()
        .map(|r| std::f64::consts::PI * r * 1e8)
        .sum();
    let translational = (c.mass() / kn).sqrt();
    assert!(
        limit <= translational * (1.0 + 1e-12),
        "{limit} vs {translational}"
    );
    assert!(limit > 0.0);
    assert_eq!(who, m.clump_pebbles(id).unwrap()[0]);
}

#[test]
fn a_pebble_is_edited_through_its_clump() {
    let mut m = Model::new(SimParams::default()).unwrap();
    let free = m
        .add_ball(&BallSpec::new([0.1, 0.0, 0.0], 1e-3, 2650.0))
        .unwrap();
    let id = m
        .add_clump(&ClumpSpec::new(three(), 2650.0, [0.0; 3]))
        .unwrap();
    let p = m.clump_pebbles(id).unwrap()[1];
    assert_eq!(m.clump_of_ball(p).unwrap(), Some(id));
    assert_eq!(m.clump_of_ball(free).unwrap(), None);
    for e in [
        m.set_velocity(p, [1.0; 3]).unwrap_err(),
        m.set_spin(p, [1.0; 3]).unwrap_err(),
        m.set_position(p, [1.0; 3]).unwrap_err(),
        m.set_radius(p, 1e-3).unwrap_err(),
        m.set_fixity(p, Fixity::ALL).unwrap_err(),
        m.delete_balls(&[p]).unwrap_err(),
    ] {
        let s = e.to_string();
        assert!(s.contains("pebble of clump 1"), "{s}");
    }
    // The clump's own setters carry the pebbles.
    m.set_clump_velocity(id, [0.0, 0.0, 2.0]).unwrap();
    let i = m.index_of(p).unwrap();
    assert_eq!(m.balls().vel[i].z, 2.0);
    m.set_group_fixity("ball", Fixity::TRANSLATION).unwrap();
    assert_eq!(m.clump(id).unwrap().fixity(), Fixity::TRANSLATION);
    // Density scaling is refused with clumps.
    let e = m
        .set_params(SimParams {
            density_scaling: true,
            time_step: crate::TimeStep::Fixed(1e-6),
            ..Default::default()
        })
        .unwrap_err();
    assert!(e.to_string().contains("density_scaling"), "{e}");
    // A bad orientation names the field, and nothing is added.
    let before = m.ball_count();
    let e = m
        .add_clumps(&[
            ClumpSpec::new(three(), 2650.0, [0.0; 3]),
            ClumpSpec::new(three(), 2650.0, [0.0; 3]).orientation([0.0; 4]),
        ])
        .unwrap_err();
    assert!(e.to_string().contains("clumps[1].orientation"), "{e}");
    let e = m
        .add_clump(&ClumpSpec::new(three(), -1.0, [0.0; 3]))
        .unwrap_err();
    assert!(e.to_string().contains("clumps[0].density"), "{e}");
    assert_eq!(m.ball_count(), before);
    // Deleting the clump deletes its pebbles.
    m.delete_clumps(&[id]).unwrap();
    assert_eq!(m.clump_count(), 0);
    assert_eq!(m.ball_ids(), &[free]);
    assert!(m.clump(id).is_err());
}
