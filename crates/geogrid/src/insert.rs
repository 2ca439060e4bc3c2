//! Inserting a grid set into a dem-core model: the grid balls, their parallel bonds, the
//! contact-model assignments of the memo, the grid damping, fixing and freeing the grid, the
//! exclusion regions for genesis and the grid strain energy E_g. The crate documentation maps
//! each step to the memo.

use std::ops::Range;

use dem_core::contact_model::{LinearPbondProps, LinearProps, ModelProps};
use dem_core::{BallSpec, Fixity, Model};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::exclusion::ExclusionRegion;
use crate::geometry::GridSetGeometry;
use crate::spec::{GridSetSpec, num};

/// The default group of the grid balls.
pub const DEFAULT_GROUP: &str = "grid";

/// Effective modulus of the memo's material vessels (Pa): "a polyaxial material vessel (of
/// initial 240-mm height and 120-mm width and depth, with a 500 MPa effective modulus)" (memo
/// line 2389). Footnote 5: the grid-wall normal stiffness is set from it.
pub const MEMO_VESSEL_EFFECTIVE_MODULUS: f64 = 500e6;

/// How [`insert`] names things in the model and what it assigns beyond the grid-set spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InsertOptions {
    /// Group of every grid ball (default: `"grid"`). Must not be `"*"` or empty, and must not
    /// yet have balls in the model.
    pub group: String,
    /// Groups of the grains, each given the grid-grain linear contact (default: `["grain"]`).
    pub grain_groups: Vec<String>,
    /// Groups of the vessel walls, each given the frictionless grid-wall linear contact
    /// (default: `["wall"]`, dem-core's default wall group).
    pub wall_groups: Vec<String>,
    /// E_v*, effective modulus of the material vessel (Pa), > 0: sets the normal stiffness of the
    /// grid-wall contacts (default: 500 MPa, memo line 2389).
    pub vessel_effective_modulus: f64,
    /// Insert the grid fixed (genesis step 1, memo line 2369) (default: false, free).
    pub fixed: bool,
}

impl Default for InsertOptions {
    fn default() -> Self {
        InsertOptions {
            group: DEFAULT_GROUP.to_string(),
            grain_groups: vec!["grain".to_string()],
            wall_groups: vec!["wall".to_string()],
            vessel_effective_modulus: MEMO_VESSEL_EFFECTIVE_MODULUS,
            fixed: false,
        }
    }
}

impl InsertOptions {
    /// Checks the options, naming fields as `insert.<field>`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field, its value and the rule.
    pub fn validate(&self) -> Result<()> {
        let name_ok = |g: &str| !g.is_empty() && g != "*";
        if !name_ok(&self.group) {
            return Err(Error::invalid(
                "insert.group",
                format!("{:?}", self.group),
                "must be a non-empty group name other than \"*\"",
            ));
        }
        for (field, names) in [
            ("grain_groups", &self.grain_groups),
            ("wall_groups", &self.wall_groups),
        ] {
            for (k, g) in names.iter().enumerate() {
                if !name_ok(g) || *g == self.group {
                    return Err(Error::invalid(
                        format!("insert.{field}[{k}]"),
                        format!("{g:?}"),
                        format!(
                            "must be a non-empty group name other than \"*\" and the grid group {:?}",
                            self.group
                        ),
                    ));
                }
            }
        }
        if !(self.vessel_effective_modulus.is_finite() && self.vessel_effective_modulus > 0.0) {
            return Err(Error::invalid(
                "insert.vessel_effective_modulus",
                format!("{} Pa", num(self.vessel_effective_modulus)),
                "must be finite and > 0",
            ));
        }
        Ok(())
    }
}

/// A grid set inside a model: which balls and bonds are its, its group and exclusion regions.
///
/// Ball ids are stable in dem-core, so the handle stays valid across contact rebuilds, ball
/// reorderings and checkpoints (it is serializable for that reason).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridHandle {
    /// Group of the grid balls.
    pub group: String,
    /// Model id of each grid ball, in the order of [`GridSetGeometry::balls`]:
    /// `ball_ids[k]` is `geometry.balls[k]`.
    pub ball_ids: Vec<u64>,
    /// The balls of grid `k` are `ball_ids[grid_balls[k].clone()]`.
    pub grid_balls: Vec<Range<usize>>,
    /// The bonded pairs, as model ids, in the order of [`GridSetGeometry::bonds`].
    pub bonds: Vec<[u64; 2]>,
    /// One exclusion region per grid (memo §2.4, step 2), for genesis.
    pub exclusion_regions: Vec<ExclusionRegion>,
}

impl GridHandle {
    /// Number of grid balls.
    pub fn ball_count(&self) -> usize {
        self.ball_ids.len()
    }

