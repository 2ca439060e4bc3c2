//! Backcalculation of layer moduli from measured FWD basins: bounded Levenberg–Marquardt on log-moduli with the
//! exact layered forward model ([`crate::fwd::BasinPlan`]), seed moduli, fixed layers and an optional stiff
//! layer at a given or fitted depth.
//!
//! The misfit is the RMS of the relative sensor errors (w_model − w_measured)/w_measured, as ELMOD and MODULUS
//! report it. A fit is flagged as not unique when the Jacobian (in log-moduli, relative residuals) is
//! ill-conditioned or when a modulus ends at one of its bounds.

use crate::error::{Result, ensure};
use crate::fwd::{Basin, BasinPlan, FwdTest};
use crate::solver::Accuracy;
use crate::structure::Structure;
use rayon::prelude::*;
use serde::Serialize;

/// Forward-model accuracy used by default in backcalculation: 6 nodes per panel, 22 e-folds. Basins are then
/// within 2.5e-7 relative of the converged forward model (`examples/accuracy.rs`: 20 nodes / 50 e-folds on TH 72
/// and two other structures), four orders below FWD sensor noise, at about half the cost of [`Accuracy::default`].
pub const BACKCALC_ACCURACY: Accuracy = Accuracy {
    nodes_per_panel: 6,
    decay_e_folds: 22.0,
};

/// Bounds on one layer's modulus (Pa).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Lower bound (Pa), > 0.
    pub min: f64,
    /// Upper bound (Pa), > min.
    pub max: f64,
}

/// The deepest layer as a stiff layer (bedrock, saturated soil).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StiffLayer {
    /// The structure's last layer starts at the depth the structure gives (no extra unknown).
    Fixed,
    /// The depth of the last layer's top is an unknown between the bounds (m); the thickness of the layer above
    /// it takes up the change.
    FittedDepth {
        /// Shallowest allowed depth (m).
        min_depth: f64,
        /// Deepest allowed depth (m).
        max_depth: f64,
    },
}

/// What to backcalculate.
#[derive(Clone, Debug)]
pub struct Setup {
    /// Thicknesses, Poisson's ratios, interfaces, and the seed moduli.
    pub structure: Structure,
    /// Layers whose modulus stays at its seed value.
    pub fixed: Vec<bool>,
    /// Bounds per layer (ignored for fixed layers).
    pub bounds: Vec<Bounds>,
    /// Stiff-layer option.
    pub stiff_layer: StiffLayer,
    /// Load and plate (the sensor offsets are taken from each basin).
    pub load: f64,
    /// Plate radius (m).
    pub plate_radius: f64,
    /// Iteration limit of the Levenberg–Marquardt loop.
    pub max_iterations: usize,
    /// Stop when the RMS misfit (fraction) changes by less than this between accepted steps.
    pub tolerance: f64,
    /// Condition number of the scaled Jacobian above which the fit is flagged as not unique.
    pub max_condition: f64,
    /// Forward-model accuracy.
    pub accuracy: Accuracy,
}

impl Setup {
    /// A setup with all layers free, bounds seed/50 … seed×50, stiff layer fixed, 40 kN on 150 mm,
    /// [`BACKCALC_ACCURACY`].
    pub fn new(structure: Structure) -> Self {
        let n = structure.len();
        let bounds = structure
            .layers()
            .iter()
            .map(|l| Bounds {
                min: l.modulus / 50.0,
                max: l.modulus * 50.0,
            })
            .collect();
        Self {
            structure,
            fixed: vec![false; n],
            bounds,
            stiff_layer: StiffLayer::Fixed,
            load: crate::fwd::DEFAULT_FWD_LOAD_N,
            plate_radius: crate::fwd::DEFAULT_PLATE_RADIUS_M,
            max_iterations: 60,
            tolerance: 1e-10,
            max_condition: 1e3,
            accuracy: BACKCALC_ACCURACY,
        }
    }

    fn free_layers(&self) -> Vec<usize> {
        (0..self.structure.len())
            .filter(|&i| !self.fixed[i])
            .collect()
    }

    fn n_unknowns(&self) -> usize {
        self.free_layers().len()
            + usize::from(matches!(self.stiff_layer, StiffLayer::FittedDepth { .. }))
    }

