//! # dem-core
//!
//! The discrete-element engine of pavegrid: spheres ("balls"), analytic walls, contacts with the
//! linear, hill (Hertz-Mindlin + dashpots + friction + liquid-bridge suction) and linear
//! parallel-bond models, PFC local damping, servo-controlled walls, measurement, HDF5
//! checkpoints and VTK output. Everything in pavegrid (the geogrid, genesis, triaxial tests, gain
//! factors) stands on it.
//!
//! Contact laws follow the Itasca memos in the reference report (hill memo, Eq. 7-21; PFC linear
//! and linear parallel-bond models). The hot loop is structure-of-arrays, runs in parallel with
//! rayon, and gives bitwise-identical results for any thread count.
//!
//! ```
//! use dem_core::{Model, SimParams, BallSpec, Fixity, contact_model::{ModelProps, LinearProps}};
//! // Two granite grains (hill memo §2.1) with the linear model: E* = 29 GPa, κ* = 1.
//! let mut m = Model::new(SimParams { time_step: dem_core::TimeStep::Fixed(1e-6), ..Default::default() }).unwrap();
//! let bottom = m.add_ball(&BallSpec::new([0.0, 0.0, 0.0], 7.5e-3, 2650.0)).unwrap();
//! let top = m.add_ball(&BallSpec::new([0.0, 0.0, 12.5e-3], 5.0e-3, 2650.0)).unwrap();
//! m.set_contact_model("ball", "ball", ModelProps::Linear(LinearProps::new(29e9, 1.0).friction(0.4))).unwrap();
//! m.set_fixity(bottom, Fixity::ALL).unwrap();
//! m.set_fixity(top, Fixity::ALL).unwrap();
//! m.set_velocity(top, [0.0, 0.0, -0.1]).unwrap();   // 0.1 mm in 1000 steps of 1 µs
//! m.cycle(1000).unwrap();
//! let c = m.contact_between(bottom, top).unwrap().unwrap();
//! assert!((c.get("normal_force").unwrap() / -1.8221e4 - 1.0).abs() < 1e-4);
//! ```
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod body;
pub mod checkpoint;
pub mod clump;
pub mod contact;
pub mod contact_model;
mod detect;
pub mod energy;
pub mod error;
pub mod generate;
pub mod history;
pub mod math;
pub mod measure;
pub mod mesh;
mod model;
pub mod params;
pub mod rng;
pub mod scenario;
pub mod servo;
pub mod validation;
pub mod vtk;
pub mod wall;

pub use body::{BallSpec, BallStore, Fixity};
pub use contact_model::{Assignment, AssignmentTable, ModelProps};
pub use error::{Error, Instability, Result};
pub use history::{History, HistoryItem};
pub use measure::{ContactView, Energies, EnergyReport, Measurement};
pub use model::{ClumpSpec, Model, Progress, Stage, StageTimes};
pub use params::{SimParams, TimeStep};
pub use servo::MeshServo;
pub use servo::Servo;
pub use wall::{AreaRule, Wall, WallShape};

/// Writes `bytes` to `path` atomically: a temporary file beside it, then a rename, so a failed
/// write never leaves a truncated file and never destroys the previous one.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let tmp = tmp_path(path);
    let io = |e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    };
    {
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(bytes).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(io)
}

pub(crate) fn tmp_path(path: &std::path::Path) -> std::path::PathBuf {
    let mut name = path
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(format!(".tmp{}", std::process::id()));
    path.with_file_name(name)
}
