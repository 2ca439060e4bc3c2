//! # triaxial
//!
//! The laboratory of pavegrid: grain-size distributions ([`gradation`]), material genesis by
//! boundary contraction with an embedded geogrid ([`genesis`]), moisture, and load-unload
//! triaxial tests with the resilient modulus per cycle ([`test`]), on dem-core and geogrid.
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
//! [`spec::SpecimenSpec::preset`], the platen ramp and the modulus in [`test`]).
//!
//! Library code never prints: progress reaches an observer ([`genesis::StageProgress`]).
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
pub mod spec;
pub mod test;
pub mod vessel;

pub use error::{Error, Result};
pub use genesis::{GenesisReport, RunOptions, Specimen, StageProgress, genesis, genesis_observed};
pub use gradation::Gradation;
pub use spec::{CycleSpec, SpecimenSpec, TestSpec};
pub use test::{CycleResult, TestResult, triaxial_test, triaxial_test_observed};
