//! Files: a specimen as HDF5 (its model as a dem-core checkpoint, the spec, grid and genesis
//! report as attributes), a test as HDF5 (samples and per-cycle results as labelled datasets,
//! the inputs and results as attributes, the final state as a checkpoint), CSV and JSON.
//! Every file is written atomically (a temporary file, then a rename), so a failed run never
//! leaves a truncated file or destroys an earlier one.

use std::path::Path;

use dem_core::Model;
use dem_core::checkpoint::{Table, read_attribute, write_results};

use crate::error::{Error, Result};
use crate::genesis::{GenesisReport, Specimen};
use crate::spec::SpecimenSpec;
use crate::test::{SAMPLE_LABELS, TestResult};
use crate::vessel::VesselWalls;

fn json<T: serde::Serialize>(v: &T) -> Result<String> {
    serde_json::to_string(v).map_err(|e| Error::Config {
        source_name: "<json>".into(),
        message: e.to_string(),
    })
}

fn parse<T: serde::de::DeserializeOwned>(path: &Path, name: &str, text: &str) -> Result<T> {
    serde_json::from_str(text).map_err(|e| Error::File {
        path: path.to_path_buf(),
        message: format!("attribute `{name}`: {e}"),
    })
}

/// Column labels of the genesis mean-stress history (the memo's Figure 21).
pub const GENESIS_HISTORY_LABELS: [&str; 3] = [
    "model_cycle",
    "mean_stress_walls_pa",
    "mean_stress_measured_pa",
];

fn specimen_attributes(s: &Specimen) -> Result<Vec<(String, String)>> {
    Ok(vec![
        ("pavegrid_kind".into(), "triaxial specimen".into()),
        ("spec_toml".into(), s.spec.to_toml_string()?),
        ("genesis_report".into(), json(&s.report)?),
        ("grid".into(), json(&s.grid)?),
        ("vessel_walls".into(), json(&s.walls)?),
    ])
}

fn history_table(r: &GenesisReport) -> Table {
    Table {
        name: "genesis_mean_stress".into(),
        labels: GENESIS_HISTORY_LABELS
            .iter()
            .map(|s| s.to_string())
            .collect(),
        rows: r.mean_stress_history.iter().map(|r| r.to_vec()).collect(),
    }
}

/// Writes a specimen (the end of genesis) to `path`: `Specimen::load` reads it back, and a
/// test on the loaded specimen gives the same bits as one on the specimen in memory.
///
/// # Errors
/// [`Error::Engine`] for a file that cannot be written.
pub fn save_specimen(s: &Specimen, path: &Path) -> Result<()> {
    write_results(
        path,
        &s.model,
        &specimen_attributes(s)?,
        &[history_table(&s.report)],
    )?;
    Ok(())
}

/// Reads a specimen written by [`save_specimen`] (or the final state of a test file, which
/// carries the same attributes).
///
/// # Errors
/// [`Error::Engine`] for a missing or unreadable file, [`Error::File`] for a file that is not a
/// pavegrid specimen.
pub fn load_specimen(path: &Path) -> Result<Specimen> {
    let get = |name: &str| -> Result<String> {
        read_attribute(path, name)?.ok_or_else(|| Error::File {
            path: path.to_path_buf(),
            message: format!("not a pavegrid triaxial specimen (no `{name}` attribute)"),
        })
    };
    let spec = SpecimenSpec::from_toml(
        &get("spec_toml")?,
        &format!("{}: spec_toml", path.display()),
    )?;
    let report: GenesisReport = parse(path, "genesis_report", &get("genesis_report")?)?;
    let grid = parse(path, "grid", &get("grid")?)?;
    let walls: VesselWalls = parse(path, "vessel_walls", &get("vessel_walls")?)?;
    let model = Model::load(path)?;
    Ok(Specimen {
        spec,
        model,
        grid,
        walls,
        report,
    })
}

/// Column labels of the per-cycle table.
pub const CYCLE_LABELS: [&str; 17] = [
    "cycle",
    "target",
    "stress_controlled",
    "resilient_modulus_pa",
    "unloading_tangent_pa",
    "loading_secant_pa",
    "deviator_start_pa",
    "deviator_peak_pa",
    "deviator_end_pa",
    "strain_start",
    "strain_peak",
    "strain_end",
    "recoverable_strain",
    "permanent_strain",
    "hysteresis_energy_j_m3",
    "volumetric_strain_peak",
    "dilation_onset",
];

