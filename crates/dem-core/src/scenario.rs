//! Scenarios: a whole run described in TOML (bodies from generators or a file, clumps, walls,
//! vessels, contact models, servos, histories, stages of cycles with stop criteria, outputs),
//! built from the same serde structs the Rust API takes. Unknown keys are errors that name the
//! key.
//!
//! ```toml
//! [simulation]
//! gravity = [0.0, 0.0, -9.81]
//!
//! [[vessels]]
//! type = "cuboid"
//! lo = [0.0, 0.0, 0.0]
//! hi = [0.05, 0.05, 0.05]
//!
//! [[lattices]]
//! origin = [0.015, 0.015, 0.015]
//! counts = [3, 3, 3]
//! spacing = 0.01
//! radius = 0.005
//! density = 2650.0
//! group = "grain"
//!
//! [[contact_models]]
//! between = ["grain", "grain"]
//! model = "hill"
//! young_modulus = 29e9
//! poisson_ratio = 0.15
//! friction = 0.4
//!
//! [[contact_models]]
//! between = ["grain", "wall"]
//! model = "linear"
//! effective_modulus = 29e6
//! friction = 0.4
//!
//! [[stages]]
//! name = "settle"
//! cycles = 40000
//! stop_when = { kinetic_energy_below = 1e-12 }
//! ```
//!
//! Clumps (rigid grains of overlapping pebbles) come from named templates, placed one by one or
//! as a random cloud (every key: [`crate::clump::spec`]; a whole run: `scenarios/clumps.toml`):
//!
//! ```toml
//! [[clump_templates]]
//! name = "pair"
//! pebbles = [[-0.6, 0.0, 0.0, 1.0], [0.6, 0.0, 0.0, 1.0]]   # x, y, z, r
//! diameter = 8e-3                                         # volume-equivalent (m)
//!
//! [[clump_templates]]
//! name = "stone"
//! mesh = "stone.stl"      # or a closed surface filled with pebbles (relative: to this file)
//! max_pebbles = 12        # fill options: resolution, coverage, max_pebbles, min_radius
//! diameter = 10e-3
//!
//! [[clumps]]
//! template = "pair"
//! origin = [0.025, 0.025, 0.04]
//! orientation = [0.924, 0.0, 0.383, 0.0]                  # w, x, y, z
//! density = 2650.0
//! group = "grain"
//!
//! [[clump_clouds]]
//! template = "pair"
//! count = 20
//! lo = [0.0, 0.0, 0.0]
//! hi = [0.05, 0.05, 0.03]
//! density = 2650.0
//! group = "grain"
//! ```

use crate::body::{BallSpec, Fixity};
use crate::clump::spec::{ClumpCloud, ClumpPlacement, ClumpTemplateSpec};
use crate::contact_model::Assignment;
use crate::error::{Error, Result};
use crate::generate::RandomCloud;
use crate::history::HistoryItem;
use crate::mesh::{MeshMotion, MeshWallSpec};
use crate::model::{Model, Progress};
use crate::params::SimParams;
use crate::servo::{MeshServo, Servo};
use crate::wall::Wall;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A whole run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Start from a checkpoint (a `pavegrid run` stage file, a `pavegrid genesis`
    /// `specimen.h5`, …) instead of an empty model; what the scenario lists is added to it.
    #[serde(default)]
    pub start: Option<Start>,
    /// Simulation parameters (left out with `[start]`: the checkpoint's apply; a stage's
    /// `simulation` replaces them).
    #[serde(default)]
    pub simulation: SimParams,
    /// Balls given one by one.
    #[serde(default)]
    pub balls: Vec<BallSpec>,
    /// Simple-cubic lattices of balls.
    #[serde(default)]
    pub lattices: Vec<Lattice>,
    /// Random non-overlapping clouds of balls.
    #[serde(default)]
    pub clouds: Vec<RandomCloud>,
    /// CSV files of balls (columns `x,y,z,radius` then optional `density,group`; a header row is
    /// allowed; relative paths are relative to the scenario file).
    #[serde(default)]
    pub ball_files: Vec<BallFile>,
    /// Clump templates, referenced by name from `clumps` and `clump_clouds` (see
    /// [`crate::clump::spec`]).
    #[serde(default)]
    pub clump_templates: Vec<ClumpTemplateSpec>,
    /// Clumps given one by one.
    #[serde(default)]
    pub clumps: Vec<ClumpPlacement>,
    /// Clumps of one template at random positions and orientations in a box.
    #[serde(default)]
    pub clump_clouds: Vec<ClumpCloud>,
    /// Walls.
    #[serde(default)]
    pub walls: Vec<Wall>,
    /// Vessels (sets of walls).
    #[serde(default)]
    pub vessels: Vec<Vessel>,
    /// Triangle-mesh walls (files or vertices and triangles; see [`MeshWallSpec`]).
    #[serde(default)]
    pub mesh_walls: Vec<MeshWallSpec>,
    /// The contact-model assignment table.
    #[serde(default)]
    pub contact_models: Vec<Assignment>,
    /// Servos active from the start.
    #[serde(default)]
    pub servos: Vec<Servo>,
    /// Histories.
    #[serde(default)]
    pub history: Option<HistorySpec>,
    /// Stages run in order.
    #[serde(default)]
    pub stages: Vec<Stage>,
    /// Outputs.
    #[serde(default)]
    pub output: OutputSpec,
}

