//! The report's Appendix C (Tables C.1-C.10, lines 1780-2109): 270 MnPAVE late-spring analyses, recomputed
//! with [`lea::appendix_c::AppendixCConfig::report`] — one 22 kN wheel (the 44 kN single axle of lines 245-247),
//! Table 5.1 moduli (lines 233-236) × late-spring factors (engineered soil 0.68, lines 911 and 935; the others
//! fitted), overburden in the unbound layers, n = 600,000 and MnPAVE's transfer functions recovered from the
//! table ([`lea::damage::TransferFunctions::mnpave`]). Details and what was fitted: the module docs and the README.
//!
//! Measured over the 270 rows (computed − reported, relative; `cargo run -p lea --release --example appendix_c`):
//!
//! | column | median | median \|error\| | p95 \|error\| | asserted (median, p95) |
//! |---|---|---|---|---|
//! | fatigue damage | +0.19 % | 1.53 % | 3.71 % | 10 % target; 2 %, 5 % |
//! | rutting damage | +0.02 % | 1.63 % | 4.10 % | 10 % target; 2 %, 5 % |
//! | stress, top of base | −0.29 % | 0.44 % | 1.57 % | 3 %, 6 % target; 1 %, 2 % |
//! | stress, middle of base | −1.12 % | 1.26 % | 2.72 % | 3 %, 6 % target; 1.5 %, 3.2 % |
//! | stress, bottom of base | −0.50 % | 1.49 % | 3.45 % | 3 %, 6 % target; 2 %, 4 % |
//! | stress, bottom of engineered soil | +0.27 % | 1.10 % | 2.84 % | 3 %, 6 % target; 1.5 %, 3.5 % |
//! | deflection, top of base | +1.48 % | 1.48 % | 3.05 % | 3 %, 6 % target; 2 %, 3.5 % |
//! | deflection, middle of base | +0.78 % | 0.78 % | 1.82 % | 3 %, 6 % target; 1.2 %, 2.3 % |
//! | deflection, bottom of base | +0.30 % | 0.30 % | 1.06 % | 3 %, 6 % target; 0.7 %, 1.5 % |
//! | deflection, bottom of engineered soil | −2.15 % | 2.17 % | 2.89 % | 3 %, 6 % target; 2.6 %, 3.4 % |
//!
//! The printed precision bounds what can agree: stresses are whole kPa (±0.5 kPa is ±1-3 %), damage factors
//! two decimals (±5.6 % at 0.09). The worst deflection, +9.4 % at line 1997, is a row whose printed bottom-of-soil
//! deflection (851.2 µm) drops a third more below the base than line 1994's with the same soil (a misprint of
//! 951.2 would fit to 2 %).

use lea::appendix_c::{
    AppendixCConfig, AppendixCResults, REFERENCE_CSV, RESULT_COLUMNS, analyse,
    recover_transfer_laws, reference_rows, reproduce,
};
use lea::damage::{PowerLawFit, TransferFunctions};
use lea::defaults::appendix_c_cases;

const CSV: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/reference/appendix_c_mnpave.csv"
));

#[test]
fn embedded_reference_is_the_repository_csv() {
    assert_eq!(
        REFERENCE_CSV, CSV,
        "crates/lea/data/ must stay a copy of tests/data/reference/"
    );
}

