//! The virtual Single Rib Tensile (SRT) test (memo §2.2, lines 2300-2318): the rib tensile
//! stiffness of a grid set.
//!
//! The memo: "The two ribs emanating from a grid junction and aligned in the desired direction
//! are clamped at the junctions at their ends. One end is fixed, and a constant velocity is
//! applied to the other end while monitoring the applied displacement and associated force. The
//! displacement is expressed as a strain using the length between clamps as the gauge length"
//! (line 2302); "The applied force is obtained by summing the out-of-balance forces of the balls
//! that are assigned a constant velocity" (line 2314); SS20 gives "the average force of 127 N at
//! one-percent extension".
//!
//! How this reads it:
//! - **Specimen**: one grid of 3 × 1 cross elements of the spec's geometry and materials, tips
//!   removed (C_t = 0), so it is exactly node – rib – node – rib – node along x: the two ribs
//!   emanating from the middle junction, each ending at a junction. The synthetic grid is
//!   symmetric, so x stands for both TD and LD (line 2314).
//! - **Clamps** ([`SrtClamp`]): the two end junctions, by default the node ball and the join
//!   balls of each end cross element ("Each grid junction consists of two intersecting ribs and
//!   additional material in the form of join balls", line 2183). Every clamped ball is fixed in
//!   all six components; the left clamp stays at rest, the right clamp moves at the constant
//!   velocity (v, 0, 0).
//! - **Gauge length** ([`SrtGauge`]): "the length between clamps", by default the clear length
//!   from the inner edge of one clamp to the inner edge of the other (70.59 mm for SS20: the
//!   join balls reach 3.707 mm beyond each node centre).
//! - **Force**: minus the x-sum of the out-of-balance forces of the moving clamp's balls
//!   (tension positive); the fixed clamp's reaction is recorded beside it as a quasi-static
//!   check (the two agree when inertia is negligible).
//! - **Damping and time step**: the grid's α_g (0.7 for SS20) on every ball; dem-core's automatic
//!   step (0.8 of the stable estimate).
//!
//! # The gauge length decides the 5 % band
//!
//! F(1 %) of SS20 for the four readings of clamp and gauge (measured with this module; the
//! force-extension curve itself depends on the clamp only, the gauge rescales it):
//!
//! | clamp | gauge | gauge length | F(1 %), overlinked, E_g* = 0.7 GPa | F(1 %), non-overlinked, 1.7 GPa |
//! | --- | --- | --- | --- | --- |
//! | junction (default) | between clamps (default) | 70.59 mm | 122.1 N (−3.9 %) | 126.2 N (−0.6 %) |
//! | node | between clamps | 74.00 mm | 125.2 N (−1.4 %) | 132.1 N (+4.0 %) |
//! | junction | node centres | 78.00 mm | 134.9 N (+6.2 %) | 139.5 N (+9.8 %) |
//! | node | node centres | 78.00 mm | 132.0 N (+3.9 %) | 139.2 N (+9.6 %) |
//!
//! With the gauge taken between the clamp centres (2 l_r) the overlinked SS20 is 6 % and the
//! non-overlinked one 10 % stiffer than the memo's 127 N; with the clear length between the
//! clamps, the memo's words, both presets fall within 5 %. The bond network itself is not in
//! doubt: the series compliance Σ (R1 + R2) / (E_g* π R̄²) of the non-overlinked rib's bonds
//! alone gives 138.3 N at 1 % of 78 mm, and the DEM run 139.5 N (the join-ball bonds add the
//! rest). The runs are quasi-static: a clamp speed of 0.01 m/s instead of 0.05 m/s changes
//! F(1 %) by less than 0.1 %, and the two clamps' forces agree within 0.1 %.

use dem_core::validation::Check;
use dem_core::{Fixity, Model};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::geometry::BallKind;
use crate::insert::GridHandle;
use crate::insert::calibration_specimen;
use crate::spec::{GridSetSpec, GridTips, LateralExtent, num};

