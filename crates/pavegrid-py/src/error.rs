//! Turning Rust failures into Python exceptions: every [`dem_core::Error`] variant by an
//! exhaustive `match` (a new variant fails to compile here until it is mapped), and panics into
//! [`InternalError`] instead of pyo3's `PanicException`.

use crate::exceptions::{
    InternalError, SimulationError, TimeStepError, UnstableError, config_error_type,
    file_error_type,
};
use dem_core::{Error, Instability};
use pyo3::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The Python name of an instability kind (the `kind` attribute of `UnstableError`).
pub fn instability_name(kind: Instability) -> &'static str {
    match kind {
        Instability::NonFinite => "non_finite",
        Instability::ExcessiveOverlap => "excessive_overlap",
        Instability::KineticEnergyBlowUp => "kinetic_energy_blow_up",
    }
}

/// Builds the exception instance of `e`, with its structured attributes set.
fn build(py: Python<'_>, e: &Error) -> PyResult<PyErr> {
    let msg = e.to_string();
    let err = match e {
        Error::InvalidParameter {
            field,
            value,
            allowed,
        } => {
            let err = PyErr::from_type(config_error_type(py)?.clone(), msg);
            let v = err.value(py);
            v.setattr("field", field)?;
            v.setattr("value", value)?;
            v.setattr("allowed", allowed)?;
            err
        }
        Error::NotFound { kind, name, hint } => {
            let err = PyErr::from_type(config_error_type(py)?.clone(), msg);
            let v = err.value(py);
            v.setattr("field", *kind)?;
            v.setattr("value", name)?;
            let hint = hint.trim();
            v.setattr("allowed", if hint.is_empty() { None } else { Some(hint) })?;
            err
        }
        Error::Config {
            source_name,
            message: _,
        } => {
            let err = PyErr::from_type(config_error_type(py)?.clone(), msg);
            let v = err.value(py);
            v.setattr("field", py.None())?;
            v.setattr("value", py.None())?;
            v.setattr("allowed", py.None())?;
            v.setattr("source", source_name)?;
            err
        }
        Error::Unstable {
            kind,
            cycle,
            detail,
        } => {
            let err = UnstableError::new_err(msg);
            let v = err.value(py);
            v.setattr("kind", instability_name(*kind))?;
            v.setattr("cycle", *cycle)?;
            v.setattr("detail", detail)?;
            err
        }
        Error::TimeStepTooLarge {
            dt,
            limit,
            ball,
            cycle,
        } => {
            let err = TimeStepError::new_err(msg);
            let v = err.value(py);
            v.setattr("time_step", *dt)?;
            v.setattr("limit", *limit)?;
            v.setattr("ball", *ball)?;
            v.setattr("cycle", *cycle)?;
            err
        }
        Error::Io { path, source } => {
            let path = path.display().to_string();
            let errno = os_errno(py, source)?;
            let ty = file_error_type(py)?.clone();
            // OSError(errno, strerror, filename) gives the familiar "[Errno 2] ...: 'path'".
            let err = match errno {
                Some(n) => PyErr::from_type(ty, (n, source.to_string(), path.clone())),
                None => PyErr::from_type(ty, msg),
            };
            err.value(py).setattr("path", path)?;
            err
        }
        Error::File { path, message: _ } => {
            let err = PyErr::from_type(file_error_type(py)?.clone(), msg);
            err.value(py).setattr("path", path.display().to_string())?;
            err
        }
    };
    Ok(err)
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

/// The exception instance of an `lea` error: both kinds are bad input, a `ConfigError` with the same
/// attributes as dem-core's (`allowed` is the crate's `expected`).
fn build_lea(py: Python<'_>, e: &::lea::Error) -> PyResult<PyErr> {
    let err = PyErr::from_type(config_error_type(py)?.clone(), e.to_string());
    let v = err.value(py);
    match e {
        ::lea::Error::InvalidInput {
            field,
            value,
            expected,
        } => {
            v.setattr("field", field)?;
            v.setattr("value", value)?;
            v.setattr("allowed", expected)?;
        }
        ::lea::Error::Parse {
            source_name,
            message: _,
        } => {
            v.setattr("field", py.None())?;
            v.setattr("value", py.None())?;
            v.setattr("allowed", py.None())?;
            v.setattr("source", source_name)?;
        }
    }
    Ok(err)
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
    let config =
        |field: Option<&str>, value: Option<&str>, allowed: Option<&str>| -> PyResult<PyErr> {
            let err = PyErr::from_type(config_error_type(py)?.clone(), msg.clone());
            let v = err.value(py);
            v.setattr("field", field)?;
            v.setattr("value", value)?;
            v.setattr("allowed", allowed)?;
            Ok(err)
        };
    let simulation = |test: Option<&str>, detail: &str| -> PyResult<PyErr> {
        let err = SimulationError::new_err(msg.clone());
        let v = err.value(py);
        v.setattr("test", test)?;
        v.setattr("detail", detail)?;
        Ok(err)
    };
    match e {
        G::InvalidParameter {
            field,
            value,
            allowed,
        } => config(Some(field), Some(value), Some(allowed)),
        G::Config {
            source_name,
            message: _,
        } => {
            let err = config(None, None, None)?;
            err.value(py).setattr("source", source_name)?;
            Ok(err)
        }
        G::NoAlphaRoot { detail } => config(None, None, Some(detail)),
        G::AlphaNotConverged { .. } => simulation(None, &msg),
        G::NotConverged { test, detail } | G::Stopped { test, detail } => {
            simulation(Some(test), detail)
        }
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
/// and `detail` (and `cycles`, `limit_field`, `limit` for one that did not converge, `cycle` for one that
/// was stopped); the engine's and the grid's errors as dem-core's and geogrid's; a file that is not a
/// pavegrid specimen a `FileError`.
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
    match e {
        T::InvalidParameter {
            field,
            value,
            allowed,
        } => {
            let err = PyErr::from_type(config_error_type(py)?.clone(), msg);
            let v = err.value(py);
            v.setattr("field", field)?;
            v.setattr("value", value)?;
            v.setattr("allowed", allowed)?;
            Ok(err)
        }
        T::Config {
            source_name,
            message: _,
        } => {
            let err = PyErr::from_type(config_error_type(py)?.clone(), msg);
            let v = err.value(py);
            v.setattr("field", py.None())?;
            v.setattr("value", py.None())?;
            v.setattr("allowed", py.None())?;
            v.setattr("source", source_name)?;
            Ok(err)
        }
        T::NotConverged {
            stage,
            cycles,
            limit_field,
            limit,
            detail,
        } => {
            let err = SimulationError::new_err(msg);
            let v = err.value(py);
            v.setattr("test", test_of(stage))?;
            v.setattr("stage", stage)?;
            v.setattr("detail", detail)?;
            v.setattr("cycles", *cycles)?;
            v.setattr("limit_field", limit_field)?;
            v.setattr("limit", *limit)?;
            Ok(err)
        }
        T::Stopped { stage, cycle } => {
            let err = SimulationError::new_err(msg.clone());
            let v = err.value(py);
            v.setattr("test", test_of(stage))?;
            v.setattr("stage", stage)?;
            v.setattr("detail", msg)?;
            v.setattr("cycle", *cycle)?;
            Ok(err)
        }
        T::Engine(inner) => build(py, inner),
        T::Grid(inner) => build_geogrid(py, inner),
        T::File { path, message: _ } => {
            let err = PyErr::from_type(file_error_type(py)?.clone(), msg);
            err.value(py).setattr("path", path.display().to_string())?;
            Ok(err)
        }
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

/// Runs `f`, turning a panic into an [`InternalError`]: a bug in pavegrid never reaches Python
/// as `PanicException`.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| Err(internal_error(p.as_ref())))
}

/// Runs a dem-core call under [`guard`], mapping its error.
pub fn core<T>(f: impl FnOnce() -> dem_core::Result<T>) -> PyResult<T> {
    guard(|| f().py())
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
