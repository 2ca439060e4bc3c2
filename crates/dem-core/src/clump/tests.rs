//! Tests of templates with three or more pebbles and of the clump law of motion (issue 11).

use super::body::quat_log;
use super::*;
use crate::body::Fixity;
use crate::math::Vec3;
use nalgebra::UnitQuaternion;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Three pebbles of different sizes in an L: three distinct principal moments.
fn l_shape() -> ClumpTemplate {
    ClumpTemplate::new(
        vec![
            Pebble::new([0.0, 0.0, 0.0], 1.0),
            Pebble::new([1.3, 0.0, 0.2], 0.8),
            Pebble::new([0.0, 1.0, -0.3], 0.6),
        ],
        MassMethod::Auto,
    )
    .unwrap()
}

/// The angle between two orientations (rad), precise for small angles.
fn dist(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    quat_log(&(a * b.inverse())).norm()
}

fn tilted() -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(Vec3::new(0.3, -0.7, 0.45))
}

/// Three equal pebbles at the corners of an equilateral triangle in the xy plane, all
/// overlapping (a triple overlap region at the centre): a symmetric top whose distinct axis is z.
#[test]
fn clump_template_symmetric_three_pebbles() {
    let (r, a) = (1.0, 1.0); // centres at distance a from the axis, 1.73 apart
    let peb: Vec<Pebble> = (0..3)
        .map(|k| {
            let t = 2.0 * std::f64::consts::PI * k as f64 / 3.0;
            Pebble::new([a * t.cos(), a * t.sin(), 0.0], r)
        })
        .collect();
    let t = ClumpTemplate::new(peb.clone(), MassMethod::Auto).unwrap();
    let m = t.mass_properties();
    assert_eq!(m.source, MassSource::CapQuadrature);
    assert!(m.centroid.norm() < 1e-9);
    // Oblate: the largest moment is about z, the other two are equal.
    let p = m.principal_moments;
    assert!(rel(p[0], p[1]) < 1e-8, "{p:?}");
    assert!(p[2] > 1.1 * p[1]);
    let z = m.principal_axes.to_rotation_matrix() * Vec3::z();
    assert!((z.z.abs() - 1.0).abs() < 1e-12, "{z:?}");
    // The purely numerical ray quadrature agrees.
    let q = ClumpTemplate::new(peb, MassMethod::RayQuadrature { tolerance: 1e-9 }).unwrap();
    let pq = q.mass_properties().principal_moments;
    for k in 0..3 {
        assert!(rel(pq[k], p[k]) < 1e-7, "{pq:?} vs {p:?}");
    }
    assert!(rel(q.mass_properties().volume, m.volume) < 1e-7);
}

/// A chain of three pebbles with no triple overlap: the union is Σ balls − Σ lenses exactly, so
/// the cap quadrature's correction is exactly zero and the pure ray quadrature converges to it.
#[test]
fn clump_template_chain_matches_pairwise_closed_form() {
    let peb = vec![
        Pebble::new([0.0, 0.0, 0.0], 1.0),
        Pebble::new([1.5, 0.0, 0.0], 0.9),
        Pebble::new([2.9, 0.3, 0.0], 0.8),
    ];
    let t = ClumpTemplate::new(peb.clone(), MassMethod::Auto).unwrap();
    // Σ balls − Σ lenses, from the two-sphere closed form: union(a, b) = a + b − lens(a, b).
    let ball = |p: &Pebble| 4.0 / 3.0 * std::f64::consts::PI * p.radius.powi(3);
    let pair = |i: usize, j: usize| {
        ClumpTemplate::new(vec![peb[i], peb[j]], MassMethod::Auto)
            .unwrap()
            .mass_properties()
            .volume
    };
    let lens01 = ball(&peb[0]) + ball(&peb[1]) - pair(0, 1);
    let lens12 = ball(&peb[1]) + ball(&peb[2]) - pair(1, 2);
    let v = peb.iter().map(ball).sum::<f64>() - lens01 - lens12;
    assert!(rel(t.mass_properties().volume, v) < 1e-14);
    assert_eq!(t.mass_properties().error_estimate, 0.0);
    let q = ClumpTemplate::new(peb, MassMethod::RayQuadrature { tolerance: 1e-9 }).unwrap();
    for k in 0..3 {
        let (a, b) = (
            q.mass_properties().principal_moments[k],
            t.mass_properties().principal_moments[k],
        );
        assert!(rel(a, b) < 1e-7, "{a} vs {b}");
    }
}