#[test]
fn embedded_structures_are_the_csv_rows() {
    let cases = appendix_c_cases();
    let rows = reference_rows().unwrap();
    assert_eq!((cases.len(), rows.len()), (270, 270));
    for ((c, r), text) in cases.iter().zip(&rows).zip(CSV.lines().skip(1)) {
        assert_eq!(c, &r.case);
        let f: Vec<f64> = text
            .split(',')
            .skip(2)
            .map(|x| x.parse().unwrap())
            .collect();
        // hma_in, hma_MPa, base_MPa, eng_soil_MPa, und_soil_MPa, und_soil_ksi, base_mm, eng_soil_mm
        assert!((c.asphalt_mm - f[0] * 25.4).abs() < 1e-9 && c.asphalt_mpa == f[1]);
        assert!(
            c.base_mpa == f[2]
                && c.eng_soil_mpa == f[3]
                && c.base_mm == f[6]
                && c.eng_soil_mm == f[7]
        );
        // the undisturbed soil is the MPa column (8 MPa under every 30 MPa soil); its ksi column says 1.09 ksi
        // (7.5 MPa) for some of those rows, 7 % lower
        assert_eq!(c.und_soil_mpa, f[4], "line {}", c.line);
        assert!(
            (c.und_soil_mpa - f[5] * 6.894757).abs() < 0.07 * c.und_soil_mpa,
            "line {}",
            c.line
        );
        let reported = r.reported.columns();
        for k in 0..10 {
            let same = (reported[k] - f[8 + k]).abs() <= 1e-12 * f[8 + k];
            assert!(same, "line {} {}", c.line, RESULT_COLUMNS[k]);
        }
    }
}

#[test]
fn report_configuration_reproduces_all_270_rows() {
    let (_, _, errors) = reproduce(&AppendixCConfig::report()).unwrap();
    // (measured median |error| bound, measured p95 bound): the figures of the table above with a small margin
    let measured = [
        (0.02, 0.05),
        (0.02, 0.05),
        (0.01, 0.02),
        (0.015, 0.032),
        (0.02, 0.04),
        (0.015, 0.035),
        (0.02, 0.035),
        (0.012, 0.023),
        (0.007, 0.015),
        (0.026, 0.034),
    ];
    for (k, (e, (med, p95))) in errors.iter().zip(measured).enumerate() {
        let msg = format!(
            "{}: median |error| {:.4}, p95 {:.4}",
            e.column, e.median_abs, e.p95_abs
        );
        if k < 2 {
            assert!(e.median_abs <= 0.10, "target: {msg}"); // damage: 10 % median
        } else {
            assert!(e.median_abs <= 0.03 && e.p95_abs <= 0.06, "target: {msg}"); // responses: 3 % / 6 %
        }
        assert!(e.median_abs <= med && e.p95_abs <= p95, "regression: {msg}");
    }
}

/// The recovered fatigue and rutting power laws are `tf`'s, to 1e-4 in the coefficient (relative)
/// and the exponent.
fn assert_laws_are(ff: &PowerLawFit, fr: &PowerLawFit, tf: &TransferFunctions) {
    assert!(
        (ff.k / tf.fatigue.k1 - 1.0).abs() < 1e-4 && (ff.exponent - tf.fatigue.k2).abs() < 1e-4,
        "{ff:?}"
    );
    assert!(
        (fr.k / tf.rutting.k4 - 1.0).abs() < 1e-4 && (fr.exponent - tf.rutting.k5).abs() < 1e-4,
        "{fr:?}"
    );
}

#[test]
fn mnpave_preset_is_the_power_law_of_the_table() {
    let config = AppendixCConfig::report();
    let (rows, computed, _) = reproduce(&config).unwrap();
    let (ff, fr) = recover_transfer_laws(&rows, &computed, config.repetitions).unwrap();
    let tf = TransferFunctions::mnpave();
    assert_eq!(tf, TransferFunctions::preset("mnpave").unwrap());
    assert_laws_are(&ff, &fr, &tf);
    // near-exact power laws: ln-RMS 0.0205 and 0.0212, against 0.013 and 0.0045 from the printing to 0.01 alone
    assert!(ff.log_rms < 0.022 && ff.r_squared > 0.999, "{ff:?}");
    assert!(fr.log_rms < 0.023 && fr.r_squared > 0.999, "{fr:?}");
    // the strains sit where the single wheel puts them: the critical point is on the wheel's axis
    assert!(
        computed
            .iter()
            .all(|a| a.strains.tensile_at == (0.0, 0.0) && a.strains.compressive_at == (0.0, 0.0))
    );
    // the recalled literature laws are not what produced the table
    let recalled = TransferFunctions::mnpave_unverified();
    assert!(
        (recalled.fatigue.k2 - ff.exponent).abs() > 0.05
            && (recalled.rutting.k5 - fr.exponent).abs() > 1.0
    );
}

