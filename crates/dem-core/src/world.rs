//! The model: balls, walls, contacts, the assignment table, servos, and the cycle.
//!
//! One cycle (PFC order): law of motion for every ball (central differences with local damping),
//! walls move, contacts are rebuilt if any ball moved more than half the skin, the force pass runs
//! over every contact array in parallel, forces are gathered per ball in a fixed order, wall
//! forces and servos update, the time step is re-estimated.

use crate::body::{BallSpec, BallStore, Fixity};
use crate::contact::{
    self, BALL_CHUNK, CHUNK, ContactArray, ContactOut, Contacts, Csr, StiffRow, WallAcc, sort_key,
};
use crate::detect;
use crate::error::{Error, Instability, Result};
use crate::for_each_contact_array;
use crate::for_each_contact_array_ref;
use crate::math::{Vec3, v3};
use crate::measure::Energies;
use crate::model::{
    AssignmentTable, ContactLaw, Hill, LinearPbond, LinearPbondProps, ModelProps, PairInfo,
};
use crate::params::{SimParams, TimeStep};
use crate::rng::Rng;
use crate::servo::Servo;
use crate::wall::{AreaRule, Wall, WallShape};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Arc;

/// Progress of a running `cycle` call, handed to observers.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Cycles done in this call.
    pub done: u64,
    /// Cycles asked for in this call.
    pub total: u64,
    /// The model's cycle counter.
    pub cycle: u64,
    /// Simulated time (s).
    pub time: f64,
}

/// Contact-detection bookkeeping.
#[derive(Debug, Clone, Default)]
pub(crate) struct DetectState {
    /// Positions at the last rebuild.
    pub pos_at_build: Vec<Vec3>,
    /// Upper bound of the wall surface motion since the last rebuild (m).
    pub wall_moved: f64,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
    /// The skin in use (m); 0 until fixed at the first rebuild.
    pub skin: f64,
}

/// A discrete-element model.
///
/// Balls have stable ids: 1, 2, 3, … in the order they are added, never reused after a
/// deletion. Their dense order (the order of the columns of [`Model::balls`], of checkpoints
/// and of VTK files) changes when balls are deleted or reordered for locality.
#[derive(Clone)]
pub struct Model {
    pub(crate) params: SimParams,
    pub(crate) balls: BallStore,
    pub(crate) walls: Vec<Wall>,
    pub(crate) groups: Vec<String>,
    pub(crate) table: AssignmentTable,
    pub(crate) contacts: Contacts,
    pub(crate) servos: Vec<Servo>,
    /// Local-damping factors that override `SimParams::local_damping` for some groups.
    pub(crate) group_damping: Vec<(String, f64)>,
    pub(crate) detect: DetectState,
    pub(crate) cycle: u64,
    pub(crate) time: f64,
    /// The step the next cycle will use (s).
    pub(crate) dt: f64,
    /// The step the last cycle used (s); 0 before the first cycle. Velocities live at half
    /// steps, so when the step changes the velocity update spans ½(Δt_prev + Δt).
    pub(crate) prev_dt: f64,
    pub(crate) energy: Energies,
    pub(crate) next_id: u64,
    pub(crate) ke_checked: f64,
    pub(crate) rng: Rng,
    pub(crate) history: crate::history::History,
    pub(crate) needs_rebuild: bool,
    pub(crate) needs_prime: bool,
    pub(crate) check_dt: bool,
    /// The time step must be (re)estimated before the next cycle (new parameters, new balls).
    pub(crate) needs_dt_init: bool,
    // Derived (rebuilt on demand, not checkpointed).
    pub(crate) id_index: HashMap<u64, u32>,
    pub(crate) routes_bb: Vec<u32>,
    pub(crate) routes_bw: Vec<u32>,
    pub(crate) routes_dirty: bool,
    pub(crate) csr: Csr,
    pub(crate) out: Vec<ContactOut>,
    pub(crate) work: Vec<[f64; 2]>,
    /// What the balls did to each wall in the last force pass.
    pub(crate) wall_loads: Vec<WallAcc>,
    pub(crate) pool: Option<Arc<rayon::ThreadPool>>,
    pub(crate) dt_limit: (f64, u64),
    /// Scratch: each contact's stiffness row for the time-step estimate (global contact order).
    pub(crate) stiff_rows: Vec<StiffRow>,
}

const NO_ROUTE: u32 = u32::MAX;

/// Relative tolerance of "within a gap" tests (make_wet, bonding): balls placed touching have a
/// computed gap of a few ulps either way.
const TOUCH: f64 = 1e-9;

fn touch_tol(r1: f64, r2: f64) -> f64 {
    TOUCH * (r1 + r2)
}

impl Model {
    /// An empty model with the given parameters.
    pub fn new(params: SimParams) -> Result<Self> {
        params.validate()?;
        let dt = match params.time_step {
            TimeStep::Fixed(d) => d,
            TimeStep::Auto(_) => params.max_time_step,
        };
        Ok(Model {
            params,
            balls: BallStore::default(),
            walls: Vec::new(),
            groups: Vec::new(),
            table: AssignmentTable::default(),
            contacts: Contacts::default(),
            servos: Vec::new(),
            group_damping: Vec::new(),
            detect: DetectState::default(),
            cycle: 0,
            time: 0.0,
            dt,
            prev_dt: 0.0,
            energy: Energies::default(),
            next_id: 1,
            ke_checked: 0.0,
            rng: Rng::new(0),
            history: crate::history::History::default(),
            needs_rebuild: true,
            needs_prime: true,
            check_dt: true,
            needs_dt_init: true,
            id_index: HashMap::new(),
            routes_bb: Vec::new(),
            routes_bw: Vec::new(),
            routes_dirty: true,
            csr: Csr::default(),
            out: Vec::new(),
            work: Vec::new(),
            wall_loads: Vec::new(),
            stiff_rows: Vec::new(),
            pool: None,
            dt_limit: (f64::INFINITY, 0),
        })
    }

    // ------------------------------------------------------------------ parameters, threads

    /// The simulation parameters.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// Replaces the simulation parameters (validated). The skin, once fixed, stays.
    pub fn set_params(&mut self, params: SimParams) -> Result<()> {
        params.validate()?;
        if let TimeStep::Fixed(d) = params.time_step {
            self.dt = d;
        }
        if let (Some(new), true) = (params.skin, self.detect.skin > 0.0) {
            self.detect.skin = new;
            self.needs_rebuild = true;
        }
        self.params = params;
        self.check_dt = true;
        self.needs_dt_init = true;
        Ok(())
    }

