//! Bad input gets a clear error naming the field and the allowed range; a run that fails loses
//! nothing already written (issue: negative radius, Poisson's ratio ≥ 0.5, damping factor
//! outside [0, 1], unknown TOML key, NaN position, time step above the stable limit).

use dem_core::contact_model::{HillProps, ModelProps};
use dem_core::scenario::{Scenario, run_stages};
use dem_core::{BallSpec, Error, Model, SimParams, TimeStep};

fn message(e: &Error) -> String {
    e.to_string()
}

#[test]
fn negative_radius() {
    let mut m = Model::new(SimParams::default()).unwrap();
    let e = m
        .add_balls(&[
            BallSpec::new([0.0; 3], 1e-3, 2650.0),
            BallSpec::new([1.0, 0.0, 0.0], -1e-3, 2650.0),
        ])
        .unwrap_err();
    assert!(matches!(e, Error::InvalidParameter { .. }));
    assert_eq!(
        message(&e),
        "balls[1].radius = -0.001: must be finite and > 0"
    );
    assert_eq!(m.ball_count(), 0, "all or nothing");
}

#[test]
fn nan_position() {
    let mut m = Model::new(SimParams::default()).unwrap();
    let e = m
        .add_ball(&BallSpec::new([0.0, f64::NAN, 0.0], 1e-3, 2650.0))
        .unwrap_err();
    assert_eq!(
        message(&e),
        "balls[0].position = [0, NaN, 0]: every component must be finite"
    );
}

#[test]
fn poisson_ratio_at_or_above_one_half() {
    let mut m = Model::new(SimParams::default()).unwrap();
    for nu in [0.5, 0.7] {
        let e = m
            .set_contact_model("g", "g", ModelProps::Hill(HillProps::new(29e9, nu)))
            .unwrap_err();
        assert_eq!(
            message(&e),
            format!("contact_models[g, g].poisson_ratio = {nu}: must be in (-1, 0.5)")
        );
    }
}

#[test]
fn damping_outside_zero_one() {
    let e = Model::new(SimParams {
        local_damping: 1.2,
        ..Default::default()
    })
    .err()
    .unwrap();
    assert_eq!(
        message(&e),
        "simulation.local_damping = 1.2: must be in [0, 1]"
    );
    let e = Model::new(SimParams {
        local_damping: -0.1,
        ..Default::default()
    })
    .err()
    .unwrap();
    assert_eq!(
        message(&e),
        "simulation.local_damping = -0.1: must be in [0, 1]"
    );
    let mut m = Model::new(SimParams::default()).unwrap();
    let e = m
        .set_contact_model(
            "g",
            "g",
            ModelProps::Hill(HillProps::new(29e9, 0.15).damping_constant(1.5)),
        )
        .unwrap_err();
    assert_eq!(
        message(&e),
        "contact_models[g, g].damping_constant = 1.5: must be in [0, 1]"
    );
}

#[test]
fn unknown_toml_keys() {
    let e =
        Scenario::from_toml("[simulation]\ngravty = [0.0, 0.0, -9.81]\n", "s.toml").unwrap_err();
    let msg = message(&e);
    assert!(matches!(e, Error::Config { .. }));
    assert!(msg.contains("gravty") && msg.starts_with("s.toml"), "{msg}");
    let e = Scenario::from_toml(
        "[[contact_models]]\nbetween = [\"a\", \"a\"]\nmodel = \"hill\"\nyoung_modulus = 1e9\npoisson_ratio = 0.2\nfrition = 0.4\n",
        "s.toml",
    )
    .unwrap_err();
    assert!(message(&e).contains("frition"), "{}", message(&e));
    let e = Scenario::from_toml(
        "[[contact_models]]\nbetween = [\"a\", \"a\"]\nmodel = \"hills\"\n",
        "s.toml",
    )
    .unwrap_err();
    assert!(message(&e).contains("hills"), "{}", message(&e));
}

fn stiff_pair(dt: f64) -> Model {
    let mut m = Model::new(SimParams {
        time_step: TimeStep::Fixed(dt),
        ..Default::default()
    })
    .unwrap();
    m.add_balls(&[
        BallSpec::new([0.0; 3], 5e-3, 2650.0).group("g"),
        BallSpec::new([9.9e-3, 0.0, 0.0], 5e-3, 2650.0).group("g"),
    ])
    .unwrap();
    m.set_contact_model("g", "g", ModelProps::Hill(HillProps::new(29e9, 0.15)))
        .unwrap();
    m
}

#[test]
fn time_step_above_the_stable_limit() {
    let mut m = stiff_pair(1e-3);
    let e = m.cycle(10).unwrap_err();
    match &e {
        Error::TimeStepTooLarge {
            dt, limit, ball, ..
        } => {
            assert_eq!(*dt, 1e-3);
            assert!(*limit < 1e-4 && *ball >= 1);
        }
        other => panic!("{other:?}"),
    }
    assert!(
        message(&e).starts_with("time_step = 1e-3 s: must be <= the stable limit"),
        "{}",
        message(&e)
    );
    assert_eq!(m.cycle_count(), 0, "nothing ran");
    // A small enough step runs.
    stiff_pair(1e-7).cycle(10).unwrap();
}

