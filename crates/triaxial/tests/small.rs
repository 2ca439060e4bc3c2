//! Small specimens (the AG material in an 80 × 80 × 160 mm vessel, ≈ 160 grains) for what does
//! not need the memo's size: determinism across threads and across a restart between genesis
//! and test, stress-controlled cycles, several cycles, moisture, and bad input.

use triaxial::spec::{CycleSpec, MoistureSpec, Vessel};
use triaxial::{Error, RunOptions, SpecimenSpec, genesis, triaxial_test};

fn small() -> SpecimenSpec {
    let mut s = SpecimenSpec::preset("ag").unwrap();
    s.name = "small".into();
    s.vessel = Vessel::Cuboid {
        size: [0.08, 0.08, 0.16],
        effective_modulus: 500e6,
    };
    s.test.cycles = vec![CycleSpec::strain(1e-3), CycleSpec::strain(2e-3)];
    s.test.strain_rate = 0.2;
    s
}

fn bits(r: &triaxial::TestResult) -> Vec<u64> {
    r.samples
        .iter()
        .flat_map(|row| row.iter().map(|v| v.to_bits()))
        .collect()
}

fn positions(s: &triaxial::Specimen) -> Vec<u64> {
    s.model
        .balls()
        .pos
        .iter()
        .flat_map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
        .collect()
}