fn cycle_rows(r: &TestResult) -> Vec<Vec<f64>> {
    r.cycles
        .iter()
        .map(|c| {
            vec![
                c.cycle as f64,
                c.target,
                if c.stress_controlled { 1.0 } else { 0.0 },
                c.resilient_modulus,
                c.unloading_tangent,
                c.loading_secant,
                c.deviator_start,
                c.deviator_peak,
                c.deviator_end,
                c.strain_start,
                c.strain_peak,
                c.strain_end,
                c.recoverable_strain,
                c.permanent_strain,
                c.hysteresis_energy,
                c.volumetric_strain_peak,
                c.dilation_onset.unwrap_or(f64::NAN),
            ]
        })
        .collect()
}

/// Writes a test to `path`: datasets `samples`, `cycles` and `genesis_mean_stress` (each with
/// a `labels` attribute), attributes `spec_toml`, `genesis_report`, `test_result` (JSON of the
/// per-cycle results and the test's scalars), and the specimen's final state under
/// `checkpoint` (so [`load_specimen`] reads the file too).
///
/// # Errors
/// [`Error::Engine`] for a file that cannot be written.
pub fn save_test(s: &Specimen, r: &TestResult, path: &Path) -> Result<()> {
    let mut attrs = specimen_attributes(s)?;
    attrs[0].1 = "triaxial test".into();
    let mut summary = r.clone();
    summary.samples.clear();
    attrs.push(("test_result".into(), json(&summary)?));
    let tables = [
        Table {
            name: "samples".into(),
            labels: SAMPLE_LABELS.iter().map(|s| s.to_string()).collect(),
            rows: r.samples.iter().map(|row| row.to_vec()).collect(),
        },
        Table {
            name: "cycles".into(),
            labels: CYCLE_LABELS.iter().map(|s| s.to_string()).collect(),
            rows: cycle_rows(r),
        },
        history_table(&s.report),
    ];
    write_results(path, &s.model, &attrs, &tables)?;
    Ok(())
}

fn csv(labels: &[&str], rows: &[Vec<f64>]) -> String {
    let mut out = labels.join(",");
    out.push('\n');
    for r in rows {
        let cells: Vec<String> = r.iter().map(|v| format!("{v:e}")).collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// The samples as CSV (header [`SAMPLE_LABELS`]).
pub fn samples_csv(r: &TestResult) -> String {
    let rows: Vec<Vec<f64>> = r.samples.iter().map(|x| x.to_vec()).collect();
    csv(&SAMPLE_LABELS, &rows)
}

/// The per-cycle results as CSV (header [`CYCLE_LABELS`]).
pub fn cycles_csv(r: &TestResult) -> String {
    csv(&CYCLE_LABELS, &cycle_rows(r))
}

/// Writes `text` to `path` atomically.
///
/// # Errors
/// [`Error::Engine`] for a file that cannot be written.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    dem_core::write_atomic(path, text.as_bytes())?;
    Ok(())
}

/// Writes one snapshot of `model` into `dir` (created if missing): `{label}_balls.vtp` (every ball,
/// grains and grid, with velocity, force and group) and `{label}_contacts.vtp` (the contact forces as
/// lines between the ball centres: the force chains), each written atomically. The hook of
/// [`crate::triaxial_test_with_snapshots`] calls this as `write_snapshot(dir, label, model)` in the
/// CLI's `triaxial --snapshots` and Python's `triaxial_test(..., snapshots=dir)`.
///
/// # Errors
/// [`Error::File`] for a folder that cannot be made; [`Error::Engine`] for a file that cannot be
/// written.
pub fn write_snapshot(dir: &Path, label: &str, model: &Model) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::File {
        path: dir.to_path_buf(),
        message: e.to_string(),
    })?;
    model.write_balls_vtp(&dir.join(format!("{label}_balls.vtp")))?;
    model.write_contacts_vtp(&dir.join(format!("{label}_contacts.vtp")))?;
    Ok(())
}
