//! Gain factors at matched porosity (the pavement-design memo's method, lines 2520-2525, made
//! automatic; report §6.3.5, Table 6.7).
//!
//! For each **condition** (the axis values other than the grid, porosity and replicate axes) and
//! each load cycle:
//! 1. the finished cases split into the grid curve and the no-grid curve, each a set of points
//!    (porosity at the start of the test, M_r of that cycle);
//! 2. each curve is fitted: a straight line M_r = a + b (n − n̄) by least squares when it has at
//!    least two levels of the porosity axis and three points, else its mean (a curve from one
//!    μ_CA level: the seeds scatter the porosity too little to give a slope);
//! 3. the matched porosity n* is the middle of the porosities both curves cover; where they do
//!    not overlap, the middle between their mean porosities, and the row says `matched = false`
//!    (the lines are then extrapolated);
//! 4. the gain factor is M_r,grid(n*) / M_r,no grid(n*), also given at both ends of the common
//!    range;
//! 5. a strain-controlled cycle whose recoverable strain is below [`MIN_RECOVERY`] of its target
//!    is left out (and counted in `excluded`): its "modulus" is a ratio of two tiny differences
//!    (measured: 2-12 µε recovered at a 200-500 µε target, M_r 1.3-5.5 GPa beside 50-150 MPa for
//!    the cycles that ran). Measured cause: a strain rate too fast for the cycle (at 0.2 /s a
//!    0.02 % leg lasts 1 ms and the deviator drops at the reversal before the grains unload; the
//!    same specimen at 0.05 /s gives 55-69 MPa in every cycle); with targets from the test's start,
//!    earlier cycles' permanent strain can also end a leg at once (`axial_strain_increment` avoids
//!    that);
//! 6. its confidence interval is a percentile bootstrap: each curve's points are resampled with
//!    replacement within each level of the porosity axis (so a curve keeps its sweep), both
//!    curves refitted and the ratio formed at the same n*; the generator is dem-core's
//!    (xoshiro256**) seeded from the condition and cycle, so the interval is reproducible;
//! 7. an interval is **unbounded** (`bounded = false`) when, in any resample, either refitted
//!    curve's M_r at n* is not positive (`nonpositive_resamples` counts them): the ratio then
//!    passes through a pole, its percentiles are not a confidence interval (measured on
//!    `table-6-7-small`: a no-grid line extrapolated to n* gave −15.9 – 1.91), and the front doors
//!    say so instead of printing the two numbers as an interval. It happens when the lines are
//!    extrapolated (`matched = false`) from few points, and it says more seeds or a wider μ_CA sweep
//!    are needed.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::study::run::{CaseRecord, Status};
use crate::study::spec::GainSpec;

/// A strain-controlled cycle counts only when its recoverable strain is at least this fraction of
/// its target strain (see the module docs).
pub const MIN_RECOVERY: f64 = 0.05;

/// True when a cycle's modulus is a measurement (see [`MIN_RECOVERY`]); stress-controlled cycles
/// (targets in Pa) always count.
pub fn usable(c: &crate::study::CycleSummary) -> bool {
    let strain_controlled = c.target.abs() < 1.0;
    c.resilient_modulus.is_finite()
        && (!strain_controlled || c.recoverable_strain >= MIN_RECOVERY * c.target.abs())
}

/// A fitted Mr–porosity curve.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Curve {
    /// Points (porosity, M_r in Pa).
    pub points: Vec<(f64, f64)>,
    /// Distinct levels of the porosity axis.
    pub levels: usize,
    /// Distinct replicates.
    pub replicates: usize,
    /// Mean porosity n̄.
    pub mean_porosity: f64,
    /// M_r at n̄ (Pa).
    pub intercept: f64,
    /// dM_r/dn (Pa), 0 for a mean.
    pub slope: f64,
    /// Residual standard deviation (Pa) (0 with one point).
    pub scatter: f64,
    /// Smallest and largest porosity.
    pub range: [f64; 2],
}

