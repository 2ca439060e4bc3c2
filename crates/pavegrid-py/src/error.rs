//! Turning Rust failures into Python exceptions, in one place:
//!
//! - the exception **class** of every library error comes from its class in the one error map
//!   ([`pavegrid_cli::error_class`]: input → `ConfigError`, run → `SimulationError`, file → `FileError`),
//!   the same classes that give the CLI's exit codes; each `build_*` below only adds the attributes (and
//!   picks `UnstableError` / `TimeStepError`, subclasses of the run class, for dem-core's two instabilities);
//! - every instance carries **every attribute its class declares** in `_core.pyi` (`None` where it does
//!   not apply): `ConfigError` `field`, `value`, `allowed`, `source`; `SimulationError` `test`, `stage`,
//!   `detail`, `cycle`, `cycles`, `limit_field`, `limit`, `model` (`py/tests/test_errors.py` raises each and
//!   compares with the stub);
//! - [`released`] (a short call), [`released_watched`] (long work on a worker, Ctrl-C checked) and
//!   [`watched_outcome`] (the same with the work's error unmapped, on a worker or on the calling thread:
//!   `Model.cycle`) are the one way a binding runs library code: the GIL released, a panic an [`InternalError`] instead of pyo3's
//!   `PanicException`, the error mapped through [`ToPyErr`].
//!
//! The matches are exhaustive: a new variant fails to compile here until it is mapped.

use crate::exceptions::{
    InternalError, SimulationError, TimeStepError, UnstableError, config_error_type,
    file_error_type,
};
use dem_core::{Error, Instability};
use pavegrid_cli::error_class::{Classify, ErrorClass};
use pyo3::PyTypeInfo;
use pyo3::prelude::*;
use pyo3::types::PyType;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The Python name of an instability kind (the `kind` attribute of `UnstableError`).
pub fn instability_name(kind: Instability) -> &'static str {
    match kind {
        Instability::NonFinite => "non_finite",
        Instability::ExcessiveOverlap => "excessive_overlap",
        Instability::KineticEnergyBlowUp => "kinetic_energy_blow_up",
    }
}

/// The Python exception class of an error class.
fn class_type(py: Python<'_>, class: ErrorClass) -> PyResult<Bound<'_, PyType>> {
    Ok(match class {
        ErrorClass::Input => config_error_type(py)?.clone(),
        ErrorClass::Run => SimulationError::type_object(py),
        ErrorClass::File => file_error_type(py)?.clone(),
    })
}

/// A `ConfigError` (the input class) with all four of its attributes.
fn config_err(
    py: Python<'_>,
    msg: String,
    field: Option<&str>,
    value: Option<&str>,
    allowed: Option<&str>,
    source: Option<&str>,
) -> PyResult<PyErr> {
    let err = PyErr::from_type(class_type(py, ErrorClass::Input)?, msg);
    let v = err.value(py);
    v.setattr("field", field)?;
    v.setattr("value", value)?;
    v.setattr("allowed", allowed)?;
    v.setattr("source", source)?;
    Ok(err)
}

/// The attributes of a `SimulationError` (the run class); `None` where they do not apply.
#[derive(Default)]
struct Sim<'a> {
    test: Option<&'a str>,
    stage: Option<&'a str>,
    detail: Option<&'a str>,
    cycle: Option<u64>,
    cycles: Option<u64>,
    limit_field: Option<&'a str>,
}

/// A `SimulationError` or one of its subclasses (`ty`) with every attribute the stub declares;
/// `detail` defaults to the message.
fn simulation_err(
    py: Python<'_>,
    ty: Bound<'_, PyType>,
    msg: String,
    a: Sim<'_>,
) -> PyResult<PyErr> {
    let err = PyErr::from_type(ty, msg.clone());
    let v = err.value(py);
    v.setattr("test", a.test)?;
    v.setattr("stage", a.stage)?;
    v.setattr("detail", a.detail.unwrap_or(&msg))?;
    v.setattr("cycle", a.cycle)?;
    v.setattr("cycles", a.cycles)?;
    v.setattr("limit_field", a.limit_field)?;
    // `limit` (a float for TimeStepError, an int of cycles for triaxial) is set by the caller where it applies.
    v.setattr("limit", py.None())?;
    // `model` is the state a failed genesis reached (set by `triaxial_genesis`).
    v.setattr("model", py.None())?;
    Ok(err)
}