    /// Checks the setup against a basin.
    pub fn validate(&self, basin: &Basin) -> Result<()> {
        let n = self.structure.len();
        ensure!(
            self.fixed.len() == n,
            "fixed",
            format!("{} entries", self.fixed.len()),
            format!("one per layer ({n})")
        );
        ensure!(
            self.bounds.len() == n,
            "bounds",
            format!("{} entries", self.bounds.len()),
            format!("one per layer ({n})")
        );
        for (i, (b, l)) in self.bounds.iter().zip(self.structure.layers()).enumerate() {
            ensure!(
                b.min.is_finite() && b.min > 0.0,
                format!("bounds[{i}].min"),
                format!("{} Pa", b.min),
                "must be finite and > 0"
            );
            ensure!(
                b.max.is_finite() && b.max > b.min,
                format!("bounds[{i}].max"),
                format!("{} Pa", b.max),
                format!("must be finite and > min ({} Pa)", b.min)
            );
            if !self.fixed[i] {
                ensure!(
                    l.modulus >= b.min && l.modulus <= b.max,
                    format!("structure.layers[{i}].modulus (seed)"),
                    format!("{} Pa", l.modulus),
                    format!("must lie within the bounds [{}, {}] Pa", b.min, b.max)
                );
            }
        }
        if let StiffLayer::FittedDepth {
            min_depth,
            max_depth,
        } = self.stiff_layer
        {
            ensure!(
                n >= 3,
                "stiff_layer",
                "fitted depth",
                "needs at least three layers (the stiff layer and two above it)"
            );
            let top = self.structure.top_of(n - 2);
            ensure!(
                min_depth.is_finite() && min_depth > top,
                "stiff_layer.min_depth",
                format!("{min_depth} m"),
                format!("must be deeper than the top of the layer above the stiff layer ({top} m)")
            );
            ensure!(
                max_depth.is_finite() && max_depth > min_depth,
                "stiff_layer.max_depth",
                format!("{max_depth} m"),
                "must be > min_depth"
            );
            let d = self.structure.top_of(n - 1);
            ensure!(
                d >= min_depth && d <= max_depth,
                "stiff_layer (seed depth)",
                format!("{d} m"),
                format!("must lie within [{min_depth}, {max_depth}] m")
            );
        }
        ensure!(
            self.load.is_finite() && self.load > 0.0,
            "load",
            format!("{} N", self.load),
            "must be finite and > 0"
        );
        ensure!(
            self.max_iterations >= 1,
            "max_iterations",
            self.max_iterations,
            "must be >= 1"
        );
        ensure!(
            self.tolerance.is_finite() && self.tolerance > 0.0,
            "tolerance",
            self.tolerance,
            "must be finite and > 0"
        );
        ensure!(
            basin.offsets.len() == basin.deflections.len(),
            "basin.deflections",
            format!("{} values", basin.deflections.len()),
            format!("one per offset ({})", basin.offsets.len())
        );
        let unknowns = self.n_unknowns();
        ensure!(
            unknowns >= 1,
            "fixed",
            "all layers fixed",
            "at least one unknown"
        );
        ensure!(
            basin.deflections.len() >= unknowns,
            "basin.deflections",
            format!("{} sensors", basin.deflections.len()),
            format!("at least as many sensors as unknowns ({unknowns})")
        );
        for (i, &d) in basin.deflections.iter().enumerate() {
            ensure!(
                d.is_finite() && d > 0.0,
                format!("basin.deflections[{i}]"),
                format!("{d} m"),
                "must be finite and > 0 (downward)"
            );
        }
        Ok(())
    }
}

/// Why a fit may not be unique.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Warning {
    /// The scaled Jacobian is ill-conditioned: some combination of moduli is not determined by the basin.
    IllConditioned {
        /// Condition number σ_max/σ_min of the Jacobian in log-moduli.
        condition_number: f64,
    },
    /// A modulus ended at one of its bounds.
    AtBound {
        /// Layer index.
        layer: usize,
        /// "min" or "max".
        bound: String,
    },
    /// The fitted stiff-layer depth ended at one of its bounds.
    DepthAtBound {
        /// "min" or "max".
        bound: String,
    },
    /// The iteration limit was reached before the misfit stopped improving.
    IterationLimit,
}

