//! # pavegrid-py
//!
//! The Python extension module `pavegrid._core`, built by maturin from `py/pyproject.toml` into
//! the `pavegrid` wheel. Thin by design: it converts numpy arrays and keyword arguments into
//! dem-core's types (through the same serde structs the TOML configs use), validates shapes,
//! releases the GIL around long calls and maps every error to a typed exception
//! ([`exceptions`]). No physics lives here.
//!
//! The Python-facing API is documented in `py/pavegrid/_core.pyi`; behaviour is tested from
//! `py/tests` against the installed wheel.

mod clump;
mod convert;
mod error;
mod exceptions;
mod geogrid;
mod lea;
mod model;
mod study;
mod triaxial;
mod watch;

use pyo3::prelude::*;

/// Runs the ``pavegrid`` command line with ``argv`` (``argv[0]`` is the program name) and
/// returns its exit status. The GIL is released while it runs.
#[pyfunction]
fn cli_main(py: Python<'_>, argv: Vec<String>) -> PyResult<i32> {
    error::released(py, || Ok::<_, PyErr>(pavegrid_cli::run(argv)))
}

/// Test hook: panics with ``message`` inside the same guard every wrapper uses, so the tests can
/// check that a Rust panic reaches Python as ``InternalError`` (never ``PanicException``).
#[pyfunction]
fn _panic_for_tests(message: &str) -> PyResult<()> {
    error::guard(|| panic!("{message}"))
}

/// The native module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    exceptions::register(m)?;
    m.add_class::<model::PyModel>()?;
    m.add_function(wrap_pyfunction!(cli_main, m)?)?;
    clump::register(m)?;
    lea::register(m)?;
    geogrid::register(m)?;
    triaxial::register(m)?;
    study::register(m)?;
    // Private: set as an attribute so it stays out of `__all__`.
    m.setattr("_panic_for_tests", wrap_pyfunction!(_panic_for_tests, m)?)?;
    Ok(())
}