#[test]
fn genesis_and_test_are_bitwise_identical_at_one_and_two_threads_and_across_a_restart() {
    let spec = small();
    let g1 = genesis(&spec, &RunOptions { threads: Some(1) }).unwrap();
    let g2 = genesis(&spec, &RunOptions { threads: Some(2) }).unwrap();
    assert_eq!(positions(&g1), positions(&g2));
    assert_eq!(g1.report, g2.report);
    let (mut a, mut b) = (g1.clone(), g2.clone());
    let ra = triaxial_test(&mut a).unwrap();
    let rb = triaxial_test(&mut b).unwrap();
    assert_eq!(bits(&ra), bits(&rb));
    assert_eq!(positions(&a), positions(&b));

    // Restart: the specimen through its HDF5 file gives the same test, bit for bit.
    let dir = std::env::temp_dir().join(format!("triaxial-restart-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("specimen.h5");
    triaxial::io::save_specimen(&g1, &path).unwrap();
    let mut loaded = triaxial::io::load_specimen(&path).unwrap();
    assert_eq!(loaded.report, g1.report);
    assert_eq!(loaded.spec, g1.spec);
    loaded.model.set_threads(Some(2)).unwrap();
    let rl = triaxial_test(&mut loaded).unwrap();
    assert_eq!(bits(&rl), bits(&ra));
    assert_eq!(positions(&loaded), positions(&a));
    // The test file carries the final state and reads back as a specimen.
    let tpath = dir.join("triaxial.h5");
    triaxial::io::save_test(&a, &ra, &tpath).unwrap();
    let after = triaxial::io::load_specimen(&tpath).unwrap();
    assert_eq!(positions(&after), positions(&a));
    std::fs::remove_dir_all(&dir).ok();

    // Two strain-controlled cycles, each with a modulus and unloading to q = 0.
    assert_eq!(ra.cycles.len(), 2);
    for c in &ra.cycles {
        assert!(
            c.resilient_modulus > 0.0 && c.deviator_end <= 0.0 && c.recoverable_strain > 0.0,
            "{c:?}"
        );
    }
    assert!(ra.cycles[1].strain_peak >= 2e-3);
}

#[test]
fn stress_controlled_cycles_turn_at_their_deviator_stresses() {
    let mut spec = small();
    spec.test.cycles = vec![
        CycleSpec::stress(50e3, 400e3),
        CycleSpec::stress(50e3, 400e3),
    ];
    let mut s = genesis(&spec, &RunOptions::default()).unwrap();
    let r = triaxial_test(&mut s).unwrap();
    for c in &r.cycles {
        assert!(c.stress_controlled);
        assert!(c.deviator_peak >= 400e3 && c.deviator_peak < 450e3, "{c:?}");
        assert!(c.deviator_end <= 50e3 && c.deviator_end > 0.0, "{c:?}");
        assert!(c.resilient_modulus > 0.0);
    }
    // The second repetition of the same sequence is stiffer or as stiff and has less
    // permanent strain (shakedown).
    assert!(r.cycles[1].permanent_strain < r.cycles[0].permanent_strain);
}

/// `test.max_axial_strain`: a loading leg that reaches it before its deviator stress fails the
/// test with `SpecimenFailed` (a run error, not an input error) naming the strain, the limit and
/// the stress reached; validation checks the limit's range and the strain targets below it.
#[test]
fn a_load_the_specimen_cannot_carry_fails_at_the_strain_limit() {
    let mut spec = small();
    spec.test.cycles = vec![CycleSpec::stress(0.0, 50e6)];
    spec.test.max_axial_strain = Some(2e-3);
    let mut s = genesis(&spec, &RunOptions::default()).unwrap();
    match triaxial_test(&mut s) {
        Err(
            e @ Error::SpecimenFailed {
                axial_strain,
                limit,
                deviator,
                target,
                ..
            },
        ) => {
            assert!(!e.is_config());
            assert_eq!(limit, 2e-3);
            assert_eq!(target, 50e6);
            assert!((2e-3..2.1e-3).contains(&axial_strain), "{e}");
            assert!(deviator > 0.0 && deviator < 50e6, "{e}");
            let m = e.to_string();
            assert!(
                m.contains("test cycle 1 loading") && m.contains("test.max_axial_strain = 0.002"),
                "{m}"
            );
        }
        other => panic!("{other:?}"),
    }
    // Bad limits name their field.
    for (limit, cycles, field) in [
        (0.0, vec![CycleSpec::strain(1e-3)], "test.max_axial_strain"),
        (1.5, vec![CycleSpec::strain(1e-3)], "test.max_axial_strain"),
        (
            1e-3,
            vec![CycleSpec::strain(5e-4), CycleSpec::strain(1e-3)],
            "test.cycles[1].axial_strain",
        ),
    ] {
        let mut bad = small();
        bad.test.max_axial_strain = Some(limit);
        bad.test.cycles = cycles;
        match bad.validate() {
            Err(e) => assert!(e.is_config() && e.to_string().contains(field), "{e}"),
            Ok(()) => panic!("accepted {limit}"),
        }
    }
}

#[test]
fn strain_increment_cycles_load_by_their_amount_from_each_cycles_start() {
    // Two cycles "at 0.05 %" in both readings. From the test's start, the second cycle starts
    // beyond (or near) 0.05 % because of the first cycle's permanent strain, so it loads by less
    // than 0.05 %; from the cycle's start, each loads by 0.05 % (plus at most one step's travel).
    let mut spec = small();
    spec.test.cycles = vec![CycleSpec::strain_increment(5e-4); 2];
    let g = genesis(&spec, &RunOptions::default()).unwrap();
    let mut s = g.clone();
    let r = triaxial_test(&mut s).unwrap();
    assert_eq!(r.cycles.len(), 2);
    for c in &r.cycles {
        assert!(!c.stress_controlled);
        assert_eq!(c.target, 5e-4);
        let loaded = c.strain_peak - c.strain_start;
        assert!((5e-4..5.5e-4).contains(&loaded), "{c:?}");
        assert!(
            c.recoverable_strain > 0.05 * 5e-4 && c.resilient_modulus > 0.0,
            "{c:?}"
        );
    }
    assert!(r.cycles[0].permanent_strain > 0.0, "{:?}", r.cycles[0]);
    // The same specimen with the targets from the test's start: the second cycle loads by less.
    let mut s = g.clone();
    s.spec.test.cycles = vec![CycleSpec::strain(5e-4); 2];
    let a = triaxial_test(&mut s).unwrap();
    assert!(
        a.cycles[1].strain_peak - a.cycles[1].strain_start
            < r.cycles[1].strain_peak - r.cycles[1].strain_start,
        "{:?} vs {:?}",
        a.cycles[1],
        r.cycles[1]
    );
    // Both readings at once is refused, naming the key.
    let mut bad = small();
    bad.test.cycles = vec![CycleSpec {
        axial_strain: Some(5e-4),
        ..CycleSpec::strain_increment(5e-4)
    }];
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("test.cycles[0].axial_strain_increment"), "{e}");
    bad.test.cycles = vec![CycleSpec::strain_increment(0.7)];
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("test.cycles[0].axial_strain_increment"), "{e}");
}

