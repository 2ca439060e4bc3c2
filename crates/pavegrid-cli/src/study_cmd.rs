//! `pavegrid study`: gain-factor studies from the command line (the `triaxial::study` runner
//! on local threads; Python's `pavegrid.study` runs the same folders on Dask).
//!
//! - `study plan STUDY` lists the cases (key, genesis key, axis values) without running them;
//! - `study run STUDY [--out DIR] [--workers N]` runs what is not finished yet and writes the
//!   index, the gain factors (`gain.csv`, `gain.json`) and the modulus-model fits
//!   (`fit.json`, where the study has the points);
//! - `study gain DIR` and `study fit DIR` recompute those from a study folder;
//! - `study example` prints a study file.
//!
//! STUDY is a study file (TOML), a study folder (`study.json` inside: resume it), or the name of
//! a shipped study (`pavegrid study run table-6-7`; see `triaxial::study::SHIPPED`).
//! Exit codes: 0 every case done, 2 bad input, 3 some case failed (recorded in the index with
//! its error; the others are kept), 4 a file could not be written, 130 stopped by Ctrl-C
//! (finished cases kept).

use std::path::PathBuf;

use clap::{Args, Subcommand};
use triaxial::study::{
    CaseRecord, Event, GainRow, SideFit, Status, StudyArg, StudyDir, StudyRunOptions,
};

use crate::triaxial_cmd::{CmdError, finish as tx_finish};

