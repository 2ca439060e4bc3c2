//! Clumps at the Python edge: pebble tables (or template dicts) in, templates through dem-core's
//! [`template_from_rows`] and [`template_from_mesh`] (the same paths as a scenario's
//! `[[clump_templates]]`), a clump's state and a template's mass properties out as dicts.
//! `Model`'s clump methods (`model.rs`) call these.

use crate::convert::{array_n3, array_rows, as_f64_array, shape_text, vec3, vec3s};
use crate::error::{core, invalid, released};
use dem_core::clump::spec::{FillKeys, MassMethodName, template_from_mesh, template_from_rows};
use dem_core::clump::{ClumpBody, ClumpTemplate, MassSource, Pebble};
use dem_core::math::arr;
use dem_core::{ClumpSpec, Error};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;

/// Rows of four numbers, `(n, 4)` (or one row as `(4,)`).
fn rows4(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; 4]>> {
    let arr = as_f64_array(obj, name)?;
    let ro = arr.readonly();
    let a = ro.as_array();
    match a.shape() {
        [4] => Ok(vec![[a[[0]], a[[1]], a[[2]], a[[3]]]]),
        [_, 4] => Ok(a.outer_iter().map(|r| [r[0], r[1], r[2], r[3]]).collect()),
        s => Err(invalid(
            name,
            shape_text(s),
            "must have shape (n, 4): x, y, z, r per pebble",
        )),
    }
}

