//! Material genesis by boundary contraction with an embedded grid (memo §2.4, lines 2363-2382):
//!
//! 1. (grid) create the grid set undeformed in the vessel and fix its balls;
//! 2. a cloud of grains at porosity n_c, fully inside the vessel and outside the grids'
//!    exclusion regions, grain-grain overlaps allowed (as PFC's cloud);
//! 3. μ = 0, cycle until the mean stress is near zero (the contact-based mean stress of the
//!    whole vessel ≤ ε_p P_m) or static equilibrium (unbalanced-force ratio ≤ ε_lim), the
//!    grains calmed (velocities zeroed) every `packing.calm_interval` cycles as PFC's cloud
//!    relaxation does;
//! 4. μ = μ_CA on existing and new grain-grain contacts, every wall servoed to P_m (speed capped
//!    at v_lim) until every wall pressure is within ε_p P_m **and** the ratio ≤ ε_lim;
//! 5. (grid) free the grid, step 4 again;
//! 6. finalization: μ on existing and future grain-grain contacts.
//!
//! Steps 3-5 stop with [`Error::NotConverged`] after n_lim cycles, the model kept in
//! [`Error`]-free form by [`genesis_observed`]'s caller (the error says what was reached).

use dem_core::contact_model::{HillProps, LinearProps, ModelProps};
use dem_core::rng::Rng;
use dem_core::{BallSpec, ClumpSpec, Model, Servo, SimParams, TimeStep};
use geogrid::{GridHandle, InsertOptions};
use nalgebra::{Quaternion, UnitQuaternion};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::shape::GrainTemplates;
use crate::spec::{GrainContact, SpecimenSpec};
use crate::vessel::{SphereAverage, VesselWalls, measure_spheres, vessel_centre};

/// The group of the grains.
pub const GRAIN_GROUP: &str = "grain";
/// The group of the grid balls.
pub const GRID_GROUP: &str = "grid";
/// The group of the vessel walls.
pub const WALL_GROUP: &str = "wall";

/// The densest packing of equal spheres, 1 − π/(3√2): a cloud whose solid fraction 1 − n_c
/// exceeds it cannot relax to zero stress in the vessel.
pub const DENSEST_SOLID_FRACTION: f64 = 0.740_480_489_693_061;

/// The overlap guard (dem-core's `max_overlap_ratio`, a fraction of the smaller radius) of a
/// specimen with a grid, after the cloud has relaxed.
pub const GRID_OVERLAP_RATIO: f64 = 5.0;

/// How far a stage has got, for progress bars and Ctrl-C.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageProgress {
    /// The stage (`"genesis step 3 (relax, μ = 0)"`, `"test cycle 1 loading"`, …).
    pub stage: String,
    /// Cycles done in the stage.
    pub cycles: u64,
    /// The stage's cycle limit.
    pub limit: u64,
    /// Wall-based mean stress (Pa), compression positive.
    pub mean_stress: f64,
    /// The unbalanced-force ratio at the last check.
    pub ratio: f64,
    /// Axial strain (tests), 0 in genesis.
    pub axial_strain: f64,
}

/// One packing step's record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Step number of the memo's procedure (3, 4, 5).
    pub step: u8,
    /// What it does.
    pub name: String,
    /// Cycles it took.
    pub cycles: u64,
    /// Wall-based mean stress at its end (Pa).
    pub mean_stress: f64,
    /// Unbalanced-force ratio at its end.
    pub ratio: f64,
}

