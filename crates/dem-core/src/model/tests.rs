//! The four-wide (AVX2) force kernel against the scalar one, through whole cycles.

use crate::contact_model::hill_kernel::{SCALAR_ONLY, four_wide};
use crate::contact_model::{HillProps, ModelProps};
use crate::generate::RandomCloud;
use crate::{Fixity, Model, SimParams};
use std::sync::atomic::Ordering;

fn model() -> Model {
    let mut m = Model::new(SimParams {
        gravity: [0.0, 0.0, -2.0e4],
        local_damping: 0.7,
        ..Default::default()
    })
    .unwrap();
    let (side, height) = (0.06, 0.2);
    m.add_cuboid_vessel([0.0; 3], [side, side, height]).unwrap();
    let cloud = RandomCloud {
        count: 700,
        radius_min: 3.0e-3,
        radius_max: 4.5e-3,
        density: 2650.0,
        lo: [0.0; 3],
        hi: [side, side, height],
        group: "grain".into(),
        seed: 5,
        max_attempts: 100_000,
    };
    let ids = m.add_balls(&cloud.generate().unwrap()).unwrap();
    // A few fixed balls.
    for &id in ids.iter().step_by(97) {
        m.set_fixity(id, Fixity::new([true, false, true], [false, true, false]))
            .unwrap();
    }
    let hill = HillProps::new(29e9, 0.15)
        .friction(0.4)
        .damping_constant(0.3)
        .suction(5e3);
    m.set_contact_model("grain", "grain", ModelProps::Hill(hill.clone()))
        .unwrap();
    m.set_contact_model("grain", "wall", ModelProps::Hill(hill.friction(0.0)))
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
    v
}

/// The four-lane hill kernel gives the scalar path's bits over a whole run: a settling
/// packing with damping, friction, fixed balls, then wet contacts.
#[test]
fn four_wide_runs_give_the_scalar_bits() {
    if !four_wide() {
        eprintln!("no AVX2 here: nothing to compare");
        return;
    }
    let run = |scalar: bool| {
        SCALAR_ONLY.store(scalar, Ordering::Relaxed);
        let mut m = model();
        m.set_threads(Some(2)).unwrap();
        m.cycle(4000).unwrap();
        let mid = bits(&m);
        m.make_wet(5e3, 1e-4).unwrap();
        m.cycle(500).unwrap();
        SCALAR_ONLY.store(false, Ordering::Relaxed);
        (mid, bits(&m), m)
    };
    let (a_mid, a_end, m) = run(true);
    let (b_mid, b_end, _) = run(false);
    let moving = m.balls().vel.iter().filter(|v| v.norm() > 1e-3).count();
    assert!(
        moving > 100,
        "only {moving} balls move: the run tests little"
    );
    let closed = m
        .contacts()
        .hill_bb
        .state
        .iter()
        .filter(|s| s.overlap > 0.0)
        .count();
    assert!(closed > 500, "only {closed} closed contacts");
    assert!(a_mid == b_mid, "dry stage differs");
    assert!(a_end == b_end, "wet stage differs");
}

/// The test-only `Spring` model (`contact_model/spring.rs`, one line in `contact_model_list!`)
/// runs through everything that lists the models: routing by the assignment table, the force pass
/// (ball-ball and ball-wall), the contact table, the time-step estimate, per-contact properties by
/// model name, strain energy and a checkpoint that restarts bitwise.
#[test]
fn a_model_added_in_one_line_runs_everywhere() {
    use crate::contact_model::SpringProps;
    use crate::{BallSpec, Wall};
    let (r, delta, k) = (0.01, 1e-4, 2.0e5);
    let mut m = Model::new(SimParams::default()).unwrap();
    let spec = |x: f64| BallSpec {
        position: [x, 0.0, r - delta],
        radius: r,
        density: 2650.0,
        group: "grain".into(),
        velocity: [0.0; 3],
        spin: [0.0; 3],
    };
    let ids = m.add_balls(&[spec(0.0), spec(2.0 * r - delta)]).unwrap();
    m.add_wall(Wall::plane("floor", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]))
        .unwrap();
    let spring = |stiffness| ModelProps::Spring(SpringProps { stiffness });
    m.set_contact_model("grain", "grain", spring(k)).unwrap();
    m.set_contact_model("grain", "wall", spring(2.0 * k))
        .unwrap();
    m.cycle(1).unwrap();

    let c = m.contacts();
    assert_eq!((c.spring_bb.len(), c.spring_bw.len()), (1, 2));
    let t = m.contact_table();
    assert_eq!(t.model, ["spring"; 3]);
    // Ball-ball: end 2 is pushed along +x by −k g (g < 0, the gap); each ball-wall contact
    // pushes the ball up by −2k g (the force on end 2, the wall, is downwards).
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1e-30);
    assert!(t.gap.iter().all(|&g| g < 0.0 && g > -delta), "{:?}", t.gap);
    assert!(close(t.force[0][0], -k * t.gap[0]), "{:?}", t.force[0]);
    for w in 1..3 {
        assert!(close(t.force[w][2], 2.0 * k * t.gap[w]), "{:?}", t.force[w]);
    }
    // The time-step estimate reads the spring's stiffness: each ball has k along x and 2k along
    // z, so the limit is √(m / 2k).
    let mass = m.balls().mass[0];
    let (limit, _) = m.stable_time_step();
    assert!(close(limit, (mass / (2.0 * k)).sqrt()), "{limit}");
    let energy: f64 = (0..3)
        .map(|c| 0.5 * k * if c == 0 { 1.0 } else { 2.0 } * t.gap[c] * t.gap[c])
        .sum();
    assert!(close(m.strain_energy(), energy), "{}", m.strain_energy());
    assert_eq!(m.set_contact_property("spring", None, "kn", k).unwrap(), 3);

    // A checkpoint keeps the spring contacts; both runs then give the same bits.
    let path = std::env::temp_dir().join(format!("pavegrid-spring-{}.h5", std::process::id()));
    m.save(&path).unwrap();
    let mut back = Model::load(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(back.contacts().spring_bw.len(), 2);
    m.cycle(50).unwrap();
    back.cycle(50).unwrap();
    assert_eq!(bits(&m), bits(&back));
    assert!(
        m.balls().pos[1][0] > 2.0 * r - delta,
        "the pair did not push apart"
    );
    let _ = ids;
}