#[test]
fn moisture_makes_bridges_and_linear_material_refuses_it() {
    let mut spec = small();
    spec.moisture = Some(MoistureSpec {
        suction: 20e3,
        gap: 3e-3,
    });
    spec.test.cycles = vec![CycleSpec::strain(1e-3)];
    let mut s = genesis(&spec, &RunOptions::default()).unwrap();
    let r = triaxial_test(&mut s).unwrap();
    assert!(
        r.wet_contacts > s.report.grain_grain_contacts,
        "{}",
        r.wet_contacts
    );

    spec.material.contact = triaxial::spec::GrainContact::Linear {
        effective_modulus: 500e6,
        stiffness_ratio: 1.5,
    };
    let mut s = genesis(&spec, &RunOptions::default()).unwrap();
    let e = triaxial_test(&mut s).unwrap_err().to_string();
    assert!(e.contains("moisture") && e.contains("hill"), "{e}");
}

#[test]
fn bad_input_is_a_clear_error_naming_the_field() {
    let err = |s: &SpecimenSpec| match genesis(s, &RunOptions::default()) {
        Err(e) => (e.is_config(), e.to_string()),
        Ok(_) => panic!("accepted"),
    };
    // A gradation whose fractions do not sum to 1.
    let mut s = small();
    s.material.gradation = triaxial::spec::GradationChoice::Bins {
        bins: vec![
            triaxial::gradation::Bin {
                d_lower: 0.014,
                d_upper: 0.017,
                fraction: 0.5,
            },
            triaxial::gradation::Bin {
                d_lower: 0.017,
                d_upper: 0.020,
                fraction: 0.4,
            },
        ],
    };
    let (cfg, e) = err(&s);
    assert!(
        cfg && e.contains("material.gradation.bins[*].fraction"),
        "{e}"
    );
    // A cloud porosity that cannot hold the grains.
    let mut s = small();
    s.packing.cloud_porosity = 0.2;
    let (cfg, e) = err(&s);
    assert!(
        cfg && e.contains("packing.cloud_porosity") && e.contains("cannot fit"),
        "{e}"
    );
    // A grid that does not fit the vessel.
    let mut s = small();
    s.grid = Some(triaxial::spec::GridChoice {
        preset: Some("ss20".into()),
        spec: None,
        cross_elements: None,
    });
    let (cfg, e) = err(&s);
    assert!(
        cfg && e.starts_with("grid") && e.contains("fit inside the vessel"),
        "{e}"
    );
    // Grains larger than the vessel.
    let mut s = small();
    s.vessel = Vessel::Cuboid {
        size: [0.015, 0.1, 0.1],
        effective_modulus: 500e6,
    };
    let (cfg, e) = err(&s);
    assert!(cfg && e.contains("material.gradation"), "{e}");
    // A target strain <= 0, a confinement <= 0.
    let mut s = small();
    s.test.cycles = vec![CycleSpec::strain(-0.01)];
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("test.cycles[0].axial_strain"), "{e}");
    let mut s = small();
    s.test.confinement = 0.0;
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("test.confinement") && e.contains("> 0"), "{e}");
    // An unknown preset.
    let e = SpecimenSpec::preset("agg").unwrap_err();
    assert!(
        matches!(e, Error::InvalidParameter { .. }) && e.to_string().contains("c5q-ss20"),
        "{e}"
    );
}