/// The state of a specimen at the end of genesis (what the memo reports, lines 2440-2470).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenesisReport {
    /// Number of grains.
    pub grains: usize,
    /// n_c used: 1 − grain volume / initial vessel volume.
    pub cloud_porosity: f64,
    /// The same relative to the vessel volume outside the grids' exclusion regions.
    pub cloud_porosity_outside_exclusion: f64,
    /// Porosity, mean of the three measurement spheres (grid balls count as solid).
    pub porosity: f64,
    /// The three spheres: porosities, radius, centres, measured stresses.
    pub spheres: SphereAverage,
    /// Porosity of the whole vessel: 1 − (grain volume) / (vessel volume) (grid balls not
    /// counted; grains overlapping the walls counted whole).
    pub porosity_vessel: f64,
    /// Active grain-grain contacts.
    pub grain_grain_contacts: usize,
    /// Active grain-wall contacts.
    pub grain_wall_contacts: usize,
    /// Active grid-grain contacts.
    pub grid_grain_contacts: usize,
    /// Mechanical coordination of the grains: 2 × grain-grain contacts / grains (with clumps,
    /// pebble-pebble contacts: two clumps touching at two pebbles count twice).
    pub coordination: f64,
    /// Grid balls (0 without a grid).
    pub grid_balls: usize,
    /// Intact grid bonds.
    pub grid_bonds_intact: usize,
    /// E_g, strain energy in the grid set (J).
    pub grid_strain_energy: f64,
    /// Wall-based mean stress (Pa), compression positive.
    pub mean_stress_walls: f64,
    /// Measurement-based mean stress (Pa), the three spheres' mean, compression positive.
    pub mean_stress_measured: f64,
    /// Each wall's stress (Pa) with its name.
    pub wall_stresses: Vec<(String, f64)>,
    /// Unbalanced-force ratio at the end.
    pub ratio: f64,
    /// The vessel's dimensions at the end (m): width, depth, height.
    pub dimensions: [f64; 3],
    /// The packing steps.
    pub steps: Vec<StepRecord>,
    /// Total cycles.
    pub cycles: u64,
    /// The time step at the end (s).
    pub time_step: f64,
    /// The memo's Figure 21: rows of (cycle, wall-based, measurement-based mean stress (Pa)).
    pub mean_stress_history: Vec<[f64; 3]>,
}

/// A specimen: its spec, the model at the end of genesis (or later), the grid and the vessel.
#[derive(Clone)]
pub struct Specimen {
    /// What it was made from.
    pub spec: SpecimenSpec,
    /// The model.
    pub model: Model,
    /// The grid set, if any.
    pub grid: Option<GridHandle>,
    /// The vessel's walls.
    pub walls: VesselWalls,
    /// What genesis reported.
    pub report: GenesisReport,
}

impl std::fmt::Debug for Specimen {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Specimen")
            .field("name", &self.spec.name)
            .field("grains", &self.report.grains)
            .field("porosity", &self.report.porosity)
            .finish()
    }
}

/// Options of a run that do not change its results.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct RunOptions {
    /// Threads of the engine (`None`: all cores). Results are bitwise identical for any choice.
    pub threads: Option<usize>,
}

/// Runs genesis (see the module docs) without observing it.
///
/// # Errors
/// As [`genesis_observed`].
pub fn genesis(spec: &SpecimenSpec, options: &RunOptions) -> Result<Specimen> {
    genesis_observed(spec, options, &mut |_| true).map_err(|(e, _)| e)
}

/// Runs genesis, calling `observer` at every convergence check (every
/// `packing.check_interval` cycles); returning `false` stops with [`Error::Stopped`].
///
/// # Errors
/// The spec's validation errors (naming the field); a grid that does not fit the vessel
/// (`grid`); [`Error::NotConverged`] when a step does not converge in `packing.max_cycles`;
/// dem-core's errors for an unstable run. With the error comes the model as it was when the
/// error arose (`None` when the failure came before the model was made), so nothing reached is
/// lost.
pub fn genesis_observed(
    spec: &SpecimenSpec,
    options: &RunOptions,
    observer: &mut (dyn FnMut(&StageProgress) -> bool + Send),
) -> std::result::Result<Specimen, (Error, Option<Box<Model>>)> {
    let mut model = None;
    match genesis_inner(spec, options, observer, &mut model) {
        Ok(s) => Ok(s),
        Err(e) => Err((e, model.map(Box::new))),
    }
}

fn grain_props(spec: &SpecimenSpec, friction: f64) -> ModelProps {
    match &spec.material.contact {
        GrainContact::Hill {
            young_modulus,
            poisson_ratio,
            damping_constant,
        } => ModelProps::Hill(
            HillProps::new(*young_modulus, *poisson_ratio)
                .friction(friction)
                .damping_constant(*damping_constant),
        ),
        GrainContact::Linear {
            effective_modulus,
            stiffness_ratio,
        } => ModelProps::Linear(
            LinearProps::new(*effective_modulus, *stiffness_ratio).friction(friction),
        ),
    }
}

/// The dem-core model name of the grain-grain contacts.
pub fn grain_model_name(spec: &SpecimenSpec) -> &'static str {
    match spec.material.contact {
        GrainContact::Hill { .. } => "hill",
        GrainContact::Linear { .. } => "linear",
    }
}

