//! Recording: the model's histories (which quantities are sampled every N cycles, and the sample
//! itself, read from the model); the types are [`crate::history`].

use super::*;
use crate::history::{History, HistoryItem};

/// The value of `item` in model `m` now (NaN for a wall or ball that no longer exists).
fn value(item: &HistoryItem, m: &Model) -> f64 {
    let wall = |name: &str| m.wall_index(name).ok();
    let ball = |id: &u64| m.index_of(*id).ok();
    let nan = f64::NAN;
    match item {
        HistoryItem::Cycle => m.cycle_count() as f64,
        HistoryItem::Time => m.time(),
        HistoryItem::TimeStep => m.time_step(),
        HistoryItem::KineticEnergy => m.kinetic_energy(),
        HistoryItem::StrainEnergy => m.strain_energy(),
        HistoryItem::UnbalancedRatio => m.unbalanced_ratio(),
        HistoryItem::WallStress { wall: w } => wall(w).map(|k| m.wall_stress(k)).unwrap_or(nan),
        HistoryItem::WallForce { wall: w, axis } => {
            wall(w).map(|k| m.wall_force(k)[*axis]).unwrap_or(nan)
        }
        HistoryItem::WallDisplacement { wall: w, axis } => wall(w)
            .map(|k| m.walls()[k].displacement[*axis])
            .unwrap_or(nan),
        HistoryItem::MeshForce { mesh, axis } => m
            .mesh_index(mesh)
            .map(|k| m.mesh_load(k).force[*axis])
            .unwrap_or(nan),
        HistoryItem::MeshDisplacement { mesh, axis } => m
            .mesh_index(mesh)
            .map(|k| m.mesh_walls()[k].displacement()[*axis])
            .unwrap_or(nan),
        HistoryItem::BallPosition { id, axis } => {
            ball(id).map(|i| m.balls().pos[i][*axis]).unwrap_or(nan)
        }
        HistoryItem::BallVelocity { id, axis } => {
            ball(id).map(|i| m.balls().vel[i][*axis]).unwrap_or(nan)
        }
        HistoryItem::BallForce { id, axis } => ball(id)
            .map(|i| m.unbalanced_force(i)[*axis])
            .unwrap_or(nan),
    }
}

/// Checks that `item` names a wall or ball of `m` and an axis 0-2.
fn validate(item: &HistoryItem, m: &Model) -> Result<()> {
    let axis_ok = |a: usize| {
        if a < 3 {
            Ok(())
        } else {
            Err(Error::invalid("history.axis", a, "must be 0, 1 or 2"))
        }
    };
    match item {
        HistoryItem::WallStress { wall } => m.wall_index(wall).map(|_| ()),
        HistoryItem::WallForce { wall, axis } | HistoryItem::WallDisplacement { wall, axis } => {
            m.wall_index(wall)?;
            axis_ok(*axis)
        }
        HistoryItem::MeshForce { mesh, axis } | HistoryItem::MeshDisplacement { mesh, axis } => {
            m.mesh_index(mesh)?;
            axis_ok(*axis)
        }
        HistoryItem::BallPosition { id, axis }
        | HistoryItem::BallVelocity { id, axis }
        | HistoryItem::BallForce { id, axis } => {
            m.index_of(*id)?;
            axis_ok(*axis)
        }
        _ => Ok(()),
    }
}

impl Model {
    /// Records `items` every `every` cycles (replacing earlier settings; recorded rows are kept
    /// when the items are unchanged).
    pub fn set_history(&mut self, every: u64, items: Vec<HistoryItem>) -> Result<()> {
        for it in &items {
            validate(it, self)?;
        }
        if items != self.history.items {
            self.history.rows.clear();
        }
        self.history.every = every;
        self.history.items = items;
        Ok(())
    }
    /// The recorded history.
    pub fn history(&self) -> &History {
        &self.history
    }
    /// Records a sample now.
    pub fn sample_history(&mut self) {
        let row = self.history_row();
        self.history.push(row);
    }
    /// One sample of the history's items, now.
    pub(super) fn history_row(&self) -> Vec<f64> {
        self.history
            .items
            .iter()
            .map(|it| value(it, self))
            .collect()
    }
}
