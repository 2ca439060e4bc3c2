//! Issue 11: "a clumped AG specimen's modulus and q at 1 % beside the spherical one (more
//! interlock expected: report what is measured)". The `ag-clump` preset is `ag` (memo §3.1:
//! 14-20 mm, 120 × 120 × 240 mm, P_m = 1 MPa, one cycle to 1 % at 1 MPa) with every grain a
//! two-pebble clump (two equal pebbles one radius apart, length / width 1.5) of the spherical
//! grain's volume (`triaxial::shape`). Both are drawn from the same seed, so they have the
//! same grain sizes.

use triaxial::{RunOptions, SpecimenSpec, genesis, triaxial_test};

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn a_clumped_ag_specimen_packs_and_is_tested_beside_the_spherical_one() {
    let mut out = Vec::new();
    for name in ["ag", "ag-clump"] {
        let spec = SpecimenSpec::preset(name).unwrap();
        let t0 = std::time::Instant::now();
        let specimen = genesis(&spec, &RunOptions::default()).unwrap();
        let t_gen = t0.elapsed().as_secs_f64();
        let r = specimen.report.clone();
        let mut s = specimen;
        let res = triaxial_test(&mut s).unwrap();
        let c = &res.cycles[0];
        eprintln!(
            "{name}: {} grains, {} balls, porosity {:.4} (vessel {:.4}), {} grain-grain contacts, ratio {:.2e}, {} genesis cycles ({t_gen:.0} s); M_r {:.1} MPa, q(1 %) {:.1} kPa, ε_v peak {:.3e}, dilation onset {:?} ({:.0} s)",
            r.grains,
            s.model.ball_count(),
            r.porosity,
            r.porosity_vessel,
            r.grain_grain_contacts,
            r.ratio,
            r.cycles,
            c.resilient_modulus / 1e6,
            c.deviator_peak / 1e3,
            c.volumetric_strain_peak,
            c.dilation_onset,
            t0.elapsed().as_secs_f64() - t_gen,
        );
        // Genesis reached its goal: every wall within ε_p = 1 % of P_m, the ratio below ε_lim.
        for (w, st) in &r.wall_stresses {
            assert!(rel(*st, 1e6) <= 0.01, "{name} {w}: {st}");
        }
        assert!(r.ratio <= 8e-3, "{name}: {}", r.ratio);
        out.push((r, c.clone(), s.model.ball_count()));
    }
    let (sph, clu) = (&out[0], &out[1]);
    // The same grains: as many, of the same sizes (so the same solid volume), each clump two
    // pebbles.
    assert_eq!(sph.0.grains, clu.0.grains);
    assert_eq!(clu.2, 2 * sph.2);
    assert!(rel(sph.0.cloud_porosity, clu.0.cloud_porosity) < 1e-12);
    // Measured (AMD EPYC, this seed): ag porosity 0.382, M_r 238.6 MPa, q(1 %) 1252 kPa;
    // ag-clump porosity 0.312, M_r 510.7 MPa, q(1 %) 3351 kPa. The clumps interlock and, at
    // the same packing procedure (μ_CA = 0), also pack denser, so the stiffening mixes shape and
    // density. Held: the clumped specimen is clearly stiffer and stronger.
    assert!(
        clu.1.resilient_modulus > 1.5 * sph.1.resilient_modulus,
        "M_r {} vs {}",
        clu.1.resilient_modulus,
        sph.1.resilient_modulus
    );
    assert!(
        clu.1.deviator_peak > 2.0 * sph.1.deviator_peak,
        "q {} vs {}",
        clu.1.deviator_peak,
        sph.1.deviator_peak
    );
    assert!(clu.0.porosity < sph.0.porosity);
    // The measurement spheres count a clump's union once. Their solid fraction exceeds the
    // whole vessel's (grain volume / vessel volume, exact), which includes the loose layers at
    // the walls, by about as much for both shapes (measured 1.0796 for spheres, 1.0771 for
    // clumps); counting both pebbles whole would raise the clumps' by their overlap, × 1.185
    // for this template.
    let fraction = |r: &triaxial::GenesisReport| (1.0 - r.porosity) / (1.0 - r.porosity_vessel);
    eprintln!(
        "solid fraction measured / vessel: ag {:.4}, ag-clump {:.4}",
        fraction(&sph.0),
        fraction(&clu.0)
    );
    assert!((fraction(&clu.0) - fraction(&sph.0)).abs() < 0.02);
}