    /// Number of grid bonds inserted.
    pub fn bond_count(&self) -> usize {
        self.bonds.len()
    }

    /// The model ids of the balls of grid `k` (empty if there is no such grid).
    pub fn grid_ball_ids(&self, k: usize) -> &[u64] {
        self.grid_balls
            .get(k)
            .map_or(&[][..], |r| &self.ball_ids[r.clone()])
    }

    /// The exclusion regions, one per grid (memo §2.4, step 2).
    pub fn exclusion_regions(&self) -> &[ExclusionRegion] {
        &self.exclusion_regions
    }

    /// True when a grain of `radius` centred at `center` would overlap the exclusion region of
    /// any grid (genesis places no grain there, memo line 2370).
    pub fn overlaps_exclusion(&self, center: [f64; 3], radius: f64) -> bool {
        self.exclusion_regions
            .iter()
            .any(|r| r.overlaps_sphere(center, radius))
    }

    /// Fixes the grid (genesis step 1): every grid ball gets zero velocity and spin, and all six
    /// components fixed, so the grid can neither translate nor rotate.
    ///
    /// # Errors
    /// [`Error::Engine`] if a grid ball is no longer in the model.
    pub fn fix(&self, model: &mut Model) -> Result<()> {
        for &id in &self.ball_ids {
            model.set_velocity(id, [0.0; 3])?;
            model.set_spin(id, [0.0; 3])?;
            model.set_fixity(id, Fixity::ALL)?;
        }
        Ok(())
    }

    /// Frees the grid (genesis step 5): every grid ball may translate and rotate.
    ///
    /// # Errors
    /// [`Error::Engine`] if a grid ball is no longer in the model.
    pub fn free(&self, model: &mut Model) -> Result<()> {
        for &id in &self.ball_ids {
            model.set_fixity(id, Fixity::FREE)?;
        }
        Ok(())
    }

    /// E_g (`gd_Estr`, memo line 2193), the strain energy stored in the grid set (J), ≥ 0: the
    /// energy of every contact between two grid balls. With the linear part of the bonds at zero
    /// stiffness this is the parallel-bond strain energy, plus that of any grid-grid contact
    /// formed later (the grid's own balls pressed together).
    ///
    /// # Errors
    /// [`Error::Engine`] if the group is not in the model.
    pub fn strain_energy(&self, model: &Model) -> Result<f64> {
        Ok(model.strain_energy_within(&[self.group.as_str()])?)
    }

    /// Number of this grid set's bonds that are intact parallel bonds in the model.
    ///
    /// # Errors
    /// [`Error::Engine`] if a grid ball is no longer in the model.
    pub fn intact_bonds(&self, model: &Model) -> Result<usize> {
        let mut n = 0;
        for &[a, b] in &self.bonds {
            if let Some(c) = model.contact_between(a, b)?
                && c.model == "linear_pbond"
                && c.get("pb_state") == Some(1.0)
            {
                n += 1;
            }
        }
        Ok(n)
    }
}

