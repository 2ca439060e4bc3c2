//! The energy bookkeeping types: what the model accumulates (works and dissipations) and the
//! report with the balance check ([`crate::Model::energies`]).

use serde::{Deserialize, Serialize};

/// Energies accumulated since the model was created (J). Tracked only with
/// `SimParams::energy_tracking`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Energies {
    /// Work done by gravity and applied loads on the balls.
    pub body_work: f64,
    /// Work done by the walls on the balls.
    pub boundary_work: f64,
    /// Energy dissipated by local damping.
    pub local_damping: f64,
    /// Energy dissipated by friction slip.
    pub slip: f64,
    /// Energy dissipated by contact dashpots.
    pub dashpot: f64,
}

/// An energy report with the balance check.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct EnergyReport {
    /// Kinetic energy now.
    pub kinetic: f64,
    /// Strain energy in contacts and bonds now.
    pub strain: f64,
    /// The accumulated works and dissipations.
    pub accumulated: Energies,
    /// (kinetic + strain + dissipated) − (body work + boundary work): constant when the balance
    /// holds (its value at the start is the initial kinetic + strain energy).
    pub balance: f64,
}