    /// Runs the model's parallel passes on a pool of `n` threads (`None`: rayon's global pool).
    /// Results do not depend on the choice.
    pub fn set_threads(&mut self, n: Option<usize>) -> Result<()> {
        self.pool = match n {
            None => None,
            Some(0) => return Err(Error::invalid("threads", 0, "must be >= 1")),
            Some(n) => Some(Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| {
                        Error::invalid(
                            "threads",
                            n,
                            format!("could not start the thread pool: {e}"),
                        )
                    })?,
            )),
        };
        Ok(())
    }

    /// The seedable generator used by the packing generators (checkpointed).
    pub fn rng(&mut self) -> &mut Rng {
        &mut self.rng
    }

    /// Cycles done so far.
    pub fn cycle_count(&self) -> u64 {
        self.cycle
    }
    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }
    /// The time step the next cycle will use (s).
    pub fn time_step(&self) -> f64 {
        self.dt
    }
    /// Contact detections (rebuilds of the contact lists) so far.
    pub fn rebuild_count(&self) -> u64 {
        self.detect.rebuilds
    }

    // ------------------------------------------------------------------ groups and ids

    /// The index of a group name, created if new.
    pub(crate) fn group_index(&mut self, name: &str) -> Result<u16> {
        if let Some(k) = self.groups.iter().position(|g| g == name) {
            return Ok(k as u16);
        }
        if self.groups.len() >= u16::MAX as usize {
            return Err(Error::invalid(
                "group",
                name,
                "too many groups (at most 65535)",
            ));
        }
        self.groups.push(name.to_string());
        self.routes_dirty = true;
        Ok((self.groups.len() - 1) as u16)
    }

    /// The group names, indexed by the group numbers of [`Model::ball_groups`].
    pub fn groups(&self) -> &[String] {
        &self.groups
    }

    pub(crate) fn rebuild_id_index(&mut self) {
        self.id_index = self
            .balls
            .id
            .iter()
            .enumerate()
            .map(|(k, &id)| (id, k as u32))
            .collect();
    }

    /// The dense index of a ball id.
    pub fn index_of(&self, id: u64) -> Result<usize> {
        self.id_index
            .get(&id)
            .map(|&k| k as usize)
            .ok_or_else(|| Error::NotFound {
                kind: "ball id",
                name: id.to_string(),
                hint: String::new(),
            })
    }

    // ------------------------------------------------------------------ balls

    /// Adds one ball; returns its id.
    pub fn add_ball(&mut self, spec: &BallSpec) -> Result<u64> {
        Ok(self.add_balls(std::slice::from_ref(spec))?[0])
    }

    /// Adds balls (validated all-or-nothing); returns their ids.
    pub fn add_balls(&mut self, specs: &[BallSpec]) -> Result<Vec<u64>> {
        for (k, s) in specs.iter().enumerate() {
            s.validate(&format!("balls[{k}]"))?;
        }
        let mut ids = Vec::with_capacity(specs.len());
        for s in specs {
            let g = self.group_index(&s.group)?;
            let id = self.next_id;
            self.next_id += 1;
            self.id_index.insert(id, self.balls.len() as u32);
            self.balls.push(id, s, g);
            self.detect.pos_at_build.push(v3(s.position));
            ids.push(id);
        }
        self.needs_rebuild = true;
        self.needs_prime = true;
        self.check_dt = true;
        self.needs_dt_init = true;
        Ok(ids)
    }

    /// Deletes balls by id, with their contacts.
    pub fn delete_balls(&mut self, ids: &[u64]) -> Result<()> {
        let mut kill = vec![false; self.balls.len()];
        for &id in ids {
            kill[self.index_of(id)?] = true;
        }
        let mut map = vec![u32::MAX; self.balls.len()];
        let mut perm = Vec::with_capacity(self.balls.len());
        for (i, &k) in kill.iter().enumerate() {
            if !k {
                map[i] = perm.len() as u32;
                perm.push(i as u32);
            }
        }
        self.balls.permute(&perm);
        self.detect.pos_at_build = perm
            .iter()
            .map(|&k| self.detect.pos_at_build[k as usize])
            .collect();
        for_each_contact_array!(self.contacts, |a, bb, L| {
            let keep: Vec<bool> = a
                .keys
                .iter()
                .map(|&(i, j)| !kill[i as usize] && (!bb || !kill[j as usize]))
                .collect();
            a.retain_index(|r| keep[r]);
            for k in a.keys.iter_mut() {
                k.0 = map[k.0 as usize];
                if bb {
                    k.1 = map[k.1 as usize];
                }
            }
        });
        self.rebuild_id_index();
        self.after_contacts_changed();
        self.needs_rebuild = true;
        Ok(())
    }

    /// Ball ids in dense order.
    pub fn ball_ids(&self) -> &[u64] {
        &self.balls.id
    }
    /// Number of balls.
    pub fn ball_count(&self) -> usize {
        self.balls.len()
    }
    /// The ball store (read-only columns).
    pub fn balls(&self) -> &BallStore {
        &self.balls
    }
    /// Group numbers of the balls (indices into [`Model::groups`]).
    pub fn ball_groups(&self) -> &[u16] {
        &self.balls.group
    }

    /// Ids of the balls in group `name`.
    pub fn group_ids(&self, name: &str) -> Result<Vec<u64>> {
        let g = self
            .groups
            .iter()
            .position(|x| x == name)
            .ok_or_else(|| Error::NotFound {
                kind: "group",
                name: name.into(),
                hint: format!(" (known: {})", self.groups.join(", ")),
            })? as u16;
        Ok(self
            .balls
            .group
            .iter()
            .zip(&self.balls.id)
            .filter(|(gg, _)| **gg == g)
            .map(|(_, &id)| id)
            .collect())
    }

    /// Sets the fixity of a ball. A fixed component sets no time-step limit, so the step is
    /// re-estimated before the next cycle when a fixity changes.
    pub fn set_fixity(&mut self, id: u64, fix: Fixity) -> Result<()> {
        let i = self.index_of(id)?;
        if self.balls.fix[i] != fix {
            self.balls.fix[i] = fix;
            self.check_dt = true;
            self.needs_dt_init = true;
        }
        Ok(())
    }

    /// Sets the local-damping factor α of the balls of `group` (overriding
    /// `SimParams::local_damping` for them; the geogrid has its own α_g); `None` removes it.
    pub fn set_group_damping(&mut self, group: &str, alpha: Option<f64>) -> Result<()> {
        self.group_ids(group)?;
        self.group_damping.retain(|(g, _)| g != group);
        if let Some(a) = alpha {
            crate::error::check_range(&format!("group_damping[{group}]"), a, 0.0, 1.0)?;
            self.group_damping.push((group.to_string(), a));
        }
        Ok(())
    }

    /// The local-damping factor of each group number.
    fn damping_by_group(&self) -> Vec<f64> {
        self.groups
            .iter()
            .map(|g| {
                self.group_damping
                    .iter()
                    .find(|(n, _)| n == g)
                    .map(|x| x.1)
                    .unwrap_or(self.params.local_damping)
            })
            .collect()
    }

    /// Sets the fixity of every ball of a group; returns how many.
    pub fn set_group_fixity(&mut self, group: &str, fix: Fixity) -> Result<usize> {
        let ids = self.group_ids(group)?;
        for &id in &ids {
            self.set_fixity(id, fix)?;
        }
        Ok(ids.len())
    }

    /// Sets a ball's velocity (m/s).
    pub fn set_velocity(&mut self, id: u64, v: [f64; 3]) -> Result<()> {
        crate::error::check_finite3("velocity", v)?;
        let i = self.index_of(id)?;
        self.balls.vel[i] = v3(v);
        Ok(())
    }

    /// Sets a ball's angular velocity (rad/s).
    pub fn set_spin(&mut self, id: u64, w: [f64; 3]) -> Result<()> {
        crate::error::check_finite3("spin", w)?;
        let i = self.index_of(id)?;
        self.balls.spin[i] = v3(w);
        Ok(())
    }

    /// Sets a ball's position (m); contacts are re-detected before the next cycle.
    pub fn set_position(&mut self, id: u64, x: [f64; 3]) -> Result<()> {
        crate::error::check_finite3("position", x)?;
        let i = self.index_of(id)?;
        self.balls.pos[i] = v3(x);
        self.needs_rebuild = true;
        self.needs_prime = true;
        Ok(())
    }

    /// Sets a ball's radius (m), keeping its density (mass and inertia follow).
    pub fn set_radius(&mut self, id: u64, r: f64) -> Result<()> {
        crate::error::check_positive("radius", r)?;
        let i = self.index_of(id)?;
        self.balls.radius[i] = r;
        self.balls.update_mass(i);
        self.needs_rebuild = true;
        self.needs_prime = true;
        self.check_dt = true;
        self.needs_dt_init = true;
        Ok(())
    }

    /// Sets a constant applied force (N) and moment (N·m) on a ball.
    pub fn set_applied_load(&mut self, id: u64, force: [f64; 3], moment: [f64; 3]) -> Result<()> {
        crate::error::check_finite3("applied_force", force)?;
        crate::error::check_finite3("applied_moment", moment)?;
        let i = self.index_of(id)?;
        self.balls.applied_force[i] = v3(force);
        self.balls.applied_moment[i] = v3(moment);
        Ok(())
    }

    /// The out-of-balance force on a ball (contacts + gravity + applied) (N).
    pub fn unbalanced_force(&self, i: usize) -> Vec3 {
        self.balls.force[i]
            + v3(self.params.gravity) * self.balls.mass[i]
            + self.balls.applied_force[i]
    }

    // ------------------------------------------------------------------ walls

    /// Adds a wall (validated); returns its index.
    pub fn add_wall(&mut self, mut wall: Wall) -> Result<usize> {
        let at = format!("walls[{}]", self.walls.len());
        wall.validate(&at)?;
        if self.walls.iter().any(|w| w.name == wall.name) {
            return Err(Error::invalid(
                format!("{at}.name"),
                &wall.name,
                "must be unique among the walls",
            ));
        }
        self.group_index(&wall.group)?;
        self.walls.push(wall);
        self.routes_dirty = true;
        self.needs_rebuild = true;
        self.needs_prime = true;
        self.wall_loads = vec![WallAcc::default(); self.walls.len()];
        Ok(self.walls.len() - 1)
    }

    /// Adds the six walls of a polyaxial cuboid vessel (see [`crate::wall::cuboid_vessel`]).
    pub fn add_cuboid_vessel(&mut self, lo: [f64; 3], hi: [f64; 3]) -> Result<Vec<usize>> {
        let ws = crate::wall::cuboid_vessel(lo, hi, self.walls.len())?;
        ws.into_iter().map(|w| self.add_wall(w)).collect()
    }

    /// Adds a cylindrical vessel (see [`crate::wall::cylinder_vessel`]).
    pub fn add_cylinder_vessel(
        &mut self,
        center_xy: [f64; 2],
        radius: f64,
        z_lo: f64,
        z_hi: f64,
    ) -> Result<Vec<usize>> {
        let ws = crate::wall::cylinder_vessel(center_xy, radius, z_lo, z_hi, self.walls.len())?;
        ws.into_iter().map(|w| self.add_wall(w)).collect()
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The index of a wall by name.
    pub fn wall_index(&self, name: &str) -> Result<usize> {
        self.walls
            .iter()
            .position(|w| w.name == name)
            .ok_or_else(|| Error::NotFound {
                kind: "wall",
                name: name.into(),
                hint: format!(
                    " (known: {})",
                    self.walls
                        .iter()
                        .map(|w| w.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
    }

    /// Sets a wall's velocity (m/s) and, for a cylinder, its radial velocity (m/s).
    pub fn set_wall_velocity(&mut self, name: &str, v: [f64; 3], radial: f64) -> Result<()> {
        crate::error::check_finite3("wall.velocity", v)?;
        if !radial.is_finite() {
            return Err(Error::invalid(
                "wall.radial_velocity",
                radial,
                "must be finite",
            ));
        }
        let w = self.wall_index(name)?;
        self.walls[w].velocity = v;
        self.walls[w].radial_velocity = radial;
        Ok(())
    }

    /// Total force the balls exert on wall `w` in the last cycle (N).
    pub fn wall_force(&self, w: usize) -> Vec3 {
        self.wall_loads.get(w).map(|l| l.force).unwrap_or_default()
    }

    /// The current area of wall `w` by its area rule (m²); 0 for an unknown index.
    pub fn wall_area(&self, w: usize) -> f64 {
        if w >= self.walls.len() {
            return 0.0;
        }
        let plane_gap = |a: usize, b: usize| -> f64 {
            match (&self.walls[a].shape, &self.walls[b].shape) {
                (
                    WallShape::Plane {
                        point: pa,
                        normal: na,
                    },
                    WallShape::Plane { point: pb, .. },
                ) => (v3(*pb) - v3(*pa)).dot(&v3(*na)).abs(),
                _ => 0.0,
            }
        };
        match &self.walls[w].area {
            AreaRule::Fixed { area } => *area,
            AreaRule::CuboidFace { others } => {
                plane_gap(others[0], others[1]) * plane_gap(others[2], others[3])
            }
            AreaRule::CylinderLateral { platens } => {
                let r = match self.walls[w].shape {
                    WallShape::Cylinder { radius, .. } => radius,
                    _ => 0.0,
                };
                2.0 * std::f64::consts::PI * r * plane_gap(platens[0], platens[1])
            }
            AreaRule::CylinderPlaten { lateral } => match self.walls[*lateral].shape {
                WallShape::Cylinder { radius, .. } => std::f64::consts::PI * radius * radius,
                _ => 0.0,
            },
        }
    }

    /// The normal stress on wall `w` in the last cycle (Pa), compression positive.
    pub fn wall_stress(&self, w: usize) -> f64 {
        let a = self.wall_area(w);
        let f = self
            .wall_loads
            .get(w)
            .map(|l| l.normal_force)
            .unwrap_or(0.0);
        if a > 0.0 { f / a } else { 0.0 }
    }

    /// Σ k_n of the active contacts of wall `w` (N/m), as the servo uses it.
    pub fn wall_contact_stiffness(&self, w: usize) -> f64 {
        self.wall_loads.get(w).map(|l| l.kn).unwrap_or(0.0)
    }

    // ------------------------------------------------------------------ servos

    /// Adds (or replaces, by wall name) a servo.
    pub fn set_servo(&mut self, servo: Servo) -> Result<()> {
        servo.validate(&format!("servo[{}]", servo.wall))?;
        self.wall_index(&servo.wall)?;
        if let Some(s) = self.servos.iter_mut().find(|s| s.wall == servo.wall) {
            *s = servo;
        } else {
            self.servos.push(servo);
        }
        Ok(())
    }

    /// Removes the servo of a wall (the wall keeps its last velocity) and returns it.
    pub fn remove_servo(&mut self, wall: &str) -> Option<Servo> {
        let k = self.servos.iter().position(|s| s.wall == wall)?;
        Some(self.servos.remove(k))
    }

    /// The servos.
    pub fn servos(&self) -> &[Servo] {
        &self.servos
    }

    // ------------------------------------------------------------------ assignment table

    /// Sets the model for contacts between groups `a` and `b` (ball or wall groups; `"*"` is any).
    /// Applies to contacts created from now on; [`Model::apply_assignments`] re-assigns existing
    /// ones.
    pub fn set_contact_model(&mut self, a: &str, b: &str, props: ModelProps) -> Result<()> {
        self.table.set(a, b, props)?;
        self.routes_dirty = true;
        Ok(())
    }

    /// Replaces the whole assignment table (validated).
    pub fn set_assignment_table(&mut self, table: AssignmentTable) -> Result<()> {
        table.validate()?;
        self.table = table;
        self.routes_dirty = true;
        Ok(())
    }

    /// The assignment table.
    pub fn assignment_table(&self) -> &AssignmentTable {
        &self.table
    }

    /// Discards every contact that is not a bond and re-creates the contacts from the table (their
    /// history is lost), like PFC's `cmat apply`.
    pub fn apply_assignments(&mut self) {
        for_each_contact_array!(self.contacts, |a, _bb, L| {
            let keep: Vec<bool> = a.state.iter().map(is_bond::<L>).collect();
            a.retain_index(|r| keep[r]);
        });
        self.after_contacts_changed();
        self.needs_rebuild = true;
    }

    fn ensure_routes(&mut self) {
        if !self.routes_dirty {
            return;
        }
        let ng = self.groups.len();
        self.routes_bb = vec![NO_ROUTE; ng * ng];
        for a in 0..ng {
            for b in 0..ng {
                if let Some(r) = self.table.lookup(&self.groups[a], &self.groups[b]) {
                    self.routes_bb[a * ng + b] = r as u32;
                }
            }
        }
        let nw = self.walls.len();
        self.routes_bw = vec![NO_ROUTE; ng * nw];
        for a in 0..ng {
            for (w, wall) in self.walls.iter().enumerate() {
                if let Some(r) = self.table.lookup(&self.groups[a], &wall.group) {
                    self.routes_bw[a * nw + w] = r as u32;
                }
            }
        }
        self.routes_dirty = false;
    }

    fn pair_info(&self, i: usize, j: usize) -> PairInfo {
        PairInfo {
            r1: self.balls.radius[i],
            r2: self.balls.radius[j],
            m1: self.balls.mass[i],
            m2: self.balls.mass[j],
            wall: false,
        }
    }

    fn wall_pair_info(&self, i: usize) -> PairInfo {
        PairInfo {
            r1: self.balls.radius[i],
            r2: f64::INFINITY,
            m1: self.balls.mass[i],
            m2: f64::INFINITY,
            wall: true,
        }
    }

    // ------------------------------------------------------------------ contact detection

    fn default_skin(&self) -> f64 {
        if let Some(s) = self.params.skin {
            return s;
        }
        let n = self.balls.len().max(1) as f64;
        let mean = self.balls.radius.iter().sum::<f64>() / n;
        if mean > 0.0 { 0.2 * mean } else { 1e-3 }
    }

    /// Re-detects contacts: candidate pairs within the skin, merged with existing contacts (which
    /// keep their history) and persistent ones (wet bridges, bonds).
    pub(crate) fn rebuild(&mut self) {
        if self.detect.skin <= 0.0 {
            self.detect.skin = self.default_skin();
        }
        let skin = self.detect.skin;
        self.ensure_routes();
        if self.params.reorder_interval > 0
            && self
                .detect
                .rebuilds
                .is_multiple_of(self.params.reorder_interval)
        {
            self.reorder();
        }
        let cand = detect::ball_pairs(&self.balls.pos, &self.balls.radius, skin);
        let mut claimed = vec![false; cand.len()];
        let wcand = detect::ball_wall_pairs(&self.balls.pos, &self.balls.radius, &self.walls, skin);
        let mut wclaimed = vec![false; wcand.len()];
        for_each_contact_array!(self.contacts, |a, bb, L| {
            let (c, cl) = if bb {
                (&cand, &mut claimed)
            } else {
                (&wcand, &mut wclaimed)
            };
            let mut p = 0usize;
            let keep: Vec<bool> = (0..a.len())
                .map(|r| {
                    let k = if bb { sort_key(a.keys[r]) } else { a.keys[r] };
                    while p < c.len() && c[p] < k {
                        p += 1;
                    }
                    if p < c.len() && c[p] == k {
                        cl[p] = true;
                        true
                    } else {
                        L::persistent(&a.state[r])
                    }
                })
                .collect();
            a.retain_index(|r| keep[r]);
        });
        // New contacts, routed by the assignment table.
        let new = self.route_ball_pairs(
            cand.iter()
                .zip(&claimed)
                .filter(|(_, c)| !**c)
                .map(|(p, _)| *p),
        );
        new.merge_into(&mut self.contacts, true);
        let new = self.route_wall_pairs(
            wcand
                .iter()
                .zip(&wclaimed)
                .filter(|(_, c)| !**c)
                .map(|(p, _)| *p),
        );
        new.merge_into(&mut self.contacts, false);
        self.detect.pos_at_build.clone_from(&self.balls.pos);
        self.detect.wall_moved = 0.0;
        self.detect.rebuilds += 1;
        self.after_contacts_changed();
        self.needs_rebuild = false;
    }

    /// Reorders the balls along a Morton curve of the detection cells, for memory locality.
    fn reorder(&mut self) {
        let n = self.balls.len();
        if n < 2 {
            return;
        }
        let r_max = self.balls.radius.iter().cloned().fold(0.0, f64::max);
        let perm = detect::morton_order(&self.balls.pos, 2.0 * r_max + self.detect.skin);
        if perm.iter().enumerate().all(|(k, &p)| k == p as usize) {
            return;
        }
        let mut inv = vec![0u32; n];
        for (k, &p) in perm.iter().enumerate() {
            inv[p as usize] = k as u32;
        }
        self.balls.permute(&perm);
        self.detect.pos_at_build = perm
            .iter()
            .map(|&k| self.detect.pos_at_build[k as usize])
            .collect();
        for_each_contact_array!(self.contacts, |a, bb, L| {
            for k in a.keys.iter_mut() {
                k.0 = inv[k.0 as usize];
                if bb {
                    k.1 = inv[k.1 as usize];
                }
            }
            resort(a, bb);
        });
        self.rebuild_id_index();
    }

    /// Called whenever the set of contacts changed: the CSR and output buffers follow.
    pub(crate) fn after_contacts_changed(&mut self) {
        self.csr = Csr::build(self.balls.len(), &self.contacts);
        let n = self.contacts.len();
        self.out.resize(n, ContactOut::default());
        if self.params.energy_tracking {
            self.work.resize(n, [0.0; 2]);
        } else {
            self.work.clear();
        }
        self.needs_prime = true;
    }

    /// Makes sure contacts exist for every routed pair of balls whose gap is at most `gap`
    /// (beyond the skin too), keeping existing contacts. Used by make_wet and bonding.
    pub fn create_contacts_within(&mut self, gap: f64) -> Result<usize> {
        crate::error::check_non_negative("gap", gap)?;
        self.prepare_detection();
        self.ensure_routes();
        let r_max = self.balls.radius.iter().cloned().fold(0.0, f64::max);
        let cand: Vec<(u32, u32)> = detect::ball_pairs(
            &self.balls.pos,
            &self.balls.radius,
            gap + 4.0 * TOUCH * r_max,
        )
        .into_iter()
        .filter(|&(i, j)| {
            let (iu, ju) = (i as usize, j as usize);
            let d = (self.balls.pos[ju] - self.balls.pos[iu]).norm();
            d - self.balls.radius[iu] - self.balls.radius[ju]
                <= gap + touch_tol(self.balls.radius[iu], self.balls.radius[ju])
        })
        .collect();
        let mut exists = vec![false; cand.len()];
        for_each_contact_array_ref!(self.contacts, |a, bb, L| {
            if bb {
                for k in &a.keys {
                    if let Ok(p) = cand.binary_search(&sort_key(*k)) {
                        exists[p] = true;
                    }
                }
            }
        });
        let new = self.route_ball_pairs(
            cand.iter()
                .zip(&exists)
                .filter(|(_, e)| !**e)
                .map(|(p, _)| *p),
        );
        let added = new.len();
        new.merge_into(&mut self.contacts, true);
        if added > 0 {
            self.after_contacts_changed();
        }
        Ok(added)
    }

    fn prepare_detection(&mut self) {
        if self.needs_rebuild {
            self.rebuild();
        }
    }

    /// Brings contacts and forces up to date with the current configuration (done automatically
    /// before cycling): rebuilds contacts if needed and runs a force pass with a zero time step
    /// so forces, overlaps and stiffnesses are current.
    pub fn prepare(&mut self) -> Result<()> {
        let pool = self.pool.clone();
        match pool {
            Some(p) => p.install(|| self.prepare_inner()),
            None => self.prepare_inner(),
        }
    }

    fn prepare_inner(&mut self) -> Result<()> {
        self.prepare_detection();
        if self.needs_prime {
            self.force_pass(0.0)?;
            self.after_forces(0.0);
            self.sync_forces();
            self.needs_prime = false;
            self.check_dt = true;
            self.needs_dt_init = true;
        }
        if self.check_dt {
            self.check_dt = false;
            if self.needs_dt_init {
                self.needs_dt_init = false;
                self.update_time_step()?;
            } else {
                self.check_time_step()?;
            }
        }
        Ok(())
    }

    // ------------------------------------------------------------------ moisture and bonds

    /// make_wet(ψ, g_m) (hill memo §1.8): every hill contact whose gap is at most `moisture_gap`
    /// becomes wet with suction `suction`; contacts are first created for all routed pairs within
    /// the moisture gap. Returns the number of contacts made wet.
    pub fn make_wet(&mut self, suction: f64, moisture_gap: f64) -> Result<usize> {
        crate::error::check_non_negative("suction", suction)?;
        crate::error::check_non_negative("moisture_gap", moisture_gap)?;
        self.create_contacts_within(moisture_gap)?;
        let b = &self.balls;
        let mut n = 0;
        let arr = &mut self.contacts.hill_bb;
        for (c, &(i, j)) in arr.keys.iter().enumerate() {
            let (i, j) = (i as usize, j as usize);
            let gap = (b.pos[j] - b.pos[i]).norm() - b.radius[i] - b.radius[j];
            if gap <= moisture_gap + touch_tol(b.radius[i], b.radius[j]) {
                arr.state[c].make_wet(suction);
                n += 1;
            }
        }
        let walls = &self.walls;
        let arr = &mut self.contacts.hill_bw;
        for (c, &(i, w)) in arr.keys.iter().enumerate() {
            if let Some(g) =
                walls[w as usize].contact_geom(&b.pos[i as usize], b.radius[i as usize])
                && g.gap <= moisture_gap + TOUCH * b.radius[i as usize]
            {
                arr.state[c].make_wet(suction);
                n += 1;
            }
        }
        self.needs_prime = true;
        Ok(n)
    }

    /// make_dry (hill memo §1.8): every hill contact becomes dry.
    pub fn make_dry(&mut self) {
        for s in self
            .contacts
            .hill_bb
            .state
            .iter_mut()
            .chain(self.contacts.hill_bw.state.iter_mut())
        {
            s.make_dry();
        }
        self.needs_prime = true;
    }

    /// Bonds every pair of balls of groups `a` and `b` whose gap is at most `gap` with a linear
    /// parallel bond of properties `props` (replacing any other contact of the pair). Bonds
    /// persist until they break. Returns the number of bonds made.
    pub fn bond_groups(
        &mut self,
        a: &str,
        b: &str,
        gap: f64,
        props: &LinearPbondProps,
    ) -> Result<usize> {
        LinearPbond::validate(props, "bond")?;
        crate::error::check_non_negative("bond.gap", gap)?;
        let ga = self.groups.iter().position(|g| g == a).map(|k| k as u16);
        let gb = self.groups.iter().position(|g| g == b).map(|k| k as u16);
        let (Some(ga), Some(gb)) = (ga, gb) else {
            return Err(Error::NotFound {
                kind: "group",
                name: format!("{a} / {b}"),
                hint: format!(" (known: {})", self.groups.join(", ")),
            });
        };
        let bl = &self.balls;
        let r_max = bl.radius.iter().cloned().fold(0.0, f64::max);
        let pairs: Vec<(u32, u32)> =
            detect::ball_pairs(&bl.pos, &bl.radius, gap + 4.0 * TOUCH * r_max)
                .into_iter()
                .filter(|&(i, j)| {
                    let (iu, ju) = (i as usize, j as usize);
                    let (gi, gj) = (bl.group[iu], bl.group[ju]);
                    let d = (bl.pos[ju] - bl.pos[iu]).norm() - bl.radius[iu] - bl.radius[ju];
                    ((gi == ga && gj == gb) || (gi == gb && gj == ga))
                        && d <= gap + touch_tol(bl.radius[iu], bl.radius[ju])
                })
                .collect();
        self.bond_pairs_inner(&pairs, props)
    }

    /// Bonds the given pairs of ball ids with linear parallel bonds of `props`.
    pub fn bond_pairs(&mut self, pairs: &[(u64, u64)], props: &LinearPbondProps) -> Result<usize> {
        LinearPbond::validate(props, "bond")?;
        let mut p = Vec::with_capacity(pairs.len());
        for &(a, b) in pairs {
            if a == b {
                return Err(Error::invalid(
                    "bond.pairs",
                    format!("({a}, {b})"),
                    "a ball cannot be bonded to itself",
                ));
            }
            let (i, j) = (self.index_of(a)? as u32, self.index_of(b)? as u32);
            p.push(sort_key((i, j)));
        }
        p.sort_unstable();
        p.dedup();
        self.bond_pairs_inner(&p, props)
    }

    fn bond_pairs_inner(
        &mut self,
        pairs: &[(u32, u32)],
        props: &LinearPbondProps,
    ) -> Result<usize> {
        // Remove other contacts of these pairs.
        for_each_contact_array!(self.contacts, |a, bb, L| {
            if bb {
                let keep: Vec<bool> = a
                    .keys
                    .iter()
                    .map(|k| pairs.binary_search(&sort_key(*k)).is_err())
                    .collect();
                a.retain_index(|r| keep[r]);
            }
        });
        let mut new = Vec::with_capacity(pairs.len());
        for &(i, j) in pairs {
            let pair = self.pair_info(i as usize, j as usize);
            let mut s = LinearPbond::new_state(props, &pair);
            s.bond();
            new.push(((i, j), u32::MAX, s));
        }
        let n = new.len();
        self.contacts.pbond_bb.merge(new, true);
        self.after_contacts_changed();
        Ok(n)
    }

    /// Bonds the given pairs of ball ids with linear parallel bonds of `props`, each with its own
    /// bond radius R̄ (m) (the geogrid's exponential radii, Eq. 6). Pairs may have a positive gap.
    pub fn bond_pairs_with_radii(
        &mut self,
        bonds: &[(u64, u64, f64)],
        props: &LinearPbondProps,
    ) -> Result<usize> {
        for (k, &(_, _, r)) in bonds.iter().enumerate() {
            crate::error::check_positive(&format!("bonds[{k}].radius"), r)?;
        }
        let pairs: Vec<(u64, u64)> = bonds.iter().map(|&(a, b, _)| (a, b)).collect();
        let n = self.bond_pairs(&pairs, props)?;
        let arr = &mut self.contacts.pbond_bb;
        for &(a, b, r) in bonds {
            let key = sort_key((self.id_index[&a], self.id_index[&b]));
            if let Ok(c) = arr.keys.binary_search_by_key(&key, |x| sort_key(*x)) {
                arr.state[c].radius = r;
            }
        }
        self.needs_prime = true;
        Ok(n)
    }

    /// Sets the bond radius R̄ (m) of the bond between two balls.
    pub fn set_bond_radius(&mut self, a: u64, b: u64, radius: f64) -> Result<()> {
        crate::error::check_positive("bond.radius", radius)?;
        let k = sort_key((self.index_of(a)? as u32, self.index_of(b)? as u32));
        let arr = &mut self.contacts.pbond_bb;
        match arr.keys.binary_search_by_key(&k, |x| sort_key(*x)) {
            Ok(c) => {
                arr.state[c].radius = radius;
                self.needs_prime = true;
                Ok(())
            }
            Err(_) => Err(Error::NotFound {
                kind: "bond",
                name: format!("({a}, {b})"),
                hint: String::new(),
            }),
        }
    }

    /// Sets a property of existing contacts of model `model` (`"linear"`, `"hill"`,
    /// `"linear_pbond"`), optionally only those between groups `a` and `b`. Returns how many.
    pub fn set_contact_property(
        &mut self,
        model: &str,
        groups: Option<(&str, &str)>,
        name: &str,
        value: f64,
    ) -> Result<usize> {
        if !["linear", "hill", "linear_pbond"].contains(&model) {
            return Err(Error::NotFound {
                kind: "contact model",
                name: model.into(),
                hint: " (known: linear, hill, linear_pbond)".into(),
            });
        }
        // Each side: `None` = any group (`"*"`), else the group number.
        let side = |x: &str| -> Result<Option<u16>> {
            if x == "*" {
                return Ok(None);
            }
            match self.groups.iter().position(|g| g == x) {
                Some(k) => Ok(Some(k as u16)),
                None => Err(Error::NotFound {
                    kind: "group",
                    name: x.into(),
                    hint: format!(" (known: {})", self.groups.join(", ")),
                }),
            }
        };
        let gsel = match groups {
            None => None,
            Some((a, b)) => Some((side(a)?, side(b)?)),
        };
        let wall_groups: Vec<Option<u16>> = self
            .walls
            .iter()
            .map(|w| {
                self.groups
                    .iter()
                    .position(|g| *g == w.group)
                    .map(|p| p as u16)
            })
            .collect();
        let balls = &self.balls;
        let sel = |bb: bool, k: (u32, u32)| -> bool {
            let Some((x, y)) = gsel else {
                return true;
            };
            let g1 = Some(balls.group[k.0 as usize]);
            let g2 = if bb {
                Some(balls.group[k.1 as usize])
            } else {
                wall_groups[k.1 as usize]
            };
            let m = |g: Option<u16>, want: Option<u16>| want.is_none() || g == want;
            (m(g1, x) && m(g2, y)) || (m(g1, y) && m(g2, x))
        };
        let mut n = 0;
        let mut err = None;
        for_each_contact_array!(self.contacts, |a, bb, L| {
            if L::NAME == model && err.is_none() {
                for c in 0..a.len() {
                    if sel(bb, a.keys[c]) {
                        if let Err(e) = L::set_property(&mut a.state[c], name, value) {
                            err = Some(e);
                            break;
                        }
                        n += 1;
                    }
                }
            }
        });
        if let Some(e) = err {
            return Err(e);
        }
        self.needs_prime = true;
        Ok(n)
    }

    /// The contacts.
    pub fn contacts(&self) -> &Contacts {
        &self.contacts
    }

    // ------------------------------------------------------------------ the cycle

    /// Runs `n` cycles.
    pub fn cycle(&mut self, n: u64) -> Result<()> {
        self.cycle_with(n, |_| true).map(|_| ())
    }

    /// Runs up to `n` cycles, calling `observer` after every cycle (it should be cheap; throttle
    /// any drawing yourself); the run stops early when the observer returns `false`. Returns the
    /// cycles done. Splitting a run into several calls gives the same result as one call.
    pub fn cycle_with(
        &mut self,
        n: u64,
        mut observer: impl FnMut(&Progress) -> bool + Send,
    ) -> Result<u64> {
        let pool = self.pool.clone();
        let mut run = || -> Result<u64> {
            self.prepare_inner()?;
            self.check_dt = true;
            for k in 0..n {
                self.step()?;
                let last = k + 1 == n;
                if last {
                    self.sync_forces();
                }
                let p = Progress {
                    done: k + 1,
                    total: n,
                    cycle: self.cycle,
                    time: self.time,
                };
                if !observer(&p) {
                    if !last {
                        self.sync_forces();
                    }
                    return Ok(k + 1);
                }
            }
            Ok(n)
        };
        match pool {
            Some(p) => p.install(run),
            None => run(),
        }
    }

    /// Runs up to `n` cycles, handing the model itself to `control` after every cycle, so that a
    /// test protocol can read wall stresses and positions and steer walls, servos, contact
    /// properties or parameters cycle by cycle without the cost of a `cycle(1)` call per cycle.
    /// What `control` changes takes effect from the next cycle (a change that needs the forces
    /// primed or the time step re-estimated gets it before that cycle, as at the start of a
    /// `cycle` call). The run stops early when `control` returns `false`. Returns the cycles
    /// done.
    ///
    /// Ball forces ([`crate::BallStore`]'s `force` column, [`Model::unbalanced_force`],
    /// [`Model::unbalanced_ratio`]) are gathered lazily inside the cycle; call
    /// [`Model::gather_forces`] in `control` before reading them.
    pub fn cycle_controlled(
        &mut self,
        n: u64,
        mut control: impl FnMut(&mut Model, &Progress) -> bool + Send,
    ) -> Result<u64> {
        let pool = self.pool.clone();
        let mut run = || -> Result<u64> {
            self.prepare_inner()?;
            self.check_dt = true;
            for k in 0..n {
                self.step()?;
                let p = Progress {
                    done: k + 1,
                    total: n,
                    cycle: self.cycle,
                    time: self.time,
                };
                let go = control(self, &p);
                if !go || k + 1 == n {
                    self.sync_forces();
                    return Ok(k + 1);
                }
                if self.needs_prime || self.needs_dt_init {
                    self.prepare_inner()?;
                }
            }
            Ok(n)
        };
        match pool {
            Some(p) => p.install(run),
            None => run(),
        }
    }

    /// Sets every ball's velocity and spin to zero (PFC's `calm`): used while a cloud of
    /// overlapping grains relaxes, so that the energy stored in its overlaps does not fling the
    /// grains across the vessel.
    pub fn calm(&mut self) {
        for v in self.balls.vel.iter_mut() {
            *v = Vec3::zeros();
        }
        for w in self.balls.spin.iter_mut() {
            *w = Vec3::zeros();
        }
    }

    /// Gathers the contact forces and moments of the last force pass onto the balls (the
    /// `force` and `moment` columns), as the end of every `cycle` call does. Only needed inside
    /// [`Model::cycle_controlled`]'s `control`.
    pub fn gather_forces(&mut self) {
        self.sync_forces();
    }

    fn step(&mut self) -> Result<()> {
        let dt = self.dt;
        // 1. Law of motion. Velocities are at half steps: the update from v(t − Δt_prev/2) to
        // v(t + Δt/2) spans ½(Δt_prev + Δt), which is Δt for a constant step.
        let h = if self.prev_dt > 0.0 {
            0.5 * (self.prev_dt + dt)
        } else {
            dt
        };
        let rep = self.integrate(h, dt);
        if let Some(i) = rep.bad {
            return Err(Error::Unstable {
                kind: Instability::NonFinite,
                cycle: self.cycle + 1,
                detail: format!(
                    "ball id {} has a non-finite position, velocity or spin (position {:?}, velocity {:?})",
                    self.balls.id[i],
                    crate::math::arr(&self.balls.pos[i]),
                    crate::math::arr(&self.balls.vel[i])
                ),
            });
        }
        // 2. Walls move.
        for w in self.walls.iter_mut() {
            self.detect.wall_moved += w.surface_speed() * dt;
            w.advance(dt);
        }
        // 3. Contact detection when needed.
        let md = rep.max_disp2.sqrt();
        let skin = self.detect.skin;
        if self.needs_rebuild || 2.0 * md >= skin || md + self.detect.wall_moved >= skin {
            self.rebuild();
            self.check_dt = true;
        }
        // 4-5. Force pass and gather.
        self.force_pass(dt)?;
        self.after_forces(dt);
        self.needs_prime = false;
        self.cycle += 1;
        self.prev_dt = dt;
        self.time += dt;
        if self.params.energy_tracking {
            self.energy.local_damping += rep.damping_work;
            self.energy.body_work += rep.body_work;
        }
        // 6. Time step for the next cycle.
        let auto =
            matches!(self.params.time_step, TimeStep::Auto(_)) || self.params.density_scaling;
        let check = std::mem::take(&mut self.check_dt);
        if auto && self.cycle.is_multiple_of(self.params.timestep_interval) {
            self.update_time_step()?;
        } else if check {
            self.check_time_step()?;
        }
        // 7. Kinetic-energy check.
        if self.cycle.is_multiple_of(self.params.check_interval) {
            let ke = self.kinetic_energy();
            let floor = 0.5 * self.balls.mass.iter().sum::<f64>();
            let reference = self.ke_checked.max(floor);
            if !ke.is_finite() || ke > self.params.kinetic_energy_growth_limit * reference {
                return Err(Error::Unstable {
                    kind: Instability::KineticEnergyBlowUp,
                    cycle: self.cycle,
                    detail: format!(
                        "kinetic energy {ke:e} J grew more than {}× since cycle {} ({:e} J)",
                        self.params.kinetic_energy_growth_limit,
                        self.cycle - self.params.check_interval,
                        self.ke_checked
                    ),
                });
            }
            self.ke_checked = ke;
        }
        // 8. Histories.
        if self.history.due(self.cycle) {
            self.sync_forces();
            let row = self.history.sample(self);
            self.history.push(row);
        }
        Ok(())
    }

    fn integrate(&mut self, h: f64, dt: f64) -> IntegrateReport {
        if self.params.energy_tracking {
            self.integrate_impl::<true>(h, dt)
        } else {
            self.integrate_impl::<false>(h, dt)
        }
    }

    /// The law of motion (central differences with PFC local damping F_d = −α|F| sign(v), per
    /// component); reports the largest displacement since the last rebuild and the first ball
    /// whose state is not finite.
    fn integrate_impl<const ENERGY: bool>(&mut self, h: f64, dt: f64) -> IntegrateReport {
        let alphas = self.damping_by_group();
        let g = v3(self.params.gravity);
        let b = &mut self.balls;
        let build = &self.detect.pos_at_build;
        let (pos, vel, spin) = (&mut b.pos, &mut b.vel, &mut b.spin);
        let (force, moment) = (&mut b.force, &mut b.moment);
        let (af, am) = (&b.applied_force, &b.applied_moment);
        let (csr, out) = (&self.csr, &self.out);
        let (mass, im, ii, fix, group) = (
            &b.mass,
            &b.inertial_mass,
            &b.inertial_inertia,
            &b.fix,
            &b.group,
        );
        let reports: Vec<IntegrateReport> = pos
            .par_chunks_mut(BALL_CHUNK)
            .zip(vel.par_chunks_mut(BALL_CHUNK))
            .zip(spin.par_chunks_mut(BALL_CHUNK))
            .zip(force.par_chunks_mut(BALL_CHUNK))
            .zip(moment.par_chunks_mut(BALL_CHUNK))
            .enumerate()
            .map(|(ci, ((((ps, vs), ws), fs), ms))| {
                let mut r = IntegrateReport::default();
                let r0 = ci * BALL_CHUNK;
                let n = ps.len();
                let rg = r0..r0 + n;
                let (af, am) = (&af[rg.clone()], &am[rg.clone()]);
                let (mass, im, ii, fix, group) = (
                    &mass[rg.clone()],
                    &im[rg.clone()],
                    &ii[rg.clone()],
                    &fix[rg.clone()],
                    &group[rg.clone()],
                );
                let build = &build[rg];
                for k in 0..n {
                    // The contact sums of the last force pass (gathered here, not in a pass of
                    // their own: one parallel region less per cycle).
                    let (fc, mc) = contact::gather_one(csr, out, r0 + k);
                    fs[k] = fc;
                    ms[k] = mc;
                    let f = fc + g * mass[k] + af[k];
                    let m = mc + am[k];
                    let (v0, w0) = (vs[k], ws[k]);
                    let (dtm, dti) = (h / im[k], h / ii[k]);
                    let alpha = alphas[group[k] as usize];
                    let fd = f.abs().component_mul(&v0.map(sgn)) * -alpha;
                    let md = m.abs().component_mul(&w0.map(sgn)) * -alpha;
                    let mut v = v0 + (f + fd) * dtm;
                    let mut w = w0 + (m + md) * dti;
                    let fx = fix[k];
                    if fx.0 != 0 {
                        for a in 0..3 {
                            if fx.translation(a) {
                                v[a] = v0[a];
                            }
                            if fx.rotation(a) {
                                w[a] = w0[a];
                            }
                        }
                    }
                    let dx = v * dt;
                    if ENERGY {
                        let (mut fdx, mut mdw) = (fd, md);
                        for a in 0..3 {
                            if fx.translation(a) {
                                fdx[a] = 0.0;
                            }
                            if fx.rotation(a) {
                                mdw[a] = 0.0;
                            }
                        }
                        r.damping_work -= (fdx.dot(&(v0 + v)) + mdw.dot(&(w0 + w))) * 0.5 * h;
                        r.body_work +=
                            (g * mass[k]).dot(&dx) + af[k].dot(&dx) + am[k].dot(&(w * dt));
                    }
                    let p = ps[k] + dx;
                    ps[k] = p;
                    vs[k] = v;
                    ws[k] = w;
                    let d2 = (p - build[k]).norm_squared();
                    if !(d2 + v.norm_squared() + w.norm_squared()).is_finite() {
                        if r.bad.is_none() {
                            r.bad = Some(r0 + k);
                        }
                    } else if d2 > r.max_disp2 {
                        r.max_disp2 = d2;
                    }
                }
                r
            })
            .collect();
        let mut out = IntegrateReport::default();
        for r in reports {
            out.max_disp2 = out.max_disp2.max(r.max_disp2);
            if out.bad.is_none() {
                out.bad = r.bad;
            }
            out.damping_work += r.damping_work;
            out.body_work += r.body_work;
        }
        out
    }

    /// Runs every force kernel; errors on excessive overlap.
    pub(crate) fn force_pass(&mut self, dt: f64) -> Result<()> {
        if self.params.energy_tracking {
            self.work.resize(self.out.len(), [0.0; 2]);
            self.force_pass_impl::<true>(dt)
        } else {
            self.force_pass_impl::<false>(dt)
        }
    }

    #[allow(unused_assignments)] // the last array of `for_each_contact_array!` advances offsets nobody reads
    fn force_pass_impl<const E: bool>(&mut self, dt: f64) -> Result<()> {
        let ratio = self.params.max_overlap_ratio;
        let balls = &self.balls;
        let walls = &self.walls;
        let mut out: &mut [ContactOut] = &mut self.out;
        let mut work: &mut [[f64; 2]] = if E { &mut self.work } else { &mut [] };
        let mut bad: Option<(bool, u32, u32, f64)> = None;
        let mut slip = 0.0;
        let mut dash = 0.0;
        let mut loads = std::mem::take(&mut self.wall_loads);
        loads.clear();
        loads.resize(walls.len(), WallAcc::default());
        for_each_contact_array!(self.contacts, |a, bb, L| {
            let n = a.len();
            let (o, rest) = std::mem::take(&mut out).split_at_mut(n);
            out = rest;
            let (w, wrest) = if E {
                std::mem::take(&mut work).split_at_mut(n)
            } else {
                (&mut [][..], &mut [][..])
            };
            work = wrest;
            let rep = if bb {
                contact::forces_ball_ball::<L, E>(a, balls, dt, o, w, ratio)
            } else {
                contact::forces_ball_wall::<L, E>(a, balls, walls, dt, o, w, &mut loads, ratio)
            };
            if let (Some(c), None) = (rep.first_overlap, bad) {
                let (i, j) = a.keys[c];
                let gap = if bb {
                    (balls.pos[j as usize] - balls.pos[i as usize]).norm()
                        - balls.radius[i as usize]
                        - balls.radius[j as usize]
                } else {
                    walls[j as usize]
                        .contact_geom(&balls.pos[i as usize], balls.radius[i as usize])
                        .map(|g| g.gap)
                        .unwrap_or(0.0)
                };
                bad = Some((bb, i, j, -gap));
            }
            if E {
                let (s, d) = det_sum2(w);
                slip += s;
                dash += d;
            }
        });
        self.wall_loads = loads;
        if E {
            self.energy.slip += slip;
            self.energy.dashpot += dash;
        }
        if let Some((bb, i, j, ov)) = bad {
            let ri = self.balls.radius[i as usize];
            let detail = if bb {
                let rj = self.balls.radius[j as usize];
                format!(
                    "contact between ball ids {} and {} overlaps {ov:e} m, more than {} × the smaller radius {:e} m",
                    self.balls.id[i as usize],
                    self.balls.id[j as usize],
                    ratio,
                    ri.min(rj)
                )
            } else {
                format!(
                    "contact between ball id {} and wall `{}` overlaps {ov:e} m, more than {} × the radius {ri:e} m",
                    self.balls.id[i as usize], self.walls[j as usize].name, ratio
                )
            };
            return Err(Error::Unstable {
                kind: Instability::ExcessiveOverlap,
                cycle: self.cycle + 1,
                detail,
            });
        }
        Ok(())
    }

    /// Gathers ball forces, wall loads, boundary work and servo velocities after a force pass.
    /// Sums the last force pass into the balls' force and moment columns. The law of motion
    /// does this itself at the start of each cycle; it is needed only where the columns are
    /// read between cycles (the end of a run, after priming, history samples).
    pub(crate) fn sync_forces(&mut self) {
        contact::gather(
            &self.csr,
            &self.out,
            &mut self.balls.force,
            &mut self.balls.moment,
        );
    }

    fn after_forces(&mut self, dt: f64) {
        // Wall loads were summed by the ball-wall kernels (sequential, in a fixed order).
        if self.params.energy_tracking {
            let power: f64 = self.wall_loads.iter().map(|l| l.power).sum();
            self.energy.boundary_work -= power * dt;
        }
        // Servos set the wall velocities for the next cycle.
        for k in 0..self.servos.len() {
            let s = self.servos[k].clone();
            if !s.enabled {
                continue;
            }
            let Ok(w) = self.wall_index(&s.wall) else {
                continue;
            };
            let speed = s.speed(
                self.wall_stress(w),
                self.wall_area(w),
                self.wall_loads.get(w).map(|l| l.kn).unwrap_or(0.0),
                self.dt,
            );
            let wall = &mut self.walls[w];
            match &wall.shape {
                WallShape::Plane { normal, .. } => {
                    wall.velocity = [normal[0] * speed, normal[1] * speed, normal[2] * speed]
                }
                WallShape::Rectangle { u, v, .. } => {
                    let n = v3(*u).cross(&v3(*v));
                    wall.velocity = [n.x * speed, n.y * speed, n.z * speed];
                }
                WallShape::Cylinder { .. } => wall.radial_velocity = -speed,
            }
        }
    }

    /// Per-ball diagonal stiffnesses (translational, rotational) from the current contact states.
    ///
    /// Each contact's stiffness row is evaluated once, in a pass over the contact arrays in
    /// memory order, into a scratch buffer kept by the model; each ball then sums its rows in its
    /// CSR order (the same order, so the same bits, as evaluating each contact once per end).
    fn ball_stiffness(&mut self) -> (Vec<Vec3>, Vec<Vec3>) {
        let mut rows = std::mem::take(&mut self.stiff_rows);
        let n = self.balls.len();
        let c = &self.contacts;
        // Every row is overwritten below, so only a grown buffer is initialised.
        rows.resize(c.len(), StiffRow::default());
        let (balls, walls) = (&self.balls, &self.walls);
        {
            let (lin_bb, rest) = rows.split_at_mut(c.linear_bb.len());
            let (hill_bb, rest) = rest.split_at_mut(c.hill_bb.len());
            let (pbond_bb, rest) = rest.split_at_mut(c.pbond_bb.len());
            let (lin_bw, rest) = rest.split_at_mut(c.linear_bw.len());
            let (hill_bw, pbond_bw) = rest.split_at_mut(c.hill_bw.len());
            fn fill(rows: &mut [StiffRow], f: impl Fn(usize) -> StiffRow + Sync) {
                rows.par_chunks_mut(CHUNK).enumerate().for_each(|(ci, rs)| {
                    for (k, r) in rs.iter_mut().enumerate() {
                        *r = f(ci * CHUNK + k);
                    }
                });
            }
            fill(lin_bb, |k| {
                contact::stiffness_row_bb(&c.linear_bb, balls, k)
            });
            hill_bb
                .par_chunks_mut(CHUNK)
                .enumerate()
                .for_each(|(ci, rs)| {
                    let r = ci * CHUNK..ci * CHUNK + rs.len();
                    crate::kernel::hill_rows_bb(
                        &c.hill_bb.keys[r.clone()],
                        &c.hill_bb.state[r],
                        &balls.pos,
                        &balls.radius,
                        rs,
                    );
                });
            fill(pbond_bb, |k| {
                contact::stiffness_row_bb(&c.pbond_bb, balls, k)
            });
            fill(lin_bw, |k| {
                contact::stiffness_row_bw(&c.linear_bw, balls, walls, k)
            });
            fill(hill_bw, |k| {
                contact::stiffness_row_bw(&c.hill_bw, balls, walls, k)
            });
            fill(pbond_bw, |k| {
                contact::stiffness_row_bw(&c.pbond_bw, balls, walls, k)
            });
        }
        let mut kt = vec![Vec3::zeros(); n];
        let mut kr = vec![Vec3::zeros(); n];
        let csr = &self.csr;
        let table = &rows;
        kt.par_chunks_mut(CHUNK)
            .zip(kr.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(ci, (ts, rs))| {
                for (k, (t, r)) in ts.iter_mut().zip(rs.iter_mut()).enumerate() {
                    let b = ci * CHUNK + k;
                    let (as_end1, as_end2) = csr.of(b);
                    for &g in as_end1 {
                        let x = &table[g as usize];
                        *t += x.trans;
                        *r += x.rot1;
                    }
                    for &g in as_end2 {
                        let x = &table[g as usize];
                        *t += x.trans;
                        *r += x.rot2;
                    }
                }
            });
        self.stiff_rows = rows;
        (kt, kr)
    }

    /// The stable-step estimate min √(m/k) over balls and their free components (PFC), and the
    /// index of the ball that sets it (`usize::MAX` when no contact constrains any ball).
    fn stable_limit(&self, kt: &[Vec3], kr: &[Vec3]) -> (f64, usize) {
        let b = &self.balls;
        let n = b.len();
        // √ and m/k are monotone and correctly rounded, so min √(m/k) = √(m / max k): one
        // division per ball and kind and one square root in all give the same bits as taking
        // √(m/k) of every component. (Only which ball is named can differ, and only where two
        // balls' limits differ by less than the rounding of √.)
        let limits: Vec<(f64, usize)> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|ci| {
                let mut best = (f64::INFINITY, usize::MAX);
                for i in ci * CHUNK..((ci + 1) * CHUNK).min(n) {
                    // A fixed component is not integrated, so it sets no limit (its contacts
                    // still stiffen the free balls they touch).
                    let fix = b.fix[i];
                    let (mut kt_max, mut kr_max) = (0.0f64, 0.0f64);
                    for a in 0..3 {
                        if kt[i][a] > kt_max && !fix.translation(a) {
                            kt_max = kt[i][a];
                        }
                        if kr[i][a] > kr_max && !fix.rotation(a) {
                            kr_max = kr[i][a];
                        }
                    }
                    if kt_max > 0.0 {
                        let t2 = b.mass[i] / kt_max;
                        if t2 < best.0 {
                            best = (t2, i);
                        }
                    }
                    if kr_max > 0.0 {
                        let t2 = b.inertia[i] / kr_max;
                        if t2 < best.0 {
                            best = (t2, i);
                        }
                    }
                }
                best
            })
            .collect();
        let (t2, who) =
            limits.into_iter().fold(
                (f64::INFINITY, usize::MAX),
                |a, x| if x.0 < a.0 { x } else { a },
            );
        (t2.sqrt(), who)
    }

    fn record_limit(&mut self, limit: f64, who: usize) {
        let who_id = if who == usize::MAX {
            0
        } else {
            self.balls.id[who]
        };
        self.dt_limit = (limit, who_id);
    }

    /// Recomputes the stable limit and, with the automatic step, the next step; with density
    /// scaling, the inertial masses.
    fn update_time_step(&mut self) -> Result<()> {
        if self.balls.is_empty() {
            return Ok(());
        }
        let (kt, kr) = self.ball_stiffness();
        let (limit, who) = self.stable_limit(&kt, &kr);
        self.record_limit(limit, who);
        if self.params.density_scaling {
            let dt = self.dt;
            let s = self.params.safety_factor;
            let b = &mut self.balls;
            for i in 0..b.len() {
                let kmax = kt[i].max();
                let rmax = kr[i].max();
                b.inertial_mass[i] = if kmax > 0.0 {
                    kmax * (dt / s).powi(2)
                } else {
                    b.mass[i]
                };
                b.inertial_inertia[i] = if rmax > 0.0 {
                    rmax * (dt / s).powi(2)
                } else {
                    b.inertia[i]
                };
            }
            return Ok(());
        }
        match self.params.time_step {
            TimeStep::Auto(_) => {
                self.dt = if limit.is_finite() {
                    (self.params.safety_factor * limit).min(self.params.max_time_step)
                } else {
                    self.params.max_time_step
                };
                Ok(())
            }
            TimeStep::Fixed(dt) => {
                self.dt = dt;
                self.check_fixed_step(limit, who)
            }
        }
    }

    /// A fixed step above the stable limit is an error. Changes nothing but the recorded limit, so
    /// an extra check never changes the trajectory (restarts stay bitwise).
    fn check_time_step(&mut self) -> Result<()> {
        if self.balls.is_empty()
            || self.params.density_scaling
            || !matches!(self.params.time_step, TimeStep::Fixed(_))
        {
            return Ok(());
        }
        let (kt, kr) = self.ball_stiffness();
        let (limit, who) = self.stable_limit(&kt, &kr);
        self.record_limit(limit, who);
        self.check_fixed_step(limit, who)
    }

    fn check_fixed_step(&self, limit: f64, who: usize) -> Result<()> {
        match self.params.time_step {
            TimeStep::Fixed(dt) if dt > limit => Err(Error::TimeStepTooLarge {
                dt,
                limit,
                ball: if who == usize::MAX {
                    0
                } else {
                    self.balls.id[who]
                },
                cycle: self.cycle,
            }),
            _ => Ok(()),
        }
    }

    /// The stable-step estimate of the last time-step update (s) and the id of the ball setting it.
    pub fn stable_time_step(&self) -> (f64, u64) {
        self.dt_limit
    }

    /// Kinetic energy Σ ½ m v² + ½ I ω² (J), with the inertial masses.
    pub fn kinetic_energy(&self) -> f64 {
        let b = &self.balls;
        det_sum(b.len(), |i| {
            0.5 * b.inertial_mass[i] * b.vel[i].norm_squared()
                + 0.5 * b.inertial_inertia[i] * b.spin[i].norm_squared()
        })
    }

    /// Strain energy stored in all contacts and bonds (J).
    pub fn strain_energy(&self) -> f64 {
        let mut e = 0.0;
        for_each_contact_array_ref!(self.contacts, |a, _bb, L| {
            e += det_sum(a.len(), |c| L::strain_energy(&a.state[c]));
        });
        e
    }
}

fn is_bond<L: ContactLaw>(s: &L::State) -> bool {
    L::NAME == LinearPbond::NAME && L::persistent(s)
}

fn resort<L: ContactLaw>(a: &mut ContactArray<L>, bb: bool) {
    let mut idx: Vec<usize> = (0..a.len()).collect();
    if bb {
        idx.sort_by_key(|&k| sort_key(a.keys[k]));
    } else {
        idx.sort_by_key(|&k| a.keys[k]);
    }
    let mut seen = vec![false; idx.len()];
    permute_in_place(&mut a.keys, &idx, &mut seen);
    permute_in_place(&mut a.entry, &idx, &mut seen);
    permute_in_place(&mut a.state, &idx, &mut seen);
}

/// `v[k] = old v[idx[k]]` for every k, in place (by cycles), so a large array is never copied.
fn permute_in_place<T: Copy>(v: &mut [T], idx: &[usize], seen: &mut [bool]) {
    seen.iter_mut().for_each(|s| *s = false);
    for start in 0..v.len() {
        if seen[start] {
            continue;
        }
        let first = v[start];
        let mut j = start;
        loop {
            seen[j] = true;
            let src = idx[j];
            if src == start {
                v[j] = first;
                break;
            }
            v[j] = v[src];
            j = src;
        }
    }
}

type NewList<L> = Vec<((u32, u32), u32, <L as ContactLaw>::State)>;

/// Contacts about to be added, one list per model.
#[derive(Default)]
struct NewContacts {
    lin: NewList<crate::model::Linear>,
    hill: NewList<Hill>,
    pb: NewList<LinearPbond>,
}

impl NewContacts {
    fn push(&mut self, props: &ModelProps, key: (u32, u32), row: u32, pair: &PairInfo) {
        match props {
            ModelProps::Linear(p) => {
                self.lin
                    .push((key, row, crate::model::Linear::new_state(p, pair)))
            }
            ModelProps::Hill(p) => self.hill.push((key, row, Hill::new_state(p, pair))),
            ModelProps::LinearPbond(p) => self.pb.push((key, row, LinearPbond::new_state(p, pair))),
        }
    }
    fn len(&self) -> usize {
        self.lin.len() + self.hill.len() + self.pb.len()
    }
    /// Merges the lists into the ball-ball (`bb`) or ball-wall arrays.
    fn merge_into(self, c: &mut Contacts, bb: bool) {
        if bb {
            c.linear_bb.merge(self.lin, true);
            c.hill_bb.merge(self.hill, true);
            c.pbond_bb.merge(self.pb, true);
        } else {
            c.linear_bw.merge(self.lin, false);
            c.hill_bw.merge(self.hill, false);
            c.pbond_bw.merge(self.pb, false);
        }
    }
}

impl Model {
    /// New contacts for ball pairs (i, j), routed by the assignment table (no row: no contact).
    fn route_ball_pairs(&self, pairs: impl Iterator<Item = (u32, u32)>) -> NewContacts {
        let ng = self.groups.len();
        let mut new = NewContacts::default();
        for (i, j) in pairs {
            let (iu, ju) = (i as usize, j as usize);
            let r =
                self.routes_bb[self.balls.group[iu] as usize * ng + self.balls.group[ju] as usize];
            if r != NO_ROUTE {
                new.push(
                    &self.table.rows[r as usize].props,
                    (i, j),
                    r,
                    &self.pair_info(iu, ju),
                );
            }
        }
        new
    }

    /// New contacts for (ball, wall) pairs, routed by the assignment table.
    fn route_wall_pairs(&self, pairs: impl Iterator<Item = (u32, u32)>) -> NewContacts {
        let nw = self.walls.len();
        let mut new = NewContacts::default();
        for (i, w) in pairs {
            let iu = i as usize;
            let r = self.routes_bw[self.balls.group[iu] as usize * nw + w as usize];
            if r != NO_ROUTE {
                new.push(
                    &self.table.rows[r as usize].props,
                    (i, w),
                    r,
                    &self.wall_pair_info(iu),
                );
            }
        }
        new
    }
}

#[derive(Debug, Clone, Copy, Default)]
struct IntegrateReport {
    max_disp2: f64,
    bad: Option<usize>,
    damping_work: f64,
    body_work: f64,
}

/// sign(x): 1, −1, or 0 (also for NaN). Written with branches, which the compiler turns into
/// vector compares and masks (fewer instructions than arithmetic on the comparison results).
#[inline(always)]
fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// A sum over `0..n` with fixed chunking: the same result for any thread count.
pub(crate) fn det_sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let parts: Vec<f64> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).map(&f).sum())
        .collect();
    parts.into_iter().sum()
}