/// Where a run starts from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Start {
    /// A checkpoint file, or a results file holding one (relative paths: to the scenario
    /// file; `pavegrid run --start` overrides it).
    pub checkpoint: PathBuf,
}

/// A simple-cubic lattice (see [`crate::generate::cubic_lattice`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lattice {
    /// First centre (m).
    pub origin: [f64; 3],
    /// Balls along x, y, z.
    pub counts: [usize; 3],
    /// Centre spacing (m).
    pub spacing: f64,
    /// Radius (m).
    pub radius: f64,
    /// Density (kg/m³).
    pub density: f64,
    /// Group (default `"ball"`).
    #[serde(default = "crate::body::default_group")]
    pub group: String,
}

/// A CSV file of balls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallFile {
    /// The file.
    pub path: PathBuf,
    /// Density when the file has no density column (kg/m³).
    #[serde(default)]
    pub density: Option<f64>,
    /// Group when the file has no group column (default `"ball"`).
    #[serde(default = "crate::body::default_group")]
    pub group: String,
}

/// A vessel: a ready set of walls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Vessel {
    /// The polyaxial cuboid vessel (walls `x_lo` … `z_hi`).
    Cuboid {
        /// Lower corner (m).
        lo: [f64; 3],
        /// Upper corner (m).
        hi: [f64; 3],
    },
    /// The cylindrical vessel (walls `lateral`, `bottom`, `top`), axis along z.
    Cylinder {
        /// Axis position (m).
        center_xy: [f64; 2],
        /// Radius (m).
        radius: f64,
        /// Bottom platen height (m).
        z_lo: f64,
        /// Top platen height (m).
        z_hi: f64,
    },
}

/// What histories record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HistorySpec {
    /// Sampling interval (cycles).
    pub every: u64,
    /// Quantities.
    pub items: Vec<HistoryItem>,
}

/// When a stage may stop before its cycle budget (any criterion met stops it; they are checked
/// every `check_every` cycles).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopWhen {
    /// Stop when the unbalanced-force ratio is below this value.
    #[serde(default)]
    pub unbalanced_ratio_below: Option<f64>,
    /// Stop when the kinetic energy (J) is below this value.
    #[serde(default)]
    pub kinetic_energy_below: Option<f64>,
    /// Stop when every servo's wall stress is within this relative tolerance of its target.
    #[serde(default)]
    pub servo_stress_within: Option<f64>,
    /// Stop once the simulated time since the stage's start (s) has reached this value: a
    /// stage of a physical duration whatever the time step (e.g. a plate's travel at a set
    /// speed).
    #[serde(default)]
    pub stage_time_above: Option<f64>,
    /// Cycles between checks (default 100).
    #[serde(default = "hundred")]
    pub check_every: u64,
}

fn hundred() -> u64 {
    100
}

/// Moisture added at the start of a stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MakeWet {
    /// ψ (Pa).
    pub suction: f64,
    /// g_m (m).
    pub moisture_gap: f64,
}

/// A fixity change for a group.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupFixity {
    /// The group.
    pub group: String,
    /// Translation fixed along x, y, z.
    #[serde(default)]
    pub translation: [bool; 3],
    /// Rotation fixed about x, y, z.
    #[serde(default)]
    pub rotation: [bool; 3],
}

