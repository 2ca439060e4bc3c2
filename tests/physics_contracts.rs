//! Physics contracts (issue: "momentum conserved in a wall-free cloud; without damping and
//! friction, total energy drifts < 1e-4 over 1e4 cycles of a dense packing; a Hertz impact's peak
//! force, peak overlap and contact duration match the closed-form Hertz solution within 1 %;
//! measured porosity of a regular packing matches its exact value").

use dem_core::contact_model::{HillProps, LinearProps, ModelProps};
use dem_core::generate::{RandomCloud, cubic_lattice};
use dem_core::measure::sphere_intersection_volume;
use dem_core::{BallSpec, Model, SimParams, TimeStep};
use pavegrid_suite::rel;

fn momentum(m: &Model) -> [f64; 3] {
    let b = m.balls();
    let mut p = [0.0; 3];
    for i in 0..b.len() {
        for (k, pk) in p.iter_mut().enumerate() {
            *pk += b.mass[i] * b.vel[i][k];
        }
    }
    p
}

/// A cloud of balls with random velocities, no walls, no gravity, no local damping, hill
/// contacts with friction and dashpots: total momentum stays what it was (to rounding).
#[test]
fn momentum_conserved_in_a_wall_free_cloud() {
    let mut m = Model::new(SimParams {
        local_damping: 0.0,
        ..Default::default()
    })
    .unwrap();
    let cloud = RandomCloud {
        count: 400,
        radius_min: 4e-3,
        radius_max: 6e-3,
        density: 2650.0,
        lo: [0.0; 3],
        hi: [0.12; 3],
        group: "grain".into(),
        seed: 3,
        max_attempts: 10_000,
    };
    let mut balls = cloud.generate().unwrap();
    let mut rng = dem_core::rng::Rng::new(11);
    for b in balls.iter_mut() {
        b.velocity = [
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        ];
        b.spin = [
            rng.uniform(-50.0, 50.0),
            rng.uniform(-50.0, 50.0),
            rng.uniform(-50.0, 50.0),
        ];
    }
    m.add_balls(&balls).unwrap();
    m.set_contact_model(
        "grain",
        "grain",
        ModelProps::Hill(
            HillProps::new(29e9, 0.15)
                .friction(0.4)
                .damping_constant(0.3),
        ),
    )
    .unwrap();
    let p0 = momentum(&m);
    let scale: f64 = m.balls().mass.iter().sum::<f64>(); // × 1 m/s
    m.cycle(3000).unwrap();
    let p1 = momentum(&m);
    for k in 0..3 {
        assert!(
            (p1[k] - p0[k]).abs() < 1e-12 * scale,
            "momentum component {k}: {} -> {}",
            p0[k],
            p1[k]
        );
    }
    // The run did exercise contacts (energy was dissipated by dashpots and slip).
    assert!(
        m.kinetic_energy() < 0.999 * initial_ke(&balls),
        "no collisions happened"
    );
}

fn initial_ke(balls: &[BallSpec]) -> f64 {
    balls
        .iter()
        .map(|b| {
            let m = b.density * 4.0 / 3.0 * std::f64::consts::PI * b.radius.powi(3);
            let i = 0.4 * m * b.radius * b.radius;
            0.5 * m * b.velocity.iter().map(|v| v * v).sum::<f64>()
                + 0.5 * i * b.spin.iter().map(|w| w * w).sum::<f64>()
        })
        .sum()
}

/// A dense packing (a compressed simple-cubic lattice with random velocities, inside fixed
/// walls), no damping and no friction: the total energy (kinetic + Hertz strain) does not drift.
/// Drift = difference of the mean energy over the first and last 500 cycles of 10,000, relative.
#[test]
fn energy_conserved_without_damping_or_friction() {
    let r = 5e-3;
    let spacing = 2.0 * r * (1.0 - 2e-4); // every neighbour pair overlaps by 2 µm
    let n = 8;
    let mut m = Model::new(SimParams {
        local_damping: 0.0,
        energy_tracking: true,
        time_step: TimeStep::Fixed(2e-7),
        ..Default::default()
    })
    .unwrap();
    let lo = -r * (1.0 - 1e-4);
    let hi = (n - 1) as f64 * spacing + r * (1.0 - 1e-4);
    m.add_cuboid_vessel([lo; 3], [hi; 3]).unwrap();
    let mut balls = cubic_lattice([0.0; 3], [n, n, n], spacing, r, 2650.0, "grain").unwrap();
    let mut rng = dem_core::rng::Rng::new(5);
    for b in balls.iter_mut() {
        b.velocity = [
            rng.uniform(-0.05, 0.05),
            rng.uniform(-0.05, 0.05),
            rng.uniform(-0.05, 0.05),
        ];
    }
    m.add_balls(&balls).unwrap();
    let hill = HillProps::new(29e9, 0.15);
    m.set_contact_model("grain", "grain", ModelProps::Hill(hill.clone()))
        .unwrap();
    m.set_contact_model("grain", "wall", ModelProps::Hill(hill))
        .unwrap();
    let mut energy = Vec::with_capacity(10_000);
    for _ in 0..10_000 {
        m.cycle(1).unwrap();
        let e = m.energies();
        energy.push(e.kinetic + e.strain);
    }
    let (limit, _) = m.stable_time_step();
    assert!(2e-7 < 0.2 * limit, "time step 2e-7 vs stable limit {limit}");
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    let (a, b) = (mean(&energy[..500]), mean(&energy[energy.len() - 500..]));
    assert!(
        ((b - a) / a).abs() < 1e-4,
        "energy drift {} (from {a} to {b} J)",
        (b - a) / a
    );
    let active = m.contact_table().active.iter().filter(|&&x| x).count();
    assert!(active > 1000, "dense: {active} active contacts");
    // With nothing dissipating, the balance residual stays what it was.
    let e = m.energies();
    assert_eq!(e.accumulated.local_damping, 0.0);
    assert_eq!(e.accumulated.slip, 0.0);
}