/// A backcalculated station.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fit {
    /// Moduli (Pa), top first (fixed layers at their seed).
    pub moduli: Vec<f64>,
    /// Depth of the stiff layer's top (m) when it was fitted.
    pub stiff_layer_depth: Option<f64>,
    /// Measured deflections (m).
    pub measured: Vec<f64>,
    /// Model deflections at the fit (m).
    pub fitted: Vec<f64>,
    /// Relative error per sensor, (fitted − measured)/measured.
    pub sensor_errors: Vec<f64>,
    /// RMS of the relative errors.
    pub rms_error: f64,
    /// Accepted Levenberg–Marquardt steps.
    pub iterations: usize,
    /// Forward evaluations used.
    pub evaluations: usize,
    /// Condition number of the Jacobian at the fit.
    pub condition_number: f64,
    /// Non-uniqueness and convergence warnings (empty for a clean fit).
    pub warnings: Vec<Warning>,
}

struct Problem<'a> {
    setup: &'a Setup,
    /// The basin plan and the length scale it resolves; rebuilt (longer) if an iterate needs it.
    plan: std::cell::RefCell<(BasinPlan, f64)>,
    test: FwdTest,
    measured: &'a [f64],
    free: Vec<usize>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    evaluations: std::cell::Cell<usize>,
}

impl Problem<'_> {
    fn structure(&self, theta: &[f64]) -> Result<Structure> {
        let mut moduli: Vec<f64> = self
            .setup
            .structure
            .layers()
            .iter()
            .map(|l| l.modulus)
            .collect();
        for (k, &i) in self.free.iter().enumerate() {
            moduli[i] = theta[k].exp();
        }
        let mut s = self.setup.structure.with_moduli(&moduli)?;
        if let StiffLayer::FittedDepth { .. } = self.setup.stiff_layer {
            let n = s.len();
            let depth = theta[self.free.len()].exp();
            let top = s.top_of(n - 2);
            s = s.with_thickness(n - 2, depth - top)?;
        }
        Ok(s)
    }

    fn residuals(&self, theta: &[f64]) -> Result<Vec<f64>> {
        self.evaluations.set(self.evaluations.get() + 1);
        let s = self.structure(theta)?;
        let w = self.deflections(&s)?;
        Ok(w.iter()
            .zip(self.measured)
            .map(|(m, d)| (m - d) / d)
            .collect())
    }

    /// Deflections of `s`, first extending the plan if `s` varies on longer lengths than it resolves (a stiff
    /// layer on a much softer one: see [`Structure::length_scale`]).
    fn deflections(&self, s: &Structure) -> Result<Vec<f64>> {
        let need = s.length_scale();
        if need > self.plan.borrow().1 {
            let len = 2.0 * need;
            let plan = BasinPlan::new(
                &self.test,
                s.layers()[0].thickness,
                len,
                &self.setup.accuracy,
            )?;
            *self.plan.borrow_mut() = (plan, len);
        }
        self.plan.borrow().0.deflections(s)
    }

    fn jacobian(&self, theta: &[f64], r0: &[f64]) -> Result<Vec<Vec<f64>>> {
        // forward differences in log-space; the step is away from the nearer bound
        let mut jac = vec![vec![0.0; theta.len()]; r0.len()];
        for k in 0..theta.len() {
            let h = 1e-4;
            let step = if theta[k] + h > self.hi[k] { -h } else { h };
            let mut t = theta.to_vec();
            t[k] += step;
            let r = self.residuals(&t)?;
            for (row, (a, b)) in jac.iter_mut().zip(r.iter().zip(r0)) {
                row[k] = (a - b) / step;
            }
        }
        Ok(jac)
    }
}

fn rms(r: &[f64]) -> f64 {
    (r.iter().map(|v| v * v).sum::<f64>() / r.len() as f64).sqrt()
}

/// Solves the small SPD-ish system A x = b by Gaussian elimination with partial pivoting.
#[allow(clippy::needless_range_loop)] // index loops mirror the matrix algebra
fn solve_dense(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c] == 0.0 || !a[p][c].is_finite() {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..n {
            let f = a[r][c] / a[c][c];
            for k in c..n {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

/// Eigenvalues of a small symmetric matrix by cyclic Jacobi rotations.
#[allow(clippy::needless_range_loop)] // index loops mirror the matrix algebra
fn symmetric_eigenvalues(mut a: Vec<Vec<f64>>) -> Vec<f64> {
    let n = a.len();
    for _ in 0..64 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        if off < 1e-30 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                if a[p][q].abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let t = if theta == 0.0 {
                    1.0
                } else {
                    theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
                };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let (akp, akq) = (a[k][p], a[k][q]);
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let (apk, aqk) = (a[p][k], a[q][k]);
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
            }
        }
    }
    (0..n).map(|i| a[i][i]).collect()
}