/// How the SRT test is run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SrtOptions {
    /// v, speed of the moving clamp (m/s), > 0 (default: 0.05 m/s; an extension of 1 % of the
    /// SS20 gauge takes about 170 times the time a stress wave needs to cross it, so the test is
    /// quasi-static).
    pub clamp_speed: f64,
    /// Extension (strain) at which the test stops, in [0.01, 0.5] (default: 0.04, beyond the 3 %
    /// of the linearity check).
    pub max_extension: f64,
    /// Points on the force-extension curve, ≥ 4 (default: 40).
    pub samples: usize,
    /// Cycle limit of the whole test, ≥ 1 (default: 10 000 000).
    pub max_cycles: u64,
    /// Which balls each clamp holds (default: [`SrtClamp::Junction`]).
    pub clamp: SrtClamp,
    /// How the gauge length is measured (default: [`SrtGauge::BetweenClamps`]).
    pub gauge: SrtGauge,
    /// Threads of the model (default: none, rayon's global pool). Results do not depend on it.
    pub threads: Option<usize>,
}

/// Which balls an SRT clamp holds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SrtClamp {
    /// The junction: the node ball and the join balls of the end cross element (the memo's
    /// junction is the node with its "additional material in the form of join balls", line
    /// 2183).
    #[default]
    Junction,
    /// The node ball only; the join balls are free.
    Node,
}

/// How the SRT gauge length is measured.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SrtGauge {
    /// The clear length between the clamps, from the inner edge of one clamp's balls to the
    /// inner edge of the other's: "the length between clamps" (line 2302) read literally
    /// (70.59 mm for SS20 with junction clamps, 74 mm with node clamps).
    #[default]
    BetweenClamps,
    /// The distance between the clamped node centres, 2 l_r (78 mm for SS20).
    NodeCentres,
}

impl Default for SrtOptions {
    fn default() -> Self {
        SrtOptions {
            clamp_speed: 0.05,
            max_extension: 0.04,
            samples: 40,
            max_cycles: 10_000_000,
            clamp: SrtClamp::Junction,
            gauge: SrtGauge::BetweenClamps,
            threads: None,
        }
    }
}

impl SrtOptions {
    /// Checks the options, naming fields as `srt.<field>`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field, its value and the allowed range.
    pub fn validate(&self) -> Result<()> {
        if !(self.clamp_speed.is_finite() && self.clamp_speed > 0.0) {
            return Err(Error::invalid(
                "srt.clamp_speed",
                format!("{} m/s", num(self.clamp_speed)),
                "must be finite and > 0",
            ));
        }
        if !(self.max_extension.is_finite()
            && self.max_extension >= 0.01
            && self.max_extension <= 0.5)
        {
            return Err(Error::invalid(
                "srt.max_extension",
                num(self.max_extension),
                "must be in [0.01, 0.5] (the curve must reach the 1 % of the calibration)",
            ));
        }
        if self.samples < 4 {
            return Err(Error::invalid("srt.samples", self.samples, "must be >= 4"));
        }
        if self.max_cycles < 1 {
            return Err(Error::invalid(
                "srt.max_cycles",
                self.max_cycles,
                "must be >= 1",
            ));
        }
        if self.threads == Some(0) {
            return Err(Error::invalid("srt.threads", 0, "must be >= 1"));
        }
        Ok(())
    }
}

/// One point of the force-extension curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SrtPoint {
    /// Extension: clamp displacement over gauge length (dimensionless; 0.01 is 1 %).
    pub extension: f64,
    /// Displacement of the moving clamp (m).
    pub displacement: f64,
    /// Applied force (N), tension positive: minus the x-sum of the moving clamp's out-of-balance
    /// forces.
    pub force: f64,
    /// Reaction at the fixed clamp (N), tension positive: the x-sum of its out-of-balance forces.
    pub reaction: f64,
    /// E_g, strain energy in the grid (J).
    pub strain_energy: f64,
    /// Cycles run so far.
    pub cycle: u64,
}

/// The result of an SRT test: the force-extension curve and the figures derived from it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SrtResult {
    /// Gauge length, the distance between the clamped node centres (m).
    pub gauge_length: f64,
    /// Speed of the moving clamp (m/s).
    pub clamp_speed: f64,
    /// Balls in the specimen.
    pub balls: usize,
    /// Parallel bonds in the specimen.
    pub bonds: usize,
    /// Balls in each clamp.
    pub clamped_balls_per_end: usize,
    /// Time step of the run (s).
    pub time_step: f64,
    /// Cycles run.
    pub cycles: u64,
    /// The force-extension curve, from zero extension.
    pub curve: Vec<SrtPoint>,
    /// F(1 %), applied force at 1 % extension (N), interpolated on the curve (the memo's
    /// calibration figure: 127 N for SS20).
    pub force_at_1_percent: f64,
    /// F(3 %), applied force at 3 % extension (N), when the curve reaches it.
    pub force_at_3_percent: Option<f64>,
    /// Largest |F(ε) / (F(1 %) ε / 0.01) − 1| over the curve points with 0.5 % ≤ ε ≤ 3 % (or the
    /// end of the curve): how far the curve departs from the straight line through the origin
    /// and F(1 %).
    pub linearity_deviation: f64,
    /// |F(1 %) − R(1 %)| / F(1 %): applied force against the fixed clamp's reaction at 1 %;
    /// small when the test is quasi-static.
    pub quasi_static_mismatch: f64,
}