fn det_sum2(w: &[[f64; 2]]) -> (f64, f64) {
    (det_sum(w.len(), |k| w[k][0]), det_sum(w.len(), |k| w[k][1]))
}

#[cfg(test)]
mod four_wide_tests {
    use crate::generate::RandomCloud;
    use crate::kernel::{SCALAR_ONLY, four_wide};
    use crate::model::{HillProps, ModelProps};
    use crate::{Fixity, Model, SimParams};
    use std::sync::atomic::Ordering;

    fn model() -> Model {
        let mut m = Model::new(SimParams {
            gravity: [0.0, 0.0, -2.0e4],
            local_damping: 0.7,
            ..Default::default()
        })
        .unwrap();
        let (side, height) = (0.06, 0.2);
        m.add_cuboid_vessel([0.0; 3], [side, side, height]).unwrap();
        let cloud = RandomCloud {
            count: 700,
            radius_min: 3.0e-3,
            radius_max: 4.5e-3,
            density: 2650.0,
            lo: [0.0; 3],
            hi: [side, side, height],
            group: "grain".into(),
            seed: 5,
            max_attempts: 100_000,
        };
        let ids = m.add_balls(&cloud.generate().unwrap()).unwrap();
        // A few fixed balls.
        for &id in ids.iter().step_by(97) {
            m.set_fixity(id, Fixity::new([true, false, true], [false, true, false]))
                .unwrap();
        }
        let hill = HillProps::new(29e9, 0.15)
            .friction(0.4)
            .damping_constant(0.3)
            .suction(5e3);
        m.set_contact_model("grain", "grain", ModelProps::Hill(hill.clone()))
            .unwrap();
        m.set_contact_model("grain", "wall", ModelProps::Hill(hill.friction(0.0)))
            .unwrap();
        m
    }