/// Sets the grain-grain friction on existing contacts and in the assignment table.
pub(crate) fn set_grain_friction(model: &mut Model, spec: &SpecimenSpec, mu: f64) -> Result<()> {
    model.set_contact_model(GRAIN_GROUP, GRAIN_GROUP, grain_props(spec, mu))?;
    model.set_contact_property(
        grain_model_name(spec),
        Some((GRAIN_GROUP, GRAIN_GROUP)),
        "friction",
        mu,
    )?;
    Ok(())
}

fn genesis_inner(
    spec: &SpecimenSpec,
    options: &RunOptions,
    observer: &mut (dyn FnMut(&StageProgress) -> bool + Send),
    slot: &mut Option<Model>,
) -> Result<Specimen> {
    spec.validate_genesis()?;
    let p = &spec.packing;
    let gradation = spec.material.gradation.resolve()?;
    let params = SimParams {
        local_damping: spec.material.local_damping,
        time_step: TimeStep::AUTO,
        timestep_interval: p.timestep_interval,
        // The cloud has large grain-grain overlaps by design (memo line 2370), and its
        // relaxation pushes grains into the fixed grid: no overlap guard until step 3 is done.
        max_overlap_ratio: 1e3,
        kinetic_energy_growth_limit: 1e12,
        ..SimParams::default()
    };
    let mut model = Model::new(params.clone())?;
    model.set_threads(options.threads)?;
    let walls = VesselWalls::add(&mut model, &spec.vessel)?;
    let e_v = spec.vessel.effective_modulus();
    model.set_contact_model(GRAIN_GROUP, GRAIN_GROUP, grain_props(spec, 0.0))?;
    // Frictionless vessel walls (memo line 2363): linear with the vessel's E*.
    model.set_contact_model(
        GRAIN_GROUP,
        WALL_GROUP,
        ModelProps::Linear(LinearProps::new(e_v, 1.0)),
    )?;

    // Step 1: the grid, fixed.
    let grid = match &spec.grid {
        None => None,
        Some(g) => {
            let gs = g.resolve()?;
            let geometry = geogrid::build(&gs)?;
            check_grid_fits(&geometry, spec)?;
            let opts = InsertOptions {
                group: GRID_GROUP.into(),
                grain_groups: vec![GRAIN_GROUP.into()],
                wall_groups: vec![WALL_GROUP.into()],
                vessel_effective_modulus: e_v,
                fixed: true,
            };
            Some(geogrid::insert(&mut model, &geometry, &gs, &opts)?)
        }
    };

    // Step 2: the cloud.
    let v_vessel = spec.vessel.volume();
    let excl_volume = exclusion_volume(grid.as_ref(), spec);
    let solid = (1.0 - p.cloud_porosity) * v_vessel;
    if p.grain_count.is_none() && 1.0 - p.cloud_porosity > DENSEST_SOLID_FRACTION {
        return Err(Error::invalid(
            "packing.cloud_porosity",
            p.cloud_porosity,
            format!(
                "the grains cannot fit the vessel: the solid fraction 1 − n_c must be <= {DENSEST_SOLID_FRACTION:.4} (the densest sphere packing), so n_c >= {:.4}",
                1.0 - DENSEST_SOLID_FRACTION
            ),
        ));
    }
    let mut rng = Rng::new(p.seed);
    let diameters = match p.grain_count {
        Some(n) => gradation.sample_count(n, &mut rng)?,
        None => gradation.sample_volume(solid, &mut rng, p.max_grains)?,
    };
    let grain_volume: f64 = diameters
        .iter()
        .map(|&d| crate::gradation::sphere_volume(d))
        .sum();
    if grain_volume / v_vessel > DENSEST_SOLID_FRACTION {
        return Err(Error::invalid(
            "packing.grain_count",
            diameters.len(),
            format!(
                "the grains cannot fit the vessel: their volume is {:.3} of it, above the densest sphere packing ({DENSEST_SOLID_FRACTION:.4})",
                grain_volume / v_vessel
            ),
        ));
    }
    let grid_balls: Vec<([f64; 3], f64)> = match &grid {
        None => Vec::new(),
        Some(g) => {
            let b = model.balls();
            g.ball_ids
                .iter()
                .map(|&id| {
                    let i = model.index_of(id).expect("just inserted");
                    ([b.pos[i].x, b.pos[i].y, b.pos[i].z], b.radius[i])
                })
                .collect()
        }
    };
    let shape = spec.material.shape.templates(&gradation.bins()?)?;
    let grains = place_cloud(
        &diameters,
        spec,
        grid.as_ref(),
        &grid_balls,
        shape.as_ref(),
        &mut rng,
    )?;
    match grains {
        Cloud::Balls(b) => {
            model.add_balls(&b)?;
        }
        Cloud::Clumps(c) => {
            model.add_clumps(&c)?;
        }
    }
    *model.rng() = rng;
    *slot = Some(model);
    let model = slot.as_mut().expect("set above");

    let mut steps = Vec::new();
    let mut history = Vec::new();
    // Step 3: relax with μ = 0, walls fixed.
    let rec = run_step(
        model,
        &walls,
        spec,
        3,
        "relax the cloud, μ = 0",
        StepGoal::Relax,
        (PACKING_LIMIT, p.max_cycles),
        observer,
        &mut history,
    )?;
    steps.push(rec);
    // The overlap guard once the cloud's overlaps are gone: dem-core's default without a grid;
    // with one, GRID_OVERLAP_RATIO, since the memo's grid-grain contacts are soft (E*_gg = 500
    // MPa on grid balls of ~1 mm: the 250 N the memo reports on the middle grid, line 2475, is
    // an overlap of ~1.3 mm on a 1.06 mm rib ball, and the servo pressing the grains onto the
    // fixed grid at 1 MPa gives overlaps of 2.5 mm and more).
    model.set_params(SimParams {
        max_overlap_ratio: if grid.is_some() {
            GRID_OVERLAP_RATIO
        } else {
            SimParams::default().max_overlap_ratio
        },
        kinetic_energy_growth_limit: SimParams::default().kinetic_energy_growth_limit,
        ..params.clone()
    })?;
    // Step 4: μ_CA, servo to P_m.
    set_grain_friction(model, spec, p.packing_friction)?;
    servo_all(model, &walls, spec, p.material_pressure)?;
    let name4 = if grid.is_some() {
        "servo to P_m, μ = μ_CA, grid fixed"
    } else {
        "servo to P_m, μ = μ_CA"
    };
    steps.push(run_step(
        model,
        &walls,
        spec,
        4,
        name4,
        StepGoal::Pressure(p.material_pressure),
        (PACKING_LIMIT, p.max_cycles),
        observer,
        &mut history,
    )?);
    // Step 5: free the grid, step 4 again.
    if let Some(g) = &grid {
        g.free(model)?;
        steps.push(run_step(
            model,
            &walls,
            spec,
            5,
            "grid freed, servo to P_m again",
            StepGoal::Pressure(p.material_pressure),
            (PACKING_LIMIT, p.max_cycles),
            observer,
            &mut history,
        )?);
    }
    // Step 6: finalization: μ on existing and future contacts; walls stop.
    set_grain_friction(model, spec, spec.material.friction)?;
    for &w in &walls.all() {
        let name = model.walls()[w].name.clone();
        model.remove_servo(&name);
        model.set_wall_velocity(&name, [0.0; 3], 0.0)?;
    }
    let report = report(
        model,
        &walls,
        grid.as_ref(),
        spec,
        steps,
        history,
        grain_volume,
        excl_volume,
    )?;
    let model = slot.take().expect("set above");
    Ok(Specimen {
        spec: spec.clone(),
        model,
        grid,
        walls,
        report,
    })
}