/// Head-on impact of two equal granite spheres (R = 5 mm) at a closing speed v = 1 m/s, hill
/// model without dashpots or friction, against Hertz theory (Johnson 1985, §11.1):
/// δ_max = (15 m_e v² / (16 E_e √R_e))^(2/5), F_max = 4/3 E_e √R_e δ_max^(3/2),
/// t_c = 2.9432 δ_max / v (the integral ∫₀¹ dx/√(1 − x^(5/2)) = 1.4716).
#[test]
fn hertz_impact_matches_closed_form() {
    let (r, rho, v) = (5e-3, 2650.0, 1.0);
    let mut m = Model::new(SimParams {
        local_damping: 0.0,
        time_step: TimeStep::Fixed(1e-9),
        ..Default::default()
    })
    .unwrap();
    let mut a = BallSpec::new([0.0, 0.0, 0.0], r, rho).group("g");
    a.velocity = [0.5 * v, 0.0, 0.0];
    let mut b = BallSpec::new([2.0 * r + 1e-7, 0.0, 0.0], r, rho).group("g");
    b.velocity = [-0.5 * v, 0.0, 0.0];
    let ia = m.add_ball(&a).unwrap();
    let ib = m.add_ball(&b).unwrap();
    let hill = HillProps::new(29e9, 0.15);
    let (ee, re) = (hill.effective_young(false), 0.5 * r);
    m.set_contact_model("g", "g", ModelProps::Hill(hill))
        .unwrap();
    let mass = rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
    let me = 0.5 * mass;
    let d_max = (15.0 * me * v * v / (16.0 * ee * re.sqrt())).powf(0.4);
    let f_max = 4.0 / 3.0 * ee * re.sqrt() * d_max.powf(1.5);
    let t_c = 2.9432 * d_max / v;
    let (mut peak_f, mut peak_d, mut t_on, mut t_off) = (0.0f64, 0.0f64, None, None);
    for _ in 0..200_000 {
        m.cycle(1).unwrap();
        let c = m.contact_between(ia, ib).unwrap();
        let (d, f) = c
            .map(|c| (c.get("overlap").unwrap(), -c.get("normal_force").unwrap()))
            .unwrap_or((f64::NEG_INFINITY, 0.0));
        if d > 0.0 {
            t_on.get_or_insert(m.time());
            peak_d = peak_d.max(d);
            peak_f = peak_f.max(f);
        } else if t_on.is_some() && t_off.is_none() {
            t_off = Some(m.time());
            break;
        }
    }
    let dur = t_off.unwrap() - t_on.unwrap();
    assert!(
        rel(peak_d, d_max) < 0.01,
        "peak overlap {peak_d} vs {d_max}"
    );
    assert!(rel(peak_f, f_max) < 0.01, "peak force {peak_f} vs {f_max}");
    assert!(rel(dur, t_c) < 0.01, "duration {dur} vs {t_c}");
    // Elastic: the balls separate with the closing speed they met with.
    let vb = m.balls().vel[m.index_of(ib).unwrap()].x;
    assert!(rel(vb, 0.5 * v) < 1e-3, "rebound speed {vb}");
}

