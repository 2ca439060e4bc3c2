//! The report's Appendix C (Tables C.1-C.10, lines 1780-2109): 270 MnPAVE late-spring analyses.
//!
//! Load configuration used (documented in the README with the alternatives that were tried): the MnPAVE
//! standard axle's dual-tire set, 2 × 20 kN at 690 kPa, 343 mm apart ([`lea::damage::DesignAxle::default`]);
//! stresses and deflections under the centre of one tire; damage from ε_t (bottom of asphalt) and ε_v (top of the
//! engineered soil) at the worst search position, traffic 600,000 × 44 kN axles = 54,915 ESALs. Poisson's ratios
//! 0.35 / 0.40 / 0.45 / 0.45. The tolerances below are the measured error statistics with a small margin: they
//! guard against regressions, they are not a claim that MnPAVE is reproduced exactly (it is not; see README).

use lea::damage::{DesignAxle, TransferFunctions, critical_strains, fit_power_law};
use lea::defaults::{APPENDIX_C_REPETITIONS, appendix_c_cases};
use lea::{Accuracy, Point, responses};

const CSV: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/reference/appendix_c_mnpave.csv"
));

struct Row {
    line: usize,
    v: Vec<f64>,
}

fn rows() -> Vec<Row> {
    CSV.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Row {
                line: f[1].parse().unwrap(),
                v: f[2..].iter().map(|x| x.parse().unwrap()).collect(),
            }
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn p95_abs(v: &[f64]) -> f64 {
    let mut a: Vec<f64> = v.iter().map(|x| x.abs()).collect();
    a.sort_by(f64::total_cmp);
    a[((a.len() - 1) as f64 * 0.95).round() as usize]
}

#[test]
fn embedded_structures_are_the_csv_rows() {
    let cases = appendix_c_cases();
    let rows = rows();
    assert_eq!(cases.len(), 270);
    for (c, r) in cases.iter().zip(&rows) {
        assert_eq!(c.line, r.line);
        // hma_in, hma_MPa, base_MPa, eng_soil_MPa, und_soil_MPa, und_soil_ksi, base_mm, eng_soil_mm
        assert!((c.asphalt_mm - r.v[0] * 25.4).abs() < 1e-9 && c.asphalt_mpa == r.v[1]);
        assert!(
            c.base_mpa == r.v[2]
                && c.eng_soil_mpa == r.v[3]
                && c.base_mm == r.v[6]
                && c.eng_soil_mm == r.v[7]
        );
        // undisturbed soil: the printed ksi value (1.16 ksi = 8.0 MPa, 1.09 ksi = 7.5 MPa, …) to 1 %
        assert!(
            (c.und_soil_mpa - r.v[5] * 6.894757).abs() < 0.01 * c.und_soil_mpa,
            "line {}",
            c.line
        );
    }
}

#[test]
fn stresses_deflections_and_damage_of_all_270_rows() {
    let cases = appendix_c_cases();
    let rows = rows();
    let axle = DesignAxle::default();
    let tire = Point::new(axle.loads[1].x, axle.loads[1].y, 0.0);
    let mut err: Vec<Vec<f64>> = vec![Vec::new(); 8];
    let mut ours_bottom_soil = Vec::new();
    let (mut et, mut ev) = (Vec::new(), Vec::new());
    for (c, r) in cases.iter().zip(&rows) {
        let s = c.structure().unwrap();
        let pts: Vec<Point> = c
            .report_depths()
            .iter()
            .map(|&z| Point::new(tire.x, tire.y, z))
            .collect();
        let res = responses(&s, &axle.loads, &pts).unwrap();
        for d in 0..4 {
            let sz = res[d].vertical_stress_compression() / 1e3;
            let w = res[d].deflection() * 1e6;
            err[d].push((sz - r.v[10 + d]) / r.v[10 + d]);
            err[4 + d].push((w - r.v[14 + d]) / r.v[14 + d]);
        }
        ours_bottom_soil.push(res[3].vertical_stress_compression() / 1e3);
        let cs = critical_strains(&s, &axle, 0, 2, &Accuracy::default()).unwrap();
        et.push(cs.tensile_strain);
        ev.push(cs.compressive_strain);
    }
    // (output, |median| bound, 95th percentile bound), measured values in the README with 1-2 points of margin
    let bounds = [
        ("stress top base", 0.12, 0.27),
        ("stress mid base", 0.07, 0.15),
        ("stress bottom base", 0.06, 0.29),
        ("deflection top base", 0.09, 0.125),
        ("deflection mid base", 0.095, 0.13),
        ("deflection bottom base", 0.095, 0.13),
        ("deflection bottom eng soil", 0.07, 0.115),
    ];
    for ((name, med_b, p95_b), e) in bounds.iter().zip([
        &err[0], &err[1], &err[2], &err[4], &err[5], &err[6], &err[7],
    ]) {
        let (m, p) = (median(e.clone()), p95_abs(e));
        assert!(
            m.abs() <= *med_b && p <= *p95_b,
            "{name}: median {m:+.3}, p95 {p:.3}"
        );
    }
    // The report's stress at the bottom of the engineered soil grows with that layer's thickness (17 → 21 → 26
    // kPa in Table C.1), which no surface load can produce; ours falls with depth. The comparison is therefore
    // not asserted; this checks the observation the README makes.
    for t in 0..10 {
        let base = t * 27;
        let rep = |k: usize| rows[base + k].v[13];
        let our = |k: usize| ours_bottom_soil[base + k];
        assert!(rep(18) > rep(0) && our(18) < our(0), "table {t}");
    }

    // transfer functions against the report's damage (ESAL traffic)
    let nf: Vec<f64> = rows
        .iter()
        .map(|r| APPENDIX_C_REPETITIONS / r.v[8])
        .collect();
    let nr: Vec<f64> = rows
        .iter()
        .map(|r| APPENDIX_C_REPETITIONS / r.v[9])
        .collect();
    let stats = |tf: &TransferFunctions| {
        let lf: Vec<f64> = et
            .iter()
            .zip(&rows)
            .map(|(e, r)| (APPENDIX_C_REPETITIONS / tf.fatigue.allowed(*e, 2.5e9) / r.v[8]).ln())
            .collect();
        let lr: Vec<f64> = ev
            .iter()
            .zip(&rows)
            .map(|(e, r)| (APPENDIX_C_REPETITIONS / tf.rutting.allowed(*e) / r.v[9]).ln())
            .collect();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        (mean(&lf).exp(), rms(&lf), mean(&lr).exp(), rms(&lr))
    };
    // the fitted preset is what a fresh fit gives (so its constants cannot drift from the code)
    let ff = fit_power_law(&et, &nf).unwrap();
    let fr = fit_power_law(&ev, &nr).unwrap();
    let preset = TransferFunctions::appendix_c_fit();
    assert!(
        (ff.k / preset.fatigue.k1 - 1.0).abs() < 1e-4
            && (ff.exponent - preset.fatigue.k2).abs() < 1e-4,
        "{ff:?}"
    );
    assert!(
        (fr.k / preset.rutting.k4 - 1.0).abs() < 1e-4
            && (fr.exponent - preset.rutting.k5).abs() < 1e-4,
        "{fr:?}"
    );
    assert!(ff.log_rms < 0.14 && ff.r_squared > 0.97, "{ff:?}");
    assert!(fr.log_rms < 0.095 && fr.r_squared > 0.98, "{fr:?}");
    let (gf, qf, gr, qr) = stats(&preset);
    assert!((gf - 1.0).abs() < 0.01 && (gr - 1.0).abs() < 0.01 && qf < 0.14 && qr < 0.095);
    // MnPAVE's fatigue law as recalled reproduces the report's fatigue damage (geometric-mean ratio ≈ 1): an
    // indirect check of both the coefficients and the load convention. Its rutting law does not.
    let (gf, qf, gr, _) = stats(&TransferFunctions::mnpave_unverified());
    assert!(
        (gf - 1.0).abs() < 0.05 && qf < 0.17,
        "MnPAVE fatigue: {gf} {qf}"
    );
    assert!(gr > 1.5, "MnPAVE rutting as recalled is off: {gr}");
    // The Asphalt Institute law is a different calibration: a third fewer fatigue damages
    let (gf, _, _, _) = stats(&TransferFunctions::asphalt_institute());
    assert!((0.55..0.75).contains(&gf), "AI fatigue: {gf}");
}