/// The memo's SRT figure for SS20: F(1 %) = 127 N, "the average force of 127 N at one-percent
/// extension" (line 2314), for both presets (footnote 9, line 2438).
pub const MEMO_FORCE_AT_1_PERCENT: f64 = 127.0;
/// Relative tolerance on F(1 %) (the issue's 5 %).
pub const FORCE_TOLERANCE: f64 = 0.05;
/// Tolerance on [`SrtResult::linearity_deviation`]: the curve is "linear for extension of less
/// than three percent" (lines 2302, 2314); the bonds are linear elastic, so we ask 1 %.
pub const LINEARITY_TOLERANCE: f64 = 0.01;

impl SrtResult {
    /// The result against the memo's SS20 targets: F(1 %) against 127 N within 5 %, and the
    /// linearity deviation below 3 % against 0 within 0.01 (absolute). The targets are the
    /// lab's figures for Tensar SS20 that the memo calibrated to; for another grid they only
    /// say how far it is from SS20.
    ///
    /// # Example
    /// ```
    /// use geogrid::{GridSetSpec, srt::SrtOptions};
    /// let options = SrtOptions { max_extension: 0.012, samples: 12, ..SrtOptions::default() };
    /// let r = geogrid::srt::run(&GridSetSpec::ss20_non_overlinked(), &options)?;
    /// assert!(r.checks().iter().all(|c| c.passes()));
    /// # Ok::<(), geogrid::Error>(())
    /// ```
    pub fn checks(&self) -> Vec<Check> {
        vec![
            Check {
                problem: "SRT",
                quantity: "F(1 %), force at 1 % extension",
                unit: "N",
                published: MEMO_FORCE_AT_1_PERCENT,
                computed: self.force_at_1_percent,
                tolerance: FORCE_TOLERANCE,
                source: "memo §2.2, line 2314",
            },
            Check {
                problem: "SRT",
                quantity: "linearity deviation below 3 % extension",
                unit: "-",
                published: 0.0,
                computed: self.linearity_deviation,
                tolerance: LINEARITY_TOLERANCE,
                source: "memo §2.2, lines 2302, 2314",
            },
        ]
    }

    /// The applied force at extension `e` (N), linearly interpolated on the curve; `None`
    /// outside it.
    pub fn force_at(&self, e: f64) -> Option<f64> {
        interpolate(&self.curve, e, |p| p.force)
    }

    /// The fixed clamp's reaction at extension `e` (N), linearly interpolated; `None` outside.
    pub fn reaction_at(&self, e: f64) -> Option<f64> {
        interpolate(&self.curve, e, |p| p.reaction)
    }
}

fn interpolate(curve: &[SrtPoint], e: f64, f: impl Fn(&SrtPoint) -> f64) -> Option<f64> {
    let k = curve
        .windows(2)
        .position(|w| w[0].extension <= e && e <= w[1].extension)?;
    let (a, b) = (&curve[k], &curve[k + 1]);
    let t = if b.extension > a.extension {
        (e - a.extension) / (b.extension - a.extension)
    } else {
        0.0
    };
    Some(f(a) + t * (f(b) - f(a)))
}

/// The SRT specimen of a spec: one grid of 3 × 1 cross elements of the spec's geometry and
/// materials, tips removed, its middle node at the origin.
pub fn specimen_spec(spec: &GridSetSpec) -> GridSetSpec {
    GridSetSpec {
        grid_count: 1,
        grid_spacing: None,
        cross_elements: [3, 1],
        origin: [-spec.rib_length, 0.0, 0.0],
        grid_tips: GridTips::Remove,
        exclusion_lateral_extent: LateralExtent::None,
        ..spec.clone()
    }
}

