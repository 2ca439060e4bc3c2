//! Studies: expansion into cases, keys, shared geneses, the runner (resume, failures, a
//! stop), bitwise results whatever the workers and threads, and bad input. Small AG specimens
//! (80 × 80 × 160 mm, ≈ 160 grains, one cycle at 0.2 /s) keep each case to a few seconds.

use std::path::PathBuf;

use triaxial::study::{Event, Status, StudyDir, StudyRunOptions, StudySpec};

const SMALL: &str = r#"
name = "small"
base = "ag"
[set]
"vessel.size" = [0.08, 0.08, 0.16]
"test.strain_rate" = 0.2
"test.cycles" = [{ axial_strain = 1e-3 }]
"#;

fn study(axes: &str) -> StudySpec {
    StudySpec::from_toml(&format!("{SMALL}\n[axes]\n{axes}"), "test.toml").unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pavegrid-study-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn bits(r: &triaxial::study::CaseRecord) -> Vec<u64> {
    let mut v = vec![r.porosity.to_bits(), r.genesis_porosity.to_bits()];
    for c in &r.cycles {
        v.push(c.resilient_modulus.to_bits());
        v.push(c.unloading_tangent.to_bits());
        v.push(c.deviator_peak.to_bits());
    }
    v
}

#[test]
fn axes_expand_into_keyed_cases_that_share_their_genesis() {
    let s = study(
        "seed = [1, 2]\nmu_ca = [0.0, 0.3]\nconfinement = [5e5, 1e6]\nsuction = [0, 2e4]\ngap = [3e-3]",
    );
    let plan = s.plan(None).unwrap();
    assert_eq!(plan.cases.len(), 16);
    // Confinement and moisture do not enter genesis: 4 geneses for 16 cases.
    assert_eq!(plan.geneses().len(), 4);
    let keys: std::collections::BTreeSet<_> = plan.cases.iter().map(|c| &c.key).collect();
    assert_eq!(keys.len(), 16);
    // The same inputs give the same key in another study (other name, axes in another form).
    let c = &plan.cases[5];
    let mut other = StudySpec::from_toml(SMALL, "x").unwrap();
    other.name = "other".into();
    for (k, v) in &c.axes {
        other.axes.insert(
            k.clone(),
            toml::Value::Array(vec![toml::Value::try_from(v).unwrap()]),
        );
    }
    let p2 = other.plan(None).unwrap();
    assert_eq!(p2.cases.len(), 1);
    assert_eq!(p2.cases[0].key, c.key);
    assert_eq!(p2.cases[0].genesis_key, c.genesis_key);
    // A changed input is a new key.
    other
        .set
        .insert("material.density".into(), toml::Value::Float(2700.0));
    assert_ne!(other.plan(None).unwrap().cases[0].key, c.key);
    // Dotted keys written as tables, and aliases, are the same axes.
    let a = study("seed = [1, 2]").plan(None).unwrap();
    let b = study("packing.seed = [1, 2]").plan(None).unwrap();
    let c2 = study("[axes.packing]\nseed = [1, 2]").plan(None).unwrap();
    let k = |p: &triaxial::study::Plan| p.cases.iter().map(|c| c.key.clone()).collect::<Vec<_>>();
    assert_eq!(k(&a), k(&b));
    assert_eq!(k(&a), k(&c2));
    // The alias set the field.
    assert_eq!(c.spec.packing.seed, c.axes["seed"].as_u64().unwrap());
    // `strain_increment` and `strain` set the cycles in their two readings; the keys differ.
    let inc = study("strain_increment = [[2e-4, 5e-4]]")
        .plan(None)
        .unwrap();
    assert_eq!(
        inc.cases[0].spec.test.cycles,
        vec![
            triaxial::spec::CycleSpec::strain_increment(2e-4),
            triaxial::spec::CycleSpec::strain_increment(5e-4)
        ]
    );
    let abs = study("strain = [[2e-4, 5e-4]]").plan(None).unwrap();
    assert_eq!(abs.cases[0].spec.test.cycles[1].axial_strain, Some(5e-4));
    assert_ne!(inc.cases[0].key, abs.cases[0].key);
    // A spec without the new key keeps the key it had (the field is left out of the JSON).
    assert!(
        !serde_json::to_string(&abs.cases[0].spec)
            .unwrap()
            .contains("increment")
    );
    assert!(
        plan.cases
            .iter()
            .any(|c| c.spec.moisture.as_ref().is_some_and(|m| m.suction == 2e4))
    );
}

#[test]
fn bad_studies_name_the_axis_and_the_rule() {
    let err = |axes: &str| study(axes).plan(None).unwrap_err().to_string();
    let e = err("\"packing.sead\" = [1]");
    assert!(
        e.contains("axes.packing.sead") && e.contains("unknown key \"sead\""),
        "{e}"
    );
    let e = err("packing.sead = [1]");
    assert!(
        e.contains("axes.packing.sead") && e.contains("unknown key \"sead\""),
        "{e}"
    );
    let e = err("colour = [1]");
    assert!(e.contains("axes.colour") && e.contains("alias"), "{e}");
    let e = err("seed = 3");
    assert!(
        e.contains("axes.seed") && e.contains("list of values"),
        "{e}"
    );
    let e = err("seed = []");
    assert!(
        e.contains("axes.seed") && e.contains("at least one value"),
        "{e}"
    );
    let e = err("mu_ca = [-1.0]");
    assert!(
        e.contains("packing.packing_friction") && e.contains("mu_ca=-1.0"),
        "{e}"
    );
    let e = err("grid = [3]");
    assert!(e.contains("axes.grid[0]") && e.contains("none"), "{e}");
    let e = err("seed = [1, 1]");
    assert!(e.contains("same inputs"), "{e}");
    let e = StudySpec::from_toml("name = \"x\"\nbase = \"ag\"\n[axis]\nseed = [1]", "s.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("s.toml") && e.contains("axis"), "{e}");
    let mut s = study("seed = [1]");
    s.name = "../up".into();
    assert!(s.plan(None).unwrap_err().to_string().contains("name"));
    s.name = "ok".into();
    s.base = None;
    assert!(s.plan(None).unwrap_err().to_string().contains("base"));
}

#[test]
fn a_folder_of_another_study_or_not_a_study_is_refused() {
    let dir = tmp("other");
    let a = study("seed = [1]").plan(None).unwrap();
    StudyDir::prepare(&dir, &a).unwrap();
    let mut b = study("seed = [1]");
    b.name = "another".into();
    let e = StudyDir::prepare(&dir, &b.plan(None).unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("holds the study \"small\"") && e.contains("--out"),
        "{e}"
    );
    // The folder is untouched.
    assert_eq!(StudyDir::open(&dir).unwrap().plan.study.name, "small");
    let plain = tmp("plain");
    std::fs::create_dir_all(&plain).unwrap();
    std::fs::write(plain.join("notes.txt"), "mine").unwrap();
    let e = StudyDir::prepare(&plain, &a).unwrap_err().to_string();
    assert!(e.contains("not a study folder"), "{e}");
    assert_eq!(
        std::fs::read_to_string(plain.join("notes.txt")).unwrap(),
        "mine"
    );
}

/// Eight cases on two workers; the same on one worker with two engine threads per case gives the
/// same bits; a rerun computes nothing; a case whose record is removed (as if its worker died)
/// runs again alone and gives the same bits; a failing case is recorded and does not stop the
/// others.
#[test]
fn runs_resume_and_record_failures() {
    let s = study("seed = [1, 2]\nmu_ca = [0.0, 0.3]\nconfinement = [5e5, 1e6]");
    let plan = s.plan(None).unwrap();
    let (d1, d2) = (tmp("run1"), tmp("run2"));
    let a = StudyDir::prepare(&d1, &plan).unwrap();
    let stop = || false;
    let mut starts = Vec::new();
    let mut finished = 0;
    let ra = a
        .run(
            &StudyRunOptions {
                workers: 2,
                threads_per_case: 1,
            },
            &stop,
            &mut |e| match e {
                Event::Start {
                    geneses,
                    cases,
                    done,
                } => starts.push((geneses, cases, done)),
                Event::Case(r) => {
                    assert_eq!(r.status, Status::Done, "{:?}", r.error);
                    finished += 1
                }
                Event::Genesis(_) => {}
            },
        )
        .unwrap();
    assert_eq!(starts, vec![(4, 8, 0)]);
    assert_eq!(finished, 8);
    assert!(
        ra.iter()
            .all(|r| r.status == Status::Done && r.cycles.len() == 1)
    );
    assert!(ra.iter().all(|r| r.cycles[0].resilient_modulus > 50e6));
    let csv = std::fs::read_to_string(d1.join("index.csv")).unwrap();
    assert_eq!(csv.lines().count(), 9);
    assert!(
        csv.starts_with("key,genesis_key,confinement,mu_ca,seed,status"),
        "{csv}"
    );

    let b = StudyDir::prepare(&d2, &plan).unwrap();
    let rb = b
        .run(
            &StudyRunOptions {
                workers: 1,
                threads_per_case: 2,
            },
            &stop,
            &mut |_| {},
        )
        .unwrap();
    for (x, y) in ra.iter().zip(&rb) {
        assert_eq!(x.key, y.key);
        assert_eq!(bits(x), bits(y), "case {}", x.key);
    }

    // Resume: nothing to do.
    let mut start = None;
    let again = StudyDir::open(&d1)
        .unwrap()
        .run(&StudyRunOptions::default(), &stop, &mut |e| {
            if let Event::Start {
                geneses,
                cases,
                done,
            } = e
            {
                start = Some((geneses, cases, done));
            }
        })
        .unwrap();
    assert_eq!(start, Some((0, 0, 8)));
    assert_eq!(again, ra);

    // A case interrupted (its record gone): only it runs again, with the same bits.
    let k = &ra[3].key;
    std::fs::remove_file(d1.join("cases").join(format!("{k}.json"))).unwrap();
    let mut ran = Vec::new();
    let r = StudyDir::open(&d1)
        .unwrap()
        .run(&StudyRunOptions::default(), &stop, &mut |e| {
            if let Event::Case(c) = e {
                ran.push(c.key.clone());
            }
        })
        .unwrap();
    assert_eq!(ran, vec![k.clone()]);
    assert_eq!(bits(&r[3]), bits(&ra[3]));

    // A failing case (a test limit too small to finish a leg) is recorded; the others finish.
    let f = study("seed = [1]\n\"test.max_cycles\" = [5000000, 20]");
    let d3 = tmp("fail");
    let c = StudyDir::create(&f, None, &d3).unwrap();
    let rc = c
        .run(&StudyRunOptions::default(), &stop, &mut |_| {})
        .unwrap();
    let failed: Vec<_> = rc.iter().filter(|r| r.status == Status::Failed).collect();
    assert_eq!(failed.len(), 1);
    assert!(
        failed[0]
            .error
            .as_deref()
            .unwrap()
            .contains("test.max_cycles")
    );
    assert_eq!(rc.iter().filter(|r| r.status == Status::Done).count(), 1);
    let csv = std::fs::read_to_string(d3.join("index.csv")).unwrap();
    assert!(
        csv.contains(",failed,") && csv.contains("test.max_cycles"),
        "{csv}"
    );

    // A stop before anything runs keeps what was there and says so.
    let stop_now = || true;
    let d4 = tmp("stop");
    let e = StudyDir::create(&f, None, &d4)
        .unwrap()
        .run(&StudyRunOptions::default(), &stop_now, &mut |_| {})
        .unwrap_err();
    assert!(matches!(e, triaxial::Error::Stopped { .. }));
    assert!(
        std::fs::read_to_string(d4.join("index.csv"))
            .unwrap()
            .contains(",pending,")
    );
    for d in [d1, d2, d3, d4] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The report's nine NCHRP 1-28A points (Table 6.3, stress-controlled; the shipped `nchrp-nine`
/// study) on the no-grid side, and the MEPDG universal model fitted to them: k1 > 0, k2 > 0
/// (stiffer with bulk stress), k3 ≤ 0 (softer with shear), R² printed.
///
/// **Ignored: it does not pass.** Measured (session 6, 2 busy cores, 362 s): only 4 of the 9
/// points are carried by the AG sphere material (μ = 0.4, packed at 150 kPa with μ_CA = 0, about
/// 160 grains): its strength is q ≈ 35 / 83 / 103 kPa at σ3 = 20.7 / 69 / 138 kPa (the loading
/// leg runs to 45 % axial strain without reaching the point), while Table 6.2's aggregate carries
/// q/σ3 up to 7. The 4 points that run: 14.8 / 45.5 kPa at 20.7 kPa (M_r 9041 / 94.9 MPa — the
/// first is a nearly elastic unloading over a strain of 1e-6), 48.3 kPa at 69 kPa (135.9 MPa),
/// 96.6 kPa at 138 kPa (147.2 MPa). Spheres under-predict the strength of crushed aggregate (the
/// report raises friction for it; clumps are issue 11). Run with `-- --ignored`.
#[test]
#[ignore = "the AG sphere material carries 4 of the 9 NCHRP points; see the docs"]
fn nchrp_nine_points_fit_the_universal_model() {
    let mut s = StudySpec::from_toml(
        triaxial::study::shipped("nchrp-nine").unwrap(),
        "nchrp-nine",
    )
    .unwrap();
    s.axes.insert(
        "grid".into(),
        toml::Value::Array(vec![toml::Value::String("none".into())]),
    );
    let plan = s.plan(None).unwrap();
    assert_eq!(plan.cases.len(), 9);
    assert_eq!(plan.geneses().len(), 1, "the nine points share one genesis");
    let d = tmp("nchrp");
    let dir = StudyDir::prepare(&d, &plan).unwrap();
    let records = dir
        .run(&StudyRunOptions::default(), &|| false, &mut |_| {})
        .unwrap();
    let done: Vec<_> = records
        .iter()
        .filter(|r| r.status == Status::Done)
        .collect();
    for r in &records {
        eprintln!(
            "σ3 {:.1} kPa: {:?} q_peak {:.1} kPa, M_r {:.1} MPa {}",
            r.confinement / 1e3,
            r.status,
            r.cycles.first().map_or(f64::NAN, |c| c.deviator_peak / 1e3),
            r.cycles
                .first()
                .map_or(f64::NAN, |c| c.resilient_modulus / 1e6),
            r.error.clone().unwrap_or_default()
        );
    }
    assert!(done.len() >= 7, "{} of 9 points done", done.len());
    let fits = triaxial::study::fit_records(&records);
    let u = fits.iter().find(|f| f.fit.model == "universal").unwrap();
    eprintln!(
        "universal: k1 {:.2} k2 {:.3} k3 {:.3} R² {:.3}; k-θ: {:?}",
        u.fit.k1,
        u.fit.k2,
        u.fit.k3,
        u.fit.r_squared,
        fits.iter().find(|f| f.fit.model == "k_theta").map(|f| (
            f.fit.k1,
            f.fit.k2,
            f.fit.r_squared
        ))
    );
    for p in &u.points {
        eprintln!(
            "  σ3 {:.1} kPa q {:.1} kPa: DEM {:.1} MPa, fitted {:.1} MPa",
            p[0] / 1e3,
            p[1] / 1e3,
            p[2] / 1e6,
            p[3] / 1e6
        );
    }
    assert!(
        u.fit.k1 > 0.0 && u.fit.k2 > 0.0 && u.fit.k3 <= 0.0,
        "{:?}",
        u.fit
    );
    assert!(u.fit.r_squared.is_finite());
    let _ = std::fs::remove_dir_all(d);
}

/// Every shipped study parses and plans; `size-effect` (README, issue 9) is the 24 cases it
/// states: 2 seeds x 2 μ_CA x grid / none at 80 mm, 4 seeds x 2 μ_CA x grid / none at 120 mm, each
/// case its own genesis (the vessel, the grid and the seed all enter the packing).
#[test]
fn shipped_studies_plan() {
    for (name, text) in triaxial::study::SHIPPED {
        let plan = StudySpec::from_toml(text, name)
            .unwrap()
            .plan(None)
            .unwrap();
        assert!(!plan.cases.is_empty(), "{name}");
    }
    let s = StudySpec::from_toml(
        triaxial::study::shipped("size-effect").unwrap(),
        "size-effect",
    )
    .unwrap();
    let plan = s.plan(None).unwrap();
    assert_eq!(plan.cases.len(), 24);
    assert_eq!(plan.geneses().len(), 24);
}