#[test]
fn a_row_as_a_design_has_the_same_damage() {
    let config = AppendixCConfig::report();
    for case in appendix_c_cases().iter().step_by(53) {
        let a = analyse(case).unwrap();
        let d = config.design(case).unwrap().evaluate().unwrap();
        assert!(
            (d.fatigue_damage / a.results.fatigue_damage - 1.0).abs() < 1e-9,
            "line {}",
            case.line
        );
        assert!(
            (d.rutting_damage / a.results.rutting_damage - 1.0).abs() < 1e-9,
            "line {}",
            case.line
        );
        assert_eq!(
            d.seasons[0].moduli,
            config
                .structure(case)
                .unwrap()
                .layers()
                .iter()
                .map(|l| l.modulus)
                .collect::<Vec<_>>()
        );
    }
}

#[test]
fn stresses_are_load_plus_overburden_and_the_top_of_base_has_none() {
    let config = AppendixCConfig::report();
    let rows = reference_rows().unwrap();
    let a = config.analyse(&rows[18].case).unwrap(); // Table C.1, line 1803: 914 mm engineered soil
    let z = rows[18].case.report_depths();
    assert_eq!(a.results.vertical_stress[0], a.load_stress[0]);
    for ((s, l), z) in a
        .results
        .vertical_stress
        .iter()
        .zip(a.load_stress)
        .zip(z)
        .skip(1)
    {
        assert!((s - l - config.overburden(&rows[18].case, z)).abs() < 1e-9);
    }
    // at the bottom of the 914 mm engineered soil the overburden is most of the printed 26 kPa
    assert!(a.load_stress[3] < 0.2 * a.results.vertical_stress[3]);
    assert!(
        (a.results.vertical_stress[3] * 1e-3 - 26.0).abs() < 1.0,
        "{:?}",
        a.results.vertical_stress
    );
}

#[test]
fn a_wheel_load_and_soil_factor_both_fitted_agree_better_still() {
    // AppendixCConfig::best_fit(): with the load and the engineered-soil factor free as well, the fit moves to
    // 23.9 kN and 0.781 (not 22 kN and 0.68), and every column agrees to about the printed precision
    let best = AppendixCConfig::best_fit();
    let (rows, computed, e) = reproduce(&best).unwrap();
    let (_, _, r) = reproduce(&AppendixCConfig::report()).unwrap();
    for k in 0..10 {
        // no column worse by more than 0.2 points (the stresses are printed to 1 kPa)
        assert!(
            e[k].median_abs <= r[k].median_abs + 2e-3,
            "{:?} vs {:?}",
            e[k],
            r[k]
        );
    }
    for k in 6..9 {
        assert!(
            e[k].p95_abs < 0.006 && e[k].p95_abs < 0.6 * r[k].p95_abs,
            "{:?}",
            e[k]
        );
    }
    assert!(
        e[0].median_abs < 0.008 && e[1].median_abs < 0.008,
        "{:?} {:?}",
        e[0],
        e[1]
    );
    // its transfer functions are the power laws of its strains
    let (ff, fr) = recover_transfer_laws(&rows, &computed, best.repetitions).unwrap();
    let tf = &best.transfer;
    assert_laws_are(&ff, &fr, tf);
    assert!(ff.log_rms < 0.015 && fr.log_rms < 0.01, "{ff:?} {fr:?}");
}