/// Runs the SRT test on the geometry and materials of `spec` (its layout is replaced by the
/// specimen of [`specimen_spec`]).
///
/// # Errors
/// [`Error::InvalidParameter`] for a bad spec or options; [`Error::Engine`] if the run goes
/// unstable; [`Error::NotConverged`] if `max_cycles` ends the test before `max_extension`.
///
/// # Example
/// The SS20 rib to 1 % extension (the calibration itself is in `tests/calibration.rs`):
/// ```
/// use geogrid::{GridSetSpec, srt::SrtOptions};
/// let options = SrtOptions { max_extension: 0.01, samples: 10, ..SrtOptions::default() };
/// let r = geogrid::srt::run(&GridSetSpec::ss20(), &options)?;
/// assert!((r.gauge_length - 0.0706).abs() < 1e-4); // between the clamps' inner edges
/// assert!((r.force_at_1_percent / 127.0 - 1.0).abs() < 0.05); // memo: 127 N
/// assert!(r.quasi_static_mismatch < 0.01);
/// # Ok::<(), geogrid::Error>(())
/// ```
pub fn run(spec: &GridSetSpec, options: &SrtOptions) -> Result<SrtResult> {
    run_observed(spec, options, |_| true).map(|(result, _)| result)
}

/// Where a running SRT test stands, passed to the observer of [`run_observed`] after every
/// point of the curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SrtProgress {
    /// The point just added to the curve (the first is at zero extension).
    pub point: SrtPoint,
    /// The extension the test runs to ([`SrtOptions::max_extension`]).
    pub max_extension: f64,
    /// Points on the curve so far.
    pub points: usize,
}

