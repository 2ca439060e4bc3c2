//! The error type of triaxial.
//!
//! Every input is validated at the boundary: an [`Error::InvalidParameter`] names the field as a
//! key path of the specimen file (`packing.material_pressure`, `test.cycles[2].axial_strain`),
//! the value with its unit and the allowed range. A genesis step or a test stage that does not
//! reach its goal within its cycle limit is [`Error::NotConverged`]; the model is kept at the
//! state it reached, so the caller can save or inspect it.

/// Result alias of triaxial.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Errors of triaxial.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter is out of its allowed range. What to do: fix the named field.
    #[error("{field} = {value}: {allowed}")]
    InvalidParameter {
        /// Key path of the field (e.g. `packing.cloud_porosity`).
        field: String,
        /// The offending value, as text, with its unit.
        value: String,
        /// The allowed range or rule.
        allowed: String,
    },
    /// A configuration text could not be parsed (syntax, unknown key, wrong type).
    #[error("{source_name}: {message}")]
    Config {
        /// Where the configuration came from (a file name, or `<string>`).
        source_name: String,
        /// The parser's message (it names the key).
        message: String,
    },
    /// A genesis step or test stage did not reach its goal within its cycle limit. What to do:
    /// raise the named limit or loosen the named tolerance; the model holds the state reached.
    #[error("{stage}: not reached after {cycles} cycles ({limit_field} = {limit}): {detail}")]
    NotConverged {
        /// Which stage (e.g. `genesis step 4 (servo to P_m, grid fixed)`).
        stage: String,
        /// Cycles run in the stage.
        cycles: u64,
        /// The limit's key path (e.g. `packing.max_cycles`).
        limit_field: String,
        /// The limit's value.
        limit: u64,
        /// What was reached (wall pressures, equilibrium ratio, strain).
        detail: String,
    },
    /// A loading leg reached `test.max_axial_strain` before its target: the specimen cannot
    /// carry the load asked of it (a failure, not a limit to raise). The model holds the state
    /// reached.
    #[error(
        "{stage}: the specimen failed: axial strain {axial_strain:.4e} reached test.max_axial_strain = {limit} at deviator stress {deviator:.4e} Pa, short of the target {target:.4e}"
    )]
    SpecimenFailed {
        /// Which stage (e.g. `test cycle 1 loading`).
        stage: String,
        /// The axial strain reached.
        axial_strain: f64,
        /// The limit (`test.max_axial_strain`).
        limit: f64,
        /// The deviator stress when the limit was reached (Pa).
        deviator: f64,
        /// The leg's target: the deviator stress (Pa) of a stress-controlled cycle, the axial
        /// strain of a strain-controlled one.
        target: f64,
    },
    /// The run was stopped by its observer (Ctrl-C in the CLI or Python); the model holds the
    /// state reached.
    #[error("stopped by the caller during {stage} at cycle {cycle}")]
    Stopped {
        /// Which stage was running.
        stage: String,
        /// The model's cycle count when it stopped.
        cycle: u64,
    },
    /// The DEM engine refused an operation, a run went unstable, or a file could not be read or
    /// written (dem-core's message names the field, ball, contact or path).
    #[error("dem-core: {0}")]
    Engine(#[from] dem_core::Error),
    /// The geogrid crate refused the grid set (its message names the field).
    #[error("geogrid: {0}")]
    Grid(#[from] geogrid::Error),
    /// A file could not be written or read.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong.
        message: String,
    },
}

impl Error {
    /// An [`Error::InvalidParameter`].
    pub fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Error::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// True for errors of the input (a bad value, a file that does not parse): the CLI's exit
    /// code 2 and Python's `ConfigError`.
    pub fn is_config(&self) -> bool {
        match self {
            Error::InvalidParameter { .. } | Error::Config { .. } => true,
            Error::Engine(e) => e.is_config(),
            Error::Grid(g) => matches!(
                g,
                geogrid::Error::InvalidParameter { .. } | geogrid::Error::Config { .. }
            ),
            _ => false,
        }
    }
}

/// Checks `lo < v < hi` style ranges with a message naming the field.
pub(crate) fn check_positive(field: &str, v: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("{v}{unit}"),
            "must be finite and > 0",
        ))
    }
}

pub(crate) fn check_non_negative(field: &str, v: f64, unit: &str) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            format!("{v}{unit}"),
            "must be finite and >= 0",
        ))
    }
}

/// `lo <= v <= hi` (closed) or with open ends as flagged.
pub(crate) fn check_in(
    field: &str,
    v: f64,
    lo: f64,
    hi: f64,
    open_lo: bool,
    open_hi: bool,
) -> Result<()> {
    let ok_lo = if open_lo { v > lo } else { v >= lo };
    let ok_hi = if open_hi { v < hi } else { v <= hi };
    if v.is_finite() && ok_lo && ok_hi {
        Ok(())
    } else {
        Err(Error::invalid(
            field,
            v,
            format!(
                "must lie in {}{lo}, {hi}{}",
                if open_lo { "(" } else { "[" },
                if open_hi { ")" } else { "]" }
            ),
        ))
    }
}
