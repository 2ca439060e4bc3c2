//! Clumps described by data: a TOML scenario's `[[clump_templates]]`, `[[clumps]]` and
//! `[[clump_clouds]]` tables (see [`crate::scenario`]); Python's `Model.add_clump` builds its
//! template through [`template_from_rows`] too.
//!
//! ```toml
//! [[clump_templates]]
//! name = "pair"                                   # referenced by [[clumps]] and [[clump_clouds]]
//! pebbles = [[-0.6, 0.0, 0.0, 1.0], [0.6, 0.0, 0.0, 1.0]]    # x, y, z, r in the template axes
//! diameter = 8e-3         # optional: scale to this volume-equivalent diameter (m)
//! mass_method = "auto"    # optional: "auto" (default), "cap_quadrature" or "ray_quadrature"
//! # tolerance = 1e-10     # optional: relative tolerance of the quadratures, in [1e-14, 1e-2]
//!
//! [[clump_templates]]
//! name = "cube"
//! mesh = "cube.obj"       # instead of pebbles: fill a closed surface (.obj, .stl; relative
//!                         # paths: to the scenario file) with inscribed pebbles
//! # resolution = 24       # optional fill options (ClumpTemplate::from_mesh, FillOptions):
//! # coverage = 0.95       #   sample cells along the longest side [4, 200], covered share (0, 1],
//! # max_pebbles = 20      #   at most this many pebbles (>= 1), smallest pebble over the first
//! # min_radius = 0.2      #   [0, 1); diameter, mass_method as above; tolerance default 1e-6
//!
//! [[clumps]]
//! template = "pair"
//! origin = [0.02, 0.02, 0.01]           # where the template origin goes (m)
//! orientation = [1.0, 0.0, 0.0, 0.0]    # optional quaternion (w, x, y, z), normalised; identity
//! density = 2650.0
//! group = "grain"                       # optional, default "ball"
//! velocity = [0.0, 0.0, -0.1]           # optional, of the centre of mass (m/s)
//! spin = [0.0, 0.0, 10.0]               # optional (rad/s)
//!
//! [[clump_clouds]]
//! template = "pair"
//! count = 40
//! lo = [0.0, 0.0, 0.0]
//! hi = [0.06, 0.06, 0.06]
//! density = 2650.0
//! group = "grain"                       # optional, default "ball"
//! seed = 1                              # optional, default 1
//! # max_attempts = 10000                # optional: placement tries per clump
//! ```
//!
//! A cloud places its clumps by random sequential addition of their bounding spheres (about the
//! centroid, radius max_k |p_k − c| + r_k): each wholly inside the box and overlapping no other
//! of the same cloud (clouds do not see each other nor other bodies, as ball clouds), then gives
//! each a uniformly random orientation ([`crate::rng::Rng::rotation`], Shoemake's method).

use super::fill::{FILL_TOLERANCE, FillOptions, Filled, field};
use super::{ClumpTemplate, DEFAULT_TOLERANCE, MassMethod, Pebble};
use crate::error::{Error, Result, check_finite3, check_positive};
use crate::generate::place_without_overlap;
use crate::math::v3;
use crate::mesh::{MeshWall, WeldTolerance};
use crate::model::{ClumpSpec, Model};
use crate::rng::Rng;
use nalgebra::{Quaternion, UnitQuaternion};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

/// How a template's mass properties are found, by name (see [`MassMethod`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MassMethodName {
    /// Closed form for one or two pebbles, cap quadrature otherwise.
    #[default]
    Auto,
    /// Closed form plus the cap-overlap quadrature.
    CapQuadrature,
    /// Ray quadrature of every power cell (the independent check).
    RayQuadrature,
}

impl MassMethodName {
    /// The method from its name (`"auto"`, `"cap_quadrature"`, `"ray_quadrature"`), naming
    /// `field` otherwise.
    pub fn from_name(field: &str, name: &str) -> Result<Self> {
        match name {
            "auto" => Ok(MassMethodName::Auto),
            "cap_quadrature" => Ok(MassMethodName::CapQuadrature),
            "ray_quadrature" => Ok(MassMethodName::RayQuadrature),
            _ => Err(Error::invalid(
                field,
                format!("{name:?}"),
                "must be \"auto\", \"cap_quadrature\" or \"ray_quadrature\"",
            )),
        }
    }

