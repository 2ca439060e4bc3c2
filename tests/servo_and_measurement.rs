//! Servo walls, density scaling, the measured stress tensor and the energy balance.

use dem_core::contact_model::{HillProps, LinearProps, ModelProps};
use dem_core::generate::RandomCloud;
use dem_core::{BallSpec, Fixity, Model, Servo, SimParams, TimeStep};
use pavegrid_suite::rel;

fn cloud_in_box(
    params: SimParams,
    count: usize,
    side: f64,
    seed: u64,
    wall_friction: f64,
) -> Model {
    let mut m = Model::new(params).unwrap();
    m.add_cuboid_vessel([0.0; 3], [side; 3]).unwrap();
    let c = RandomCloud {
        count,
        radius_min: 4e-3,
        radius_max: 5e-3,
        density: 2650.0,
        lo: [0.0; 3],
        hi: [side; 3],
        group: "grain".into(),
        seed,
        max_attempts: 100_000,
    };
    m.add_balls(&c.generate().unwrap()).unwrap();
    m.set_contact_model(
        "grain",
        "grain",
        ModelProps::Linear(LinearProps::new(100e6, 1.5).friction(0.3)),
    )
    .unwrap();
    m.set_contact_model(
        "grain",
        "wall",
        ModelProps::Linear(LinearProps::new(100e6, 1.5).friction(wall_friction)),
    )
    .unwrap();
    m
}

/// Six servo-controlled walls compress a loose cloud to an isotropic 100 kPa: every wall's stress
/// ends within 1 % of the target. At that equilibrium the Love-Weber sum over the whole box
/// (ball-ball contacts with their branch vectors, ball-wall contacts with the ball-centre-to-
/// contact vector) equals the wall stress (1 %), and a measurement sphere enclosing the box
/// reports exactly the ball-ball part of that sum.
#[test]
fn servo_walls_reach_the_target_and_the_stress_balances() {
    let side = 0.1;
    let mut m = cloud_in_box(SimParams::default(), 600, side, 2, 0.0);
    let target = 100e3;
    for w in ["x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"] {
        m.set_servo(Servo {
            max_velocity: 0.5,
            ..Servo::new(w, target)
        })
        .unwrap();
    }
    let mut done = false;
    for _ in 0..200 {
        m.cycle(500).unwrap();
        let ok = (0..6).all(|w| (m.wall_stress(w) - target).abs() < 0.01 * target);
        if ok && m.unbalanced_ratio() < 1e-4 {
            done = true;
            break;
        }
    }
    let stresses: Vec<f64> = (0..6).map(|w| m.wall_stress(w)).collect();
    assert!(
        done,
        "wall stresses {stresses:?}, unbalanced ratio {}",
        m.unbalanced_ratio()
    );
    let plane = |name: &str, axis: usize| match &m.walls()[m.wall_index(name).unwrap()].shape {
        dem_core::WallShape::Plane { point, .. } => point[axis],
        _ => unreachable!(),
    };
    let size: Vec<f64> = ["x", "y", "z"]
        .iter()
        .enumerate()
        .map(|(k, a)| plane(&format!("{a}_hi"), k) - plane(&format!("{a}_lo"), k))
        .collect();
    assert!(
        size.iter().all(|&s| s < side),
        "the walls moved in: {size:?}"
    );
    let vol = size[0] * size[1] * size[2];
    // Love-Weber over the box.
    let t = m.contact_table();
    let b = m.balls();
    let (mut all, mut bb) = ([0.0f64; 3], [0.0f64; 3]);
    for c in 0..t.model.len() {
        if !t.active[c] {
            continue;
        }
        let i = m.index_of(t.ball1[c]).unwrap();
        let l = match t.ball2[c] {
            Some(j) => b.pos[m.index_of(j).unwrap()] - b.pos[i],
            None => dem_core::math::v3(t.normal[c]) * (b.radius[i] + 0.5 * t.gap[c]),
        };
        for a in 0..3 {
            all[a] -= t.force[c][a] * l[a];
            if t.ball2[c].is_some() {
                bb[a] -= t.force[c][a] * l[a];
            }
        }
    }
    for (a, s) in all.iter().enumerate() {
        assert!(
            rel(-s / vol, target) < 0.01,
            "Love-Weber σ_{a}{a} = {} vs {target}",
            -s / vol
        );
    }
    let c = [0.5 * side; 3];
    let big = 2.0 * side;
    let meas = m.measure(c, big).unwrap();
    let v_sphere = 4.0 / 3.0 * std::f64::consts::PI * big.powi(3);
    for (a, s) in bb.iter().enumerate() {
        assert!(rel(meas.stress[a][a] * v_sphere, *s) < 1e-9);
    }
    // A sphere in the middle sees a dense packing.
    let inner = m
        .measure(
            [
                plane("x_lo", 0) + 0.5 * size[0],
                plane("y_lo", 1) + 0.5 * size[1],
                plane("z_lo", 2) + 0.5 * size[2],
            ],
            0.3 * size[0],
        )
        .unwrap();
    assert!(
        inner.porosity > 0.3 && inner.porosity < 0.5,
        "porosity {}",
        inner.porosity
    );
    assert!(
        inner.coordination > 3.0,
        "coordination {}",
        inner.coordination
    );
    assert!(
        inner.stress[0][0] < 0.0 && inner.stress[1][1] < 0.0 && inner.stress[2][2] < 0.0,
        "compressive"
    );
}

