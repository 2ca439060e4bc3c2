//! Falling weight deflectometer (FWD) simulation: the surface deflection basin under a circular plate load,
//! the AREA parameter (Braun Intertec report, Eq. 1, report lines 1186-1190) and the impulse stiffness modulus.
//!
//! Surface points need only the surface value of the vertical-displacement kernel, which the upward impedance
//! sweep alone gives (the private `kernel` module); with the top layer's half-space part in closed form the rest decays
//! like exp(−2 m h₀). [`BasinPlan`] keeps the quadrature and the Bessel factors of a fixed load and sensor
//! set, so that repeated basins (backcalculation) cost one sweep per node and a dot product per sensor.

use crate::error::{Result, ensure};
use crate::halfspace::half_space_response;
use crate::kernel::{self, LayerConsts};
use crate::solver::{Accuracy, Grid};
use crate::special::bessel_j0_j1;
use crate::structure::Structure;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Default FWD load: 40 kN (9 kips).
pub const DEFAULT_FWD_LOAD_N: f64 = 40e3;
/// Default plate radius: 150 mm (300 mm plate).
pub const DEFAULT_PLATE_RADIUS_M: f64 = 0.150;
/// Default sensor offsets (m): 0, 203, 305, 457, 610, 914, 1219, 1524 mm (0, 8, 12, 18, 24, 36, 48, 60 in).
pub const DEFAULT_OFFSETS_M: [f64; 8] = [0.0, 0.203, 0.305, 0.457, 0.610, 0.914, 1.219, 1.524];

/// An FWD test set-up: plate load, plate radius and sensor offsets (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct FwdTest {
    /// Peak plate load (N).
    pub load: f64,
    /// Plate radius (m).
    pub plate_radius: f64,
    /// Radial offsets of the sensors from the plate centre (m), ≥ 0.
    pub offsets: Vec<f64>,
}

impl Default for FwdTest {
    fn default() -> Self {
        Self {
            load: DEFAULT_FWD_LOAD_N,
            plate_radius: DEFAULT_PLATE_RADIUS_M,
            offsets: DEFAULT_OFFSETS_M.to_vec(),
        }
    }
}

impl FwdTest {
    /// Checks the fields.
    pub fn validate(&self) -> Result<()> {
        ensure!(
            self.load.is_finite() && self.load > 0.0,
            "fwd.load",
            format!("{} N", self.load),
            "must be finite and > 0"
        );
        ensure!(
            self.plate_radius.is_finite() && self.plate_radius > 0.0,
            "fwd.plate_radius",
            format!("{} m", self.plate_radius),
            "must be finite and > 0"
        );
        ensure!(
            !self.offsets.is_empty(),
            "fwd.offsets",
            "[]",
            "at least one sensor"
        );
        for (i, &r) in self.offsets.iter().enumerate() {
            ensure!(
                r.is_finite() && r >= 0.0,
                format!("fwd.offsets[{i}]"),
                format!("{r} m"),
                "must be finite and >= 0"
            );
        }
        Ok(())
    }

    /// Plate pressure q = F / (π a²) (Pa).
    pub fn pressure(&self) -> f64 {
        self.load / (std::f64::consts::PI * self.plate_radius * self.plate_radius)
    }
}

/// A deflection basin: sensor offsets (m) and surface deflections (m, positive down).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Basin {
    /// Sensor offsets from the load centre (m).
    pub offsets: Vec<f64>,
    /// Deflections (m), positive downward.
    pub deflections: Vec<f64>,
}

/// Offsets within this distance (m) count as the 0, 12, 24, 36 in sensors of the AREA parameter.
const AREA_SENSOR_TOLERANCE_M: f64 = 0.006;

impl Basin {
    /// Deflection at the sensor nearest to `offset` (m) if one lies within 6 mm of it.
    fn at(&self, offset: f64) -> Option<f64> {
        self.offsets
            .iter()
            .zip(&self.deflections)
            .filter(|(o, _)| (**o - offset).abs() <= AREA_SENSOR_TOLERANCE_M)
            .min_by(|a, b| (a.0 - offset).abs().total_cmp(&(b.0 - offset).abs()))
            .map(|(_, d)| *d)
    }

