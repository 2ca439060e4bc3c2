//! The virtual Aperture Stability Modulus (ASM) test (memo §2.3, lines 2321-2356): the junction
//! torsional stiffness of a grid set.
//!
//! The memo: "A grid consisting of six by six apertures is clamped along its boundary. The
//! central junction is subjected to a twisting moment (M_t) by applying a force (F) to each of
//! the four ribs emanating from the junction. The force is applied orthogonal to each rib at a
//! fixed radial distance (r) such that M_t = 4rF" (line 2323); k_t = M_t / θ_t (Eq. 7); "A force
//! of 5.9 N is applied to four grid balls, each of which is 12.7 mm from the central junction,
//! such that the twisting moment is 0.30 Nm. Each force remains oriented in its initial global
//! direction throughout the test. The model is run until the state of static equilibrium ...
//! has been obtained"; θ = atan(Δ_y / r) (Eq. 9) "where Δ_y is the y-displacement of the loaded
//! ball to the right of the central junction" (lines 2347-2351). SS20: 0.15 Nm/deg at 0.30 Nm;
//! 5.9° and 9.5° at 20 N and 40 N.
//!
//! How this reads it:
//! - **Specimen**: one grid of 7 × 7 cross elements (6 × 6 apertures) of the spec's geometry and
//!   materials, tips removed, its central node at the origin.
//! - **Clamp**: the boundary ring: on every cross element of the outer row and column, the node
//!   ball, its join balls and the rib balls of its half ribs that run along the boundary. The
//!   half ribs pointing into the grid are free. Clamped balls are fixed in all six components at
//!   rest.
//! - **Loaded balls**: on each of the four half ribs of the central junction, the rib ball whose
//!   centre is nearest [`AsmOptions::arm`] (12.7 mm) from the node centre: for SS20 the fourth
//!   core ball, at 12.715 mm. r is that ball's distance, so M_t = 4 r F is the moment the
//!   forces really apply. Each force is orthogonal to its rib, counter-clockwise about +z, and
//!   constant in direction and size ([`dem_core::Model::set_applied_load`]).
//! - **Load path**: the forces of [`AsmOptions::forces`] are applied in increasing order on the
//!   same model, each run to static equilibrium (the grid is elastic, so each point is the
//!   equilibrium the memo's separate runs reach).
//! - **Static equilibrium**: dem-core's unbalanced-force ratio (mean out-of-balance force over
//!   the free balls / mean contact force) at most [`AsmOptions::equilibrium_ratio`], PFC's
//!   `model solve ratio` criterion.

use dem_core::validation::Check;
use dem_core::{Fixity, Model};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::geometry::{BallKind, RibDirection};
use crate::insert::calibration_specimen;
use crate::spec::{GridSetSpec, GridTips, LateralExtent, num};

/// Apertures of the memo's ASM specimen in x and y (line 2323).
pub const APERTURES: [usize; 2] = [6, 6];

/// How the ASM test is run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AsmOptions {
    /// F, the force on each loaded ball (N), each > 0, increasing (default: the memo's 5.9, 20
    /// and 40 N).
    pub forces: Vec<f64>,
    /// Target distance of the loaded balls from the central node centre (m), > 0 (default:
    /// 12.7 mm, memo line 2347).
    pub arm: f64,
    /// Static equilibrium: the unbalanced-force ratio at most this, in (0, 1) (default: 1e-5).
    pub equilibrium_ratio: f64,
    /// Cycles between equilibrium checks, ≥ 1 (default: 1000).
    pub check_every: u64,
    /// Cycle limit per load, ≥ 1 (default: 5 000 000).
    pub max_cycles_per_load: u64,
    /// Threads of the model (default: none, rayon's global pool). Results do not depend on it.
    pub threads: Option<usize>,
}