/// Density scaling: a column of five balls on a floor, linear contacts, run at a fixed step
/// 20 × its real stable limit (inertial masses scaled), comes to the static solution: each
/// contact compressed by the weight above it over k_n (k_n = πr²E*/(2r) between balls, πrE*
/// against the floor), the floor carrying the whole weight.
#[test]
fn density_scaling_allows_a_large_step_at_equilibrium() {
    let (r, e) = (5e-3, 100e6);
    let mut m = Model::new(SimParams {
        gravity: [0.0, 0.0, -9.81],
        time_step: TimeStep::Fixed(1e-6),
        ..Default::default()
    })
    .unwrap();
    m.add_wall(dem_core::Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0]))
        .unwrap();
    let ids: Vec<u64> = (0..5)
        .map(|k| {
            m.add_ball(&BallSpec::new([0.0, 0.0, r + 2.0 * r * k as f64], r, 2650.0).group("g"))
                .unwrap()
        })
        .collect();
    m.set_contact_model(
        "g",
        "g",
        ModelProps::Linear(LinearProps::new(e, 1.0).friction(0.5)),
    )
    .unwrap();
    m.set_contact_model(
        "g",
        "wall",
        ModelProps::Linear(LinearProps::new(e, 1.0).friction(0.5)),
    )
    .unwrap();
    m.cycle(1).unwrap();
    let (limit, _) = m.stable_time_step();
    m.set_params(SimParams {
        gravity: [0.0, 0.0, -9.81],
        time_step: TimeStep::Fixed(20.0 * limit),
        density_scaling: true,
        ..Default::default()
    })
    .unwrap();
    m.cycle(3000).unwrap();
    let mass = m.balls().mass[0];
    let w = mass * 9.81;
    let kn_bb = std::f64::consts::PI * r * r * e / (2.0 * r);
    let kn_w = std::f64::consts::PI * r * e;
    let z = |id: u64| m.balls().pos[m.index_of(id).unwrap()].z;
    assert!(
        rel(r - z(ids[0]), 5.0 * w / kn_w) < 1e-6,
        "floor overlap {}",
        r - z(ids[0])
    );
    for k in 1..5 {
        let overlap = 2.0 * r - (z(ids[k]) - z(ids[k - 1]));
        assert!(
            rel(overlap, (5 - k) as f64 * w / kn_bb) < 1e-6,
            "contact {k}: overlap {overlap}"
        );
    }
    assert!(rel(-m.wall_force(0).z, 5.0 * w) < 1e-9);
    assert!(
        m.balls().inertial_mass[0] > 100.0 * mass,
        "masses were scaled"
    );
}

/// With damping and friction, the energy balance holds: kinetic + strain + dissipated − work
/// stays at its initial value, relative to the energy that flowed, within 1e-2. The collisions
/// must be resolved in time for that (safety factor 0.1: the PFC step, 0.8 √(m/k), resolves an
/// impact in a handful of steps and its integration error is several per cent per impact).
#[test]
fn energy_balance_with_dissipation() {
    let side = 0.06;
    let mut m = cloud_in_box(
        SimParams {
            gravity: [0.0, 0.0, -9.81],
            local_damping: 0.2,
            energy_tracking: true,
            safety_factor: 0.1,
            ..Default::default()
        },
        150,
        side,
        5,
        0.3,
    );
    m.set_contact_model(
        "grain",
        "grain",
        ModelProps::Hill(
            HillProps::new(29e9, 0.15)
                .friction(0.3)
                .damping_constant(0.2),
        ),
    )
    .unwrap();
    let b0 = m.energies().balance;
    m.cycle(100_000).unwrap();
    let e = m.energies();
    let flowed = e.accumulated.body_work.abs();
    assert!(flowed > 0.0);
    assert!(
        e.accumulated.local_damping > 0.0
            && e.accumulated.dashpot > 0.0
            && e.accumulated.slip > 0.0,
        "{e:?}"
    );
    assert!(
        ((e.balance - b0) / flowed).abs() < 1e-2,
        "balance {} -> {} (work {flowed})",
        b0,
        e.balance
    );
}

/// The stress of two touching balls in a measurement sphere: σ = −(1/V) F ⊗ L, exactly.
#[test]
fn measured_stress_of_one_contact() {
    let r = 5e-3;
    let mut m = Model::new(SimParams {
        time_step: TimeStep::Fixed(1e-6),
        ..Default::default()
    })
    .unwrap();
    let a = m
        .add_ball(&BallSpec::new([0.0, 0.0, 0.0], r, 2650.0).group("g"))
        .unwrap();
    let b = m
        .add_ball(&BallSpec::new([0.0, 0.0, 2.0 * r - 1e-5], r, 2650.0).group("g"))
        .unwrap();
    m.set_contact_model("g", "g", ModelProps::Linear(LinearProps::new(29e9, 1.0)))
        .unwrap();
    m.set_fixity(a, Fixity::ALL).unwrap();
    m.set_fixity(b, Fixity::ALL).unwrap();
    m.cycle(1).unwrap();
    let radius = 0.02;
    let meas = m.measure([0.0, 0.0, r], radius).unwrap();
    let kn = std::f64::consts::PI * r * r * 29e9 / (2.0 * r);
    let f = kn * 1e-5;
    let vol = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
    assert!(
        rel(meas.stress[2][2], -f * (2.0 * r - 1e-5) / vol) < 1e-9,
        "σ_zz {}",
        meas.stress[2][2]
    );
    assert_eq!(meas.stress[0][0], 0.0);
    assert_eq!(meas.contacts, 1);
    assert_eq!(meas.coordination, 1.0);
}