/// A wall velocity set at the start of a stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallVelocity {
    /// Wall name.
    pub wall: String,
    /// Velocity (m/s).
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Radial velocity of a cylinder (m/s).
    #[serde(default)]
    pub radial_velocity: f64,
}

/// One stage: actions at its start, then cycles until a stop criterion or the budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stage {
    /// Name (used in output file names).
    pub name: String,
    /// Most cycles to run.
    pub cycles: u64,
    /// Early stop criteria.
    #[serde(default)]
    pub stop_when: Option<StopWhen>,
    /// Replaces the simulation parameters at the start of the stage.
    #[serde(default)]
    pub simulation: Option<SimParams>,
    /// Rows added to (or replacing rows of) the assignment table.
    #[serde(default)]
    pub contact_models: Vec<Assignment>,
    /// Re-create existing contacts from the table (their history is lost).
    #[serde(default)]
    pub apply_assignments: bool,
    /// Add moisture.
    #[serde(default)]
    pub make_wet: Option<MakeWet>,
    /// Remove moisture.
    #[serde(default)]
    pub make_dry: bool,
    /// Servos to set (replacing those on the same walls).
    #[serde(default)]
    pub servos: Vec<Servo>,
    /// Servos to remove (by wall name).
    #[serde(default)]
    pub remove_servos: Vec<String>,
    /// Walls to remove (by name, with their contacts and servos), before the servos are set.
    #[serde(default)]
    pub remove_walls: Vec<String>,
    /// Mesh servos to set (replacing those on the same meshes; see [`MeshServo`]).
    #[serde(default)]
    pub mesh_servos: Vec<MeshServo>,
    /// Mesh servos to remove (by mesh name; the mesh keeps its last velocity).
    #[serde(default)]
    pub remove_mesh_servos: Vec<String>,
    /// Wall velocities to set.
    #[serde(default)]
    pub wall_velocities: Vec<WallVelocity>,
    /// Mesh-wall motions to set.
    #[serde(default)]
    pub mesh_motions: Vec<MeshMotion>,
    /// Group fixities to set.
    #[serde(default)]
    pub fix: Vec<GroupFixity>,
}

/// What a run writes into its output folder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Write `<stage>.h5` checkpoints at the end of each stage (default true).
    pub stage_checkpoints: bool,
    /// Write `balls_<stage>.vtp` and `contacts_<stage>.vtp` at the end of each stage
    /// (default true).
    pub vtk: bool,
    /// Rewrite `checkpoint.h5` every this many cycles (0: never; default 0). A run that fails
    /// keeps the last one written.
    pub checkpoint_every: u64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            stage_checkpoints: true,
            vtk: true,
            checkpoint_every: 0,
        }
    }
}

/// What happened in one stage.
#[derive(Debug, Clone, Serialize)]
pub struct StageSummary {
    /// Stage name.
    pub name: String,
    /// Cycles run.
    pub cycles: u64,
    /// Why it stopped: `"budget"`, `"criterion"` or `"observer"`.
    pub stopped_by: String,
    /// Kinetic energy at the end (J).
    pub kinetic_energy: f64,
    /// Unbalanced-force ratio at the end.
    pub unbalanced_ratio: f64,
}

impl Scenario {
    /// Parses a scenario from TOML text; `source` names it in errors.
    pub fn from_toml(text: &str, source: &str) -> Result<Scenario> {
        toml::from_str(text).map_err(|e| Error::Config {
            source_name: source.to_string(),
            message: e.to_string(),
        })
    }