    /// The method at relative `tolerance` (default [`DEFAULT_TOLERANCE`]). With `Auto`, a
    /// tolerance applies to the cap quadrature of three or more pebbles (one or two are closed
    /// form).
    pub fn method(self, pebbles: usize, tolerance: Option<f64>) -> MassMethod {
        let t = tolerance.unwrap_or(DEFAULT_TOLERANCE);
        match self {
            MassMethodName::Auto if pebbles <= 2 || tolerance.is_none() => MassMethod::Auto,
            MassMethodName::Auto | MassMethodName::CapQuadrature => {
                MassMethod::CapQuadrature { tolerance: t }
            }
            MassMethodName::RayQuadrature => MassMethod::RayQuadrature { tolerance: t },
        }
    }
}

/// Prefixes the field of an [`Error::InvalidParameter`] with `at` (nothing when `at` is empty).
pub(crate) fn under(at: &str) -> impl Fn(Error) -> Error + '_ {
    move |e| match e {
        Error::InvalidParameter {
            field,
            value,
            allowed,
        } if !at.is_empty() => Error::InvalidParameter {
            field: format!("{at}.{field}"),
            value,
            allowed,
        },
        e => e,
    }
}

/// Checks a quadrature tolerance given by the user, naming `at.tolerance`.
fn check_tolerance(at: &str, tolerance: Option<f64>) -> Result<()> {
    match tolerance {
        Some(t) if !(t.is_finite() && (1e-14..=1e-2).contains(&t)) => Err(Error::invalid(
            field(at, "tolerance"),
            t,
            "must be in [1e-14, 1e-2]",
        )),
        _ => Ok(()),
    }
}

/// A template from rows `[x, y, z, r]` (template axes, m), optionally scaled to the
/// volume-equivalent `diameter` (m). Errors name `at.pebbles[k].radius`, `at.diameter`,
/// `at.tolerance` (`at` may be empty).
pub fn template_from_rows(
    pebbles: &[[f64; 4]],
    diameter: Option<f64>,
    method: MassMethodName,
    tolerance: Option<f64>,
    at: &str,
) -> Result<ClumpTemplate> {
    if let Some(d) = diameter {
        check_positive(&field(at, "diameter"), d)?;
    }
    // Checked here, not only where a quadrature uses it: one or two pebbles never do.
    check_tolerance(at, tolerance)?;
    let rows = pebbles
        .iter()
        .map(|p| Pebble::new([p[0], p[1], p[2]], p[3]))
        .collect();
    let t = ClumpTemplate::new(rows, method.method(pebbles.len(), tolerance)).map_err(under(at))?;
    match diameter {
        Some(d) => t.scaled_to_diameter(d).map_err(under(at)),
        None => Ok(t),
    }
}

/// The fill options of a template from a mesh as given (a scenario's keys, Python's keywords);
/// each `None` takes [`FillOptions`]' default. The counts are signed so that a negative one is
/// named with its range like any other value out of range.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FillKeys {
    /// Sample cells along the bounding box's longest side, [4, 200] (default 24).
    pub resolution: Option<i64>,
    /// Covered share of the inside samples to stop at, (0, 1] (default 0.95).
    pub coverage: Option<f64>,
    /// At most this many pebbles, >= 1 (default 20).
    pub max_pebbles: Option<i64>,
    /// Smallest pebble radius over the first's, [0, 1) (default 0.2).
    pub min_radius: Option<f64>,
}

