//! Clumps from scenario files: templates, clumps placed one by one, clouds; bad entries named.

use super::spec::bounding_radius;
use crate::math::v3;
use crate::scenario::Scenario;
use nalgebra::{Quaternion, UnitQuaternion};
use std::f64::consts::PI;

const TEMPLATES: &str = r#"
[[clump_templates]]
name = "pair"
pebbles = [[-0.6, 0.0, 0.0, 1.0], [0.6, 0.0, 0.0, 1.0]]
diameter = 8e-3

[[clump_templates]]
name = "tri"
pebbles = [[0.0, 0.0, 0.0, 1.0e-3], [1.5e-3, 0.0, 0.0, 0.8e-3], [0.0, 1.4e-3, 0.0, 0.9e-3]]
"#;

fn scenario(text: &str) -> crate::Result<Scenario> {
    Scenario::from_toml(text, "t.toml")
}

/// A clump given one by one lands where it says: pebble k at origin + q · p_k (the template
/// scaled to its volume-equivalent diameter), with its group, velocity and spin; its mass is
/// density × π d³ / 6.
#[test]
fn scenario_clumps_are_placed_as_given() {
    let text = format!(
        "{TEMPLATES}\n[[clumps]]\ntemplate = \"pair\"\norigin = [0.1, 0.2, 0.3]\norientation = [2.0, 0.0, 0.0, 2.0]\ndensity = 2000.0\ngroup = \"grain\"\nvelocity = [0.0, 0.0, -0.5]\nspin = [0.0, 0.0, 3.0]\n\n[[clumps]]\ntemplate = \"tri\"\norigin = [0.0, 0.0, 0.0]\ndensity = 2650.0\n"
    );
    let s = scenario(&text).unwrap();
    let m = s.build().unwrap();
    assert_eq!(m.clump_count(), 2);
    assert_eq!(m.ball_count(), 5);
    let id = m.clump_ids()[0];
    let body = m.clump(id).unwrap();
    let d = 8e-3;
    let rel = (body.mass() - 2000.0 * PI * d * d * d / 6.0).abs() / body.mass();
    assert!(rel < 1e-14, "{rel}");
    let t = s.clump_templates[0].build("t").unwrap();
    assert!((t.equivalent_diameter() - d).abs() < 1e-15);
    // The quaternion (2, 0, 0, 2) normalised: 90° about z.
    let q = UnitQuaternion::new_normalize(Quaternion::new(2.0, 0.0, 0.0, 2.0));
    for (k, &b) in m.clump_pebbles(id).unwrap().iter().enumerate() {
        let i = m.index_of(b).unwrap();
        let want = v3([0.1, 0.2, 0.3]) + q.transform_vector(&v3(t.pebbles()[k].centre));
        assert!((m.balls().pos[i] - want).norm() < 1e-15, "pebble {k}");
        assert_eq!(m.balls().radius[i], t.pebbles()[k].radius);
        assert_eq!(m.clump_of_ball(b).unwrap(), Some(id));
    }
    assert_eq!(m.group_ids("grain").unwrap().len(), 2);
    assert_eq!(m.group_ids("ball").unwrap().len(), 3);
    assert_eq!(crate::math::arr(&body.velocity()), [0.0, 0.0, -0.5]);
    assert_eq!(crate::math::arr(&body.spin()), [0.0, 0.0, 3.0]);
}

