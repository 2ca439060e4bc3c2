//! The model: balls, walls, contacts, the assignment table, servos, and the cycle — in rooms:
//!
//! - this file: the model's state ([`Model`]), construction, parameters and threads, groups and
//!   ids, and editing balls;
//! - [`walls`](self::walls): walls, vessels and servos;
//! - [`meshes`](self::meshes): mesh walls, their motion and loads, and the detection of ball–mesh
//!   pairs;
//! - [`clumps`](self::clumps): clumps (rigid grains of pebbles), their editing and their pass of
//!   the law of motion;
//! - [`routes`](self::routes): the assignment table, its routes, and the routing of new contacts;
//! - [`lifecycle`](self::lifecycle): contact detection's rebuild, the locality reorder, contacts
//!   within a gap, preparation;
//! - [`bonds`](self::bonds): moisture, parallel bonds, per-contact properties;
//! - [`cycle`](self::cycle): the cycle and its stages (law of motion with the gather, wall motion,
//!   detection, force pass, servos, time step, checks, histories);
//! - [`stages`](self::stages): optional per-stage timings of the cycle;
//! - [`changes`](self::changes): what an edit changed, and so what is due before the next cycle;
//! - [`timestep`](self::timestep): the automatic time-step estimate;
//! - [`history`](self::history): recording histories.
//!
//! One cycle (PFC order): law of motion for every ball (each ball first gathers the contact forces
//! of the last force pass in a fixed order, then moves by central differences with local damping),
//! walls move, contacts are rebuilt if any ball moved more than half the skin, the force pass runs
//! over every contact array in parallel (ball-wall loads summed in parallel chunks, added in chunk
//! order), the servos set the wall velocities, the time step is re-estimated.

use crate::body::{BallSpec, BallStore, Fixity};
use crate::contact::{
    self, BALL_CHUNK, CHUNK, ContactArray, ContactOut, Contacts, Csr, StiffRow, WallAcc, sort_key,
};
use crate::contact_model::{
    AssignmentTable, ContactLaw, LinearPbond, LinearPbondProps, ModelProps, PairInfo,
};
use crate::detect;
use crate::energy::Energies;
use crate::error::{Error, Instability, Result};
use crate::for_each_contact_array;
use crate::for_each_contact_array_ref;
use crate::math::{Vec3, v3};
use crate::mesh::{MeshAcc, MeshBody, MeshContacts};
use crate::params::{SimParams, TimeStep};
use crate::rng::Rng;
use crate::servo::Servo;
use crate::wall::{AreaRule, Wall, WallShape};
use rayon::prelude::*;
use std::sync::Arc;

mod bonds;
mod changes;
mod clumps;
mod cycle;
mod history;
mod ids;
#[cfg(test)]
mod index_tests;
mod lifecycle;
mod meshes;
mod routes;
mod stages;
#[cfg(test)]
mod tests;
mod timestep;
mod walls;