/// `pavegrid study ...`.
#[derive(Subcommand, Debug)]
pub(crate) enum StudyCmd {
    /// List the cases of a study without running them.
    Plan {
        /// A study file, a study folder or a shipped study's name.
        study: String,
    },
    /// Run the study's unfinished cases (finished ones are kept), then write the index, the
    /// gain factors and the model fits.
    Run(RunArgs),
    /// Gain factors at matched porosity from a study folder: gain.csv, gain.json.
    Gain {
        /// The study folder (or a study file / shipped name: its default folder).
        study: String,
    },
    /// The MEPDG universal and k-θ models fitted to a study's moduli: fit.json.
    Fit {
        /// The study folder (or a study file / shipped name: its default folder).
        study: String,
    },
    /// The report page of a study folder: report.html (self-contained: inline SVG, no network).
    Report {
        /// The study folder (or a study file / shipped name: its default folder).
        study: String,
        /// Where to write it [default: <folder>/report.html].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print an example study file.
    Example,
}

/// `pavegrid study run`.
#[derive(Args, Debug)]
pub(crate) struct RunArgs {
    /// A study file, a study folder or a shipped study's name.
    study: String,
    /// Output folder [default: pavegrid-out/study/<name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Cases run at once [default: the cores].
    #[arg(long)]
    workers: Option<usize>,
    /// Engine threads per case [default: 1; results do not depend on it].
    #[arg(long, default_value_t = 1)]
    threads_per_case: usize,
}

/// Opens a folder for `gain` / `fit` / `report`: a folder, or the default folder of a file or
/// name.
fn open_done(study: &str) -> Result<StudyDir, CmdError> {
    Ok(StudyArg::locate(study)?.open()?)
}

fn axes_text(r: &CaseRecord) -> String {
    crate::study_report::axes_text(r)
}

/// Writes gain.csv / gain.json and fit.json; prints the gain table. Returns the gains and fits.
fn write_results(
    dir: &StudyDir,
    records: &[CaseRecord],
) -> Result<(Vec<GainRow>, Vec<SideFit>), CmdError> {
    let rows = dir.write_gain(records)?;
    if rows.is_empty() {
        println!(
            "no gain factors: the study needs finished cases with and without a grid in one condition (axis `{}`)",
            dir.plan.study.gain.grid_axis
        );
    } else {
        println!(
            "gain factors at matched porosity ({} % bootstrap interval, {} resamples):",
            (rows[0].confidence * 100.0).round(),
            rows[0].resamples
        );
        println!(
            "{:<40} {:>5} {:>9} {:>7} {:>9} {:>9} {:>7} {:>17} {:>7}",
            "condition", "cycle", "target", "n*", "Mr grid", "Mr none", "gain", "interval", "seeds"
        );
        for r in &rows {
            let cond = r
                .condition
                .iter()
                .map(|(k, v)| format!("{k}={v}"))
                .collect::<Vec<_>>()
                .join(" ");
            println!(
                "{:<40} {:>5} {:>9.3e} {:>7.4}{} {:>8.1} {:>9.1} {:>7.3} {:>8.3}-{:<8.3}{} {:>3}/{:<3}",
                cond,
                r.cycle,
                r.target,
                r.porosity,
                if r.matched { " " } else { "*" },
                r.mr_grid / 1e6,
                r.mr_no_grid / 1e6,
                r.gain,
                r.interval[0],
                r.interval[1],
                if r.bounded { " " } else { "!" },
                r.grid.replicates,
                r.no_grid.replicates
            );
        }
        if rows.iter().any(|r| !r.matched) {
            println!(
                "* the two curves do not overlap in porosity: the gain is extrapolated between their mean porosities"
            );
        }
        if rows.iter().any(|r| !r.bounded) {
            println!(
                "! unbounded: in some resamples a refitted curve's M_r at n* is not positive, so the two numbers are not a confidence interval (more seeds or a wider porosity sweep needed; nonpositive_resamples in gain.csv)"
            );
        }
    }
    let fits = dir.write_fits(records)?;
    Ok((rows, fits))
}

fn print_fits(dir: &StudyDir, records: &[CaseRecord]) -> Result<(), CmdError> {
    let fits = dir.write_fits(records)?;
    if fits.is_empty() {
        println!(
            "no fit: each side (grid / no grid) needs finished stress-controlled or strain-controlled cases at ≥ 3 (k-θ) or ≥ 4 (universal) stress states"
        );
    }
    for f in &fits {
        println!(
            "{:<8} {:<10} k1 {:>10.4} k2 {:>8.4} k3 {:>8.4} R² {:.4} ({} points)",
            if f.grid { "grid" } else { "no grid" },
            f.fit.model,
            f.fit.k1,
            f.fit.k2,
            f.fit.k3,
            f.fit.r_squared,
            f.fit.points
        );
    }
    println!("wrote {}", dir.path.join("fit.json").display());
    Ok(())
}

/// A line above the bar, or on standard error when the bar is hidden (not a terminal).
fn say(b: &indicatif::ProgressBar, line: String) {
    if b.is_hidden() {
        eprintln!("{line}");
    } else {
        b.println(line);
    }
}

/// Runs a `study` subcommand; returns the exit code.
pub(crate) fn study(cmd: &StudyCmd) -> i32 {
    tx_finish(study_inner(cmd))
}

fn study_inner(cmd: &StudyCmd) -> Result<i32, CmdError> {
    match cmd {
        StudyCmd::Example => {
            print!("{}", triaxial::study::EXAMPLE_TOML);
            Ok(0)
        }
        StudyCmd::Plan { study } => {
            let plan = StudyArg::locate(study)?.plan()?;
            println!(
                "study {:?}: {} cases, {} geneses",
                plan.study.name,
                plan.cases.len(),
                plan.geneses().len()
            );
            for c in &plan.cases {
                let axes = c
                    .axes
                    .iter()
                    .map(|(k, v)| format!("{k}={v}"))
                    .collect::<Vec<_>>()
                    .join(" ");
                println!("{}  {}  {}", c.key, c.genesis_key, axes);
            }
            Ok(0)
        }
        StudyCmd::Run(a) => {
            let dir = StudyDir::resolve(&a.study, a.out.as_deref())?;
            let options = StudyRunOptions {
                workers: a
                    .workers
                    .unwrap_or_else(|| StudyRunOptions::default().workers),
                threads_per_case: a.threads_per_case,
            };
            let bar = std::sync::Mutex::new(None::<indicatif::ProgressBar>);
            let stop = || crate::interrupt::requested();
            let t0 = std::time::Instant::now();
            let res = dir.run(&options, &stop, &mut |e| match e {
                Event::Start {
                    geneses,
                    cases,
                    done,
                } => {
                    eprintln!(
                        "study {:?} in {}: {} cases ({} done before), {} geneses to run, {} workers",
                        dir.plan.study.name,
                        dir.path.display(),
                        dir.plan.cases.len(),
                        done,
                        geneses,
                        options.workers
                    );
                    *bar.lock().expect("bar") = Some(crate::progress::items(
                        (geneses + cases) as u64,
                        "geneses + cases",
                    ));
                }
                Event::Genesis(g) => {
                    if let Some(b) = bar.lock().expect("bar").as_ref() {
                        b.inc(1);
                        if g.status != Status::Done {
                            say(
                                b,
                                format!(
                                    "genesis {} failed: {}",
                                    g.key,
                                    g.error.clone().unwrap_or_default()
                                ),
                            );
                        } else {
                            say(
                                b,
                                format!(
                                    "genesis {}: {} grains, porosity {:.4} ({:.1} s)",
                                    g.key, g.grains, g.porosity, g.seconds
                                ),
                            );
                        }
                    }
                }
                Event::Case(c) => {
                    if let Some(b) = bar.lock().expect("bar").as_ref() {
                        b.inc(1);
                        let line = match c.status {
                            Status::Done => format!(
                                "{} {}: porosity {:.4}, M_r {} MPa ({:.1} s)",
                                c.key,
                                axes_text(c),
                                c.porosity,
                                c.cycles
                                    .iter()
                                    .map(|x| format!("{:.1}", x.resilient_modulus / 1e6))
                                    .collect::<Vec<_>>()
                                    .join(" / "),
                                c.genesis_seconds + c.test_seconds
                            ),
                            _ => format!(
                                "{} {}: FAILED: {}",
                                c.key,
                                axes_text(c),
                                c.error.clone().unwrap_or_default()
                            ),
                        };
                        say(b, line);
                    }
                }
            });
            if let Some(b) = bar.lock().expect("bar").take() {
                b.finish_and_clear();
            }
            let records = match res {
                Ok(r) => r,
                Err(e) => {
                    if matches!(e, triaxial::Error::Stopped { .. }) {
                        eprintln!(
                            "stopped; finished cases are kept in {} (run again to go on)",
                            dir.path.display()
                        );
                    }
                    return Err(e.into());
                }
            };
            let done = records.iter().filter(|r| r.status == Status::Done).count();
            let failed = records
                .iter()
                .filter(|r| r.status == Status::Failed)
                .count();
            let (gains, fits) = write_results(&dir, &records)?;
            crate::study_report::write_study_report(&dir, &records, &gains, &fits, None)?;
            println!(
                "{done} of {} cases done, {failed} failed, in {:.1} s; wrote {}/{{index.csv, index.json, gain.csv, gain.json, fit.json, report.html}}",
                records.len(),
                t0.elapsed().as_secs_f64(),
                dir.path.display()
            );
            Ok(if failed > 0 { 3 } else { 0 })
        }
        StudyCmd::Gain { study } => {
            let dir = open_done(study)?;
            let records = dir.write_index()?;
            write_results(&dir, &records)?;
            println!("wrote {}/{{gain.csv, gain.json}}", dir.path.display());
            Ok(0)
        }
        StudyCmd::Report { study, out } => {
            let dir = open_done(study)?;
            let records = dir.write_index()?;
            let gains = triaxial::study::gain_factors(&records, &dir.plan.study.gain);
            let fits = triaxial::study::fit_records(&records);
            let path = crate::study_report::write_study_report(
                &dir,
                &records,
                &gains,
                &fits,
                out.as_deref(),
            )?;
            println!("wrote {}", path.display());
            Ok(0)
        }
        StudyCmd::Fit { study } => {
            let dir = open_done(study)?;
            let records = dir.write_index()?;
            print_fits(&dir, &records)?;
            Ok(0)
        }
    }
}