/// A quaternion for each of `n` clumps: `(4,)` for all, `(n, 4)` one each.
fn quaternions(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<[f64; 4]>> {
    let arr = as_f64_array(obj, name)?;
    let ro = arr.readonly();
    let a = ro.as_array();
    match a.shape() {
        [4] => Ok(vec![[a[[0]], a[[1]], a[[2]], a[[3]]]; n]),
        [m, 4] if *m == n => Ok(a.outer_iter().map(|r| [r[0], r[1], r[2], r[3]]).collect()),
        s => Err(invalid(
            name,
            shape_text(s),
            format!("must have shape (4,) or ({n}, 4): (w, x, y, z)"),
        )),
    }
}

/// The keys of a template dict that [`given_template`] reads (the others are derived figures).
const TEMPLATE_KEYS: [&str; 4] = ["pebbles", "volume", "centroid", "inertia_per_density"];

/// A template from a template dict (as `clump_template_mass` and `clump_template_from_mesh`
/// return): its `pebbles` and its mass properties as given (`volume`, `centroid`,
/// `inertia_per_density` per unit density), so a template round-trips without a new
/// quadrature. Errors name `pebbles[<key>]`.
fn given_template(d: &Bound<'_, PyDict>) -> PyResult<ClumpTemplate> {
    let mut got = Vec::with_capacity(4);
    for k in TEMPLATE_KEYS {
        match d.get_item(k)? {
            Some(v) => got.push(v),
            None => {
                return Err(invalid(
                    "pebbles",
                    format!("a dict without {k:?}"),
                    format!(
                        "must be a pebble table (n, 4) or a template dict with the keys {}",
                        TEMPLATE_KEYS.join(", ")
                    ),
                ));
            }
        }
    }
    let rows = rows4(&got[0], "pebbles[\"pebbles\"]")?;
    let volume: f64 = got[1].extract().map_err(|_| {
        invalid(
            "pebbles[\"volume\"]",
            got[1].to_string(),
            "must be a number (m³)",
        )
    })?;
    let centroid = vec3(&got[2], "pebbles[\"centroid\"]")?;
    let j = vec3s(&got[3], "pebbles[\"inertia_per_density\"]")?;
    let j: [[f64; 3]; 3] = j.try_into().map_err(|j: Vec<[f64; 3]>| {
        invalid(
            "pebbles[\"inertia_per_density\"]",
            format!("shape ({}, 3)", j.len()),
            "must have shape (3, 3)",
        )
    })?;
    let pebbles = rows
        .iter()
        .map(|p| Pebble::new([p[0], p[1], p[2]], p[3]))
        .collect();
    core(|| {
        ClumpTemplate::with_given_mass(pebbles, volume, centroid, j).map_err(|e| match e {
            Error::InvalidParameter {
                field,
                value,
                allowed,
            } => Error::InvalidParameter {
                // `pebbles[1].radius` is a row of the dict's pebble table; the others its keys.
                field: match field.strip_prefix("pebbles") {
                    Some(rest) => format!("pebbles[\"pebbles\"]{rest}"),
                    None => format!("pebbles[{field:?}]"),
                },
                value,
                allowed,
            },
            e => e,
        })
    })
}

/// A template from a pebble table `(n, 4)` (x, y, z, r in template axes, m), or from a template
/// dict (see [`given_template`]; then `mass_method` must be `"auto"` and `tolerance` `None`),
/// scaled to the volume-equivalent `diameter` when given. Errors name `pebbles[k].radius`,
/// `diameter`, `mass_method`, `tolerance`.
pub(crate) fn template(
    pebbles: &Bound<'_, PyAny>,
    diameter: Option<f64>,
    mass_method: &str,
    tolerance: Option<f64>,
) -> PyResult<ClumpTemplate> {
    if let Ok(d) = pebbles.cast::<PyDict>() {
        let why = "must be left out with a template dict (its mass properties are given)";
        if mass_method != "auto" {
            return Err(invalid("mass_method", format!("{mass_method:?}"), why));
        }
        if let Some(t) = tolerance {
            return Err(invalid("tolerance", t, why));
        }
        let t = given_template(d)?;
        return match diameter {
            None => Ok(t),
            Some(dm) => core(|| {
                dem_core::error::check_positive("diameter", dm)?;
                t.scaled_to_diameter(dm)
            }),
        };
    }
    let rows = rows4(pebbles, "pebbles")?;
    core(|| {
        let method = MassMethodName::from_name("mass_method", mass_method)?;
        template_from_rows(&rows, diameter, method, tolerance, "")
    })
}

/// The placement arguments of `add_clump` or `add_clumps` (Python objects, not yet converted).
pub(crate) struct Placement<'a, 'py> {
    pub origins: &'a Bound<'py, PyAny>,
    pub orientations: Option<&'a Bound<'py, PyAny>>,
    pub velocities: Option<&'a Bound<'py, PyAny>>,
    pub spins: Option<&'a Bound<'py, PyAny>>,
    /// One clump (`add_clump`: the arguments' names are singular, `origin` of shape (3,)).
    pub one: bool,
}

/// Clump specs of one template: `origins` `(3,)` or `(n, 3)`; `orientations`, `velocities`,
/// `spins` one for all or one each; errors name the arguments.
pub(crate) fn specs(
    template: ClumpTemplate,
    density: f64,
    group: &str,
    at: Placement<'_, '_>,
) -> PyResult<Vec<ClumpSpec>> {
    let name = |many: &'static str, one: &'static str| if at.one { one } else { many };
    let origins = match at.one {
        true => vec![crate::convert::vec3(at.origins, "origin")?],
        false => crate::convert::vec3s(at.origins, "origins")?,
    };
    let n = origins.len();
    let q = match at.orientations {
        Some(q) => quaternions(q, name("orientations", "orientation"), n)?,
        None => vec![[1.0, 0.0, 0.0, 0.0]; n],
    };
    let each3 = |v: Option<&Bound<'_, PyAny>>, name| match v {
        Some(v) => crate::convert::vec3_each(v, name, n),
        None => Ok(vec![[0.0; 3]; n]),
    };
    let v = each3(at.velocities, name("velocities", "velocity"))?;
    let w = each3(at.spins, name("spins", "spin"))?;
    let t = Arc::new(template);
    Ok((0..n)
        .map(|k| ClumpSpec {
            template: t.clone(),
            density,
            origin: origins[k],
            orientation: q[k],
            group: group.to_string(),
            velocity: v[k],
            spin: w[k],
        })
        .collect())
}