impl Default for AsmOptions {
    fn default() -> Self {
        AsmOptions {
            forces: vec![5.9, 20.0, 40.0],
            arm: 12.7e-3,
            equilibrium_ratio: 1e-5,
            check_every: 1000,
            max_cycles_per_load: 5_000_000,
            threads: None,
        }
    }
}

impl AsmOptions {
    /// Checks the options, naming fields as `asm.<field>`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field, its value and the allowed range.
    pub fn validate(&self) -> Result<()> {
        if self.forces.is_empty() {
            return Err(Error::invalid(
                "asm.forces",
                "[]",
                "must list at least one force",
            ));
        }
        let mut previous = 0.0;
        for (k, &f) in self.forces.iter().enumerate() {
            if !(f.is_finite() && f > previous) {
                return Err(Error::invalid(
                    format!("asm.forces[{k}]"),
                    format!("{} N", num(f)),
                    format!(
                        "must be finite, > 0 and > the previous force ({} N)",
                        num(previous)
                    ),
                ));
            }
            previous = f;
        }
        if !(self.arm.is_finite() && self.arm > 0.0) {
            return Err(Error::invalid(
                "asm.arm",
                format!("{} m", num(self.arm)),
                "must be finite and > 0",
            ));
        }
        if !(self.equilibrium_ratio > 0.0 && self.equilibrium_ratio < 1.0) {
            return Err(Error::invalid(
                "asm.equilibrium_ratio",
                num(self.equilibrium_ratio),
                "must be in (0, 1)",
            ));
        }
        if self.check_every < 1 {
            return Err(Error::invalid("asm.check_every", 0, "must be >= 1"));
        }
        if self.max_cycles_per_load < 1 {
            return Err(Error::invalid("asm.max_cycles_per_load", 0, "must be >= 1"));
        }
        if self.threads == Some(0) {
            return Err(Error::invalid("asm.threads", 0, "must be >= 1"));
        }
        Ok(())
    }
}

/// One static-equilibrium point of the moment-rotation curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AsmPoint {
    /// F, the force on each loaded ball (N).
    pub force: f64,
    /// M_t = 4 r F, the twisting moment (N·m).
    pub moment: f64,
    /// Δ_y, the y-displacement of the loaded ball on the +x rib (m).
    pub displacement_y: f64,
    /// θ = atan(Δ_y / r) (rad) (Eq. 9).
    pub rotation: f64,
    /// θ in degrees.
    pub rotation_deg: f64,
    /// k_t = M_t / θ (N·m/rad) (Eq. 7).
    pub stiffness: f64,
    /// k_t in N·m per degree, as the memo quotes it.
    pub stiffness_nm_per_deg: f64,
    /// Cycles this load needed to reach equilibrium.
    pub cycles: u64,
    /// The unbalanced-force ratio at equilibrium.
    pub unbalanced_ratio: f64,
    /// E_g, strain energy in the grid (J).
    pub strain_energy: f64,
}

/// The result of an ASM test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AsmResult {
    /// Apertures of the specimen in x and y.
    pub apertures: [usize; 2],
    /// r, distance of the loaded balls from the central node centre (m).
    pub arm: f64,
    /// Balls in the specimen.
    pub balls: usize,
    /// Parallel bonds in the specimen.
    pub bonds: usize,
    /// Clamped balls.
    pub clamped_balls: usize,
    /// Time step of the run (s).
    pub time_step: f64,
    /// One point per force, in the order of [`AsmOptions::forces`].
    pub points: Vec<AsmPoint>,
}

/// The memo's ASM figures for SS20 (lines 2347-2351): k_t = 0.15 Nm/deg under F = 5.9 N
/// (M_t = 0.30 Nm), and θ = 5.9° and 9.5° under F = 20 N and 40 N: `(F (N), figure)`.
pub const MEMO_STIFFNESS_NM_PER_DEG: (f64, f64) = (5.9, 0.15);
/// See [`MEMO_STIFFNESS_NM_PER_DEG`]: `[(F (N), θ (deg))]`.
pub const MEMO_ROTATIONS_DEG: [(f64, f64); 2] = [(20.0, 5.9), (40.0, 9.5)];
/// Relative tolerance on k_t at 0.30 Nm (the 10 %).
pub const STIFFNESS_TOLERANCE: f64 = 0.10;
/// Relative tolerance on the rotations at 20 N and 40 N (the 15 %).
pub const ROTATION_TOLERANCE: f64 = 0.15;

