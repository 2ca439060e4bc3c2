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

/// A unit cube [0, 1]³ as OBJ text (the triangles of `fill.rs`'s test cuboid, 1-based).
const CUBE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";

/// A fresh folder under the system's temporary one.
fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("pavegrid-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `mesh = "cube.obj"` (relative to the scenario file) gives the pebbles and mass properties of
/// `ClumpTemplate::from_mesh` on the same file with the same options, to the bit; `diameter`
/// scales that template; a clump of it weighs density × the union's volume.
#[test]
fn a_scenario_template_from_a_mesh_is_from_mesh_on_the_same_file() {
    use crate::clump::FillOptions;
    use crate::mesh::{MeshWall, WeldTolerance};
    let dir = temp_dir("mesh-template");
    std::fs::write(dir.join("cube.obj"), CUBE_OBJ).unwrap();
    let text = "[[clump_templates]]\nname = \"cube\"\nmesh = \"cube.obj\"\nmax_pebbles = 6\ncoverage = 0.9\n\n\
[[clump_templates]]\nname = \"small\"\nmesh = \"cube.obj\"\nmax_pebbles = 6\ncoverage = 0.9\ndiameter = 5e-3\n\n\
[[clumps]]\ntemplate = \"small\"\norigin = [0.0, 0.0, 0.0]\ndensity = 2650.0\n";
    let path = dir.join("s.toml");
    std::fs::write(&path, text).unwrap();
    let s = Scenario::from_file(&path).unwrap();
    assert_eq!(
        s.clump_templates[0].mesh.as_deref(),
        Some(&*dir.join("cube.obj"))
    );
    let t = s.clump_templates[0].build("t").unwrap();
    let mesh = MeshWall::read(&dir.join("cube.obj"), WeldTolerance::default()).unwrap();
    let opts = FillOptions {
        max_pebbles: 6,
        coverage: 0.9,
        ..FillOptions::default()
    };
    let want = super::ClumpTemplate::from_mesh(&mesh, &opts, "t").unwrap();
    assert_eq!(t.pebbles(), want.template.pebbles());
    assert_eq!(t.mass_properties(), want.template.mass_properties());
    assert_eq!(t.pebbles().len(), 6);
    // The fill's own mass method by default: the cap quadrature at 1e-6.
    assert_eq!(t.mass_properties().source, super::MassSource::CapQuadrature);
    let small = s.clump_templates[1].build("t").unwrap();
    assert!((small.equivalent_diameter() - 5e-3).abs() < 1e-15);
    let scale = small.pebbles()[0].radius / t.pebbles()[0].radius;
    assert!((scale - 5e-3 / t.equivalent_diameter()).abs() < 1e-15 * scale);
    let m = s.build().unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(m.clump_count(), 1);
    assert_eq!(m.ball_count(), 6);
    let mass = m.clump(m.clump_ids()[0]).unwrap().mass();
    let v = small.mass_properties().volume;
    assert!((mass - 2650.0 * v).abs() < 1e-14 * mass, "{mass}");
}

/// A mesh template's bad entries name the field: both or neither of `pebbles` and `mesh`, a
/// fill option with pebbles, each fill option out of range, a missing file (named).
#[test]
fn bad_mesh_templates_name_the_field() {
    let dir = temp_dir("bad-mesh-template");
    std::fs::write(dir.join("cube.obj"), CUBE_OBJ).unwrap();
    let cube = dir.join("cube.obj").display().to_string();
    let mesh = |extra: &str| format!("[[clump_templates]]\nname = \"c\"\nmesh = {cube:?}\n{extra}");
    let cases = [
        (
            mesh("pebbles = [[0.0, 0.0, 0.0, 1.0]]\n"),
            "clump_templates[0].mesh = given with pebbles: give either `pebbles` or `mesh`, not both".to_string(),
        ),
        (
            "[[clump_templates]]\nname = \"c\"\ndiameter = 1.0\n".into(),
            "clump_templates[0].pebbles = none: give `pebbles` (rows x, y, z, r) or `mesh`".into(),
        ),
        (
            "[[clump_templates]]\nname = \"c\"\npebbles = [[0.0, 0.0, 0.0, 1.0]]\nmax_pebbles = 3\n".into(),
            "clump_templates[0].max_pebbles = given: is a fill option: only with `mesh`".into(),
        ),
        (mesh("resolution = 3\n"), "clump_templates[0].resolution = 3: must be in [4, 200]".into()),
        (mesh("resolution = 201\n"), "clump_templates[0].resolution = 201: must be in [4, 200]".into()),
        (mesh("resolution = -5\n"), "clump_templates[0].resolution = -5: must be in [4, 200]".into()),
        (mesh("coverage = 0.0\n"), "clump_templates[0].coverage = 0: must be in (0, 1]".into()),
        (mesh("coverage = 1.5\n"), "clump_templates[0].coverage = 1.5: must be in (0, 1]".into()),
        (mesh("max_pebbles = 0\n"), "clump_templates[0].max_pebbles = 0: must be >= 1".into()),
        (mesh("max_pebbles = -1\n"), "clump_templates[0].max_pebbles = -1: must be >= 1".into()),
        (mesh("min_radius = 1.0\n"), "clump_templates[0].min_radius = 1: must be in [0, 1)".into()),
        (mesh("min_radius = -0.1\n"), "clump_templates[0].min_radius = -0.1: must be in [0, 1)".into()),
        (mesh("tolerance = 1.0\n"), "clump_templates[0].tolerance = 1: must be in [1e-14, 1e-2]".into()),
        (mesh("diameter = -1.0\n"), "clump_templates[0].diameter = -1: must be finite and > 0".into()),
        (mesh("weld = 1.0\n"), "unknown field `weld`".into()),
        (
            "[[clump_templates]]\nname = \"c\"\nmesh = \"/nonexistent/stone.stl\"\n".into(),
            "/nonexistent/stone.stl".into(),
        ),
    ];
    for (text, want) in cases {
        let e = scenario(&text)
            .and_then(|s| s.validate())
            .unwrap_err()
            .to_string();
        assert!(e.contains(&want), "{text}\n→ {e}\nwanted {want}");
    }
    // An open surface (the cube less its top) is named as the template's mesh.
    let open: String = CUBE_OBJ
        .lines()
        .filter(|l| *l != "f 5 6 7" && *l != "f 5 7 8")
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(dir.join("open.obj"), open).unwrap();
    let text = format!(
        "[[clump_templates]]\nname = \"c\"\nmesh = {:?}\n",
        dir.join("open.obj").display().to_string()
    );
    let e = scenario(&text)
        .and_then(|s| s.validate())
        .unwrap_err()
        .to_string();
    std::fs::remove_dir_all(&dir).ok();
    assert!(
        e.contains("clump_templates[0].mesh") && e.contains("closed surface"),
        "{e}"
    );
}
