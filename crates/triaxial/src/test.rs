//! The triaxial test on a specimen from genesis: moisture, consolidation to the confinement,
//! then load-unload cycles with the lateral walls servoed to σ_c and the platens driven at an
//! axial strain rate.
//!
//! - **Platens**: both move towards (loading) or away from (unloading) the centre at ½ ε̇ H₀
//!   each, H₀ the height at the start of the test. The speed ramps linearly from 0 over
//!   `ramp_fraction` of the first leg's nominal duration (ε₁/ε̇) at the start of every leg, so a
//!   reversal never jerks the specimen.
//! - **Strain control** (`axial_strain`): load until ε_a reaches the target (from the start of
//!   the test), then unload until the deviator stress q = σ_a − σ_l is back to 0; or
//!   (`axial_strain_increment`) load until ε_a has grown by the target since the cycle began.
//! - **Stress control** (`deviator_max`, `deviator_min`): load until q reaches the maximum, then
//!   unload until it is back to the contact stress.
//! - **Failure** (`max_axial_strain`, optional): a loading leg that reaches this axial strain
//!   before its target ends the test with [`Error::SpecimenFailed`].
//! - Signs: compression positive for stresses and strains (ε_a = (H₀ − H)/H₀, ε_v = (V₀ − V)/V₀).
//! - Per cycle: the resilient modulus M_r = (q_peak − q_end)/(ε_peak − ε_end) over the
//!   unloading branch (the memo's "deviator stress / recoverable strain", Figure 27), the
//!   initial-unloading tangent (least squares over the first 20 % of the q drop after the speed
//!   ramp), the loading
//!   secant, recoverable and permanent strain, hysteresis energy ∮ q dε_a, and the dilation
//!   onset (ε_a at the largest ε_v before the cycle's peak, when ε_v falls after it).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::genesis::{Specimen, StageProgress, StepGoal, run_step, servo_all};
use crate::vessel::measure_spheres;

/// Column labels of [`TestResult::samples`].
pub const SAMPLE_LABELS: [&str; 16] = [
    "time_s",
    "model_cycle",
    "load_cycle",
    "leg",
    "axial_strain",
    "lateral_strain",
    "volumetric_strain",
    "axial_stress_pa",
    "lateral_stress_pa",
    "deviator_stress_pa",
    "deviator_stress_measured_pa",
    "mean_stress_measured_pa",
    "porosity",
    "coordination",
    "grid_strain_energy_j",
    "platen_speed_m_s",
];

/// Results of one load-unload cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleResult {
    /// Cycle number, from 1.
    pub cycle: usize,
    /// The target: axial strain (strain control: `axial_strain` from the test's start, or
    /// `axial_strain_increment` from the cycle's) or deviator stress (Pa) (stress control).
    pub target: f64,
    /// True for stress control.
    pub stress_controlled: bool,
    /// M_r = (q_peak − q_end)/(ε_peak − ε_end) (Pa).
    pub resilient_modulus: f64,
    /// Tangent at the start of unloading, after the platens' speed ramp (Pa).
    pub unloading_tangent: f64,
    /// Loading secant (q_peak − q_start)/(ε_peak − ε_start) (Pa).
    pub loading_secant: f64,
    /// q at the start of loading, the peak and the end of unloading (Pa).
    pub deviator_start: f64,
    /// q at the peak (at the target strain under strain control) (Pa).
    pub deviator_peak: f64,
    /// q at the end of unloading (Pa).
    pub deviator_end: f64,
    /// ε_a at the start of loading.
    pub strain_start: f64,
    /// ε_a at the peak.
    pub strain_peak: f64,
    /// ε_a at the end of unloading.
    pub strain_end: f64,
    /// Recoverable strain ε_peak − ε_end.
    pub recoverable_strain: f64,
    /// Permanent strain of the cycle ε_end − ε_start.
    pub permanent_strain: f64,
    /// Hysteresis energy ∮ q dε_a over the cycle (J/m³).
    pub hysteresis_energy: f64,
    /// ε_v at the peak.
    pub volumetric_strain_peak: f64,
    /// ε_a at the maximum contraction (largest ε_v) before the peak, when the specimen dilates
    /// after it; `None` when it was still contracting at the peak.
    pub dilation_onset: Option<f64>,
    /// Model cycles of the loading and unloading legs.
    pub model_cycles: [u64; 2],
}