impl FillKeys {
    /// The options, the union's mass by `method` at `tolerance` (default [`FILL_TOLERANCE`],
    /// 1e-6; `"auto"` is the cap quadrature), validated: errors name `at.<key>` (`at` may be
    /// empty).
    pub fn options(
        &self,
        method: MassMethodName,
        tolerance: Option<f64>,
        at: &str,
    ) -> Result<FillOptions> {
        let d = FillOptions::default();
        let count = |name: &str, v: Option<i64>, default: usize, allowed: &str| match v {
            None => Ok(default),
            Some(n) => usize::try_from(n).map_err(|_| Error::invalid(field(at, name), n, allowed)),
        };
        check_tolerance(at, tolerance)?;
        let t = tolerance.unwrap_or(FILL_TOLERANCE);
        let o = FillOptions {
            resolution: count(
                "resolution",
                self.resolution,
                d.resolution,
                "must be in [4, 200]",
            )?,
            coverage: self.coverage.unwrap_or(d.coverage),
            max_pebbles: count(
                "max_pebbles",
                self.max_pebbles,
                d.max_pebbles,
                "must be >= 1",
            )?,
            min_radius: self.min_radius.unwrap_or(d.min_radius),
            mass: match method {
                MassMethodName::RayQuadrature => MassMethod::RayQuadrature { tolerance: t },
                MassMethodName::Auto | MassMethodName::CapQuadrature => {
                    MassMethod::CapQuadrature { tolerance: t }
                }
            },
        };
        o.validate(at)?;
        Ok(o)
    }

    /// The keys that are given, by name.
    fn given(&self) -> impl Iterator<Item = &'static str> {
        [
            ("resolution", self.resolution.is_some()),
            ("coverage", self.coverage.is_some()),
            ("max_pebbles", self.max_pebbles.is_some()),
            ("min_radius", self.min_radius.is_some()),
        ]
        .into_iter()
        .filter_map(|(k, given)| given.then_some(k))
    }
}

/// A template filling the closed surface `mesh` with inscribed pebbles
/// ([`ClumpTemplate::from_mesh`] with `options`, e.g. from [`FillKeys::options`]), then scaled
/// to the volume-equivalent `diameter` (m) when given ([`Filled::mesh_volume`] scaled with it).
/// Errors name `at.diameter`, `at.<option>`, `at.mesh` (`at` may be empty).
pub fn template_from_mesh(
    mesh: &MeshWall,
    options: &FillOptions,
    diameter: Option<f64>,
    at: &str,
) -> Result<Filled> {
    if let Some(d) = diameter {
        check_positive(&field(at, "diameter"), d)?;
    }
    let mut f = ClumpTemplate::from_mesh(mesh, options, at)?;
    if let Some(d) = diameter {
        let s = d / f.template.equivalent_diameter();
        f.template = f.template.scaled(s).map_err(under(at))?;
        f.mesh_volume *= s * s * s;
    }
    Ok(f)
}

/// A named clump template of a scenario (`[[clump_templates]]`): pebbles, or a closed surface
/// mesh filled with pebbles (exactly one of the two).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClumpTemplateSpec {
    /// Name, unique among the templates.
    pub name: String,
    /// Pebbles as `[x, y, z, r]` in the template axes (m); radii > 0. Give this or `mesh`.
    #[serde(default)]
    pub pebbles: Option<Vec<[f64; 4]>>,
    /// A closed surface mesh (`.obj`, `.stl`; relative paths: to the scenario file) filled with
    /// inscribed pebbles ([`ClumpTemplate::from_mesh`]), in its own frame as the template axes.
    /// Give this or `pebbles`.
    #[serde(default)]
    pub mesh: Option<PathBuf>,
    /// With `mesh`: sample cells along the longest side, [4, 200] (default 24).
    #[serde(default)]
    pub resolution: Option<i64>,
    /// With `mesh`: stop once this share of the inside samples is covered, (0, 1] (default
    /// 0.95).
    #[serde(default)]
    pub coverage: Option<f64>,
    /// With `mesh`: at most this many pebbles, >= 1 (default 20).
    #[serde(default)]
    pub max_pebbles: Option<i64>,
    /// With `mesh`: stop when the largest remaining inscribed radius is below this fraction of
    /// the first pebble's, [0, 1) (default 0.2).
    #[serde(default)]
    pub min_radius: Option<f64>,
    /// Scale the template to this volume-equivalent diameter (m), (6 V / π)^{1/3}.
    #[serde(default)]
    pub diameter: Option<f64>,
    /// How the mass properties of the union are found (default `"auto"`).
    #[serde(default)]
    pub mass_method: MassMethodName,
    /// Relative tolerance of the quadratures, in [1e-14, 1e-2] (default 1e-10; with `mesh`,
    /// 1e-6).
    #[serde(default)]
    pub tolerance: Option<f64>,
}

