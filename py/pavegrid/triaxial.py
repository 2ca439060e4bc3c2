"""The triaxial laboratory: grain-size distributions, material genesis by boundary contraction with an
embedded geogrid (memo §2.4), moisture, and load-unload triaxial tests with the resilient modulus per cycle.

A thin layer over the Rust crate ``triaxial`` (the ``pavegrid._core.triaxial_*`` functions and
``pavegrid._core.Specimen``). A specimen is described by a :class:`SpecimenSpec` (the keys of the specimen
files of ``pavegrid genesis`` / ``pavegrid triaxial``, SI units: m, Pa, kg/m³, 1/s), one of the report's
presets or written out; :func:`genesis` makes the :class:`Specimen` (grains, grid, vessel walls, the genesis
report); :func:`triaxial_test` loads it in cycles and returns a :class:`TestResult` (samples as numpy arrays,
one dict per cycle with its resilient modulus, the report's published figures beside them). Both run with
the GIL released; Ctrl-C stops them (``KeyboardInterrupt``); an optional ``progress(stage, cycles, limit)``
callback is called from the calling thread.

>>> import pavegrid.triaxial as tx
>>> "ag" in tx.presets(), "c5q-ss20-moist" in tx.presets()
(True, True)
>>> spec = tx.preset("ag")
>>> spec["vessel"]["size"], spec["packing"]["material_pressure"], spec["test"]["cycles"]
([0.12, 0.12, 0.24], 1000000.0, [{'axial_strain': 0.01}])
>>> round(float(tx.percent_passing("c5b", 0.019)), 6)   # hill memo Table 7: 93 % passing 19 mm
93.0

The plot (:meth:`TestResult.plot`) needs matplotlib (``pip install "pavegrid[plot]"``), imported only when a
plot is drawn.
"""

from __future__ import annotations

import copy as _copy
import os
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeAlias

import numpy as np
import numpy.typing as npt

from pavegrid import _core
from pavegrid.geogrid import Check

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = [
    "EXAMPLE_TOML",
    "GRADATION_PRESETS",
    "PRESETS",
    "SAMPLE_LABELS",
    "Check",
    "Specimen",
    "SpecimenSpec",
    "TestResult",
    "example_toml",
    "genesis",
    "gradation",
    "percent_passing",
    "preset",
    "presets",
    "sample_gradation",
    "triaxial_test",
]

FloatArray: TypeAlias = npt.NDArray[np.float64]
Progress: TypeAlias = Callable[[str, int, int], object]
"""``progress(stage, cycles, limit)``: the stage running (``"genesis step 3 (relax the cloud, μ = 0)"``,
``"test cycle 1 loading"``, …), the cycles done in it and its cycle limit."""

PRESETS: tuple[str, ...] = tuple(_core.triaxial_presets())
"""The report's specimens: ``ag``, ``ag-ss20`` (memo §3.1), ``c5n``, ``c5b`` (hill memo §2.3, also
``-linear``), ``c5q``, ``c5q-ss20`` (memo §3.2); ``-wet`` / ``-moist`` add moisture."""
GRADATION_PRESETS: tuple[str, ...] = tuple(_core.triaxial_gradation_presets())
"""The report's grain-size distributions: ``ag``, ``c5n``, ``c5b``, ``c5q``."""
SAMPLE_LABELS: tuple[str, ...] = tuple(_core.TRIAXIAL_SAMPLE_LABELS)
"""The keys of :attr:`TestResult.samples`, in the order of the HDF5 file's ``samples`` columns."""
EXAMPLE_TOML: str = _core.triaxial_example_toml()
"""A complete, commented specimen file (the AG example), as ``pavegrid genesis --example`` prints it."""


def presets() -> list[str]:
    """The names of the specimen presets (:data:`PRESETS`)."""
    return list(PRESETS)


def example_toml() -> str:
    """A complete, commented specimen file (:data:`EXAMPLE_TOML`)."""
    return EXAMPLE_TOML


# ------------------------------------------------------------------------------------------- the spec


