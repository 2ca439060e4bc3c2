//! Determinism contract (issue: "a 5,000-ball dense packing with hill contacts, friction and
//! walls, 10,000 cycles: bitwise-identical state at 1, 2 and 8 threads; checkpoint at cycle
//! 5,000 and restart to 10,000 equals the uninterrupted run bitwise").
//!
//! Why it holds: each contact writes only its own output slot; every ball sums its contacts in a
//! fixed order through a CSR list; every global sum uses fixed chunks; min/max reductions are
//! exact. So the thread count never changes an operation's operands or order.

use dem_core::contact_model::{HillProps, ModelProps};
use dem_core::generate::RandomCloud;
use dem_core::{Model, SimParams};

fn packing() -> Model {
    let mut m = Model::new(SimParams {
        gravity: [0.0, 0.0, -50.0 * 9.81],
        local_damping: 0.1,
        ..Default::default()
    })
    .unwrap();
    // 5,000 balls at a solid fraction of about 0.27, falling together under 50 g.
    let (side, height) = (0.13, 0.36);
    m.add_cuboid_vessel([0.0; 3], [side, side, height]).unwrap();
    let cloud = RandomCloud {
        count: 5000,
        radius_min: 3.5e-3,
        radius_max: 5.0e-3,
        density: 2650.0,
        lo: [0.0; 3],
        hi: [side, side, height],
        group: "grain".into(),
        seed: 7,
        max_attempts: 100_000,
    };
    m.add_balls(&cloud.generate().unwrap()).unwrap();
    let hill = HillProps::new(29e9, 0.15)
        .friction(0.4)
        .damping_constant(0.2);
    m.set_contact_model("grain", "grain", ModelProps::Hill(hill.clone()))
        .unwrap();
    m.set_contact_model("grain", "wall", ModelProps::Hill(hill.friction(0.0)))
        .unwrap();
    m
}

/// Everything that evolves, as bits.
fn fingerprint(m: &Model) -> Vec<u64> {
    let b = m.balls();
    let mut v: Vec<u64> = Vec::new();
    for i in 0..b.len() {
        v.push(b.id[i]);
        for x in [&b.pos[i], &b.vel[i], &b.spin[i], &b.force[i], &b.moment[i]] {
            v.extend(x.iter().map(|c| c.to_bits()));
        }
    }
    let t = m.contact_table();
    for k in 0..t.model.len() {
        v.push(t.ball1[k]);
        v.push(t.ball2[k].unwrap_or(u64::MAX));
        v.extend(t.force[k].iter().map(|c| c.to_bits()));
    }
    v.push(m.time().to_bits());
    v.push(m.time_step().to_bits());
    v
}

#[test]
fn bitwise_identical_across_threads_and_restart() {
    let run = |threads: usize, cycles: u64| {
        let mut m = packing();
        m.set_threads(Some(threads)).unwrap();
        m.cycle(cycles).unwrap();
        m
    };
    let one = run(1, 10_000);
    let f1 = fingerprint(&one);
    // The packing must actually be busy: many active contacts.
    let active = one.contact_table().active.iter().filter(|&&a| a).count();
    assert!(
        active > 5000,
        "only {active} active contacts: not a dense packing"
    );
    for threads in [2, 8] {
        let f = fingerprint(&run(threads, 10_000));
        assert!(f == f1, "state differs at {threads} threads");
    }
    // Checkpoint at 5,000, restart, continue to 10,000 (on 2 threads).
    let half = run(1, 5_000);
    let dir = std::env::temp_dir().join(format!("pavegrid-determinism-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("half.h5");
    half.save(&path).unwrap();
    let mut restarted = Model::load(&path).unwrap();
    restarted.set_threads(Some(2)).unwrap();
    restarted.cycle(5_000).unwrap();
    assert_eq!(restarted.cycle_count(), 10_000);
    assert!(
        fingerprint(&restarted) == f1,
        "restart differs from the uninterrupted run"
    );
    std::fs::remove_dir_all(&dir).ok();
}