/// A grid set must lie inside the vessel (its balls wholly inside).
fn check_grid_fits(geometry: &geogrid::GridSetGeometry, spec: &SpecimenSpec) -> Result<()> {
    use crate::spec::Vessel;
    for b in &geometry.balls {
        let [x, y, z] = b.position;
        let r = b.radius;
        let inside = match &spec.vessel {
            Vessel::Cuboid { size, .. } => {
                x.abs() + r <= size[0] / 2.0
                    && y.abs() + r <= size[1] / 2.0
                    && z.abs() + r <= size[2] / 2.0
            }
            Vessel::Cylinder {
                diameter, height, ..
            } => (x * x + y * y).sqrt() + r <= diameter / 2.0 && z.abs() + r <= height / 2.0,
        };
        if !inside {
            return Err(Error::invalid(
                "grid",
                format!("a grid ball of radius {r} m at ({x}, {y}, {z}) m"),
                "the grid set must fit inside the vessel (centred at the origin): move grid.origin or enlarge the vessel",
            ));
        }
    }
    Ok(())
}

/// Volume of the exclusion regions inside the vessel (m³), for the reported n_c.
fn exclusion_volume(grid: Option<&GridHandle>, spec: &SpecimenSpec) -> f64 {
    use crate::spec::Vessel;
    let Some(g) = grid else { return 0.0 };
    let section = match &spec.vessel {
        Vessel::Cuboid { size, .. } => size[0] * size[1],
        Vessel::Cylinder { diameter, .. } => std::f64::consts::PI * 0.25 * diameter * diameter,
    };
    g.exclusion_regions()
        .iter()
        .map(|r| {
            let area = match r.lateral {
                None => section,
                Some(b) => ((b.x[1] - b.x[0]) * (b.y[1] - b.y[0])).min(section),
            };
            area * (r.z[1] - r.z[0])
        })
        .sum()
}

