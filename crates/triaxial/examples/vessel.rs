//! Diagnostic: a preset's genesis at another material pressure and in another vessel, with the
//! porosity of three measurement spheres of several radii:
//! `cargo run --release -p triaxial --example vessel -- c5n 150e3 cuboid|cyl|preset [seed]`
//! (`cuboid`: the AG vessel 120 × 120 × 240 mm; `cyl`: the Class 5 cylinder 170 × 240 mm; `preset`:
//! the preset's own). It located the Class 5 porosity gap in the cylinder (README, Class 5).
fn main() -> Result<(), triaxial::Error> {
    let a: Vec<String> = std::env::args().collect();
    let mut spec = triaxial::SpecimenSpec::preset(&a[1])?;
    let pm: f64 = a[2].parse().unwrap();
    spec.packing.material_pressure = pm;
    if a[3] == "cuboid" {
        spec.vessel = triaxial::spec::Vessel::Cuboid {
            size: [0.12, 0.12, 0.24],
            effective_modulus: 500e6,
        };
    } else if a[3] == "cyl" {
        spec.vessel = triaxial::spec::Vessel::Cylinder {
            diameter: 0.17,
            height: 0.24,
            effective_modulus: 500e6,
        };
    }
    if let Some(s) = a.get(4) {
        spec.packing.seed = s.parse().unwrap();
    }
    let t = std::time::Instant::now();
    let s = triaxial::genesis(&spec, &triaxial::RunOptions { threads: Some(2) })?;
    let r = &s.report;
    println!(
        "{} {} {} {:.1}s grains {} porosity {:.4} {:?} r {:.4} vessel {:.4} σ walls {:.4e} meas {:.4e} ratio {:.2e} cycles {:?} dims {:?}",
        a[1],
        pm,
        a[3],
        t.elapsed().as_secs_f64(),
        r.grains,
        r.porosity,
        r.spheres.porosities,
        r.spheres.radius,
        r.porosity_vessel,
        r.mean_stress_walls,
        r.mean_stress_measured,
        r.ratio,
        r.steps.iter().map(|s| s.cycles).collect::<Vec<_>>(),
        r.dimensions
    );
    let d = s.walls.dimensions(&s.model);
    let c = triaxial::vessel::vessel_centre(&s.model, &s.walls);
    for r in [0.02, 0.025, 0.03, 0.035, 0.04, 0.045] {
        let z = 0.5 * d.height - 1.25 * r;
        let mut p = 0.0;
        for zz in [-z, 0.0, z] {
            p += s.model.measure([c[0], c[1], c[2] + zz], r)?.porosity / 3.0;
        }
        println!("  r {:.0} mm: {p:.4}", r * 1e3);
    }
    Ok(())
}
