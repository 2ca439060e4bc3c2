"""Typed stubs of the native module ``pavegrid._core`` (the Rust crate ``pavegrid-py``).

Hand-written; keep them in step with ``crates/pavegrid-py/src`` (``python -m mypy.stubtest
pavegrid._core`` checks them against the built module).
"""

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Literal, TypeAlias, final

import numpy as np
import numpy.typing as npt

from pavegrid.types import ContactTable, EnergyReport, Measurement

__all__ = [
    "GEOGRID_EXAMPLE_TOML",
    "TRIAXIAL_SAMPLE_LABELS",
    "ConfigError",
    "FileError",
    "InternalError",
    "Model",
    "PavegridError",
    "SimulationError",
    "Specimen",
    "TimeStepError",
    "UnstableError",
    "__version__",
    "cli_main",
    "clump_template_from_mesh",
    "clump_template_mass",
    "geogrid_asm",
    "geogrid_build",
    "geogrid_memo_targets",
    "geogrid_options",
    "geogrid_preset",
    "geogrid_presets",
    "geogrid_read_config",
    "geogrid_spec",
    "geogrid_srt",
    "geogrid_to_toml",
    "geogrid_write_vtk",
    "lea_appendix_c",
    "lea_backcalculate",
    "lea_compare_gain",
    "lea_defaults",
    "lea_fwd_basin",
    "lea_report_case",
    "lea_responses",
    "lea_sweep_gain",
    "study_fit",
    "study_gain",
    "study_gain_for",
    "study_pending",
    "study_plan",
    "study_prepare",
    "study_record_failure",
    "study_run_case",
    "study_run_genesis",
    "study_run_local",
    "study_season_gains",
    "study_shipped",
    "study_shipped_toml",
    "study_write_index",
    "triaxial_example_toml",
    "triaxial_genesis",
    "triaxial_gradation",
    "triaxial_gradation_presets",
    "triaxial_percent_passing",
    "triaxial_preset",
    "triaxial_presets",
    "triaxial_read_toml",
    "triaxial_sample_gradation",
    "triaxial_spec",
    "triaxial_test",
    "triaxial_to_toml",
]

__version__: str

_Path: TypeAlias = str | os.PathLike[str]
_Vec3: TypeAlias = npt.ArrayLike
"""A 3-vector: a sequence of three numbers or an array of shape (3,)."""
_Ids: TypeAlias = int | Sequence[int] | npt.NDArray[np.integer[Any]]
"""A ball id or a 1-D sequence of ids."""
_Bool3: TypeAlias = bool | tuple[bool, bool, bool] | Sequence[bool]

# ------------------------------------------------------------------------------------ exceptions

class PavegridError(Exception):
    """Base class of every error raised by pavegrid."""

class ConfigError(PavegridError, ValueError):
    """A parameter, name, key or array shape is invalid; the message names it and the allowed range.

    Every instance has all four attributes, ``None`` where they do not apply: ``field``, ``value``
    and ``allowed`` for a value out of range or an unknown name; ``source`` (the file, text or call
    that did not parse) for a parse error only.
    """

    field: str | None
    value: str | None
    allowed: str | None
    source: str | None

class SimulationError(PavegridError):
    """A run could not go on; the model holds the state of the last completed cycle.

    Every instance has all of these attributes, ``None`` where they do not apply: ``test``
    (``"srt"``, ``"asm"``, ``"genesis"``, ``"triaxial"``), ``stage`` (the genesis step or test
    stage), ``detail`` (always a string: what happened), ``cycle`` (where it stopped),
    ``cycles``, ``limit_field`` and ``limit`` (a stage that did not converge within its limit, or
    a specimen that failed at ``test.max_axial_strain``),
    ``model`` (genesis: the state it reached).
    """

    test: str | None
    stage: str | None
    detail: str
    cycle: int | None
    cycles: int | None
    limit_field: str | None
    limit: float | None
    model: Model | None

class UnstableError(SimulationError):
    """The run went unstable: a non-finite state, an excessive overlap or a kinetic-energy blow-up."""

    kind: Literal["non_finite", "excessive_overlap", "kinetic_energy_blow_up"]
    cycle: int
    detail: str

class TimeStepError(SimulationError):
    """A fixed time step is larger than the stable limit; lower it or use ``time_step="auto"``."""

    time_step: float
    limit: float
    ball: int
    cycle: int

class FileError(PavegridError, OSError):
    """A file could not be read or written, or is not a pavegrid file.

    ``errno``/``strerror``/``filename`` are set when the operating system reported an error.
    """

    path: str

class InternalError(PavegridError):
    """A bug in pavegrid (a Rust panic was caught); the model may be inconsistent."""

# ------------------------------------------------------------------------------------ the model