    fn bits(m: &Model) -> Vec<u64> {
        let b = m.balls();
        let mut v = Vec::new();
        for i in 0..b.len() {
            for x in [&b.pos[i], &b.vel[i], &b.spin[i], &b.force[i], &b.moment[i]] {
                v.extend(x.iter().map(|c| c.to_bits()));
            }
        }
        v
    }

    /// The four-lane hill kernel gives the scalar path's bits over a whole run: a settling
    /// packing with damping, friction, fixed balls, then wet contacts.
    #[test]
    fn four_wide_runs_give_the_scalar_bits() {
        if !four_wide() {
            eprintln!("no AVX2 here: nothing to compare");
            return;
        }
        let run = |scalar: bool| {
            SCALAR_ONLY.store(scalar, Ordering::Relaxed);
            let mut m = model();
            m.set_threads(Some(2)).unwrap();
            m.cycle(4000).unwrap();
            let mid = bits(&m);
            m.make_wet(5e3, 1e-4).unwrap();
            m.cycle(500).unwrap();
            SCALAR_ONLY.store(false, Ordering::Relaxed);
            (mid, bits(&m), m)
        };
        let (a_mid, a_end, m) = run(true);
        let (b_mid, b_end, _) = run(false);
        let moving = m.balls().vel.iter().filter(|v| v.norm() > 1e-3).count();
        assert!(
            moving > 100,
            "only {moving} balls move: the run tests little"
        );
        let closed = m
            .contacts()
            .hill_bb
            .state
            .iter()
            .filter(|s| s.overlap > 0.0)
            .count();
        assert!(closed > 500, "only {closed} closed contacts");
        assert!(a_mid == b_mid, "dry stage differs");
        assert!(a_end == b_end, "wet stage differs");
    }
}
