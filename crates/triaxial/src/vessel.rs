//! The vessel inside a model: which walls are the platens and which the lateral walls, the
//! current dimensions from the wall positions, wall-based stresses, and the three measurement
//! spheres along the specimen axis.

use dem_core::{Model, WallShape};
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::spec::Vessel;

/// The shape of the vessel in the model and its wall indices.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum VesselWalls {
    /// Six planes: `x_lo, x_hi, y_lo, y_hi, z_lo, z_hi` at `first..first + 6`.
    Cuboid {
        /// Index of `x_lo`.
        first: usize,
    },
    /// `lateral`, `bottom`, `top` at `first..first + 3`.
    Cylinder {
        /// Index of `lateral`.
        first: usize,
    },
}

/// Current dimensions of the vessel (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Dimensions {
    /// Width (x) of a cuboid, or the diameter of a cylinder.
    pub width: f64,
    /// Depth (y) of a cuboid, or the diameter of a cylinder.
    pub depth: f64,
    /// Height (z), platen to platen.
    pub height: f64,
    /// True for a cylinder.
    pub cylinder: bool,
}

impl Dimensions {
    /// The enclosed volume (m³).
    pub fn volume(&self) -> f64 {
        if self.cylinder {
            std::f64::consts::PI * 0.25 * self.width * self.width * self.height
        } else {
            self.width * self.depth * self.height
        }
    }
    /// The smallest lateral dimension (m).
    pub fn lateral(&self) -> f64 {
        self.width.min(self.depth)
    }
}

fn plane_coord(model: &Model, w: usize, axis: usize) -> f64 {
    match &model.walls()[w].shape {
        WallShape::Plane { point, .. } => point[axis],
        _ => f64::NAN,
    }
}

impl VesselWalls {
    /// Adds the vessel's walls (group `"wall"`), centred at the origin.
    ///
    /// # Errors
    /// dem-core's, for a bad size.
    pub fn add(model: &mut Model, vessel: &Vessel) -> Result<Self> {
        let first = model.walls().len();
        match vessel {
            Vessel::Cuboid { size, .. } => {
                let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
                model.add_cuboid_vessel([-h[0], -h[1], -h[2]], h)?;
                Ok(VesselWalls::Cuboid { first })
            }
            Vessel::Cylinder {
                diameter, height, ..
            } => {
                model.add_cylinder_vessel(
                    [0.0, 0.0],
                    diameter / 2.0,
                    -height / 2.0,
                    height / 2.0,
                )?;
                Ok(VesselWalls::Cylinder { first })
            }
        }
    }

    /// Every wall index of the vessel.
    pub fn all(&self) -> Vec<usize> {
        match *self {
            VesselWalls::Cuboid { first } => (first..first + 6).collect(),
            VesselWalls::Cylinder { first } => (first..first + 3).collect(),
        }
    }

    /// The lateral walls (servoed to the confinement in a test).
    pub fn lateral(&self) -> Vec<usize> {
        match *self {
            VesselWalls::Cuboid { first } => (first..first + 4).collect(),
            VesselWalls::Cylinder { first } => vec![first],
        }
    }

    /// The bottom and top platens.
    pub fn platens(&self) -> [usize; 2] {
        match *self {
            VesselWalls::Cuboid { first } => [first + 4, first + 5],
            VesselWalls::Cylinder { first } => [first + 1, first + 2],
        }
    }

    /// The current dimensions from the wall positions.
    pub fn dimensions(&self, model: &Model) -> Dimensions {
        let [b, t] = self.platens();
        let height = plane_coord(model, t, 2) - plane_coord(model, b, 2);
        match *self {
            VesselWalls::Cuboid { first } => Dimensions {
                width: plane_coord(model, first + 1, 0) - plane_coord(model, first, 0),
                depth: plane_coord(model, first + 3, 1) - plane_coord(model, first + 2, 1),
                height,
                cylinder: false,
            },
            VesselWalls::Cylinder { first } => {
                let r = match model.walls()[first].shape {
                    WallShape::Cylinder { radius, .. } => radius,
                    _ => f64::NAN,
                };
                Dimensions {
                    width: 2.0 * r,
                    depth: 2.0 * r,
                    height,
                    cylinder: true,
                }
            }
        }
    }

    /// Mean normal stress on the platens (Pa), compression positive.
    pub fn axial_stress(&self, model: &Model) -> f64 {
        let [b, t] = self.platens();
        0.5 * (model.wall_stress(b) + model.wall_stress(t))
    }

