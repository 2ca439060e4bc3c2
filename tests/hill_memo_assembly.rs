//! The 27-grain assembly of the hill memo (reference report lines 3070-3080, §2.2, Figure 17):
//! at static equilibrium the force on the bottom wall equals the weight W = 0.368 N (1e-3).

use dem_core::validation;
use pavegrid_suite::assert_checks;

#[test]
fn assembly_bottom_wall_carries_the_weight() {
    let (checks, m) = validation::assembly_27().unwrap();
    assert_checks(&checks);
    // Nothing touches the side walls or the lid.
    for name in ["x_lo", "x_hi", "y_lo", "y_hi", "z_hi"] {
        assert_eq!(
            m.wall_force(m.wall_index(name).unwrap()).norm(),
            0.0,
            "{name}"
        );
    }
}