/// Inserts a grid set into a model (the [crate documentation](crate#into-a-model) maps each step
/// to the memo): the balls, their parallel bonds, the contact-model assignments, the grid
/// damping, and optionally fixes the grid. `geometry` must be `build(spec)` of the same `spec`.
///
/// # Errors
/// - [`Error::InvalidParameter`] for a spec out of range ([`GridSetSpec::validate`]), for
///   `effective_modulus`, `stiffness_ratio`, `grid_grain_effective_modulus` or
///   `grid_grain_stiffness_ratio` not > 0 (Table 1 allows 0 as a placeholder default, but a bond
///   or contact needs a stiffness and a finite shear stiffness k_s = k_n / κ), for a geometry
///   not built from `spec`, for bad [`InsertOptions`], or for a group that already has balls;
/// - [`Error::Engine`] if dem-core refuses a ball, a bond or a row.
///
/// # Example
/// ```
/// use geogrid::{GridSetSpec, InsertOptions};
///
/// let spec = GridSetSpec::ss20();
/// let geometry = geogrid::build(&spec)?;
/// let mut model = dem_core::Model::new(dem_core::SimParams::default())?;
/// let grid = geogrid::insert(&mut model, &geometry, &spec, &InsertOptions::default())?;
/// assert_eq!(model.ball_count(), 1143);
/// assert_eq!(model.contacts().pbond_bb.len(), 2388);
/// assert_eq!(grid.strain_energy(&model)?, 0.0);
/// # Ok::<(), geogrid::Error>(())
/// ```
pub fn insert(
    model: &mut Model,
    geometry: &GridSetGeometry,
    spec: &GridSetSpec,
    options: &InsertOptions,
) -> Result<GridHandle> {
    spec.validate()?;
    options.validate()?;
    for (field, value, unit) in [
        ("effective_modulus", spec.effective_modulus, " Pa"),
        ("stiffness_ratio", spec.stiffness_ratio, ""),
        (
            "grid_grain_effective_modulus",
            spec.grid_grain_effective_modulus,
            " Pa",
        ),
        (
            "grid_grain_stiffness_ratio",
            spec.grid_grain_stiffness_ratio,
            "",
        ),
    ] {
        if value <= 0.0 {
            return Err(Error::invalid(
                format!("grid.{field}"),
                format!("{}{unit}", num(value)),
                "must be > 0 to insert the grid into a model (Table 1's default 0 leaves the bonds or contacts without stiffness)",
            ));
        }
    }
    let p = &geometry.profile;
    if geometry.density != spec.density
        || p.node_diameter != spec.node_diameter
        || p.rib_length != spec.rib_length
        || geometry.grid_count() != spec.grid_count
    {
        return Err(Error::invalid(
            "geometry",
            format!(
                "(node_diameter {} m, rib_length {} m, density {} kg/m³, {} grids)",
                num(p.node_diameter),
                num(p.rib_length),
                num(geometry.density),
                geometry.grid_count()
            ),
            "must be geogrid::build(spec) of the spec passed with it",
        ));
    }
    if let Ok(ids) = model.group_ids(&options.group)
        && !ids.is_empty()
    {
        return Err(Error::invalid(
            "insert.group",
            format!("{:?}", options.group),
            format!(
                "already has {} balls in the model; give each grid set its own group",
                ids.len()
            ),
        ));
    }

    // Contact-model assignments (footnote 5): rows first, so every contact detected from now on
    // is routed.
    let grid = options.group.as_str();
    let grid_grain = ModelProps::Linear(
        LinearProps::new(
            spec.grid_grain_effective_modulus,
            spec.grid_grain_stiffness_ratio,
        )
        .friction(spec.grid_grain_friction),
    );
    model.set_contact_model(grid, grid, grid_grain.clone())?;
    for g in &options.grain_groups {
        model.set_contact_model(grid, g, grid_grain.clone())?;
    }
    let grid_wall = ModelProps::Linear(LinearProps::new(options.vessel_effective_modulus, 1.0));
    for w in &options.wall_groups {
        model.set_contact_model(grid, w, grid_wall.clone())?;
    }

    // Balls: ρ_b = ρ_g, overlaps not accounted for (Table 1).
    let specs: Vec<BallSpec> = geometry
        .balls
        .iter()
        .map(|b| BallSpec::new(b.position, b.radius, spec.density).group(grid))
        .collect();
    let ball_ids = model.add_balls(&specs)?;

    // Bonds: linear part zero, Ē* = E_g*, κ̄* = κ_g*, infinite strength (line 2238, footnote 6).
    let props = LinearPbondProps::new(spec.effective_modulus, spec.stiffness_ratio);
    let with_radii: Vec<(u64, u64, f64)> = geometry
        .bonds
        .iter()
        .map(|b| (ball_ids[b.balls[0]], ball_ids[b.balls[1]], b.radius))
        .collect();
    let made = model.bond_pairs_with_radii(&with_radii, &props)?;
    if made != geometry.bonds.len() {
        // The geometry lists each pair once, so dem-core's deduplication cannot drop any.
        return Err(Error::invalid(
            "geometry.bonds",
            geometry.bonds.len(),
            format!("must list distinct pairs (dem-core made {made} bonds)"),
        ));
    }
    model.set_group_damping(grid, Some(spec.local_damping))?;

    let handle = GridHandle {
        group: grid.to_string(),
        bonds: with_radii.iter().map(|&(a, b, _)| [a, b]).collect(),
        ball_ids,
        grid_balls: geometry.grid_balls.clone(),
        exclusion_regions: geometry.exclusion_regions.clone(),
    };
    if options.fixed {
        handle.fix(model)?;
    }
    Ok(handle)
}

/// A calibration specimen (SRT, ASM): the geometry of `test_spec`, a model with the grid's local
/// damping and an automatic time step re-estimated every 100 cycles (the bond stiffnesses do not
/// change, so the stable step hardly does), run on `threads`, with the grid inserted.
pub(crate) fn calibration_specimen(
    test_spec: &GridSetSpec,
    threads: Option<usize>,
) -> Result<(GridSetGeometry, Model, GridHandle)> {
    let geometry = crate::geometry::build(test_spec)?;
    let mut model = Model::new(dem_core::SimParams {
        local_damping: test_spec.local_damping,
        time_step: dem_core::TimeStep::AUTO,
        timestep_interval: 100,
        ..dem_core::SimParams::default()
    })?;
    model.set_threads(threads)?;
    let grid = insert(&mut model, &geometry, test_spec, &InsertOptions::default())?;
    Ok((geometry, model, grid))
}