#[test]
fn clump_template_scaling_is_exact() {
    let t = l_shape();
    let s = t.scaled_to_diameter(4e-3).unwrap();
    let k = 4e-3 / t.equivalent_diameter();
    assert!(rel(s.equivalent_diameter(), 4e-3) < 1e-15);
    let (a, b) = (t.mass_properties(), s.mass_properties());
    assert!(rel(b.volume, a.volume * k.powi(3)) < 1e-15);
    for i in 0..3 {
        assert!(rel(b.principal_moments[i], a.principal_moments[i] * k.powi(5)) < 1e-15);
    }
    assert_eq!(a.principal_axes, b.principal_axes);
    // Recomputing the scaled pebbles gives the same numbers to the quadrature's accuracy.
    let r = ClumpTemplate::new(s.pebbles().to_vec(), MassMethod::Auto).unwrap();
    for i in 0..3 {
        assert!(
            rel(
                r.mass_properties().principal_moments[i],
                b.principal_moments[i]
            ) < 1e-9
        );
    }
}

#[test]
fn clump_template_bad_input_named() {
    let e = ClumpTemplate::new(vec![], MassMethod::Auto).unwrap_err();
    assert!(e.to_string().contains("pebbles"), "{e}");
    let e = ClumpTemplate::new(
        vec![
            Pebble::new([0.0; 3], 1.0),
            Pebble::new([1.0, 0.0, 0.0], 0.0),
        ],
        MassMethod::Auto,
    )
    .unwrap_err();
    assert!(
        e.to_string()
            .contains("pebbles[1].radius = 0: must be finite and > 0"),
        "{e}"
    );
    let e = ClumpTemplate::new(
        vec![Pebble::new([f64::NAN, 0.0, 0.0], 1.0)],
        MassMethod::Auto,
    )
    .unwrap_err();
    assert!(e.to_string().contains("pebbles[0].centre"), "{e}");
    let e = ClumpTemplate::new(
        vec![Pebble::new([0.0; 3], 1.0)],
        MassMethod::RayQuadrature { tolerance: 0.5 },
    )
    .unwrap_err();
    assert!(e.to_string().contains("mass_method.tolerance"), "{e}");
    let e = ClumpTemplate::with_given_mass(
        vec![Pebble::new([0.0; 3], 1.0)],
        1.0,
        [0.0; 3],
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]],
    )
    .unwrap_err();
    assert!(e.to_string().contains("inertia_per_density"), "{e}");
    let e = ClumpTemplate::with_given_mass(
        vec![Pebble::new([0.0; 3], 1.0)],
        0.0,
        [0.0; 3],
        [[0.0; 3]; 3],
    )
    .unwrap_err();
    assert!(e.to_string().starts_with("volume = 0"), "{e}");
    let ok = ClumpTemplate::with_given_mass(
        vec![Pebble::new([0.0; 3], 1.0)],
        2.0,
        [0.1, 0.0, 0.0],
        [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.5]],
    )
    .unwrap();
    assert_eq!(ok.mass_properties().principal_moments, [1.0, 2.0, 2.5]);
    assert_eq!(ok.mass_properties().source, MassSource::Given);
}

fn spinning(t: &ClumpTemplate, w: [f64; 3]) -> ClumpBody {
    let mut c = ClumpBody::new(t, 2650.0, [0.1, -0.2, 0.3], tilted()).unwrap();
    c.set_spin(w).unwrap();
    c
}

