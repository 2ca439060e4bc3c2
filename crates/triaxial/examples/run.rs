//! Runs a preset's genesis and test and prints what they report, with times:
//! `cargo run --release -p triaxial --example run -- ag [strain_rate] [threads] [seed] [timestep_interval] [max_cycles] [equilibrium_ratio] [vessel_scale]`.
//!
//! `vessel_scale` multiplies the vessel's initial dimensions (the grains keep their sizes).
//!
//! A small `max_cycles` (e.g. 3000) stops genesis step 4 with `NotConverged` after a fixed number of
//! cycles: a deterministic workload for instruction counts (`valgrind --tool=callgrind`).
use std::time::Instant;

fn main() -> Result<(), triaxial::Error> {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("ag");
    let mut spec = triaxial::SpecimenSpec::preset(name)?;
    if let Some(r) = args.get(2) {
        spec.test.strain_rate = r.parse().expect("strain rate");
    }
    let threads = args.get(3).map(|t| t.parse().expect("threads"));
    if let Some(seed) = args.get(4) {
        spec.packing.seed = seed.parse().expect("seed");
    }
    if let Some(k) = args.get(5) {
        spec.packing.timestep_interval = k.parse().expect("timestep interval");
    }
    if let Some(k) = args.get(6) {
        spec.packing.max_cycles = k.parse().expect("max cycles");
    }
    if let Some(r) = args.get(7) {
        spec.packing.equilibrium_ratio = r.parse().expect("equilibrium ratio");
    }
    if let Some(f) = args.get(8) {
        spec.vessel.scale(f.parse().expect("vessel scale"));
    }
    let t0 = Instant::now();
    let mut last = String::new();
    let mut obs = |p: &triaxial::StageProgress| {
        if p.stage != last {
            eprintln!("  {} (limit {})", p.stage, p.limit);
            last = p.stage.clone();
        }
        true
    };
    let mut s = triaxial::genesis_observed(&spec, &triaxial::RunOptions { threads }, &mut obs)
        .map_err(|(e, _)| e)?;
    let tg = t0.elapsed().as_secs_f64();
    let r = &s.report;
    println!(
        "genesis {:.1} s: grains {} n_c {:.4} porosity {:.4} (spheres {:?}, r {:.4}) vessel {:.4}; contacts gg {} gw {} grid-grain {}; coordination {:.3}; bonds {}; E_g {:.3} J; σ_m walls {:.4e} measured {:.4e}; ratio {:.2e}; cycles {} {:?}; dt {:.3e}; dims {:?}",
        tg,
        r.grains,
        r.cloud_porosity,
        r.porosity,
        r.spheres.porosities,
        r.spheres.radius,
        r.porosity_vessel,
        r.grain_grain_contacts,
        r.grain_wall_contacts,
        r.grid_grain_contacts,
        r.coordination,
        r.grid_bonds_intact,
        r.grid_strain_energy,
        r.mean_stress_walls,
        r.mean_stress_measured,
        r.ratio,
        r.cycles,
        r.steps.iter().map(|s| s.cycles).collect::<Vec<_>>(),
        r.time_step,
        r.dimensions
    );
    let t1 = Instant::now();
    let res = triaxial::triaxial_test_observed(&mut s, &mut obs)?;
    println!(
        "test {:.1} s: consolidation {} cycles, dt {:.3e}, interval {}, samples {}, initial porosity {:.4}",
        t1.elapsed().as_secs_f64(),
        res.consolidation_cycles,
        res.time_step,
        res.sample_interval,
        res.samples.len(),
        res.initial_porosity
    );
    for c in &res.cycles {
        println!(
            "cycle {}: M_r {:.1} MPa, tangent {:.1} MPa, secant {:.1} MPa, q_peak {:.4e} Pa at {:.4e}, end q {:.3e} ε {:.4e}, ε_v peak {:.3e}, onset {:?}, hysteresis {:.3e} J/m³, cycles {:?}",
            c.cycle,
            c.resilient_modulus / 1e6,
            c.unloading_tangent / 1e6,
            c.loading_secant / 1e6,
            c.deviator_peak,
            c.strain_peak,
            c.deviator_end,
            c.strain_end,
            c.volumetric_strain_peak,
            c.dilation_onset,
            c.hysteresis_energy,
            c.model_cycles
        );
    }
    Ok(())
}
