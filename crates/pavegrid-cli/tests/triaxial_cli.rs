//! `pavegrid genesis` and `pavegrid triaxial`: the example file, a small specimen made and tested
//! (files written, read back), `--from` a specimen file, and bad input (exit 2 naming the field,
//! nothing written).

use serde_json::Value;

mod common;
use common::{pavegrid_in, scratch};

/// The AG material in an 80 × 80 × 160 mm vessel (≈ 160 grains), one cycle to 0.2 %: seconds.
const SMALL: &str = r#"
name = "small"
[vessel]
shape = "cuboid"
size = [0.08, 0.08, 0.16]
[material]
gradation = { type = "uniform", d_min = 0.014, d_max = 0.020 }
[packing]
material_pressure = 1e6
[test]
confinement = 1e6
cycles = [{ axial_strain = 0.002 }]
strain_rate = 0.2
"#;

#[test]
fn the_example_is_a_complete_specimen_file() {
    let d = scratch("tx-example");
    let r = pavegrid_in(&d, &["genesis", "--example"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("[packing]") && r.stdout.contains("material_pressure"));
    std::fs::write(d.join("ex.toml"), &r.stdout).unwrap();
    // It parses (the run itself is the AG example; only check it is accepted by a bad override).
    let t = r.stdout.replace("confinement = 1e6", "confinement = -1.0");
    std::fs::write(d.join("bad.toml"), t).unwrap();
    let r = pavegrid_in(&d, &["triaxial", "bad.toml", "--out", "o"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains("bad.toml") && r.stderr.contains("test.confinement"),
        "{}",
        r.stderr
    );
    assert!(!d.join("o").join("triaxial.h5").exists());
}

#[test]
fn a_small_specimen_is_made_tested_and_read_back() {
    let d = scratch("tx-small");
    std::fs::write(d.join("small.toml"), SMALL).unwrap();
    let r = pavegrid_in(
        &d,
        &["genesis", "small.toml", "--out", "g", "--threads", "2"],
    );
    assert_eq!(r.code, 0, "{}\n{}", r.stdout, r.stderr);
    assert!(
        r.stdout.contains("grains") && r.stdout.contains("porosity"),
        "{}",
        r.stdout
    );
    for f in [
        "specimen.h5",
        "genesis.json",
        "genesis_mean_stress.csv",
        "balls.vtp",
        "contacts.vtp",
    ] {
        assert!(d.join("g").join(f).exists(), "{f}");
    }
    let j: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("g/genesis.json")).unwrap()).unwrap();
    let grains = j["report"]["grains"].as_u64().unwrap();
    assert!(grains > 100, "{grains}");

    let r = pavegrid_in(
        &d,
        &[
            "triaxial",
            "--from",
            "g/specimen.h5",
            "--out",
            "t",
            "--snapshots",
        ],
    );
    assert_eq!(r.code, 0, "{}\n{}", r.stdout, r.stderr);
    assert!(r.stdout.contains("M_r (MPa)"), "{}", r.stdout);
    // VTK snapshots at the start and at the one cycle's peak and end.
    for label in ["start", "cycle1_peak", "cycle1_end"] {
        for kind in ["balls", "contacts"] {
            let f = d.join(format!("t/snapshots/{label}_{kind}.vtp"));
            let text = std::fs::read_to_string(&f).unwrap_or_else(|e| panic!("{f:?}: {e}"));
            assert!(
                text.contains("<VTKFile") && text.contains("PolyData"),
                "{f:?}"
            );
        }
    }
    for f in [
        "triaxial.h5",
        "samples.csv",
        "cycles.csv",
        "triaxial.json",
        "deviator.svg",
        "volumetric.svg",
    ] {
        assert!(d.join("t").join(f).exists(), "{f}");
    }
    let j: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("t/triaxial.json")).unwrap()).unwrap();
    let mr = j["result"]["cycles"][0]["resilient_modulus"]
        .as_f64()
        .unwrap();
    assert!(mr > 1e7 && mr < 1e10, "{mr}");
    let cycles = std::fs::read_to_string(d.join("t/cycles.csv")).unwrap();
    assert!(
        cycles.starts_with("cycle,target,stress_controlled,resilient_modulus_pa"),
        "{cycles}"
    );
    // The same test straight from the spec gives the same modulus (the specimen file restarts
    // the run bit for bit).
    let r = pavegrid_in(&d, &["triaxial", "small.toml", "--out", "t2"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j2: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("t2/triaxial.json")).unwrap())
            .unwrap();
    assert_eq!(
        j2["result"]["cycles"][0]["resilient_modulus"]
            .as_f64()
            .unwrap(),
        mr
    );
    // `pavegrid info` reads the test file.
    let r = pavegrid_in(&d, &["info", "t/triaxial.h5"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("samples"), "{}", r.stdout);
}

#[test]
fn bad_input_exits_2_naming_the_field_and_writes_nothing() {
    let d = scratch("tx-bad");
    for (name, text, field) in [
        ("frac.toml", SMALL.replace(
            "gradation = { type = \"uniform\", d_min = 0.014, d_max = 0.020 }",
            "gradation = { type = \"bins\", bins = [{ d_lower = 0.014, d_upper = 0.017, fraction = 0.5 }, { d_lower = 0.017, d_upper = 0.020, fraction = 0.4 }] }",
        ), "material.gradation.bins[*].fraction"),
        ("nc.toml", SMALL.replace("material_pressure = 1e6", "material_pressure = 1e6\ncloud_porosity = 0.1"), "packing.cloud_porosity"),
        ("grid.toml", format!("{SMALL}\n[grid]\npreset = \"ss20\"\n"), "grid"),
        ("strain.toml", SMALL.replace("axial_strain = 0.002", "axial_strain = 0.0"), "test.cycles[0].axial_strain"),
        ("key.toml", SMALL.replace("strain_rate = 0.2", "strain_rate = 0.2\nstrain_rat = 1"), "strain_rat"),
    ] {
        std::fs::write(d.join(name), text).unwrap();
        let out = format!("out-{name}");
        let r = pavegrid_in(&d, &["triaxial", name, "--out", &out]);
        assert_eq!(r.code, 2, "{name}: {}", r.stderr);
        assert!(r.stderr.contains(field), "{name}: {}", r.stderr);
        let written: Vec<_> = std::fs::read_dir(d.join(&out)).map(|it| it.collect()).unwrap_or_default();
        assert!(written.is_empty(), "{name}: wrote {written:?}");
    }
    let r = pavegrid_in(&d, &["genesis", "--preset", "ag-ss21"]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("preset") && r.stderr.contains("ag-ss20"),
        "{}",
        r.stderr
    );
}

/// Ctrl-C during genesis: the run stops at its next check, keeps the state it reached in
/// `failed_state.h5`, says so and exits 130.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_genesis_keeping_the_state() {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let d = scratch("tx-ctrl-c");
    // C5n takes ~30 s: long enough to be interrupted mid-run.
    let child = Command::new(env!("CARGO_BIN_EXE_pavegrid"))
        .args(["genesis", "--preset", "c5n", "--out", "o", "--threads", "1"])
        .current_dir(&d)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_secs(3));
    let sent = Instant::now();
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    eprintln!("stopped {:.2} s after SIGINT", sent.elapsed().as_secs_f64());
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("stopped by Ctrl-C"), "{stderr}");
    assert!(d.join("o/failed_state.h5").is_file(), "{stderr}");
    assert!(!d.join("o/specimen.h5").exists());
    assert!(sent.elapsed() < Duration::from_secs(10));
}
