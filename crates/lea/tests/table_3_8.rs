//! The report's Table 3.8 (Appendix A, line 937): nine MnPAVE FWD simulations of TH 72.
//!
//! The structure is completed as the report states it (4.5 in HMA, 9 in FDR, 24 in engineered soil × 0.68,
//! 24 in undisturbed soil at half of that, stiff layer 5000 MPa; lines 911-935). The report gives neither the
//! asphalt modulus nor the load used; with the measured mean load of Table 2.2 (45.42 kN) the asphalt modulus this
//! crate infers is 9.02 GPa, and every simulated deflection is then reproduced within 3 µm (the table prints
//! whole µm). With the nominal 40 kN no asphalt modulus does better than 8.9 % RMS.

use lea::defaults::{Table38Model, table_3_8_cases, table_3_8_fwd_test};
use lea::fwd::simulate;

const CSV: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/data/reference/table_3_8_fwd_simulated.csv"
));

fn rms(m: &Table38Model, load: f64) -> f64 {
    let mut t = table_3_8_fwd_test();
    t.load = load;
    let mut s = 0.0;
    for c in table_3_8_cases() {
        let b = simulate(&m.structure(&c).unwrap(), &t).unwrap();
        for (w, d) in b.deflections.iter().zip(c.deflections_um) {
            s += ((w * 1e6 - d) / d).powi(2);
        }
    }
    (s / 63.0).sqrt()
}

#[test]
fn embedded_cases_are_the_csv() {
    let cases = table_3_8_cases();
    for (c, line) in cases.iter().zip(CSV.lines().skip(1)) {
        let f: Vec<f64> = line
            .split(',')
            .skip(1)
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(c.fdr_mpa, f[0]);
        assert_eq!(c.eng_soil_mpa, f[1]);
        assert_eq!(c.deflections_um.to_vec(), f[2..].to_vec(), "{}", c.combo);
    }
}

#[test]
fn basins_reproduced_within_3_um() {
    let m = Table38Model::report();
    let t = table_3_8_fwd_test();
    assert_eq!(t.load, 45.42e3);
    for c in table_3_8_cases() {
        let b = simulate(&m.structure(&c).unwrap(), &t).unwrap();
        for (k, (w, d)) in b.deflections.iter().zip(c.deflections_um).enumerate() {
            let w_um = w * 1e6;
            assert!(
                (w_um - d).abs() <= 3.0,
                "{} sensor {k}: {w_um:.1} vs {d}",
                c.combo
            );
        }
    }
    assert!(rms(&m, t.load) < 0.006);
}

#[test]
fn inferred_modulus_is_a_minimum_and_40_kn_cannot_fit() {
    let m = Table38Model::report();
    let base = rms(&m, 45.42e3);
    for f in [0.97, 1.03] {
        let other = Table38Model {
            asphalt_modulus: m.asphalt_modulus * f,
            ..m
        };
        assert!(rms(&other, 45.42e3) > base, "E_AC × {f} fits better");
    }
    // at 40 kN scan E_AC over 1-30 GPa: the best is ~4.4 GPa and still ~9 % RMS
    let best = (0..60)
        .map(|i| 1e9 * 30f64.powf(i as f64 / 59.0))
        .map(|e| {
            rms(
                &Table38Model {
                    asphalt_modulus: e,
                    ..m
                },
                40e3,
            )
        })
        .fold(f64::INFINITY, f64::min);
    assert!(best > 0.085, "40 kN fits to {best}");
}