/// The grains of a cloud: balls, or clumps.
enum Cloud {
    Balls(Vec<BallSpec>),
    Clumps(Vec<ClumpSpec>),
}

/// Places the grains at uniformly random positions wholly inside the vessel, clear of the
/// exclusion regions and of every grid ball (the join balls of the outer half ribs protrude a
/// little beyond the exclusion regions; memo line 2370: "no grain-vessel or grain-grid
/// overlaps"), overlaps between grains allowed, largest first. A clump (`shape`) is placed by
/// its bounding sphere about its centre of mass, with a uniformly random orientation drawn
/// after its position (see [`crate::shape`]).
fn place_cloud(
    diameters: &[f64],
    spec: &SpecimenSpec,
    grid: Option<&GridHandle>,
    grid_balls: &[([f64; 3], f64)],
    shapes: Option<&GrainTemplates>,
    rng: &mut Rng,
) -> Result<Cloud> {
    use crate::spec::Vessel;
    const TRIES: usize = 100_000;
    let mut out = Vec::with_capacity(diameters.len());
    let mut clumps = Vec::new();
    for &d in diameters {
        let shape = shapes.map(|s| s.for_diameter(d));
        let r = match shape {
            None => d / 2.0,
            Some(t) => t.bound * d,
        };
        let mut placed = None;
        for _ in 0..TRIES {
            let c = match &spec.vessel {
                Vessel::Cuboid { size, .. } => [
                    rng.uniform(-size[0] / 2.0 + r, size[0] / 2.0 - r),
                    rng.uniform(-size[1] / 2.0 + r, size[1] / 2.0 - r),
                    rng.uniform(-size[2] / 2.0 + r, size[2] / 2.0 - r),
                ],
                Vessel::Cylinder {
                    diameter, height, ..
                } => {
                    let rr = diameter / 2.0 - r;
                    let (x, y) = loop {
                        let x = rng.uniform(-rr, rr);
                        let y = rng.uniform(-rr, rr);
                        if x * x + y * y <= rr * rr {
                            break (x, y);
                        }
                    };
                    [x, y, rng.uniform(-height / 2.0 + r, height / 2.0 - r)]
                }
            };
            let clear = grid.is_none_or(|g| !g.overlaps_exclusion(c, r))
                && grid_balls.iter().all(|(p, rb)| {
                    let d2 = (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2) + (p[2] - c[2]).powi(2);
                    d2 >= (r + rb) * (r + rb)
                });
            if clear {
                placed = Some(c);
                break;
            }
        }
        let Some(c) = placed else {
            return Err(Error::invalid(
                "grid",
                format!("no place for a grain of diameter {d} m in {TRIES} tries"),
                "the exclusion regions leave no room for the grains: use fewer or thinner grids, or a larger vessel",
            ));
        };
        match shape {
            None => out.push(BallSpec::new(c, r, spec.material.density).group(GRAIN_GROUP)),
            Some(t) => {
                let template = t.at(d)?;
                let q = rng.rotation();
                // The template's origin such that its centre of mass lands at `c`.
                let rot = UnitQuaternion::new_normalize(Quaternion::new(q[0], q[1], q[2], q[3]));
                let x = rot.transform_vector(&template.mass_properties().centroid);
                let mut s = ClumpSpec::new(
                    template,
                    spec.material.density,
                    [c[0] - x.x, c[1] - x.y, c[2] - x.z],
                )
                .group(GRAIN_GROUP);
                s.orientation = q;
                clumps.push(s);
            }
        }
    }
    Ok(match shapes {
        None => Cloud::Balls(out),
        Some(_) => Cloud::Clumps(clumps),
    })
}

