//! Histories: quantities sampled every N cycles into columns.

use serde::{Deserialize, Serialize};

/// A quantity a history can record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "quantity", rename_all = "snake_case", deny_unknown_fields)]
pub enum HistoryItem {
    /// The cycle counter.
    Cycle,
    /// Simulated time (s).
    Time,
    /// The time step (s).
    TimeStep,
    /// Kinetic energy (J).
    KineticEnergy,
    /// Strain energy of contacts and bonds (J).
    StrainEnergy,
    /// The unbalanced-force ratio.
    UnbalancedRatio,
    /// Normal stress on a wall (Pa, compression positive).
    WallStress {
        /// Wall name.
        wall: String,
    },
    /// A component of the total force on a wall (N).
    WallForce {
        /// Wall name.
        wall: String,
        /// 0, 1, 2 = x, y, z.
        axis: usize,
    },
    /// A component of a wall's accumulated displacement (m).
    WallDisplacement {
        /// Wall name.
        wall: String,
        /// 0, 1, 2 = x, y, z.
        axis: usize,
    },
    /// A component of the total force on a mesh wall (N).
    MeshForce {
        /// Mesh wall name.
        mesh: String,
        /// 0, 1, 2 = x, y, z.
        axis: usize,
    },
    /// A component of a mesh wall's translation since it was added (m).
    MeshDisplacement {
        /// Mesh wall name.
        mesh: String,
        /// 0, 1, 2 = x, y, z.
        axis: usize,
    },
    /// A component of a ball's position (m).
    BallPosition {
        /// Ball id.
        id: u64,
        /// 0, 1, 2 = x, y, z.
        axis: usize,
    },
    /// A component of a ball's velocity (m/s).
    BallVelocity {
        /// Ball id.
        id: u64,
        /// 0, 1, 2 = x, y, z.
        axis: usize,
    },
    /// A component of a ball's out-of-balance force (N).
    BallForce {
        /// Ball id.
        id: u64,
        /// 0, 1, 2 = x, y, z.
        axis: usize,
    },
}

impl HistoryItem {
    /// A column name for files.
    pub fn label(&self) -> String {
        let ax = |a: &usize| ["x", "y", "z"].get(*a).copied().unwrap_or("?");
        match self {
            HistoryItem::Cycle => "cycle".into(),
            HistoryItem::Time => "time".into(),
            HistoryItem::TimeStep => "time_step".into(),
            HistoryItem::KineticEnergy => "kinetic_energy".into(),
            HistoryItem::StrainEnergy => "strain_energy".into(),
            HistoryItem::UnbalancedRatio => "unbalanced_ratio".into(),
            HistoryItem::WallStress { wall } => format!("wall_stress.{wall}"),
            HistoryItem::WallForce { wall, axis } => format!("wall_force.{wall}.{}", ax(axis)),
            HistoryItem::WallDisplacement { wall, axis } => {
                format!("wall_displacement.{wall}.{}", ax(axis))
            }
            HistoryItem::MeshForce { mesh, axis } => format!("mesh_force.{mesh}.{}", ax(axis)),
            HistoryItem::MeshDisplacement { mesh, axis } => {
                format!("mesh_displacement.{mesh}.{}", ax(axis))
            }
            HistoryItem::BallPosition { id, axis } => format!("ball_position.{id}.{}", ax(axis)),
            HistoryItem::BallVelocity { id, axis } => format!("ball_velocity.{id}.{}", ax(axis)),
            HistoryItem::BallForce { id, axis } => format!("ball_force.{id}.{}", ax(axis)),
        }
    }
}

/// Recorded histories.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct History {
    /// Sampling interval in cycles (0: off).
    pub every: u64,
    /// What is recorded.
    pub items: Vec<HistoryItem>,
    /// One row per sample.
    pub rows: Vec<Vec<f64>>,
}

impl History {
    pub(crate) fn due(&self, cycle: u64) -> bool {
        self.every > 0 && !self.items.is_empty() && cycle.is_multiple_of(self.every)
    }
    pub(crate) fn push(&mut self, row: Vec<f64>) {
        self.rows.push(row);
    }
    /// Column labels.
    pub fn labels(&self) -> Vec<String> {
        self.items.iter().map(|i| i.label()).collect()
    }
    /// The history as CSV text.
    pub fn to_csv(&self) -> String {
        let mut s = self.labels().join(",");
        s.push('\n');
        for r in &self.rows {
            let line: Vec<String> = r.iter().map(|v| format!("{v:e}")).collect();
            s.push_str(&line.join(","));
            s.push('\n');
        }
        s
    }
}
