//! `pavegrid genesis` and `pavegrid triaxial`: the `triaxial` crate from the command line.
//!
//! Both read a specimen file ([`triaxial::SpecimenSpec`]: `[vessel]`, `[material]`, `[packing]`,
//! optional `[grid]` and `[moisture]`, `[test]`; `--example` prints a complete one), or run a
//! preset of the report (`--preset`, default `ag`, said on standard error). `genesis` makes the
//! specimen and writes `specimen.h5` (the model as a checkpoint, the spec, grid and report as
//! attributes), `genesis.json`, `genesis_mean_stress.csv` (the memo's Figure 21) and VTK files of
//! the balls and contact forces; `triaxial` makes the specimen (or reads it, `--from
//! specimen.h5`), runs the test and writes `triaxial.h5` (samples and per-cycle results as
//! labelled datasets, the final state as a checkpoint), `samples.csv`, `cycles.csv`,
//! `triaxial.json` and the plots `deviator.svg` (q–ε_a with each cycle's modulus drawn as the
//! memo's Figure 27) and `volumetric.svg` (ε_v–ε_a). Each prints the report's figure beside the
//! computed one where the preset has one, and exits 1 when a figure is missed (`--no-check`:
//! exit 0 anyway).
//!
//! Errors: bad input exits 2 naming the field (prefixed by the file); a run that cannot go on
//! (a step that does not converge, an unstable run) exits 3 and keeps the state it reached in
//! `<out>/failed_state.h5`; a file that cannot be read or written exits 4.

use crate::error_class::Failure;
use crate::geogrid_cmd::{checks_json, program};
use crate::progress::Delayed;
use crate::svg::{Plot, Series, Style};
use clap::Args;
use dem_core::validation::Check;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;
use triaxial::{SpecimenSpec, StageProgress};

/// The input options of both subcommands.
#[derive(Args, Debug)]
pub(crate) struct Input {
    /// The specimen file (TOML; see --example). Without it: --preset.
    spec: Option<PathBuf>,
    /// A specimen of the report instead of a file [default: ag]; one of: ag, ag-wet, ag-ss20,
    /// ag-ss20-wet, c5n, c5n-wet, c5n-linear, c5n-linear-wet, c5b, c5b-wet, c5b-linear,
    /// c5b-linear-wet, c5q, c5q-moist, c5q-ss20, c5q-ss20-moist, ag-clump, ag-clump-ss20
    /// (AG with two-pebble clumps).
    #[arg(long, conflicts_with = "spec")]
    preset: Option<String>,
    /// Output folder (created) [default: pavegrid-out/<genesis|triaxial>/<name>].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores; results do not depend on it).
    #[arg(long)]
    threads: Option<usize>,
    /// Print a complete example specimen file (the memo's AG example) and exit.
    #[arg(long)]
    example: bool,
    /// Exit 0 even when a published figure is missed.
    #[arg(long)]
    no_check: bool,
}

/// `pavegrid genesis [spec.toml]`.
#[derive(Args, Debug)]
pub(crate) struct GenesisArgs {
    #[command(flatten)]
    input: Input,
}

/// `pavegrid triaxial [spec.toml | --from specimen.h5]`.
#[derive(Args, Debug)]
pub(crate) struct TriaxialArgs {
    #[command(flatten)]
    input: Input,
    /// Test a specimen written by `pavegrid genesis` (its spec's [moisture] and [test] apply,
    /// unless a spec file or preset is given too, whose [moisture] and [test] then replace them).
    #[arg(long, value_name = "SPECIMEN.h5")]
    from: Option<PathBuf>,
    /// Axial strain rate (1/s), overriding test.strain_rate.
    #[arg(long)]
    strain_rate: Option<f64>,
    /// Write VTK snapshots (balls with the grid, contact forces) into <out>/snapshots at the
    /// test's start and at every cycle's peak and end.
    #[arg(long)]
    snapshots: bool,
}

/// Why a subcommand failed: the one command-error type ([`crate::error_class::CmdError`]) over
/// `triaxial`'s error (also the study commands').
pub(crate) type CmdError = crate::error_class::CmdError<triaxial::Error>;

type CmdResult<T> = Result<T, CmdError>;