impl AsmResult {
    /// The point of force `f` (N), if the test applied it.
    pub fn at_force(&self, f: f64) -> Option<&AsmPoint> {
        self.points.iter().find(|p| p.force == f)
    }

    /// The result against the memo's SS20 targets, for each target force the test applied
    /// (all three with the default [`AsmOptions::forces`]): k_t at 5.9 N against 0.15 Nm/deg
    /// within 10 %, θ at 20 N and 40 N against 5.9° and 9.5° within 15 %. As for
    /// [`crate::srt::SrtResult::checks`], the targets are SS20's.
    pub fn checks(&self) -> Vec<Check> {
        let mut checks = Vec::with_capacity(3);
        let (f, k) = MEMO_STIFFNESS_NM_PER_DEG;
        if let Some(p) = self.at_force(f) {
            checks.push(Check {
                problem: "ASM",
                quantity: "k_t at M_t = 0.30 Nm (F = 5.9 N)",
                unit: "Nm/deg",
                published: k,
                computed: p.stiffness_nm_per_deg,
                tolerance: STIFFNESS_TOLERANCE,
                source: "memo §2.3, line 2351",
            });
        }
        for ((f, theta), quantity) in MEMO_ROTATIONS_DEG
            .into_iter()
            .zip(["θ at F = 20 N", "θ at F = 40 N"])
        {
            if let Some(p) = self.at_force(f) {
                checks.push(Check {
                    problem: "ASM",
                    quantity,
                    unit: "deg",
                    published: theta,
                    computed: p.rotation_deg,
                    tolerance: ROTATION_TOLERANCE,
                    source: "memo §2.3, line 2351",
                });
            }
        }
        checks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(force: f64, rotation_deg: f64) -> AsmPoint {
        let moment = 4.0 * 12.7e-3 * force;
        AsmPoint {
            force,
            moment,
            displacement_y: 0.0,
            rotation: rotation_deg.to_radians(),
            rotation_deg,
            stiffness: moment / rotation_deg.to_radians(),
            stiffness_nm_per_deg: moment / rotation_deg,
            cycles: 0,
            unbalanced_ratio: 0.0,
            strain_energy: 0.0,
        }
    }

    fn result(points: Vec<AsmPoint>) -> AsmResult {
        AsmResult {
            apertures: APERTURES,
            arm: 12.7e-3,
            balls: 0,
            bonds: 0,
            clamped_balls: 0,
            time_step: 0.0,
            points,
        }
    }

    #[test]
    fn checks_cover_the_target_forces_applied() {
        // The memo's own figures pass; 2.4° at 5.9 N is 0.125 Nm/deg, 17 % low.
        let memo = result(vec![point(5.9, 2.0), point(20.0, 5.9), point(40.0, 9.5)]);
        let c = memo.checks();
        assert_eq!(c.len(), 3);
        assert!(c.iter().all(|c| c.passes()), "{c:?}");
        assert!((c[0].computed - 0.29972 / 2.0).abs() < 1e-12);
        let off = result(vec![point(5.9, 2.4), point(30.0, 7.0)]);
        let c = off.checks();
        assert_eq!(c.len(), 1, "no target at 30 N");
        assert!(!c[0].passes());
    }
}

/// The ASM specimen of a spec: one grid of 7 × 7 cross elements (6 × 6 apertures) of the spec's
/// geometry and materials, tips removed, its central node at the origin.
pub fn specimen_spec(spec: &GridSetSpec) -> GridSetSpec {
    let [ax, ay] = APERTURES;
    GridSetSpec {
        grid_count: 1,
        grid_spacing: None,
        cross_elements: [ax + 1, ay + 1],
        origin: [
            -(ax as f64) / 2.0 * spec.rib_length,
            -(ay as f64) / 2.0 * spec.rib_length,
            0.0,
        ],
        grid_tips: GridTips::Remove,
        exclusion_lateral_extent: LateralExtent::None,
        ..spec.clone()
    }
}

/// Runs the ASM test on the geometry and materials of `spec` (its layout is replaced by the
/// specimen of [`specimen_spec`]).
///
/// # Errors
/// [`Error::InvalidParameter`] for a bad spec or options; [`Error::Engine`] if the run goes
/// unstable; [`Error::NotConverged`] if a load does not reach static equilibrium within
/// `max_cycles_per_load`.
pub fn run(spec: &GridSetSpec, options: &AsmOptions) -> Result<AsmResult> {
    run_observed(spec, options, |_| true).map(|(result, _)| result)
}

/// Where a running ASM test stands, passed to the observer of [`run_observed`] at every
/// equilibrium check ([`AsmOptions::check_every`] cycles) of every load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AsmProgress {
    /// Index of the load being run, into [`AsmOptions::forces`].
    pub load: usize,
    /// Number of loads.
    pub loads: usize,
    /// F of this load (N).
    pub force: f64,
    /// Cycles run on this load so far.
    pub cycles: u64,
    /// The unbalanced-force ratio now.
    pub unbalanced_ratio: f64,
    /// The ratio that counts as static equilibrium ([`AsmOptions::equilibrium_ratio`]).
    pub equilibrium_ratio: f64,
    /// True when this load has reached static equilibrium (its point is taken next).
    pub at_equilibrium: bool,
}