def _merge(base: dict[str, Any], changes: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in changes.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = _copy.deepcopy(v)
    return out


@dataclass(frozen=True, eq=True)
class SpecimenSpec:
    """A specimen: how it is made (``vessel``, ``material``, ``packing``, ``grid``) and tested
    (``moisture``, ``test``), as the dict of the specimen file's keys, checked and completed with the
    defaults.

    Read a section with ``spec["packing"]``; change keys with :meth:`merged`. Bad input raises
    :class:`pavegrid.ConfigError` naming the key path (``test.confinement``, ``packing.cloud_porosity``).
    """

    data: dict[str, Any]
    """Every key of the spec (a copy is handed out by :meth:`to_dict`)."""

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> SpecimenSpec:
        """From a dict of the TOML keys; missing keys take their defaults, unknown keys are errors."""
        return cls(_core.triaxial_spec(dict(d)))

    @classmethod
    def preset(cls, name: str) -> SpecimenSpec:
        """One of the report's specimens by name (:data:`PRESETS`)."""
        return cls(_core.triaxial_preset(name))

    @classmethod
    def from_toml(cls, text: str, source: str = "<string>") -> SpecimenSpec:
        """From a specimen file's text (``source`` names it in messages)."""
        return cls(_core.triaxial_read_toml(text, source))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> SpecimenSpec:
        """From a specimen file (TOML)."""
        with open(path, encoding="utf-8") as f:
            return cls.from_toml(f.read(), os.fspath(path))

    @staticmethod
    def example_toml() -> str:
        """A complete, commented specimen file (:data:`EXAMPLE_TOML`)."""
        return EXAMPLE_TOML

    @property
    def name(self) -> str:
        """The specimen's name (a preset's name selects its published checks)."""
        return str(self.data["name"])

    def __getitem__(self, key: str) -> Any:
        return self.data[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.data)

    def to_dict(self) -> dict[str, Any]:
        """The TOML keys (a deep copy)."""
        return _copy.deepcopy(self.data)

    def to_toml(self) -> str:
        """The spec as a specimen file."""
        return _core.triaxial_to_toml(self.data)

    def merged(self, changes: Mapping[str, Any] | None = None, **top: Any) -> SpecimenSpec:
        """A copy with keys changed, checked: nested dicts are merged key by key, anything else (lists
        included) replaces, e.g. ``spec.merged({"vessel": {"size": [0.08, 0.08, 0.16]}}, name="small")``.
        Setting a key to ``None`` removes it (an optional section such as ``grid`` or ``moisture``)."""
        d = _merge(self.data, {**(changes or {}), **top})
        return SpecimenSpec.from_dict(_drop_none(d))


def _drop_none(d: dict[str, Any]) -> dict[str, Any]:
    return {k: (_drop_none(v) if isinstance(v, dict) else v) for k, v in d.items() if v is not None}


def preset(name: str) -> SpecimenSpec:
    """One of the report's specimens by name (:data:`PRESETS`)."""
    return SpecimenSpec.preset(name)


SpecLike: TypeAlias = "SpecimenSpec | Mapping[str, Any] | str"
"""A :class:`SpecimenSpec`, a dict of the TOML keys, or a preset name."""


def _spec(spec: SpecLike) -> SpecimenSpec:
    if isinstance(spec, SpecimenSpec):
        return spec
    if isinstance(spec, str):
        return SpecimenSpec.preset(spec)
    return SpecimenSpec.from_dict(spec)


# ------------------------------------------------------------------------------------------- gradations

GradationLike: TypeAlias = "Mapping[str, Any] | str"
"""A gradation dict (``{"type": "uniform", "d_min": ..., "d_max": ...}``, ``"bins"``, ``"sieve"``, or
``{"type": "preset", "name": "c5b"}``) or a preset name."""


def _gradation(g: GradationLike) -> dict[str, Any]:
    if isinstance(g, str):
        return {"type": "preset", "name": g}
    return dict(g)


def gradation(g: GradationLike) -> dict[str, Any]:
    """A gradation resolved and checked: a preset written out, with its diameter ``range`` (m), its
    ``sieve_sizes`` (bin edges, m) and the ``bins`` it is read as."""
    return _core.triaxial_gradation(_gradation(g))


def percent_passing(g: GradationLike, sizes: npt.ArrayLike) -> FloatArray:
    """Percent passing (by mass) of a gradation at sieve openings ``sizes`` (m), in the shape of ``sizes``."""
    return _core.triaxial_percent_passing(_gradation(g), sizes)


def sample_gradation(
    g: GradationLike, solid_volume: float | None = None, seed: int | None = None, *, count: int | None = None
) -> FloatArray:
    """Diameters (m) drawn reproducibly from ``seed``: grains filling ``solid_volume`` (m³), bin by bin as
    genesis draws its cloud (``(1 − cloud_porosity) × vessel volume`` with the packing seed gives genesis'
    grains), or exactly ``count`` grains. ``seed=None`` is the core's packing seed (10001, every preset's)."""
    return _core.triaxial_sample_gradation(_gradation(g), solid_volume, seed, count)


# ------------------------------------------------------------------------------------------- the specimen


def _checks(raw: list[dict[str, Any]]) -> list[Check]:
    return [Check(**c) for c in raw]


class Specimen:
    """A specimen made by :func:`genesis` (or read by :meth:`load`): the model (grains, grid, vessel walls),
    the spec it was made from and the genesis report.

    :func:`triaxial_test` changes it in place (afterwards it holds the state at the end of the test; its
    :attr:`report` stays genesis'): :meth:`copy` it first to keep the genesis state.
    """

    __slots__ = ("_native",)

    def __init__(self, native: _core.Specimen) -> None:
        self._native = native

    @property
    def native(self) -> _core.Specimen:
        """The native object (``pavegrid._core.Specimen``)."""
        return self._native

    @property
    def name(self) -> str:
        return self._native.name

    @property
    def spec(self) -> SpecimenSpec:
        """The spec it was made from."""
        return SpecimenSpec(self._native.spec)

    @property
    def report(self) -> dict[str, Any]:
        """What genesis reported: ``grains``, ``porosity`` (three measurement spheres), ``cloud_porosity``,
        contacts, ``coordination``, grid figures, mean and wall stresses (Pa), ``dimensions`` (m), the packing
        ``steps`` and ``mean_stress_history`` (the memo's Figure 21)."""
        return self._native.report

    @property
    def grain_count(self) -> int:
        return self._native.grain_count

    @property
    def porosity(self) -> float:
        """The porosity of the three measurement spheres at the end of genesis."""
        return float(self.report["porosity"])

    @property
    def has_grid(self) -> bool:
        return self._native.has_grid

    def ball_positions(self) -> FloatArray:
        """Ball centres (m), ``(n, 3)``, grains and grid balls in id order (see :meth:`ball_groups`)."""
        return self._native.ball_positions()

    def ball_radii(self) -> FloatArray:
        """Ball radii (m), ``(n,)``."""
        return self._native.ball_radii()

    def ball_groups(self) -> npt.NDArray[np.str_]:
        """Group of each ball: ``"grain"`` or ``"grid"``."""
        return self._native.ball_groups()

    def checks(self) -> list[Check]:
        """The report's published genesis figures for this specimen's preset (none for other names)."""
        return _checks(self._native.checks())

    def model(self) -> _core.Model:
        """A copy of the model as a :class:`pavegrid.Model` (measure it, cycle it, write VTK)."""
        return self._native.model()

    def copy(self) -> Specimen:
        """An independent copy (the model's state included)."""
        return Specimen(self._native.copy())

    __copy__ = copy

    def __deepcopy__(self, memo: dict[int, Any]) -> Specimen:
        return self.copy()

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the specimen as HDF5 (atomically); :meth:`load` reads it back."""
        self._native.save(os.fspath(path))

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Specimen:
        """Read a specimen written by :meth:`save` (or the final state of a test file)."""
        return cls(_core.Specimen.load(os.fspath(path)))

    def __repr__(self) -> str:
        return repr(self._native)


def genesis(spec: SpecLike, *, threads: int | None = None, progress: Progress | None = None) -> Specimen:
    """Make a specimen (memo §2.4): the grain cloud, relaxed, then servoed to the material pressure with the
    grid (if any) fixed, then freed; friction set at the end.

    ``spec`` is a :class:`SpecimenSpec`, a dict of its keys or a preset name. ``threads``: the engine's
    threads (``None``: all cores; the results do not depend on it). Runs with the GIL released; Ctrl-C stops
    it; ``progress(stage, cycles, limit)`` is called from this thread. A step that does not converge raises
    :class:`pavegrid.SimulationError` (``.stage``, ``.limit_field``, ``.detail``; ``.model``, the state
    reached).
    """
    s = _spec(spec)
    return Specimen(_core.triaxial_genesis(s.data, threads, progress))


# ------------------------------------------------------------------------------------------- the test


@dataclass(frozen=True, eq=False)
class TestResult:
    """A triaxial test: the samples (numpy arrays keyed by :data:`SAMPLE_LABELS`; compression positive,
    ε_a = (H₀ − H)/H₀), one dict per load-unload cycle and the report's published figures."""

    __test__ = False  # not a pytest test class

    name: str
    confinement: float
    """σ_c (Pa)."""
    strain_rate: float
    """ε̇ (1/s)."""
    wet_contacts: int
    consolidation_cycles: int
    initial_dimensions: tuple[float, float, float, float]
    """Height, width, depth (m) and volume (m³) at the start of the test."""
    initial_porosity: float
    sample_interval: int
    """Model cycles between samples."""
    time_step: float
    samples: dict[str, FloatArray]
    """Per sample: ``axial_strain``, ``deviator_stress_pa``, ``volumetric_strain``, ``load_cycle``, …"""
    cycles: list[dict[str, Any]]
    """Per cycle: ``resilient_modulus`` (Pa), ``unloading_tangent``, ``loading_secant``, ``deviator_peak``,
    ``strain_peak``, ``recoverable_strain``, ``permanent_strain``, ``hysteresis_energy``, …"""
    checks: list[Check]
    out: str | None = None
    """The HDF5 file the test was written to, if any."""

    @property
    def resilient_moduli(self) -> FloatArray:
        """M_r of each cycle (Pa)."""
        return np.array([c["resilient_modulus"] for c in self.cycles], dtype=np.float64)

    @property
    def passed(self) -> bool:
        """True when every published figure that applies is met."""
        return all(c.passes for c in self.checks)

    def plot(self, ax: Axes | None = None, *, label: str | None = None, moduli: bool = True) -> Axes:
        """Deviator stress (kPa) against axial strain (%), with each cycle's resilient modulus as the line
        from the end of unloading to the peak (as the memo's Figure 27). Returns the axes."""
        if ax is None:
            _, ax = _pyplot().subplots()
        assert ax is not None
        ea = self.samples["axial_strain"] * 100.0
        q = self.samples["deviator_stress_pa"] / 1e3
        ax.plot(ea, q, "-", label=label or self.name)
        if moduli:
            for c in self.cycles:
                x = [c["strain_end"] * 100.0, c["strain_peak"] * 100.0]
                y = [c["deviator_end"] / 1e3, c["deviator_peak"] / 1e3]
                ax.plot(
                    x,
                    y,
                    "--",
                    color="C3",
                    label=f"cycle {c['cycle']}: M_r = {c['resilient_modulus'] / 1e6:.0f} MPa",
                )
        ax.set_xlabel("axial strain (%)")
        ax.set_ylabel("deviator stress (kPa)")
        ax.set_title(f"Triaxial test, σ_c = {self.confinement / 1e3:g} kPa")
        ax.set_xlim(left=0.0)
        ax.grid(True, alpha=0.3)
        ax.legend()
        return ax


def triaxial_test(
    specimen: Specimen,
    out: str | os.PathLike[str] | None = None,
    *,
    progress: Progress | None = None,
    threads: int | None = None,
    snapshots: str | os.PathLike[str] | None = None,
) -> TestResult:
    """Run the spec's moisture and triaxial test (``spec["test"]``) on the specimen, **in place**: afterwards
    the specimen holds the state at the end of the test (also when it fails; ``specimen.copy()`` first keeps
    the genesis state).

    With ``out``, the test is also written there as HDF5 (samples, cycles, the final state, readable by
    :meth:`Specimen.load`). With ``snapshots`` (a folder, made if missing), VTK files for ParaView of the
    balls (grains and grid) and of the contact forces (force chains) are written there at the test's start
    and at every cycle's peak and end: ``start_balls.vtp``, ``start_contacts.vtp``,
    ``cycle1_peak_balls.vtp``, ``cycle1_end_contacts.vtp``, …. GIL, Ctrl-C and
    ``progress(stage, cycles, limit)`` as :func:`genesis`; a leg that does not end within
    ``test.max_cycles``, or a loading leg that reaches ``test.max_axial_strain`` before its target (the
    specimen cannot carry the load; ``limit_field`` names it), raises :class:`pavegrid.SimulationError`.
    """
    path = None if out is None else os.fspath(out)
    snap = None if snapshots is None else os.fspath(snapshots)
    raw = _core.triaxial_test(specimen.native, path, progress, threads, snap)
    raw["checks"] = _checks(raw["checks"])
    raw["initial_dimensions"] = tuple(raw["initial_dimensions"])
    return TestResult(out=path, **raw)


# ------------------------------------------------------------------------------------------- plots


def _pyplot() -> Any:
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError('pavegrid.triaxial plots need matplotlib: pip install "pavegrid[plot]"') from e
    return plt