/// Prints the error of a subcommand and returns the exit code (0 on success).
pub(crate) fn finish(res: CmdResult<i32>) -> i32 {
    match res {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            if matches!(e.error, Failure::Lib(triaxial::Error::Stopped { .. }))
                && crate::interrupt::requested()
            {
                eprintln!("stopped by Ctrl-C; files written before it are kept");
                return crate::interrupt::EXIT;
            }
            e.exit_code()
        }
    }
}

/// The spec from the file or the preset, with where it came from.
fn load(sub: &str, input: &Input) -> CmdResult<(SpecimenSpec, Option<String>, String)> {
    match &input.spec {
        Some(path) => {
            let name = path.display().to_string();
            let text = std::fs::read_to_string(path).map_err(|e| {
                CmdError::from(dem_core::Error::Io {
                    path: path.clone(),
                    source: e,
                })
            })?;
            let spec = SpecimenSpec::from_toml(&text, &name).map_err(|error| CmdError {
                context: Some(name.clone()),
                error: Failure::Lib(error),
            })?;
            Ok((spec, Some(name.clone()), name))
        }
        None => {
            let preset = input.preset.clone().unwrap_or_else(|| "ag".into());
            let spec = SpecimenSpec::preset(&preset)?;
            if input.preset.is_none() {
                eprintln!(
                    "pavegrid {sub}: no specimen file given; running the report's AG example (--preset ag: \
                     550 grains of 14-20 mm in a 120 × 120 × 240 mm vessel at 1 MPa, memo §3.1)"
                );
            }
            Ok((spec, None, format!("preset {preset}")))
        }
    }
}

fn out_dir(input: &Input, sub: &str, name: &str) -> CmdResult<PathBuf> {
    let dir = input
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("pavegrid-out").join(sub).join(name));
    std::fs::create_dir_all(&dir).map_err(|e| {
        CmdError::from(dem_core::Error::Io {
            path: dir.clone(),
            source: e,
        })
    })?;
    Ok(dir)
}

/// A progress bar over a stage's cycle limit with the stage and its state as message.
fn observer(p: &Delayed) -> impl FnMut(&StageProgress) -> bool + Send + '_ {
    move |s: &StageProgress| {
        let bar = p.bar();
        bar.set_length(s.limit);
        bar.set_position(s.cycles);
        if s.axial_strain != 0.0 {
            bar.set_message(format!(
                "{}: ε_a = {:.4} %, σ_m = {:.4e} Pa",
                s.stage,
                100.0 * s.axial_strain,
                s.mean_stress
            ));
        } else {
            bar.set_message(format!(
                "{}: σ_m = {:.4e} Pa, ratio {:.2e}",
                s.stage, s.mean_stress, s.ratio
            ));
        }
        // Ctrl-C (crate::interrupt) stops the run at its next check.
        !crate::interrupt::requested()
    }
}

fn print_checks(checks: &[Check]) -> usize {
    if checks.is_empty() {
        return 0;
    }
    println!(
        "\n{:<18} {:<32} {:>5} {:>10} {:>12} {:>8} {:>6}  source",
        "specimen", "quantity", "unit", "published", "pavegrid", "error", "tol."
    );
    for c in checks {
        println!(
            "{:<18} {:<32} {:>5} {:>10} {:>12.4} {:>7.1} % {:>4.1} % {} {}",
            c.problem,
            c.quantity,
            c.unit,
            c.published,
            c.computed,
            100.0 * c.error(),
            100.0 * c.tolerance,
            if c.passes() { "ok" } else { "MISSED" },
            c.source
        );
    }
    let missed = checks.iter().filter(|c| !c.passes()).count();
    println!("{} published figures, {missed} missed", checks.len());
    missed
}

fn verdict(missed: usize, no_check: bool) -> i32 {
    match (missed, no_check) {
        (0, _) => 0,
        (_, true) => {
            println!("(--no-check: a missed figure does not change the exit code)");
            0
        }
        (_, false) => 1,
    }
}

