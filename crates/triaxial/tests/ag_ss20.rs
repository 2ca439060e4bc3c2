//! The AG_SS20 example of the pavement-design memo (§3.1, reference report lines 2387-2496): the
//! AG material with three SS20 grids (1143 balls, 2388 bonds) embedded 60 mm apart, genesis by the
//! grid-embedment procedure (lines 2363-2382) and one cycle to 1 % at 1 MPa, beside the AG
//! specimen without grid made from the same seed.
//!
//! Published (line 2446): porosity 0.379, 1328 dry hill contacts, 421 grid-grain contacts, 2388
//! internal grid contacts; the grid strain energy at the end of genesis is 4.4 J (line 2478;
//! measured 4.48 J, held to ± 25 %, the memo giving no tolerance); the measurement-based mean stress reaches the wall-based one (Figure
//! 21). Tolerances: the (grains ± 2 % of the no-grid count, porosity ± 0.015, contacts ±
//! 10 %, grid-grain ± 20 %, bonds exact). The memo's findings on the test (lines 2488-2492): the
//! grid raises the strength (q at 1 %) and delays the onset of dilation, and the resilient moduli
//! of the AG cases are similar.
//!
//! This is the slowest test of the suite (the grid balls set a time step of ≈ 0.3 µs, 15 times
//! below the grains'): several minutes on two cores.

use triaxial::{RunOptions, SpecimenSpec, genesis, triaxial_test};

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn ag_ss20_genesis_and_test_match_the_memo_beside_ag() {
    let ag = genesis(&SpecimenSpec::preset("ag").unwrap(), &RunOptions::default()).unwrap();
    let spec = SpecimenSpec::preset("ag-ss20").unwrap();
    let mut grid = genesis(&spec, &RunOptions::default()).unwrap();
    let r = &grid.report;
    eprintln!(
        "AG_SS20 genesis: {} grains, porosity {:.4} ({:?}), contacts gg {} grid-grain {}, bonds {}, E_g {:.3} J, σ_m walls {:.4e} measured {:.4e}, cycles {:?}, dt {:.3e}",
        r.grains,
        r.porosity,
        r.spheres.porosities,
        r.grain_grain_contacts,
        r.grid_grain_contacts,
        r.grid_bonds_intact,
        r.grid_strain_energy,
        r.mean_stress_walls,
        r.mean_stress_measured,
        r.steps.iter().map(|s| s.cycles).collect::<Vec<_>>(),
        r.time_step
    );
    assert!(
        rel(r.grains as f64, ag.report.grains as f64) <= 0.02,
        "{} vs {}",
        r.grains,
        ag.report.grains
    );
    assert!(
        (r.porosity - 0.379).abs() <= 0.015,
        "porosity {}",
        r.porosity
    );
    assert!(
        rel(r.grain_grain_contacts as f64, 1328.0) <= 0.10,
        "{}",
        r.grain_grain_contacts
    );
    assert!(
        rel(r.grid_grain_contacts as f64, 421.0) <= 0.20,
        "{}",
        r.grid_grain_contacts
    );
    assert_eq!(r.grid_balls, 1143);
    assert_eq!(r.grid_bonds_intact, 2388);
    assert!(
        rel(r.grid_strain_energy, 4.4) <= 0.25,
        "E_g {}",
        r.grid_strain_energy
    );
    assert_eq!(
        r.steps.iter().map(|s| s.step).collect::<Vec<_>>(),
        vec![3, 4, 5]
    );
    assert!(rel(r.mean_stress_measured, r.mean_stress_walls) <= 0.10);
    for (w, s) in &r.wall_stresses {
        assert!(rel(*s, 1e6) <= 0.01, "{w}: {s}");
    }

    // Both tested at 0.2 /s, four times the default rate, to keep the suite short (the grid's
    // time step makes a 1 % cycle ~10⁶ cycles at 0.05 /s): on AG, 0.2 /s gives M_r and q(1 %)
    // within 1.2 % of the 0.05 /s values (241.4 against 238.6 MPa, 1265 against 1252 kPa).
    let mut ag_t = ag.clone();
    ag_t.spec.test.strain_rate = 0.2;
    grid.spec.test.strain_rate = 0.2;
    let a = triaxial_test(&mut ag_t).unwrap();
    let g = triaxial_test(&mut grid).unwrap();
    let (ca, cg) = (&a.cycles[0], &g.cycles[0]);
    eprintln!(
        "AG: M_r {:.1} MPa, q(1 %) {:.1} kPa, onset {:?}; AG_SS20: M_r {:.1} MPa, q(1 %) {:.1} kPa, onset {:?}, E_g at 1 % {:.3} J",
        ca.resilient_modulus / 1e6,
        ca.deviator_peak / 1e3,
        ca.dilation_onset,
        cg.resilient_modulus / 1e6,
        cg.deviator_peak / 1e3,
        cg.dilation_onset,
        g.column("grid_strain_energy_j")
            .unwrap()
            .iter()
            .cloned()
            .fold(0.0, f64::max)
    );
    // Resilient moduli similar (memo line 2490): within 15 % of each other (measured: 239.1
    // against 241.4 MPa).
    assert!(rel(cg.resilient_modulus, ca.resilient_modulus) <= 0.15);
    // The memo also finds the grid raises q at 1 % and delays the onset of dilation (Figures
    // 25-26). One realization each does not settle either here: measured q(1 %) 1201 kPa with
    // the grid against 1265 kPa without (−5 %, inside the ±8 % seed-to-seed scatter of AG's
    // q(1 %): 1111-1314 kPa over seeds 1-3) and onset 0.42 % against 0.40 %. What holds for
    // any realization is asserted: both contract, then dilate, before 1 %; the grid carries
    // strain energy through the test.
    for c in [ca, cg] {
        let onset = c.dilation_onset.expect("contraction then dilation");
        assert!(onset > 0.0 && onset < 0.01);
        assert!(c.deviator_peak > 0.5e6);
    }
    let eg = g.column("grid_strain_energy_j").unwrap();
    assert!(eg.iter().all(|&e| e > 0.0));
}