/// A cloud: `count` clumps whose bounding spheres lie inside the box and do not overlap, in
/// orientations that differ, reproducible from the seed and different for another seed.
#[test]
fn scenario_clump_clouds_place_bounding_spheres_without_overlap() {
    let cloud = |seed: u64| {
        format!(
            "{TEMPLATES}\n[[clump_clouds]]\ntemplate = \"tri\"\ncount = 30\nlo = [0.0, 0.0, 0.0]\nhi = [0.02, 0.02, 0.02]\ndensity = 2650.0\ngroup = \"g\"\nseed = {seed}\n"
        )
    };
    let s = scenario(&cloud(3)).unwrap();
    let m = s.build().unwrap();
    assert_eq!(m.clump_count(), 30);
    assert_eq!(m.group_ids("g").unwrap().len(), 90);
    let rb = bounding_radius(&s.clump_templates[1].build("t").unwrap());
    let bodies = m.clumps();
    for (i, a) in bodies.iter().enumerate() {
        let x = a.position();
        for k in 0..3 {
            assert!(
                x[k] - rb >= 0.0 && x[k] + rb <= 0.02,
                "clump {i} leaves the box"
            );
        }
        // Every pebble is inside its bounding sphere.
        for (p, r) in a.pebble_positions().iter().zip(a.pebble_radii()) {
            assert!((p - x).norm() + r <= rb * (1.0 + 1e-12));
        }
        for b in &bodies[i + 1..] {
            assert!((b.position() - x).norm() >= 2.0 * rb);
        }
    }
    let (q0, q1) = (bodies[0].orientation(), bodies[1].orientation());
    assert!(q0.angle_to(&q1) > 1e-3, "orientations differ");
    let again = scenario(&cloud(3)).unwrap().build().unwrap();
    let other = scenario(&cloud(4)).unwrap().build().unwrap();
    for (a, b) in bodies.iter().zip(again.clumps()) {
        assert_eq!(a.position(), b.position());
        assert_eq!(a.orientation(), b.orientation());
    }
    assert_ne!(bodies[0].position(), other.clumps()[0].position());
}

/// The mass methods by name: `ray_quadrature` at 1e-8 gives the closed form's volume and
/// principal moments of a two-pebble template to 1e-6 (measured: ~1e-9; see `clump/mod.rs`).
#[test]
fn scenario_templates_take_a_mass_method_and_tolerance() {
    let text = "[[clump_templates]]\nname = \"a\"\npebbles = [[-0.6, 0.0, 0.0, 1.0], [0.6, 0.0, 0.0, 1.0]]\n\n[[clump_templates]]\nname = \"b\"\npebbles = [[-0.6, 0.0, 0.0, 1.0], [0.6, 0.0, 0.0, 1.0]]\nmass_method = \"ray_quadrature\"\ntolerance = 1e-8\n";
    let s = scenario(text).unwrap();
    let a = s.clump_templates[0].build("a").unwrap();
    let b = s.clump_templates[1].build("b").unwrap();
    let (ma, mb) = (a.mass_properties(), b.mass_properties());
    assert_eq!(ma.source, super::MassSource::ClosedForm);
    assert_eq!(mb.source, super::MassSource::RayQuadrature);
    assert!((ma.volume - mb.volume).abs() < 1e-6 * ma.volume);
    for k in 0..3 {
        let (x, y) = (ma.principal_moments[k], mb.principal_moments[k]);
        assert!((x - y).abs() < 1e-6 * x, "{k}: {x} vs {y}");
    }
    s.build().unwrap();
}