/// Drops the `clumps[0].` that dem-core puts before the field of one clump's error (Python's
/// `add_clump` takes its fields by their own names).
pub(crate) fn one_clump(e: Error) -> Error {
    match e {
        Error::InvalidParameter {
            field,
            value,
            allowed,
        } => Error::InvalidParameter {
            field: field
                .strip_prefix("clumps[0].")
                .map(str::to_string)
                .unwrap_or(field),
            value,
            allowed,
        },
        e => e,
    }
}

/// A clump's state as a dict (see `Model.clump_state`).
pub(crate) fn state<'py>(py: Python<'py>, b: &ClumpBody) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let v3 = |v: &dem_core::math::Vec3| PyArray1::from_vec(py, arr(v).to_vec());
    let q = b.orientation();
    d.set_item("position", v3(&b.position()))?;
    d.set_item("velocity", v3(&b.velocity()))?;
    d.set_item(
        "orientation",
        PyArray1::from_vec(py, vec![q.w, q.i, q.j, q.k]),
    )?;
    d.set_item("spin", v3(&b.spin()))?;
    d.set_item("angular_momentum", v3(&b.angular_momentum()))?;
    d.set_item("mass", b.mass())?;
    d.set_item("principal_inertia", v3(&b.principal_inertia()))?;
    d.set_item(
        "kinetic_energy",
        b.translational_energy() + b.rotational_energy(),
    )?;
    Ok(d)
}

/// The mass properties of the union of the pebbles ``(n, 4)`` (x, y, z, r in the template's
/// axes, m), per unit density, in the template's axes.
///
/// ``diameter`` (m) scales the template to that volume-equivalent diameter first (lengths × s,
/// volume × s³, inertia × s⁵). ``mass_method`` is ``"auto"`` (closed form for one or two pebbles,
/// closed form plus a cap-overlap quadrature otherwise), ``"cap_quadrature"`` or
/// ``"ray_quadrature"`` (the purely numerical check); ``tolerance`` is the quadratures' relative
/// tolerance in [1e-14, 1e-2] (default 1e-10).
///
/// Returns a dict: ``volume`` (m³), ``centroid`` (m, shape (3,)), ``inertia_per_density`` (about
/// the centroid, m⁵, shape (3, 3); × density gives kg·m²), ``principal_moments`` (m⁵, ascending,
/// shape (3,)), ``principal_axes`` (the rotation from the principal frame to the template axes,
/// quaternion (w, x, y, z)), ``equivalent_diameter`` (m), ``bounding_radius`` (m, about the
/// centroid), ``pebbles`` (the table used, scaled, shape (n, 4)), ``source`` (``"closed_form"``,
/// ``"cap_quadrature"`` or ``"ray_quadrature"``) and ``error_estimate`` (m⁵, 0 for a closed
/// form).
#[pyfunction]
#[pyo3(signature = (pebbles, diameter = None, mass_method = "auto", tolerance = None))]
fn clump_template_mass<'py>(
    py: Python<'py>,
    pebbles: &Bound<'py, PyAny>,
    diameter: Option<f64>,
    mass_method: &str,
    tolerance: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let t = template(pebbles, diameter, mass_method, tolerance)?;
    template_dict(py, &t)
}

/// A template as the dict `clump_template_mass` returns (which `add_clump` takes back).
fn template_dict<'py>(py: Python<'py>, t: &ClumpTemplate) -> PyResult<Bound<'py, PyDict>> {
    let mp = t.mass_properties();
    let d = PyDict::new(py);
    d.set_item("volume", mp.volume)?;
    d.set_item(
        "centroid",
        PyArray1::from_vec(py, arr(&mp.centroid).to_vec()),
    )?;
    let j = &mp.inertia_per_density;
    d.set_item(
        "inertia_per_density",
        array_n3(py, (0..3).map(|r| [j[(r, 0)], j[(r, 1)], j[(r, 2)]]))?,
    )?;
    d.set_item(
        "principal_moments",
        PyArray1::from_vec(py, mp.principal_moments.to_vec()),
    )?;
    let q = mp.principal_axes;
    d.set_item(
        "principal_axes",
        PyArray1::from_vec(py, vec![q.w, q.i, q.j, q.k]),
    )?;
    d.set_item("equivalent_diameter", t.equivalent_diameter())?;
    d.set_item("bounding_radius", dem_core::clump::spec::bounding_radius(t))?;
    d.set_item(
        "pebbles",
        array_rows(
            py,
            t.pebbles()
                .iter()
                .map(|p| [p.centre[0], p.centre[1], p.centre[2], p.radius]),
        )?,
    )?;
    let source = match mp.source {
        MassSource::ClosedForm => "closed_form",
        MassSource::CapQuadrature => "cap_quadrature",
        MassSource::RayQuadrature => "ray_quadrature",
        MassSource::Given => "given",
    };
    d.set_item("source", source)?;
    d.set_item("error_estimate", mp.error_estimate)?;
    Ok(d)
}