/// The key path of the packing steps' cycle limit.
const PACKING_LIMIT: &str = "packing.max_cycles";

/// Servos every wall of the vessel to `target` (Pa) with the packing's gain and v_lim.
pub(crate) fn servo_all(
    model: &mut Model,
    walls: &VesselWalls,
    spec: &SpecimenSpec,
    target: f64,
) -> Result<()> {
    for &w in &walls.all() {
        let name = model.walls()[w].name.clone();
        model.set_servo(Servo {
            gain: spec.packing.servo_gain,
            max_velocity: spec.packing.max_wall_velocity,
            ..Servo::new(&name, target)
        })?;
    }
    Ok(())
}

#[derive(Debug, Clone, Copy)]
pub(crate) enum StepGoal {
    /// Mean stress near zero or static equilibrium.
    Relax,
    /// Every wall within ε_p of the target and static equilibrium.
    Pressure(f64),
}

/// The whole vessel's contact-based mean stress (Pa), compression positive: the Love-Weber
/// sum over every ball-ball contact (a measurement sphere enclosing the vessel, rescaled from
/// its volume to the vessel's).
pub fn contact_mean_stress(model: &Model, walls: &VesselWalls) -> Result<f64> {
    let d = walls.dimensions(model);
    let c = vessel_centre(model, walls);
    let r = 0.5 * (d.width * d.width + d.depth * d.depth + d.height * d.height).sqrt() * 1.01;
    let m = model.measure(c, r)?;
    let vs = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
    Ok(-(m.stress[0][0] + m.stress[1][1] + m.stress[2][2]) / 3.0 * vs / d.volume())
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn run_step(
    model: &mut Model,
    walls: &VesselWalls,
    spec: &SpecimenSpec,
    step: u8,
    name: &str,
    goal: StepGoal,
    limit: (&str, u64),
    observer: &mut (dyn FnMut(&StageProgress) -> bool + Send),
    history: &mut Vec<[f64; 3]>,
) -> Result<StepRecord> {
    let p = &spec.packing;
    let (limit_field, max_cycles) = limit;
    // Step 0 is the test's consolidation to the confinement (same goal as step 4).
    let stage = if step == 0 {
        format!("test: {name}")
    } else {
        format!("genesis step {step} ({name})")
    };
    let start = model.cycle_count();
    let mut outcome: Result<Option<(f64, f64)>> = Ok(None);
    let mut stopped = false;
    let ids = walls.all();
    let mut last = (0.0, 0.0);
    let calm = match goal {
        StepGoal::Relax => p.calm_interval,
        StepGoal::Pressure(_) => 0,
    };
    model.cycle_controlled(max_cycles, |m, pr| {
        if calm > 0 && pr.done.is_multiple_of(calm) {
            m.calm();
        }
        if !pr.done.is_multiple_of(p.check_interval) {
            return true;
        }
        m.gather_forces();
        let ratio = m.unbalanced_ratio();
        let sigma_w = walls.mean_stress(m);
        let sigma_c = match contact_mean_stress(m, walls) {
            Ok(s) => s,
            Err(e) => {
                outcome = Err(e);
                return false;
            }
        };
        history.push([m.cycle_count() as f64, sigma_w, sigma_c]);
        last = (sigma_w, ratio);
        let done = match goal {
            StepGoal::Relax => {
                sigma_c.abs() <= p.pressure_tolerance * p.material_pressure
                    || (ratio > 0.0 && ratio <= p.equilibrium_ratio)
            }
            StepGoal::Pressure(target) => {
                ratio <= p.equilibrium_ratio
                    && ratio > 0.0
                    && ids.iter().all(|&w| {
                        (m.wall_stress(w) - target).abs() <= p.pressure_tolerance * target
                    })
            }
        };
        let go = observer(&StageProgress {
            stage: stage.clone(),
            cycles: pr.done,
            limit: max_cycles,
            mean_stress: sigma_w,
            ratio,
            axial_strain: 0.0,
        });
        if !go {
            stopped = true;
            return false;
        }
        if done {
            outcome = Ok(Some((sigma_w, ratio)));
            return false;
        }
        true
    })?;
    let cycles = model.cycle_count() - start;
    if stopped {
        return Err(Error::Stopped {
            stage,
            cycle: model.cycle_count(),
        });
    }
    match outcome? {
        Some((sigma, ratio)) => Ok(StepRecord {
            step,
            name: name.to_string(),
            cycles,
            mean_stress: sigma,
            ratio,
        }),
        None => Err(Error::NotConverged {
            stage,
            cycles,
            limit_field: limit_field.into(),
            limit: max_cycles,
            detail: format!(
                "wall stresses {:?} Pa, unbalanced ratio {:.3e} (ε_lim {})",
                walls
                    .wall_stresses(model)
                    .iter()
                    .map(|s| format!("{s:.4e}"))
                    .collect::<Vec<_>>(),
                last.1,
                p.equilibrium_ratio
            ),
        }),
    }
}

/// Contact counts by kind: (grain-grain, grain-wall, grid-grain), active contacts only.
pub fn contact_counts(model: &Model) -> (usize, usize, usize) {
    let groups = model.groups();
    let gi = |n: &str| groups.iter().position(|g| g == n).map(|k| k as u16);
    let (grain, grid) = (gi(GRAIN_GROUP), gi(GRID_GROUP));
    let bg = model.ball_groups();
    let t = model.contact_table();
    let id_group = |id: u64| model.index_of(id).ok().map(|i| bg[i]);
    let (mut gg, mut gw, mut gridg) = (0, 0, 0);
    for k in 0..t.model.len() {
        if !t.active[k] || t.bonded[k] {
            continue;
        }
        let g1 = id_group(t.ball1[k]);
        match t.ball2[k] {
            None => {
                if g1 == grain {
                    gw += 1;
                }
            }
            Some(b2) => {
                let g2 = id_group(b2);
                if g1 == grain && g2 == grain {
                    gg += 1;
                } else if (g1 == grain && g2 == grid) || (g1 == grid && g2 == grain) {
                    gridg += 1;
                }
            }
        }
    }
    (gg, gw, gridg)
}

/// The number of grains: balls of the grain group that are not pebbles, and clumps whose
/// pebbles are in it (a clump counts once).
pub fn grain_count(model: &Model) -> Result<usize> {
    let mut clumps = std::collections::BTreeSet::new();
    let mut balls = 0;
    for id in model.group_ids(GRAIN_GROUP)? {
        match model.clump_of_ball(id)? {
            None => balls += 1,
            Some(c) => {
                clumps.insert(c);
            }
        }
    }
    Ok(balls + clumps.len())
}

#[allow(clippy::too_many_arguments)]
fn report(
    model: &mut Model,
    walls: &VesselWalls,
    grid: Option<&GridHandle>,
    spec: &SpecimenSpec,
    steps: Vec<StepRecord>,
    history: Vec<[f64; 3]>,
    grain_volume: f64,
    excl_volume: f64,
) -> Result<GenesisReport> {
    model.gather_forces();
    let spheres = measure_spheres(model, walls)?;
    let d = walls.dimensions(model);
    let (gg, gw, gridg) = contact_counts(model);
    let grains = grain_count(model)?;
    let v0 = spec.vessel.volume();
    let (grid_balls, grid_bonds_intact, grid_strain_energy) = match grid {
        Some(g) => (
            g.ball_count(),
            g.intact_bonds(model)?,
            g.strain_energy(model)?,
        ),
        None => (0, 0, 0.0),
    };
    let names = walls.names(model);
    let stresses = walls.wall_stresses(model);
    Ok(GenesisReport {
        grains,
        cloud_porosity: 1.0 - grain_volume / v0,
        cloud_porosity_outside_exclusion: 1.0 - grain_volume / (v0 - excl_volume),
        porosity: spheres.porosity,
        spheres,
        porosity_vessel: 1.0 - grain_volume / d.volume(),
        grain_grain_contacts: gg,
        grain_wall_contacts: gw,
        grid_grain_contacts: gridg,
        coordination: if grains > 0 {
            2.0 * gg as f64 / grains as f64
        } else {
            0.0
        },
        grid_balls,
        grid_bonds_intact,
        grid_strain_energy,
        mean_stress_walls: walls.mean_stress(model),
        mean_stress_measured: spheres.mean_stress,
        wall_stresses: names.into_iter().zip(stresses).collect(),
        ratio: model.unbalanced_ratio(),
        dimensions: [d.width, d.depth, d.height],
        cycles: steps.iter().map(|s| s.cycles).sum(),
        steps,
        time_step: model.time_step(),
        mean_stress_history: history,
    })
}