fn print_genesis(s: &triaxial::Specimen, secs: f64) {
    let r = &s.report;
    println!(
        "genesis of {}: {} grains (n_c = {:.4} of the vessel, {:.4} outside the grid exclusion regions), {} cycles ({}) in {secs:.1} s, time step {:.3e} s",
        s.spec.name,
        r.grains,
        r.cloud_porosity,
        r.cloud_porosity_outside_exclusion,
        r.cycles,
        r.steps
            .iter()
            .map(|st| format!("step {} {}", st.step, st.cycles))
            .collect::<Vec<_>>()
            .join(", "),
        r.time_step
    );
    println!(
        "  porosity {:.4} (three spheres of radius {:.1} mm at z = {:.1}, {:.1}, {:.1} mm: {:.4}, {:.4}, {:.4}); whole vessel {:.4}",
        r.porosity,
        1e3 * r.spheres.radius,
        1e3 * r.spheres.centres_z[0],
        1e3 * r.spheres.centres_z[1],
        1e3 * r.spheres.centres_z[2],
        r.spheres.porosities[0],
        r.spheres.porosities[1],
        r.spheres.porosities[2],
        r.porosity_vessel
    );
    println!(
        "  contacts: grain-grain {}, grain-wall {}, grid-grain {}; coordination {:.3}",
        r.grain_grain_contacts, r.grain_wall_contacts, r.grid_grain_contacts, r.coordination
    );
    if r.grid_balls > 0 {
        println!(
            "  grid: {} balls, {} bonds intact, strain energy E_g = {:.3} J (memo: 4.4 J)",
            r.grid_balls, r.grid_bonds_intact, r.grid_strain_energy
        );
    }
    println!(
        "  mean stress: walls {:.4e} Pa, measured {:.4e} Pa (memo Figure 21); unbalanced ratio {:.2e}; vessel {:.1} × {:.1} × {:.1} mm",
        r.mean_stress_walls,
        r.mean_stress_measured,
        r.ratio,
        1e3 * r.dimensions[0],
        1e3 * r.dimensions[1],
        1e3 * r.dimensions[2]
    );
}

/// Keeps the state of a failed run.
fn keep_state(model: Option<&dem_core::Model>, dir: &Path) {
    if let Some(m) = model {
        let path = dir.join("failed_state.h5");
        match m.save(&path) {
            Ok(()) => eprintln!("the state the run reached is in {}", path.display()),
            Err(e) => eprintln!("could not keep the state: {e}"),
        }
    }
}

fn make_specimen(
    spec: &SpecimenSpec,
    threads: Option<usize>,
    dir: &Path,
) -> CmdResult<(triaxial::Specimen, f64)> {
    let started = Instant::now();
    let res = {
        let p =
            Delayed::with_template(Some(1), "genesis", "{prefix:>8} [{bar:30}] {msg} {elapsed}");
        let mut obs = observer(&p);
        triaxial::genesis_observed(spec, &triaxial::RunOptions { threads }, &mut obs)
    };
    match res {
        Ok(s) => Ok((s, started.elapsed().as_secs_f64())),
        Err((e, model)) => {
            keep_state(model.as_deref(), dir);
            Err(e.into())
        }
    }
}

fn write_specimen_files(
    s: &triaxial::Specimen,
    dir: &Path,
    sub: &str,
    source: &str,
    checks: &[Check],
) -> CmdResult<()> {
    triaxial::io::save_specimen(s, &dir.join("specimen.h5"))?;
    let j = json!({
        "program": program(sub),
        "input": source,
        "spec": s.spec,
        "report": s.report,
        "checks": checks_json(checks),
    });
    triaxial::io::write_text(
        &dir.join("genesis.json"),
        &format!("{}\n", serde_json::to_string_pretty(&j).unwrap_or_default()),
    )?;
    let mut csv = triaxial::io::GENESIS_HISTORY_LABELS.join(",");
    csv.push('\n');
    for r in &s.report.mean_stress_history {
        csv.push_str(&format!("{:e},{:e},{:e}\n", r[0], r[1], r[2]));
    }
    triaxial::io::write_text(&dir.join("genesis_mean_stress.csv"), &csv)?;
    s.model.write_balls_vtp(&dir.join("balls.vtp"))?;
    s.model.write_contacts_vtp(&dir.join("contacts.vtp"))?;
    Ok(())
}