    /// Mean normal stress on the lateral walls (Pa), compression positive.
    pub fn lateral_stress(&self, model: &Model) -> f64 {
        let l = self.lateral();
        l.iter().map(|&w| model.wall_stress(w)).sum::<f64>() / l.len() as f64
    }

    /// The wall-based mean stress (Pa), compression positive: (σ_a + 2 σ_l) / 3.
    pub fn mean_stress(&self, model: &Model) -> f64 {
        (self.axial_stress(model) + 2.0 * self.lateral_stress(model)) / 3.0
    }

    /// Every vessel wall's stress (Pa), compression positive.
    pub fn wall_stresses(&self, model: &Model) -> Vec<f64> {
        self.all().iter().map(|&w| model.wall_stress(w)).collect()
    }

    /// The wall names.
    pub fn names(&self, model: &Model) -> Vec<String> {
        self.all()
            .iter()
            .map(|&w| model.walls()[w].name.clone())
            .collect()
    }
}

/// The three measurement spheres along the specimen axis (memo footnote 14, "three spherical
/// measurement regions placed symmetrically along the axis of the largest vessel dimension";
/// the memo gives no radius or spacing, so this is our choice): radius r = 0.4 · min(W, H/2)
/// with W the smallest lateral dimension and H the height, centred on the axis at the middle
/// and at ±(H/2 − 1.25 r), so the end spheres stay 0.25 r clear of the platens and 0.1 W of the
/// lateral walls. For the AG vessel at the end of genesis (≈ 112 × 112 × 224 mm) that is
/// r ≈ 45 mm at z = 0, ±56 mm. Taken at the current dimensions.
pub fn measurement_spheres(d: &Dimensions) -> ([f64; 3], f64) {
    let r = 0.4 * d.lateral().min(0.5 * d.height);
    let z = 0.5 * d.height - 1.25 * r;
    ([-z, 0.0, z], r)
}

/// What the three spheres measure, averaged (compression positive).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SphereAverage {
    /// Porosity (mean of the three).
    pub porosity: f64,
    /// Each sphere's porosity, bottom to top.
    pub porosities: [f64; 3],
    /// Mean stress −tr(σ)/3 (Pa), compression positive.
    pub mean_stress: f64,
    /// Deviator stress σ_zz − (σ_xx + σ_yy)/2, compression positive (Pa).
    pub deviator_stress: f64,
    /// Coordination number.
    pub coordination: f64,
    /// The spheres' radius (m).
    pub radius: f64,
    /// Their centres' z (m).
    pub centres_z: [f64; 3],
}

/// Measures the three spheres of [`measurement_spheres`] at the current dimensions. The centre
/// of the vessel is where its platens and lateral walls put it (the vessel may drift a little
/// as the servos move the walls).
///
/// # Errors
/// dem-core's (it should not fail for a vessel of positive size).
pub fn measure_spheres(model: &Model, walls: &VesselWalls) -> Result<SphereAverage> {
    let d = walls.dimensions(model);
    let c = vessel_centre(model, walls);
    let (zs, r) = measurement_spheres(&d);
    let mut out = SphereAverage {
        porosity: 0.0,
        porosities: [0.0; 3],
        mean_stress: 0.0,
        deviator_stress: 0.0,
        coordination: 0.0,
        radius: r,
        centres_z: [c[2] + zs[0], c[2] + zs[1], c[2] + zs[2]],
    };
    for (k, z) in zs.iter().enumerate() {
        let m = model.measure([c[0], c[1], c[2] + z], r)?;
        out.porosities[k] = m.porosity;
        let s = m.stress;
        out.mean_stress -= (s[0][0] + s[1][1] + s[2][2]) / 9.0;
        out.deviator_stress -= (s[2][2] - 0.5 * (s[0][0] + s[1][1])) / 3.0;
        out.coordination += m.coordination / 3.0;
    }
    out.porosity = out.porosities.iter().sum::<f64>() / 3.0;
    Ok(out)
}

/// The centre of the vessel (m) from its walls.
pub fn vessel_centre(model: &Model, walls: &VesselWalls) -> [f64; 3] {
    let [b, t] = walls.platens();
    let zc = 0.5 * (plane_coord(model, b, 2) + plane_coord(model, t, 2));
    match *walls {
        VesselWalls::Cuboid { first } => [
            0.5 * (plane_coord(model, first, 0) + plane_coord(model, first + 1, 0)),
            0.5 * (plane_coord(model, first + 2, 1) + plane_coord(model, first + 3, 1)),
            zc,
        ],
        VesselWalls::Cylinder { first } => match model.walls()[first].shape {
            WallShape::Cylinder { base, .. } => [base[0], base[1], zc],
            _ => [0.0, 0.0, zc],
        },
    }
}
