//! # triaxial
//!
//! The laboratory of pavegrid: grain-size distributions ([`gradation`]), material genesis by
//! boundary contraction with an embedded geogrid ([`mod@genesis`]), moisture, and load-unload
//! triaxial tests with the resilient modulus per cycle ([`mod@test`]), on dem-core and geogrid.
//!
//! ```text
//! SpecimenSpec (TOML | preset) ─► genesis() ─► Specimen (model + grid + GenesisReport)
//!                                                  │  save / load (HDF5)
//!                                                  ▼
//!                              triaxial_test() ─► TestResult (samples, CycleResult: M_r, …)
//! ```
//!
//! The procedure follows the pavement-design memo (reference report lines 2363-2382 for genesis,
//! 2486-2496 for the test) and the hill memo §2.3 (lines 3071-3124); every choice the memos leave
//! open is stated where it is made (measurement spheres in [`vessel::measurement_spheres`], the
//! C5Q gradation in [`gradation::Gradation::preset`], the presets in
//! [`spec::SpecimenSpec::preset`], the platen ramp and the modulus in [`mod@test`]).
//!
//! Library code never prints: progress reaches an observer ([`genesis::StageProgress`]) that
//! may stop the run ([`Error::Stopped`]); a stage that does not converge within its cycle limit
//! is [`Error::NotConverged`], with the model as it was handed back by [`genesis_observed`] (and
//! left in the specimen by [`triaxial_test_observed`]), so nothing reached is lost. Results are
//! bitwise identical at any thread count and across a restart through [`io::save_specimen`] /
//! [`io::load_specimen`] (`tests/small.rs`).
//!
//! # Measured
//!
//! | what (test) | published | pavegrid |
//! | --- | --- | --- |
//! | AG grains, porosity, grain-grain contacts (`tests/ag.rs`) | ≈ 550, 0.379, 1362 | 549, 0.382, 1385 |
//! | AG resilient modulus, one cycle to 1 % at 1 MPa | 239 MPa | 238.6 MPa (at half the rate 237.5) |
//! | AG_SS20 grains, porosity, contacts, grid-grain contacts, bonds (`tests/ag_ss20.rs`) | ≈ 550, 0.379, 1328, 421, 2388 | 549, 0.374, 1371, 411, 2388 |
//! | AG_SS20 grid strain energy at the end of genesis | 4.4 J | 4.48 J |
//! | AG_SS20 resilient modulus, 1 % at 0.2 /s (AG at the same rate) | similar to AG | 239.1 MPa (241.4) |
//!
//! # Where the memo is silent
//!
//! - n_c is relative to the whole initial vessel volume; with the same seed a grid specimen draws
//!   the same grains (549 for AG), where the memo lowers n_c to 0.427 for the same count.
//! - Step 3's "mean stress near zero" is the whole-vessel contact (Love-Weber) mean stress ≤ ε_p
//!   P_m; the cloud is calmed every 10 cycles (PFC's `calm`) while it relaxes.
//! - The unbalanced-force ratio is dem-core's mean |unbalanced force| / mean |contact force|.
//! - The strain rate (0.05 /s by default: halving it changes the AG modulus by 0.5 %) and the
//!   platen ramp (5 % of a leg).
//! - With a grid, dem-core's overlap guard is raised to [`genesis::GRID_OVERLAP_RATIO`] of the
//!   smaller radius: the memo's grid-grain contacts (E*_gg = 500 MPa on ~1 mm grid balls) are soft.
//!
//! # Example
//!
//! ```no_run
//! use triaxial::{SpecimenSpec, RunOptions, genesis, triaxial_test};
//! let spec = SpecimenSpec::preset("ag")?;
//! let mut specimen = genesis(&spec, &RunOptions::default())?;
//! println!("{} grains, porosity {:.3}", specimen.report.grains, specimen.report.porosity);
//! let result = triaxial_test(&mut specimen)?;
//! println!("M_r = {:.0} MPa", result.cycles[0].resilient_modulus / 1e6);
//! # Ok::<(), triaxial::Error>(())
//! ```

pub mod error;
pub mod genesis;
pub mod gradation;
pub mod io;
pub mod published;
pub mod shape;
pub mod spec;
pub mod study;
pub mod test;
pub mod vessel;

pub use error::{Error, Result};
pub use genesis::{GenesisReport, RunOptions, Specimen, StageProgress, genesis, genesis_observed};
pub use gradation::Gradation;
pub use spec::{CycleSpec, SpecimenSpec, TestSpec};
pub use test::{
    CycleResult, TestResult, triaxial_test, triaxial_test_observed, triaxial_test_with_snapshots,
};