/// As [`run`], calling `observe` at every equilibrium check, between cycles; returning `false`
/// stops the test with [`Error::Stopped`]. Also returns the model at the end of the test (the
/// specimen in equilibrium under the last force), e.g. to save it. The observer does not change
/// the run: the results are those of [`run`], bit for bit.
///
/// # Errors
/// As [`run`]; [`Error::Stopped`] when `observe` returns `false`.
pub fn run_observed(
    spec: &GridSetSpec,
    options: &AsmOptions,
    mut observe: impl FnMut(&AsmProgress) -> bool,
) -> Result<(AsmResult, Model)> {
    options.validate()?;
    let test_spec = specimen_spec(spec);
    let (geometry, mut model, grid) = calibration_specimen(&test_spec, options.threads)?;

    // The clamp: the boundary ring.
    let [nx, ny] = test_spec.cross_elements;
    let mut clamped = 0;
    for (k, b) in geometry.balls.iter().enumerate() {
        let [i, j] = b.cross_element;
        let column = i == 0 || i + 1 == nx;
        let row = j == 0 || j + 1 == ny;
        let along = match b.half_rib {
            None => true,
            Some(RibDirection::PlusX | RibDirection::MinusX) => row,
            Some(RibDirection::PlusY | RibDirection::MinusY) => column,
        };
        if (column || row) && (along || matches!(b.kind, BallKind::Node | BallKind::Join)) {
            model.set_fixity(grid.ball_ids[k], Fixity::ALL)?;
            clamped += 1;
        }
    }

    // The loaded balls: on each half rib of the central junction, the rib ball nearest `arm`.
    let centre = [nx / 2, ny / 2];
    let node = geometry
        .balls
        .iter()
        .find(|b| b.cross_element == centre && b.kind == BallKind::Node)
        .map(|b| b.position)
        .ok_or_else(|| Error::invalid("asm.specimen", "no central node", "internal"))?;
    let mut loaded = Vec::with_capacity(4);
    for d in RibDirection::ALL {
        let best = geometry
            .balls
            .iter()
            .enumerate()
            .filter(|(_, b)| {
                b.cross_element == centre
                    && b.half_rib == Some(d)
                    && matches!(b.kind, BallKind::Core | BallKind::MidRib | BallKind::TipRib)
            })
            .map(|(k, b)| {
                let r = (b.position[0] - node[0]).hypot(b.position[1] - node[1]);
                (k, r)
            })
            .min_by(|a, b| {
                (a.1 - options.arm)
                    .abs()
                    .total_cmp(&(b.1 - options.arm).abs())
            })
            .ok_or_else(|| Error::invalid("asm.specimen", "no rib balls", "internal"))?;
        loaded.push((d, best.0, best.1));
    }
    let arm = loaded.iter().map(|l| l.2).sum::<f64>() / 4.0;
    let (_, right, _) = loaded[0]; // RibDirection::PlusX
    let right_id = grid.ball_ids[right];
    let y0 = geometry.balls[right].position[1];

    model.prepare()?;
    let time_step = model.time_step();
    let mut points = Vec::with_capacity(options.forces.len());
    for (load, &f) in options.forces.iter().enumerate() {
        for &(d, k, _) in &loaded {
            let [ux, uy] = d.unit();
            model.set_applied_load(grid.ball_ids[k], [-uy * f, ux * f, 0.0], [0.0; 3])?;
        }
        let (cycles, ratio) = run_to_equilibrium(&mut model, options, f, |cycles, ratio| {
            observe(&AsmProgress {
                load,
                loads: options.forces.len(),
                force: f,
                cycles,
                unbalanced_ratio: ratio,
                equilibrium_ratio: options.equilibrium_ratio,
                at_equilibrium: ratio <= options.equilibrium_ratio,
            })
        })?;
        let dy = model.balls().pos[model.index_of(right_id)?].y - y0;
        let rotation = (dy / arm).atan();
        let moment = 4.0 * arm * f;
        points.push(AsmPoint {
            force: f,
            moment,
            displacement_y: dy,
            rotation,
            rotation_deg: rotation.to_degrees(),
            stiffness: moment / rotation,
            stiffness_nm_per_deg: moment / rotation.to_degrees(),
            cycles,
            unbalanced_ratio: ratio,
            strain_energy: grid.strain_energy(&model)?,
        });
    }
    let result = AsmResult {
        apertures: APERTURES,
        arm,
        balls: grid.ball_count(),
        bonds: grid.bond_count(),
        clamped_balls: clamped,
        time_step,
        points,
    };
    Ok((result, model))
}

