//! The specimen file: one schema for Rust, TOML, the CLI and Python.
//!
//! ```toml
//! name = "ag"
//! [vessel]            # polyaxial cuboid centred at the origin, or shape = "cylinder"
//! shape = "cuboid"
//! size = [0.12, 0.12, 0.24]
//! effective_modulus = 500e6
//! [material]
//! gradation = { type = "preset", name = "ag" }
//! [material.contact]
//! model = "hill"
//! [packing]
//! material_pressure = 1e6
//! [grid]              # optional
//! preset = "ss20"
//! [moisture]          # optional: applied after genesis, before the test
//! suction = 20e3
//! gap = 3e-3
//! [test]
//! confinement = 1e6
//! cycles = [{ axial_strain = 0.01 }]
//! ```
//!
//! Every key is checked (an unknown key is an error naming it) and every value validated by
//! [`SpecimenSpec::validate`], whose messages name the key path and the allowed range.

use geogrid::GridSetSpec;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, check_in, check_non_negative, check_positive};
use crate::gradation::Gradation;
use crate::shape::GrainShape;

/// The material vessel, centred at the origin with its axis along z.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Vessel {
    /// A polyaxial cuboid of six frictionless servo walls.
    Cuboid {
        /// Initial width (x), depth (y) and height (z) (m).
        size: [f64; 3],
        /// E*, effective modulus of the grain-wall (and grid-wall) linear contacts (Pa)
        /// (default: 500 MPa, memo line 2389).
        #[serde(default = "vessel_modulus")]
        effective_modulus: f64,
    },
    /// A cylinder: a lateral wall servoed radially and two platens.
    Cylinder {
        /// Initial diameter (m).
        diameter: f64,
        /// Initial height (m).
        height: f64,
        /// E*, effective modulus of the grain-wall linear contacts (Pa) (default: 500 MPa).
        #[serde(default = "vessel_modulus")]
        effective_modulus: f64,
    },
}

fn vessel_modulus() -> f64 {
    500e6
}

impl Vessel {
    /// Multiplies the initial dimensions by `factor` (the grains keep their sizes): a smaller or
    /// larger specimen of the same material, as the reduced-size tests use.
    pub fn scale(&mut self, factor: f64) {
        match self {
            Vessel::Cuboid { size, .. } => size.iter_mut().for_each(|x| *x *= factor),
            Vessel::Cylinder {
                diameter, height, ..
            } => {
                *diameter *= factor;
                *height *= factor;
            }
        }
    }

    /// The initial volume (m³).
    pub fn volume(&self) -> f64 {
        match self {
            Vessel::Cuboid { size, .. } => size[0] * size[1] * size[2],
            Vessel::Cylinder {
                diameter, height, ..
            } => std::f64::consts::PI * 0.25 * diameter * diameter * height,
        }
    }
    /// The initial height (m).
    pub fn height(&self) -> f64 {
        match self {
            Vessel::Cuboid { size, .. } => size[2],
            Vessel::Cylinder { height, .. } => *height,
        }
    }
    /// The smallest lateral dimension (width or diameter) (m).
    pub fn width(&self) -> f64 {
        match self {
            Vessel::Cuboid { size, .. } => size[0].min(size[1]),
            Vessel::Cylinder { diameter, .. } => *diameter,
        }
    }
    /// E* of the wall contacts (Pa).
    pub fn effective_modulus(&self) -> f64 {
        match self {
            Vessel::Cuboid {
                effective_modulus, ..
            }
            | Vessel::Cylinder {
                effective_modulus, ..
            } => *effective_modulus,
        }
    }
    fn validate(&self) -> Result<()> {
        match self {
            Vessel::Cuboid { size, .. } => {
                for (k, s) in size.iter().enumerate() {
                    check_positive(&format!("vessel.size[{k}]"), *s, " m")?;
                }
            }
            Vessel::Cylinder {
                diameter, height, ..
            } => {
                check_positive("vessel.diameter", *diameter, " m")?;
                check_positive("vessel.height", *height, " m")?;
            }
        }
        check_positive("vessel.effective_modulus", self.effective_modulus(), " Pa")
    }
}

/// The grain-grain contact model of the material.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum GrainContact {
    /// The hill model (Hertz-Mindlin with dashpots and a liquid bridge; hill memo Table 2).
    Hill {
        /// E_g, grain Young's modulus (Pa) (default: 29 GPa, granite, memo line 2431).
        #[serde(default = "granite_e")]
        young_modulus: f64,
        /// ν_g, grain Poisson's ratio (default: 0.15).
        #[serde(default = "granite_nu")]
        poisson_ratio: f64,
        /// α_h, the damping constant in [0, 1] (default: 0, quasi-static by local damping).
        #[serde(default)]
        damping_constant: f64,
    },
    /// The linear model with deformability E*, κ* (hill memo §2.3's linear material).
    Linear {
        /// E*, effective modulus (Pa) (default: 500 MPa).
        #[serde(default = "vessel_modulus")]
        effective_modulus: f64,
        /// κ*, normal-to-shear stiffness ratio (default: 1.5).
        #[serde(default = "kappa_linear")]
        stiffness_ratio: f64,
    },
}

