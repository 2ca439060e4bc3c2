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

/// A set that is a whole specimen only with an axis (`gap` set on the dry AG base, `suction` an
/// axis) plans; the same set with no suction anywhere is refused, naming the set and the field.
#[test]
fn a_set_completed_by_an_axis_plans() {
    let text = format!("{SMALL}gap = 1e-3\n[axes]\nsuction = [1e3, 3e4]\n");
    let plan = StudySpec::from_toml(&text, "t.toml")
        .unwrap()
        .plan(None)
        .unwrap();
    assert_eq!(plan.cases.len(), 2);
    for (c, want) in plan.cases.iter().zip([1e3, 3e4]) {
        let m = c.spec.moisture.as_ref().expect("moist");
        assert_eq!((m.suction, m.gap), (want, 1e-3));
    }
    assert_eq!(plan.geneses().len(), 1, "suction is applied after genesis");
    let text = format!("{SMALL}gap = 1e-3\n[axes]\nseed = [1, 2]\n");
    let e = StudySpec::from_toml(&text, "t.toml")
        .unwrap()
        .plan(None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("set") && e.contains("suction"), "{e}");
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

    // The same cases under a plan that names one more axis (a value the set already gives: same
    // inputs, same keys): nothing runs, and the records carry the new plan's axes, so gain
    // factors group the reused cases with the new ones.
    let wider =
        study("seed = [1, 2]\nmu_ca = [0.0, 0.3]\nconfinement = [5e5, 1e6]\nstrain_rate = [0.2]")
            .plan(None)
            .unwrap();
    let w = StudyDir::prepare(&d1, &wider).unwrap();
    let rw = w
        .run(&StudyRunOptions::default(), &stop, &mut |e| {
            assert!(!matches!(e, Event::Case(_)), "a finished case ran again");
        })
        .unwrap();
    for (x, y) in ra.iter().zip(&rw) {
        assert_eq!(x.key, y.key);
        assert_eq!(bits(x), bits(y));
        assert_eq!(y.axes.get("strain_rate"), Some(&serde_json::json!(0.2)));
    }
    let _ = StudyDir::prepare(&d1, &plan).unwrap();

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
/// study: two-pebble AG clumps, 0.025 /s) on the no-grid side, and the MEPDG universal model
/// fitted to them: k1 > 0, k2 > 0 (stiffer with bulk stress), k3 ≤ 0 (softer with shear), R²
/// ≥ 0.9, the fitted M_r beside the DEM value at every point (printed with `--nocapture`).
///
/// Run here: the six points the clump material carries (q/σ3 ≤ 2.2). The other three (q/σ3 =
/// 7.2, Table 6.2's aggregate strength) fail at the study's 2 % strain limit (q = 68 of 149 kPa
/// at σ3 = 20.7 kPa, measured with the shipped study, README), each a minute or more of cycles at
/// 0.025 /s, so they are left to the shipped study; `a_load_the_specimen_cannot_carry_fails_at_
/// the_strain_limit` (tests/small.rs) checks that failure. Measured (AMD EPYC, session 15): M_r
/// 138.1 / 137.3 MPa at σ3 20.7 kPa, 276.8 / 296.0 at 69 kPa, 410.0 / 412.8 at 138 kPa; k1 1576,
/// k2 0.70, k3 −0.49, R² 0.995; the fitted surface within 10.3 % of every point (0.0125 /s: the
/// moduli within 1.4 % of these).
#[test]
fn nchrp_points_fit_the_universal_model() {
    let mut s = StudySpec::from_toml(
        triaxial::study::shipped("nchrp-nine").unwrap(),
        "nchrp-nine",
    )
    .unwrap();
    s.axes.insert(
        "grid".into(),
        toml::Value::Array(vec![toml::Value::String("none".into())]),
    );
    let mut plan = s.plan(None).unwrap();
    assert_eq!(plan.cases.len(), 9);
    assert_eq!(plan.geneses().len(), 1, "the nine points share one genesis");
    let ratio = |c: &triaxial::study::Case| {
        c.spec.test.cycles[0].deviator_max.unwrap() / c.spec.test.confinement
    };
    plan.cases.retain(|c| ratio(c) < 7.0);
    assert_eq!(plan.cases.len(), 6);
    let d = tmp("nchrp");
    let dir = StudyDir::prepare(&d, &plan).unwrap();
    let records = dir
        .run(&StudyRunOptions::default(), &|| false, &mut |_| {})
        .unwrap();
    for r in &records {
        assert_eq!(r.status, Status::Done, "{:?}", r.error);
    }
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
    assert_eq!(u.points.len(), 6);
    for p in &u.points {
        eprintln!(
            "  σ3 {:.1} kPa q {:.1} kPa: DEM {:.1} MPa, fitted {:.1} MPa",
            p[0] / 1e3,
            p[1] / 1e3,
            p[2] / 1e6,
            p[3] / 1e6
        );
        // Every point within 15 % of the fitted surface (measured: ≤ 10.5 %, the two 20.7 kPa points either side).
        assert!((p[3] / p[2] - 1.0).abs() < 0.15, "{p:?}");
    }
    assert!(
        u.fit.k1 > 0.0 && u.fit.k2 > 0.0 && u.fit.k3 <= 0.0,
        "{:?}",
        u.fit
    );
    assert!(u.fit.r_squared >= 0.9, "{:?}", u.fit);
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
    // material-effect (README, issue 9): 2 μ_CA x 2 suctions x 4 seeds x grid / none, the
    // suctions sharing each genesis.
    let s = StudySpec::from_toml(
        triaxial::study::shipped("material-effect").unwrap(),
        "material-effect",
    )
    .unwrap();
    let plan = s.plan(None).unwrap();
    assert_eq!(plan.cases.len(), 32);
    assert_eq!(plan.geneses().len(), 16);
}