    /// Reads a scenario file.
    pub fn from_file(path: &Path) -> Result<Scenario> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        let mut s = Scenario::from_toml(&text, &path.display().to_string())?;
        let base = path.parent().unwrap_or(Path::new("."));
        if let Some(st) = s.start.as_mut()
            && st.checkpoint.is_relative()
        {
            st.checkpoint = base.join(&st.checkpoint);
        }
        for f in s.ball_files.iter_mut() {
            if f.path.is_relative() {
                f.path = base.join(&f.path);
            }
        }
        let meshes = s.mesh_walls.iter_mut().filter_map(|w| w.file.as_mut());
        for p in meshes.chain(s.clump_templates.iter_mut().filter_map(|t| t.mesh.as_mut())) {
            if p.is_relative() {
                *p = base.join(&*p);
            }
        }
        Ok(s)
    }

    /// Builds the model (balls, walls, table, servos, histories), without running stages.
    pub fn build(&self) -> Result<Model> {
        let mut m = match &self.start {
            None => Model::new(self.simulation.clone())?,
            Some(s) => {
                if self.simulation != SimParams::default() {
                    return Err(Error::invalid(
                        "simulation",
                        "given",
                        "must be left out when the run starts from a checkpoint ([start]): its parameters apply; replace them in a stage's `simulation`",
                    ));
                }
                Model::load(&s.checkpoint)?
            }
        };
        for v in &self.vessels {
            match v {
                Vessel::Cuboid { lo, hi } => {
                    m.add_cuboid_vessel(*lo, *hi)?;
                }
                Vessel::Cylinder {
                    center_xy,
                    radius,
                    z_lo,
                    z_hi,
                } => {
                    m.add_cylinder_vessel(*center_xy, *radius, *z_lo, *z_hi)?;
                }
            }
        }
        for w in &self.walls {
            m.add_wall(w.clone())?;
        }
        for (k, w) in self.mesh_walls.iter().enumerate() {
            w.add_to(&mut m, &format!("mesh_walls[{k}]"))?;
        }
        m.add_balls(&self.balls)?;
        for l in &self.lattices {
            m.add_balls(&crate::generate::cubic_lattice(
                l.origin, l.counts, l.spacing, l.radius, l.density, &l.group,
            )?)?;
        }
        for c in &self.clouds {
            m.add_balls(&c.generate()?)?;
        }
        for f in &self.ball_files {
            m.add_balls(&read_ball_csv(f)?)?;
        }
        crate::clump::spec::add_scenario_clumps(
            &mut m,
            &self.clump_templates,
            &self.clumps,
            &self.clump_clouds,
        )?;
        for a in &self.contact_models {
            m.set_contact_model(&a.between[0], &a.between[1], a.props.clone())?;
        }
        for s in &self.servos {
            m.set_servo(s.clone())?;
        }
        if let Some(h) = &self.history {
            m.set_history(h.every, h.items.clone())?;
        }
        Ok(m)
    }

    /// Checks everything that can be checked before running: builds the model and validates the
    /// stages against it.
    pub fn validate(&self) -> Result<()> {
        let mut m = self.build()?;
        for (k, st) in self.stages.iter().enumerate() {
            let at = format!("stages[{k}]");
            if st.name.is_empty()
                || !st
                    .name
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            {
                return Err(Error::invalid(
                    format!("{at}.name"),
                    &st.name,
                    "must be non-empty and use only letters, digits, '_' and '-'",
                ));
            }
            if let Some(p) = &st.simulation {
                p.validate()?;
            }
            for a in &st.contact_models {
                a.props.validate(&format!("{at}.contact_models"))?;
            }
            for s in &st.servos {
                s.validate(&format!("{at}.servos"))?;
                m.wall_index(&s.wall)?;
            }
            for w in &st.remove_servos {
                m.wall_index(w)?;
            }
            // Later stages see the walls as these removals leave them.
            for w in &st.remove_walls {
                m.remove_wall(w)?;
            }
            for (j, s) in st.mesh_servos.iter().enumerate() {
                s.validate(&format!("{at}.mesh_servos[{j}]"))?;
                m.mesh_index(&s.mesh)?;
            }
            for w in &st.remove_mesh_servos {
                m.mesh_index(w)?;
            }
            for w in &st.wall_velocities {
                m.wall_index(&w.wall)?;
                crate::error::check_finite3(&format!("{at}.wall_velocities.velocity"), w.velocity)?;
            }
            for (j, w) in st.mesh_motions.iter().enumerate() {
                m.mesh_index(&w.mesh)?;
                w.validate(&format!("{at}.mesh_motions[{j}]"))?;
            }
            for f in &st.fix {
                m.group_ids(&f.group)?;
            }
            if let Some(w) = &st.make_wet {
                crate::error::check_non_negative(&format!("{at}.make_wet.suction"), w.suction)?;
                crate::error::check_non_negative(
                    &format!("{at}.make_wet.moisture_gap"),
                    w.moisture_gap,
                )?;
            }
            if let Some(s) = &st.stop_when {
                if s.check_every == 0 {
                    return Err(Error::invalid(
                        format!("{at}.stop_when.check_every"),
                        0,
                        "must be >= 1",
                    ));
                }
                if let Some(t) = s.stage_time_above {
                    crate::error::check_positive(&format!("{at}.stop_when.stage_time_above"), t)?;
                }
            }
        }
        Ok(())
    }
}