fn granite_e() -> f64 {
    29e9
}
fn granite_nu() -> f64 {
    0.15
}
fn kappa_linear() -> f64 {
    1.5
}

impl Default for GrainContact {
    fn default() -> Self {
        GrainContact::Hill {
            young_modulus: granite_e(),
            poisson_ratio: granite_nu(),
            damping_constant: 0.0,
        }
    }
}

/// The grains.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// The grain-size distribution (`{ type = "preset", name = "ag" }`, `"uniform"`, `"bins"`,
    /// `"sieve"`).
    pub gradation: GradationChoice,
    /// ρ_v, grain density (kg/m³) (default: 2650).
    #[serde(default = "density")]
    pub density: f64,
    /// μ, the final grain-grain friction coefficient (default: 0.4).
    #[serde(default = "friction")]
    pub friction: f64,
    /// α, local-damping factor of the grains in [0, 1] (default: 0.7).
    #[serde(default = "damping")]
    pub local_damping: f64,
    /// The grain-grain contact model (default: hill, granite).
    #[serde(default)]
    pub contact: GrainContact,
    /// The grains' shape: spheres (default), clumps of one template
    /// (`{ type = "clump", pebbles = [[x, y, z, r], ...] }`) or of a template per gradation bin,
    /// largest bin first (`{ type = "clumps_by_bin", templates = [[[x, y, z, r], ...], ...] }`);
    /// see [`crate::shape`].
    #[serde(default, skip_serializing_if = "GrainShape::is_sphere")]
    pub shape: GrainShape,
}

fn density() -> f64 {
    2650.0
}
fn friction() -> f64 {
    0.4
}
fn damping() -> f64 {
    0.7
}

/// A gradation by preset name or written out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum GradationChoice {
    /// One of [`crate::gradation::PRESETS`].
    Preset {
        /// The preset's name.
        name: String,
    },
    /// Uniform by number (see [`Gradation::Uniform`]).
    Uniform {
        /// Smallest diameter (m).
        d_min: f64,
        /// Largest diameter (m).
        d_max: f64,
    },
    /// Bins (see [`Gradation::Bins`]).
    Bins {
        /// The bins.
        bins: Vec<crate::gradation::Bin>,
    },
    /// A sieve curve (see [`Gradation::Sieve`]).
    Sieve {
        /// Sieve openings (m), increasing.
        sizes: Vec<f64>,
        /// Percent passing at each.
        passing: Vec<f64>,
        /// Lower cut-off (m).
        cutoff: f64,
        /// Fines below the cut-off: lump (default) or drop.
        #[serde(default)]
        fines: crate::gradation::Fines,
    },
}

impl GradationChoice {
    /// The distribution.
    ///
    /// # Errors
    /// An unknown preset name.
    pub fn resolve(&self) -> Result<Gradation> {
        Ok(match self {
            GradationChoice::Preset { name } => Gradation::preset(name)?,
            GradationChoice::Uniform { d_min, d_max } => Gradation::Uniform {
                d_min: *d_min,
                d_max: *d_max,
            },
            GradationChoice::Bins { bins } => Gradation::Bins { bins: bins.clone() },
            GradationChoice::Sieve {
                sizes,
                passing,
                cutoff,
                fines,
            } => Gradation::Sieve {
                sizes: sizes.clone(),
                passing: passing.clone(),
                cutoff: *cutoff,
                fines: *fines,
            },
        })
    }
}

/// S_RN when none is given: the packing seed of every preset and of [`PackingSpec::default`], and the
/// seed of Python's `pavegrid.triaxial.sample_gradation` when `seed` is left out.
pub const DEFAULT_SEED: u64 = 10001;