/// A scenario that checkpoints, then goes unstable in its second stage: the error names the
/// problem, and the checkpoint and the first stage's files are intact and readable.
#[test]
fn a_failed_run_keeps_what_was_written() {
    let dir = std::env::temp_dir().join(format!("pavegrid-bad-run-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let toml = r#"
[simulation]
time_step = 1e-7
local_damping = 0.0

[[balls]]
position = [0.0, 0.0, 0.0]
radius = 5e-3
density = 2650.0
group = "g"

[[balls]]
position = [9.9e-3, 0.0, 0.0]
radius = 5e-3
density = 2650.0
group = "g"

[[contact_models]]
between = ["g", "g"]
model = "hill"
young_modulus = 29e9
poisson_ratio = 0.15

[output]
checkpoint_every = 100

[[stages]]
name = "calm"
cycles = 300

[[stages]]
name = "too_big_a_step"
cycles = 300
simulation = { time_step = 1e-3, local_damping = 0.0 }
"#;
    let sc = Scenario::from_toml(toml, "inline").unwrap();
    let mut m = sc.build().unwrap();
    let e = run_stages(&sc, &mut m, &dir, |_, _| true).unwrap_err();
    assert!(matches!(e, Error::TimeStepTooLarge { .. }), "{e}");
    let ck = Model::load(&dir.join("checkpoint.h5")).unwrap();
    assert_eq!(ck.cycle_count(), 300);
    assert_eq!(
        Model::load(&dir.join("calm.h5")).unwrap().cycle_count(),
        300
    );
    assert!(dir.join("balls_calm.vtp").exists());
    assert!(!dir.join("too_big_a_step.h5").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn unknown_names_list_the_known_ones() {
    let mut m = Model::new(SimParams::default()).unwrap();
    m.add_cuboid_vessel([0.0; 3], [1.0; 3]).unwrap();
    let e = m.set_wall_velocity("top", [0.0; 3], 0.0).unwrap_err();
    assert_eq!(
        message(&e),
        "unknown wall `top` (known: x_lo, x_hi, y_lo, y_hi, z_lo, z_hi)"
    );
}

/// Contact properties can be changed for one pair of groups, for `"*"`, or for all; an unknown
/// group or property is an error that changes nothing.
#[test]
fn contact_properties_by_group() {
    let mut m = Model::new(SimParams {
        time_step: TimeStep::Fixed(1e-7),
        ..Default::default()
    })
    .unwrap();
    let a1 = m
        .add_ball(&BallSpec::new([0.0; 3], 5e-3, 2650.0).group("a"))
        .unwrap();
    let a2 = m
        .add_ball(&BallSpec::new([9.99e-3, 0.0, 0.0], 5e-3, 2650.0).group("a"))
        .unwrap();
    let b1 = m
        .add_ball(&BallSpec::new([-9.99e-3, 0.0, 0.0], 5e-3, 2650.0).group("b"))
        .unwrap();
    m.set_contact_model(
        "*",
        "*",
        ModelProps::Hill(HillProps::new(29e9, 0.15).friction(0.4)),
    )
    .unwrap();
    m.cycle(1).unwrap();
    let mu = |m: &Model, x, y| {
        m.contact_between(x, y)
            .unwrap()
            .unwrap()
            .get("friction")
            .unwrap()
    };
    assert_eq!(
        m.set_contact_property("hill", Some(("b", "a")), "friction", 0.1)
            .unwrap(),
        1
    );
    assert_eq!((mu(&m, a1, a2), mu(&m, a1, b1)), (0.4, 0.1));
    assert_eq!(
        m.set_contact_property("hill", Some(("a", "*")), "friction", 0.2)
            .unwrap(),
        2
    );
    assert_eq!((mu(&m, a1, a2), mu(&m, a1, b1)), (0.2, 0.2));
    let e = m
        .set_contact_property("hill", Some(("a", "c")), "friction", 0.3)
        .unwrap_err();
    assert_eq!(message(&e), "unknown group `c` (known: a, b)");
    let e = m
        .set_contact_property("hill", None, "frictio", 0.3)
        .unwrap_err();
    assert!(message(&e).contains("frictio"), "{}", message(&e));
    let e = m
        .set_contact_property("hill", None, "friction", -1.0)
        .unwrap_err();
    assert!(message(&e).contains("friction = -1"), "{}", message(&e));
    assert_eq!(
        (mu(&m, a1, a2), mu(&m, a1, b1)),
        (0.2, 0.2),
        "nothing changed"
    );
}