fn read_ball_csv(f: &BallFile) -> Result<Vec<BallSpec>> {
    let text = std::fs::read_to_string(&f.path).map_err(|e| Error::Io {
        path: f.path.clone(),
        source: e,
    })?;
    let mut out = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cols: Vec<&str> = line.split(',').map(|c| c.trim()).collect();
        let nums: Vec<Option<f64>> = cols.iter().map(|c| c.parse::<f64>().ok()).collect();
        if ln == 0 && nums.first().copied().flatten().is_none() {
            continue; // header
        }
        let bad = |what: &str| {
            Error::invalid(
                format!("{}: line {}", f.path.display(), ln + 1),
                line,
                what.to_string(),
            )
        };
        if cols.len() < 4 {
            return Err(bad("needs at least x, y, z, radius"));
        }
        let g = |k: usize| nums[k].ok_or_else(|| bad(&format!("column {} is not a number", k + 1)));
        let density = match cols.get(4) {
            Some(_) => g(4)?,
            None => f
                .density
                .ok_or_else(|| bad("no density column and no `density` in the ball_files entry"))?,
        };
        let group = cols
            .get(5)
            .map(|s| s.to_string())
            .unwrap_or_else(|| f.group.clone());
        out.push(BallSpec::new([g(0)?, g(1)?, g(2)?], g(3)?, density).group(&group));
    }
    Ok(out)
}