impl ClumpTemplateSpec {
    /// The fill options as given.
    pub fn fill_keys(&self) -> FillKeys {
        FillKeys {
            resolution: self.resolution,
            coverage: self.coverage,
            max_pebbles: self.max_pebbles,
            min_radius: self.min_radius,
        }
    }

    /// The template; `at` names the entry in errors.
    pub fn build(&self, at: &str) -> Result<ClumpTemplate> {
        match (&self.pebbles, &self.mesh) {
            (Some(pebbles), None) => {
                if let Some(k) = self.fill_keys().given().next() {
                    return Err(Error::invalid(
                        field(at, k),
                        "given",
                        "is a fill option: only with `mesh`, not with `pebbles`",
                    ));
                }
                template_from_rows(pebbles, self.diameter, self.mass_method, self.tolerance, at)
            }
            (None, Some(path)) => {
                // The options are checked before the file is read.
                let o = self
                    .fill_keys()
                    .options(self.mass_method, self.tolerance, at)?;
                let mesh = MeshWall::read(path, WeldTolerance::default())?;
                Ok(template_from_mesh(&mesh, &o, self.diameter, at)?.template)
            }
            (Some(_), Some(_)) => Err(Error::invalid(
                field(at, "mesh"),
                "given with pebbles",
                "give either `pebbles` or `mesh`, not both",
            )),
            (None, None) => Err(Error::invalid(
                field(at, "pebbles"),
                "none",
                "give `pebbles` (rows x, y, z, r) or `mesh` (a closed surface file)",
            )),
        }
    }
}

fn identity() -> [f64; 4] {
    [1.0, 0.0, 0.0, 0.0]
}

/// One clump of a scenario (`[[clumps]]`): a template placed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClumpPlacement {
    /// The template's name.
    pub template: String,
    /// Where the template's origin goes (m).
    pub origin: [f64; 3],
    /// Rotation of the template axes, quaternion (w, x, y, z), normalised (default identity).
    #[serde(default = "identity")]
    pub orientation: [f64; 4],
    /// Density (kg/m³), > 0.
    pub density: f64,
    /// Group of the pebbles (default `"ball"`).
    #[serde(default = "crate::body::default_group")]
    pub group: String,
    /// Velocity of the centre of mass (m/s).
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Angular velocity (rad/s, global axes).
    #[serde(default)]
    pub spin: [f64; 3],
}

fn one() -> u64 {
    1
}
fn tries() -> u32 {
    10_000
}

/// Clumps of one template at random positions and orientations in a box
/// (`[[clump_clouds]]`; see the module notes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClumpCloud {
    /// The template's name.
    pub template: String,
    /// Number of clumps.
    pub count: usize,
    /// Box corner (m).
    pub lo: [f64; 3],
    /// Opposite box corner (m).
    pub hi: [f64; 3],
    /// Density (kg/m³), > 0.
    pub density: f64,
    /// Group of the pebbles (default `"ball"`).
    #[serde(default = "crate::body::default_group")]
    pub group: String,
    /// Seed of the generator (default 1).
    #[serde(default = "one")]
    pub seed: u64,
    /// Placement attempts per clump before giving up (default 10000).
    #[serde(default = "tries")]
    pub max_attempts: u32,
}

/// The radius of a template's bounding sphere about its centroid (m).
pub fn bounding_radius(t: &ClumpTemplate) -> f64 {
    let c = t.mass_properties().centroid;
    t.pebbles()
        .iter()
        .map(|p| (v3(p.centre) - c).norm() + p.radius)
        .fold(0.0, f64::max)
}

