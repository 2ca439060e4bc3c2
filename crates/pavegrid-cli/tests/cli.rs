//! The `pavegrid` binary: exit codes and messages for good and bad input.

use std::process::Command;

mod common;
use common::scratch;

fn pavegrid(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_pavegrid"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// The main job: the whole chain at its embedded default (≈ 1.5-3 min on two cores), its files,
/// and its report page loaded in a real browser (headless Chromium: tables and plots rendered, no
/// external request).
#[test]
fn demo_runs_the_chain_and_writes_a_report_a_browser_renders() {
    let d = scratch("demo");
    let (code, out, err) = pavegrid(&["demo", "--out", d.to_str().unwrap()]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("30 checks, 0 failed"), "{out}");
    assert!(out.contains("34 checks, 0 failed"), "{out}");
    assert!(out.contains("gain factor at matched porosity"), "{out}");
    assert!(out.contains("design (Appendix C line"), "{out}");
    for f in [
        "validation.csv",
        "demo.h5",
        "assembly_balls.vtp",
        "assembly_contacts.vtp",
        "report.html",
        "study/index.csv",
        "study/gain.csv",
    ] {
        assert!(d.join(f).exists(), "{f}");
    }
    let (code, info, _) = pavegrid(&["info", d.join("demo.h5").to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(
        info.contains("pavegrid-checkpoint") && info.contains("validation"),
        "{info}"
    );
    let html = std::fs::read_to_string(d.join("report.html")).unwrap();
    for heading in [
        "Published against computed",
        "The SS20 geogrid",
        "Gain factors at matched porosity",
        "M_r – porosity",
        "Load-unload curves",
        "Design with the gain",
        "Inputs",
    ] {
        assert!(html.contains(heading), "{heading}");
    }
    if let Some(chromium) = common::browser::chromium_or_skip("demo report") {
        let r = common::browser::browser_check_with(&chromium, &d.join("report.html")).unwrap();
        // Checks, gain, cases, design (and the summary's key-value list is not a table).
        assert!(r.tables() >= 4, "tables {}", r.tables());
        assert!(r.table_rows() >= 34 + 2 + 9 + 5, "rows {}", r.table_rows());
        // SRT, M_r–porosity, load-unload, damage.
        assert!(r.svgs() >= 4, "svgs {}", r.svgs());
        assert!(r.count("polyline") + r.count("path") >= 8);
        assert_eq!(r.external_requests(), 0, "{:?}", r.page_requests);
    }
    // The design with the study's gain, its interval carried to life.
    let study = d.join("study");
    let (code, _, err) = pavegrid(&[
        "design",
        "--gain-from",
        study.to_str().unwrap(),
        "--out",
        d.join("design").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("gain factor from study \"demo\""), "{err}");
    assert!(
        err.contains("at the interval's lower end") && err.contains("upper end"),
        "{err}"
    );
    // One gain per season: a five-season design, two seasons named with their own condition (the
    // demo study has one condition, so an empty one picks it), the others taking --condition's.
    let (_, example, _) = pavegrid(&["design", "--example"]);
    let five = d.join("five.toml");
    let text: String = example
        .lines()
        .map(|l| {
            if l.starts_with("seasons") {
                "seasons = \"mnpave_five\""
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(&five, text).unwrap();
    let (code, _, err) = pavegrid(&[
        "design",
        five.to_str().unwrap(),
        "--gain-from",
        study.to_str().unwrap(),
        "--season-condition",
        "winter:",
        "--season-condition",
        "summer:",
        "--out",
        d.join("design5").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for s in ["fall", "winter", "early_spring", "late_spring", "summer"] {
        assert!(
            err.contains(&format!("gain factor from season {s}: study")),
            "{s}: {err}"
        );
    }
    assert!(err.contains("with the study's season gains"), "{err}");
    assert!(err.contains("season gains"), "{err}");
    let (code, _, err) = pavegrid(&[
        "design",
        five.to_str().unwrap(),
        "--gain-from",
        study.to_str().unwrap(),
        "--season-condition",
        "monsoon:",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--season-condition")
            && err.contains("monsoon")
            && err.contains("early_spring"),
        "{err}"
    );
    let (code, _, err) = pavegrid(&["design", "--gain-from", d.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--gain-from") && err.contains("not a study folder"),
        "{err}"
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_arguments_exit_2() {
    assert_eq!(pavegrid(&["frobnicate"]).0, 2);
    let (code, out, _) = pavegrid(&["--version"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("pavegrid "));
}

fn scenario(d: &std::path::Path, body: &str) -> String {
    let p = d.join("s.toml");
    std::fs::write(&p, body).unwrap();
    p.to_str().unwrap().to_string()
}

const BALLS: &str = r#"
[[balls]]
position = [0.0, 0.0, 0.0]
radius = 5e-3
density = 2650.0
group = "g"

[[balls]]
position = [9.9e-3, 0.0, 0.0]
radius = 5e-3
density = 2650.0
group = "g"
"#;

#[test]
fn bad_scenarios_exit_2_and_name_the_field() {
    let d = scratch("bad");
    let cases = [
        ("[simulation]\ngravty = [0.0, 0.0, -9.81]\n", "gravty"),
        (
            "[simulation]\nlocal_damping = 1.5\n",
            "simulation.local_damping = 1.5: must be in [0, 1]",
        ),
        (
            "[[balls]]\nposition = [0.0, 0.0, 0.0]\nradius = -1.0\ndensity = 2650.0\n",
            "balls[0].radius = -1: must be finite and > 0",
        ),
        (
            "[[balls]]\nposition = [0.0, nan, 0.0]\nradius = 1.0\ndensity = 2650.0\n",
            "balls[0].position = [0, NaN, 0]",
        ),
        (
            "[[contact_models]]\nbetween = [\"g\", \"g\"]\nmodel = \"hill\"\nyoung_modulus = 29e9\npoisson_ratio = 0.5\n",
            "poisson_ratio = 0.5: must be in (-1, 0.5)",
        ),
    ];
    for (body, want) in cases {
        let p = scenario(&d, body);
        let (code, _, err) = pavegrid(&["run", &p, "--out", d.join("o").to_str().unwrap()]);
        assert_eq!(code, 2, "{body}: {err}");
        assert!(err.contains(want), "{body}: {err}");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn unstable_time_step_exits_3_and_keeps_the_checkpoint() {
    let d = scratch("unstable");
    let body = format!(
        "[simulation]\ntime_step = 1e-7\n{BALLS}\n[[contact_models]]\nbetween = [\"g\", \"g\"]\nmodel = \"hill\"\nyoung_modulus = 29e9\npoisson_ratio = 0.15\n\n[output]\ncheckpoint_every = 100\n\n[[stages]]\nname = \"calm\"\ncycles = 200\n\n[[stages]]\nname = \"big\"\ncycles = 100\nsimulation = {{ time_step = 1e-3 }}\n"
    );
    let p = scenario(&d, &body);
    let out = d.join("o");
    let (code, _, err) = pavegrid(&["run", &p, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("time_step = 1e-3 s: must be <= the stable limit"),
        "{err}"
    );
    assert!(err.contains("files already written"), "{err}");
    let (code, info, _) = pavegrid(&["info", out.join("checkpoint.h5").to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(info.contains("@cycle = 200"), "{info}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_scenario_runs_and_writes_results() {
    let d = scratch("ok");
    let body = format!(
        "[simulation]\ntime_step = 1e-7\n{BALLS}\n[[contact_models]]\nbetween = [\"g\", \"g\"]\nmodel = \"hill\"\nyoung_modulus = 29e9\npoisson_ratio = 0.15\n\n[history]\nevery = 10\nitems = [{{ quantity = \"cycle\" }}, {{ quantity = \"kinetic_energy\" }}]\n\n[[stages]]\nname = \"push\"\ncycles = 500\n"
    );
    let p = scenario(&d, &body);
    let out = d.join("o");
    let (code, stdout, err) =
        pavegrid(&["run", &p, "--out", out.to_str().unwrap(), "--threads", "2"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("stage push"), "{stdout}");
    for f in [
        "results.h5",
        "push.h5",
        "balls_push.vtp",
        "contacts_push.vtp",
        "history.csv",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    assert_eq!(hist.lines().count(), 51, "header + 50 samples");
    let (code, _, _) = pavegrid(&["run", &p, "--check"]);
    assert_eq!(code, 0);
    std::fs::remove_dir_all(&d).ok();
}

/// `pavegrid study run` writes the index, gains, fits and the report page; a rerun resumes; bad
/// input exits 2 naming the study or the axis.
#[test]
fn study_run_writes_its_files_and_resumes() {
    let d = scratch("study");
    std::fs::create_dir_all(&d).unwrap();
    let study = d.join("sm.toml");
    std::fs::write(
        &study,
        "name = \"sm\"\nbase = \"ag\"\n[set]\n\"vessel.size\" = [0.08, 0.08, 0.16]\n\
         \"test.strain_rate\" = 0.2\n\"test.cycles\" = [{ axial_strain = 1e-3 }]\n[axes]\nseed = [1, 2]\n",
    )
    .unwrap();
    let out = d.join("out");
    let args = [
        "study",
        "run",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    let (code, stdout, err) = pavegrid(&args);
    assert_eq!(code, 0, "{stdout}\n{err}");
    assert!(stdout.contains("2 of 2 cases done, 0 failed"), "{stdout}");
    for f in [
        "study.json",
        "index.csv",
        "index.json",
        "gain.csv",
        "gain.json",
        "fit.json",
        "report.html",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let (code, _, err) = pavegrid(&args);
    assert_eq!(code, 0);
    assert!(
        err.contains("2 cases (2 done before), 0 geneses to run"),
        "{err}"
    );
    let (code, _, err) = pavegrid(&["study", "run", d.join("none.toml").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("not a study folder, a study file or a shipped study (example, demo"),
        "{err}"
    );
    // The folder is a study argument like the file (one rule for every subcommand).
    let (code, stdout, _) = pavegrid(&["study", "plan", out.to_str().unwrap()]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("study \"sm\": 2 cases, 2 geneses"),
        "{stdout}"
    );
    let (code, _, err) = pavegrid(&[
        "study",
        "run",
        out.to_str().unwrap(),
        "--out",
        d.join("elsewhere").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("runs in place"), "{err}");
    std::fs::write(&study, "name = \"sm\"\nbase = \"ag\"\n[axes]\nseed = []\n").unwrap();
    let (code, _, err) = pavegrid(&["study", "plan", study.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("axes.seed") && err.contains("at least one value"),
        "{err}"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Issue 11's plate-load example: the shipped scenario (a mesh plate read from an OBJ file,
/// placed, moved by a stage) runs, records the plate's force and travel, and writes the plate as
/// VTK; the plate meets the bed and is pushed back.
#[test]
fn the_plate_load_scenario_presses_a_mesh_plate_into_the_bed() {
    let d = scratch("plate");
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/plate_load.toml"
    );
    let out = d.join("o");
    let (code, _, err) = pavegrid(&["run", scenario, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let vtp = std::fs::read_to_string(out.join("meshes_load.vtp")).unwrap();
    assert!(
        vtp.contains("NumberOfPolys=\"24\""),
        "the 24-triangle plate"
    );
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines = hist.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (dz, fz) = (col("mesh_displacement.plate.z"), col("mesh_force.plate.z"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let last = rows.last().unwrap();
    // 50,000 cycles at 0.1 m/s: the plate travels some 3 cm (the step is automatic).
    assert!(last[dz] < -0.02 && last[dz] > -0.05, "travel {}", last[dz]);
    // The balls push the plate up (+z) once it reaches them, and not before.
    assert_eq!(rows[0][fz], 0.0);
    let max_up = rows.iter().map(|r| r[fz]).fold(0.0, f64::max);
    assert!(max_up > 10.0, "largest upward force {max_up} N");
    std::fs::remove_dir_all(&d).ok();
}

/// Issue 11's plate-load test on a specimen: `pavegrid run --start specimen.h5` continues from
/// a genesis specimen (`ag`), the stage removes the lid and seats the mesh plate with a servo,
/// then drives it down at 10 mm/s; the plate carries the specimen's push throughout.
#[test]
fn the_plate_load_scenario_starts_from_a_genesis_specimen() {
    let d = scratch("plate-specimen");
    let gen_dir = d.join("gen");
    let (code, _, err) = pavegrid(&[
        "genesis",
        "--preset",
        "ag",
        "--out",
        gen_dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/plate_load_specimen.toml"
    );
    let out = d.join("o");
    let spec = gen_dir.join("specimen.h5");
    let (code, _, err) = pavegrid(&[
        "run",
        scenario,
        "--start",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    // The lid is gone, the other five walls and the specimen's grains are there.
    let m = dem_core::Model::load(&out.join("load.h5")).unwrap();
    let names: Vec<&str> = m.walls().iter().map(|w| w.name.as_str()).collect();
    assert_eq!(names, ["x_lo", "x_hi", "y_lo", "y_hi", "z_lo"]);
    assert_eq!(m.group_ids("grain").unwrap().len(), 549);
    assert!(m.mesh_servos().is_empty());
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines = hist.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (t, dz, fz) = (
        col("time"),
        col("mesh_displacement.plate.z"),
        col("mesh_force.plate.z"),
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // `open` lasts 0.048 s of simulated time (the first row is 200 cycles into it): the load
    // stage is what follows.
    let t_load = rows[0][t] + 0.050;
    let load: Vec<&Vec<f64>> = rows.iter().filter(|r| r[t] >= t_load).collect();
    assert!(load.len() > 100, "{} rows of the load stage", load.len());
    let (a, b) = (load[0], *load.last().unwrap());
    let speed = (b[dz] - a[dz]) / (b[t] - a[t]);
    assert!((speed + 0.01).abs() < 1e-3 * 0.01, "plate speed {speed}");
    // Seated by the servo, then pressed: the specimen pushes back all the way.
    assert!(a[fz] > 50.0, "seating force {}", a[fz]);
    let min = load.iter().map(|r| r[fz]).fold(f64::INFINITY, f64::min);
    assert!(min > 20.0, "smallest force during the load {min} N");
    std::fs::remove_dir_all(&d).ok();
}

/// Issue 11's clumps in a scenario: the shipped example (two clouds of two- and three-pebble
/// clumps and one placed by hand, 41 in all) runs, settles and writes its files. The settled bed
/// rests on the floor: the floor force is its weight, less what the side walls (friction 0.5)
/// carry, measured 98.3 %; the bound 95 % to 100.5 % leaves room for the last rattles. Every
/// pebble is inside the box and the VTK file names each pebble's clump.
#[test]
fn the_clumps_scenario_settles_a_bed_of_clumps() {
    let d = scratch("clumps");
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/clumps.toml");
    let out = d.join("o");
    let (code, stdout, err) = pavegrid(&["run", scenario, "--out", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("stage settle") && stdout.contains("stopped by criterion"),
        "{stdout}"
    );
    let m = dem_core::Model::load(&out.join("settle.h5")).unwrap();
    assert_eq!(m.clump_count(), 41);
    assert_eq!(m.ball_count(), 20 * 2 + 21 * 3);
    let weight: f64 = m.clumps().iter().map(|c| c.mass() * 9.81).sum();
    let b = m.balls();
    for i in 0..m.ball_count() {
        let (p, r) = (b.pos[i], b.radius[i]);
        assert!(m.clump_of_ball(b.id[i]).unwrap().is_some());
        for k in 0..3 {
            let hi = [0.05, 0.05, 0.07][k];
            // Walls are soft: an overlap of a few µm at most.
            assert!(
                p[k] - r > -1e-5 && p[k] + r < hi + 1e-5,
                "pebble {i} axis {k}"
            );
        }
    }
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let last: Vec<f64> = hist
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let floor = -last[2];
    assert!(
        floor > 0.95 * weight && floor < 1.005 * weight,
        "floor {floor} N, weight {weight} N"
    );
    let vtp = std::fs::read_to_string(out.join("balls_settle.vtp")).unwrap();
    assert!(vtp.contains("Name=\"clump\""));
    std::fs::remove_dir_all(&d).ok();
}

/// Output into a pipe closed early (`pavegrid study plan STUDY | head -1`) ends the process
/// quietly (SIGPIPE, as other Unix tools), not with a panic and a backtrace on stderr.
#[test]
fn a_closed_pipe_ends_quietly() {
    use std::io::Read;
    use std::os::unix::process::ExitStatusExt;
    use std::process::{Command, Stdio};
    // 3000 cases, ~150 kB of plan: more than a pipe holds, so the writer meets the closed end.
    let d = scratch("closed-pipe");
    let seeds: Vec<String> = (1..=3000).map(|s| s.to_string()).collect();
    let study = d.join("many.toml");
    std::fs::write(
        &study,
        format!(
            "name = \"many\"\nbase = \"ag\"\n[axes]\nseed = [{}]\n",
            seeds.join(", ")
        ),
    )
    .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_pavegrid"))
        .args(["study", "plan", study.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child
        .stdout
        .as_mut()
        .unwrap()
        .read_exact(&mut first)
        .unwrap();
    drop(child.stdout.take()); // the reader goes away, as `head` does
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(!err.contains("panicked"), "stderr: {err}");
    assert!(
        status.signal() == Some(SIGPIPE) || status.success(),
        "status {status:?}, stderr: {err}"
    );
}

/// SIGPIPE's number on Linux, without a libc dependency in the tests.
const SIGPIPE: i32 = 13;