impl Curve {
    /// M_r at porosity `n` (Pa).
    pub fn at(&self, n: f64) -> f64 {
        self.intercept + self.slope * (n - self.mean_porosity)
    }
}

fn fit(points: &[(f64, f64)], levels: usize, line: bool) -> (f64, f64, f64) {
    let m = points.len() as f64;
    let nbar = points.iter().map(|p| p.0).sum::<f64>() / m;
    let ybar = points.iter().map(|p| p.1).sum::<f64>() / m;
    let sxx: f64 = points.iter().map(|p| (p.0 - nbar).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - nbar) * (p.1 - ybar)).sum();
    let slope = if line && levels >= 2 && points.len() >= 3 && sxx > 1e-18 {
        sxy / sxx
    } else {
        0.0
    };
    (nbar, ybar, slope)
}

fn curve(points: Vec<(f64, f64)>, levels: usize, replicates: usize) -> Curve {
    let (nbar, ybar, slope) = fit(&points, levels, true);
    let dof = points
        .len()
        .saturating_sub(if slope != 0.0 { 2 } else { 1 });
    let ss: f64 = points
        .iter()
        .map(|p| (p.1 - ybar - slope * (p.0 - nbar)).powi(2))
        .sum();
    let lo = points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let hi = points.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max);
    Curve {
        levels,
        replicates,
        mean_porosity: nbar,
        intercept: ybar,
        slope,
        scatter: if dof > 0 {
            (ss / dof as f64).sqrt()
        } else {
            0.0
        },
        range: [lo, hi],
        points,
    }
}

/// A gain factor for one condition and cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainRow {
    /// The condition's axis values.
    pub condition: BTreeMap<String, Value>,
    /// The load cycle (from 1).
    pub cycle: usize,
    /// The cycle's target (axial strain, or deviator stress in Pa).
    pub target: f64,
    /// The matched porosity n*.
    pub porosity: f64,
    /// True when both curves cover n* (false: extrapolated between their means).
    pub matched: bool,
    /// The porosities both curves cover (empty interval when `matched` is false).
    pub common_range: [f64; 2],
    /// M_r of the grid curve at n* (Pa).
    pub mr_grid: f64,
    /// M_r of the no-grid curve at n* (Pa).
    pub mr_no_grid: f64,
    /// The gain factor at n*.
    pub gain: f64,
    /// The gain at both ends of the common range.
    pub gain_over_range: [f64; 2],
    /// The bootstrap interval of the gain at n*.
    pub interval: [f64; 2],
    /// False when the bootstrap interval is not a confidence interval: in
    /// `nonpositive_resamples` of the resamples a refitted curve's M_r at n* was not positive, so
    /// the ratio passed through a pole (see the module docs, item 7).
    #[serde(default = "yes")]
    pub bounded: bool,
    /// Resamples in which either refitted curve's M_r at n* was ≤ 0 (or not finite).
    #[serde(default)]
    pub nonpositive_resamples: usize,
    /// Its confidence level.
    pub confidence: f64,
    /// Bootstrap resamples.
    pub resamples: usize,
    /// Cases of this condition left out at this cycle (degenerate cycles, see [`usable`]).
    pub excluded: usize,
    /// The grid curve.
    pub grid: Curve,
    /// The no-grid curve.
    pub no_grid: Curve,
}

fn yes() -> bool {
    true
}

impl GainRow {
    /// Why the interval is not a confidence interval ("a curve's M_r at n* ≤ 0 in K of N
    /// resamples"), `None` when it is bounded: the one wording the front doors give.
    pub fn unbounded_reason(&self) -> Option<String> {
        (!self.bounded).then(|| {
            format!(
                "a curve's M_r at n* ≤ 0 in {} of {} resamples",
                self.nonpositive_resamples, self.resamples
            )
        })
    }
}

