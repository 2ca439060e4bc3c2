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
