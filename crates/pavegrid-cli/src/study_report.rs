//! The report page of a study (`pavegrid study report`, and the specimen part of `pavegrid
//! demo`): the cases, the Mr–porosity view with both fitted curves and the matched porosity,
//! the gain factors with their intervals, q–ε_a curves read back from the cases' HDF5 files,
//! and the modulus-model fits.

use std::path::{Path, PathBuf};

use triaxial::study::{CaseRecord, GainRow, SideFit, Status, StudyDir};

use crate::html::{Cell, Figure, Page, Plot, Series, Style, Table};

/// Colours of the two sides.
pub(crate) const GRID_COLOUR: &str = "#d62728";
/// Colour of the specimens without a grid.
pub(crate) const PLAIN_COLOUR: &str = "#1f77b4";

/// An axis value as a reader wants it: text without quotes, a grid preset with its size.
pub(crate) use triaxial::study::value_text;

pub(crate) fn axes_text(r: &CaseRecord) -> String {
    r.axes
        .iter()
        .map(|(k, v)| format!("{k}={}", value_text(v)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn condition_text(g: &GainRow) -> String {
    triaxial::study::condition_text(&g.condition, ", ", "(all cases)")
}

/// The cases table.
pub(crate) fn cases_table(records: &[CaseRecord]) -> Table {
    let n_cycles = records.iter().map(|r| r.cycles.len()).max().unwrap_or(0);
    let mut head: Vec<String> = ["case", "inputs", "status", "grid", "grains", "porosity"]
        .map(String::from)
        .to_vec();
    head.extend((1..=n_cycles).map(|k| format!("M_r {k} (MPa)")));
    head.push("seconds".into());
    let mut t = Table::new(head);
    for r in records {
        let mut row: Vec<Cell> = vec![
            Cell::new(&r.key[..8.min(r.key.len())]),
            Cell::new(axes_text(r)),
            Cell::new(r.status.as_str())
                .with_status(crate::html::Status::passed(r.status == Status::Done)),
            Cell::new(if r.grid { "yes" } else { "no" }),
            Cell::number(r.grains as f64, 0),
            Cell::number(r.porosity, 4),
        ];
        for k in 0..n_cycles {
            row.push(match r.cycles.get(k) {
                Some(c) => Cell::number(c.resilient_modulus / 1e6, 1),
                None => Cell::new(""),
            });
        }
        row.push(Cell::number(r.genesis_seconds + r.test_seconds, 1));
        t.row(row);
    }
    t
}

/// The gain table.
pub(crate) fn gain_table(rows: &[GainRow]) -> Table {
    let mut t = Table::new([
        "condition",
        "cycle",
        "target",
        "n*",
        "matched",
        "M_r grid (MPa)",
        "M_r no grid (MPa)",
        "gain",
        "interval",
        "points grid / none",
        "seeds grid / none",
    ]);
    for g in rows {
        t.row(vec![
            Cell::new(condition_text(g)),
            Cell::number(g.cycle as f64, 0),
            Cell::new(format!("{:.3e}", g.target)),
            Cell::number(g.porosity, 4),
            Cell::new(if g.matched {
                "yes"
            } else {
                "no (extrapolated)"
            })
            .with_status(crate::html::Status::passed(g.matched)),
            Cell::number(g.mr_grid / 1e6, 1),
            Cell::number(g.mr_no_grid / 1e6, 1),
            Cell::number(g.gain, 3),
            match g.unbounded_reason() {
                None => Cell::new(format!(
                    "{:.3} – {:.3} ({:.0} %)",
                    g.interval[0],
                    g.interval[1],
                    100.0 * g.confidence
                )),
                Some(why) => Cell::new(format!(
                    "unbounded: {why} (percentiles {:.3} – {:.3})",
                    g.interval[0], g.interval[1]
                ))
                .with_status(crate::html::Status::passed(false)),
            },
            Cell::new(format!(
                "{} / {}",
                g.grid.points.len(),
                g.no_grid.points.len()
            )),
            Cell::new(format!("{} / {}", g.grid.replicates, g.no_grid.replicates)),
        ]);
    }
    t
}

/// The Mr–porosity view of one gain row: both sides' points, their fitted lines, n* marked.
pub(crate) fn porosity_plot(g: &GainRow) -> Plot {
    let line = |c: &triaxial::study::Curve| {
        let (lo, hi) = (c.range[0].min(g.porosity), c.range[1].max(g.porosity));
        vec![(lo, c.at(lo) / 1e6), (hi, c.at(hi) / 1e6)]
    };
    let pts = |c: &triaxial::study::Curve| {
        c.points
            .iter()
            .map(|p| (p.0, p.1 / 1e6))
            .collect::<Vec<_>>()
    };
    let mut series = vec![
        Series::new("with grid", pts(&g.grid), Style::Markers, GRID_COLOUR),
        Series::new("with grid, fitted", line(&g.grid), Style::Line, GRID_COLOUR),
        Series::new("no grid", pts(&g.no_grid), Style::Markers, PLAIN_COLOUR),
        Series::new(
            "no grid, fitted",
            line(&g.no_grid),
            Style::Line,
            PLAIN_COLOUR,
        ),
    ];
    series.push(Series::new(
        format!(
            "matched porosity n* = {:.4}: gain {:.2}",
            g.porosity, g.gain
        ),
        vec![
            (g.porosity, g.mr_no_grid / 1e6),
            (g.porosity, g.mr_grid / 1e6),
        ],
        Style::Dashed,
        "#2ca02c",
    ));
    Plot {
        title: format!("M_r – porosity, cycle {} ({})", g.cycle, condition_text(g)),
        x_label: "porosity".into(),
        y_label: "resilient modulus (MPa)".into(),
        series,
    }
}

/// Axes fitted to the data (not through 0).
pub(crate) fn tight() -> crate::html::PlotOptions {
    crate::html::PlotOptions {
        x_axis: crate::html::Axis::linear().tight(),
        y_axis: crate::html::Axis::linear().tight(),
        ..Default::default()
    }
}

/// The q–ε_a curves of up to `limit` finished cases (read from their HDF5 files).
pub(crate) fn curves_plot(dir: &StudyDir, records: &[CaseRecord], limit: usize) -> Option<Plot> {
    const COLOURS: [&str; 8] = [
        "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf",
    ];
    let mut series = Vec::new();
    for r in records
        .iter()
        .filter(|r| r.status == Status::Done)
        .take(limit)
    {
        let path = dir.case_file(&r.key);
        let Ok(Some(t)) = dem_core::checkpoint::read_table(&path, "samples") else {
            continue;
        };
        let col = |name: &str| t.labels.iter().position(|l| l == name);
        let (Some(e), Some(q)) = (col("axial_strain"), col("deviator_stress_pa")) else {
            continue;
        };
        let pts: Vec<(f64, f64)> = t
            .rows
            .iter()
            .map(|row| (100.0 * row[e], row[q] / 1e3))
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect();
        let colour = COLOURS[series.len() % COLOURS.len()];
        series.push(Series::new(
            format!(
                "{} ({})",
                if r.grid { "grid" } else { "no grid" },
                axes_text(r)
            ),
            pts,
            if r.grid { Style::Line } else { Style::Dashed },
            colour,
        ));
    }
    (!series.is_empty()).then(|| Plot {
        title: "Deviator stress – axial strain".into(),
        x_label: "axial strain (%)".into(),
        y_label: "deviator stress q (kPa)".into(),
        series,
    })
}

/// The fits table.
pub(crate) fn fits_table(fits: &[SideFit]) -> Table {
    let mut t = Table::new(["side", "model", "k1", "k2", "k3", "R²", "points"]);
    for f in fits {
        t.row(vec![
            Cell::new(if f.grid { "grid" } else { "no grid" }),
            Cell::new(f.fit.model.clone()),
            Cell::number(f.fit.k1, 2),
            Cell::number(f.fit.k2, 4),
            Cell::number(f.fit.k3, 4),
            Cell::number(f.fit.r_squared, 4),
            Cell::number(f.fit.points as f64, 0),
        ]);
    }
    t
}

/// Adds a study's sections to `page`.
pub(crate) fn study_sections(
    page: &mut Page,
    dir: &StudyDir,
    records: &[CaseRecord],
    gains: &[GainRow],
    fits: &[SideFit],
) {
    let done = records.iter().filter(|r| r.status == Status::Done).count();
    let s = page.section("Gain factors at matched porosity");
    s.paragraph(format!(
        "Study {:?}: {} cases ({} done), {} geneses. For each condition the cases with and without the grid \
         form two M_r–porosity curves (a straight line over the levels of the porosity axis `{}`, else their \
         mean); the gain is their ratio at the middle of the porosities both cover, with a percentile \
         bootstrap interval that resamples the replicates (`{}`) within each porosity level.",
        dir.plan.study.name,
        records.len(),
        done,
        dir.plan.geneses().len(),
        dir.plan.study.gain.porosity_axis,
        dir.plan.study.gain.replicate_axis,
    ));
    if gains.is_empty() {
        s.paragraph(
            "No gain factor: no condition has finished cases both with and without a grid.",
        );
    } else {
        s.table(gain_table(gains));
    }
    if !gains.is_empty() {
        let s = page.section("M_r – porosity");
        // One plot per condition, at the last cycle (or the study's cycle).
        let mut seen = std::collections::BTreeSet::new();
        for g in gains.iter().rev() {
            let id = condition_text(g);
            if seen.insert(id) {
                s.figure(Figure::new(porosity_plot(g)).with_options(tight()).with_caption(format!(
                    "Cycle {}: points are the cases, lines the fits; the dashed segment is the gain at n*.",
                    g.cycle
                )));
            }
            if seen.len() >= 12 {
                s.paragraph("(the first 12 conditions are drawn; gain.csv holds them all)");
                break;
            }
        }
    }
    if let Some(p) = curves_plot(dir, records, 8) {
        page.section("Load-unload curves")
            .figure(Figure::new(p).with_caption(
                "q against ε_a of the first finished cases (grid: solid, no grid: dashed).",
            ));
    }
    let s = page.section("Cases");
    s.table(cases_table(records));
    if !fits.is_empty() {
        let s = page.section("Resilient-modulus models");
        s.paragraph(
            "M_r = k1 p_a (θ/p_a)^k2 (τ_oct/p_a + 1)^k3 (universal) and M_r = k1 p_a (θ/p_a)^k2 (k-θ), fitted \
             by least squares in log space to every cycle (σ3, q at the peak).",
        );
        s.table(fits_table(fits));
    }
}

/// Writes `report.html` of a study folder (or `out`) from its records, gains and fits; returns
/// its path.
pub(crate) fn write_study_report(
    dir: &StudyDir,
    records: &[CaseRecord],
    gains: &[GainRow],
    fits: &[SideFit],
    out: Option<&Path>,
) -> Result<PathBuf, triaxial::Error> {
    let mut page = Page::new(format!("pavegrid study {}", dir.plan.study.name));
    page.set_subtitle("Gain-factor study: specimens, resilient moduli, gain at matched porosity");
    study_sections(&mut page, dir, records, gains, fits);
    let s = page.section("Study file");
    s.code(
        toml::to_string_pretty(&dir.plan.study)
            .unwrap_or_else(|e| format!("(could not print the study: {e})")),
    );
    page.footer_item("program", format!("pavegrid {}", env!("CARGO_PKG_VERSION")));
    page.footer_item("folder", dir.path.display().to_string());
    let path = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| dir.path.join("report.html"));
    page.write(&path)?;
    Ok(path)
}