/// Issue 11: "torque-free rotation of an asymmetric clump conserves angular momentum to 1e-10
/// and energy to 1e-8 over 10⁵ steps". |ω| Δt = 1e-3 (e.g. 1000 rad/s at Δt = 1 µs).
#[test]
fn clump_body_torque_free_conserves_momentum_and_energy() {
    let t = l_shape();
    let p = t.mass_properties().principal_moments;
    assert!(p[1] > 1.05 * p[0] && p[2] > 1.05 * p[1], "{p:?}");
    let w = Vec3::new(3.0, -5.0, 7.0);
    let mut c = spinning(&t, [w.x, w.y, w.z]);
    let dt = 1e-3 / w.norm();
    let (l0, e0) = (c.angular_momentum(), c.rotational_energy());
    let (mut dl, mut de, mut iters) = (0.0f64, 0.0f64, 0u64);
    // The orientation must really move: the body ω is not along a principal axis.
    let q0 = c.orientation();
    let mut w_before = Vec3::zeros();
    for _ in 0..100_000 {
        w_before = c.orientation().transform_vector(&c.body_spin());
        let r = c.step(&Vec3::zeros(), &Vec3::zeros(), &Vec3::zeros(), 0.0, dt, dt);
        assert!(r.converged && r.finite);
        iters += r.iterations as u64;
        // L from the reported spin and the inertia at the new orientation is a second-order
        // estimate; the state's L is the exact one.
        dl = dl.max((c.angular_momentum() - l0).norm() / l0.norm());
        de = de.max(rel(c.rotational_energy(), e0));
    }
    eprintln!(
        "torque-free 1e5 steps: |ΔL|/|L| = {dl:e}, |ΔE|/E = {de:e}, {:.2} iterations/step, turned {:.2} rad",
        iters as f64 / 1e5,
        dist(&c.orientation(), &q0)
    );
    assert!(dl <= 1e-10, "{dl:e}");
    assert!(de <= 1e-8, "{de:e}");
    // The half-step spin the step reports is the mean of the whole-step ones to O((|ω|Δt)²).
    let w_after = c.orientation().transform_vector(&c.body_spin());
    assert!((c.spin() - 0.5 * (w_before + w_after)).norm() < 1e-5 * w.norm());
}

/// The orientation error against a fine reference falls 4× per halving of Δt.
#[test]
fn clump_body_orientation_is_second_order() {
    let t = l_shape();
    let w = [3.0, -5.0, 7.0];
    let run = |n: usize| {
        let mut c = spinning(&t, w);
        let dt = 2.0 / n as f64;
        for _ in 0..n {
            c.step(&Vec3::zeros(), &Vec3::zeros(), &Vec3::zeros(), 0.0, dt, dt);
        }
        c.orientation()
    };
    let reference = run(64_000);
    let e: Vec<f64> = [1000, 2000, 4000]
        .iter()
        .map(|&n| dist(&run(n), &reference))
        .collect();
    let (o1, o2) = ((e[0] / e[1]).log2(), (e[1] / e[2]).log2());
    eprintln!("orientation errors {e:?}, orders {o1:.3} {o2:.3}");
    assert!((1.8..2.2).contains(&o1) && (1.8..2.2).contains(&o2));
}