    /// AREA parameter (inches), Braun report Eq. 1: AREA = 6 (D0 + 2 D12 + 2 D24 + D36) / D0 with the deflections
    /// at 0, 12, 24 and 36 in (0, 305, 610, 914 mm). Needs sensors within 6 mm of those offsets.
    pub fn area_in(&self) -> Result<f64> {
        let mut d = [0.0; 4];
        for (k, off) in [0.0, 0.3048, 0.6096, 0.9144].into_iter().enumerate() {
            d[k] = self.at(off).ok_or_else(|| {
                crate::error::invalid(
                    "basin.offsets",
                    format!("{:?} m", self.offsets),
                    format!(
                        "AREA (Eq. 1) needs a sensor within 6 mm of {:.0} mm",
                        off * 1000.0
                    ),
                )
            })?;
        }
        ensure!(
            d[0] > 0.0,
            "basin.deflections[0]",
            d[0],
            "the centre deflection must be > 0 for AREA"
        );
        Ok(6.0 * (d[0] + 2.0 * d[1] + 2.0 * d[2] + d[3]) / d[0])
    }

    /// Impulse stiffness modulus ISM = load / D0 (N/m), Braun report §C.2 ("normalized test load divided by
    /// the center deflection"). Needs a sensor at the plate centre.
    pub fn impulse_stiffness_modulus(&self, load: f64) -> Result<f64> {
        let d0 = self.at(0.0).ok_or_else(|| {
            crate::error::invalid(
                "basin.offsets",
                format!("{:?} m", self.offsets),
                "ISM needs a sensor at the plate centre",
            )
        })?;
        ensure!(
            d0 > 0.0,
            "basin.deflections[0]",
            d0,
            "the centre deflection must be > 0 for ISM"
        );
        Ok(load / d0)
    }
}

/// Quadrature and Bessel factors for repeated basins with one plate load and one sensor set.
#[derive(Clone, Debug)]
pub struct BasinPlan {
    test: FwdTest,
    grid: Grid,
    /// `bessel[k][n]` = w_n · a J1(m_n a) · J0(m_n r_k) / m_n.
    bessel: Vec<Vec<f64>>,
    /// Thickness of the top layer the plan was built for (m).
    h0: f64,
}

impl BasinPlan {
    /// A plan for structures whose top layer is `top_thickness` (m) thick and whose kernel varies on lengths up
    /// to `length_scale` (m; see [`Structure::length_scale`]).
    pub fn new(
        test: &FwdTest,
        top_thickness: f64,
        length_scale: f64,
        acc: &Accuracy,
    ) -> Result<Self> {
        test.validate()?;
        acc.validate()?;
        ensure!(
            top_thickness > 0.0,
            "top_thickness",
            top_thickness,
            "must be > 0"
        );
        let a = test.plate_radius;
        let r_max = test.offsets.iter().copied().fold(0.0, f64::max);
        let m_cut = if top_thickness.is_finite() {
            acc.decay_e_folds / (2.0 * top_thickness)
        } else {
            0.0
        };
        let l_max = length_scale.max(a);
        crate::solver::check_grid_size(
            m_cut,
            a + r_max,
            acc.nodes_per_panel,
            || "fwd.offsets",
            0.0,
        )?;
        let grid = if m_cut > 0.0 {
            Grid::new(a + r_max, m_cut, l_max, acc.nodes_per_panel)
        } else {
            Grid::default()
        };
        let bessel = test
            .offsets
            .iter()
            .map(|&r| {
                grid.nodes
                    .iter()
                    .zip(&grid.weights)
                    .map(|(&m, &w)| w * a * bessel_j0_j1(m * a).1 * bessel_j0_j1(m * r).0 / m)
                    .collect()
            })
            .collect();
        Ok(Self {
            test: test.clone(),
            grid,
            bessel,
            h0: top_thickness,
        })
    }

    /// A plan fitted to one structure.
    pub fn for_structure(test: &FwdTest, s: &Structure, acc: &Accuracy) -> Result<Self> {
        Self::new(test, s.layers()[0].thickness, s.length_scale(), acc)
    }

    /// The FWD set-up.
    pub fn test(&self) -> &FwdTest {
        &self.test
    }