/// The sphere-sphere intersection volume (used for porosity) against a direct integration of
/// the cross sections: at height z the two spheres cut concentric disks, so the intersection is
/// ∫ π min(r² − z², R² − (z − d)²)₊ dz.
#[test]
fn intersection_volume_against_integration() {
    for &(r, big, d) in &[
        (1.0, 2.0, 2.0),
        (1.0, 2.0, 2.0 * 2f64.sqrt()),
        (0.7, 1.3, 1.1),
        (1.0, 1.0, 1.9),
        (2.0, 0.5, 1.8),
        (1.0, 3.0, 1.5),
    ] {
        let n = 200_000;
        let (z0, z1) = (-r, r);
        let h = (z1 - z0) / n as f64;
        let f = |z: f64| {
            let a1 = r * r - z * z;
            let a2 = big * big - (z - d) * (z - d);
            std::f64::consts::PI * a1.min(a2).max(0.0)
        };
        let mut s = f(z0) + f(z1);
        for k in 1..n {
            s += f(z0 + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        let exact = s * h / 3.0;
        let v = sphere_intersection_volume(r, big, d);
        assert!(
            (v - exact).abs() < 1e-8 * exact.max(1e-12),
            "r {r} R {big} d {d}: {v} vs {exact}"
        );
    }
}

/// Porosity of regular packings: simple cubic (1 − π/6) and face-centred cubic (1 − π/(3√2)),
/// measured in a sphere of 8 ball diameters deep inside the lattice. The sphere boundary cuts
/// balls at random phases, so the measured value differs from the bulk value by the boundary
/// term only: tolerance 2e-3 absolute (the exact intersection volumes make it small).
#[test]
fn porosity_of_regular_packings() {
    let r = 1e-3;
    // Simple cubic.
    let n = 24;
    let mut m = Model::new(SimParams::default()).unwrap();
    m.add_balls(&cubic_lattice([0.0; 3], [n, n, n], 2.0 * r, r, 1000.0, "b").unwrap())
        .unwrap();
    let c = (n - 1) as f64 * r;
    let p = m.measure([c, c, c], 16.0 * r).unwrap().porosity;
    assert!(
        (p - (1.0 - std::f64::consts::PI / 6.0)).abs() < 2e-3,
        "simple cubic porosity {p}"
    );
    // Face-centred cubic: cube edge a = 2√2 r, four balls per cell.
    let a = 2.0 * 2f64.sqrt() * r;
    let cells = 12;
    let mut balls = Vec::new();
    for i in 0..cells {
        for j in 0..cells {
            for k in 0..cells {
                for off in [
                    [0.0, 0.0, 0.0],
                    [0.5, 0.5, 0.0],
                    [0.5, 0.0, 0.5],
                    [0.0, 0.5, 0.5],
                ] {
                    let p = [
                        (i as f64 + off[0]) * a,
                        (j as f64 + off[1]) * a,
                        (k as f64 + off[2]) * a,
                    ];
                    balls.push(BallSpec::new(p, r, 1000.0).group("b"));
                }
            }
        }
    }
    let mut m = Model::new(SimParams::default()).unwrap();
    m.add_balls(&balls).unwrap();
    let c = 0.5 * (cells - 1) as f64 * a;
    let p = m.measure([c, c, c], 16.0 * r).unwrap().porosity;
    let exact = 1.0 - std::f64::consts::PI / (3.0 * 2f64.sqrt());
    assert!((p - exact).abs() < 2e-3, "fcc porosity {p} vs {exact}");
    // A sphere wholly inside one ball sees no pores; one between balls of a simple cubic cell
    // sees the exact pore fraction of the spheres it cuts.
    let mut m = Model::new(SimParams::default()).unwrap();
    m.add_balls(&cubic_lattice([0.0; 3], [3, 3, 3], 2.0 * r, r, 1000.0, "b").unwrap())
        .unwrap();
    assert_eq!(m.measure([2.0 * r; 3], 0.5 * r).unwrap().porosity, 0.0);
}

/// Linear model stiffness against a wall: k_n = π R E* (L = R, r̄ = R) and the weight of a
/// resting ball is carried with overlap m g / k_n.
#[test]
fn linear_ball_on_a_wall_rests_at_mg_over_kn() {
    let (r, rho, e) = (5e-3, 2650.0, 29e6);
    let mut m = Model::new(SimParams {
        gravity: [0.0, 0.0, -9.81],
        ..Default::default()
    })
    .unwrap();
    m.add_wall(dem_core::Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0]))
        .unwrap();
    m.add_ball(&BallSpec::new([0.0, 0.0, r], r, rho).group("g"))
        .unwrap();
    m.set_contact_model("g", "wall", ModelProps::Linear(LinearProps::new(e, 1.0)))
        .unwrap();
    m.cycle(20_000).unwrap();
    let mass = m.balls().mass[0];
    let kn = std::f64::consts::PI * r * e;
    let overlap = r - m.balls().pos[0].z;
    assert!(
        rel(overlap, mass * 9.81 / kn) < 1e-6,
        "overlap {overlap} vs {}",
        mass * 9.81 / kn
    );
}

