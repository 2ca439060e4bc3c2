//! Diagnostic: porosity of a specimen file with measurement spheres of several radii (fractions of
//! the smallest lateral dimension W, capped at H/2), three along the axis as `vessel::measurement_spheres`
//! places them: `cargo run --release -p triaxial --example spheres -- specimen.h5`.
fn main() -> Result<(), triaxial::Error> {
    let path = std::env::args().nth(1).expect("specimen.h5");
    let s = triaxial::io::load_specimen(std::path::Path::new(&path))?;
    let d = s.walls.dimensions(&s.model);
    let c = triaxial::vessel::vessel_centre(&s.model, &s.walls);
    for f in [0.3, 0.35, 0.4, 0.45, 0.5] {
        let r = f * d.lateral().min(0.5 * d.height);
        let z = 0.5 * d.height - 1.25 * r;
        let mut p = 0.0;
        for zz in [-z, 0.0, z] {
            p += s.model.measure([c[0], c[1], c[2] + zz], r)?.porosity / 3.0;
        }
        println!(
            "{path}: r = {f} min(W, H/2) = {:.1} mm: porosity {p:.4}",
            r * 1e3
        );
    }
    Ok(())
}