    /// Surface deflections (m) of `s` at the plan's sensors. `s`'s top layer must be the plan's thickness.
    pub fn deflections(&self, s: &Structure) -> Result<Vec<f64>> {
        let h0 = s.layers()[0].thickness;
        ensure!(
            (h0 - self.h0).abs() <= 1e-12 * self.h0.max(1.0)
                || (h0.is_infinite() && self.h0.is_infinite()),
            "structure.layers[0].thickness",
            format!("{h0} m"),
            format!("must equal the plan's top-layer thickness {} m", self.h0)
        );
        let consts = LayerConsts::for_structure(s);
        let top = &s.layers()[0];
        let nu0 = top.poisson;
        let rem: Vec<f64> = if s.len() > 1 {
            self.grid
                .nodes
                .iter()
                .map(|&m| {
                    kernel::surface_deflection(&consts, s.interfaces(), m) - 2.0 * (1.0 - nu0)
                })
                .collect()
        } else {
            Vec::new()
        };
        let q = self.test.pressure();
        let a = self.test.plate_radius;
        let mu0 = top.shear_modulus();
        Ok(self
            .test
            .offsets
            .iter()
            .zip(&self.bessel)
            .map(|(&r, b)| {
                let closed = half_space_response(q, a, top.modulus, nu0, r, 0.0).w;
                let integral: f64 = b.iter().zip(&rem).map(|(bk, wk)| bk * wk).sum();
                closed + q / (2.0 * mu0) * integral
            })
            .collect())
    }

    /// The basin of `s`.
    pub fn basin(&self, s: &Structure) -> Result<Basin> {
        Ok(Basin {
            offsets: self.test.offsets.clone(),
            deflections: self.deflections(s)?,
        })
    }
}

/// Simulates an FWD test on `s` (default accuracy).
///
/// ```
/// use lea::{Layer, Structure, fwd::{FwdTest, simulate}};
/// let s = Structure::new(vec![Layer::new(0.1143, 4.4e9, 0.35), Layer::new(0.2286, 4.0e8, 0.40), Layer::half_space(2.0e7, 0.45)])?;
/// let basin = simulate(&s, &FwdTest::default())?;
/// assert!(basin.deflections[0] > basin.deflections[7]);
/// let area = basin.area_in()?; // inches, between 11.1 (one layer) and 36
/// assert!(area > 11.0 && area < 36.0);
/// # Ok::<(), lea::Error>(())
/// ```
pub fn simulate(s: &Structure, test: &FwdTest) -> Result<Basin> {
    BasinPlan::for_structure(test, s, &Accuracy::default())?.basin(s)
}

/// FWD basins of many structures in parallel, in order.
pub fn simulate_many(
    structures: &[Structure],
    test: &FwdTest,
    acc: &Accuracy,
) -> Result<Vec<Basin>> {
    structures
        .par_iter()
        .map(|s| BasinPlan::for_structure(test, s, acc)?.basin(s))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::{Interface, Layer};
    use crate::{CircularLoad, Point, responses};

    #[test]
    fn basin_path_equals_general_solver() {
        let s = Structure::with_interfaces(
            vec![
                Layer::new(0.1143, 5e9, 0.35),
                Layer::new(0.2286, 8e8, 0.4),
                Layer::new(0.6096, 4e7, 0.45),
                Layer::half_space(5e9, 0.45),
            ],
            vec![
                Interface::Bonded,
                Interface::Frictionless,
                Interface::Bonded,
            ],
        )
        .unwrap();
        let t = FwdTest::default();
        let b = simulate(&s, &t).unwrap();
        let load = CircularLoad::from_force(t.load, t.plate_radius, 0.0, 0.0).unwrap();
        let pts: Vec<Point> = t.offsets.iter().map(|&r| Point::new(r, 0.0, 0.0)).collect();
        let r = responses(&s, &[load], &pts).unwrap();
        for (d, p) in b.deflections.iter().zip(&r) {
            assert!(
                (d - p.deflection()).abs() < 1e-10 * d.abs(),
                "{d} vs {}",
                p.deflection()
            );
        }
    }

    #[test]
    fn area_of_a_half_space_is_about_11() {
        // For a homogeneous half-space AREA ≈ 11.1 in (far-field 1/r decay); a check of Eq. 1's arithmetic.
        let s = Structure::new(vec![Layer::half_space(1e8, 0.5 - 1e-9)]).unwrap();
        let b = simulate(&s, &FwdTest::default()).unwrap();
        let area = b.area_in().unwrap();
        assert!((10.5..11.5).contains(&area), "{area}");
        let bad = Basin {
            offsets: vec![0.0, 0.2],
            deflections: vec![1e-4, 5e-5],
        };
        let e = bad.area_in().unwrap_err().to_string();
        assert!(e.contains("basin.offsets") && e.contains("305 mm"), "{e}");
    }
}