/// Runs the stages of `scenario` on `model`, writing outputs into `out_dir` (created). The
/// observer gets the stage index and the progress; returning `false` stops the run.
pub fn run_stages(
    scenario: &Scenario,
    model: &mut Model,
    out_dir: &Path,
    mut observer: impl FnMut(usize, &Progress) -> bool + Send,
) -> Result<Vec<StageSummary>> {
    std::fs::create_dir_all(out_dir).map_err(|e| Error::Io {
        path: out_dir.to_path_buf(),
        source: e,
    })?;
    let mut summaries = Vec::new();
    for (k, st) in scenario.stages.iter().enumerate() {
        if let Some(p) = &st.simulation {
            model.set_params(p.clone())?;
        }
        for a in &st.contact_models {
            model.set_contact_model(&a.between[0], &a.between[1], a.props.clone())?;
        }
        if st.apply_assignments {
            model.apply_assignments();
        }
        if st.make_dry {
            model.make_dry();
        }
        if let Some(w) = &st.make_wet {
            model.make_wet(w.suction, w.moisture_gap)?;
        }
        for w in &st.remove_servos {
            model.remove_servo(w);
        }
        for w in &st.remove_walls {
            model.remove_wall(w)?;
        }
        for w in &st.remove_mesh_servos {
            model.remove_mesh_servo(w);
        }
        for s in &st.mesh_servos {
            model.set_mesh_servo(s.clone())?;
        }
        for s in &st.servos {
            model.set_servo(s.clone())?;
        }
        for w in &st.wall_velocities {
            model.set_wall_velocity(&w.wall, w.velocity, w.radial_velocity)?;
        }
        for w in &st.mesh_motions {
            model.set_mesh_motion(&w.mesh, w.velocity, w.angular_velocity, w.about)?;
        }
        for f in &st.fix {
            model.set_group_fixity(&f.group, Fixity::new(f.translation, f.rotation))?;
        }
        let chunk = match (&st.stop_when, scenario.output.checkpoint_every) {
            (Some(s), 0) => s.check_every,
            (Some(s), c) => s.check_every.min(c),
            (None, 0) => st.cycles.max(1),
            (None, c) => c,
        };
        let mut done = 0;
        let mut stopped_by = "budget";
        let started = model.time();
        let mut since_ckpt = 0;
        while done < st.cycles {
            let n = chunk.min(st.cycles - done);
            let total = st.cycles;
            let base = done;
            let mut keep_going = true;
            let ran = model.cycle_with(n, |p| {
                let q = Progress {
                    done: base + p.done,
                    total,
                    cycle: p.cycle,
                    time: p.time,
                };
                keep_going = observer(k, &q);
                keep_going
            })?;
            done += ran;
            since_ckpt += ran;
            if !keep_going {
                stopped_by = "observer";
                break;
            }
            let every = scenario.output.checkpoint_every;
            if every > 0 && since_ckpt >= every {
                model.save(&out_dir.join("checkpoint.h5"))?;
                since_ckpt = 0;
            }
            if let Some(s) = &st.stop_when {
                let met = s
                    .unbalanced_ratio_below
                    .is_some_and(|x| model.unbalanced_ratio() < x)
                    || s.kinetic_energy_below
                        .is_some_and(|x| model.kinetic_energy() < x)
                    || s.stage_time_above
                        .is_some_and(|x| model.time() - started >= x)
                    || s.servo_stress_within.is_some_and(|tol| {
                        !model.servos().is_empty()
                            && model.servos().iter().all(|sv| {
                                model.wall_index(&sv.wall).is_ok_and(|w| {
                                    (model.wall_stress(w) - sv.target_stress).abs()
                                        <= tol * sv.target_stress.abs()
                                })
                            })
                    });
                if met {
                    stopped_by = "criterion";
                    break;
                }
            }
        }
        if scenario.output.stage_checkpoints {
            model.save(&out_dir.join(format!("{}.h5", st.name)))?;
        }
        if scenario.output.vtk {
            model.write_balls_vtp(&out_dir.join(format!("balls_{}.vtp", st.name)))?;
            model.write_contacts_vtp(&out_dir.join(format!("contacts_{}.vtp", st.name)))?;
            if !model.mesh_walls().is_empty() {
                model.write_meshes_vtp(&out_dir.join(format!("meshes_{}.vtp", st.name)))?;
            }
        }
        summaries.push(StageSummary {
            name: st.name.clone(),
            cycles: done,
            stopped_by: stopped_by.into(),
            kinetic_energy: model.kinetic_energy(),
            unbalanced_ratio: model.unbalanced_ratio(),
        });
        if stopped_by == "observer" {
            break;
        }
    }
    if !model.history().items.is_empty() {
        crate::write_atomic(
            &out_dir.join("history.csv"),
            model.history().to_csv().as_bytes(),
        )?;
    }
    Ok(summaries)
}

#[cfg(test)]
mod stop_tests {
    use super::*;

    const FALL: &str = r#"
[simulation]
time_step = 1e-5
gravity = [0.0, 0.0, -9.81]

[[balls]]
position = [0.0, 0.0, 0.0]
radius = 5e-3
density = 2650.0

[output]
vtk = false

[[stages]]
name = "first"
cycles = 10000
stop_when = { stage_time_above = 0.0123, check_every = 100 }

[[stages]]
name = "second"
cycles = 10000
stop_when = { stage_time_above = 0.0123, check_every = 100 }
"#;

    /// A stage with `stage_time_above` stops at the first check at or past that much simulated
    /// time since its own start: 0.0123 s at a fixed 1e-5 s step, checked every 100 cycles, is
    /// 1,300 cycles (1,200 cycles are 0.012 s), in each of two stages.
    #[test]
    fn a_stage_stops_after_its_simulated_time() {
        let dir = std::env::temp_dir().join(format!("pavegrid-stage-time-{}", std::process::id()));
        let sc = Scenario::from_toml(FALL, "t.toml").unwrap();
        let mut m = sc.build().unwrap();
        let s = run_stages(&sc, &mut m, &dir, |_, _| true).unwrap();
        std::fs::remove_dir_all(&dir).ok();
        for st in &s {
            assert_eq!((st.cycles, st.stopped_by.as_str()), (1300, "criterion"));
        }
        assert_eq!(m.cycle_count(), 2600);
        let bad = Scenario::from_toml(&FALL.replace("0.0123", "0.0"), "t.toml").unwrap();
        let e = bad.validate().unwrap_err();
        assert!(
            e.to_string()
                .contains("stages[0].stop_when.stage_time_above"),
            "{e}"
        );
    }
}
