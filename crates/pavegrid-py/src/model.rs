//! `pavegrid.Model`: a thin wrapper of [`dem_core::Model`]. It converts and validates shapes,
//! releases the GIL around long calls and maps errors; all physics stays in dem-core.

use crate::clump;
use crate::convert::{
    Axes, array_n3, array1, floats_each, from_map, id_pairs, kwargs_map, str_array, to_py, vec2,
    vec3, vec3_each, vec3s,
};
use crate::error::{IntoPy, ToPyErr, core, guard, invalid, released, watched_outcome};
use crate::watch::Runs;
use dem_core::contact_model::LinearPbondProps;
use dem_core::math::arr;
use dem_core::{BallSpec, Fixity, Model, ModelProps, Progress, Servo, SimParams, Wall};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;
use std::path::PathBuf;

/// A discrete-element model: balls, walls, contacts and their models, servos.
///
/// Keyword arguments are the simulation parameters (``SimParams``), for example
/// ``Model(time_step=1e-6, local_damping=0.7, gravity=(0, 0, -9.81))``; ``time_step`` is a
/// number (s) or ``"auto"``. Unknown keys and out-of-range values raise :class:`ConfigError`.
///
/// Units are SI (m, kg, s, N, Pa, rad). Contact normal forces are tension-positive, wall stresses
/// compression-positive. Arrays returned by the model are copies.
#[pyclass(name = "Model", module = "pavegrid")]
pub struct PyModel {
    inner: Model,
}

impl PyModel {
    /// Wraps a model made in Rust (a triaxial specimen's, or the state a failed run reached).
    pub(crate) fn from_inner(inner: Model) -> Self {
        PyModel { inner }
    }

    /// Dense indices in ascending id order. dem-core reorders balls along a space-filling curve
    /// for locality; Python sees them in the stable order they were added in (ids are assigned
    /// increasing).
    fn order(&self) -> Vec<usize> {
        let ids = self.inner.ball_ids();
        let mut idx: Vec<usize> = (0..ids.len()).collect();
        if !ids.is_sorted() {
            idx.sort_unstable_by_key(|&i| ids[i]);
        }
        idx
    }

    fn rows3<'py>(
        &self,
        py: Python<'py>,
        col: &[dem_core::math::Vec3],
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array_n3(py, self.order().into_iter().map(|i| arr(&col[i])))
    }

    fn rows1<'py>(&self, py: Python<'py>, col: &[f64]) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.order().into_iter().map(|i| col[i]).collect())
    }

    fn wall(&self, name: &str) -> PyResult<usize> {
        self.inner.wall_index(name).py()
    }

    fn new_walls(&self, from: usize) -> Vec<String> {
        self.inner.walls()[from..]
            .iter()
            .map(|w| w.name.clone())
            .collect()
    }

    /// Calls `f(model, k, id)` for each id, after checking every id with `check` so that a bad one
    /// changes nothing.
    fn each_checked(
        &mut self,
        ids: &[u64],
        check: fn(&Model, u64) -> dem_core::Result<usize>,
        mut f: impl FnMut(&mut Model, usize, u64) -> dem_core::Result<()>,
    ) -> PyResult<()> {
        for &id in ids {
            check(&self.inner, id).py()?;
        }
        core(|| {
            for (k, &id) in ids.iter().enumerate() {
                f(&mut self.inner, k, id)?;
            }
            Ok(())
        })
    }

    /// [`PyModel::each_checked`] over ball ids.
    fn each_id(
        &mut self,
        ids: &[u64],
        f: impl FnMut(&mut Model, usize, u64) -> dem_core::Result<()>,
    ) -> PyResult<()> {
        self.each_checked(ids, Model::index_of, f)
    }

    /// [`PyModel::each_checked`] over clump ids.
    fn each_clump(
        &mut self,
        ids: &[u64],
        f: impl FnMut(&mut Model, usize, u64) -> dem_core::Result<()>,
    ) -> PyResult<()> {
        self.each_checked(ids, Model::clump_index, f)
    }
}

#[pymethods]
impl PyModel {
    #[new]
    #[pyo3(signature = (**params))]
    fn new(params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let map = kwargs_map(params)?;
        let p: SimParams = from_map("Model(**params)", &map, &[]).py()?;
        Ok(PyModel {
            inner: core(|| Model::new(p))?,
        })
    }