/// The packing phase (memo Table 2, packing group).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PackingSpec {
    /// S_RN, seed of the grain cloud (default: 10001).
    pub seed: u64,
    /// P_m, material pressure (Pa) (default: 1 MPa).
    pub material_pressure: f64,
    /// ε_p, relative wall-pressure tolerance: every wall within ε_p P_m (default: 1e-2).
    pub pressure_tolerance: f64,
    /// ε_lim, static-equilibrium limit on the unbalanced-force ratio (mean unbalanced force over
    /// mean contact force) (default: 8e-3).
    pub equilibrium_ratio: f64,
    /// n_lim, the most cycles of each packing step (default: 2e6).
    pub max_cycles: u64,
    /// n_c, grain-cloud porosity, relative to the initial vessel volume, in (0, 1) (default:
    /// 0.58). The grain count N follows: N grains of total volume (1 − n_c) V_vessel.
    pub cloud_porosity: f64,
    /// Draw exactly this many grains instead (n_c is then computed and reported).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub grain_count: Option<usize>,
    /// μ_CA, friction coefficient during confinement application (default: 0, the densest
    /// packing).
    pub packing_friction: f64,
    /// v_lim, the cap on every wall's servo speed (m/s) (default: 1.0).
    pub max_wall_velocity: f64,
    /// α of the wall servos in (0, 1] (default: 0.5).
    pub servo_gain: f64,
    /// Cycles between convergence checks (default: 100).
    pub check_interval: u64,
    /// Refuse a draw of more grains than this (default: 2,000,000).
    pub max_grains: usize,
    /// While the cloud relaxes (step 3), every grain's velocity and spin are set to zero every
    /// this many cycles (PFC's `calm`; 0: never) (default: 10). Without it the energy stored in
    /// the cloud's overlaps flings grains through the fixed grid.
    pub calm_interval: u64,
    /// Cycles between re-estimates of the automatic time step, in genesis and the test, ≥ 1
    /// (default: 1, as PFC). The re-estimate costs about two thirds of a cycle of a specimen, so
    /// 10 runs two to three times faster; it also changes the random realization (measured on
    /// AG seeds 1-3 and 10001 at 0.1 /s: M_r 234, 257, 247, 239 MPa with 1 and 242, 231, 229,
    /// 207 MPa with 10, mean 244 against 227 MPa; porosity 0.377 against 0.373 — within the
    /// seed scatter, but not shown to be free of bias, hence the default).
    pub timestep_interval: u64,
}

impl Default for PackingSpec {
    fn default() -> Self {
        PackingSpec {
            seed: DEFAULT_SEED,
            material_pressure: 1e6,
            pressure_tolerance: 1e-2,
            equilibrium_ratio: 8e-3,
            max_cycles: 2_000_000,
            cloud_porosity: 0.58,
            grain_count: None,
            packing_friction: 0.0,
            max_wall_velocity: 1.0,
            servo_gain: dem_core::servo::DEFAULT_GAIN,
            check_interval: 100,
            max_grains: 2_000_000,
            calm_interval: 10,
            timestep_interval: 1,
        }
    }
}

/// The grid set embedded in the specimen: a geogrid preset or a full grid-set spec (memo
/// Table 1 keys, SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridChoice {
    /// A geogrid preset (`ss20`, `ss20_c5q`, `ss20_non_overlinked`; `-` may stand for `_`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// A full grid-set spec.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spec: Option<GridSetSpec>,
    /// With a preset: this many cross elements {n_x, n_y} instead of the preset's, each grid
    /// still centred on the vessel axis (origin −(n − 1) l_r / 2 in x and y; the preset's
    /// layers, spacing and height kept). For smaller specimens, e.g. `ss20_c5q` with `[2, 2]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cross_elements: Option<[usize; 2]>,
}

impl GridChoice {
    /// The grid-set spec.
    ///
    /// # Errors
    /// Neither or both of `preset` and `spec`, or an unknown preset.
    pub fn resolve(&self) -> Result<GridSetSpec> {
        match (&self.preset, &self.spec) {
            (Some(p), None) => {
                let mut g = GridSetSpec::preset(&p.replace('-', "_"))?;
                if let Some([nx, ny]) = self.cross_elements {
                    if nx == 0 || ny == 0 || nx > 1000 || ny > 1000 {
                        return Err(Error::invalid(
                            "grid.cross_elements",
                            format!("[{nx}, {ny}]"),
                            "each must lie in [1, 1000]",
                        ));
                    }
                    g.cross_elements = [nx, ny];
                    g.origin[0] = -((nx - 1) as f64) * g.rib_length / 2.0;
                    g.origin[1] = -((ny - 1) as f64) * g.rib_length / 2.0;
                }
                Ok(g)
            }
            (None, Some(_)) if self.cross_elements.is_some() => Err(Error::invalid(
                "grid.cross_elements",
                "with grid.spec",
                "give cross_elements inside grid.spec (this key modifies a preset)",
            )),
            (None, Some(s)) => Ok(s.clone()),
            _ => Err(Error::invalid(
                "grid",
                "preset and spec",
                "give exactly one of grid.preset and grid.spec",
            )),
        }
    }
}

/// Moisture added at the end of genesis (make_wet, hill memo §1.8).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MoistureSpec {
    /// ψ, suction (Pa), ≥ 0.
    pub suction: f64,
    /// g_m, the moisture gap (m): grains within it get a liquid bridge, ≥ 0.
    pub gap: f64,
}

/// One load-unload cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CycleSpec {
    /// Strain control: load to this axial strain (compression positive, from the start of the
    /// test), then unload until the deviator stress returns to zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axial_strain: Option<f64>,
    /// Strain control from the cycle's own start: load until the axial strain has grown by this
    /// much since the cycle began, then unload until the deviator stress returns to zero. The
    /// other reading of "a cycle at 0.05 %" (report line 514 does not say which): with
    /// `axial_strain`, permanent strain left by earlier cycles counts towards the target, and a
    /// repeated cycle can end at once (the study's "degenerate" cycles); with this, every cycle
    /// loads by the same amount.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axial_strain_increment: Option<f64>,
    /// Stress control: load until the deviator stress reaches this (Pa), then unload until it
    /// returns to `deviator_min`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deviator_max: Option<f64>,
    /// Stress control: the contact stress the unloading returns to (Pa) (default: 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deviator_min: Option<f64>,
}

