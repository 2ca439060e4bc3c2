//! The AG example of the pavement-design memo (§3.1, reference report lines 2387-2496): genesis
//! of ≈ 550 grains of 14-20 mm in a 120 × 120 × 240 mm polyaxial vessel at P_m = 1 MPa, then one
//! load-unload cycle at 1 MPa confinement to 1 % axial strain.
//!
//! Published: ≈ 550 grains (line 2427), porosity 0.379 and 1362 dry hill contacts (line 2446),
//! resilient modulus 239 MPa (line 2490, Figure 27); the response contracts, then dilates (Figure
//! 26). Tolerances: the (grains ± 10, porosity ± 0.015, contacts ± 10 %, M_r ± 15 %).
//! Inputs the memo leaves out and that we chose: the measurement spheres
//! (`triaxial::vessel::measurement_spheres`), the strain rate (0.05 /s, checked quasi-static
//! below: halving it changes M_r by < 2 %), the platen ramp (5 % of the leg), the calm
//! interval of the cloud's relaxation (10 cycles). A packing is one random draw: the modulus is also checked as the mean of three
//! seeds.

use triaxial::{RunOptions, SpecimenSpec, genesis, triaxial_test};

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn ag_genesis_and_the_one_percent_cycle_match_the_memo() {
    let spec = SpecimenSpec::preset("ag").unwrap();
    let specimen = genesis(&spec, &RunOptions::default()).unwrap();
    let r = &specimen.report;
    eprintln!(
        "AG genesis: {} grains, porosity {:.4} ({:?}), {} grain-grain contacts, σ_m walls {:.4e} measured {:.4e}, {} cycles",
        r.grains,
        r.porosity,
        r.spheres.porosities,
        r.grain_grain_contacts,
        r.mean_stress_walls,
        r.mean_stress_measured,
        r.cycles
    );
    assert!(
        (r.grains as f64 - 550.0).abs() <= 10.0,
        "grains {}",
        r.grains
    );
    assert!(
        (r.porosity - 0.379).abs() <= 0.015,
        "porosity {}",
        r.porosity
    );
    assert!(
        rel(r.grain_grain_contacts as f64, 1362.0) <= 0.10,
        "contacts {}",
        r.grain_grain_contacts
    );
    // Step 4 ends with every wall within ε_p = 1 % of P_m and the ratio below ε_lim = 8e-3.
    for (w, s) in &r.wall_stresses {
        assert!(rel(*s, 1e6) <= 0.01, "{w}: {s}");
    }
    assert!(r.ratio <= 8e-3, "{}", r.ratio);
    // The material is well connected: the measurement-based mean stress has reached the
    // wall-based one (memo Figure 21), within 10 %.
    assert!(
        rel(r.mean_stress_measured, r.mean_stress_walls) <= 0.10,
        "{} vs {}",
        r.mean_stress_measured,
        r.mean_stress_walls
    );

    // One cycle to 1 % at 1 MPa (the preset's test), and the same at half the strain rate.
    let mut dry = specimen.clone();
    let res = triaxial_test(&mut dry).unwrap();
    let c = &res.cycles[0];
    eprintln!(
        "AG test: M_r {:.1} MPa, q(1 %) {:.1} kPa, ε_v at the peak {:.3e}, dilation onset {:?}, {} + {} cycles",
        c.resilient_modulus / 1e6,
        c.deviator_peak / 1e3,
        c.volumetric_strain_peak,
        c.dilation_onset,
        c.model_cycles[0],
        c.model_cycles[1]
    );
    assert!(
        rel(c.resilient_modulus, 239e6) <= 0.15,
        "M_r {}",
        c.resilient_modulus
    );
    // One packing is one draw: the modulus scatters from seed to seed (234-257 MPa measured
    // over seeds 1-3 and 10001 at 0.1 /s). The mean over the preset's seed and two more is held to the
    // same 15 %.
    let mut moduli = vec![c.resilient_modulus];
    for seed in [1, 2] {
        let mut sp = spec.clone();
        sp.packing.seed = seed;
        let mut s = genesis(&sp, &RunOptions::default()).unwrap();
        moduli.push(triaxial_test(&mut s).unwrap().cycles[0].resilient_modulus);
    }
    let mean = moduli.iter().sum::<f64>() / moduli.len() as f64;
    eprintln!(
        "AG M_r over seeds 10001, 1, 2: {:?} MPa, mean {:.1} MPa",
        moduli
            .iter()
            .map(|m| (m / 1e5).round() / 10.0)
            .collect::<Vec<_>>(),
        mean / 1e6
    );
    assert!(rel(mean, 239e6) <= 0.15, "mean M_r {mean}");
    assert!(
        c.strain_peak >= 0.01 && c.strain_peak < 0.0101,
        "{}",
        c.strain_peak
    );
    assert!(c.deviator_end <= 0.0 && c.deviator_end > -0.01 * c.deviator_peak);
    assert!(c.deviator_peak > 0.0);
    // Contraction, then dilation: ε_v peaks (most contracted) before 1 % and is lower at 1 %.
    let onset = c
        .dilation_onset
        .expect("the AG specimen dilates before 1 %");
    assert!(onset > 0.0 && onset < 0.01, "{onset}");
    let ev = res.column("volumetric_strain").unwrap();
    let max_ev = ev.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!(max_ev > 0.0 && c.volumetric_strain_peak < max_ev);

    let mut slow_spec = specimen.clone();
    slow_spec.spec.test.strain_rate = 0.025;
    let slow = triaxial_test(&mut slow_spec).unwrap();
    let ratio = slow.cycles[0].resilient_modulus / c.resilient_modulus;
    eprintln!(
        "AG at 0.025 /s: M_r {:.1} MPa (ratio {ratio:.4})",
        slow.cycles[0].resilient_modulus / 1e6
    );
    assert!(
        (ratio - 1.0).abs() < 0.02,
        "halving the strain rate changed M_r by {ratio}"
    );

    // Moisture (20 kPa within 3 mm, memo line 2488) raises the strength q at 1 %.
    let mut wet = specimen.clone();
    wet.spec.moisture = Some(triaxial::spec::MoistureSpec {
        suction: 20e3,
        gap: 3e-3,
    });
    let w = triaxial_test(&mut wet).unwrap();
    eprintln!(
        "AG wet: {} wet contacts, M_r {:.1} MPa, q(1 %) {:.1} kPa",
        w.wet_contacts,
        w.cycles[0].resilient_modulus / 1e6,
        w.cycles[0].deviator_peak / 1e3
    );
    assert!(w.wet_contacts > r.grain_grain_contacts);
    assert!(w.cycles[0].deviator_peak > c.deviator_peak);
}