    /// The simulation parameters, as a dict (``time_step`` is a float or ``"auto"``).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, self.inner.params())
    }

    /// Changes some simulation parameters; the others keep their values.
    ///
    /// Takes the same keywords as :class:`Model`. The whole set is validated before anything
    /// changes.
    #[pyo3(signature = (**params))]
    fn set_params(&mut self, params: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let mut map = match serde_json::to_value(self.inner.params()) {
            Ok(Value::Object(m)) => m,
            _ => {
                return Err(pyo3::exceptions::PyRuntimeError::new_err(
                    "SimParams did not serialize to an object",
                ));
            }
        };
        for (k, v) in kwargs_map(params)? {
            map.insert(k, v);
        }
        let p: SimParams = from_map("Model.set_params(**params)", &map, &[]).py()?;
        core(|| self.inner.set_params(p))
    }

    /// Runs the parallel passes on ``n`` threads (``None``: all cores, rayon's global pool).
    ///
    /// Results are bitwise identical for any thread count.
    #[pyo3(signature = (n))]
    fn set_threads(&mut self, n: Option<i64>) -> PyResult<()> {
        let n = match n {
            None => None,
            Some(k) if k >= 1 => Some(k as usize),
            Some(k) => return Err(invalid("threads", k, "must be >= 1 or None")),
        };
        core(|| self.inner.set_threads(n))
    }

    // ------------------------------------------------------------------------------ balls

    /// Adds balls; returns their ids (``uint64``, shape ``(n,)``), in the order given.
    ///
    /// Parameters
    /// ----------
    /// positions : array_like, shape (n, 3)
    ///     Centres (m). ``(3,)`` adds one ball.
    /// radii : float or array_like, shape (n,)
    ///     Radii (m), > 0.
    /// density : float or array_like, shape (n,)
    ///     Densities (kg/m³), > 0.
    /// group : str
    ///     Group name used by the contact-model assignment table.
    /// velocities, spins : array_like, shape (3,) or (n, 3), optional
    ///     Initial velocities (m/s) and angular velocities (rad/s).
    ///
    /// Balls are validated all together: on error none is added.
    #[pyo3(signature = (positions, radii, density, group = "ball", velocities = None, spins = None))]
    fn add_balls<'py>(
        &mut self,
        py: Python<'py>,
        positions: &Bound<'py, PyAny>,
        radii: &Bound<'py, PyAny>,
        density: &Bound<'py, PyAny>,
        group: &str,
        velocities: Option<&Bound<'py, PyAny>>,
        spins: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<u64>>> {
        let pos = vec3s(positions, "positions")?;
        let n = pos.len();
        let r = floats_each(radii, "radii", n)?;
        let rho = floats_each(density, "density", n)?;
        let vel = match velocities {
            Some(v) => vec3_each(v, "velocities", n)?,
            None => vec![[0.0; 3]; n],
        };
        let spin = match spins {
            Some(w) => vec3_each(w, "spins", n)?,
            None => vec![[0.0; 3]; n],
        };
        let specs: Vec<BallSpec> = (0..n)
            .map(|k| BallSpec {
                position: pos[k],
                radius: r[k],
                density: rho[k],
                group: group.to_string(),
                velocity: vel[k],
                spin: spin[k],
            })
            .collect();
        let ids = core(|| self.inner.add_balls(&specs))?;
        Ok(array1(py, ids))
    }

    /// Deletes balls (an id or a sequence of ids) with their contacts.
    fn delete_balls(&mut self, ids: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = crate::convert::ids(ids, "ids")?;
        core(|| self.inner.delete_balls(&v))
    }

    /// Sets which velocity components of balls are imposed rather than integrated.
    ///
    /// ``translation`` and ``rotation`` are a bool (all three axes) or three bools (x, y, z). The
    /// default fixes everything; ``set_fixity(ids, False, False)`` frees the balls. A fixed ball
    /// still moves with its (imposed) velocity.
    #[pyo3(signature = (ids, translation = Axes::ALL, rotation = Axes::ALL), text_signature = "($self, ids, translation=True, rotation=True)")]
    fn set_fixity(
        &mut self,
        ids: &Bound<'_, PyAny>,
        translation: Axes,
        rotation: Axes,
    ) -> PyResult<()> {
        let fix = Fixity::new(translation.0, rotation.0);
        let v = crate::convert::ids(ids, "ids")?;
        self.each_id(&v, |m, _, id| m.set_fixity(id, fix))
    }

    /// Sets the fixity of every ball of ``group`` (see :meth:`set_fixity`); returns how many.
    #[pyo3(signature = (group, translation = Axes::ALL, rotation = Axes::ALL), text_signature = "($self, group, translation=True, rotation=True)")]
    fn fix_group(&mut self, group: &str, translation: Axes, rotation: Axes) -> PyResult<usize> {
        let fix = Fixity::new(translation.0, rotation.0);
        core(|| self.inner.set_group_fixity(group, fix))
    }

    /// Sets ball velocities (m/s): ``v`` of shape ``(3,)`` for all, or ``(n, 3)``.
    fn set_velocity(&mut self, ids: &Bound<'_, PyAny>, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let ids = crate::convert::ids(ids, "ids")?;
        let v = vec3_each(v, "v", ids.len())?;
        self.each_id(&ids, |m, k, id| m.set_velocity(id, v[k]))
    }

    /// Sets ball angular velocities (rad/s): ``w`` of shape ``(3,)`` for all, or ``(n, 3)``.
    fn set_spin(&mut self, ids: &Bound<'_, PyAny>, w: &Bound<'_, PyAny>) -> PyResult<()> {
        let ids = crate::convert::ids(ids, "ids")?;
        let w = vec3_each(w, "w", ids.len())?;
        self.each_id(&ids, |m, k, id| m.set_spin(id, w[k]))
    }

    /// Moves balls to new centres (m); contacts are re-detected before the next cycle.
    fn set_position(&mut self, ids: &Bound<'_, PyAny>, x: &Bound<'_, PyAny>) -> PyResult<()> {
        let ids = crate::convert::ids(ids, "ids")?;
        let x = vec3_each(x, "x", ids.len())?;
        self.each_id(&ids, |m, k, id| m.set_position(id, x[k]))
    }

    /// Sets a constant applied force (N) and moment (N·m) on balls, ``(3,)`` or ``(n, 3)`` each.
    #[pyo3(signature = (ids, force = None, moment = None))]
    fn set_applied_load(
        &mut self,
        ids: &Bound<'_, PyAny>,
        force: Option<&Bound<'_, PyAny>>,
        moment: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let ids = crate::convert::ids(ids, "ids")?;
        let n = ids.len();
        let f = match force {
            Some(f) => vec3_each(f, "force", n)?,
            None => vec![[0.0; 3]; n],
        };
        let mo = match moment {
            Some(m) => vec3_each(m, "moment", n)?,
            None => vec![[0.0; 3]; n],
        };
        self.each_id(&ids, |m, k, id| m.set_applied_load(id, f[k], mo[k]))
    }

    /// Ids of the balls of ``group`` (``uint64``).
    fn group_ids<'py>(&self, py: Python<'py>, group: &str) -> PyResult<Bound<'py, PyArray1<u64>>> {
        Ok(array1(py, self.inner.group_ids(group).py()?))
    }

    /// Every group name known to the model (ball and wall groups), in creation order.
    #[getter]
    fn group_names(&self) -> Vec<String> {
        self.inner.groups().to_vec()
    }

    /// Number of balls.
    #[getter]
    fn ball_count(&self) -> usize {
        self.inner.ball_count()
    }

    fn __len__(&self) -> usize {
        self.inner.ball_count()
    }

    /// Ball ids (``uint64``, shape ``(n,)``), ascending: the order the balls were added in, which
    /// every other per-ball array follows.
    #[getter]
    fn ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        let ids = self.inner.ball_ids();
        array1(py, self.order().iter().map(|&i| ids[i]).collect())
    }

    /// Ball centres (m), shape ``(n, 3)``.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.rows3(py, &self.inner.balls().pos)
    }

    /// Ball velocities (m/s), shape ``(n, 3)``.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.rows3(py, &self.inner.balls().vel)
    }

    /// Ball angular velocities (rad/s), shape ``(n, 3)``.
    #[getter]
    fn spins<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.rows3(py, &self.inner.balls().spin)
    }

    /// Out-of-balance forces of the last cycle (contacts + gravity + applied loads) (N), shape
    /// ``(n, 3)``.
    #[getter]
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = &self.inner;
        array_n3(
            py,
            self.order()
                .into_iter()
                .map(|i| arr(&m.unbalanced_force(i))),
        )
    }

    /// Out-of-balance moments of the last cycle (N·m), shape ``(n, 3)``.
    #[getter]
    fn moments<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.rows3(py, &self.inner.balls().moment)
    }

    /// Ball radii (m), shape ``(n,)``.
    #[getter]
    fn radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.rows1(py, &self.inner.balls().radius)
    }

    /// Ball (gravitational) masses (kg), shape ``(n,)``.
    #[getter]
    fn masses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.rows1(py, &self.inner.balls().mass)
    }

    /// Group name of each ball (a ``str`` array, shape ``(n,)``).
    #[getter]
    fn groups<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let names = self.inner.groups();
        let g = self.inner.ball_groups();
        str_array(
            py,
            self.order()
                .into_iter()
                .map(|i| names[g[i] as usize].clone())
                .collect(),
        )
    }

    // ------------------------------------------------------------------------------ clumps

    /// Adds one clump, a rigid grain of overlapping spheres ("pebbles"); returns its id.
    ///
    /// ``pebbles`` is an ``(n, 4)`` array-like of x, y, z, r in the template's axes (m); the mass
    /// and inertia are those of their union (see :func:`clump_template_mass`, which takes the
    /// same ``diameter``, ``mass_method`` and ``tolerance``). It may instead be a template dict
    /// as :func:`clump_template_mass` or :func:`clump_template_from_mesh` return: its
    /// ``pebbles`` with its ``volume``, ``centroid`` and ``inertia_per_density`` as given (no
    /// new quadrature; ``mass_method`` and ``tolerance`` left out). ``diameter`` (m) scales the
    /// template to that volume-equivalent diameter. The template's origin goes to ``origin``
    /// (m), turned by ``orientation`` (quaternion (w, x, y, z), normalised); it starts with
    /// ``velocity`` (m/s, of the centre of mass) and ``spin`` (rad/s, global axes). The pebbles
    /// become balls of ``group`` (see :meth:`clump_pebbles`) that move with their clump: setting
    /// a pebble's velocity, spin, position or fixity, or deleting it, is an error (use the
    /// clump's setters).
    #[pyo3(signature = (pebbles, density, origin, orientation = None, group = "ball", velocity = None, spin = None, diameter = None, *, mass_method = "auto", tolerance = None), text_signature = "($self, pebbles, density, origin, orientation=(1.0, 0.0, 0.0, 0.0), group=\"ball\", velocity=None, spin=None, diameter=None, *, mass_method=\"auto\", tolerance=None)")]
    #[allow(clippy::too_many_arguments)]
    fn add_clump(
        &mut self,
        pebbles: &Bound<'_, PyAny>,
        density: f64,
        origin: &Bound<'_, PyAny>,
        orientation: Option<&Bound<'_, PyAny>>,
        group: &str,
        velocity: Option<&Bound<'_, PyAny>>,
        spin: Option<&Bound<'_, PyAny>>,
        diameter: Option<f64>,
        mass_method: &str,
        tolerance: Option<f64>,
    ) -> PyResult<u64> {
        let t = clump::template(pebbles, diameter, mass_method, tolerance)?;
        let at = clump::Placement {
            origins: origin,
            orientations: orientation,
            velocities: velocity,
            spins: spin,
            one: true,
        };
        let specs = clump::specs(t, density, group, at)?;
        core(|| self.inner.add_clump(&specs[0]).map_err(clump::one_clump))
    }

    /// Adds clumps of one template (built once; arguments as :meth:`add_clump`) at ``origins``
    /// ``(m, 3)``; ``orientations`` ``(4,)`` or ``(m, 4)``, ``velocities`` and ``spins`` ``(3,)``
    /// or ``(m, 3)``. Returns the clump ids (``uint64``). All-or-nothing: on error none is added.
    #[pyo3(signature = (pebbles, density, origins, orientations = None, group = "ball", velocities = None, spins = None, diameter = None, *, mass_method = "auto", tolerance = None))]
    #[allow(clippy::too_many_arguments)]
    fn add_clumps<'py>(
        &mut self,
        py: Python<'py>,
        pebbles: &Bound<'py, PyAny>,
        density: f64,
        origins: &Bound<'py, PyAny>,
        orientations: Option<&Bound<'py, PyAny>>,
        group: &str,
        velocities: Option<&Bound<'py, PyAny>>,
        spins: Option<&Bound<'py, PyAny>>,
        diameter: Option<f64>,
        mass_method: &str,
        tolerance: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<u64>>> {
        let t = clump::template(pebbles, diameter, mass_method, tolerance)?;
        let at = clump::Placement {
            origins,
            orientations,
            velocities,
            spins,
            one: false,
        };
        let specs = clump::specs(t, density, group, at)?;
        Ok(array1(py, core(|| self.inner.add_clumps(&specs))?))
    }

    /// Deletes clumps (an id or a sequence of ids) with their pebbles and the pebbles' contacts.
    fn delete_clumps(&mut self, ids: &Bound<'_, PyAny>) -> PyResult<()> {
        let v = crate::convert::ids(ids, "ids")?;
        core(|| self.inner.delete_clumps(&v))
    }

    /// Number of clumps.
    #[getter]
    fn clump_count(&self) -> usize {
        self.inner.clump_count()
    }

    /// Clump ids (``uint64``), ascending (the order they were added in).
    fn clump_ids<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        array1(py, self.inner.clump_ids().to_vec())
    }

    /// The ball ids of a clump's pebbles (``uint64``), in the template's order.
    fn clump_pebbles<'py>(&self, py: Python<'py>, id: u64) -> PyResult<Bound<'py, PyArray1<u64>>> {
        Ok(array1(py, core(|| self.inner.clump_pebbles(id))?.to_vec()))
    }

    /// The id of the clump ball ``ball`` is a pebble of, or ``None``.
    fn clump_of_ball(&self, ball: u64) -> PyResult<Option<u64>> {
        core(|| self.inner.clump_of_ball(ball))
    }

    /// A clump's state, as a dict: ``position`` (centre of mass, m), ``velocity`` (m/s), ``spin``
    /// (rad/s) and ``angular_momentum`` (kg·m²/s, about the centre of mass) in global axes
    /// (velocity, spin and angular momentum at the half step, as the balls'); ``orientation``,
    /// the rotation from the principal frame to the global axes as a quaternion (w, x, y, z)
    /// (the placed orientation times the template's ``principal_axes``, see
    /// :func:`clump_template_mass`); ``mass`` (kg), ``principal_inertia`` (kg·m², ascending) and
    /// ``kinetic_energy`` (J, translation and rotation).
    fn clump_state<'py>(&self, py: Python<'py>, id: u64) -> PyResult<Bound<'py, PyDict>> {
        clump::state(py, core(|| self.inner.clump(id))?)
    }

    /// Sets clump velocities (m/s, of the centre of mass): ``v`` of shape ``(3,)`` for all, or
    /// ``(n, 3)``; the pebbles follow.
    fn set_clump_velocity(&mut self, ids: &Bound<'_, PyAny>, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let ids = crate::convert::ids(ids, "ids")?;
        let v = vec3_each(v, "v", ids.len())?;
        self.each_clump(&ids, |m, k, id| m.set_clump_velocity(id, v[k]))
    }

    /// Sets clump angular velocities (rad/s, global axes): ``w`` of shape ``(3,)`` for all, or
    /// ``(n, 3)``; the angular momentum follows at the current orientation.
    fn set_clump_spin(&mut self, ids: &Bound<'_, PyAny>, w: &Bound<'_, PyAny>) -> PyResult<()> {
        let ids = crate::convert::ids(ids, "ids")?;
        let w = vec3_each(w, "w", ids.len())?;
        self.each_clump(&ids, |m, k, id| m.set_clump_spin(id, w[k]))
    }

    /// Sets which velocity components of clumps are imposed rather than integrated (global
    /// axes; as :meth:`set_fixity` for balls).
    #[pyo3(signature = (ids, translation = Axes::ALL, rotation = Axes::ALL), text_signature = "($self, ids, translation=True, rotation=True)")]
    fn set_clump_fixity(
        &mut self,
        ids: &Bound<'_, PyAny>,
        translation: Axes,
        rotation: Axes,
    ) -> PyResult<()> {
        let fix = Fixity::new(translation.0, rotation.0);
        let ids = crate::convert::ids(ids, "ids")?;
        self.each_clump(&ids, |m, _, id| m.set_clump_fixity(id, fix))
    }

    // ------------------------------------------------------------------------------ walls

    /// Adds an infinite plane wall through ``point`` (m) with ``normal`` pointing towards the
    /// balls.
    #[pyo3(signature = (name, point, normal, group = "wall"))]
    fn add_plane(
        &mut self,
        name: &str,
        point: &Bound<'_, PyAny>,
        normal: &Bound<'_, PyAny>,
        group: &str,
    ) -> PyResult<()> {
        let mut w = Wall::plane(name, vec3(point, "point")?, vec3(normal, "normal")?);
        w.group = group.to_string();
        core(|| self.inner.add_wall(w)).map(|_| ())
    }

    /// Adds a cylinder wall (its inner surface holds balls in): axis through ``base`` (m) along
    /// ``axis``, ``radius`` (m), extending ``height`` (m) from ``base``.
    #[pyo3(signature = (name, base, axis, radius, height, group = "wall"))]
    fn add_cylinder(
        &mut self,
        name: &str,
        base: &Bound<'_, PyAny>,
        axis: &Bound<'_, PyAny>,
        radius: f64,
        height: f64,
        group: &str,
    ) -> PyResult<()> {
        let mut w = Wall::cylinder(
            name,
            vec3(base, "base")?,
            vec3(axis, "axis")?,
            radius,
            height,
        );
        w.group = group.to_string();
        core(|| self.inner.add_wall(w)).map(|_| ())
    }

    /// Adds the six walls of a cuboid vessel spanning ``lo``..``hi`` (m); returns their names
    /// (``x_lo, x_hi, y_lo, y_hi, z_lo, z_hi``). Their stresses follow the current face areas.
    fn add_cuboid_vessel(
        &mut self,
        lo: &Bound<'_, PyAny>,
        hi: &Bound<'_, PyAny>,
    ) -> PyResult<Vec<String>> {
        let (lo, hi) = (vec3(lo, "lo")?, vec3(hi, "hi")?);
        let from = self.inner.walls().len();
        core(|| self.inner.add_cuboid_vessel(lo, hi))?;
        Ok(self.new_walls(from))
    }

    /// Adds a cylindrical vessel (axis along z through ``center_xy``) of ``radius`` between
    /// ``z_lo`` and ``z_hi`` (m); returns the wall names (``lateral, bottom, top``).
    fn add_cylinder_vessel(
        &mut self,
        center_xy: &Bound<'_, PyAny>,
        radius: f64,
        z_lo: f64,
        z_hi: f64,
    ) -> PyResult<Vec<String>> {
        let c = vec2(center_xy, "center_xy")?;
        let from = self.inner.walls().len();
        core(|| self.inner.add_cylinder_vessel(c, radius, z_lo, z_hi))?;
        Ok(self.new_walls(from))
    }

    /// The wall names, in creation order.
    #[getter]
    fn wall_names(&self) -> Vec<String> {
        self.inner.walls().iter().map(|w| w.name.clone()).collect()
    }

    /// Removes wall ``name`` with its contacts and its servo; returns it as a dict (its fields
    /// as a scenario's ``[[walls]]`` entry: ``name``, ``group``, ``shape``, ``velocity``, ``area``,
    /// …). The other walls keep their order; a wall whose area followed the removed one (a face
    /// of a vessel) keeps the area it has now. Mesh walls are not walls here (an unknown name
    /// raises :class:`ConfigError`).
    fn remove_wall<'py>(&mut self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let w = core(|| self.inner.remove_wall(name))?;
        to_py(py, &w)
    }

    /// Sets a wall's velocity (m/s) and, for a cylinder, its radial velocity (m/s).
    #[pyo3(signature = (name, v, radial = 0.0))]
    fn set_wall_velocity(&mut self, name: &str, v: &Bound<'_, PyAny>, radial: f64) -> PyResult<()> {
        let v = vec3(v, "v")?;
        core(|| self.inner.set_wall_velocity(name, v, radial))
    }

    /// Adds a triangle-mesh wall, from a file (``path``: ``.stl`` binary or ASCII, ``.obj``) or
    /// from ``vertices`` (n, 3) (m) and ``triangles`` (m, 3) (vertex indices), placed by a
    /// rotation ``rotation_deg`` (axis × angle, degrees) about the origin and then
    /// ``translation`` (m). Vertices closer than ``weld_tolerance`` (m; default 1e-7 of the
    /// bounding-box diagonal) are welded; ``smooth_angle`` (degrees, default 20) merges contacts
    /// across gentle concave creases. Contacts are routed by ``group`` like any wall's.
    #[pyo3(signature = (name, path = None, *, vertices = None, triangles = None, group = "wall", weld_tolerance = None, smooth_angle = None, translation = None, rotation_deg = None))]
    #[allow(clippy::too_many_arguments)]
    fn add_mesh_wall(
        &mut self,
        name: &str,
        path: Option<PathBuf>,
        vertices: Option<&Bound<'_, PyAny>>,
        triangles: Option<&Bound<'_, PyAny>>,
        group: &str,
        weld_tolerance: Option<f64>,
        smooth_angle: Option<f64>,
        translation: Option<&Bound<'_, PyAny>>,
        rotation_deg: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let mut spec = crate::convert::mesh_spec(name, path, vertices, triangles, weld_tolerance)?;
        spec.group = group.to_string();
        spec.smooth_angle = smooth_angle;
        if let Some(t) = translation {
            spec.translation = vec3(t, "translation")?;
        }
        if let Some(r) = rotation_deg {
            spec.rotation_deg = vec3(r, "rotation_deg")?;
        }
        core(|| spec.add_to(&mut self.inner, name)).map(|_| ())
    }

    /// The mesh-wall names, in creation order.
    #[getter]
    fn mesh_names(&self) -> Vec<String> {
        self.inner
            .mesh_walls()
            .iter()
            .map(|m| m.name.clone())
            .collect()
    }

    /// Sets a mesh wall's rigid motion: ``velocity`` (m/s) and ``angular_velocity`` (rad/s)
    /// about the world point ``about`` (m; ``None`` keeps its reference point, at first the
    /// mean of its vertices), which moves with the mesh.
    #[pyo3(signature = (name, velocity, angular_velocity = None, about = None))]
    fn set_mesh_motion(
        &mut self,
        name: &str,
        velocity: &Bound<'_, PyAny>,
        angular_velocity: Option<&Bound<'_, PyAny>>,
        about: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let v = vec3(velocity, "velocity")?;
        let w = angular_velocity
            .map(|w| vec3(w, "angular_velocity"))
            .transpose()?
            .unwrap_or([0.0; 3]);
        let q = about.map(|q| vec3(q, "about")).transpose()?;
        core(|| self.inner.set_mesh_motion(name, v, w, q))
    }

    /// Puts mesh wall ``name`` under force control: it translates along ``axis`` (the direction
    /// in which it presses; non-zero, normalised) until the balls push back along the axis with
    /// ``target_force`` (N, compression positive). ``gain`` is the relaxation factor α in (0, 1],
    /// ``max_velocity`` caps the speed (m/s); ``None`` takes dem-core's default
    /// (``MeshServo::new``: gain 0.5, 1 m/s), the same as a scenario stage's ``mesh_servos`` entry
    /// with the keys left out. Replaces any servo the mesh had; its angular velocity is kept.
    #[pyo3(signature = (name, axis, target_force, gain = None, max_velocity = None))]
    fn set_mesh_servo(
        &mut self,
        name: &str,
        axis: &Bound<'_, PyAny>,
        target_force: f64,
        gain: Option<f64>,
        max_velocity: Option<f64>,
    ) -> PyResult<()> {
        let mut s = dem_core::MeshServo::new(name, vec3(axis, "axis")?, target_force);
        if let Some(g) = gain {
            s.gain = g;
        }
        if let Some(v) = max_velocity {
            s.max_velocity = v;
        }
        core(|| self.inner.set_mesh_servo(s))
    }

    /// Removes the servo of mesh wall ``name`` (the mesh keeps the velocity the servo last gave
    /// it); returns whether there was one. An unknown mesh raises :class:`ConfigError`.
    fn remove_mesh_servo(&mut self, name: &str) -> PyResult<bool> {
        core(|| self.inner.mesh_index(name))?;
        Ok(self.inner.remove_mesh_servo(name).is_some())
    }

    /// The mesh servos, in the order they were set: a list of dicts of ``mesh``, ``axis`` (as
    /// given), ``target_force`` (N), ``gain``, ``max_velocity`` (m/s) and ``enabled``.
    #[getter]
    fn mesh_servos<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_py(py, &self.inner.mesh_servos())
    }

    /// What the balls did to mesh wall ``name`` in the last cycle: a dict of ``force`` (N) and
    /// ``moment`` (N·m, about its reference point), shape ``(3,)`` each, ``normal_force`` (N,
    /// Σ F·n, compression positive), ``contacts`` (active) and ``reference_point`` (m).
    fn mesh_load<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyDict>> {
        let k = core(|| self.inner.mesh_index(name))?;
        let l = self.inner.mesh_load(k);
        let d = PyDict::new(py);
        d.set_item("force", array1(py, arr(&l.force).to_vec()))?;
        d.set_item("moment", array1(py, arr(&l.moment).to_vec()))?;
        d.set_item("normal_force", l.normal_force)?;
        d.set_item("contacts", l.contacts)?;
        let q = self.inner.mesh_walls()[k].about();
        d.set_item("reference_point", array1(py, q.to_vec()))?;
        Ok(d)
    }

    /// The vertices of mesh wall ``name`` in their current (world) positions (m), shape (n, 3).
    fn mesh_vertices<'py>(
        &self,
        py: Python<'py>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let k = core(|| self.inner.mesh_index(name))?;
        let w = self.inner.mesh_walls()[k].wall();
        array_n3(py, (0..w.num_vertices() as u32).map(|v| w.world_vertex(v)))
    }

    /// Total force the balls exerted on wall ``name`` in the last cycle (N), shape ``(3,)``.
    fn wall_force<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let w = self.wall(name)?;
        Ok(array1(py, arr(&self.inner.wall_force(w)).to_vec()))
    }

    /// Normal stress on wall ``name`` in the last cycle (Pa), compression positive.
    fn wall_stress(&self, name: &str) -> PyResult<f64> {
        let w = self.wall(name)?;
        Ok(self.inner.wall_stress(w))
    }

    /// Drives wall ``wall`` to ``target_stress`` (Pa, compression positive) with a servo.
    ///
    /// ``gain`` is the relaxation factor α in (0, 1]; ``max_velocity`` caps the wall speed (m/s);
    /// ``None`` takes dem-core's default (``Servo::new``: gain 0.5, 1 m/s), the same as a scenario
    /// file's servo with the keys left out. Replaces any servo already on the wall.
    #[pyo3(signature = (wall, target_stress, gain = None, max_velocity = None))]
    fn set_servo(
        &mut self,
        wall: &str,
        target_stress: f64,
        gain: Option<f64>,
        max_velocity: Option<f64>,
    ) -> PyResult<()> {
        let mut s = Servo::new(wall, target_stress);
        if let Some(g) = gain {
            s.gain = g;
        }
        if let Some(v) = max_velocity {
            s.max_velocity = v;
        }
        core(|| self.inner.set_servo(s))
    }

    /// Removes the servo of ``wall`` (the wall keeps its last velocity); returns whether there
    /// was one.
    fn remove_servo(&mut self, wall: &str) -> PyResult<bool> {
        self.wall(wall)?;
        Ok(self.inner.remove_servo(wall).is_some())
    }

    // ------------------------------------------------------------------------------ contact models

    /// Sets the contact model for contacts between groups ``a`` and ``b`` (``"*"``: any group).
    ///
    /// ``model`` is ``"linear"``, ``"hill"`` or ``"linear_pbond"``; the keywords are its
    /// properties, e.g. ``set_contact_model("grain", "grain", "linear", effective_modulus=29e9,
    /// stiffness_ratio=1.0, friction=0.4)``. Applies to contacts created from now on (see
    /// :meth:`apply_assignments`). Unknown keys raise :class:`ConfigError`.
    #[pyo3(signature = (a, b, model, **props))]
    fn set_contact_model(
        &mut self,
        a: &str,
        b: &str,
        model: &str,
        props: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<()> {
        let mut map = kwargs_map(props)?;
        map.insert("model".into(), Value::String(model.into()));
        let what = format!("set_contact_model({a:?}, {b:?}, {model:?})");
        let p: ModelProps = from_map(&what, &map, &["model"]).py()?;
        core(|| self.inner.set_contact_model(a, b, p))
    }

    /// Sets property ``name`` to ``value`` on existing contacts of ``model``, optionally only
    /// those between the two groups ``groups = (a, b)``; returns how many contacts changed.
    #[pyo3(signature = (model, name, value, groups = None))]
    fn set_contact_property(
        &mut self,
        model: &str,
        name: &str,
        value: f64,
        groups: Option<Vec<String>>,
    ) -> PyResult<usize> {
        let pair = match groups.as_deref() {
            None => None,
            Some([a, b]) => Some((a.as_str(), b.as_str())),
            Some(g) => {
                return Err(invalid(
                    "groups",
                    format!("{g:?}"),
                    "must be two group names (a, b)",
                ));
            }
        };
        core(|| self.inner.set_contact_property(model, pair, name, value))
    }

    /// Discards every contact that is not a bond and re-creates contacts from the assignment
    /// table (their history is lost), like PFC's ``cmat apply``.
    fn apply_assignments(&mut self) -> PyResult<()> {
        guard(|| {
            self.inner.apply_assignments();
            Ok(())
        })
    }

    /// make_wet(ψ, g_m): every hill contact with a gap of at most ``moisture_gap`` (m) becomes
    /// wet with ``suction`` ψ (Pa); returns how many contacts were made wet.
    fn make_wet(&mut self, py: Python<'_>, suction: f64, moisture_gap: f64) -> PyResult<usize> {
        let m = &mut self.inner;
        released(py, || m.make_wet(suction, moisture_gap))
    }

    /// Makes every hill contact dry.
    fn make_dry(&mut self) -> PyResult<()> {
        guard(|| {
            self.inner.make_dry();
            Ok(())
        })
    }

    /// Bonds every pair of balls of groups ``a`` and ``b`` whose gap is at most ``gap`` (m) with
    /// a linear parallel bond; the keywords are ``linear_pbond`` properties (e.g.
    /// ``pb_effective_modulus=1e9, pb_tensile_strength=1e6``). Returns the number of bonds.
    #[pyo3(signature = (a, b, gap, **props))]
    fn bond_groups(
        &mut self,
        py: Python<'_>,
        a: &str,
        b: &str,
        gap: f64,
        props: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<usize> {
        let p = pbond_props(&format!("bond_groups({a:?}, {b:?})"), props)?;
        let m = &mut self.inner;
        released(py, || m.bond_groups(a, b, gap, &p))
    }

    /// Bonds the given pairs of ball ids (shape ``(m, 2)``) with linear parallel bonds; the
    /// keywords are ``linear_pbond`` properties. Returns the number of bonds.
    #[pyo3(signature = (pairs, **props))]
    fn bond_pairs(
        &mut self,
        pairs: &Bound<'_, PyAny>,
        props: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<usize> {
        let pairs = id_pairs(pairs, "pairs")?;
        let p = pbond_props("bond_pairs", props)?;
        core(|| self.inner.bond_pairs(&pairs, &p))
    }

    // ------------------------------------------------------------------------------ cycling

    /// Runs ``n`` cycles; returns the number of cycles done.
    ///
    /// The GIL is released while the model runs, so other Python threads go on (using this same
    /// model from another thread meanwhile raises ``RuntimeError``: it is busy). ``progress``,
    /// if given, is called as ``progress(done, total)`` from the calling thread about every 1 % of
    /// the run and at its end; an exception it raises stops the run and propagates. Ctrl-C stops
    /// the run between cycles and raises :class:`KeyboardInterrupt`; the model then holds the
    /// state of the last completed cycle (see :attr:`cycle_count`).
    ///
    /// Raises :class:`UnstableError` or :class:`TimeStepError` when the run cannot go on.
    #[pyo3(signature = (n, progress = None))]
    fn cycle(&mut self, py: Python<'_>, n: i64, progress: Option<Py<PyAny>>) -> PyResult<u64> {
        if n < 0 {
            return Err(invalid("n", n, "must be >= 0"));
        }
        if let Some(cb) = &progress
            && !cb.bind(py).is_callable()
        {
            return Err(invalid(
                "progress",
                cb.bind(py).get_type().name()?,
                "must be callable as progress(done, total)",
            ));
        }
        let model = &mut self.inner;
        let n = n as u64;
        // The work stops at its next progress report (after the current cycle) once asked to. With
        // rayon's global pool the cycle loop runs on this thread and reports every cycle, so it runs
        // here (no thread started: a short call costs microseconds); the model's own pool runs the loop
        // on a pool thread, so a worker thread is watched instead.
        let runs = match model.threads() {
            None => Runs::Here,
            Some(_) => Runs::OnWorker,
        };
        watched_outcome(py, runs, progress.as_ref(), Some((0, n)), |report| {
            model.cycle_with(n, |p: &Progress| report((p.done, n)))
        })?
        .map_err(ToPyErr::to_pyerr)
    }

    /// Cycles done so far.
    #[getter]
    fn cycle_count(&self) -> u64 {
        self.inner.cycle_count()
    }

    /// Simulated time (s).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    /// The time step the next cycle will use (s).
    #[getter]
    fn time_step(&self) -> f64 {
        self.inner.time_step()
    }

    /// The stable-step estimate of the last time-step update (s) and the id of the ball that
    /// sets it (``inf`` and 0 before any contact constrains a ball).
    fn stable_time_step(&self) -> (f64, u64) {
        self.inner.stable_time_step()
    }

    // ------------------------------------------------------------------------------ measurement

    /// Measures inside the sphere of ``center`` (m) and ``radius`` (m).
    ///
    /// Returns a dict: ``stress`` (3×3 array, Pa, tension positive), ``porosity``,
    /// ``coordination`` (contacts per ball), ``balls`` (balls whose centre is inside) and
    /// ``contacts`` (ball-ball contacts whose contact point is inside).
    fn measure<'py>(
        &self,
        py: Python<'py>,
        center: &Bound<'py, PyAny>,
        radius: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let c = vec3(center, "center")?;
        let r = core(|| self.inner.measure(c, radius))?;
        let d = PyDict::new(py);
        d.set_item("stress", array_n3(py, r.stress.into_iter())?)?;
        d.set_item("porosity", r.porosity)?;
        d.set_item("coordination", r.coordination)?;
        d.set_item("balls", r.balls)?;
        d.set_item("contacts", r.contacts)?;
        Ok(d)
    }

    /// Energies (J): ``kinetic`` and ``strain`` now; ``body_work``, ``boundary_work``,
    /// ``local_damping``, ``slip`` and ``dashpot`` accumulated (tracked only with
    /// ``energy_tracking=True``); and ``balance``, which stays constant when the energy balance
    /// holds.
    fn energies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = self.inner.energies();
        let d = PyDict::new(py);
        d.set_item("kinetic", e.kinetic)?;
        d.set_item("strain", e.strain)?;
        d.set_item("body_work", e.accumulated.body_work)?;
        d.set_item("boundary_work", e.accumulated.boundary_work)?;
        d.set_item("local_damping", e.accumulated.local_damping)?;
        d.set_item("slip", e.accumulated.slip)?;
        d.set_item("dashpot", e.accumulated.dashpot)?;
        d.set_item("balance", e.balance)?;
        Ok(d)
    }

    /// Every contact (ball-ball, then ball-wall), as a dict of arrays of length m:
    ///
    /// ``model`` (str), ``ball1`` (uint64), ``ball2`` (uint64; 0 for a wall contact, ids start at
    /// 1), ``wall`` (str; ``""`` for a ball-ball contact), ``active`` and ``bonded`` (bool),
    /// ``force`` and ``moment`` on end 2 (N, N·m; shape (m, 3)), ``normal`` (unit, from end 1
    /// to end 2; (m, 3)) and ``gap`` (m, > 0 open).
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = guard(|| Ok(self.inner.contact_table()))?;
        let d = PyDict::new(py);
        d.set_item("model", str_array(py, t.model)?)?;
        d.set_item("ball1", array1(py, t.ball1))?;
        d.set_item(
            "ball2",
            array1(py, t.ball2.into_iter().map(|b| b.unwrap_or(0)).collect()),
        )?;
        d.set_item(
            "wall",
            str_array(
                py,
                t.wall.into_iter().map(|w| w.unwrap_or_default()).collect(),
            )?,
        )?;
        d.set_item("active", array1(py, t.active))?;
        d.set_item("bonded", array1(py, t.bonded))?;
        d.set_item("force", array_n3(py, t.force.into_iter())?)?;
        d.set_item("moment", array_n3(py, t.moment.into_iter())?)?;
        d.set_item("normal", array_n3(py, t.normal.into_iter())?)?;
        d.set_item("gap", array1(py, t.gap))?;
        Ok(d)
    }

    /// The contact between balls ``a`` and ``b`` (ids), or ``None``.
    ///
    /// Returns a dict with ``model`` (str), ``active`` (bool), ``force`` (the contact force on
    /// ball ``b``, N, shape (3,)) and the model's named properties and state variables as floats
    /// (e.g. ``kn``, ``ks``, ``normal_force`` (tension positive), ``shear_force``, ``overlap``).
    fn contact<'py>(
        &self,
        py: Python<'py>,
        a: u64,
        b: u64,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(c) = core(|| self.inner.contact_between(a, b))? else {
            return Ok(None);
        };
        let d = PyDict::new(py);
        d.set_item("model", c.model)?;
        d.set_item("active", c.active)?;
        d.set_item("force", array1(py, arr(&c.force_on_b).to_vec()))?;
        for (k, v) in &c.properties {
            d.set_item(k, *v)?;
        }
        Ok(Some(d))
    }

    /// The unbalanced-force ratio: mean out-of-balance force over the free balls divided by the
    /// mean contact force (0 with no contacts).
    fn unbalanced_ratio(&self) -> PyResult<f64> {
        guard(|| Ok(self.inner.unbalanced_ratio()))
    }

    /// Kinetic energy Σ ½ m v² + ½ I ω² (J).
    fn kinetic_energy(&self) -> PyResult<f64> {
        guard(|| Ok(self.inner.kinetic_energy()))
    }

    // ------------------------------------------------------------------------------ files

    /// Writes an HDF5 checkpoint of the full state to ``path`` (atomically: an earlier file is
    /// replaced only once the new one is complete). :meth:`load` continues it bitwise identically.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let m = &self.inner;
        released(py, || m.save(&path))
    }

    /// Reads a checkpoint written by :meth:`save`.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<PyModel> {
        let inner = released(py, || Model::load(&path))?;
        Ok(PyModel { inner })
    }

    /// Writes VTK PolyData snapshots for ParaView: the balls to ``balls_path`` and, if given,
    /// the active ball-ball contacts to ``contacts_path`` and the mesh walls in their poses to
    /// ``meshes_path`` (``.vtp``).
    #[pyo3(signature = (balls_path, contacts_path = None, meshes_path = None))]
    fn write_vtk(
        &self,
        py: Python<'_>,
        balls_path: PathBuf,
        contacts_path: Option<PathBuf>,
        meshes_path: Option<PathBuf>,
    ) -> PyResult<()> {
        let m = &self.inner;
        released(py, || {
            m.write_balls_vtp(&balls_path)?;
            if let Some(c) = &contacts_path {
                m.write_contacts_vtp(c)?;
            }
            if let Some(p) = &meshes_path {
                m.write_meshes_vtp(p)?;
            }
            Ok::<_, dem_core::Error>(())
        })
    }

    fn __repr__(&self) -> String {
        let m = &self.inner;
        format!(
            "<pavegrid.Model: {} balls, {} walls, {} contacts, cycle {}, time {:e} s>",
            m.ball_count(),
            m.walls().len(),
            m.contacts().len(),
            m.cycle_count(),
            m.time()
        )
    }
}

fn pbond_props(what: &str, props: Option<&Bound<'_, PyDict>>) -> PyResult<LinearPbondProps> {
    let mut map = kwargs_map(props)?;
    // Accept an explicit model="linear_pbond" for symmetry with set_contact_model.
    if let Some(m) = map.remove("model")
        && m != Value::String("linear_pbond".into())
    {
        return Err(invalid("model", m, "bonds are always \"linear_pbond\""));
    }
    from_map(what, &map, &[]).py()
}