fn label(v: Option<&Value>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

/// The gain factors of a study's finished cases, per condition and cycle (conditions lacking
/// either curve are left out).
pub fn gain_factors(records: &[CaseRecord], spec: &GainSpec) -> Vec<GainRow> {
    let skip = [
        spec.grid_axis.as_str(),
        spec.porosity_axis.as_str(),
        spec.replicate_axis.as_str(),
    ];
    let mut groups: BTreeMap<String, (BTreeMap<String, Value>, Vec<&CaseRecord>)> = BTreeMap::new();
    for r in records.iter().filter(|r| r.status == Status::Done) {
        let cond: BTreeMap<String, Value> = r
            .axes
            .iter()
            .filter(|(k, _)| !skip.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        let id = serde_json::to_string(&cond).unwrap_or_default();
        groups.entry(id).or_insert((cond, Vec::new())).1.push(r);
    }
    let mut out = Vec::new();
    for (id, (cond, recs)) in groups {
        let n_cycles = recs.iter().map(|r| r.cycles.len()).min().unwrap_or(0);
        for k in 0..n_cycles {
            let side = |grid: bool| {
                let pts: Vec<(f64, f64, String, String)> = recs
                    .iter()
                    .filter(|r| r.grid == grid)
                    .filter(|r| r.porosity.is_finite() && usable(&r.cycles[k]))
                    .map(|r| {
                        (
                            r.porosity,
                            r.cycles[k].resilient_modulus,
                            label(r.axes.get(&spec.porosity_axis)),
                            label(r.axes.get(&spec.replicate_axis)),
                        )
                    })
                    .collect();
                pts
            };
            let (g, o) = (side(true), side(false));
            let excluded = recs.len() - g.len() - o.len();
            if g.is_empty() || o.is_empty() {
                continue;
            }
            let target = recs[0].cycles[k].target;
            let make = |p: &[(f64, f64, String, String)]| {
                let levels: std::collections::BTreeSet<&str> =
                    p.iter().map(|x| x.2.as_str()).collect();
                let reps: std::collections::BTreeSet<&str> =
                    p.iter().map(|x| x.3.as_str()).collect();
                curve(
                    p.iter().map(|x| (x.0, x.1)).collect(),
                    levels.len(),
                    reps.len(),
                )
            };
            let (cg, co) = (make(&g), make(&o));
            let lo = cg.range[0].max(co.range[0]);
            let hi = cg.range[1].min(co.range[1]);
            let matched = lo <= hi;
            let n_star = if matched {
                0.5 * (lo + hi)
            } else {
                0.5 * (cg.mean_porosity + co.mean_porosity)
            };
            let gain = cg.at(n_star) / co.at(n_star);
            let gain_over_range = if matched {
                [cg.at(lo) / co.at(lo), cg.at(hi) / co.at(hi)]
            } else {
                [f64::NAN, f64::NAN]
            };
            let seed = fnv64(format!("{id}/{k}").as_bytes());
            let (interval, nonpositive) =
                bootstrap(&g, &o, n_star, spec.bootstrap, spec.confidence, seed);
            out.push(GainRow {
                condition: cond.clone(),
                cycle: k + 1,
                target,
                porosity: n_star,
                matched,
                common_range: if matched { [lo, hi] } else { [f64::NAN; 2] },
                mr_grid: cg.at(n_star),
                mr_no_grid: co.at(n_star),
                gain,
                gain_over_range,
                interval,
                bounded: nonpositive == 0,
                nonpositive_resamples: nonpositive,
                confidence: spec.confidence,
                resamples: spec.bootstrap,
                excluded,
                grid: cg,
                no_grid: co,
            });
        }
    }
    out
}

fn fnv64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// Resamples within each porosity level; returns the percentile interval of the ratio at `n` and
/// the number of resamples in which either curve's value at `n` was not positive.
fn bootstrap(
    g: &[(f64, f64, String, String)],
    o: &[(f64, f64, String, String)],
    n: f64,
    resamples: usize,
    confidence: f64,
    seed: u64,
) -> ([f64; 2], usize) {
    let mut rng = dem_core::rng::Rng::new(seed);
    let strata = |p: &[(f64, f64, String, String)]| {
        let mut m: BTreeMap<&str, Vec<(f64, f64)>> = BTreeMap::new();
        for x in p {
            m.entry(x.2.as_str()).or_default().push((x.0, x.1));
        }
        m.into_values().collect::<Vec<_>>()
    };
    let (sg, so) = (strata(g), strata(o));
    let draw = |s: &[Vec<(f64, f64)>], rng: &mut dem_core::rng::Rng| {
        let mut pts = Vec::new();
        for level in s {
            for _ in 0..level.len() {
                let i = ((rng.next_f64() * level.len() as f64) as usize).min(level.len() - 1);
                pts.push(level[i]);
            }
        }
        let (nbar, ybar, slope) = fit(&pts, s.len(), true);
        ybar + slope * (n - nbar)
    };
    let mut nonpositive = 0;
    let mut ratios: Vec<f64> = (0..resamples)
        .map(|_| {
            let a = draw(&sg, &mut rng);
            let b = draw(&so, &mut rng);
            if !(a > 0.0 && b > 0.0) {
                nonpositive += 1;
            }
            a / b
        })
        .filter(|r| r.is_finite())
        .collect();
    if ratios.is_empty() {
        return ([f64::NAN; 2], nonpositive);
    }
    ratios.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let x = p * (ratios.len() - 1) as f64;
        let i = x.floor() as usize;
        let j = (i + 1).min(ratios.len() - 1);
        ratios[i] + (x - i as f64) * (ratios[j] - ratios[i])
    };
    let a = 0.5 * (1.0 - confidence);
    ([q(a), q(1.0 - a)], nonpositive)
}

/// The gain rows as CSV.
pub fn gain_csv(rows: &[GainRow]) -> String {
    let axes: std::collections::BTreeSet<&String> =
        rows.iter().flat_map(|r| r.condition.keys()).collect();
    let mut head: Vec<String> = axes.iter().map(|a| a.to_string()).collect();
    head.extend(
        [
            "cycle",
            "target",
            "porosity",
            "matched",
            "range_lo",
            "range_hi",
            "mr_grid_mpa",
            "mr_no_grid_mpa",
            "gain",
            "gain_at_range_lo",
            "gain_at_range_hi",
            "interval_lo",
            "interval_hi",
            "interval_bounded",
            "nonpositive_resamples",
            "confidence",
            "points_grid",
            "points_no_grid",
            "replicates_grid",
            "replicates_no_grid",
            "levels_grid",
            "levels_no_grid",
            "excluded",
        ]
        .map(String::from),
    );
    let mut out = head.join(",");
    out.push('\n');
    let f = |v: f64| {
        if v.is_nan() {
            String::new()
        } else {
            format!("{v:.6}")
        }
    };
    for r in rows {
        let mut row: Vec<String> = axes
            .iter()
            .map(|a| {
                r.condition
                    .get(*a)
                    .map(|v| match v {
                        Value::String(s) => s.clone(),
                        o => o.to_string().replace(',', ";"),
                    })
                    .unwrap_or_default()
            })
            .collect();
        row.extend([
            r.cycle.to_string(),
            format!("{:e}", r.target),
            f(r.porosity),
            r.matched.to_string(),
            f(r.common_range[0]),
            f(r.common_range[1]),
            f(r.mr_grid / 1e6),
            f(r.mr_no_grid / 1e6),
            f(r.gain),
            f(r.gain_over_range[0]),
            f(r.gain_over_range[1]),
            f(r.interval[0]),
            f(r.interval[1]),
            r.bounded.to_string(),
            r.nonpositive_resamples.to_string(),
            f(r.confidence),
            r.grid.points.len().to_string(),
            r.no_grid.points.len().to_string(),
            r.grid.replicates.to_string(),
            r.no_grid.replicates.to_string(),
            r.grid.levels.to_string(),
            r.no_grid.levels.to_string(),
            r.excluded.to_string(),
        ]);
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::run::CycleSummary;

    fn rec(grid: bool, mu: f64, seed: u64, n: f64, mr: f64) -> CaseRecord {
        let mut axes = BTreeMap::new();
        axes.insert(
            "grid".into(),
            Value::from(if grid { "ss20" } else { "none" }),
        );
        axes.insert("mu_ca".into(), Value::from(mu));
        axes.insert("seed".into(), Value::from(seed));
        axes.insert("confinement".into(), Value::from(50e3));
        CaseRecord {
            key: format!("{grid}{mu}{seed}"),
            genesis_key: String::new(),
            axes,
            status: Status::Done,
            error: None,
            grid,
            confinement: 50e3,
            suction: 0.0,
            grains: 10,
            genesis_porosity: n,
            porosity: n,
            wet_contacts: 0,
            cycles: vec![CycleSummary {
                target: 5e-4,
                resilient_modulus: mr,
                unloading_tangent: mr,
                deviator_peak: 1.0,
                recoverable_strain: 1.0,
            }],
            genesis_seconds: 0.0,
            test_seconds: 0.0,
        }
    }

    /// Two exact lines M_r = 300 − 1000 (n − 0.38) (no grid) and 1.5 × that (grid): the gain
    /// is 1.5 at every porosity, the interval collapses on it.
    #[test]
    fn exact_lines_give_their_ratio() {
        let line = |n: f64| 300e6 - 1000e6 * (n - 0.38);
        let mut r = Vec::new();
        for (i, mu) in [0.0, 0.2, 0.4].iter().enumerate() {
            for seed in 1..=3u64 {
                let n0 = 0.36 + 0.02 * i as f64 + 0.001 * seed as f64;
                let n1 = n0 + 0.003;
                r.push(rec(false, *mu, seed, n0, line(n0)));
                r.push(rec(true, *mu, seed, n1, 1.5 * line(n1)));
            }
        }
        let rows = gain_factors(&r, &GainSpec::default());
        assert_eq!(rows.len(), 1);
        let g = &rows[0];
        assert!(g.matched);
        assert!((g.gain - 1.5).abs() < 1e-12, "{}", g.gain);
        assert!((g.gain_over_range[0] - 1.5).abs() < 1e-12);
        assert!((g.interval[0] - 1.5).abs() < 1e-9 && (g.interval[1] - 1.5).abs() < 1e-9);
        assert!(g.bounded && g.nonpositive_resamples == 0 && g.unbounded_reason().is_none());
        assert_eq!(g.grid.levels, 3);
        assert_eq!(g.grid.replicates, 3);
        assert!((g.no_grid.slope + 1000e6).abs() < 1e-3);
        assert!(gain_csv(&rows).lines().count() == 2);
    }

    /// Matching matters: with a steep Mr–porosity line, a grid curve that sits at a higher
    /// porosity but on the same line has gain 1 at matched porosity although its mean modulus is
    /// lower. Scatter gives an interval that contains the true gain and is not degenerate.
    #[test]
    fn matched_porosity_removes_the_porosity_difference() {
        let line = |n: f64| 300e6 - 2000e6 * (n - 0.38);
        let mut r = Vec::new();
        let mut rng = dem_core::rng::Rng::new(7);
        for (i, mu) in [0.0, 0.1, 0.2, 0.3].iter().enumerate() {
            for seed in 1..=4u64 {
                let n0 = 0.37 + 0.005 * i as f64 + 0.001 * rng.next_f64();
                let n1 = n0 + 0.004;
                let e0 = 1.0 + 0.01 * (rng.next_f64() - 0.5);
                let e1 = 1.0 + 0.01 * (rng.next_f64() - 0.5);
                r.push(rec(false, *mu, seed, n0, line(n0) * e0));
                r.push(rec(true, *mu, seed, n1, line(n1) * e1));
            }
        }
        let rows = gain_factors(&r, &GainSpec::default());
        let g = &rows[0];
        let mean = |grid: bool| {
            let v: Vec<f64> = r
                .iter()
                .filter(|x| x.grid == grid)
                .map(|x| x.cycles[0].resilient_modulus)
                .collect();
            v.iter().sum::<f64>() / v.len() as f64
        };
        assert!(
            mean(true) / mean(false) < 0.98,
            "unmatched ratio is below 1"
        );
        assert!((g.gain - 1.0).abs() < 0.01, "matched gain {}", g.gain);
        assert!(
            g.interval[0] < 1.0 && g.interval[1] > 1.0,
            "{:?}",
            g.interval
        );
        assert!(g.interval[1] - g.interval[0] > 1e-4);
        // Reproducible.
        assert_eq!(
            gain_factors(&r, &GainSpec::default())[0].interval,
            g.interval
        );
    }

    /// A no-grid line extrapolated far from its points, from two scattered points per level: some
    /// resamples put its M_r at n* below zero, so the ratio has no bounded interval and the row
    /// says so (the −15.9 – 1.91 row of table-6-7-small's run was of this kind).
    #[test]
    fn an_interval_through_a_pole_is_flagged_unbounded() {
        let r = vec![
            rec(false, 0.0, 1, 0.400, 100e6),
            rec(false, 0.0, 2, 0.401, 200e6),
            rec(false, 0.3, 1, 0.380, 100e6),
            rec(false, 0.3, 2, 0.381, 300e6),
            rec(true, 0.0, 1, 0.300, 150e6),
            rec(true, 0.0, 2, 0.301, 160e6),
        ];
        let g = &gain_factors(&r, &GainSpec::default())[0];
        assert!(!g.matched);
        assert!(
            g.gain > 0.0,
            "the point estimate stays positive: {}",
            g.gain
        );
        assert!(!g.bounded, "{:?}", g.interval);
        let n = g.nonpositive_resamples;
        assert!(n > 0 && n < g.resamples, "{n}");
        assert_eq!(
            g.unbounded_reason().unwrap(),
            format!(
                "a curve's M_r at n* ≤ 0 in {n} of {} resamples",
                g.resamples
            )
        );
        let csv = gain_csv(std::slice::from_ref(g));
        assert!(
            csv.lines()
                .next()
                .unwrap()
                .contains("interval_bounded,nonpositive_resamples")
        );
        assert!(
            csv.lines()
                .nth(1)
                .unwrap()
                .contains(&format!(",false,{n},"))
        );
    }

    /// A cycle that recovered almost nothing (its leg ended at once) is left out and counted.
    #[test]
    fn degenerate_cycles_are_left_out() {
        let mut r = vec![
            rec(false, 0.0, 1, 0.38, 3e8),
            rec(false, 0.0, 2, 0.381, 3e8),
            rec(true, 0.0, 1, 0.38, 4.5e8),
            rec(true, 0.0, 2, 0.381, 4.5e8),
        ];
        let mut bad = rec(false, 0.0, 3, 0.382, 5e9);
        bad.cycles[0].recoverable_strain = 0.01 * 5e-4;
        r.push(bad);
        let rows = gain_factors(&r, &GainSpec::default());
        assert_eq!(rows[0].excluded, 1);
        assert!((rows[0].gain - 1.5).abs() < 1e-12, "{}", rows[0].gain);
    }

    #[test]
    fn a_condition_without_both_curves_is_left_out() {
        let r = vec![
            rec(false, 0.0, 1, 0.38, 3e8),
            rec(false, 0.0, 2, 0.381, 3e8),
        ];
        assert!(gain_factors(&r, &GainSpec::default()).is_empty());
    }
}