impl ClumpCloud {
    /// The clumps, reproducible from the seed; `at` names the entry in errors.
    pub fn generate(&self, template: &Arc<ClumpTemplate>, at: &str) -> Result<Vec<ClumpSpec>> {
        check_positive(&format!("{at}.density"), self.density)?;
        check_finite3(&format!("{at}.lo"), self.lo)?;
        check_finite3(&format!("{at}.hi"), self.hi)?;
        if self.group.is_empty() {
            return Err(Error::invalid(
                format!("{at}.group"),
                "\"\"",
                "must be a non-empty name",
            ));
        }
        let rb = bounding_radius(template);
        for k in 0..3 {
            if self.hi[k] - self.lo[k] <= 2.0 * rb {
                return Err(Error::invalid(
                    format!("{at}.hi[{k}]"),
                    self.hi[k],
                    format!(
                        "the box must be wider than the template's bounding sphere ({:.4e} m across) from lo[{k}] = {}",
                        2.0 * rb,
                        self.lo[k]
                    ),
                ));
            }
        }
        let mut rng = Rng::new(self.seed);
        let centres = place_without_overlap(
            &mut rng,
            self.count,
            rb,
            self.lo,
            self.hi,
            self.max_attempts,
            |_| rb,
        )
        .map_err(|n| {
            Error::invalid(
                format!("{at}.count"),
                self.count,
                format!(
                    "only {n} clumps fit without their bounding spheres ({:.4e} m across) overlapping after {} attempts; use a bigger box or fewer clumps",
                    2.0 * rb,
                    self.max_attempts
                ),
            )
        })?;
        let centroid = template.mass_properties().centroid;
        Ok(centres
            .into_iter()
            .map(|(p, _)| {
                let [w, x, y, z] = rng.rotation();
                let q = UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z));
                // The centroid lands on the drawn centre: origin = p − q · c.
                let origin = v3(p) - q.transform_vector(&centroid);
                let mut s =
                    ClumpSpec::new(template.clone(), self.density, crate::math::arr(&origin))
                        .group(&self.group);
                s.orientation = [w, x, y, z];
                s
            })
            .collect())
    }
}

/// Adds a scenario's clumps to `m`: builds the templates, then the `[[clumps]]` (all-or-nothing,
/// named `clumps[k]`), then each cloud. Template names must be unique and non-empty; a clump or
/// cloud naming an unknown template is an error listing the known ones.
pub(crate) fn add_scenario_clumps(
    m: &mut Model,
    templates: &[ClumpTemplateSpec],
    clumps: &[ClumpPlacement],
    clouds: &[ClumpCloud],
) -> Result<()> {
    let mut by_name: BTreeMap<&str, Arc<ClumpTemplate>> = BTreeMap::new();
    for (k, t) in templates.iter().enumerate() {
        let at = format!("clump_templates[{k}]");
        if t.name.is_empty() {
            return Err(Error::invalid(
                format!("{at}.name"),
                "\"\"",
                "must be a non-empty name",
            ));
        }
        if by_name.contains_key(t.name.as_str()) {
            return Err(Error::invalid(
                format!("{at}.name"),
                format!("{:?}", t.name),
                "must be unique among the clump_templates",
            ));
        }
        by_name.insert(&t.name, Arc::new(t.build(&at)?));
    }
    let lookup = |at: &str, name: &str| -> Result<Arc<ClumpTemplate>> {
        by_name.get(name).cloned().ok_or_else(|| {
            let known: Vec<&str> = by_name.keys().copied().collect();
            Error::invalid(
                format!("{at}.template"),
                format!("{name:?}"),
                match known.is_empty() {
                    true => "is not a template (no [[clump_templates]] given)".to_string(),
                    false => format!("is not a template (known: {})", known.join(", ")),
                },
            )
        })
    };
    let specs = clumps
        .iter()
        .enumerate()
        .map(|(k, c)| {
            Ok(ClumpSpec {
                template: lookup(&format!("clumps[{k}]"), &c.template)?,
                density: c.density,
                origin: c.origin,
                orientation: c.orientation,
                group: c.group.clone(),
                velocity: c.velocity,
                spin: c.spin,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    if !specs.is_empty() {
        m.add_clumps(&specs)?;
    }
    for (k, c) in clouds.iter().enumerate() {
        let at = format!("clump_clouds[{k}]");
        let t = lookup(&at, &c.template)?;
        let specs = c.generate(&t, &at)?;
        m.add_clumps(&specs)?;
    }
    Ok(())
}
