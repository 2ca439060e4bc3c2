//! Studies: many specimens, one question — how much does the grid stiffen the base?
//!
//! A study file ([`StudySpec`], TOML) names a base specimen and axes to vary; it expands into
//! cases ([`Plan`]), each one genesis + test keyed by a hash of its inputs. [`StudyDir`] runs
//! them into a folder, resumably (finished cases are never recomputed, failed and interrupted
//! ones run again, a changed input is a new case), shares a genesis between the cases that
//! differ only in moisture and test, and writes an index (`index.csv`, `index.json`). From the
//! index: gain factors at matched porosity with bootstrap intervals ([`gain`]) and the MEPDG
//! universal and k-θ models ([`universal`]).
//!
//! The same folder is run by the CLI (`pavegrid study run`, local threads) and by Python's
//! Dask runner (`pavegrid.study.run`, any Dask cluster): both call [`StudyDir::run_genesis`]
//! and [`StudyDir::run_case`], and a case's bits do not depend on who ran it.

pub mod gain;
pub mod run;
pub mod select;
pub mod spec;
pub mod universal;

pub use gain::{Curve, GainRow, gain_csv, gain_factors};
pub use run::{
    CaseRecord, CycleSummary, Event, GenesisRecord, Status, StudyArg, StudyDir, StudyRunOptions,
    index_csv,
};
pub use select::{
    condition_text, parse_conditions, parse_season_conditions, row_text, select_gain,
    select_season_gains, value_text,
};
pub use spec::{
    AXIS_ALIASES, Case, FORMAT, GainSpec, PartSpec, Plan, StudySpec, case_key, genesis_key,
};
pub use universal::{
    ModulusFit, ModulusPoint, NCHRP_1_28A_NINE, SideFit, fit_k_theta, fit_records, fit_universal,
};

/// The studies shipped with pavegrid, by name (the TOML files in `crates/triaxial/studies/`).
pub const SHIPPED: [(&str, &str); 7] = [
    ("example", include_str!("../../studies/example.toml")),
    ("demo", include_str!("../../studies/demo.toml")),
    ("table-6-7", include_str!("../../studies/table-6-7.toml")),
    (
        "table-6-7-small",
        include_str!("../../studies/table-6-7-small.toml"),
    ),
    ("nchrp-nine", include_str!("../../studies/nchrp-nine.toml")),
    (
        "size-effect",
        include_str!("../../studies/size-effect.toml"),
    ),
    (
        "material-effect",
        include_str!("../../studies/material-effect.toml"),
    ),
];

/// A complete example study file (`pavegrid study example`).
pub const EXAMPLE_TOML: &str = SHIPPED[0].1;

/// The text of a shipped study.
pub fn shipped(name: &str) -> Option<&'static str> {
    SHIPPED
        .iter()
        .find(|(n, _)| *n == name || n.replace('-', "_") == name)
        .map(|(_, t)| *t)
}

/// serde helpers: NaN is written as JSON `null` and read back as NaN.
pub(crate) mod nan {
    use serde::{Deserialize, Deserializer};

    /// Reads a number or `null` (NaN).
    pub fn de<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}