impl CycleSpec {
    /// A strain-controlled cycle to `eps`.
    pub fn strain(eps: f64) -> Self {
        CycleSpec {
            axial_strain: Some(eps),
            axial_strain_increment: None,
            deviator_max: None,
            deviator_min: None,
        }
    }
    /// A strain-controlled cycle loading by `d_eps` from the cycle's start.
    pub fn strain_increment(d_eps: f64) -> Self {
        CycleSpec {
            axial_strain: None,
            axial_strain_increment: Some(d_eps),
            deviator_max: None,
            deviator_min: None,
        }
    }
    /// The strain-control target as given (`axial_strain` or `axial_strain_increment`), if the cycle
    /// is strain-controlled.
    pub fn strain_target(&self) -> Option<f64> {
        self.axial_strain.or(self.axial_strain_increment)
    }
    /// A stress-controlled cycle between `min` and `max` (Pa).
    pub fn stress(min: f64, max: f64) -> Self {
        CycleSpec {
            axial_strain: None,
            axial_strain_increment: None,
            deviator_max: Some(max),
            deviator_min: Some(min),
        }
    }
}

/// The triaxial test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TestSpec {
    /// σ_c, confinement (Pa), > 0 (default: 1 MPa), held by the servo on the lateral walls.
    pub confinement: f64,
    /// The load-unload cycles, in order (default: one cycle to 1 %).
    pub cycles: Vec<CycleSpec>,
    /// ε̇, axial strain rate of the platens (1/s), > 0 (default: 0.05; see the crate docs
    /// for the quasi-static check).
    pub strain_rate: f64,
    /// The platen speed ramps linearly from 0 over this fraction of the first leg's nominal
    /// duration, at the start and after every reversal, in [0, 0.5] (default: 0.05).
    pub ramp_fraction: f64,
    /// Samples recorded per loading leg of the first cycle (sets the sampling interval in
    /// cycles), ≥ 10 (default: 200).
    pub samples_per_leg: u64,
    /// Measurement spheres are evaluated every this many samples, ≥ 1 (default: 10).
    pub measure_every: u64,
    /// The most cycles of each leg and of the consolidation to the confinement (default: 5e6).
    pub max_cycles: u64,
    /// A failure limit on the axial strain (from the start of the test), in (0, 1) (default:
    /// none): a loading leg that reaches it before its target ends the test with
    /// [`crate::Error::SpecimenFailed`], the point the specimen cannot carry (a laboratory ends a
    /// stress-controlled sequence on a strain, AASHTO T 307 at 5 % permanent strain, rather than
    /// after a time). Every strain-controlled target must lie below it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_axial_strain: Option<f64>,
}

impl Default for TestSpec {
    fn default() -> Self {
        TestSpec {
            confinement: 1e6,
            cycles: vec![CycleSpec::strain(0.01)],
            strain_rate: 0.05,
            ramp_fraction: 0.05,
            samples_per_leg: 200,
            measure_every: 10,
            max_cycles: 5_000_000,
            max_axial_strain: None,
        }
    }
}

/// A whole specimen: how it is made (vessel, material, packing, grid) and tested (moisture,
/// test).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecimenSpec {
    /// A name for the outputs (default: "specimen").
    #[serde(default = "default_name")]
    pub name: String,
    /// The vessel.
    pub vessel: Vessel,
    /// The grains.
    pub material: MaterialSpec,
    /// The packing phase.
    #[serde(default)]
    pub packing: PackingSpec,
    /// An embedded grid set (none: no grid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid: Option<GridChoice>,
    /// Moisture after genesis (none: dry).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moisture: Option<MoistureSpec>,
    /// The test.
    #[serde(default)]
    pub test: TestSpec,
}

fn default_name() -> String {
    "specimen".into()
}

/// The names [`SpecimenSpec::preset`] knows.
pub const PRESETS: [&str; 18] = [
    "ag",
    "ag-wet",
    "ag-ss20",
    "ag-ss20-wet",
    "c5n",
    "c5n-wet",
    "c5n-linear",
    "c5b",
    "c5b-wet",
    "c5b-linear",
    "c5q",
    "c5q-moist",
    "c5q-ss20",
    "c5q-ss20-moist",
    "c5n-linear-wet",
    "c5b-linear-wet",
    "ag-clump",
    "ag-clump-ss20",
];