/// Removing a wall takes its contacts and servo with it; the other walls keep their order,
/// their loads and (where it followed the removed wall) their area as it was.
#[test]
fn removing_a_wall_keeps_the_others_and_their_areas() {
    let mut m = model();
    m.set_contact_model(
        "grain",
        "wall",
        ModelProps::Hill(HillProps::new(29e9, 0.15)),
    )
    .unwrap();
    m.cycle(2000).unwrap();
    m.set_servo(crate::Servo::new("z_hi", 1e3)).unwrap();
    let names: Vec<String> = m.walls().iter().map(|w| w.name.clone()).collect();
    let areas: Vec<f64> = (0..6).map(|k| m.wall_area(k)).collect();
    let floor = m.wall_force(4);
    let w = m.remove_wall("z_hi").unwrap();
    assert_eq!(w.name, "z_hi");
    assert!(m.servos().is_empty());
    let left: Vec<String> = m.walls().iter().map(|w| w.name.clone()).collect();
    assert_eq!(left, names[..5].to_vec());
    for k in 0..5 {
        assert_eq!(m.wall_area(k), areas[k], "{}", names[k]);
    }
    // The floor's contacts are the same ones: its load after priming is unchanged.
    m.prepare().unwrap();
    assert_eq!(m.wall_force(4), floor);
    m.cycle(500).unwrap();
    assert!(m.remove_wall("z_hi").is_err());
    // Moving a side wall changes no area now that the lid is gone (its area was fixed).
    m.set_wall_velocity("x_hi", [-0.01, 0.0, 0.0], 0.0).unwrap();
    m.cycle(100).unwrap();
    assert_eq!(m.wall_area(1), areas[1]);
    assert!(m.wall_area(4) < areas[4]);
}

/// The time-step estimate's ways (a kept table of rows or each row evaluated where a ball sums
/// it; every ball's sums kept or each chunk's limit taken straight away) give the same limit,
/// bit for bit, and the same ball; only the estimate that runs every cycle keeps the table.
#[test]
fn every_way_of_the_time_step_estimate_gives_the_same_bits() {
    use crate::TimeStep;
    let mut m = model();
    m.cycle(2000).unwrap();
    assert!(m.contacts().len() > 1000);
    let mut est = |auto: bool, sums: bool| {
        m.params.time_step = if auto {
            TimeStep::AUTO
        } else {
            TimeStep::Fixed(1e-9)
        };
        let ((limit, who), s) = m.estimate(sums);
        assert_eq!(s.is_some(), sums);
        assert_eq!(m.stiff_rows.is_empty(), !auto);
        (limit.to_bits(), who)
    };
    let want = est(true, true);
    assert!(want.1 != usize::MAX);
    for (auto, sums) in [(true, false), (false, true), (false, false)] {
        assert_eq!(est(auto, sums), want, "auto {auto}, sums {sums}");
    }
}

/// Applied loads and inertial masses are stored only once set: a model without them runs the
/// bits of one with explicit zero loads, a checkpoint writes the columns in full (the format is
/// unchanged) and reads default ones back as empty, and set loads restart bitwise.
#[test]
fn default_ball_columns_stay_empty_and_checkpoint_in_full() {
    let mut a = model();
    let mut b = model();
    let id = a.ball_ids()[3];
    b.set_applied_load(id, [0.0; 3], [0.0; 3]).unwrap();
    assert!(a.balls().applied_force.is_empty() && a.balls().inertial_mass.is_empty());
    assert_eq!(b.balls().applied_moment.len(), b.ball_count());
    a.cycle(300).unwrap();
    b.cycle(300).unwrap();
    assert_eq!(bits(&a), bits(&b));
    let path = std::env::temp_dir().join(format!("pavegrid-cols-{}.h5", std::process::id()));
    a.save(&path).unwrap();
    let f = hdf5::File::open(&path).unwrap();
    let rows = |name: &str| f.dataset(name).unwrap().shape()[0];
    assert_eq!(rows("balls/applied_force"), a.ball_count());
    assert_eq!(rows("balls/inertial_mass"), a.ball_count());
    drop(f);
    let back = Model::load(&path).unwrap();
    assert!(back.balls().applied_force.is_empty() && back.balls().inertial_mass.is_empty());
    a.set_applied_load(id, [0.0, 0.0, -1e-3], [1e-6, 0.0, 0.0])
        .unwrap();
    a.save(&path).unwrap();
    let mut back = Model::load(&path).unwrap();
    std::fs::remove_file(&path).ok();
    assert_eq!(back.balls().applied_force, a.balls().applied_force);
    a.cycle(100).unwrap();
    back.cycle(100).unwrap();
    assert_eq!(bits(&a), bits(&back));
}
