//! Reproduces the report's Appendix C (270 MnPAVE structures) and prints the error tables and the transfer
//! function fit quoted in the crate README:
//!
//! ```text
//! cargo run -p lea --release --example appendix_c
//! ```
use lea::damage::{DesignAxle, TransferFunctions, critical_strains, fit_power_law};
use lea::defaults::{APPENDIX_C_REPETITIONS, appendix_c_cases};
use lea::{Accuracy, Point, responses};

const CSV: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/reference/appendix_c_mnpave.csv"
));

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let i = ((v.len() - 1) as f64 * p).round() as usize;
    v[i]
}

fn main() -> Result<(), lea::Error> {
    let rows: Vec<Vec<f64>> = CSV
        .lines()
        .skip(1)
        .map(|l| l.split(',').skip(2).map(|x| x.parse().unwrap()).collect())
        .collect();
    let cases = appendix_c_cases();
    let axle = DesignAxle::default();
    // where the reported stresses and deflections are taken: "worst" (default) or "tire" (under a tire centre)
    let at_tire = std::env::args().any(|a| a == "tire");
    let tire = (axle.loads[1].x, axle.loads[1].y);
    let names = [
        "stress top base",
        "stress mid base",
        "stress bottom base",
        "stress bottom eng soil",
        "defl top base",
        "defl mid base",
        "defl bottom base",
        "defl bottom eng soil",
    ];
    let mut errs: Vec<Vec<(f64, usize)>> = vec![Vec::new(); 8];
    let (mut et, mut ev, mut nf, mut nr) = (vec![], vec![], vec![], vec![]);
    for (k, (c, row)) in cases.iter().zip(&rows).enumerate() {
        let s = c.structure()?;
        // each reported quantity at its worst position among the design-axle search positions
        let pos = if at_tire {
            vec![tire]
        } else {
            axle.search_positions()
        };
        let z = c.report_depths();
        let pts: Vec<Point> = z
            .iter()
            .flat_map(|&z| pos.iter().map(move |&(x, y)| Point::new(x, y, z)))
            .collect();
        let r = responses(&s, &axle.loads, &pts)?;
        for d in 0..4 {
            let block = &r[d * pos.len()..(d + 1) * pos.len()];
            let sz = block
                .iter()
                .map(|p| p.vertical_stress_compression() / 1e3)
                .fold(f64::MIN, f64::max);
            let w = block
                .iter()
                .map(|p| p.deflection() * 1e6)
                .fold(f64::MIN, f64::max);
            errs[d].push(((sz - row[10 + d]) / row[10 + d], k));
            errs[4 + d].push(((w - row[14 + d]) / row[14 + d], k));
        }
        let cs = critical_strains(&s, &axle, 0, 2, &Accuracy::default())?;
        et.push(cs.tensile_strain);
        ev.push(cs.compressive_strain);
        nf.push(APPENDIX_C_REPETITIONS / row[8]);
        nr.push(APPENDIX_C_REPETITIONS / row[9]);
    }
    println!("| output | median error | 95th percentile of |error| | worst row (line) |");
    println!("|---|---|---|---|");
    for (i, e) in errs.iter().enumerate() {
        let mut signed: Vec<f64> = e.iter().map(|v| v.0).collect();
        let mut abs: Vec<f64> = e.iter().map(|v| v.0.abs()).collect();
        let med = percentile(&mut signed, 0.5);
        let p95 = percentile(&mut abs, 0.95);
        let worst = e
            .iter()
            .max_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))
            .unwrap();
        println!(
            "| {} | {:+.1} % | {:.1} % | {:+.1} % ({} line {}) |",
            names[i],
            med * 100.0,
            p95 * 100.0,
            worst.0 * 100.0,
            cases[worst.1].table,
            cases[worst.1].line
        );
    }
    let ff = fit_power_law(&et, &nf)?;
    let fr = fit_power_law(&ev, &nr)?;
    println!(
        "fatigue fit: N_f = {:.6e} et^-{:.5}  ln-rms {:.4} R2 {:.4}",
        ff.k, ff.exponent, ff.log_rms, ff.r_squared
    );
    println!(
        "rutting fit: N_r = {:.6e} ev^-{:.5}  ln-rms {:.4} R2 {:.4}",
        fr.k, fr.exponent, fr.log_rms, fr.r_squared
    );
    for tf in [
        TransferFunctions::asphalt_institute(),
        TransferFunctions::mnpave_unverified(),
        TransferFunctions::appendix_c_fit(),
    ] {
        let mut lf = vec![];
        let mut lr = vec![];
        for (i, row) in rows.iter().enumerate() {
            let df = APPENDIX_C_REPETITIONS / tf.fatigue.allowed(et[i], 2.5e9);
            let dr = APPENDIX_C_REPETITIONS / tf.rutting.allowed(ev[i]);
            lf.push((df / row[8]).ln());
            lr.push((dr / row[9]).ln());
        }
        let m = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let q = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        println!(
            "{}: fatigue damage ratio geo-mean {:.3} ln-rms {:.3}; rutting ratio geo-mean {:.3} ln-rms {:.3}",
            tf.name,
            m(&lf).exp(),
            q(&lf),
            m(&lr).exp(),
            q(&lr)
        );
    }
    Ok(())
}
