//! The pavegrid command line: one implementation, used by the `pavegrid` binary and by the Python
//! wheel's `pavegrid` command (through `pavegrid._core.cli_main`).
//!
//! Subcommands: `demo` (the embedded default: the report's DEM test problems), `run` (a TOML
//! scenario), `info` (what an HDF5 file holds), and the pavement-design ones of the `lea` crate:
//! `lea`, `fwd`, `backcalc`, `design` (each runs a case of the report when given no file), and the
//! geogrid ones of the `geogrid` crate: `calibrate srt`, `calibrate asm`, `grid build` (the SS20
//! grid set when given no file). Exit codes: 0 success, 1 a validation check failed, 2 bad input (arguments, configuration), 3 the
//! simulation went unstable, 4 a file could not be read or written, 130 `genesis` / `triaxial` stopped by
//! Ctrl-C (the state it reached kept in `failed_state.h5`). Codes 2-4 come from each library error's class
//! ([`error_class`]), the same classes that pick the Python exception.

// `unsafe` only in `interrupt` (installing and restoring the SIGINT handler), each block with its SAFETY note.
#![deny(unsafe_code)]
#![warn(missing_docs)]

mod demo;
mod demo_chain;
pub mod error_class;
mod gain_from;
mod geogrid_cmd;
pub mod html;
mod interrupt;
mod lea_cmd;
mod progress;
mod run;
mod study_cmd;
mod study_report;
mod svg;
mod triaxial_cmd;

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// pavegrid: how much a geogrid stiffens an aggregate base, and how much longer the road lasts.
#[derive(Parser, Debug)]
#[command(name = "pavegrid", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The whole chain at a small embedded default: the report's DEM test problems, the SS20
    /// grid and its SRT, small AG specimens with and without a grid (genesis, one triaxial
    /// cycle), the gain factor at matched porosity, and an Appendix C design with and without
    /// that gain; writes report.html.
    Demo {
        /// Output folder (created).
        #[arg(long, default_value = "pavegrid-out/demo")]
        out: PathBuf,
        /// Specimens run at once [default: the cores].
        #[arg(long)]
        workers: Option<usize>,
    },
    /// Run a scenario file (TOML).
    Run {
        /// The scenario.
        scenario: PathBuf,
        /// Output folder (created); default: `pavegrid-out/<scenario name>`.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Only check the scenario (parse, build, validate the stages) and exit.
        #[arg(long)]
        check: bool,
        /// Start from this checkpoint (e.g. a `pavegrid genesis` specimen.h5), replacing the
        /// scenario's `[start] checkpoint`.
        #[arg(long)]
        start: Option<PathBuf>,
    },
    /// Show what a pavegrid HDF5 file (results or checkpoint) holds.
    Info {
        /// The file.
        file: PathBuf,
    },
    /// Layered elastic analysis: stresses, strains and displacements at points under circular loads.
    Lea(lea_cmd::LeaArgs),
    /// Simulate a falling-weight-deflectometer basin (with AREA and the impulse stiffness modulus).
    Fwd(lea_cmd::FwdArgs),
    /// Backcalculate layer moduli from measured FWD basins.
    Backcalc(lea_cmd::BackcalcArgs),
    /// Fatigue and rutting damage and life, with and without a geogrid gain factor on the base.
    Design(lea_cmd::DesignArgs),
    /// The geogrid calibration tests (memo §2.2-2.3) on a grid set: `srt` and `asm` (default: SS20).
    Calibrate {
        /// The test.
        #[command(subcommand)]
        test: geogrid_cmd::Calibrate,
    },
    /// Geogrid sets: `build` the balls and bonds of a grid set and write them for ParaView (default: SS20).
    Grid {
        /// What to do.
        #[command(subcommand)]
        action: geogrid_cmd::Grid,
    },
    /// Material genesis (memo §2.4): pack a specimen by boundary contraction, a geogrid embedded
    /// if the spec has one (default: the report's AG example).
    Genesis(triaxial_cmd::GenesisArgs),
    /// A load-unload triaxial test with the resilient modulus per cycle, on a specimen made from
    /// a spec (default: AG) or read from `pavegrid genesis`'s specimen.h5 (--from).
    Triaxial(triaxial_cmd::TriaxialArgs),
    /// Gain-factor studies: many specimens (axes of a study file), resumable, gain factors at
    /// matched porosity, modulus-model fits (`plan`, `run`, `gain`, `fit`, `example`).
    Study {
        /// What to do.
        #[command(subcommand)]
        cmd: study_cmd::StudyCmd,
    },
}

/// Runs the CLI with `args` (the first is the program name) and returns the exit code.
pub fn run<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<std::ffi::OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let res = match cli.command {
        Command::Demo { out, workers } => {
            let _ctrl_c = interrupt::Guard::install();
            return demo_chain::demo(&out, workers);
        }
        Command::Run {
            scenario,
            out,
            threads,
            check,
            start,
        } => run::run(&scenario, out, threads, check, start),
        Command::Info { file } => dem_core::checkpoint::describe(&file).map(|s| {
            print!("{s}");
            0
        }),
        Command::Lea(a) => return lea_cmd::finish(lea_cmd::lea(&a)),
        Command::Fwd(a) => return lea_cmd::finish(lea_cmd::fwd(&a)),
        Command::Backcalc(a) => return lea_cmd::finish(lea_cmd::backcalc(&a)),
        Command::Design(a) => return lea_cmd::finish(lea_cmd::design(&a)),
        Command::Calibrate { test } => return geogrid_cmd::finish(geogrid_cmd::calibrate(&test)),
        Command::Grid { action } => return geogrid_cmd::finish(geogrid_cmd::grid(&action)),
        Command::Genesis(a) => {
            let _ctrl_c = interrupt::Guard::install();
            return triaxial_cmd::finish(triaxial_cmd::genesis(&a));
        }
        Command::Triaxial(a) => {
            let _ctrl_c = interrupt::Guard::install();
            return triaxial_cmd::finish(triaxial_cmd::triaxial(&a));
        }
        Command::Study { cmd } => {
            let _ctrl_c = interrupt::Guard::install();
            return study_cmd::study(&cmd);
        }
    };
    match res {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            error_class::Classify::class(&e).exit_code()
        }
    }
}
