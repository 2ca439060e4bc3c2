//! `pavegrid run scenario.toml`.

use dem_core::checkpoint::write_results;
use dem_core::scenario::{Scenario, run_stages};
use dem_core::{Error, Result};
use std::path::{Path, PathBuf};

pub(crate) fn run(
    path: &Path,
    out: Option<PathBuf>,
    threads: Option<usize>,
    check: bool,
    start: Option<PathBuf>,
) -> Result<i32> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let mut scenario = Scenario::from_file(path)?;
    if let Some(c) = start {
        scenario.start = Some(dem_core::scenario::Start { checkpoint: c });
    }
    scenario.validate()?;
    if check {
        println!("{}: ok ({} stages)", path.display(), scenario.stages.len());
        return Ok(0);
    }
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "run".into());
    let out = out.unwrap_or_else(|| PathBuf::from("pavegrid-out").join(stem));
    let mut model = scenario.build()?;
    model.set_threads(threads)?;
    let bars: Vec<_> = scenario
        .stages
        .iter()
        .map(|s| crate::progress::bar(s.cycles, &s.name))
        .collect();
    let result = run_stages(&scenario, &mut model, &out, |k, p| {
        if p.done % 64 == 0 || p.done == p.total {
            bars[k].set_position(p.done);
        }
        true
    });
    for b in &bars {
        b.finish();
    }
    let summaries = match result {
        Ok(s) => s,
        Err(e) => {
            eprintln!(
                "the run stopped; files already written in {} are kept",
                out.display()
            );
            return Err(e);
        }
    };
    for s in &summaries {
        println!(
            "stage {:<16} {:>9} cycles, stopped by {:<9} kinetic energy {:.3e} J, unbalanced ratio {:.3e}",
            s.name, s.cycles, s.stopped_by, s.kinetic_energy, s.unbalanced_ratio
        );
    }
    let attrs = vec![
        (
            "program".to_string(),
            format!("pavegrid {} run", env!("CARGO_PKG_VERSION")),
        ),
        ("scenario".to_string(), text),
        (
            "stages".to_string(),
            serde_json::to_string(&summaries).unwrap_or_default(),
        ),
    ];
    write_results(&out.join("results.h5"), &model, &attrs, &[])?;
    println!("wrote {}", out.join("results.h5").display());
    Ok(0)
}
