//! Mesh walls in a model: against analytic walls, across edges and vertices, in motion.

use super::MeshWall;
use crate::contact_model::{HillProps, LinearProps, ModelProps};
use crate::generate::RandomCloud;
use crate::math::v3;
use crate::{BallSpec, Fixity, Model, SimParams};

/// A flat square of `n × n` quads in the plane through `origin` spanned by `u` and `v`.
fn square(origin: [f64; 3], u: [f64; 3], v: [f64; 3], n: u32) -> MeshWall {
    MeshWall::grid_rectangle("square", origin, u, v, n, n).unwrap()
}

const SIDE: f64 = 0.06;
const HEIGHT: f64 = 0.2;

/// A settling packing of 700 hill grains with friction in a box: six plane walls
/// (`meshes = false`) or six mesh squares in the same planes, each larger than its face and
/// tessellated into 4 × 4 quads (`meshes = true`).
fn packing(meshes: bool) -> Model {
    let mut m = Model::new(SimParams {
        gravity: [0.0, 0.0, -2.0e4],
        local_damping: 0.7,
        time_step: crate::TimeStep::Fixed(1.5e-6),
        ..Default::default()
    })
    .unwrap();
    if meshes {
        for (name, w) in MeshWall::cuboid_faces([0.0; 3], [SIDE, SIDE, HEIGHT], 0.05, 4).unwrap() {
            m.add_mesh_wall(name, "wall", w).unwrap();
        }
    } else {
        m.add_cuboid_vessel([0.0; 3], [SIDE, SIDE, HEIGHT]).unwrap();
    }
    let cloud = RandomCloud {
        count: 700,
        radius_min: 3.0e-3,
        radius_max: 4.5e-3,
        density: 2650.0,
        lo: [0.0; 3],
        hi: [SIDE, SIDE, HEIGHT],
        group: "grain".into(),
        seed: 5,
        max_attempts: 100_000,
    };
    m.add_balls(&cloud.generate().unwrap()).unwrap();
    let hill = HillProps::new(29e9, 0.15)
        .friction(0.4)
        .damping_constant(0.3);
    m.set_contact_model("grain", "grain", ModelProps::Hill(hill.clone()))
        .unwrap();
    m.set_contact_model("grain", "wall", ModelProps::Hill(hill.friction(0.3)))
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

/// Issue 11: "a packing in a box of six mesh planes and in a box of six plane walls gives the
/// same contact forces to 1e-12 relative over 10⁴ cycles". Here they are the same bits: for an
/// axis-aligned face the mesh's distance, normal and contact point are the plane wall's numbers,
/// and a ball's mesh pairs are gathered where its wall contacts are. Every ball's position,
/// velocity, spin, force and moment are compared at 2,500-cycle steps, and every wall's load
/// (to 1e-12: it is summed in other chunks).
///
/// The step is fixed: with the automatic step the two differ in the last bits, because open
/// contacts enter the estimate (hill gives them the stiffness at δ = 2e-4 R): a plane wall's
/// along its normal, a mesh pair without a touching contact on every axis.
#[test]
fn a_box_of_mesh_squares_gives_the_plane_walls_bits() {
    let mut planes = packing(false);
    let mut meshes = packing(true);
    for round in 0..4 {
        planes.cycle(2500).unwrap();
        meshes.cycle(2500).unwrap();
        assert!(
            bits(&planes) == bits(&meshes),
            "round {round}: the ball states differ"
        );
        // The wall loads are sums over chunks of contacts (plane walls) or of pairs (meshes),
        // chunked differently: the same to rounding.
        for w in 0..6 {
            let (fw, fm) = (planes.wall_force(w), meshes.mesh_load(w).force);
            assert!(
                (fw - fm).norm() <= 1e-12 * fw.norm(),
                "round {round}, wall {w}: {fw:?} vs {fm:?}"
            );
        }
        assert_eq!(planes.time().to_bits(), meshes.time().to_bits());
    }
    // The test is not empty: the packing has settled onto the floor and presses the walls.
    let floor = meshes.mesh_load(4);
    let weight: f64 = meshes.balls().mass.iter().sum::<f64>() * 2.0e4;
    assert!(floor.contacts > 20, "{} floor contacts", floor.contacts);
    assert!(
        (floor.force.z + weight).abs() < 0.2 * weight,
        "floor load {} vs weight {weight}",
        -floor.force.z
    );
    assert!(meshes.mesh_load(0).contacts > 5);
    assert!(meshes.mesh_contacts().len() > 100);
}

/// One linear ball driven at a constant velocity (translation fixed) across a flat plane of
/// 8 × 8 quads, diagonally so that it crosses edges and passes through vertices: one contact
/// all along (no double force), the normal force exactly constant, and the friction force, once
/// at the slip limit, constant to the last bits (the shear history follows the contact across
/// every edge: a contact started afresh would have no shear force).
#[test]
fn a_ball_sliding_across_edges_and_vertices_feels_one_steady_contact() {
    // 2 m/s along the diagonal for 0.35 s: from (0.1, 0.1) to (0.8, 0.8), along the quads'
    // diagonal edges and through the vertices at 0.125, 0.25, ….
    slide(sliding_ball(), [2.0, 2.0, 0.0], [0.8, 0.8], 6);
    // At (2, 1) m/s from (0.1, 0.1) to (0.8, 0.45): across edges of all three directions.
    slide(sliding_ball(), [2.0, 1.0, 0.0], [0.8, 0.45], 12);
}

/// A ball of radius 0.02 m overlapping an 8 × 8-quad unit plate by 0.1 mm at (0.1, 0.1), its
/// translation and rotation fixed (it moves at the velocity it is given), linear with μ = 0.5.
fn sliding_ball() -> Model {
    let mut m = Model::new(SimParams {
        gravity: [0.0; 3],
        local_damping: 0.0,
        time_step: crate::TimeStep::Fixed(1e-6),
        ..Default::default()
    })
    .unwrap();
    let plate = square([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 8);
    m.add_mesh_wall("plate", "plate", plate).unwrap();
    let r = 0.02;
    let id = m
        .add_ball(&BallSpec {
            position: [0.1, 0.1, r - 1e-4],
            radius: r,
            density: 2650.0,
            group: "ball".into(),
            velocity: [0.0; 3],
            spin: [0.0; 3],
        })
        .unwrap();
    m.set_fixity(id, Fixity::new([true; 3], [true; 3])).unwrap();
    let lin = LinearProps::new(1e8, 1.0).friction(0.5);
    m.set_contact_model("ball", "plate", ModelProps::Linear(lin))
        .unwrap();
    m
}

fn slide(mut m: Model, v: [f64; 3], end: [f64; 2], features: usize) {
    let id = m.ball_ids()[0];
    m.set_velocity(id, v).unwrap();
    let mut fz = None;
    let mut ft: Option<f64> = None;
    let mut crossings = std::collections::BTreeSet::new();
    let steps = 350_000 / 500;
    for s in 0..steps {
        m.cycle(500).unwrap();
        let load = m.mesh_load(0);
        let slots = &m.mesh_contacts().linear_bm.slots;
        assert_eq!(slots.len(), 1, "one pair");
        assert_eq!(slots[0].len(), 1, "step {s}: {} contacts", slots[0].len());
        crossings.insert(format!("{:?}", slots[0][0].feature));
        assert_eq!(load.contacts, 1);
        let f = load.force;
        let z = fz.get_or_insert(f.z);
        assert_eq!(f.z.to_bits(), z.to_bits(), "step {s}: normal force moved");
        let t = (f.x * f.x + f.y * f.y).sqrt();
        if s > 2 {
            let t0 = *ft.get_or_insert(t);
            assert!((t - t0).abs() <= 1e-12 * t0, "step {s}: shear {t} vs {t0}");
            assert!((t - 0.5 * f.z.abs()).abs() <= 1e-9 * t, "at the slip limit");
        }
    }
    assert!(
        crossings.len() >= features,
        "it met {} features: {crossings:?}",
        crossings.len()
    );
    let x = m.balls().pos[0];
    assert!(
        (x.x - end[0]).abs() < 1e-9 && (x.y - end[1]).abs() < 1e-9,
        "{x:?}"
    );
}

/// A plate moving up lifts a ball resting on it; a plate spinning about its centre drags a ball
/// resting off-centre with the surface velocity ω × (p − q); the reported load and moment are
/// the ball's reaction about the plate's reference point.
#[test]
fn a_moving_and_spinning_plate_carries_a_ball() {
    let setup = || {
        let mut m = Model::new(SimParams {
            gravity: [0.0, 0.0, -9.81],
            local_damping: 0.0,
            ..Default::default()
        })
        .unwrap();
        let plate = square([-0.5, -0.5, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 4);
        m.add_mesh_wall("plate", "plate", plate).unwrap();
        let lin = LinearProps {
            normal_damping: 0.7,
            shear_damping: 0.7,
            ..LinearProps::new(1e7, 1.0).friction(0.8)
        };
        m.set_contact_model("*", "plate", ModelProps::Linear(lin))
            .unwrap();
        let id = m
            .add_ball(&BallSpec::new([0.2, 0.0, 0.01], 0.01, 2650.0))
            .unwrap();
        // No rolling: the ball follows the surface by friction alone.
        m.set_fixity(id, Fixity::new([false; 3], [true; 3]))
            .unwrap();
        m
    };
    // Resting: the load is the weight, the moment about the plate centre (0, 0, 0) is
    // (p − q) × F with p ≈ (0.2, 0, 0).
    let mut m = setup();
    m.cycle(40_000).unwrap();
    let w = m.balls().mass[0] * 9.81;
    let l = m.mesh_load(0);
    assert!((l.force.z + w).abs() < 1e-6 * w, "{:?} vs {w}", l.force);
    assert!((l.moment.y - 0.2 * w).abs() < 1e-5 * w, "{:?}", l.moment);
    assert!(l.moment.x.abs() < 1e-6 * w);
    // Moving up at 0.1 m/s for 0.2 s: the ball rides 0.02 m up.
    let z0 = m.balls().pos[0].z;
    m.set_mesh_motion("plate", [0.0, 0.0, 0.1], [0.0; 3], None)
        .unwrap();
    m.cycle((0.2 / m.time_step()).round() as u64).unwrap();
    let dz = m.balls().pos[0].z - z0;
    assert!((dz - 0.02).abs() < 2e-4, "rose {dz}");
    assert!((m.mesh_walls()[0].displacement()[2] - 0.02).abs() < 1e-3 * 0.02);
    // Spinning about z at 1 rad/s: the ball (0.2 m from the axis, friction 0.8) follows the
    // surface at 0.2 m/s tangentially.
    let mut m = setup();
    m.cycle(40_000).unwrap();
    m.set_mesh_motion("plate", [0.0; 3], [0.0, 0.0, 1.0], Some([0.0; 3]))
        .unwrap();
    let t0 = m.time();
    m.cycle((0.5 / m.time_step()).round() as u64).unwrap();
    let turned = m.time() - t0;
    let b = m.balls();
    let (p, v) = (b.pos[0], b.vel[0]);
    let rho = (p.x * p.x + p.y * p.y).sqrt();
    let surface = v3([0.0, 0.0, 1.0]).cross(&p);
    assert!(
        (v - v3([surface.x, surface.y, 0.0])).norm() < 0.02 * 0.2,
        "ball velocity {v:?}, surface {surface:?}"
    );
    assert!((rho - 0.2).abs() < 0.01, "at {rho} m from the axis");
    // The plate turned by ω t: its corner at (0.5, 0.5, 0) is now rotated about z by that.
    let wall = m.mesh_walls()[0].wall();
    let (c, s) = (turned.cos(), turned.sin());
    let want = [0.5 * (c - s), 0.5 * (s + c), 0.0];
    let corner = (0..wall.num_vertices() as u32)
        .map(|k| wall.world_vertex(k))
        .any(|x| (0..3).all(|k| (x[k] - want[k]).abs() < 1e-9));
    assert!(corner, "the plate's corner did not turn by {turned} rad");
}

/// Bad input names the field.
#[test]
fn mesh_wall_errors_name_what_is_wrong() {
    let mut m = Model::new(SimParams::default()).unwrap();
    let sq = || square([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1);
    m.add_mesh_wall("a", "plate", sq()).unwrap();
    let e = m.add_mesh_wall("a", "plate", sq()).unwrap_err().to_string();
    assert!(
        e.contains("mesh_walls[1].name") && e.contains("unique"),
        "{e}"
    );
    let e = m.add_mesh_wall("", "plate", sq()).unwrap_err().to_string();
    assert!(e.contains("name"), "{e}");
    let e = m
        .set_mesh_motion("b", [0.0; 3], [0.0; 3], None)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown mesh wall `b`") && e.contains("known: a"),
        "{e}"
    );
    let e = m
        .set_mesh_motion("a", [f64::NAN, 0.0, 0.0], [0.0; 3], None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("mesh_wall.velocity"), "{e}");
}

/// A checkpoint of a packing lifted by a rising, spinning mesh floor restarts bitwise: the
/// meshes (pose, motion), the pairs with their candidates and carried contacts, the outputs and
/// the loads are all in the file.
#[test]
fn a_model_with_mesh_walls_restarts_bitwise() {
    let mut m = packing(true);
    m.cycle(3000).unwrap();
    m.set_mesh_motion(
        "z_lo",
        [0.0, 0.0, 0.5],
        [0.0, 0.0, 20.0],
        Some([0.03, 0.03, 0.0]),
    )
    .unwrap();
    m.cycle(1500).unwrap();
    let dir = std::env::temp_dir().join(format!("pavegrid-mesh-ckpt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("m.h5");
    m.save(&path).unwrap();
    let mut r = Model::load(&path).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(r.mesh_walls().len(), 6);
    assert_eq!(r.mesh_contacts().len(), m.mesh_contacts().len());
    m.cycle(1500).unwrap();
    r.cycle(1500).unwrap();
    assert!(bits(&m) == bits(&r), "the restart left the original run");
    for k in 0..6 {
        let (a, b) = (m.mesh_load(k), r.mesh_load(k));
        assert_eq!(a.force.map(f64::to_bits), b.force.map(f64::to_bits));
        assert_eq!(a.moment.map(f64::to_bits), b.moment.map(f64::to_bits));
        let (pa, pb) = (
            m.mesh_walls()[k].wall().pose(),
            r.mesh_walls()[k].wall().pose(),
        );
        assert_eq!(pa, pb);
    }
    // The floor rose and carried contacts whose features it kept across the restart.
    assert!(m.mesh_walls()[4].displacement()[2] > 1e-3);
    assert!(m.mesh_load(4).contacts > 20, "{}", m.mesh_load(4).contacts);
}

/// Scenario files: a `[[mesh_walls]]` entry from vertices and triangles is placed and moved as
/// it says; bad entries name the field.
#[test]
fn scenario_mesh_walls_are_built_and_bad_ones_named() {
    let base = "[[mesh_walls]]\nname = \"lid\"\nvertices = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]\ntriangles = [[0, 1, 2]]\n";
    let s = crate::scenario::Scenario::from_toml(
        &format!("{base}translation = [0.0, 0.0, 0.5]\nrotation_deg = [0.0, 0.0, 90.0]\nvelocity = [0.0, 0.0, -1.0]\n"),
        "t.toml",
    )
    .unwrap();
    let m = s.build().unwrap();
    let w = &m.mesh_walls()[0];
    assert_eq!(w.group, "wall");
    assert_eq!(w.velocity(), [0.0, 0.0, -1.0]);
    let p = w.wall().world_vertex(1); // (1, 0, 0) turned 90° about z, lifted 0.5
    assert!((p[0]).abs() < 1e-12 && (p[1] - 1.0).abs() < 1e-12 && (p[2] - 0.5).abs() < 1e-12);
    let cases = [
        (format!("{base}file = \"x.stl\"\n"), "mesh_walls[0].file"),
        (
            "[[mesh_walls]]\nname = \"lid\"\n".to_string(),
            "give a mesh file or vertices and triangles",
        ),
        (format!("{base}weld_tolerance = -1.0\n"), "mesh_walls[0].weld_tolerance"),
        (format!("{base}smooth_angle = 95.0\n"), "mesh_walls[0].smooth_angle"),
        (
            "[[mesh_walls]]\nname = \"lid\"\nvertices = [[0.0, 0.0, 0.0]]\ntriangles = [[0, 1, 2]]\n"
                .to_string(),
            "mesh_walls[0].triangles[0]",
        ),
        (
            format!("{base}\n[[stages]]\nname = \"s\"\ncycles = 1\nmesh_servos = [{{ mesh = \"lid\", axis = [0.0, 0.0, 0.0], target_force = 1.0 }}]\n"),
            "stages[0].mesh_servos[0].axis",
        ),
        (
            format!("{base}\n[[stages]]\nname = \"s\"\ncycles = 1\nremove_walls = [\"lid\"]\n"),
            "wall",
        ),
        (
            "[start]\ncheckpoint = \"/nonexistent/x.h5\"\n".to_string(),
            "/nonexistent/x.h5",
        ),
        (
            "[start]\ncheckpoint = \"x.h5\"\n[simulation]\ngravity = [0.0, 0.0, -9.81]\n".to_string(),
            "must be left out when the run starts from a checkpoint",
        ),
        (
            format!("{base}\n[[stages]]\nname = \"s\"\ncycles = 1\nmesh_motions = [{{ mesh = \"lit\" }}]\n"),
            "unknown mesh wall `lit`",
        ),
    ];
    for (text, want) in cases {
        let e = crate::scenario::Scenario::from_toml(&text, "t.toml")
            .and_then(|s| s.validate())
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{text}\n→ {e}");
    }
}

/// A ball just above a mesh plate (within the skin, not touching) already limits the automatic
/// step, as an open plane-wall contact does: its pair counts its fresh stiffness.
#[test]
fn a_ball_near_a_mesh_limits_the_time_step_before_it_touches() {
    let mut m = Model::new(SimParams {
        gravity: [0.0; 3],
        skin: Some(2e-3),
        ..Default::default()
    })
    .unwrap();
    let plate = square([-0.5, -0.5, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 2);
    m.add_mesh_wall("plate", "plate", plate).unwrap();
    m.add_ball(&BallSpec::new([0.0, 0.0, 0.0105], 0.01, 2650.0))
        .unwrap();
    let lin = LinearProps::new(1e8, 1.0);
    m.set_contact_model("*", "plate", ModelProps::Linear(lin))
        .unwrap();
    m.cycle(1).unwrap();
    assert_eq!(m.mesh_load(0).contacts, 0, "not touching");
    let (limit, who) = m.stable_time_step();
    // k_n = k_s = A E*/L = π r² E* / r against a wall (κ* = 1); the limit is the rotational
    // one, √(I / (k_s r²)) = √(0.4 m / k_s) (a plane wall's open contact gives the same about
    // its two in-plane axes).
    let r: f64 = 0.01;
    let kn = std::f64::consts::PI * r * 1e8;
    let want = (0.4 * m.balls().mass[0] / kn).sqrt();
    assert!((limit - want).abs() < 1e-12 * want, "{limit} vs {want}");
    assert_eq!(who, m.ball_ids()[0]);
}

/// Issue 11: "a servo on its normal force". A plate (a tessellated square) above a ball lying
/// on a plane floor is pressed down by a servo to 5 N: the plate's load, the floor's reaction
/// and the ball's contact sums all reach 5 N, and a checkpoint keeps the servo (restart
/// bitwise).
#[test]
fn a_mesh_servo_presses_a_plate_to_its_target_force() {
    let setup = || {
        let mut m = Model::new(SimParams {
            local_damping: 0.7,
            ..Default::default()
        })
        .unwrap();
        m.add_wall(crate::wall::Wall::plane("floor", [0.0; 3], [0.0, 0.0, 1.0]))
            .unwrap();
        m.add_ball(&BallSpec::new([0.0, 0.0, 0.01], 0.01, 2650.0))
            .unwrap();
        let plate = square([-0.05, -0.05, 0.0205], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0], 4);
        m.add_mesh_wall("plate", "plate", plate).unwrap();
        let lin = ModelProps::Linear(LinearProps::new(1e8, 1.0));
        m.set_contact_model("ball", "wall", lin.clone()).unwrap();
        m.set_contact_model("ball", "plate", lin).unwrap();
        let mut s = crate::MeshServo::new("plate", [0.0, 0.0, -2.0], 5.0);
        s.max_velocity = 0.1;
        m.set_mesh_servo(s).unwrap();
        m
    };
    let mut m = setup();
    m.cycle(3000).unwrap();
    let dir = std::env::temp_dir().join(format!("pavegrid-mesh-servo-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("servo.h5");
    m.save(&path).unwrap();
    let mut r = Model::load(&path).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(r.mesh_servos(), m.mesh_servos());
    m.cycle(7000).unwrap();
    r.cycle(7000).unwrap();
    assert_eq!(bits(&m), bits(&r), "the restart differs");
    let l = m.mesh_load(0);
    assert!(
        (l.force.z - 5.0).abs() < 1e-6 * 5.0,
        "plate load {:?}",
        l.force
    );
    assert!((m.wall_force(0).z.abs() - 5.0).abs() < 1e-6 * 5.0);
    assert!((m.balls().force[0].norm()).abs() < 1e-6 * 5.0);
    // The contact table lists the ball's pair with the plate: its force on the plate, the
    // normal from the ball towards the plate, the overlap.
    let t = m.contact_table();
    let k = t
        .wall
        .iter()
        .position(|w| w.as_deref() == Some("plate"))
        .expect("a plate row");
    assert_eq!(t.ball2[k], None);
    assert!(t.active[k] && t.gap[k] < 0.0);
    assert!(
        (t.force[k][2] - l.force.z).abs() < 1e-12,
        "{:?}",
        t.force[k]
    );
    assert!((t.normal[k][2] - 1.0).abs() < 1e-12, "{:?}", t.normal[k]);
    assert_eq!(t.wall.len(), 2);
    // Removed, the plate keeps the servo's last velocity (here ~0: it had converged).
    let s = m.remove_mesh_servo("plate").unwrap();
    assert_eq!(s.target_force, 5.0);
    assert!(m.mesh_servos().is_empty());
    // Bad input names the field.
    let e = m
        .set_mesh_servo(crate::MeshServo::new("plate", [0.0; 3], 1.0))
        .unwrap_err();
    assert!(e.to_string().contains("mesh_servo.axis"), "{e}");
    let e = m
        .set_mesh_servo(crate::MeshServo::new("nope", [0.0, 0.0, 1.0], 1.0))
        .unwrap_err();
    assert!(e.to_string().contains("nope"), "{e}");
}