/// The test's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestResult {
    /// Specimen name.
    pub name: String,
    /// The confinement (Pa).
    pub confinement: f64,
    /// The strain rate (1/s).
    pub strain_rate: f64,
    /// Contacts made wet (0 when dry).
    pub wet_contacts: usize,
    /// Cycles of the consolidation to σ_c.
    pub consolidation_cycles: u64,
    /// Height, width, depth and volume at the start of the test (m, m³).
    pub initial_dimensions: [f64; 4],
    /// Porosity (three spheres) at the start of the test.
    pub initial_porosity: f64,
    /// Sampling interval (model cycles).
    pub sample_interval: u64,
    /// The time step at the start (s).
    pub time_step: f64,
    /// Rows of [`SAMPLE_LABELS`] (NaN where the spheres were not measured).
    pub samples: Vec<[f64; 16]>,
    /// Per-cycle results.
    pub cycles: Vec<CycleResult>,
}

impl TestResult {
    /// The column `label` of the samples.
    pub fn column(&self, label: &str) -> Option<Vec<f64>> {
        let k = SAMPLE_LABELS.iter().position(|l| *l == label)?;
        Some(self.samples.iter().map(|r| r[k]).collect())
    }
}

/// Runs the test on a specimen (changed in place) without observing it.
///
/// # Errors
/// As [`triaxial_test_observed`].
pub fn triaxial_test(specimen: &mut Specimen) -> Result<TestResult> {
    triaxial_test_observed(specimen, &mut |_| true)
}

/// Runs the spec's moisture and test on the specimen, calling `observer` at every sample;
/// returning `false` stops with [`Error::Stopped`]. The specimen's model is left where the
/// run ended (also on error), so the caller can save it.
///
/// # Errors
/// The spec's validation errors; [`Error::NotConverged`] when a leg or the consolidation does
/// not end within `test.max_cycles`; dem-core's errors for an unstable run.
pub fn triaxial_test_observed(
    specimen: &mut Specimen,
    observer: &mut (dyn FnMut(&StageProgress) -> bool + Send),
) -> Result<TestResult> {
    triaxial_test_with_snapshots(specimen, observer, &mut |_, _| Ok(()))
}