/// Issue 11: "precesses at the analytic rate". Axisymmetric clump (two equal pebbles): in the
/// body frame ω⊥ turns about the symmetry axis at Ω = (I_s − I_t)/I_t · ω_s, and in space the
/// symmetry axis turns about L at |L|/I_t. Checked to 1e-6 relative over 10⁵ steps (the
/// implicit midpoint's phase error is (ΩΔt)²/12 ≈ 1e-8 here).
#[test]
fn clump_body_precesses_at_the_analytic_rate() {
    let t = ClumpTemplate::new(
        vec![
            Pebble::new([-0.6, 0.0, 0.0], 1.0),
            Pebble::new([0.6, 0.0, 0.0], 1.0),
        ],
        MassMethod::Auto,
    )
    .unwrap();
    let mut c = ClumpBody::new(&t, 2650.0, [0.0; 3], tilted()).unwrap();
    let i = c.principal_inertia();
    // Prolate: the symmetry axis is principal axis 0 (smallest moment).
    assert!(rel(i[1], i[2]) < 1e-13 && i[0] < 0.9 * i[1]);
    let (ws, wt) = (10.0, 3.0);
    let body_w = Vec3::new(ws, wt, 0.0);
    let w = c.orientation().transform_vector(&body_w);
    c.set_spin([w.x, w.y, w.z]).unwrap();
    let omega = (i[0] - i[1]) / i[1] * ws;
    let space_rate = c.angular_momentum().norm() / i[1];
    let l_dir = c.angular_momentum().normalize();
    let dt = 1e-4;
    let n = 100_000;
    let perp = |c: &ClumpBody| {
        let b = c.body_spin();
        Vec3::new(0.0, b.y, b.z)
    };
    let axis_perp = |c: &ClumpBody| {
        let s = c.orientation().transform_vector(&Vec3::x());
        s - l_dir * s.dot(&l_dir)
    };
    let (mut a_body, mut a_space) = (0.0, 0.0);
    let (mut pb, mut ps) = (perp(&c), axis_perp(&c));
    for _ in 0..n {
        c.step(&Vec3::zeros(), &Vec3::zeros(), &Vec3::zeros(), 0.0, dt, dt);
        let (b, s) = (perp(&c), axis_perp(&c));
        a_body += pb.cross(&b).x.atan2(pb.dot(&b));
        a_space += ps.cross(&s).dot(&l_dir).atan2(ps.dot(&s));
        (pb, ps) = (b, s);
    }
    let time = n as f64 * dt;
    let (eb, es) = (rel(a_body, omega * time), rel(a_space, space_rate * time));
    eprintln!(
        "precession: body {a_body:.9} rad vs Ω t = {:.9} (rel {eb:e}); space {a_space:.9} vs {:.9} (rel {es:e})",
        omega * time,
        space_rate * time
    );
    assert!(eb < 1e-6 && es < 1e-6);
    // ω_s is constant for a symmetric top.
    assert!(rel(c.body_spin().x, ws) < 1e-10);
}

/// A free-falling, spinning clump follows the leapfrog's discrete path x_n = x₀ + v₀ nΔt +
/// g Δt² n(n+1)/2 (v₀ taken at −Δt/2), which is the parabola ½ g t² offset by ½ g Δt t.
#[test]
fn clump_body_free_fall_follows_the_analytic_path() {
    let t = l_shape().scaled_to_diameter(5e-3).unwrap();
    let mut c = ClumpBody::new(&t, 2650.0, [0.0, 0.0, 1.0], tilted()).unwrap();
    c.set_velocity([0.2, 0.0, 0.5]).unwrap();
    c.set_spin([30.0, -10.0, 20.0]).unwrap();
    let (x0, l0) = (c.position(), c.angular_momentum());
    let g = Vec3::new(0.0, 0.0, -9.81);
    let v0 = Vec3::new(0.2, 0.0, 0.5);
    let dt = 1e-4;
    for n in 1..=10_000u32 {
        c.step(&Vec3::zeros(), &Vec3::zeros(), &g, 0.0, dt, dt);
        let nf = n as f64;
        let discrete = x0 + v0 * (nf * dt) + g * (dt * dt * nf * (nf + 1.0) / 2.0);
        assert!((c.position() - discrete).norm() < 1e-12 * (1.0 + (discrete - x0).norm()));
        let tt = nf * dt;
        let parabola = x0 + v0 * tt + g * (0.5 * tt * tt);
        assert!((c.position() - parabola).norm() <= 0.5 * 9.81 * dt * tt + 1e-12);
    }
    assert_eq!(c.angular_momentum(), l0);
}

/// Issue 11: "a clump under constant torque about a principal axis spins up at M/I".
#[test]
fn clump_body_constant_torque_spins_up_at_m_over_i() {
    let t = l_shape();
    let mut c = ClumpBody::new(&t, 2650.0, [0.0; 3], tilted()).unwrap();
    let i3 = c.principal_inertia()[2];
    let axis = c.orientation().transform_vector(&Vec3::z());
    let m0 = 2.5 * i3; // 2.5 rad/s² about the largest axis
    let dt = 1e-4;
    for n in 1..=20_000u32 {
        c.step(&Vec3::zeros(), &(axis * m0), &Vec3::zeros(), 0.0, dt, dt);
        let expect = m0 / i3 * n as f64 * dt; // ω(t_n + Δt/2)
        let w = c.spin();
        assert!(
            rel(w.dot(&axis), expect) < 1e-10,
            "n {n}: {w:?} vs {expect}"
        );
        assert!((w - axis * w.dot(&axis)).norm() < 1e-10 * expect);
    }
    // The orientation turned by the integral of ω: ½ α t² at the half steps' sum.
    let body_axis = c.orientation().transform_vector(&Vec3::z());
    assert!((body_axis - axis).norm() < 1e-10);
}