impl SpecimenSpec {
    /// The report's examples by name (see [`PRESETS`]); where the memo leaves a value out the
    /// choice is stated here:
    /// - `ag`, `ag-ss20` (memo §3.1, Tables 2-3, lines 2387-2496): cuboid 120 × 120 × 240 mm,
    ///   E*_v = 500 MPa; 14-20 mm, hill (29 GPa, 0.15, μ 0.4, α_h 0), α 0.7, ρ 2650; S_RN
    ///   10001, P_m 1 MPa, ε_p 1e-2, ε_lim 8e-3, n_lim 2e6, n_c 0.58, μ_CA 0, v_lim 1 m/s; the
    ///   grid: three SS20 grids (geogrid's `ss20`); test at 1 MPa, one cycle to 1 %; `-wet`:
    ///   20 kPa within 3 mm (line 2488). With the grid, n_c stays 0.58: here n_c is relative to
    ///   the whole vessel, so the grid specimen draws the same grains (the memo's 0.427 is
    ///   relative to a volume it does not state).
    /// - `ag-clump`, `ag-clump-ss20` (issue 11, not in the memo): `ag` and `ag-ss20` with
    ///   clumped grains, [`GrainShape::ag_pair`] (two equal pebbles one radius apart) scaled to
    ///   each grain's volume-equivalent diameter; everything else as `ag`.
    /// - `c5n`, `c5b` (hill memo §2.3, lines 3071-3124): cylinder 170 mm × 240 mm, E*_v
    ///   500 MPa, S_RN 10000, P_m 150 kPa, the rest as AG; hill or `-linear` (E* 500 MPa,
    ///   κ* 1.5, μ 0.4); test at 150 kPa, cycles to 0.02 % and 0.05 %; `-wet`: 20 kPa within
    ///   3 mm.
    /// - `c5q`, `c5q-ss20` (memo §3.2, lines 2498-2525): **vessel 240 × 240 × 240 mm (our
    ///   choice: the memo gives no size; the 6 × 6 grid spans 234 mm)**, **P_m = 150 kPa (our
    ///   choice, as Class 5)**, the `c5q` gradation (our choice, see
    ///   [`Gradation::preset`]), hill as AG; one SS20 grid (`ss20_c5q`) at mid-height; test at
    ///   150 kPa, one cycle to 0.02 %; `-moist`: 30 kPa within 3 mm.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `preset` for an unknown name.
    pub fn preset(name: &str) -> Result<Self> {
        let base = name
            .trim_end_matches("-wet")
            .trim_end_matches("-moist")
            .replace("-clump", "");
        let clumped = name.contains("-clump");
        let wet = name.ends_with("-wet") || name.ends_with("-moist");
        if !PRESETS.contains(&name) {
            return Err(Error::invalid(
                "preset",
                format!("{name:?}"),
                format!("must be one of {}", PRESETS.join(", ")),
            ));
        }
        let gradation = |n: &str| GradationChoice::Preset { name: n.into() };
        let hill = GrainContact::default();
        let linear = GrainContact::Linear {
            effective_modulus: 500e6,
            stiffness_ratio: 1.5,
        };
        let class5_test = TestSpec {
            confinement: 150e3,
            cycles: vec![CycleSpec::strain(2e-4), CycleSpec::strain(5e-4)],
            ..TestSpec::default()
        };
        let class5_packing = PackingSpec {
            seed: 10000,
            material_pressure: 150e3,
            ..PackingSpec::default()
        };
        let cylinder = Vessel::Cylinder {
            diameter: 0.17,
            height: 0.24,
            effective_modulus: 500e6,
        };
        let (vessel, grad, contact, packing, grid, test, moisture) = match base.as_str() {
            "ag" | "ag-ss20" => (
                Vessel::Cuboid {
                    size: [0.12, 0.12, 0.24],
                    effective_modulus: 500e6,
                },
                "ag",
                hill,
                PackingSpec::default(),
                (base == "ag-ss20").then_some("ss20"),
                TestSpec::default(),
                MoistureSpec {
                    suction: 20e3,
                    gap: 3e-3,
                },
            ),
            "c5n" | "c5b" | "c5n-linear" | "c5b-linear" => (
                cylinder,
                &base[..3],
                if base.ends_with("-linear") {
                    linear
                } else {
                    hill
                },
                class5_packing,
                None,
                class5_test,
                MoistureSpec {
                    suction: 20e3,
                    gap: 3e-3,
                },
            ),
            _ => (
                Vessel::Cuboid {
                    size: [0.24, 0.24, 0.24],
                    effective_modulus: 500e6,
                },
                "c5q",
                hill,
                PackingSpec {
                    material_pressure: 150e3,
                    ..PackingSpec::default()
                },
                (base == "c5q-ss20").then_some("ss20_c5q"),
                TestSpec {
                    confinement: 150e3,
                    cycles: vec![CycleSpec::strain(2e-4)],
                    ..TestSpec::default()
                },
                MoistureSpec {
                    suction: 30e3,
                    gap: 3e-3,
                },
            ),
        };
        Ok(SpecimenSpec {
            name: name.to_string(),
            vessel,
            material: MaterialSpec {
                gradation: gradation(grad),
                density: density(),
                friction: friction(),
                local_damping: damping(),
                contact,
                shape: if clumped {
                    GrainShape::ag_pair()
                } else {
                    GrainShape::Sphere
                },
            },
            packing,
            grid: grid.map(|g| GridChoice {
                preset: Some(g.to_string()),
                spec: None,
                cross_elements: None,
            }),
            moisture: wet.then_some(moisture),
            test,
        })
    }