pub(crate) use changes::{Changes, Due};
pub use clumps::ClumpSpec;
pub(crate) use clumps::ClumpStore;
pub(crate) use cycle::det_sum;
pub use stages::{Stage, StageTimes};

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
    /// Local-damping factors that override `SimParams::local_damping` for some groups, by group
    /// name (as set and checkpointed).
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
    /// What must be brought up to date before the next cycle (see [`changes`](self::changes)).
    pub(crate) changes: Changes,
    // Derived (rebuilt on demand, not checkpointed).
    pub(crate) id_index: ids::IdIndex,
    pub(crate) routes_bb: Vec<u32>,
    pub(crate) routes_bw: Vec<u32>,
    /// The local-damping factor α of each group number (resolved from `group_damping` and the
    /// parameters when [`Due::Damping`] is due).
    pub(crate) damping: Vec<f64>,
    /// The wall index of each servo (`None`: no wall of that name), resolved from the servos'
    /// wall names when [`Due::ServoWalls`] is due.
    pub(crate) servo_walls: Vec<Option<usize>>,
    pub(crate) csr: Csr,
    pub(crate) out: Vec<ContactOut>,
    pub(crate) work: Vec<[f64; 2]>,
    /// What the balls did to each wall in the last force pass.
    pub(crate) wall_loads: Vec<WallAcc>,
    /// The mesh walls (see [`meshes`](self::meshes)).
    pub(crate) meshes: Vec<MeshBody>,
    /// The ball–mesh pairs of every contact model.
    pub(crate) mesh_contacts: MeshContacts,
    /// What the balls did to each mesh wall in the last force pass.
    pub(crate) mesh_loads: Vec<MeshAcc>,
    /// Route of each (ball group, mesh) pair, as `routes_bw` for walls.
    pub(crate) routes_bm: Vec<u32>,
    /// The clumps (see [`clumps`](self::clumps)).
    pub(crate) clumps: ClumpStore,
    /// Force-controlled mesh walls.
    pub(crate) mesh_servos: Vec<crate::servo::MeshServo>,
    pub(crate) pool: Option<Arc<rayon::ThreadPool>>,
    pub(crate) dt_limit: (f64, u64),
    /// Scratch: each contact's stiffness row for the time-step estimate (global contact order).
    pub(crate) stiff_rows: Vec<StiffRow>,
    /// Per-stage times of the cycle when stage timing is on (not checkpointed).
    pub(crate) stage_times: Option<Box<StageTimes>>,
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
            changes: Changes::all(),
            id_index: ids::IdIndex::default(),
            routes_bb: Vec::new(),
            routes_bw: Vec::new(),
            damping: Vec::new(),
            servo_walls: Vec::new(),
            csr: Csr::default(),
            out: Vec::new(),
            work: Vec::new(),
            wall_loads: Vec::new(),
            meshes: Vec::new(),
            mesh_contacts: MeshContacts::default(),
            mesh_loads: Vec::new(),
            routes_bm: Vec::new(),
            clumps: ClumpStore::default(),
            mesh_servos: Vec::new(),
            stiff_rows: Vec::new(),
            stage_times: None,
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
        if params.density_scaling && !self.clumps.is_empty() {
            return Err(Error::invalid(
                "simulation.density_scaling",
                true,
                "must be off in a model with clumps (density scaling does not scale clumps)",
            ));
        }
        if let TimeStep::Fixed(d) = params.time_step {
            self.dt = d;
        }
        let skin = if let (Some(new), true) = (params.skin, self.detect.skin > 0.0) {
            self.detect.skin = new;
            true
        } else {
            false
        };
        self.params = params;
        self.changes.params_changed(skin);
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

    /// The size of the model's own thread pool ([`Model::set_threads`]); `None` when the parallel passes
    /// use rayon's global pool, and then [`Model::cycle_with`] runs its loop (and calls its observer)
    /// on the calling thread.
    pub fn threads(&self) -> Option<usize> {
        self.pool.as_ref().map(|p| p.current_num_threads())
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
        self.changes.groups_changed();
        Ok((self.groups.len() - 1) as u16)
    }

    /// The group names, indexed by the group numbers of [`Model::ball_groups`].
    pub fn groups(&self) -> &[String] {
        &self.groups
    }

    pub(crate) fn rebuild_id_index(&mut self) {
        self.id_index = ids::IdIndex::of(&self.balls.id);
        self.rebuild_clump_index();
    }

    /// The dense index of a ball id.
    pub fn index_of(&self, id: u64) -> Result<usize> {
        self.id_index
            .get(id)
            .map(|k| k as usize)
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
        self.id_index.reserve_to(self.next_id + specs.len() as u64);
        for s in specs {
            let g = self.group_index(&s.group)?;
            let id = self.next_id;
            self.next_id += 1;
            self.id_index.insert(id, self.balls.len() as u32);
            self.balls.push(id, s, g);
            self.detect.pos_at_build.push(v3(s.position));
            ids.push(id);
        }
        self.changes.balls_changed();
        Ok(ids)
    }

    /// Deletes balls by id, with their contacts. A pebble is deleted with its clump
    /// ([`Model::delete_clumps`]).
    pub fn delete_balls(&mut self, ids: &[u64]) -> Result<()> {
        let mut kill = vec![false; self.balls.len()];
        for &id in ids {
            let i = self.index_of(id)?;
            self.not_a_pebble(i, "deletion")?;
            kill[i] = true;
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
        crate::for_each_mesh_array!(self.mesh_contacts, |a, L| {
            a.renumber_balls(&map);
        });
        self.rebuild_id_index();
        self.after_contacts_changed();
        self.changes.contacts_discarded();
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
        self.not_a_pebble(i, "fixity")?;
        if self.balls.fix[i] != fix {
            self.balls.fix[i] = fix;
            self.changes.fixity_changed();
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
        self.changes.damping_changed();
        Ok(())
    }

    /// The local-damping factor of each group number, resolved from the group names.
    pub(crate) fn damping_by_group(&self) -> Vec<f64> {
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

    /// Sets the fixity of every ball of a group, and of every clump whose pebbles are in it;
    /// returns how many balls (pebbles included).
    pub fn set_group_fixity(&mut self, group: &str, fix: Fixity) -> Result<usize> {
        let ids = self.group_ids(group)?;
        for &id in &ids {
            match self.clump_of_ball(id)? {
                None => self.set_fixity(id, fix)?,
                Some(c) => self.set_clump_fixity(c, fix)?,
            }
        }
        Ok(ids.len())
    }

    /// Sets a ball's velocity (m/s).
    pub fn set_velocity(&mut self, id: u64, v: [f64; 3]) -> Result<()> {
        crate::error::check_finite3("velocity", v)?;
        let i = self.index_of(id)?;
        self.not_a_pebble(i, "velocity")?;
        self.balls.vel[i] = v3(v);
        Ok(())
    }

    /// Sets a ball's angular velocity (rad/s).
    pub fn set_spin(&mut self, id: u64, w: [f64; 3]) -> Result<()> {
        crate::error::check_finite3("spin", w)?;
        let i = self.index_of(id)?;
        self.not_a_pebble(i, "spin")?;
        self.balls.spin[i] = v3(w);
        Ok(())
    }

    /// Sets a ball's position (m); contacts are re-detected before the next cycle.
    pub fn set_position(&mut self, id: u64, x: [f64; 3]) -> Result<()> {
        crate::error::check_finite3("position", x)?;
        let i = self.index_of(id)?;
        self.not_a_pebble(i, "position")?;
        self.balls.pos[i] = v3(x);
        self.changes.positions_changed();
        Ok(())
    }

    /// Sets a ball's radius (m), keeping its density (mass and inertia follow).
    pub fn set_radius(&mut self, id: u64, r: f64) -> Result<()> {
        crate::error::check_positive("radius", r)?;
        let i = self.index_of(id)?;
        self.not_a_pebble(i, "radius")?;
        self.balls.radius[i] = r;
        self.balls.update_mass(i);
        self.changes.balls_changed();
        Ok(())
    }

    /// Sets a constant applied force (N) and moment (N·m) on a ball.
    pub fn set_applied_load(&mut self, id: u64, force: [f64; 3], moment: [f64; 3]) -> Result<()> {
        crate::error::check_finite3("applied_force", force)?;
        crate::error::check_finite3("applied_moment", moment)?;
        let i = self.index_of(id)?;
        self.balls.ensure_applied();
        self.balls.applied_force[i] = v3(force);
        self.balls.applied_moment[i] = v3(moment);
        Ok(())
    }

    /// The out-of-balance force on a ball (contacts + gravity + applied) (N). For a pebble:
    /// its contacts and applied force only (gravity acts on the clump).
    pub fn unbalanced_force(&self, i: usize) -> Vec3 {
        let weight = if self.balls.is_pebble(i) {
            Vec3::zeros()
        } else {
            v3(self.params.gravity) * self.balls.mass[i]
        };
        self.balls.force[i] + weight + self.balls.applied(i).0
    }
}