/// Local damping per component, the ball's law: F_d = −α|F| sign(v), M_d = −α|M| sign(ω).
#[test]
fn clump_body_local_damping_matches_the_ball_law() {
    let t = l_shape();
    let mut c = ClumpBody::new(&t, 2650.0, [0.0; 3], UnitQuaternion::identity()).unwrap();
    c.set_velocity([1.0, -1.0, 0.0]).unwrap();
    let axis = c.orientation().transform_vector(&Vec3::z());
    let w0 = axis * 2.0;
    c.set_spin([w0.x, w0.y, w0.z]).unwrap();
    let l0 = c.angular_momentum();
    let (f, m) = (Vec3::new(3.0, 3.0, 3.0) * c.mass(), axis * 5.0);
    let (alpha, h) = (0.7, 1e-4);
    c.step(&f, &m, &Vec3::zeros(), alpha, h, h);
    // v_x > 0: damping opposes F_x; v_y < 0: it adds to F_y; v_z = 0: none.
    let dv = (c.velocity() - Vec3::new(1.0, -1.0, 0.0)) / h;
    assert!(
        (dv - Vec3::new(3.0 * 0.3, 3.0 * 1.7, 3.0)).norm() < 1e-10,
        "{dv:?}"
    );
    let sign = w0.map(crate::math::sgn);
    let md = -alpha * m.abs().component_mul(&sign);
    assert!((c.angular_momentum() - (l0 + (m + md) * h)).norm() < 1e-15 * l0.norm());
}

#[test]
fn clump_body_fixity() {
    let t = l_shape();
    let mut c = ClumpBody::new(&t, 2650.0, [0.0; 3], tilted()).unwrap();
    c.set_velocity([0.5, 0.0, 0.0]).unwrap();
    c.set_spin([1.0, 2.0, 3.0]).unwrap();
    c.set_fixity(Fixity::new([true, false, false], [true, true, true]));
    let q0 = c.orientation();
    let (f, m) = (Vec3::new(7.0, 7.0, 7.0), Vec3::new(1.0, -1.0, 2.0));
    let dt = 1e-3;
    for _ in 0..100 {
        c.step(&f, &m, &Vec3::zeros(), 0.0, dt, dt);
    }
    assert_eq!(c.velocity().x, 0.5);
    assert!(c.velocity().y > 0.0);
    assert_eq!(c.spin(), Vec3::new(1.0, 2.0, 3.0));
    let turned = UnitQuaternion::from_scaled_axis(Vec3::new(1.0, 2.0, 3.0) * 0.1) * q0;
    assert!(dist(&c.orientation(), &turned) < 1e-12);
    // One rotation component fixed: it keeps its value, the others respond to the torque.
    c.set_fixity(Fixity::new([false; 3], [false, false, true]));
    c.set_spin([0.0, 0.0, 0.0]).unwrap();
    for _ in 0..100 {
        c.step(&f, &Vec3::new(1.0, 0.0, 0.0), &Vec3::zeros(), 0.0, dt, dt);
    }
    assert_eq!(c.spin().z, 0.0);
    assert!(c.spin().x > 0.0);
}