/// As [`run`], calling `observe` after every point of the curve (the first at zero extension),
/// between cycles; returning `false` stops the test with [`Error::Stopped`]. Also returns the
/// model at the end of the test (the specimen at `max_extension`, clamps still moving), e.g. to
/// save it. The observer does not change the run: the results are those of [`run`], bit for
/// bit.
///
/// # Errors
/// As [`run`]; [`Error::Stopped`] when `observe` returns `false`.
///
/// # Example
/// ```
/// use geogrid::{GridSetSpec, srt::SrtOptions};
/// let options = SrtOptions { max_extension: 0.01, samples: 4, ..SrtOptions::default() };
/// let mut seen = Vec::new();
/// let (r, model) = geogrid::srt::run_observed(&GridSetSpec::ss20(), &options, |p| {
///     seen.push(p.point.extension);
///     true
/// })?;
/// assert_eq!(seen.len(), r.curve.len());
/// assert_eq!(model.ball_count(), r.balls);
/// # Ok::<(), geogrid::Error>(())
/// ```
pub fn run_observed(
    spec: &GridSetSpec,
    options: &SrtOptions,
    mut observe: impl FnMut(&SrtProgress) -> bool,
) -> Result<(SrtResult, Model)> {
    options.validate()?;
    let test_spec = specimen_spec(spec);
    let (geometry, mut model, grid) = calibration_specimen(&test_spec, options.threads)?;

    // The clamps, as indices into the geometry: the left one (cross element 0) stays at rest,
    // the right one (cross element 2) moves.
    let clamp = |i: usize| -> Vec<usize> {
        (0..geometry.balls.len())
            .filter(|&k| {
                let b = &geometry.balls[k];
                b.cross_element == [i, 0]
                    && match options.clamp {
                        SrtClamp::Junction => matches!(b.kind, BallKind::Node | BallKind::Join),
                        SrtClamp::Node => b.kind == BallKind::Node,
                    }
            })
            .collect()
    };
    let (left_clamp, right_clamp) = (clamp(0), clamp(2));
    let node = |i: usize| {
        geometry
            .balls
            .iter()
            .position(|b| b.cross_element == [i, 0] && b.kind == BallKind::Node)
            .ok_or_else(|| Error::invalid("srt.specimen", "no node ball", "internal"))
    };
    let (left, right) = (node(0)?, node(2)?);
    let x_of = |k: usize| geometry.balls[k].position[0];
    let gauge_length = match options.gauge {
        SrtGauge::NodeCentres => x_of(right) - x_of(left),
        SrtGauge::BetweenClamps => {
            // Inner edges: the right-most surface of the left clamp, the left-most of the right.
            let left_edge = left_clamp
                .iter()
                .map(|&k| x_of(k) + geometry.balls[k].radius)
                .fold(f64::NEG_INFINITY, f64::max);
            let right_edge = right_clamp
                .iter()
                .map(|&k| x_of(k) - geometry.balls[k].radius)
                .fold(f64::INFINITY, f64::min);
            right_edge - left_edge
        }
    };
    let fixed: Vec<u64> = left_clamp.iter().map(|&k| grid.ball_ids[k]).collect();
    let moving: Vec<u64> = right_clamp.iter().map(|&k| grid.ball_ids[k]).collect();
    let right_id = grid.ball_ids[right];

    for &id in &fixed {
        model.set_fixity(id, Fixity::ALL)?;
    }
    for &id in &moving {
        model.set_velocity(id, [options.clamp_speed, 0.0, 0.0])?;
        model.set_fixity(id, Fixity::ALL)?;
    }
    model.prepare()?;
    let dt = model.time_step();

    let x0 = geometry.balls[right].position[0];
    let target = options.max_extension * gauge_length;
    let step = target / options.samples as f64;
    let per_sample = ((step / (options.clamp_speed * dt)).ceil() as u64).max(1);

    let mut curve = vec![sample(
        &model,
        &grid,
        &fixed,
        &moving,
        right_id,
        x0,
        gauge_length,
    )?];
    let mut report = |curve: &[SrtPoint]| -> Result<()> {
        let Some(&point) = curve.last() else {
            return Ok(());
        };
        let progress = SrtProgress {
            point,
            max_extension: options.max_extension,
            points: curve.len(),
        };
        if observe(&progress) {
            Ok(())
        } else {
            Err(Error::Stopped {
                test: "srt",
                detail: format!(
                    "at extension {} ({} cycles)",
                    num(point.extension),
                    point.cycle
                ),
            })
        }
    };
    report(&curve)?;
    while curve.last().map_or(0.0, |p| p.displacement) < target {
        if model.cycle_count() >= options.max_cycles {
            return Err(Error::NotConverged {
                test: "srt",
                detail: format!(
                    "srt.max_cycles = {} reached at extension {} (srt.max_extension = {})",
                    options.max_cycles,
                    num(curve.last().map_or(0.0, |p| p.extension)),
                    num(options.max_extension)
                ),
            });
        }
        let left_over = target - curve.last().map_or(0.0, |p| p.displacement);
        let n = per_sample
            .min(((left_over / (options.clamp_speed * dt)).ceil() as u64).max(1))
            .min(options.max_cycles - model.cycle_count());
        model.cycle(n)?;
        curve.push(sample(
            &model,
            &grid,
            &fixed,
            &moving,
            right_id,
            x0,
            gauge_length,
        )?);
        report(&curve)?;
    }

    let force = |e: f64| interpolate(&curve, e, |p| p.force);
    let reaction = |e: f64| interpolate(&curve, e, |p| p.reaction);
    // max_extension >= 1 % (validated), so the curve spans 1 %.
    let (Some(f1), Some(r1)) = (force(0.01), reaction(0.01)) else {
        return Err(Error::NotConverged {
            test: "srt",
            detail: format!(
                "the curve ends at extension {} before 1 %",
                num(curve.last().map_or(0.0, |p| p.extension))
            ),
        });
    };
    let force_at_3_percent = force(0.03);
    let linearity_deviation = curve
        .iter()
        .filter(|p| (0.005..=0.03 + 1e-12).contains(&p.extension))
        .map(|p| (p.force / (f1 * p.extension / 0.01) - 1.0).abs())
        .fold(0.0, f64::max);
    let result = SrtResult {
        gauge_length,
        clamp_speed: options.clamp_speed,
        balls: grid.ball_count(),
        bonds: grid.bond_count(),
        clamped_balls_per_end: moving.len(),
        time_step: dt,
        cycles: model.cycle_count(),
        curve,
        force_at_1_percent: f1,
        force_at_3_percent,
        linearity_deviation,
        quasi_static_mismatch: ((f1 - r1) / f1).abs(),
    };
    Ok((result, model))
}

fn sample(
    model: &Model,
    grid: &GridHandle,
    fixed: &[u64],
    moving: &[u64],
    right_id: u64,
    x0: f64,
    gauge_length: f64,
) -> Result<SrtPoint> {
    let sum_x = |ids: &[u64]| -> Result<f64> {
        let mut s = 0.0;
        for &id in ids {
            s += model.unbalanced_force(model.index_of(id)?).x;
        }
        Ok(s)
    };
    let x = model.balls().pos[model.index_of(right_id)?].x;
    let displacement = x - x0;
    Ok(SrtPoint {
        extension: displacement / gauge_length,
        displacement,
        force: -sum_x(moving)?,
        reaction: sum_x(fixed)?,
        strain_energy: grid.strain_energy(model)?,
        cycle: model.cycle_count(),
    })
}
