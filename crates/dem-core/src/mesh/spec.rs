//! A mesh wall described by data (a TOML scenario's `[[mesh_walls]]`, Python's
//! `Model.add_mesh_wall`): where the mesh comes from, how it is placed, its group and motion.

use super::{MeshWall, WeldTolerance};
use crate::Model;
use crate::error::{Error, Result, check_finite3};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A mesh wall: a file (`.stl` binary or ASCII, `.obj`) or vertices and triangles, placed by a
/// rotation about the origin then a translation, in a contact group, with a rigid motion.
///
/// ```toml
/// [[mesh_walls]]
/// name = "plate"
/// group = "plate"
/// file = "plate.stl"          # or: vertices = [[x, y, z], …], triangles = [[i, j, k], …]
/// translation = [0.0, 0.0, 0.1]
/// velocity = [0.0, 0.0, -0.01]
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshWallSpec {
    /// Name (unique among the mesh walls).
    pub name: String,
    /// Contact group (default `"wall"`, as plane walls).
    #[serde(default = "default_group")]
    pub group: String,
    /// A mesh file (relative paths: to the scenario file). Give this or `vertices` +
    /// `triangles`.
    #[serde(default)]
    pub file: Option<PathBuf>,
    /// Vertices (m), in the mesh's own frame.
    #[serde(default)]
    pub vertices: Vec<[f64; 3]>,
    /// Triangles: indices into `vertices`.
    #[serde(default)]
    pub triangles: Vec<[u32; 3]>,
    /// Vertices closer than this (m) are welded into one; default 1e-7 of the bounding box's
    /// diagonal.
    #[serde(default)]
    pub weld_tolerance: Option<f64>,
    /// Smooth-crease angle (degrees, [0, 90); default 20; see [`MeshWall::set_smooth_angle`]).
    #[serde(default)]
    pub smooth_angle: Option<f64>,
    /// Rotation placing the mesh: axis × angle (degrees), about the origin of its frame.
    #[serde(default)]
    pub rotation_deg: [f64; 3],
    /// Translation placing the mesh (m), after the rotation.
    #[serde(default)]
    pub translation: [f64; 3],
    /// Velocity (m/s).
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Angular velocity (rad/s) about `about`.
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    /// Reference point (world, m): centre of rotation and of the reported moment; default the
    /// mean of the placed vertices.
    #[serde(default)]
    pub about: Option<[f64; 3]>,
}

fn default_group() -> String {
    "wall".into()
}

impl MeshWallSpec {
    /// A mesh wall from a file, in group `"wall"`, unmoved and at rest.
    pub fn from_file(name: &str, file: impl Into<PathBuf>) -> Self {
        MeshWallSpec {
            file: Some(file.into()),
            ..Self::from_arrays(name, Vec::new(), Vec::new())
        }
    }

    /// A mesh wall from vertices and triangles, in group `"wall"`, unmoved and at rest.
    pub fn from_arrays(name: &str, vertices: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Self {
        MeshWallSpec {
            name: name.into(),
            group: default_group(),
            file: None,
            vertices,
            triangles,
            weld_tolerance: None,
            smooth_angle: None,
            rotation_deg: [0.0; 3],
            translation: [0.0; 3],
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
            about: None,
        }
    }

    /// Reads or builds the mesh and places it; `at` names the spec in errors (e.g.
    /// `mesh_walls[0]`).
    pub fn build(&self, at: &str) -> Result<MeshWall> {
        let tol = match self.weld_tolerance {
            None => WeldTolerance::default(),
            Some(t) if t.is_finite() && t >= 0.0 => WeldTolerance::Absolute(t),
            Some(t) => {
                return Err(Error::invalid(
                    format!("{at}.weld_tolerance"),
                    t,
                    "must be finite and >= 0 (m)",
                ));
            }
        };
        let mut w = match (
            &self.file,
            self.vertices.is_empty() && self.triangles.is_empty(),
        ) {
            (Some(path), true) => MeshWall::read(path, tol)?,
            (None, false) => MeshWall::from_arrays(at, &self.vertices, &self.triangles, tol)?,
            (Some(_), false) => {
                return Err(Error::invalid(
                    format!("{at}.file"),
                    "a file and vertices/triangles",
                    "give either a file or vertices and triangles, not both",
                ));
            }
            (None, true) => {
                return Err(Error::invalid(
                    format!("{at}.file"),
                    "none",
                    "give a mesh file or vertices and triangles",
                ));
            }
        };
        if let Some(a) = self.smooth_angle {
            w.set_smooth_angle(a).map_err(|_| {
                Error::invalid(
                    format!("{at}.smooth_angle"),
                    a,
                    "must be in [0, 90) degrees",
                )
            })?;
        }
        check_finite3(&format!("{at}.rotation_deg"), self.rotation_deg)?;
        check_finite3(&format!("{at}.translation"), self.translation)?;
        let rv = self.rotation_deg.map(f64::to_radians);
        w.set_pose(Isometry3::from_parts(
            Translation3::from(crate::math::v3(self.translation)),
            UnitQuaternion::from_scaled_axis(crate::math::v3(rv)),
        ));
        Ok(w)
    }

    /// Builds the mesh and adds it to `m` with its group and motion; returns its index among
    /// the mesh walls.
    pub fn add_to(&self, m: &mut Model, at: &str) -> Result<usize> {
        let w = self.build(at)?;
        check_motion(at, self.velocity, self.angular_velocity, self.about)?;
        let k = m.add_mesh_wall(&self.name, &self.group, w)?;
        m.set_mesh_motion(&self.name, self.velocity, self.angular_velocity, self.about)?;
        Ok(k)
    }
}

/// Checks a mesh wall's motion (every component finite), naming `at.velocity`,
/// `at.angular_velocity` or `at.about`.
pub(crate) fn check_motion(
    at: &str,
    velocity: [f64; 3],
    angular_velocity: [f64; 3],
    about: Option<[f64; 3]>,
) -> Result<()> {
    check_finite3(&format!("{at}.velocity"), velocity)?;
    check_finite3(&format!("{at}.angular_velocity"), angular_velocity)?;
    if let Some(q) = about {
        check_finite3(&format!("{at}.about"), q)?;
    }
    Ok(())
}

/// A mesh wall's motion set at the start of a stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshMotion {
    /// Mesh wall name.
    pub mesh: String,
    /// Velocity (m/s).
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Angular velocity (rad/s) about `about`.
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    /// Reference point (world, m); default: keep the current one.
    #[serde(default)]
    pub about: Option<[f64; 3]>,
}

impl MeshMotion {
    /// Checks the motion (every component finite); `at` names it in errors.
    pub fn validate(&self, at: &str) -> Result<()> {
        check_motion(at, self.velocity, self.angular_velocity, self.about)
    }
}