/// Cycles until the unbalanced-force ratio is at most the tolerance; returns the cycles and the
/// final ratio. `observe(cycles, ratio)` is called at every check; `false` stops.
fn run_to_equilibrium(
    model: &mut Model,
    options: &AsmOptions,
    force: f64,
    mut observe: impl FnMut(u64, f64) -> bool,
) -> Result<(u64, f64)> {
    let mut cycles = 0;
    loop {
        let n = options
            .check_every
            .min(options.max_cycles_per_load - cycles);
        model.cycle(n)?;
        cycles += n;
        let ratio = model.unbalanced_ratio();
        if !observe(cycles, ratio) {
            return Err(Error::Stopped {
                test: "asm",
                detail: format!(
                    "F = {} N after {cycles} cycles (unbalanced-force ratio {ratio:e})",
                    num(force)
                ),
            });
        }
        if ratio <= options.equilibrium_ratio {
            return Ok((cycles, ratio));
        }
        if cycles >= options.max_cycles_per_load {
            return Err(Error::NotConverged {
                test: "asm",
                detail: format!(
                    "F = {} N: unbalanced-force ratio {ratio:e} > asm.equilibrium_ratio = {:e} after asm.max_cycles_per_load = {} cycles",
                    num(force),
                    options.equilibrium_ratio,
                    options.max_cycles_per_load
                ),
            });
        }
    }
}