    /// Parses a TOML specimen file (`source_name` names it in messages) and validates it.
    ///
    /// # Errors
    /// [`Error::Config`] for a parse error or unknown key (the message names the key);
    /// [`Error::InvalidParameter`] for a value out of range.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self> {
        let s: SpecimenSpec = toml::from_str(text).map_err(|e| Error::Config {
            source_name: source_name.to_string(),
            message: e.to_string(),
        })?;
        s.validate()?;
        Ok(s)
    }

    /// The spec as TOML.
    ///
    /// # Errors
    /// [`Error::Config`] if serialization fails (it should not).
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string_pretty(self).map_err(|e| Error::Config {
            source_name: "<spec>".into(),
            message: e.to_string(),
        })
    }

    /// Validates every field, naming it.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the key path and the allowed range.
    pub fn validate(&self) -> Result<()> {
        self.validate_genesis()?;
        self.validate_test()
    }

    /// Validates what genesis uses (vessel, material, packing, grid).
    ///
    /// # Errors
    /// As [`SpecimenSpec::validate`].
    pub fn validate_genesis(&self) -> Result<()> {
        self.vessel.validate()?;
        let m = &self.material;
        let g = m.gradation.resolve()?;
        g.validate("material.gradation")?;
        let (_, d_max) = g.range()?;
        if d_max >= self.vessel.width() {
            return Err(Error::invalid(
                "material.gradation",
                format!("largest diameter {d_max} m"),
                format!(
                    "must be smaller than the vessel's smallest dimension ({} m)",
                    self.vessel.width()
                ),
            ));
        }
        m.shape.templates(&g.bins()?)?;
        check_positive("material.density", m.density, " kg/m³")?;
        check_non_negative("material.friction", m.friction, "")?;
        check_in(
            "material.local_damping",
            m.local_damping,
            0.0,
            1.0,
            false,
            false,
        )?;
        match &m.contact {
            GrainContact::Hill {
                young_modulus,
                poisson_ratio,
                damping_constant,
            } => {
                check_positive("material.contact.young_modulus", *young_modulus, " Pa")?;
                check_in(
                    "material.contact.poisson_ratio",
                    *poisson_ratio,
                    -1.0,
                    0.5,
                    true,
                    true,
                )?;
                check_in(
                    "material.contact.damping_constant",
                    *damping_constant,
                    0.0,
                    1.0,
                    false,
                    false,
                )?;
            }
            GrainContact::Linear {
                effective_modulus,
                stiffness_ratio,
            } => {
                check_positive(
                    "material.contact.effective_modulus",
                    *effective_modulus,
                    " Pa",
                )?;
                check_positive("material.contact.stiffness_ratio", *stiffness_ratio, "")?;
            }
        }
        let p = &self.packing;
        check_positive("packing.material_pressure", p.material_pressure, " Pa")?;
        check_in(
            "packing.pressure_tolerance",
            p.pressure_tolerance,
            0.0,
            1.0,
            true,
            true,
        )?;
        check_positive("packing.equilibrium_ratio", p.equilibrium_ratio, "")?;
        if p.max_cycles == 0 {
            return Err(Error::invalid("packing.max_cycles", 0, "must be >= 1"));
        }
        check_in(
            "packing.cloud_porosity",
            p.cloud_porosity,
            0.0,
            1.0,
            true,
            true,
        )?;
        if let Some(n) = p.grain_count
            && (n == 0 || n > p.max_grains)
        {
            return Err(Error::invalid(
                "packing.grain_count",
                n,
                format!("must lie in [1, packing.max_grains = {}]", p.max_grains),
            ));
        }
        check_non_negative("packing.packing_friction", p.packing_friction, "")?;
        check_positive("packing.max_wall_velocity", p.max_wall_velocity, " m/s")?;
        check_in("packing.servo_gain", p.servo_gain, 0.0, 1.0, true, false)?;
        if p.check_interval == 0 {
            return Err(Error::invalid("packing.check_interval", 0, "must be >= 1"));
        }
        if p.timestep_interval == 0 {
            return Err(Error::invalid(
                "packing.timestep_interval",
                0,
                "must be >= 1",
            ));
        }
        if let Some(gc) = &self.grid {
            let gs = gc.resolve()?;
            gs.validate()?;
        }
        Ok(())
    }

    /// Validates what the test uses (moisture, test).
    ///
    /// # Errors
    /// As [`SpecimenSpec::validate`].
    pub fn validate_test(&self) -> Result<()> {
        if let Some(w) = &self.moisture {
            check_non_negative("moisture.suction", w.suction, " Pa")?;
            check_non_negative("moisture.gap", w.gap, " m")?;
        }
        let t = &self.test;
        check_positive("test.confinement", t.confinement, " Pa")?;
        if t.cycles.is_empty() {
            return Err(Error::invalid(
                "test.cycles",
                "[]",
                "must list at least one cycle",
            ));
        }
        for (k, c) in t.cycles.iter().enumerate() {
            let at = format!("test.cycles[{k}]");
            if c.axial_strain.is_some() && c.axial_strain_increment.is_some() {
                return Err(Error::invalid(
                    format!("{at}.axial_strain_increment"),
                    c.axial_strain_increment.unwrap_or(0.0),
                    "give axial_strain (from the test's start) or axial_strain_increment (from the cycle's start), not both",
                ));
            }
            let (strain_key, strain) = match (c.axial_strain, c.axial_strain_increment) {
                (None, Some(d)) => ("axial_strain_increment", Some(d)),
                (e, _) => ("axial_strain", e),
            };
            match (strain, c.deviator_max) {
                (Some(e), None) => {
                    if c.deviator_min.is_some() {
                        return Err(Error::invalid(
                            format!("{at}.deviator_min"),
                            c.deviator_min.unwrap_or(0.0),
                            format!(
                                "belongs to a stress-controlled cycle (give deviator_max, not {strain_key})"
                            ),
                        ));
                    }
                    check_in(&format!("{at}.{strain_key}"), e, 0.0, 0.5, true, true)?;
                }
                (None, Some(q)) => {
                    check_positive(&format!("{at}.deviator_max"), q, " Pa")?;
                    let qmin = c.deviator_min.unwrap_or(0.0);
                    if !(qmin.is_finite() && qmin >= 0.0 && qmin < q) {
                        return Err(Error::invalid(
                            format!("{at}.deviator_min"),
                            format!("{qmin} Pa"),
                            format!("must lie in [0, deviator_max = {q} Pa)"),
                        ));
                    }
                }
                _ => {
                    return Err(Error::invalid(
                        at,
                        format!("both or neither of {strain_key} and deviator_max"),
                        "give axial_strain or axial_strain_increment (strain control) or deviator_max (stress control)",
                    ));
                }
            }
        }
        check_positive("test.strain_rate", t.strain_rate, " 1/s")?;
        check_in(
            "test.ramp_fraction",
            t.ramp_fraction,
            0.0,
            0.5,
            false,
            false,
        )?;
        if t.samples_per_leg < 10 {
            return Err(Error::invalid(
                "test.samples_per_leg",
                t.samples_per_leg,
                "must be >= 10",
            ));
        }
        if t.measure_every == 0 {
            return Err(Error::invalid("test.measure_every", 0, "must be >= 1"));
        }
        if t.max_cycles == 0 {
            return Err(Error::invalid("test.max_cycles", 0, "must be >= 1"));
        }
        if let Some(limit) = t.max_axial_strain {
            check_in("test.max_axial_strain", limit, 0.0, 1.0, true, true)?;
            for (i, c) in t.cycles.iter().enumerate() {
                if let Some(e) = c.axial_strain.filter(|&e| e >= limit) {
                    return Err(Error::invalid(
                        format!("test.cycles[{i}].axial_strain"),
                        e,
                        format!("must be below test.max_axial_strain = {limit}"),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// A complete specimen file with every key, printed by `pavegrid genesis --example`.
pub const EXAMPLE_TOML: &str = r#"# A triaxial specimen: pavegrid genesis | triaxial. SI units (m, Pa, kg/m³, 1/s).
# The AG example of the pavement-design memo (§3.1, Tables 2-3).
name = "ag"

[vessel]
shape = "cuboid"                 # or "cylinder" with diameter = ..., height = ...
size = [0.12, 0.12, 0.24]        # width (x), depth (y), height (z), centred at the origin
effective_modulus = 500e6        # E* of the grain-wall and grid-wall linear contacts

[material]
gradation = { type = "preset", name = "ag" }   # ag | c5n | c5b | c5q, or
# gradation = { type = "uniform", d_min = 0.014, d_max = 0.020 }
# gradation = { type = "bins", bins = [{ d_lower = 0.0048, d_upper = 0.006, fraction = 0.39 }, ...] }
# gradation = { type = "sieve", sizes = [...], passing = [...], cutoff = 0.005, fines = "lump" }
density = 2650.0
friction = 0.4                   # μ, set on every grain-grain contact at the end of genesis
local_damping = 0.7

[material.contact]
model = "hill"                   # or "linear" with effective_modulus, stiffness_ratio
young_modulus = 29e9
poisson_ratio = 0.15
damping_constant = 0.0

[packing]
seed = 10001
material_pressure = 1e6          # P_m
pressure_tolerance = 1e-2        # ε_p
equilibrium_ratio = 8e-3         # ε_lim
max_cycles = 2000000             # n_lim, per packing step
cloud_porosity = 0.58            # n_c, of the initial vessel volume
# grain_count = 547              # draw exactly this many grains instead
packing_friction = 0.0           # μ_CA
max_wall_velocity = 1.0          # v_lim (m/s)
servo_gain = 0.5
check_interval = 100
max_grains = 2000000
calm_interval = 10               # step 3: velocities zeroed every 10 cycles (PFC's calm)
timestep_interval = 1            # cycles between re-estimates of the automatic time step

# [grid]                         # an embedded grid set: a geogrid preset, or [grid.spec] with Table 1 keys
# preset = "ss20"

# [moisture]                     # liquid bridges after genesis
# suction = 20e3                 # ψ (Pa)
# gap = 3e-3                     # g_m (m)

[test]
confinement = 1e6                # σ_c (Pa)
cycles = [{ axial_strain = 0.01 }]   # or { axial_strain_increment = 5e-4 } (from the cycle's start),
                                     # or { deviator_max = 2e5, deviator_min = 2e4 }
strain_rate = 0.05               # ε̇ (1/s)
ramp_fraction = 0.05
samples_per_leg = 200
measure_every = 10
max_cycles = 5000000
# max_axial_strain = 0.05        # a loading leg that reaches it fails the test (default: none)
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaling_a_vessel_scales_its_dimensions_only() {
        let mut c = SpecimenSpec::preset("c5b").unwrap().vessel;
        c.scale(0.5);
        assert_eq!(
            c,
            Vessel::Cylinder {
                diameter: 0.085,
                height: 0.12,
                effective_modulus: 500e6
            }
        );
        let mut b = SpecimenSpec::preset("ag").unwrap().vessel;
        let v = b.volume();
        b.scale(2.0);
        assert!((b.volume() / v - 8.0).abs() < 1e-12);
    }

    #[test]
    fn a_clumped_material_reads_from_toml_and_spheres_stay_unwritten() {
        let s = SpecimenSpec::preset("ag-clump").unwrap();
        let t = s.to_toml_string().unwrap();
        assert!(t.contains("type = \"clump\""), "{t}");
        assert_eq!(SpecimenSpec::from_toml(&t, "x").unwrap(), s);
        let plain = SpecimenSpec::preset("ag")
            .unwrap()
            .to_toml_string()
            .unwrap();
        assert!(!plain.contains("[material.shape]"), "{plain}");
    }

    #[test]
    fn a_bad_clump_template_fails_validation() {
        let mut s = SpecimenSpec::preset("ag").unwrap();
        s.material.shape = crate::shape::GrainShape::Clump {
            pebbles: vec![[0.0, f64::NAN, 0.0, 1.0]],
        };
        let e = s.validate().unwrap_err();
        assert!(e.to_string().contains("material.shape.pebbles[0]"), "{e}");
    }

    #[test]
    fn every_preset_validates_and_round_trips() {
        for p in PRESETS {
            let s = SpecimenSpec::preset(p).unwrap();
            s.validate().unwrap();
            let t = s.to_toml_string().unwrap();
            let back = SpecimenSpec::from_toml(&t, p).unwrap();
            assert_eq!(back, s, "{p}");
        }
        assert!(
            SpecimenSpec::preset("ag-ss20-wet")
                .unwrap()
                .moisture
                .is_some()
        );
        assert!(SpecimenSpec::preset("ag-ss20").unwrap().grid.is_some());
    }

    #[test]
    fn the_example_parses() {
        let s = SpecimenSpec::from_toml(EXAMPLE_TOML, "example").unwrap();
        let mut ag = SpecimenSpec::preset("ag").unwrap();
        ag.name = "ag".into();
        assert_eq!(s, ag);
    }

    #[test]
    fn bad_input_names_the_field() {
        let e = SpecimenSpec::from_toml("name = 1", "x.toml")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("x.toml"), "{e}");
        let mut s = SpecimenSpec::preset("ag").unwrap();
        s.test.cycles = vec![CycleSpec::strain(0.0)];
        assert!(
            s.validate()
                .unwrap_err()
                .to_string()
                .contains("test.cycles[0].axial_strain")
        );
        s.test.cycles = vec![CycleSpec::strain(0.01)];
        s.test.confinement = -1.0;
        assert!(
            s.validate()
                .unwrap_err()
                .to_string()
                .contains("test.confinement")
        );
        let e = SpecimenSpec::preset("ag2").unwrap_err().to_string();
        assert!(e.contains("preset") && e.contains("c5q-ss20"), "{e}");
        let mut s = SpecimenSpec::preset("ag").unwrap();
        s.packing.cloud_porosity = 1.2;
        assert!(
            s.validate()
                .unwrap_err()
                .to_string()
                .contains("packing.cloud_porosity")
        );
        let e = SpecimenSpec::from_toml(
            &EXAMPLE_TOML.replace("seed = 10001", "seed = 10001\nsede = 3"),
            "y.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("sede"), "{e}");
    }
}