/// [`triaxial_test_observed`], calling `snapshot(label, model)` at the chosen points of the
/// test: `"start"` (after the consolidation to σ_c, before the first leg), and
/// `"cycle{k}_peak"` / `"cycle{k}_end"` at the end of cycle k's loading and unloading legs
/// (k from 1). The CLI's `--snapshots` writes VTK files of balls (grains and grid) and contact
/// forces there; an error from `snapshot` stops the test with that error.
///
/// # Errors
/// As [`triaxial_test_observed`], and those of `snapshot`.
pub fn triaxial_test_with_snapshots(
    specimen: &mut Specimen,
    observer: &mut (dyn FnMut(&StageProgress) -> bool + Send),
    snapshot: &mut dyn FnMut(&str, &dem_core::Model) -> Result<()>,
) -> Result<TestResult> {
    let spec = specimen.spec.clone();
    spec.validate_test()?;
    let t = &spec.test;
    let walls = specimen.walls.clone();
    let grid = specimen.grid.clone();
    let model = &mut specimen.model;

    // Moisture after genesis (hill memo §1.8; memo line 2488).
    let mut wet = 0;
    if let Some(w) = &spec.moisture {
        if crate::genesis::grain_model_name(&spec) != "hill" {
            return Err(Error::invalid(
                "moisture",
                "a linear material",
                "liquid bridges need the hill contact model (material.contact.model = \"hill\")",
            ));
        }
        wet = model.make_wet(w.suction, w.gap)?;
    }

    // Consolidation to σ_c on every wall (cheap when P_m = σ_c and the specimen is dry).
    servo_all(model, &walls, &spec, t.confinement)?;
    let mut hist = Vec::new();
    let cons = run_step(
        model,
        &walls,
        &spec,
        0,
        "consolidation to the confinement",
        StepGoal::Pressure(t.confinement),
        ("test.max_cycles", t.max_cycles),
        observer,
        &mut hist,
    )?;
    let platens = walls.platens();
    for &w in &platens {
        let name = model.walls()[w].name.clone();
        model.remove_servo(&name);
        model.set_wall_velocity(&name, [0.0; 3], 0.0)?;
    }

    let d0 = walls.dimensions(model);
    let (h0, v0) = (d0.height, d0.volume());
    model.gather_forces();
    let sph0 = measure_spheres(model, &walls)?;
    let dt0 = model.time_step();
    let v_full = 0.5 * t.strain_rate * h0;
    let nominal_strain = t.cycles[0].strain_target().unwrap_or(2e-4);
    let leg_time = nominal_strain / t.strain_rate;
    let ramp_time = t.ramp_fraction * leg_time;
    let interval = ((leg_time / dt0) / t.samples_per_leg as f64)
        .floor()
        .max(1.0) as u64;
    let names = [
        model.walls()[platens[0]].name.clone(),
        model.walls()[platens[1]].name.clone(),
    ];
    let grid_group = grid.as_ref().map(|g| g.group.clone());

    let mut samples: Vec<[f64; 16]> = Vec::new();
    let mut n_samples = 0u64;
    let mut sample = |m: &mut dem_core::Model,
                      cyc: usize,
                      leg: usize,
                      speed: f64,
                      force_measure: bool|
     -> Result<[f64; 16]> {
        let d = walls.dimensions(m);
        let ea = (h0 - d.height) / h0;
        let el = (d0.lateral() - d.lateral()) / d0.lateral();
        let ev = (v0 - d.volume()) / v0;
        let sa = walls.axial_stress(m);
        let sl = walls.lateral_stress(m);
        let (qm, pm, por, coord) = if force_measure || n_samples.is_multiple_of(t.measure_every) {
            m.gather_forces();
            let s = measure_spheres(m, &walls)?;
            (s.deviator_stress, s.mean_stress, s.porosity, s.coordination)
        } else {
            (f64::NAN, f64::NAN, f64::NAN, f64::NAN)
        };
        n_samples += 1;
        let eg = match &grid_group {
            Some(g) => m.strain_energy_within(&[g.as_str()])?,
            None => 0.0,
        };
        Ok([
            m.time(),
            m.cycle_count() as f64,
            cyc as f64,
            leg as f64,
            ea,
            el,
            ev,
            sa,
            sl,
            sa - sl,
            qm,
            pm,
            por,
            coord,
            eg,
            speed,
        ])
    };
    let first = sample(model, 0, 0, 0.0, true)?;
    samples.push(first);
    snapshot("start", model)?;

    let mut cycles = Vec::new();
    for (ci, c) in t.cycles.iter().enumerate() {
        let mut ends = [0usize; 3]; // sample index at start, peak, end
        let mut legs_cycles = [0u64; 2];
        ends[0] = samples.len() - 1;
        // The strain target of a strain-controlled cycle, from the test's start.
        let strain_goal = match (c.axial_strain, c.axial_strain_increment) {
            (Some(e), _) => Some(e),
            (None, Some(d)) => Some((h0 - walls.dimensions(model).height) / h0 + d),
            (None, None) => None,
        };
        for leg in 0..2 {
            let sign = if leg == 0 { 1.0 } else { -1.0 };
            let t_start = model.time();
            let mut err: Option<Error> = None;
            let mut reached = false;
            let mut stopped = false;
            let stage = format!(
                "test cycle {} {}",
                ci + 1,
                if leg == 0 { "loading" } else { "unloading" }
            );
            let start_cycles = model.cycle_count();
            let mut since = 0u64;
            let mut speed = 0.0;
            model.cycle_controlled(t.max_cycles, |m, pr| {
                let d = walls.dimensions(m);
                let ea = (h0 - d.height) / h0;
                let q = walls.axial_stress(m) - walls.lateral_stress(m);
                let done = match (leg, strain_goal, c.deviator_max) {
                    (0, Some(e), _) => ea >= e,
                    (0, None, Some(qmax)) => q >= qmax,
                    (_, Some(_), _) => q <= 0.0,
                    (_, None, _) => q <= c.deviator_min.unwrap_or(0.0),
                };
                let failed = t.max_axial_strain.filter(|&e| leg == 0 && !done && ea >= e);
                if let Some(limit) = failed {
                    err = Some(Error::SpecimenFailed {
                        stage: stage.clone(),
                        axial_strain: ea,
                        limit,
                        deviator: q,
                        target: strain_goal.or(c.deviator_max).unwrap_or(f64::NAN),
                    });
                }
                if done || failed.is_some() {
                    reached = done;
                    for n in &names {
                        if let Err(e) = m.set_wall_velocity(n, [0.0; 3], 0.0) {
                            err = Some(e.into());
                        }
                    }
                    return false;
                }
                // Platen speed for the next cycle.
                let elapsed = m.time() - t_start;
                let ramp = if ramp_time > 0.0 {
                    (elapsed / ramp_time).min(1.0)
                } else {
                    1.0
                };
                speed = sign * v_full * ramp.max(1e-3);
                let r1 = m.set_wall_velocity(&names[0], [0.0, 0.0, speed], 0.0);
                let r2 = m.set_wall_velocity(&names[1], [0.0, 0.0, -speed], 0.0);
                if let Err(e) = r1.and(r2) {
                    err = Some(e.into());
                    return false;
                }
                since += 1;
                if since >= interval {
                    since = 0;
                    match sample(m, ci + 1, leg, speed, false) {
                        Ok(row) => samples.push(row),
                        Err(e) => {
                            err = Some(e);
                            return false;
                        }
                    }
                    if !observer(&StageProgress {
                        stage: stage.clone(),
                        cycles: pr.done,
                        limit: t.max_cycles,
                        mean_stress: walls.mean_stress(m),
                        ratio: f64::NAN,
                        axial_strain: ea,
                    }) {
                        stopped = true;
                        return false;
                    }
                }
                true
            })?;
            if let Some(e) = err {
                return Err(e);
            }
            if stopped {
                return Err(Error::Stopped {
                    stage,
                    cycle: model.cycle_count(),
                });
            }
            legs_cycles[leg] = model.cycle_count() - start_cycles;
            if !reached {
                let d = walls.dimensions(model);
                return Err(Error::NotConverged {
                    stage,
                    cycles: legs_cycles[leg],
                    limit_field: "test.max_cycles".into(),
                    limit: t.max_cycles,
                    detail: format!(
                        "axial strain {:.4e}, deviator stress {:.4e} Pa",
                        (h0 - d.height) / h0,
                        walls.axial_stress(model) - walls.lateral_stress(model)
                    ),
                });
            }
            let row = sample(model, ci + 1, leg, 0.0, true)?;
            samples.push(row);
            ends[leg + 1] = samples.len() - 1;
            let point = if leg == 0 { "peak" } else { "end" };
            snapshot(&format!("cycle{}_{point}", ci + 1), model)?;
        }
        cycles.push(cycle_result(
            ci + 1,
            c,
            &samples,
            ends,
            legs_cycles,
            ramp_time,
        ));
    }
    Ok(TestResult {
        name: spec.name.clone(),
        confinement: t.confinement,
        strain_rate: t.strain_rate,
        wet_contacts: wet,
        consolidation_cycles: cons.cycles,
        initial_dimensions: [h0, d0.width, d0.depth, v0],
        initial_porosity: sph0.porosity,
        sample_interval: interval,
        time_step: dt0,
        samples,
        cycles,
    })
}