/// Linear parallel bond between two balls with zero linear stiffness: axial force F̄_n = k̄_n A Δ
/// (k̄_n = Ē*/L, A = πR̄²), twisting moment k̄_s J θ, bending moment k̄_n I θ, strain energy
/// ½F̄_n²/(A k̄_n); a bond with a tensile strength breaks when σ̄ reaches it.
#[test]
fn parallel_bond_stiffness_energy_and_strength() {
    use dem_core::Fixity;
    use dem_core::contact_model::LinearPbondProps;
    let (r, e_bar, kratio) = (2e-3, 1e9, 2.0);
    let make = |strength: Option<f64>| {
        let mut m = Model::new(SimParams {
            time_step: TimeStep::Fixed(1e-7),
            local_damping: 0.0,
            ..Default::default()
        })
        .unwrap();
        let a = m
            .add_ball(&BallSpec::new([0.0; 3], r, 1000.0).group("grid"))
            .unwrap();
        let b = m
            .add_ball(&BallSpec::new([2.0 * r + 1e-4, 0.0, 0.0], r, 1000.0).group("grid"))
            .unwrap();
        let mut p = LinearPbondProps::new(e_bar, kratio);
        p.pb_tensile_strength = strength;
        assert_eq!(m.bond_pairs_with_radii(&[(a, b, 1.5e-3)], &p).unwrap(), 1);
        m.set_fixity(a, Fixity::ALL).unwrap();
        m.set_fixity(b, Fixity::ALL).unwrap();
        (m, a, b)
    };
    let rb: f64 = 1.5e-3;
    let area = std::f64::consts::PI * rb * rb;
    let (i_mom, j_mom) = (
        0.25 * std::f64::consts::PI * rb.powi(4),
        0.5 * std::f64::consts::PI * rb.powi(4),
    );
    let kn = e_bar / (2.0 * r);
    // Pull 1 µm apart.
    let (mut m, a, b) = make(None);
    m.set_velocity(b, [0.01, 0.0, 0.0]).unwrap();
    m.cycle(1000).unwrap();
    let c = m.contact_between(a, b).unwrap().unwrap();
    let fa = c.get("pb_normal_force").unwrap();
    assert!(
        rel(fa, kn * area * 1e-6) < 1e-9,
        "axial {fa} vs {}",
        kn * area * 1e-6
    );
    assert!(
        rel(
            c.get("pb_strain_energy").unwrap(),
            0.5 * fa * fa / (area * kn)
        ) < 1e-12
    );
    assert!(
        rel(
            m.strain_energy_within(&["grid"]).unwrap(),
            0.5 * fa * fa / (area * kn)
        ) < 1e-12
    );
    assert!(rel(-c.force_on_b.x, fa) < 1e-12, "tension pulls b back");
    // Twist and bend by 1e-3 rad.
    let (mut m, a, b) = make(None);
    m.set_spin(b, [10.0, 0.0, 0.0]).unwrap();
    m.cycle(1000).unwrap();
    let c = m.contact_between(a, b).unwrap().unwrap();
    assert!(
        rel(
            c.get("pb_twist_moment").unwrap().abs(),
            kn / kratio * j_mom * 1e-3
        ) < 1e-9
    );
    let (mut m, a, b) = make(None);
    m.set_spin(b, [0.0, 0.0, 10.0]).unwrap();
    m.set_spin(a, [0.0, 0.0, 10.0]).unwrap();
    m.set_velocity(b, [0.0, 10.0 * (2.0 * r + 1e-4), 0.0])
        .unwrap();
    m.cycle(10).unwrap();
    // Rigid rotation of the pair about a: no bending, no shear (to first order).
    let c = m.contact_between(a, b).unwrap().unwrap();
    assert!(c.get("pb_bend_moment").unwrap() < 1e-9 * kn * i_mom);
    // Strength: σ̄_c = 1 MPa breaks at Δ = σ̄_c / k̄_n.
    let (mut m, a, b) = make(Some(1e6));
    m.set_velocity(b, [0.01, 0.0, 0.0]).unwrap();
    let at = 1e6 / kn; // m
    m.cycle((at / 1e-9 * 0.9) as u64).unwrap();
    assert_eq!(
        m.contact_between(a, b)
            .unwrap()
            .unwrap()
            .get("pb_state")
            .unwrap(),
        1.0,
        "intact below strength"
    );
    m.cycle((at / 1e-9 * 0.2) as u64).unwrap();
    let c = m.contact_between(a, b).unwrap();
    assert!(
        c.is_none() || c.unwrap().get("pb_state").unwrap() == 2.0,
        "broken in tension above strength"
    );
}