/// A `FileError` (the file class) with its `path`.
fn file_err(
    py: Python<'_>,
    args: impl pyo3::PyErrArguments + 'static,
    path: &str,
) -> PyResult<PyErr> {
    let err = PyErr::from_type(class_type(py, ErrorClass::File)?, args);
    err.value(py).setattr("path", path)?;
    Ok(err)
}

/// Builds the exception instance of `e`, with its structured attributes set.
fn build(py: Python<'_>, e: &Error) -> PyResult<PyErr> {
    let msg = e.to_string();
    match e {
        Error::InvalidParameter {
            field,
            value,
            allowed,
        } => config_err(py, msg, Some(field), Some(value), Some(allowed), None),
        Error::NotFound { kind, name, hint } => {
            let hint = hint.trim();
            let allowed = if hint.is_empty() { None } else { Some(hint) };
            config_err(py, msg, Some(kind), Some(name), allowed, None)
        }
        Error::Config {
            source_name,
            message: _,
        } => config_err(py, msg, None, None, None, Some(source_name)),
        Error::Unstable {
            kind,
            cycle,
            detail,
        } => {
            let err = simulation_err(
                py,
                UnstableError::type_object(py),
                msg,
                Sim {
                    detail: Some(detail),
                    cycle: Some(*cycle),
                    ..Sim::default()
                },
            )?;
            err.value(py).setattr("kind", instability_name(*kind))?;
            Ok(err)
        }
        Error::TimeStepTooLarge {
            dt,
            limit,
            ball,
            cycle,
        } => {
            let err = simulation_err(
                py,
                TimeStepError::type_object(py),
                msg,
                Sim {
                    cycle: Some(*cycle),
                    ..Sim::default()
                },
            )?;
            let v = err.value(py);
            v.setattr("limit", *limit)?;
            v.setattr("time_step", *dt)?;
            v.setattr("ball", *ball)?;
            Ok(err)
        }
        Error::Io { path, source } => {
            let path = path.display().to_string();
            // OSError(errno, strerror, filename) gives the familiar "[Errno 2] ...: 'path'".
            match os_errno(py, source)? {
                Some(n) => file_err(py, (n, source.to_string(), path.clone()), &path),
                None => file_err(py, msg, &path),
            }
        }
        Error::File { path, message: _ } => file_err(py, msg, &path.display().to_string()),
    }
}

/// The errno of an I/O error: the operating system's, else the usual one for its kind.
fn os_errno(py: Python<'_>, e: &std::io::Error) -> PyResult<Option<i32>> {
    if let Some(n) = e.raw_os_error() {
        return Ok(Some(n));
    }
    use std::io::ErrorKind as K;
    let name = match e.kind() {
        K::NotFound => "ENOENT",
        K::PermissionDenied => "EACCES",
        K::AlreadyExists => "EEXIST",
        K::IsADirectory => "EISDIR",
        K::NotADirectory => "ENOTDIR",
        _ => return Ok(None),
    };
    Ok(Some(py.import("errno")?.getattr(name)?.extract()?))
}

/// The exception instance of an `lea` error: both kinds are bad input, a `ConfigError` with dem-core's
/// attributes (`allowed` is the crate's `expected`).
fn build_lea(py: Python<'_>, e: &::lea::Error) -> PyResult<PyErr> {
    let msg = e.to_string();
    match e {
        ::lea::Error::InvalidInput {
            field,
            value,
            expected,
        } => config_err(py, msg, Some(field), Some(value), Some(expected), None),
        ::lea::Error::Parse {
            source_name,
            message: _,
        } => config_err(py, msg, None, None, None, Some(source_name)),
    }
}

/// Converts an `lea` (layered elastic analysis) error into its Python exception.
pub fn lea_to_pyerr(e: ::lea::Error) -> PyErr {
    Python::attach(|py| build_lea(py, &e).unwrap_or_else(|inner| inner))
}

/// The exception instance of a `geogrid` error: bad input is a `ConfigError` with dem-core's attributes, a test
/// that could not reach its target a `SimulationError` (with `test` and `detail` where the error has them),
/// the engine's own errors as dem-core's.
fn build_geogrid(py: Python<'_>, e: &::geogrid::Error) -> PyResult<PyErr> {
    use ::geogrid::Error as G;
    let msg = e.to_string();
    let run = || class_type(py, e.class());
    match e {
        G::InvalidParameter {
            field,
            value,
            allowed,
        } => config_err(py, msg, Some(field), Some(value), Some(allowed), None),
        G::Config {
            source_name,
            message: _,
        } => config_err(py, msg, None, None, None, Some(source_name)),
        G::NoAlphaRoot { detail } => config_err(py, msg, None, None, Some(detail), None),
        G::AlphaNotConverged { .. } => simulation_err(py, run()?, msg, Sim::default()),
        G::NotConverged { test, detail } | G::Stopped { test, detail } => simulation_err(
            py,
            run()?,
            msg.clone(),
            Sim {
                test: Some(test),
                detail: Some(detail),
                ..Sim::default()
            },
        ),
        G::Engine(inner) => build(py, inner),
    }
}