@final
class Model:
    """A discrete-element model: balls, walls, contacts and their models, servos.

    Keyword arguments are the simulation parameters, for example
    ``Model(time_step=1e-6, local_damping=0.7, gravity=(0, 0, -9.81))``. Unknown keys and
    out-of-range values raise :class:`ConfigError`.

    Parameters
    ----------
    gravity : (float, float, float)
        Gravitational acceleration (m/s²) (default: 0, 0, 0).
    local_damping : float
        α, PFC local-damping factor in [0, 1] (default: 0.7).
    time_step : float or "auto"
        The time step (s), or ``"auto"`` for the PFC estimate times ``safety_factor``
        (default: ``"auto"``). A fixed step above the stable limit raises :class:`TimeStepError`.
    safety_factor : float
        Applied to the automatic estimate, in (0, 1] (default: 0.8).
    timestep_interval : int
        Cycles between recomputations of the automatic step (default: 1).
    max_time_step : float
        The step used when no contact constrains any ball (s) (default: 1e-4).
    density_scaling : bool
        Scale inertial masses so the fixed ``time_step`` is stable (default: False).
    skin : float or None
        Verlet skin (m) (default: None = 0.2 × the mean ball radius).
    max_overlap_ratio : float
        Largest overlap / smaller radius before the run stops as unstable (default: 0.5).
    kinetic_energy_growth_limit : float
        Kinetic-energy growth factor between checks that stops the run (default: 1e6).
    check_interval : int
        Cycles between kinetic-energy checks (default: 100).
    reorder_interval : int
        Rebuilds between reorderings of the balls (default: 20; 0 = never).
    energy_tracking : bool
        Track energies (default: False).
    """

    def __new__(
        cls,
        *,
        gravity: _Vec3 = ...,
        local_damping: float = ...,
        time_step: float | Literal["auto"] = ...,
        safety_factor: float = ...,
        timestep_interval: int = ...,
        max_time_step: float = ...,
        density_scaling: bool = ...,
        skin: float | None = ...,
        max_overlap_ratio: float = ...,
        kinetic_energy_growth_limit: float = ...,
        check_interval: int = ...,
        reorder_interval: int = ...,
        energy_tracking: bool = ...,
    ) -> Model: ...
    @property
    def params(self) -> dict[str, Any]:
        """The simulation parameters, as a dict (``time_step`` is a float or ``"auto"``)."""
    def set_params(
        self,
        *,
        gravity: _Vec3 = ...,
        local_damping: float = ...,
        time_step: float | Literal["auto"] = ...,
        safety_factor: float = ...,
        timestep_interval: int = ...,
        max_time_step: float = ...,
        density_scaling: bool = ...,
        skin: float | None = ...,
        max_overlap_ratio: float = ...,
        kinetic_energy_growth_limit: float = ...,
        check_interval: int = ...,
        reorder_interval: int = ...,
        energy_tracking: bool = ...,
    ) -> None:
        """Change some simulation parameters; the others keep their values."""
    def set_threads(self, n: int | None) -> None:
        """Run the parallel passes on ``n`` threads (``None``: all cores). Results do not depend on it."""

    # balls
    def add_balls(
        self,
        positions: npt.ArrayLike,
        radii: float | npt.ArrayLike,
        density: float | npt.ArrayLike,
        group: str = "ball",
        velocities: npt.ArrayLike | None = None,
        spins: npt.ArrayLike | None = None,
    ) -> npt.NDArray[np.uint64]:
        """Add balls; return their ids (shape (n,)).

        Parameters
        ----------
        positions : array_like, shape (n, 3) or (3,)
            Centres (m).
        radii : float or array_like, shape (n,)
            Radii (m), > 0.
        density : float or array_like, shape (n,)
            Densities (kg/m³), > 0.
        group : str
            Group name used by the contact-model assignment table.
        velocities, spins : array_like, shape (3,) or (n, 3), optional
            Initial velocities (m/s) and angular velocities (rad/s).

        All balls are validated first: on error none is added.
        """
    def delete_balls(self, ids: _Ids) -> None:
        """Delete balls with their contacts."""
    def set_fixity(self, ids: _Ids, translation: _Bool3 = True, rotation: _Bool3 = True) -> None:
        """Set which velocity components are imposed (a bool for all three axes, or three bools).

        The default fixes everything; ``set_fixity(ids, False, False)`` frees the balls.
        """
    def fix_group(self, group: str, translation: _Bool3 = True, rotation: _Bool3 = True) -> int:
        """Set the fixity of every ball of ``group``; return how many."""
    def set_velocity(self, ids: _Ids, v: npt.ArrayLike) -> None:
        """Set velocities (m/s): ``v`` of shape (3,) for all, or (n, 3)."""
    def set_spin(self, ids: _Ids, w: npt.ArrayLike) -> None:
        """Set angular velocities (rad/s): ``w`` of shape (3,) for all, or (n, 3)."""
    def set_position(self, ids: _Ids, x: npt.ArrayLike) -> None:
        """Move balls to new centres (m): ``x`` of shape (3,) or (n, 3)."""
    def set_applied_load(
        self, ids: _Ids, force: npt.ArrayLike | None = None, moment: npt.ArrayLike | None = None
    ) -> None:
        """Set a constant applied force (N) and moment (N·m), (3,) or (n, 3) each (default zero)."""
    def group_ids(self, group: str) -> npt.NDArray[np.uint64]:
        """Ids of the balls of ``group``."""
    @property
    def group_names(self) -> list[str]:
        """Every group name known to the model (ball and wall groups)."""
    @property
    def ball_count(self) -> int:
        """Number of balls."""
    def __len__(self) -> int: ...
    @property
    def ids(self) -> npt.NDArray[np.uint64]:
        """Ball ids (n,), in the order every other per-ball array follows."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """Ball centres (m), shape (n, 3) (a copy)."""
    @property
    def velocities(self) -> npt.NDArray[np.float64]:
        """Ball velocities (m/s), shape (n, 3)."""
    @property
    def spins(self) -> npt.NDArray[np.float64]:
        """Ball angular velocities (rad/s), shape (n, 3)."""
    @property
    def forces(self) -> npt.NDArray[np.float64]:
        """Out-of-balance forces of the last cycle (contacts + gravity + applied) (N), shape (n, 3)."""
    @property
    def moments(self) -> npt.NDArray[np.float64]:
        """Out-of-balance moments of the last cycle (N·m), shape (n, 3)."""
    @property
    def radii(self) -> npt.NDArray[np.float64]:
        """Ball radii (m), shape (n,)."""
    @property
    def masses(self) -> npt.NDArray[np.float64]:
        """Ball masses (kg), shape (n,)."""
    @property
    def groups(self) -> npt.NDArray[np.str_]:
        """Group name of each ball, shape (n,)."""

    # clumps
    def add_clump(
        self,
        pebbles: npt.ArrayLike | Mapping[str, Any],
        density: float,
        origin: _Vec3,
        orientation: npt.ArrayLike | None = (1.0, 0.0, 0.0, 0.0),
        group: str = "ball",
        velocity: _Vec3 | None = None,
        spin: _Vec3 | None = None,
        diameter: float | None = None,
        *,
        mass_method: Literal["auto", "cap_quadrature", "ray_quadrature"] = "auto",
        tolerance: float | None = None,
    ) -> int:
        """Add a clump, a rigid grain of overlapping spheres ("pebbles"); return its id.

        Parameters
        ----------
        pebbles : array_like, shape (n, 4), or dict
            x, y, z, r of each pebble in the template's axes (m); the mass and inertia are those
            of their union (see :func:`clump_template_mass`). Or a template dict as
            :func:`clump_template_mass` or :func:`clump_template_from_mesh` return: its
            ``pebbles`` with its ``volume``, ``centroid`` and ``inertia_per_density`` as given (no
            new quadrature; leave ``mass_method`` and ``tolerance`` out).
        density : float
            Density (kg/m³), > 0.
        origin : array_like, shape (3,)
            Where the template's origin goes (m).
        orientation : array_like, shape (4,)
            Rotation of the template axes, quaternion (w, x, y, z), normalised.
        group : str
            Group of the pebbles (the assignment table's name).
        velocity, spin : array_like, shape (3,), optional
            Velocity of the centre of mass (m/s) and angular velocity (rad/s).
        diameter : float, optional
            Scale the template to this volume-equivalent diameter (m).
        mass_method, tolerance
            As :func:`clump_template_mass`.

        The pebbles become balls of ``group`` (:meth:`clump_pebbles`) moved by their clump:
        setting a pebble's velocity, spin, position or fixity, or deleting it, raises
        :class:`ConfigError` (use the clump's setters).
        """
    def add_clumps(
        self,
        pebbles: npt.ArrayLike | Mapping[str, Any],
        density: float,
        origins: npt.ArrayLike,
        orientations: npt.ArrayLike | None = None,
        group: str = "ball",
        velocities: npt.ArrayLike | None = None,
        spins: npt.ArrayLike | None = None,
        diameter: float | None = None,
        *,
        mass_method: Literal["auto", "cap_quadrature", "ray_quadrature"] = "auto",
        tolerance: float | None = None,
    ) -> npt.NDArray[np.uint64]:
        """Add clumps of one template (built once) at ``origins`` (m, 3); return their ids.

        ``orientations`` (4,) or (m, 4), ``velocities`` and ``spins`` (3,) or (m, 3); the rest as
        :meth:`add_clump`. All-or-nothing: on error none is added.
        """
    def delete_clumps(self, ids: _Ids) -> None:
        """Delete clumps with their pebbles and the pebbles' contacts."""
    @property
    def clump_count(self) -> int:
        """Number of clumps."""
    def clump_ids(self) -> npt.NDArray[np.uint64]:
        """Clump ids, ascending (the order they were added in)."""
    def clump_pebbles(self, id: int) -> npt.NDArray[np.uint64]:
        """The ball ids of a clump's pebbles, in the template's order."""
    def clump_of_ball(self, ball: int) -> int | None:
        """The id of the clump ``ball`` is a pebble of, or ``None``."""
    def clump_state(self, id: int) -> dict[str, Any]:
        """A clump's state: ``position`` (centre of mass, m), ``velocity`` (m/s), ``orientation``
        (principal frame to global axes, (w, x, y, z)), ``spin`` (rad/s), ``angular_momentum``
        (kg·m²/s), ``mass`` (kg), ``principal_inertia`` (kg·m², ascending), ``kinetic_energy`` (J).

        The orientation is the placed one times the template's ``principal_axes``
        (:func:`clump_template_mass`).
        """
    def set_clump_velocity(self, ids: _Ids, v: npt.ArrayLike) -> None:
        """Set clump velocities (m/s, centre of mass): ``v`` of shape (3,) for all, or (n, 3)."""
    def set_clump_spin(self, ids: _Ids, w: npt.ArrayLike) -> None:
        """Set clump angular velocities (rad/s): ``w`` of shape (3,) for all, or (n, 3)."""
    def set_clump_fixity(self, ids: _Ids, translation: _Bool3 = True, rotation: _Bool3 = True) -> None:
        """Set which velocity components of clumps are imposed (global axes; as :meth:`set_fixity`)."""

    # walls
    def add_plane(self, name: str, point: _Vec3, normal: _Vec3, group: str = "wall") -> None:
        """Add an infinite plane wall through ``point`` with ``normal`` pointing towards the balls."""
    def add_cylinder(
        self, name: str, base: _Vec3, axis: _Vec3, radius: float, height: float, group: str = "wall"
    ) -> None:
        """Add a cylinder wall (inner surface): axis through ``base`` along ``axis``."""
    def add_cuboid_vessel(self, lo: _Vec3, hi: _Vec3) -> list[str]:
        """Add the six walls of a cuboid vessel; return their names (x_lo, x_hi, ..., z_hi)."""
    def add_cylinder_vessel(
        self, center_xy: npt.ArrayLike, radius: float, z_lo: float, z_hi: float
    ) -> list[str]:
        """Add a cylindrical vessel along z; return the wall names (lateral, bottom, top)."""
    @property
    def wall_names(self) -> list[str]:
        """The wall names, in creation order."""
    def remove_wall(self, name: str) -> dict[str, Any]:
        """Remove wall ``name`` with its contacts and its servo; return it as a dict (the fields of a
        scenario's ``[[walls]]`` entry: ``name``, ``group``, ``shape``, ``velocity``, ``area``, ...).

        The other walls keep their order; a wall whose area followed the removed one (a vessel's
        face) keeps the area it has now. Mesh walls are not walls here: an unknown name raises
        :class:`ConfigError`.
        """
    def set_wall_velocity(self, name: str, v: _Vec3, radial: float = 0.0) -> None:
        """Set a wall's velocity (m/s) and, for a cylinder, its radial velocity (m/s)."""
    def add_mesh_wall(
        self,
        name: str,
        path: _Path | None = None,
        *,
        vertices: npt.ArrayLike | None = None,
        triangles: npt.ArrayLike | None = None,
        group: str = "wall",
        weld_tolerance: float | None = None,
        smooth_angle: float | None = None,
        translation: _Vec3 | None = None,
        rotation_deg: _Vec3 | None = None,
    ) -> None:
        """Add a triangle-mesh wall from a file (.stl, .obj) or from vertices (n, 3) and triangles (m, 3)."""
    @property
    def mesh_names(self) -> list[str]:
        """The mesh-wall names, in creation order."""
    def set_mesh_motion(
        self,
        name: str,
        velocity: _Vec3,
        angular_velocity: _Vec3 | None = None,
        about: _Vec3 | None = None,
    ) -> None:
        """Set a mesh wall's velocity (m/s) and angular velocity (rad/s) about a point (m)."""
    def set_mesh_servo(
        self,
        name: str,
        axis: _Vec3,
        target_force: float,
        gain: float | None = None,
        max_velocity: float | None = None,
    ) -> None:
        """Put mesh wall ``name`` under force control: it translates along ``axis`` (the direction it
        presses in; non-zero) until the balls push back along it with ``target_force`` (N,
        compression positive).

        ``gain`` is the relaxation factor α in (0, 1], ``max_velocity`` caps the speed (m/s);
        ``None``: the core's default (gain 0.5, 1 m/s), as a scenario stage's ``mesh_servos`` entry
        with the keys left out. Replaces any servo the mesh had; its angular velocity is kept. Bad
        values raise :class:`ConfigError` naming ``mesh_servo.<field>``.
        """
    def remove_mesh_servo(self, name: str) -> bool:
        """Remove the servo of mesh wall ``name`` (it keeps its last velocity); return whether there
        was one. An unknown mesh raises :class:`ConfigError`."""
    @property
    def mesh_servos(self) -> list[dict[str, Any]]:
        """The mesh servos in the order they were set: dicts of ``mesh``, ``axis``, ``target_force``
        (N), ``gain``, ``max_velocity`` (m/s), ``enabled``."""
    def mesh_load(self, name: str) -> dict[str, Any]:
        """Force, moment (about its reference point), normal force and contacts of a mesh wall."""
    def mesh_vertices(self, name: str) -> npt.NDArray[np.float64]:
        """The mesh wall's vertices in their current positions (m), shape (n, 3)."""
    def wall_force(self, name: str) -> npt.NDArray[np.float64]:
        """Total force the balls exerted on the wall in the last cycle (N), shape (3,)."""
    def wall_stress(self, name: str) -> float:
        """Normal stress on the wall in the last cycle (Pa), compression positive."""
    def set_servo(
        self,
        wall: str,
        target_stress: float,
        gain: float | None = None,
        max_velocity: float | None = None,
    ) -> None:
        """Drive ``wall`` to ``target_stress`` (Pa, compression positive) with a servo; ``None``: the
        core's default (gain 0.5, 1 m/s)."""
    def remove_servo(self, wall: str) -> bool:
        """Remove the servo of ``wall``; return whether there was one."""

    # contact models
    def set_contact_model(self, a: str, b: str, model: str, **props: float | None) -> None:
        """Set the contact model between groups ``a`` and ``b`` (``"*"``: any group).

        ``model`` is ``"linear"`` (``effective_modulus``, ``stiffness_ratio``, ``friction``,
        ``normal_damping``, ``shear_damping``), ``"hill"`` (``young_modulus``, ``poisson_ratio``,
        ``friction``, ``damping_constant``, ``suction``, ``wall_young_modulus``,
        ``wall_poisson_ratio``) or ``"linear_pbond"`` (the linear keys plus ``pb_*``). Unknown
        keys raise :class:`ConfigError`.
        """
    def set_contact_property(
        self, model: str, name: str, value: float, groups: Sequence[str] | None = None
    ) -> int:
        """Set a property on existing contacts of ``model``; return how many changed."""
    def apply_assignments(self) -> None:
        """Re-create every non-bond contact from the assignment table (history is lost)."""
    def make_wet(self, suction: float, moisture_gap: float) -> int:
        """Wet every hill contact with a gap <= ``moisture_gap`` (m) at ``suction`` (Pa); return how many."""
    def make_dry(self) -> None:
        """Make every hill contact dry."""
    def bond_groups(self, a: str, b: str, gap: float, **props: float | None) -> int:
        """Bond pairs of groups ``a``/``b`` with a gap <= ``gap`` (m) by linear parallel bonds."""
    def bond_pairs(self, pairs: npt.ArrayLike, **props: float | None) -> int:
        """Bond the given (m, 2) pairs of ball ids by linear parallel bonds."""

    # cycling
    def cycle(self, n: int, progress: Callable[[int, int], object] | None = None) -> int:
        """Run ``n`` cycles with the GIL released; return the number done.

        Other Python threads run meanwhile; using this same model from one of them raises
        :class:`RuntimeError` until the run ends.

        ``progress(done, total)`` is called from the calling thread about every 1 % of the run
        and at its end; an exception it raises stops the run. Ctrl-C stops the run and raises
        :class:`KeyboardInterrupt`. Raises :class:`UnstableError` or :class:`TimeStepError`
        when the run cannot go on (the model keeps the last completed cycle).
        """
    @property
    def cycle_count(self) -> int:
        """Cycles done so far."""
    @property
    def time(self) -> float:
        """Simulated time (s)."""
    @property
    def time_step(self) -> float:
        """The time step the next cycle will use (s)."""
    def stable_time_step(self) -> tuple[float, int]:
        """The last stable-step estimate (s) and the id of the ball that sets it."""

    # measurement
    def measure(self, center: _Vec3, radius: float) -> Measurement:
        """Average stress, porosity and coordination inside a measurement sphere."""
    def energies(self) -> EnergyReport:
        """Kinetic and strain energy now and the accumulated works and dissipations (J)."""
    def contacts(self) -> ContactTable:
        """Every contact (ball-ball, then ball-wall), as a dict of arrays."""
    def contact(self, a: int, b: int) -> dict[str, Any] | None:
        """The contact between balls ``a`` and ``b``, or ``None``.

        Keys: ``model`` (str), ``active`` (bool), ``force`` (on ball ``b``, N, shape (3,)) and the
        model's properties and state variables as floats (``kn``, ``ks``, ``normal_force``
        (tension positive), ``shear_force``, ...).
        """
    def unbalanced_ratio(self) -> float:
        """Mean out-of-balance force over the free balls / mean contact force (0 with no contacts)."""
    def kinetic_energy(self) -> float:
        """Kinetic energy (J)."""

    # files
    def save(self, path: _Path) -> None:
        """Write an HDF5 checkpoint of the full state (atomically)."""
    @staticmethod
    def load(path: _Path) -> Model:
        """Read a checkpoint written by :meth:`save`; the run continues bitwise identically."""
    def write_vtk(
        self,
        balls_path: _Path,
        contacts_path: _Path | None = None,
        meshes_path: _Path | None = None,
    ) -> None:
        """Write VTK PolyData (.vtp) snapshots of the balls and, if asked, the contacts and meshes."""

def cli_main(argv: list[str]) -> int:
    """Run the ``pavegrid`` command line (``argv[0]`` is the program name); return its exit status."""

def clump_template_mass(
    pebbles: npt.ArrayLike | Mapping[str, Any],
    diameter: float | None = None,
    mass_method: Literal["auto", "cap_quadrature", "ray_quadrature"] = "auto",
    tolerance: float | None = None,
) -> dict[str, Any]:
    """Mass properties of the union of the pebbles (n, 4) (x, y, z, r, m), per unit density.

    ``diameter`` scales the template to that volume-equivalent diameter (m) first.
    ``mass_method``: ``"auto"`` (closed form for one or two pebbles, closed form plus a cap-overlap
    quadrature otherwise), ``"cap_quadrature"`` or ``"ray_quadrature"`` (the purely numerical
    check); ``tolerance``: the quadratures' relative tolerance in [1e-14, 1e-2] (default 1e-10).

    Returns ``volume`` (m³), ``centroid`` (m, (3,)), ``inertia_per_density`` (about the centroid,
    m⁵, (3, 3)), ``principal_moments`` (m⁵, ascending), ``principal_axes`` (principal frame to
    template axes, (w, x, y, z)), ``equivalent_diameter`` (m), ``bounding_radius`` (m, about the
    centroid), ``pebbles`` (the table used, scaled, (n, 4)), ``source`` and ``error_estimate``
    (m⁵). The dict can be passed back as ``pebbles`` (here or to :meth:`Model.add_clump`); its
    mass properties are then taken as given.
    """

def clump_template_from_mesh(
    path: _Path | None = None,
    *,
    vertices: npt.ArrayLike | None = None,
    triangles: npt.ArrayLike | None = None,
    resolution: int | None = None,
    coverage: float | None = None,
    max_pebbles: int | None = None,
    min_radius: float | None = None,
    diameter: float | None = None,
    mass_method: Literal["auto", "cap_quadrature", "ray_quadrature"] = "auto",
    tolerance: float | None = None,
    weld_tolerance: float | None = None,
) -> dict[str, Any]:
    """A clump template filling a closed surface mesh with inscribed pebbles (greedy, largest first).

    The mesh is a file (``path``: .stl or .obj) or ``vertices`` (n, 3) and ``triangles`` (m, 3), in
    its own frame (the template axes); vertices closer than ``weld_tolerance`` (m; default 1e-7 of
    the bounding-box diagonal) are welded. Fill options, ``None`` for the core's default:
    ``resolution``, sample cells along the longest side, [4, 200] (24); ``coverage``, the covered
    share of the inside samples to stop at, (0, 1] (0.95); ``max_pebbles`` >= 1 (20);
    ``min_radius``, the smallest pebble radius over the first's, [0, 1) (0.2). ``diameter`` scales
    the template to that volume-equivalent diameter (m). The union's mass by ``mass_method``
    (``"auto"``: the cap quadrature) at ``tolerance`` (default 1e-6). The same as a scenario's
    ``[[clump_templates]]`` with ``mesh = ...``.

    Returns the dict of :func:`clump_template_mass` plus ``covered`` (share of the inside samples
    covered), ``volume_ratio`` (the union's volume over the mesh's, <= 1), ``mesh_volume`` (m³,
    scaled with ``diameter``) and ``samples`` (inside samples used). Pass it as ``pebbles`` to
    :meth:`Model.add_clump` / :meth:`Model.add_clumps`. Bad options raise :class:`ConfigError`
    naming the keyword; an open mesh names ``mesh``; a missing file raises :class:`FileError`.
    """

# ------------------------------------------------------------------------------------------------ lea
# Layered elastic analysis (the Rust crate ``lea``), wrapped by ``pavegrid.lea``. Plain data in, SI units:
# layers ``(n, 3)`` rows (thickness_m, modulus_pa, poisson), the last thickness ``inf``; loads ``(m, 4)``
# rows (x_m, y_m, radius_m, pressure_pa); points ``(k, 3)`` rows (x_m, y_m, z_m), z the depth. Stresses
# and strains come out compression positive. Every function releases the GIL; bad input raises
# ``ConfigError`` naming the field.

def lea_defaults() -> dict[str, Any]:
    """The core's defaults that ``pavegrid.lea`` fills in (SI): ``asphalt_layer``, ``base_layer``,
    ``subgrade_layer``, ``design_years``, ``transfer_functions``, ``seasons``, ``season_presets``,
    ``gain_factor`` (Table 6.7 median), ``tire_force``, ``tire_pressure``, ``dual_spacing``, ``axle`` (the
    default design axle's load rows), ``nodes_per_panel``, ``decay_e_folds``, ``backcalc_nodes_per_panel``,
    ``backcalc_decay_e_folds``, ``fwd_load``, ``plate_radius``, ``offsets``."""

def lea_responses(
    layers: npt.ArrayLike,
    loads: npt.ArrayLike,
    points: npt.ArrayLike,
    *,
    interfaces: Sequence[str] | None = None,
    sides: str | Sequence[str] | None = None,
    nodes_per_panel: int | None = None,
    decay_e_folds: float | None = None,
) -> dict[str, npt.NDArray[Any]]:
    """Stresses, strains and displacements at points under superposed circular loads (``None``
    accuracy settings: the core's 8 nodes per panel, 30 e-folds).

    Keys: ``layer`` (k,) int64; ``stress``, ``strain`` (k, 6) xx, yy, zz, yz, xz, xy;
    ``principal_stress``, ``principal_strain`` (k, 3) most compressive first; ``displacement`` (k, 3)
    (m, u_z down); ``horizontal_tensile_strain`` (k,) tension positive.
    """

def lea_fwd_basin(
    layers: npt.ArrayLike,
    *,
    interfaces: Sequence[str] | None = None,
    load: float = ...,
    plate_radius: float = ...,
    offsets: npt.ArrayLike | None = None,
    nodes_per_panel: int | None = None,
    decay_e_folds: float | None = None,
) -> dict[str, Any]:
    """An FWD basin (default 40 kN on a 150 mm radius plate, sensors 0-1524 mm).

    Keys: ``offsets``, ``deflections`` (m), ``load`` (N), ``plate_radius`` (m), ``area_in`` (in) and
    ``impulse_stiffness_modulus`` (N/m), ``None`` where the sensors do not allow them.
    """

def lea_backcalculate(
    layers: npt.ArrayLike,
    offsets: npt.ArrayLike,
    deflections: npt.ArrayLike,
    *,
    interfaces: Sequence[str] | None = None,
    loads: npt.ArrayLike | None = None,
    fixed: Sequence[bool] | None = None,
    bounds: npt.ArrayLike | None = None,
    stiff_layer_depth: tuple[float, float] | None = None,
    load: float = ...,
    plate_radius: float = ...,
    max_iterations: int | None = None,
    max_condition: float | None = None,
    nodes_per_panel: int | None = None,
    decay_e_folds: float | None = None,
) -> list[dict[str, Any]]:
    """Layer moduli from basins: ``deflections`` (n_sensors,) or (k, n_sensors) (m), one fit per basin.

    ``layers`` carries the seed moduli; ``loads`` (k,) overrides ``load`` per basin; ``bounds`` is
    (n_layers, 2) (min_pa, max_pa); ``stiff_layer_depth`` (min_m, max_m) fits the stiff layer's depth.
    Each fit: ``moduli``, ``stiff_layer_depth``, ``offsets``, ``measured``, ``fitted``, ``sensor_errors``,
    ``rms_error``, ``iterations``, ``evaluations``, ``condition_number``, ``load``, ``warnings``.
    """

def lea_compare_gain(designs: Sequence[Mapping[str, Any]], gain: float) -> list[dict[str, Any]]:
    """Each design without geogrid and with ``gain`` on its base (in parallel).

    A design dict has ``layers``, ``repetitions_per_year`` and optionally ``interfaces``,
    ``asphalt_layer`` (0), ``base_layer`` (1), ``subgrade_layer`` (2), ``axle`` (loads; default the
    standard dual tires), ``seasons`` (``"mnpave_five"``, the default, ``"single"`` or season dicts),
    ``transfer_functions`` (a preset name or a dict; default ``"appendix_c_fit"``), ``design_years``
    (20), ``nodes_per_panel``, ``decay_e_folds``; a key left out or ``None`` takes the core's default
    (:func:`lea_defaults`), the same as a ``pavegrid design`` file's. Each result: ``gain_factor``,
    ``without_geogrid``, ``with_geogrid`` (damage, life and seasons), ``life_ratio``,
    ``fatigue_life_ratio``, ``rutting_life_ratio``.
    """

def lea_sweep_gain(design: Mapping[str, Any], gains: npt.ArrayLike) -> list[dict[str, Any]]:
    """Damage and life of one design for each gain factor on its base (in parallel)."""

def lea_report_case(name: Literal["lea", "fwd", "backcalc", "design"]) -> dict[str, Any]:
    """The report's case that ``pavegrid <name>`` runs with no file, as plain data (SI)."""

def lea_appendix_c(config: Literal["report", "best_fit"] = "report") -> dict[str, Any]:
    """The report's Appendix C recomputed: ``columns``, ``tables``, ``lines``, ``reported`` and ``computed``
    (270, 10), ``tensile_strain``, ``compressive_strain``, ``errors``, ``config`` and the ``csv`` text."""

# -------------------------------------------------------------------------------------------- geogrid
# Grid sets and their calibration tests (the Rust crate ``geogrid``), wrapped by ``pavegrid.geogrid``. A spec
# is a dict of the TOML keys of the memo's Table 1 (SI units); test options are dicts of the ``[srt]`` /
# ``[asm]`` keys. Bad input raises ``ConfigError`` naming the field (``grid.rib_length``, ``srt.samples``);
# a test that cannot reach its target raises ``SimulationError``.

GEOGRID_EXAMPLE_TOML: str
"""A complete, commented input file: the SS20 grid set and the default test options."""

def geogrid_presets() -> list[str]:
    """The names of the grid sets embedded in pavegrid."""

def geogrid_preset(name: str) -> dict[str, Any]:
    """A preset grid-set spec (``"ss20"``, ``"ss20_c5q"``, ``"ss20_non_overlinked"``; ``-`` for ``_`` too)."""

def geogrid_spec(spec: Mapping[str, Any]) -> dict[str, Any]:
    """A spec dict checked and completed with the Table 1 defaults."""

def geogrid_options(test: Literal["srt", "asm"], options: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """A test's options checked and completed with their defaults."""

def geogrid_read_config(text: str, source_name: str = "<string>") -> dict[str, Any]:
    """An input file's text, in either layout, as ``{"grid": spec, "srt": options, "asm": options}``."""

def geogrid_to_toml(
    spec: Mapping[str, Any], srt: Mapping[str, Any] | None = None, asm: Mapping[str, Any] | None = None
) -> str:
    """The sectioned TOML (``[grid]``, ``[srt]``, ``[asm]``) of a spec and the tests' options."""

def geogrid_memo_targets() -> dict[str, dict[str, Any]]:
    """The memo's SS20 figures (``srt``: 127 N at 1 %; ``asm``: 0.15 Nm/deg at 5.9 N, 5.9° and 9.5° at 20 and
    40 N) and their tolerances."""

def geogrid_build(spec: Mapping[str, Any]) -> dict[str, Any]:
    """The balls (``positions`` (n, 3), ``radii``, ``kinds``, ``grids``, ``cross_elements`` (n, 2),
    ``half_ribs``, ``ordinals``), the bonds (``bond_pairs`` (m, 2), ``bond_radii``, ``bond_kinds``,
    ``bond_grids``, ``bond_gaps``, ``contact_points`` (m, 3)), ``exclusion_regions``, ``profile``,
    ``density`` and the completed ``spec``."""

def geogrid_write_vtk(spec: Mapping[str, Any], path: _Path) -> None:
    """Write the grid set as VTK PolyData (balls as points, bonds as lines)."""

def geogrid_srt(
    spec: Mapping[str, Any],
    options: Mapping[str, Any] | None = None,
    progress: Callable[[float, float], object] | None = None,
) -> dict[str, Any]:
    """The SRT test (GIL released; Ctrl-C stops it): the figures, the curve as (k,) arrays ``extension``,
    ``displacement``, ``force``, ``reaction``, ``strain_energy``, ``cycle``, and ``checks`` (the memo's
    targets). ``progress(extension, max_extension)``."""

def geogrid_asm(
    spec: Mapping[str, Any],
    options: Mapping[str, Any] | None = None,
    progress: Callable[[float, float], object] | None = None,
) -> dict[str, Any]:
    """The ASM test (GIL released; Ctrl-C stops it): the figures, one value per force in (k,) arrays
    ``force``, ``moment``, ``displacement_y``, ``rotation``, ``rotation_deg``, ``stiffness``,
    ``stiffness_nm_per_deg``, ``cycles``, ``unbalanced_ratio``, ``strain_energy``, and ``checks``.
    ``progress(loads_done, loads)``."""

# ------------------------------------------------------------------------------------------- triaxial
# The triaxial laboratory (the Rust crate ``triaxial``), wrapped by ``pavegrid.triaxial``. A spec is a dict of
# the specimen file's keys (``name``, ``vessel``, ``material``, ``packing``, ``grid``, ``moisture``, ``test``;
# SI units); a gradation a dict ``{"type": "preset" | "uniform" | "bins" | "sieve", ...}``. Bad input raises
# ``ConfigError`` naming the key path (``test.confinement``, ``packing.cloud_porosity``); a step or test leg
# that does not reach its goal raises ``SimulationError`` (``test``, ``stage``, ``detail``, ``limit_field``).

TRIAXIAL_SAMPLE_LABELS: list[str]
"""The keys of a test's ``samples`` (the columns of the HDF5 file's ``samples``)."""

def triaxial_presets() -> list[str]:
    """The names of the specimen presets (``ag``, ``ag-ss20``, ``c5n``, ``c5b``, ``c5q``, …)."""

def triaxial_preset(name: str) -> dict[str, Any]:
    """A preset specimen spec as a dict of its TOML keys."""

def triaxial_spec(spec: Mapping[str, Any]) -> dict[str, Any]:
    """A spec dict checked and completed with the defaults."""

def triaxial_read_toml(text: str, source_name: str = "<string>") -> dict[str, Any]:
    """A specimen file's text, checked and completed, as a spec dict."""

def triaxial_to_toml(spec: Mapping[str, Any]) -> str:
    """The specimen file of a spec dict."""

def triaxial_example_toml() -> str:
    """A complete, commented specimen file (the AG example)."""

def triaxial_gradation_presets() -> list[str]:
    """The names of the gradation presets (``ag``, ``c5n``, ``c5b``, ``c5q``)."""

def triaxial_gradation(gradation: Mapping[str, Any]) -> dict[str, Any]:
    """A gradation resolved and checked, with ``range`` (m), ``sieve_sizes`` (m) and ``bins``."""

def triaxial_percent_passing(gradation: Mapping[str, Any], sizes: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Percent passing (by mass) at the sieve openings ``sizes`` (m), in their shape."""

def triaxial_sample_gradation(
    gradation: Mapping[str, Any],
    solid_volume: float | None = None,
    seed: int | None = None,
    count: int | None = None,
    max_grains: int | None = None,
) -> npt.NDArray[np.float64]:
    """Diameters (m) filling ``solid_volume`` (m³) as genesis draws them, or exactly ``count``, drawn from
    ``seed``; ``None`` takes the core's default (the packing seed 10001, genesis' ``packing.max_grains``)."""

@final
class Specimen:
    """A specimen made by :func:`triaxial_genesis` (or read by :meth:`load`). :func:`triaxial_test` changes it
    in place; :meth:`copy` keeps the genesis state."""

    @property
    def name(self) -> str: ...
    @property
    def spec(self) -> dict[str, Any]:
        """The spec it was made from."""
    @property
    def report(self) -> dict[str, Any]:
        """The genesis report (grains, porosity, contacts, stresses, steps, mean-stress history)."""
    @property
    def grain_count(self) -> int: ...
    @property
    def ball_count(self) -> int:
        """Grains and grid balls."""
    @property
    def has_grid(self) -> bool: ...
    def ball_positions(self) -> npt.NDArray[np.float64]:
        """(n, 3) ball centres (m), id order."""
    def ball_radii(self) -> npt.NDArray[np.float64]:
        """(n,) ball radii (m), id order."""
    def ball_groups(self) -> npt.NDArray[np.str_]:
        """(n,) ``"grain"`` or ``"grid"``."""
    def checks(self) -> list[dict[str, Any]]:
        """The published genesis figures of the specimen's preset: ``problem``, ``quantity``, ``unit``,
        ``published``, ``computed``, ``tolerance``, ``error``, ``passes``, ``source``."""
    def model(self) -> Model:
        """A copy of the model."""
    def copy(self) -> Specimen:
        """An independent copy."""
    def __copy__(self) -> Specimen: ...
    def __deepcopy__(self, memo: Any, /) -> Specimen: ...
    def save(self, path: _Path) -> None:
        """Write the specimen as HDF5 (atomically)."""
    @staticmethod
    def load(path: _Path) -> Specimen:
        """Read a specimen (or a test file's final state)."""

def triaxial_genesis(
    spec: Mapping[str, Any],
    threads: int | None = None,
    progress: Callable[[str, int, int], object] | None = None,
) -> Specimen:
    """Genesis (GIL released; Ctrl-C stops it); ``progress(stage, cycles, limit)``."""

def triaxial_test(
    specimen: Specimen,
    out: _Path | None = None,
    progress: Callable[[str, int, int], object] | None = None,
    threads: int | None = None,
    snapshots: _Path | None = None,
) -> dict[str, Any]:
    """The spec's moisture and test on the specimen, in place (GIL released; Ctrl-C stops it): the scalars,
    ``samples`` (dict of (k,) arrays), ``cycles`` (list of dicts) and ``checks``; written to ``out`` (HDF5)
    when given; VTK snapshots (balls, contact forces) at the start and each cycle's peak and end written
    into the folder ``snapshots`` when given."""

# ----- studies (pavegrid.study) -----

def study_prepare(study: str, out: str | None = None) -> dict[str, Any]:
    """Plans a study (file, folder or shipped name) and prepares its folder."""

def study_plan(text: str, dir: str | None = None) -> dict[str, Any]:
    """Expands a study file's text into its cases, touching no folder."""

def study_pending(folder: _Path) -> tuple[list[str], list[str]]:
    """The genesis keys and case keys of a study folder not done yet."""

def study_run_genesis(folder: _Path, key: str, threads: int = 1) -> dict[str, Any]:
    """Runs one genesis of a study folder (GIL released); a failure is recorded, not raised."""

def study_run_case(folder: _Path, key: str, threads: int = 1) -> dict[str, Any]:
    """Runs one case of a study folder (GIL released); a failure is recorded, not raised."""

def study_run_local(folder: _Path, workers: int | None = None, threads_per_case: int = 1) -> list[dict[str, Any]]:
    """Runs every unfinished case of a study folder on local threads (GIL released; Ctrl-C stops it)."""

def study_record_failure(folder: _Path, key: str, message: str) -> dict[str, Any]:
    """Records a case as failed (a done case is left alone)."""

def study_write_index(folder: _Path) -> list[dict[str, Any]]:
    """Writes index.csv / index.json of a study folder; returns the records."""

def study_gain(folder: _Path) -> list[dict[str, Any]]:
    """Gain factors at matched porosity of a study folder (also gain.csv / gain.json)."""

def study_fit(folder: _Path) -> list[dict[str, Any]]:
    """MEPDG universal and k-θ fits of a study folder (also fit.json)."""

def study_gain_for(
    folder: _Path, condition: dict[str, Any] | None = None, cycle: int | None = None
) -> dict[str, Any]:
    """The one gain row of ``condition`` at ``cycle`` (default: the last)."""

def study_season_gains(
    folder: _Path,
    seasons: list[str],
    condition: dict[str, Any] | None = None,
    per_season: dict[str, dict[str, Any]] | None = None,
    cycle: int | None = None,
) -> list[dict[str, Any]]:
    """One gain row per season, in the order of ``seasons``."""

def study_shipped() -> list[str]:
    """The names of the shipped studies."""

def study_shipped_toml(name: str) -> str:
    """The text of a shipped study."""

def _panic_for_tests(message: str) -> None:
    """Test hook: panic in Rust with ``message``; raises :class:`InternalError`."""