#[test]
fn comparison_csv_is_the_reference_plus_computed_columns() {
    let (_, computed, _) = reproduce(&AppendixCConfig::report()).unwrap();
    let results: Vec<AppendixCResults> = computed.iter().map(|a| a.results).collect();
    let text = lea::output::appendix_c_csv(&results).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let ref_header = CSV.lines().next().unwrap();
    let extra: Vec<String> = RESULT_COLUMNS
        .iter()
        .map(|c| format!("{c}_computed"))
        .collect();
    assert_eq!(header, format!("{ref_header},{}", extra.join(",")));
    let body: Vec<&str> = lines.collect();
    assert_eq!(body.len(), 270);
    for ((line, r), reference) in body.iter().zip(&results).zip(CSV.lines().skip(1)) {
        assert!(line.starts_with(&format!("{reference},")));
        let v: Vec<f64> = line
            .split(',')
            .skip(20)
            .map(|x| x.parse().unwrap())
            .collect();
        for (a, b) in v.iter().zip(r.columns()) {
            assert!((a - b).abs() <= 1e-6 * b.abs());
        }
    }
    assert!(lea::output::appendix_c_csv(&results[..3]).is_err());
}

#[test]
fn bad_configurations_name_the_field() {
    let case = &appendix_c_cases()[0];
    let mut c = AppendixCConfig::report();
    c.late_spring_factors[1] = 0.0;
    let e = c.analyse(case).unwrap_err().to_string();
    assert!(
        e.contains("late_spring_factors[1]") && e.contains("> 0"),
        "{e}"
    );
    let mut c = AppendixCConfig::report();
    c.poisson[3] = 0.5;
    assert!(
        c.analyse(case)
            .unwrap_err()
            .to_string()
            .contains("poisson[3]")
    );
    let mut c = AppendixCConfig::report();
    c.tire_pressure = f64::NAN;
    assert!(
        c.validate()
            .unwrap_err()
            .to_string()
            .contains("tire_pressure")
    );
    let mut c = AppendixCConfig::report();
    c.unit_weights[0] = -1.0;
    assert!(
        c.validate()
            .unwrap_err()
            .to_string()
            .contains("unit_weights[0]")
    );
}

/// A stiffer base lowers fatigue damage but can raise rutting damage: the report's own table does so for the
/// structure of `pavegrid demo` (4 in asphalt, 254 mm base, 610 mm engineered soil at 30 MPa): rutting 1.81 at a
/// 40 MPa base (line 1798), 1.90 at 60 MPa (line 1831), 1.82 at 80 MPa (line 1864), then lower; fatigue falls
/// throughout. The reproduction keeps both trends, so a gain of 1.2-1.5 on this base shortens the rutting life.
#[test]
fn a_stiffer_base_can_raise_rutting_damage_as_the_report_does() {
    let rows = reference_rows().unwrap();
    let config = AppendixCConfig::report();
    let pick = |line: usize| rows.iter().find(|r| r.case.line == line).unwrap();
    let (a, b) = (pick(1798), pick(1831));
    assert_eq!((a.case.base_mpa, b.case.base_mpa), (40.0, 60.0));
    assert!(b.reported.rutting_damage > a.reported.rutting_damage);
    assert!(b.reported.fatigue_damage < a.reported.fatigue_damage);
    let ca = config.analyse(&a.case).unwrap().results;
    let cb = config.analyse(&b.case).unwrap().results;
    assert!(
        cb.rutting_damage > ca.rutting_damage,
        "{} vs {}",
        cb.rutting_damage,
        ca.rutting_damage
    );
    assert!(cb.fatigue_damage < ca.fatigue_damage);
    // The same through the design machinery with a gain of 1.5 on the 40 MPa base (60 MPa).
    let c = config.design(&a.case).unwrap().compare_gain(1.5).unwrap();
    assert!(c.with.rutting_damage > c.without.rutting_damage);
    assert!(c.with.fatigue_damage < c.without.fatigue_damage);
    assert!((c.with.rutting_damage / cb.rutting_damage - 1.0).abs() < 1e-9);
}