#[test]
fn a_step_that_does_not_converge_says_so_and_keeps_the_state() {
    let mut spec = small();
    spec.packing.max_cycles = 300;
    match triaxial::genesis_observed(&spec, &RunOptions::default(), &mut |_| true) {
        Err((e @ Error::NotConverged { .. }, Some(model))) => {
            let t = e.to_string();
            assert!(t.contains("packing.max_cycles") && t.contains("300"), "{t}");
            assert!(model.cycle_count() > 0 && model.ball_count() > 0);
        }
        Err((e, m)) => panic!("{e} (model kept: {})", m.is_some()),
        Ok(_) => panic!("converged in 300 cycles"),
    }
    // Stopping through the observer.
    let mut n = 0;
    match triaxial::genesis_observed(&small(), &RunOptions::default(), &mut |_| {
        n += 1;
        n < 3
    }) {
        Err((Error::Stopped { stage, .. }, Some(_))) => {
            assert!(stage.contains("step 3"), "{stage}")
        }
        other => panic!("{:?}", other.err().map(|e| e.0.to_string())),
    }
}

/// Issue 11: "the triaxial crate's gradations can draw clumps from templates (a template per
/// bin, scaled to the bin's size by volume-equivalent diameter)". Two bins (10-14 mm and
/// 14-20 mm, half the mass each) with a two-pebble and a three-pebble template: every clump of
/// the packed small specimen has its bin's template (its diameter from its mass, ρ π d³ / 6),
/// both bins are drawn, and genesis reaches its goal. The templates go with the bins largest
/// first (`Gradation::bins`), though the spec lists the bins smallest first.
#[test]
fn a_template_per_gradation_bin_gives_each_grain_its_bins_shape() {
    use triaxial::gradation::Bin;
    use triaxial::shape::GrainShape;
    use triaxial::spec::GradationChoice;
    let mut spec = small();
    spec.material.gradation = GradationChoice::Bins {
        bins: vec![
            Bin {
                d_lower: 0.010,
                d_upper: 0.014,
                fraction: 0.5,
            },
            Bin {
                d_lower: 0.014,
                d_upper: 0.020,
                fraction: 0.5,
            },
        ],
    };
    spec.material.shape = GrainShape::ClumpsByBin {
        templates: vec![
            vec![
                [-0.6, 0.0, 0.0, 1.0],
                [0.0, 0.0, 0.0, 1.0],
                [0.6, 0.0, 0.0, 1.0],
            ],
            vec![[-0.5, 0.0, 0.0, 1.0], [0.5, 0.0, 0.0, 1.0]],
        ],
    };
    let g = genesis(&spec, &RunOptions::default()).unwrap();
    for (w, st) in &g.report.wall_stresses {
        assert!((st / 1e6 - 1.0).abs() <= 0.01, "{w}: {st}");
    }
    let m = &g.model;
    let rho = spec.material.density;
    let mut counts = [0usize; 2];
    for (k, &id) in m.clump_ids().iter().enumerate() {
        let d = (6.0 * m.clumps()[k].mass() / (std::f64::consts::PI * rho)).cbrt();
        let n = m.clump_pebbles(id).unwrap().len();
        assert!((0.010 - 1e-12..=0.020 + 1e-12).contains(&d), "d = {d}");
        // Exactly 14 mm would take the larger bin's template (drawn with probability 0).
        assert_eq!(n, if d < 0.014 { 2 } else { 3 }, "clump {id}: d = {d} m");
        counts[n - 2] += 1;
    }
    assert!(counts[0] > 0 && counts[1] > 0, "{counts:?}");
    assert_eq!(counts[0] + counts[1], g.report.grains);
    eprintln!(
        "clumps by bin: {counts:?}, porosity {:.4}",
        g.report.porosity
    );
}