/// Pebbles follow the body: placed where the template puts them, moving with v + ω × r: rigidly
/// (no pebble approaches another) and matching their displacement over a step up to the
/// O(|ω|² Δt r) by which ω × r at the step's end differs from the chord.
#[test]
fn clump_body_pebble_kinematics() {
    let t = l_shape();
    let origin = [0.1, -0.2, 0.3];
    let mut c = ClumpBody::new(&t, 2650.0, origin, tilted()).unwrap();
    for (x, p) in c.pebble_positions().iter().zip(t.pebbles()) {
        let want = Vec3::from(origin) + tilted().transform_vector(&Vec3::from(p.centre));
        assert!((x - want).norm() < 1e-14);
    }
    c.set_velocity([0.3, 0.1, -0.2]).unwrap();
    c.set_spin([4.0, -2.0, 1.0]).unwrap();
    let dt = 1e-5;
    c.step(&Vec3::zeros(), &Vec3::zeros(), &Vec3::zeros(), 0.0, dt, dt);
    let before = c.pebble_positions();
    c.step(&Vec3::zeros(), &Vec3::zeros(), &Vec3::zeros(), 0.0, dt, dt);
    let v = c.pebble_velocities();
    let x = c.pebble_positions();
    let w2 = c.spin().norm_squared();
    for ((b, a), vk) in before.iter().zip(&x).zip(&v) {
        let chord = (a - b) / dt;
        assert!((chord - vk).norm() < w2 * dt * 2.0, "{chord:?} vs {vk:?}");
    }
    for i in 0..x.len() {
        for j in 0..i {
            let s = (v[i] - v[j]).dot(&(x[i] - x[j]));
            assert!(s.abs() < 1e-14 * (v[i] - v[j]).norm() * (x[i] - x[j]).norm());
        }
    }
}

/// A two-pebble clump (unequal pebbles, both on the plane z = 0) at rest: the analytic support
/// forces R₁ = W (x₂ − x_c)/(x₂ − x₁), R₂ = W − R₁ at the contact points balance the weight and
/// its moment, and the body stays at rest. (The model test with real contacts is part of the
/// wiring.)
#[test]
fn clump_body_resting_two_pebbles_balance() {
    let t = ClumpTemplate::new(
        vec![
            Pebble::new([0.0, 0.0, 1.0], 1.0),
            Pebble::new([1.4, 0.0, 0.7], 0.7),
        ],
        MassMethod::Auto,
    )
    .unwrap()
    .scaled(1e-3)
    .unwrap();
    let mut c = ClumpBody::new(&t, 2650.0, [0.0; 3], UnitQuaternion::identity()).unwrap();
    let g = Vec3::new(0.0, 0.0, -9.81);
    let w = c.mass() * 9.81;
    let x = c.pebble_positions();
    let xc = c.position();
    let r1 = w * (x[1].x - xc.x) / (x[1].x - x[0].x);
    let loads = [
        PointLoad {
            point: Vec3::new(x[0].x, 0.0, 0.0),
            force: Vec3::new(0.0, 0.0, r1),
            moment: Vec3::zeros(),
        },
        PointLoad {
            point: Vec3::new(x[1].x, 0.0, 0.0),
            force: Vec3::new(0.0, 0.0, w - r1),
            moment: Vec3::zeros(),
        },
    ];
    let (f, m) = sum_loads(&xc, &loads);
    assert!(rel(f.z, w) < 1e-15);
    assert!(m.norm() < 1e-15 * w * 1e-3, "{m:?}");
    assert!(r1 > 0.0 && w - r1 > 0.0);
    for _ in 0..1000 {
        c.step(&f, &m, &g, 0.0, 1e-6, 1e-6);
    }
    assert!(
        c.velocity().norm() < 1e-15 && c.spin().norm() < 1e-12,
        "{:?} {:?}",
        c.velocity(),
        c.spin()
    );
}

/// Same inputs, same bits.
#[test]
fn clump_deterministic() {
    let a = l_shape();
    let b = l_shape();
    assert_eq!(a, b);
    let run = || {
        let mut c = spinning(&a, [1.0, 2.0, -3.0]);
        for _ in 0..1000 {
            c.step(
                &Vec3::new(1.0, 0.0, 0.0),
                &Vec3::new(0.0, 1e-3, 0.0),
                &Vec3::zeros(),
                0.3,
                1e-4,
                1e-4,
            );
        }
        c
    };
    assert_eq!(run(), run());
}