/// Runs `pavegrid genesis`.
pub(crate) fn genesis(a: &GenesisArgs) -> CmdResult<i32> {
    if a.input.example {
        print!("{}", triaxial::spec::EXAMPLE_TOML);
        return Ok(0);
    }
    let (spec, file, source) = load("genesis", &a.input)?;
    let at = |error| CmdError {
        context: file.clone(),
        error: Failure::Lib(error),
    };
    spec.validate_genesis().map_err(at)?;
    let dir = out_dir(&a.input, "genesis", &spec.name)?;
    let (s, secs) = make_specimen(&spec, a.input.threads, &dir).map_err(|e| CmdError {
        context: file.clone(),
        ..e
    })?;
    println!(
        "{} — material genesis (memo §2.4) of {source}",
        program("genesis")
    );
    print_genesis(&s, secs);
    let checks = triaxial::published::genesis_checks(&spec, &s.report);
    let missed = print_checks(&checks);
    write_specimen_files(&s, &dir, "genesis", &source, &checks)?;
    println!(
        "wrote {}/{{specimen.h5, genesis.json, genesis_mean_stress.csv, balls.vtp, contacts.vtp}}",
        dir.display()
    );
    Ok(verdict(missed, a.input.no_check))
}

/// Runs `pavegrid triaxial`.
pub(crate) fn triaxial(a: &TriaxialArgs) -> CmdResult<i32> {
    if a.input.example {
        print!("{}", triaxial::spec::EXAMPLE_TOML);
        return Ok(0);
    }
    let given = a.input.spec.is_some() || a.input.preset.is_some();
    let (mut specimen, source, gsecs, file) = match &a.from {
        Some(path) => {
            let mut s = triaxial::io::load_specimen(path)?;
            let mut file = Some(path.display().to_string());
            if given {
                let (spec, f, _) = load("triaxial", &a.input)?;
                s.spec.moisture = spec.moisture;
                s.spec.test = spec.test;
                file = f;
            }
            s.model.set_threads(a.input.threads)?;
            (s, format!("specimen {}", path.display()), None, file)
        }
        None => {
            let (spec, file, source) = load("triaxial", &a.input)?;
            spec.validate().map_err(|error| CmdError {
                context: file.clone(),
                error: Failure::Lib(error),
            })?;
            let dir = out_dir(&a.input, "triaxial", &spec.name)?;
            let (s, secs) = make_specimen(&spec, a.input.threads, &dir)?;
            (s, source, Some(secs), file)
        }
    };
    if let Some(r) = a.strain_rate {
        specimen.spec.test.strain_rate = r;
    }
    specimen.spec.validate_test().map_err(|error| CmdError {
        context: file.clone(),
        error: Failure::Lib(error),
    })?;
    let dir = out_dir(&a.input, "triaxial", &specimen.spec.name)?;
    println!("{} — triaxial test of {source}", program("triaxial"));
    let mut checks = Vec::new();
    if let Some(secs) = gsecs {
        print_genesis(&specimen, secs);
        checks = triaxial::published::genesis_checks(&specimen.spec, &specimen.report);
        write_specimen_files(&specimen, &dir, "triaxial", &source, &checks)?;
    }
    let started = Instant::now();
    let res = {
        let p = Delayed::with_template(Some(1), "test", "{prefix:>8} [{bar:30}] {msg} {elapsed}");
        let mut obs = observer(&p);
        let snap_dir = dir.join("snapshots");
        let mut snap = |label: &str, m: &dem_core::Model| -> triaxial::Result<()> {
            if !a.snapshots {
                return Ok(());
            }
            triaxial::io::write_snapshot(&snap_dir, label, m)
        };
        triaxial::triaxial_test_with_snapshots(&mut specimen, &mut obs, &mut snap)
    };
    let r = match res {
        Ok(r) => r,
        Err(e) => {
            keep_state(Some(&specimen.model), &dir);
            return Err(e.into());
        }
    };
    let secs = started.elapsed().as_secs_f64();
    let t = &specimen.spec.test;
    println!(
        "test: confinement {:.4e} Pa, strain rate {} 1/s (platens at ±{:.4e} m/s), {} wet contacts, consolidation {} cycles, {} samples every {} cycles, in {secs:.1} s",
        t.confinement,
        t.strain_rate,
        0.5 * t.strain_rate * r.initial_dimensions[0],
        r.wet_contacts,
        r.consolidation_cycles,
        r.samples.len(),
        r.sample_interval
    );
    println!(
        "\n{:>5} {:>10} {:>10} {:>10} {:>10} {:>12} {:>11} {:>11} {:>11} {:>10}",
        "cycle",
        "target",
        "M_r (MPa)",
        "tangent",
        "secant",
        "q_peak (kPa)",
        "ε_recov.",
        "ε_perm.",
        "hyst. J/m³",
        "onset ε_a"
    );
    for c in &r.cycles {
        println!(
            "{:>5} {:>10.4e} {:>10.1} {:>10.1} {:>10.1} {:>12.1} {:>11.4e} {:>11.4e} {:>11.3e} {:>10}",
            c.cycle,
            c.target,
            c.resilient_modulus / 1e6,
            c.unloading_tangent / 1e6,
            c.loading_secant / 1e6,
            c.deviator_peak / 1e3,
            c.recoverable_strain,
            c.permanent_strain,
            c.hysteresis_energy,
            c.dilation_onset
                .map_or("-".to_string(), |e| format!("{e:.4e}"))
        );
    }
    checks.extend(triaxial::published::test_checks(&specimen.spec, &r));
    let missed = print_checks(&checks);
    triaxial::io::save_test(&specimen, &r, &dir.join("triaxial.h5"))?;
    triaxial::io::write_text(&dir.join("samples.csv"), &triaxial::io::samples_csv(&r))?;
    triaxial::io::write_text(&dir.join("cycles.csv"), &triaxial::io::cycles_csv(&r))?;
    let mut summary = r.clone();
    summary.samples.clear();
    let j = json!({
        "program": program("triaxial"),
        "input": source,
        "spec": specimen.spec,
        "genesis": specimen.report,
        "result": summary,
        "checks": checks_json(&checks),
    });
    triaxial::io::write_text(
        &dir.join("triaxial.json"),
        &format!("{}\n", serde_json::to_string_pretty(&j).unwrap_or_default()),
    )?;
    let (qp, vp) = plots(&r);
    triaxial::io::write_text(&dir.join("deviator.svg"), &qp.to_svg())?;
    triaxial::io::write_text(&dir.join("volumetric.svg"), &vp.to_svg())?;
    println!(
        "wrote {}/{{triaxial.h5, samples.csv, cycles.csv, triaxial.json, deviator.svg, volumetric.svg}}",
        dir.display()
    );
    Ok(verdict(missed, a.input.no_check))
}