/// Bad entries name the field (and the allowed range or the known names); unknown keys are
/// errors.
#[test]
fn bad_scenario_clumps_name_the_field() {
    let clump = "[[clumps]]\ntemplate = \"pair\"\norigin = [0.0, 0.0, 0.0]\ndensity = 2650.0\n";
    let cloud = "[[clump_clouds]]\ntemplate = \"pair\"\nlo = [0.0, 0.0, 0.0]\ndensity = 2650.0\n";
    let cases = [
        (
            format!("{TEMPLATES}\n{clump}\n{clump}\n[[clumps]]\ntemplate = \"foo\"\norigin = [0.0, 0.0, 0.0]\ndensity = 1.0\n"),
            "clumps[2].template = \"foo\": is not a template (known: pair, tri)".to_string(),
        ),
        (
            clump.to_string(),
            "clumps[0].template = \"pair\": is not a template (no [[clump_templates]] given)"
                .into(),
        ),
        (
            format!("{TEMPLATES}\n{clump}densty = 1.0\n"),
            "unknown field `densty`".into(),
        ),
        (
            format!("{TEMPLATES}\n{clump}orientation = [0.0, 0.0, 0.0, 0.0]\n"),
            "clumps[0].orientation".into(),
        ),
        (
            format!("{TEMPLATES}\n{}", clump.replace("2650.0", "-1.0")),
            "clumps[0].density = -1: must be finite and > 0".into(),
        ),
        (
            format!("{TEMPLATES}\n{clump}group = \"\"\n"),
            "clumps[0].group".into(),
        ),
        (
            "[[clump_templates]]\nname = \"a\"\npebbles = [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, -1.0]]\n".into(),
            "clump_templates[0].pebbles[1].radius = -1: must be finite and > 0".into(),
        ),
        (
            "[[clump_templates]]\nname = \"a\"\npebbles = []\n".into(),
            "clump_templates[0].pebbles = []: must hold at least one pebble".into(),
        ),
        (
            "[[clump_templates]]\nname = \"a\"\npebbles = [[0.0, 0.0, 0.0]]\n".into(),
            "pebbles".into(),
        ),
        (
            "[[clump_templates]]\nname = \"a\"\npebbles = [[0.0, 0.0, 0.0, 1.0]]\ndiameter = 0.0\n".into(),
            "clump_templates[0].diameter = 0: must be finite and > 0".into(),
        ),
        (
            "[[clump_templates]]\nname = \"a\"\npebbles = [[0.0, 0.0, 0.0, 1.0]]\nmass_method = \"ray_quadrature\"\ntolerance = 0.5\n".into(),
            "clump_templates[0].tolerance = 0.5: must be in [1e-14, 1e-2]".into(),
        ),
        (
            // Two pebbles are closed form under "auto", but a bad tolerance is still named.
            "[[clump_templates]]\nname = \"a\"\npebbles = [[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0]]\ntolerance = -1.0\n".into(),
            "clump_templates[0].tolerance = -1: must be in [1e-14, 1e-2]".into(),
        ),
        (
            "[[clump_templates]]\nname = \"a\"\npebbles = [[0.0, 0.0, 0.0, 1.0]]\nmass_method = \"exact\"\n".into(),
            "unknown variant `exact`".into(),
        ),
        (
            format!("{TEMPLATES}\n[[clump_templates]]\nname = \"pair\"\npebbles = [[0.0, 0.0, 0.0, 1.0]]\n"),
            "clump_templates[2].name = \"pair\": must be unique".into(),
        ),
        (
            format!("{TEMPLATES}\n{cloud}count = 1000\nhi = [0.02, 0.02, 0.02]\n"),
            "clump_clouds[0].count = 1000: only ".into(),
        ),
        (
            format!("{TEMPLATES}\n{cloud}count = 1\nhi = [0.005, 0.02, 0.02]\n"),
            "clump_clouds[0].hi[0] = 0.005: the box must be wider than the template's bounding sphere".into(),
        ),
        (
            format!("{TEMPLATES}\n{cloud}count = 1\nhi = [0.02, 0.02, 0.02]\nradius = 1.0\n"),
            "unknown field `radius`".into(),
        ),
        (
            format!("{TEMPLATES}\n{}count = 1\nhi = [0.02, 0.02, 0.02]\n", cloud.replace("2650.0", "0.0")),
            "clump_clouds[0].density = 0: must be finite and > 0".into(),
        ),
        (
            format!("{TEMPLATES}\n{}count = 1\nhi = [0.02, 0.02, 0.02]\n", cloud.replace("pair", "none")),
            "clump_clouds[0].template = \"none\": is not a template (known: pair, tri)".into(),
        ),
    ];
    for (text, want) in cases {
        let e = scenario(&text)
            .and_then(|s| s.validate())
            .unwrap_err()
            .to_string();
        assert!(e.contains(&want), "{text}\n→ {e}\nwanted {want}");
    }
}