/// A clump template filling a closed surface mesh with inscribed pebbles (dem-core's
/// ``ClumpTemplate::from_mesh``, the same path as a scenario's ``[[clump_templates]]`` with
/// ``mesh = ...``), in the mesh's own frame as the template axes.
///
/// The mesh is a file (``path``: ``.stl`` or ``.obj``) or ``vertices`` (n, 3) and ``triangles``
/// (m, 3), its vertices welded within ``weld_tolerance`` (default 1e-7 of the bounding-box
/// diagonal). Fill options (``None``: the core's default): ``resolution``, sample cells along the
/// longest side in [4, 200] (24); ``coverage``, the covered share of the inside samples to stop
/// at, in (0, 1] (0.95); ``max_pebbles`` >= 1 (20); ``min_radius``, the smallest pebble over the
/// first, in [0, 1) (0.2). ``diameter`` scales the result to that volume-equivalent diameter (m).
/// The union's mass by ``mass_method`` (``"auto"`` is the cap quadrature) at ``tolerance``
/// (default 1e-6).
///
/// Returns the dict of :func:`clump_template_mass` (``pebbles`` (n, 4), ``volume``,
/// ``centroid``, ``inertia_per_density``, ...) plus what the filling achieved: ``covered`` (share
/// of the inside samples covered), ``volume_ratio`` (the union's volume over the mesh's),
/// ``mesh_volume`` (m³, scaled with ``diameter``) and ``samples`` (inside samples used). Pass
/// it as ``pebbles`` to :meth:`Model.add_clump` or :meth:`Model.add_clumps`: its mass properties
/// are used as they are. The GIL is released while it fills.
#[pyfunction]
#[pyo3(signature = (path = None, *, vertices = None, triangles = None, resolution = None, coverage = None, max_pebbles = None, min_radius = None, diameter = None, mass_method = "auto", tolerance = None, weld_tolerance = None))]
#[allow(clippy::too_many_arguments)]
fn clump_template_from_mesh<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    vertices: Option<&Bound<'py, PyAny>>,
    triangles: Option<&Bound<'py, PyAny>>,
    resolution: Option<i64>,
    coverage: Option<f64>,
    max_pebbles: Option<i64>,
    min_radius: Option<f64>,
    diameter: Option<f64>,
    mass_method: &str,
    tolerance: Option<f64>,
    weld_tolerance: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = crate::convert::mesh_spec("mesh", path, vertices, triangles, weld_tolerance)?;
    let keys = FillKeys {
        resolution,
        coverage,
        max_pebbles,
        min_radius,
    };
    let f = released(py, || {
        let method = MassMethodName::from_name("mass_method", mass_method)?;
        let options = keys.options(method, tolerance, "")?;
        let mesh = spec.build("mesh")?;
        template_from_mesh(&mesh, &options, diameter, "")
    })?;
    let d = template_dict(py, &f.template)?;
    d.set_item("covered", f.covered)?;
    d.set_item("volume_ratio", f.volume_ratio)?;
    d.set_item("mesh_volume", f.mesh_volume)?;
    d.set_item("samples", f.samples)?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(clump_template_mass, m)?)?;
    m.add_function(wrap_pyfunction!(clump_template_from_mesh, m)?)?;
    Ok(())
}
