//! The report's published figures for the presets, as checks beside the computed values
//! (`pavegrid genesis | triaxial` print them; the tests assert them).
//!
//! Tolerances are the (relative unless the published value has an absolute band,
//! written here as the equivalent relative tolerance): AG grains 550 ± 10, porosity 0.379 ±
//! 0.015, grain-grain contacts 1362 ± 10 %, resilient modulus 239 MPa ± 15 % (memo lines
//! 2440-2496); AG_SS20 porosity 0.379 ± 0.015, contacts 1328 ± 10 %, grid-grain contacts 421 ±
//! 20 %, 2388 grid bonds intact (exact); Class 5 porosity 0.383 (C5n) and 0.320 (C5b) ± 0.01
//! (hill memo line 3111); C5Q 0.284 / C5Q_SS20 0.290 ± 0.01 and M_r ≈ 332 MPa dry, ≈ 386 MPa
//! moist ± 15 % (memo lines 2519-2523).

use dem_core::validation::Check;

use crate::genesis::GenesisReport;
use crate::spec::SpecimenSpec;
use crate::test::TestResult;

/// The preset a spec is, when its genesis inputs (vessel, material, packing, grid) are exactly
/// the preset of its name: a preset changed but kept under its name is not compared with the
/// report.
fn preset_of(spec: &SpecimenSpec, with_test: bool) -> Option<&str> {
    let p = SpecimenSpec::preset(&spec.name).ok()?;
    let same = p.vessel == spec.vessel
        && p.material == spec.material
        && p.packing == spec.packing
        && p.grid == spec.grid
        && (!with_test || (p.moisture == spec.moisture && p.test == spec.test));
    same.then_some(spec.name.as_str())
}

fn check(
    problem: &'static str,
    quantity: &'static str,
    unit: &'static str,
    published: f64,
    computed: f64,
    tolerance: f64,
    source: &'static str,
) -> Check {
    Check {
        problem,
        quantity,
        unit,
        published,
        computed,
        tolerance,
        source,
    }
}

fn problem(preset: &str) -> Option<&'static str> {
    Some(match preset {
        "ag" => "AG (dry)",
        "ag-wet" => "AG (wet)",
        "ag-ss20" => "AG_SS20 (dry)",
        "ag-ss20-wet" => "AG_SS20 (wet)",
        "c5n" => "C5n (hill, dry)",
        "c5n-wet" => "C5n (hill, wet)",
        "c5n-linear" | "c5n-linear-wet" => "C5n (linear)",
        "c5b" => "C5b (hill, dry)",
        "c5b-wet" => "C5b (hill, wet)",
        "c5b-linear" | "c5b-linear-wet" => "C5b (linear)",
        "c5q" => "C5Q (dry)",
        "c5q-moist" => "C5Q (moist)",
        "c5q-ss20" => "C5Q_SS20 (dry)",
        "c5q-ss20-moist" => "C5Q_SS20 (moist)",
        _ => return None,
    })
}

/// The published genesis figures of a preset (none for other specimens, nor for a preset whose
/// genesis inputs were changed).
pub fn genesis_checks(spec: &SpecimenSpec, r: &GenesisReport) -> Vec<Check> {
    let Some(preset) = preset_of(spec, false) else {
        return Vec::new();
    };
    let Some(p) = problem(preset) else {
        return Vec::new();
    };
    let base = preset
        .trim_end_matches("-wet")
        .trim_end_matches("-moist")
        .trim_end_matches("-linear");
    let por = |published: f64, band: f64, src| {
        check(
            p,
            "porosity (three spheres)",
            "",
            published,
            r.porosity,
            band / published,
            src,
        )
    };
    match base {
        "ag" => vec![
            check(
                p,
                "grains",
                "",
                550.0,
                r.grains as f64,
                10.0 / 550.0,
                "memo line 2427 (≈ 550)",
            ),
            por(0.379, 0.015, "memo line 2446"),
            check(
                p,
                "grain-grain contacts",
                "",
                1362.0,
                r.grain_grain_contacts as f64,
                0.10,
                "memo line 2446",
            ),
        ],
        "ag-ss20" => vec![
            por(0.379, 0.015, "memo line 2446"),
            check(
                p,
                "grain-grain contacts",
                "",
                1328.0,
                r.grain_grain_contacts as f64,
                0.10,
                "memo line 2446",
            ),
            check(
                p,
                "grid-grain contacts",
                "",
                421.0,
                r.grid_grain_contacts as f64,
                0.20,
                "memo line 2446",
            ),
            check(
                p,
                "grid bonds intact",
                "",
                2388.0,
                r.grid_bonds_intact as f64,
                0.0,
                "memo line 2446",
            ),
        ],
        "c5n" => vec![por(0.383, 0.01, "hill memo line 3111")],
        "c5b" => vec![por(0.320, 0.01, "hill memo line 3111")],
        "c5q" => vec![por(0.284, 0.01, "memo line 2523")],
        "c5q-ss20" => vec![por(0.290, 0.01, "memo line 2523")],
        _ => Vec::new(),
    }
}

/// The published test figures of a preset (none when anything of the preset was changed).
pub fn test_checks(spec: &SpecimenSpec, r: &TestResult) -> Vec<Check> {
    let Some(preset) = preset_of(spec, true) else {
        return Vec::new();
    };
    let Some(p) = problem(preset) else {
        return Vec::new();
    };
    let Some(c) = r.cycles.first() else {
        return Vec::new();
    };
    let mr = c.resilient_modulus / 1e6;
    match preset {
        "ag" => vec![check(
            p,
            "resilient modulus, 1 % cycle",
            "MPa",
            239.0,
            mr,
            0.15,
            "memo line 2490, Figure 27",
        )],
        "c5q" | "c5q-ss20" => vec![check(
            p,
            "resilient modulus, 0.02 % cycle",
            "MPa",
            332.0,
            mr,
            0.15,
            "memo line 2519",
        )],
        "c5q-moist" | "c5q-ss20-moist" => {
            vec![check(
                p,
                "resilient modulus, 0.02 % cycle",
                "MPa",
                386.0,
                mr,
                0.15,
                "memo line 2519",
            )]
        }
        _ => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_an_unchanged_preset_is_compared_with_the_report() {
        let ag = SpecimenSpec::preset("ag").unwrap();
        assert_eq!(preset_of(&ag, true), Some("ag"));
        let mut small = ag.clone();
        small.packing.seed = 3;
        assert_eq!(preset_of(&small, false), None);
        let mut slow = ag.clone();
        slow.test.strain_rate = 0.025;
        assert_eq!(preset_of(&slow, false), Some("ag"));
        assert_eq!(preset_of(&slow, true), None);
        let mut other = ag;
        other.name = "mine".into();
        assert_eq!(preset_of(&other, false), None);
    }
}