/// Converts a `geogrid` error into its Python exception.
pub fn geogrid_to_pyerr(e: ::geogrid::Error) -> PyErr {
    Python::attach(|py| build_geogrid(py, &e).unwrap_or_else(|inner| inner))
}

/// The exception instance of a `triaxial` error: bad input (a value out of range, a file or dict that does
/// not parse) is a `ConfigError` naming the field; a genesis step or test stage that did not reach its goal,
/// or a run stopped by its observer, a `SimulationError` with `test` (`"genesis"` or `"triaxial"`), `stage`
/// and `detail` (and `cycles`, `limit_field`, `limit` for one that did not converge, `limit_field` and
/// `limit` for a specimen that failed at `test.max_axial_strain`, `cycle` for one that was stopped);
/// the engine's and the grid's errors as dem-core's and geogrid's; a file that is not a pavegrid
/// specimen a `FileError`.
fn build_triaxial(py: Python<'_>, e: &::triaxial::Error) -> PyResult<PyErr> {
    use ::triaxial::Error as T;
    let msg = e.to_string();
    let test_of = |stage: &str| {
        if stage.starts_with("genesis") {
            "genesis"
        } else {
            "triaxial"
        }
    };
    let run = || class_type(py, e.class());
    match e {
        T::InvalidParameter {
            field,
            value,
            allowed,
        } => config_err(py, msg, Some(field), Some(value), Some(allowed), None),
        T::Config {
            source_name,
            message: _,
        } => config_err(py, msg, None, None, None, Some(source_name)),
        T::NotConverged {
            stage,
            cycles,
            limit_field,
            limit,
            detail,
        } => {
            let err = simulation_err(
                py,
                run()?,
                msg,
                Sim {
                    test: Some(test_of(stage)),
                    stage: Some(stage),
                    detail: Some(detail),
                    cycles: Some(*cycles),
                    limit_field: Some(limit_field),
                    ..Sim::default()
                },
            )?;
            err.value(py).setattr("limit", *limit)?;
            Ok(err)
        }
        T::SpecimenFailed { stage, limit, .. } => {
            let err = simulation_err(
                py,
                run()?,
                msg,
                Sim {
                    test: Some(test_of(stage)),
                    stage: Some(stage),
                    limit_field: Some("test.max_axial_strain"),
                    ..Sim::default()
                },
            )?;
            err.value(py).setattr("limit", *limit)?;
            Ok(err)
        }
        T::Stopped { stage, cycle } => simulation_err(
            py,
            run()?,
            msg.clone(),
            Sim {
                test: Some(test_of(stage)),
                stage: Some(stage),
                cycle: Some(*cycle),
                ..Sim::default()
            },
        ),
        T::Engine(inner) => build(py, inner),
        T::Grid(inner) => build_geogrid(py, inner),
        T::File { path, message: _ } => file_err(py, msg, &path.display().to_string()),
    }
}

/// Converts a `triaxial` error into its Python exception.
pub fn triaxial_to_pyerr(e: ::triaxial::Error) -> PyErr {
    Python::attach(|py| build_triaxial(py, &e).unwrap_or_else(|inner| inner))
}

/// Converts a dem-core error into its Python exception.
pub fn to_pyerr(e: Error) -> PyErr {
    Python::attach(|py| build(py, &e).unwrap_or_else(|inner| inner))
}

/// A `dem_core::Result` as a `PyResult`.
pub trait IntoPy<T> {
    /// Maps the error with [`to_pyerr`].
    fn py(self) -> PyResult<T>;
}

impl<T> IntoPy<T> for dem_core::Result<T> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_pyerr)
    }
}

/// The text of a panic payload.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// An [`InternalError`] for a caught panic.
pub fn internal_error(payload: &(dyn std::any::Any + Send)) -> PyErr {
    InternalError::new_err(format!(
        "internal error in pavegrid (a Rust panic: {}); the model may be inconsistent. Please report this.",
        panic_message(payload)
    ))
}