const TIME: usize = 0;
const EA: usize = 4;
const EV: usize = 6;
const Q: usize = 9;

fn cycle_result(
    k: usize,
    c: &crate::spec::CycleSpec,
    s: &[[f64; 16]],
    ends: [usize; 3],
    legs: [u64; 2],
    ramp_time: f64,
) -> CycleResult {
    let (a, p, e) = (&s[ends[0]], &s[ends[1]], &s[ends[2]]);
    let mr = (p[Q] - e[Q]) / (p[EA] - e[EA]);
    // Initial unloading tangent: least squares over the unloading samples within the first
    // 20 % of the q drop, counted from the end of the platens' speed ramp (inside the ramp the
    // platens barely move while the specimen relaxes, which says nothing about its stiffness;
    // for a 0.02 % cycle the ramp is a large part of the leg).
    let drop = p[Q] - e[Q];
    let unloading = &s[ends[1]..=ends[2]];
    let after_ramp = unloading
        .iter()
        .position(|r| r[TIME] - p[TIME] >= ramp_time)
        .unwrap_or(0);
    let q0 = unloading[after_ramp][Q];
    let pts: Vec<(f64, f64)> = unloading[after_ramp..]
        .iter()
        .filter(|r| q0 - r[Q] <= 0.2 * drop)
        .map(|r| (r[EA], r[Q]))
        .collect();
    let tangent = slope(&pts).unwrap_or(mr);
    // ∮ q dε: the trapezoid rule over the loading leg minus over the unloading leg.
    let mut hyst = 0.0;
    for w in s[ends[0]..=ends[2]].windows(2) {
        hyst += 0.5 * (w[0][Q] + w[1][Q]) * (w[1][EA] - w[0][EA]);
    }
    // Dilation onset: the largest ε_v up to the peak, if ε_v is lower at the peak.
    let (mut best, mut at) = (f64::NEG_INFINITY, 0.0);
    for r in &s[..=ends[1]] {
        if r[EV] > best {
            best = r[EV];
            at = r[EA];
        }
    }
    let onset = (p[EV] < best - 1e-12 * best.abs().max(1e-12)).then_some(at);
    CycleResult {
        cycle: k,
        target: c.strain_target().or(c.deviator_max).unwrap_or(0.0),
        stress_controlled: c.strain_target().is_none(),
        resilient_modulus: mr,
        unloading_tangent: tangent,
        loading_secant: (p[Q] - a[Q]) / (p[EA] - a[EA]),
        deviator_start: a[Q],
        deviator_peak: p[Q],
        deviator_end: e[Q],
        strain_start: a[EA],
        strain_peak: p[EA],
        strain_end: e[EA],
        recoverable_strain: p[EA] - e[EA],
        permanent_strain: e[EA] - a[EA],
        hysteresis_energy: hyst,
        volumetric_strain_peak: p[EV],
        dilation_onset: onset,
        model_cycles: legs,
    }
}

fn slope(pts: &[(f64, f64)]) -> Option<f64> {
    if pts.len() < 3 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}