const COLORS: [&str; 6] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2",
];

/// q–ε_a with each cycle's modulus as a line through its unloading end points (memo Figure
/// 27), and ε_v–ε_a.
fn plots(r: &triaxial::TestResult) -> (Plot, Plot) {
    let col = |l: &str| r.column(l).unwrap_or_default();
    let (ea, q, ev) = (
        col("axial_strain"),
        col("deviator_stress_pa"),
        col("volumetric_strain"),
    );
    let curve: Vec<(f64, f64)> = ea
        .iter()
        .zip(&q)
        .map(|(e, q)| (100.0 * e, q / 1e3))
        .collect();
    let mut series = vec![Series::new(
        "pavegrid (wall-based)",
        curve,
        Style::Line,
        "#333333",
    )];
    for (k, c) in r.cycles.iter().enumerate() {
        series.push(Series::new(
            format!(
                "cycle {}: M_r = {:.1} MPa",
                c.cycle,
                c.resilient_modulus / 1e6
            ),
            vec![
                (100.0 * c.strain_end, c.deviator_end / 1e3),
                (100.0 * c.strain_peak, c.deviator_peak / 1e3),
            ],
            Style::Dashed,
            COLORS[k % COLORS.len()],
        ));
    }
    let q_plot = Plot {
        title: format!(
            "{}: deviator stress, confinement {:.0} kPa",
            r.name,
            r.confinement / 1e3
        ),
        x_label: "axial strain (%)".into(),
        y_label: "deviator stress (kPa)".into(),
        series,
    };
    let vcurve: Vec<(f64, f64)> = ea
        .iter()
        .zip(&ev)
        .map(|(a, v)| (100.0 * a, 100.0 * v))
        .collect();
    let v_plot = Plot {
        title: format!("{}: volumetric strain (contraction positive)", r.name),
        x_label: "axial strain (%)".into(),
        y_label: "volumetric strain (%)".into(),
        series: vec![Series::new("pavegrid", vcurve, Style::Line, "#1f77b4")],
    };
    (q_plot, v_plot)
}
