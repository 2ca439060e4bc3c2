//! The two-grain test problem of the hill memo (reference report lines 2920-3060, §2.1,
//! Eq. 22-27 and Figures 9-16): every published number as a test. The problems and the published
//! values live in `dem_core::validation` (shared with `pavegrid demo`); each check carries its
//! tolerance (1e-4 relative: the report prints five digits; 1e-3 for the dashpots) and citation.

use dem_core::contact_model::{LinearProps, ModelProps};
use dem_core::validation;
use pavegrid_suite::{assert_checks, rel};

#[test]
fn linear_two_grains_end_of_stage_b() {
    assert_checks(&validation::linear_two_grains().unwrap());
}

/// The shear force lies along s = +x only, and the top grain is pushed up by −F_n.
#[test]
fn linear_two_grains_force_direction() {
    let (mut m, bottom, top) = validation::two_grains(ModelProps::Linear(
        LinearProps::new(29e9, 1.0).friction(0.4),
    ))
    .unwrap();
    validation::stage_a(&mut m, top).unwrap();
    validation::stage_b(&mut m, top).unwrap();
    let f = m.contact_between(bottom, top).unwrap().unwrap().force_on_b;
    assert!(f.y.abs() < 1e-9 * f.x, "F_st = {}", f.y);
    assert!(
        rel(f.z, 1.8221e4) < 1e-4,
        "normal force on the top grain = {}",
        f.z
    );
    // The bottom grain receives the opposite force.
    let g = m.contact_between(top, bottom).unwrap().unwrap().force_on_b;
    assert_eq!(g, -f);
}

#[test]
fn hill_two_grains_end_of_stage_b() {
    assert_checks(&validation::hill_two_grains().unwrap());
}

#[test]
fn hill_dashpots() {
    assert_checks(&validation::hill_dashpots().unwrap());
}

#[test]
fn hill_moisture_sequence() {
    let (checks, _) = validation::hill_moisture().unwrap();
    assert_checks(&checks);
}