/// Runs `f` with the GIL held, turning a panic into an [`InternalError`]: a bug in pavegrid never
/// reaches Python as `PanicException` ([`held`] for a `PyResult`).
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    held(f)
}

/// Runs a dem-core call with the GIL held ([`held`]), mapping its error.
pub fn core<T>(f: impl FnOnce() -> dem_core::Result<T>) -> PyResult<T> {
    held(f)
}

/// A `ConfigError` for a bad argument (shape, type), built through [`Error::InvalidParameter`]
/// so it carries the same attributes as dem-core's own.
pub fn invalid(
    field: impl Into<String>,
    value: impl std::fmt::Display,
    allowed: impl Into<String>,
) -> PyErr {
    to_pyerr(Error::invalid(field, value, allowed))
}

/// A library error that has a Python exception (through the builders above, from its class in the one
/// error map).
pub trait ToPyErr {
    /// The Python exception of the error.
    fn to_pyerr(self) -> PyErr;
}

impl ToPyErr for PyErr {
    fn to_pyerr(self) -> PyErr {
        self
    }
}

impl ToPyErr for Error {
    fn to_pyerr(self) -> PyErr {
        to_pyerr(self)
    }
}

impl ToPyErr for ::lea::Error {
    fn to_pyerr(self) -> PyErr {
        lea_to_pyerr(self)
    }
}

impl ToPyErr for ::geogrid::Error {
    fn to_pyerr(self) -> PyErr {
        geogrid_to_pyerr(self)
    }
}

impl ToPyErr for ::triaxial::Error {
    fn to_pyerr(self) -> PyErr {
        triaxial_to_pyerr(self)
    }
}

/// Runs `f` with the GIL held (a short call that touches Python objects), with the panic and error
/// mapping of [`released`].
pub fn held<T, E: ToPyErr>(f: impl FnOnce() -> Result<T, E>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(e.to_pyerr()),
        Err(p) => Err(internal_error(p.as_ref())),
    }
}

/// Runs library work with the GIL released (it may use every core through rayon): a panic becomes an
/// [`InternalError`], the library's error its Python exception ([`ToPyErr`]).
pub fn released<T: Send, E: ToPyErr + Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, E> + Send,
) -> PyResult<T> {
    match py.detach(|| catch_unwind(AssertUnwindSafe(f))) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(e.to_pyerr()),
        Err(p) => Err(internal_error(p.as_ref())),
    }
}

/// Runs long library work with the GIL released, where `runs` says ([`crate::watch::watched`]: on a worker
/// while the calling thread checks for Ctrl-C and passes the progress `P` to `progress`, or on the calling
/// thread checking inside the work's reports): a panic becomes an
/// [`InternalError`]; an exception raised meanwhile on the calling thread (Ctrl-C's `KeyboardInterrupt`,
/// or the callback's own) stopped the work and wins over the work's own outcome (its "stopped" error).
/// The work's error comes back unmapped, for a caller that attaches more to the exception (genesis attaches
/// the model); [`released_watched`] maps it.
pub fn watched_outcome<P, T, E>(
    py: Python<'_>,
    runs: crate::watch::Runs,
    progress: Option<&Py<PyAny>>,
    first: Option<P>,
    work: impl FnOnce(&(dyn Fn(P) -> bool + Sync)) -> Result<T, E> + Send,
) -> PyResult<Result<T, E>>
where
    P: Clone + PartialEq + Send + for<'py> pyo3::call::PyCallArgs<'py>,
    T: Send,
    E: Send,
{
    let (joined, py_err) = py.detach(|| crate::watch::watched(runs, progress, first, work))?;
    let outcome = joined.map_err(|panic| internal_error(panic.as_ref()))?;
    match py_err {
        Some(e) => Err(e),
        None => Ok(outcome),
    }
}

/// [`watched_outcome`] with the work's error mapped to its Python exception.
pub fn released_watched<P, T, E>(
    py: Python<'_>,
    progress: Option<&Py<PyAny>>,
    first: Option<P>,
    work: impl FnOnce(&(dyn Fn(P) -> bool + Sync)) -> Result<T, E> + Send,
) -> PyResult<T>
where
    P: Clone + PartialEq + Send + for<'py> pyo3::call::PyCallArgs<'py>,
    T: Send,
    E: ToPyErr + Send,
{
    watched_outcome(py, crate::watch::Runs::OnWorker, progress, first, work)?
        .map_err(ToPyErr::to_pyerr)
}