/// Backcalculates one basin.
///
/// ```
/// use lea::{Layer, Structure, backcalc::{Setup, backcalculate}, fwd::{FwdTest, simulate}};
/// let truth = Structure::new(vec![Layer::new(0.12, 5e9, 0.35), Layer::new(0.25, 3e8, 0.40), Layer::half_space(5e7, 0.45)])?;
/// let basin = simulate(&truth, &FwdTest::default())?;
/// let seed = truth.with_moduli(&[3e9, 2e8, 8e7])?;
/// let fit = backcalculate(&Setup::new(seed), &basin)?;
/// assert!((fit.moduli[1] / 3e8 - 1.0).abs() < 0.005);
/// # Ok::<(), lea::Error>(())
/// ```
pub fn backcalculate(setup: &Setup, basin: &Basin) -> Result<Fit> {
    setup.validate(basin)?;
    let n = setup.structure.len();
    let free = setup.free_layers();
    let mut lo: Vec<f64> = free.iter().map(|&i| setup.bounds[i].min.ln()).collect();
    let mut hi: Vec<f64> = free.iter().map(|&i| setup.bounds[i].max.ln()).collect();
    let mut theta: Vec<f64> = free
        .iter()
        .map(|&i| setup.structure.layers()[i].modulus.ln())
        .collect();
    // the plan resolves twice the seed's length scale (stiff layer at its deepest); iterates that need more
    // extend it (Problem::deflections)
    let mut extreme = setup.structure.clone();
    if let StiffLayer::FittedDepth {
        min_depth,
        max_depth,
    } = setup.stiff_layer
    {
        lo.push(min_depth.ln());
        hi.push(max_depth.ln());
        theta.push(setup.structure.top_of(n - 1).ln());
        extreme = extreme.with_thickness(n - 2, max_depth - extreme.top_of(n - 2))?;
    }
    let length = 2.0 * extreme.length_scale().max(setup.structure.length_scale());
    let test = FwdTest {
        load: setup.load,
        plate_radius: setup.plate_radius,
        offsets: basin.offsets.clone(),
    };
    let plan = BasinPlan::new(
        &test,
        setup.structure.layers()[0].thickness,
        length,
        &setup.accuracy,
    )?;
    let prob = Problem {
        setup,
        plan: std::cell::RefCell::new((plan, length)),
        test,
        measured: &basin.deflections,
        free,
        lo,
        hi,
        evaluations: std::cell::Cell::new(0),
    };

    let m = theta.len();
    let mut r = prob.residuals(&theta)?;
    let mut cost = rms(&r);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut converged = false;
    let mut jac = prob.jacobian(&theta, &r)?;
    'outer: for _ in 0..setup.max_iterations {
        // normal equations
        let mut a = vec![vec![0.0; m]; m];
        let mut g = vec![0.0; m];
        for (row, ri) in jac.iter().zip(&r) {
            for i in 0..m {
                g[i] += row[i] * ri;
                for j in 0..m {
                    a[i][j] += row[i] * row[j];
                }
            }
        }
        // active bounds: at a bound with the descent direction pointing out
        let active: Vec<bool> = (0..m)
            .map(|i| {
                (theta[i] <= prob.lo[i] + 1e-12 && g[i] > 0.0)
                    || (theta[i] >= prob.hi[i] - 1e-12 && g[i] < 0.0)
            })
            .collect();
        let idx: Vec<usize> = (0..m).filter(|&i| !active[i]).collect();
        if idx.is_empty() {
            converged = true;
            break;
        }
        loop {
            let mut aa: Vec<Vec<f64>> = idx
                .iter()
                .map(|&i| idx.iter().map(|&j| a[i][j]).collect())
                .collect();
            for (k, &i) in idx.iter().enumerate() {
                aa[k][k] += lambda * a[i][i].max(1e-12);
            }
            let bb: Vec<f64> = idx.iter().map(|&i| -g[i]).collect();
            let Some(step) = solve_dense(aa, bb) else {
                lambda *= 10.0;
                if lambda > 1e12 {
                    break 'outer;
                }
                continue;
            };
            let mut trial = theta.clone();
            for (k, &i) in idx.iter().enumerate() {
                trial[i] = (theta[i] + step[k]).clamp(prob.lo[i], prob.hi[i]);
            }
            let r_new = prob.residuals(&trial)?;
            let c_new = rms(&r_new);
            if c_new < cost {
                let improvement = cost - c_new;
                theta = trial;
                r = r_new;
                cost = c_new;
                iterations += 1;
                lambda = (lambda / 3.0).max(1e-9);
                if improvement < setup.tolerance || cost < 1e-12 {
                    converged = true;
                    break 'outer;
                }
                jac = prob.jacobian(&theta, &r)?;
                break;
            }
            lambda *= 4.0;
            if lambda > 1e12 {
                // no descent possible from here: a (local) minimum within the tolerance of the model
                converged = true;
                break 'outer;
            }
        }
    }
    // conditioning at the solution
    let jac = prob.jacobian(&theta, &r)?;
    let mut a = vec![vec![0.0; m]; m];
    for row in &jac {
        for i in 0..m {
            for j in 0..m {
                a[i][j] += row[i] * row[j];
            }
        }
    }
    let ev = symmetric_eigenvalues(a);
    let (emax, emin) = ev.iter().fold((0.0f64, f64::INFINITY), |(mx, mn), &e| {
        (mx.max(e), mn.min(e))
    });
    let condition_number = if emin > 0.0 {
        (emax / emin).sqrt()
    } else {
        f64::INFINITY
    };
    let mut warnings = Vec::new();
    if condition_number.is_nan() || condition_number > setup.max_condition {
        warnings.push(Warning::IllConditioned { condition_number });
    }
    for (k, &i) in prob.free.iter().enumerate() {
        let tol = 1e-6;
        if theta[k] <= prob.lo[k] + tol {
            warnings.push(Warning::AtBound {
                layer: i,
                bound: "min".into(),
            });
        } else if theta[k] >= prob.hi[k] - tol {
            warnings.push(Warning::AtBound {
                layer: i,
                bound: "max".into(),
            });
        }
    }
    let s = prob.structure(&theta)?;
    let stiff_layer_depth = match setup.stiff_layer {
        StiffLayer::Fixed => None,
        StiffLayer::FittedDepth { .. } => {
            let k = prob.free.len();
            if theta[k] <= prob.lo[k] + 1e-6 {
                warnings.push(Warning::DepthAtBound {
                    bound: "min".into(),
                });
            } else if theta[k] >= prob.hi[k] - 1e-6 {
                warnings.push(Warning::DepthAtBound {
                    bound: "max".into(),
                });
            }
            Some(s.top_of(n - 1))
        }
    };
    if !converged {
        warnings.push(Warning::IterationLimit);
    }
    let fitted = prob.deflections(&s)?;
    let sensor_errors: Vec<f64> = fitted
        .iter()
        .zip(&basin.deflections)
        .map(|(f, d)| (f - d) / d)
        .collect();
    Ok(Fit {
        moduli: s.layers().iter().map(|l| l.modulus).collect(),
        stiff_layer_depth,
        measured: basin.deflections.clone(),
        fitted,
        rms_error: rms(&sensor_errors),
        sensor_errors,
        iterations,
        evaluations: prob.evaluations.get() + 1,
        condition_number,
        warnings,
    })
}

/// Backcalculates many stations in parallel (each independently, results in order). A station that fails
/// validation gives its error in its slot.
pub fn backcalculate_many(setup: &Setup, basins: &[Basin]) -> Vec<Result<Fit>> {
    basins.par_iter().map(|b| backcalculate(setup, b)).collect()
}

/// Backcalculates the stations of a basin CSV ([`crate::basins::parse_basins_csv`]) in parallel: each station
/// uses its own load when the file gives one, else `setup.load`. Results in order; a failing station carries its
/// error.
pub fn backcalculate_stations(
    setup: &Setup,
    stations: &[crate::basins::Station],
) -> Vec<Result<Fit>> {
    stations
        .par_iter()
        .map(|st| match st.load {
            Some(load) => {
                let mut s = setup.clone();
                s.load = load;
                backcalculate(&s, &st.basin)
            }
            None => backcalculate(setup, &st.basin),
        })
        .collect()
}
