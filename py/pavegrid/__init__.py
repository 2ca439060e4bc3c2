"""pavegrid: geogrid-reinforced pavement design, from DEM grains to pavement life.

The discrete-element engine is :class:`Model` (balls, clumps, walls and vessels, contact models, servos,
measurement, checkpoints); it wraps the Rust crate ``dem-core`` and takes and returns numpy
arrays. Units are SI throughout (m, kg, s, N, Pa, rad).

>>> import pavegrid
>>> m = pavegrid.Model(time_step=1e-6)
>>> ids = m.add_balls([[0, 0, 0], [0, 0, 12.5e-3]], [7.5e-3, 5e-3], 2650.0, group="grain")
>>> m.set_contact_model("grain", "grain", "linear", effective_modulus=29e9, friction=0.4)
>>> m.set_fixity(ids)
>>> m.set_velocity(ids[1], [0, 0, -0.1])
>>> m.cycle(1000)
1000
>>> round(m.contact(ids[0], ids[1])["normal_force"])
-18221

Pavement design (layered elastic analysis, FWD basins, backcalculation, damage with the geogrid
gain factor) is :mod:`pavegrid.lea`; geogrid sets (the memo's grid geometry, the SRT and ASM
calibration tests) are :mod:`pavegrid.geogrid`; the triaxial laboratory (gradations, material genesis
with an embedded grid, load-unload triaxial tests with the resilient modulus) is
:mod:`pavegrid.triaxial`; gain-factor studies over many specimens (on Dask or local threads) are
:mod:`pavegrid.study`.

Errors are typed (see :mod:`pavegrid.errors`): :class:`ConfigError` for bad input (also a
:class:`ValueError`), :class:`SimulationError` and its subclasses when a run cannot go on,
:class:`FileError` for files (also an :class:`OSError`).
"""

from pavegrid import errors, geogrid, lea, study, triaxial, types
from pavegrid._core import (
    ConfigError,
    FileError,
    InternalError,
    Model,
    PavegridError,
    SimulationError,
    TimeStepError,
    UnstableError,
    __version__,
    cli_main,
    clump_template_from_mesh,
    clump_template_mass,
)

__all__ = [
    "ConfigError",
    "FileError",
    "InternalError",
    "Model",
    "PavegridError",
    "SimulationError",
    "TimeStepError",
    "UnstableError",
    "__version__",
    "cli_main",
    "clump_template_from_mesh",
    "clump_template_mass",
    "errors",
    "geogrid",
    "lea",
    "study",
    "triaxial",
    "types",
]
