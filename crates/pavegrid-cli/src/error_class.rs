//! One error map: the class of every library error (bad input, a run that could not go on, a file), from
//! which both the CLI's exit code ([`ErrorClass::exit_code`]) and the Python exception class (`pavegrid-py`'s
//! `error.rs`: `ConfigError`, `SimulationError`, `FileError`) are derived.
//!
//! Why here and not in the libraries: DESIGN.md's dependency order has no library crate that every other
//! one sees (`lea` stands alone, beside `dem-core` ← `geogrid` ← `triaxial`), so one enum shared by the four
//! library errors would need a new crate under all of them; `pavegrid-cli` is the first crate that sees all
//! four, and `pavegrid-py` already depends on it (for `cli_main`). The matches are exhaustive: a new variant
//! in any library error fails to compile here until it is classified, once, for both edges.

/// What kind of failure an error is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorClass {
    /// Bad input: a value out of range, an unknown name or key, a file or dict that does not parse. The
    /// message names the field. CLI exit code 2; Python `ConfigError` (also a `ValueError`).
    Input,
    /// A run that could not go on: it went unstable, a test did not reach its target, or it was stopped.
    /// CLI exit code 3 (130 when the stop was Ctrl-C); Python `SimulationError` (or its subclasses
    /// `UnstableError`, `TimeStepError`).
    Run,
    /// A file could not be read or written, or is not a pavegrid file. CLI exit code 4; Python
    /// `FileError` (also an `OSError`).
    File,
}

impl ErrorClass {
    /// The CLI's exit code of this class (the table in the crate doc: 2 input, 3 run, 4 file).
    pub fn exit_code(self) -> i32 {
        match self {
            ErrorClass::Input => 2,
            ErrorClass::Run => 3,
            ErrorClass::File => 4,
        }
    }
}

/// A library error's place in the one error map.
pub trait Classify: std::fmt::Display {
    /// The class of the error.
    fn class(&self) -> ErrorClass;
    /// Whether the message already starts with the name of the file or text it came from (a parse error),
    /// so that the CLI does not prefix it again.
    fn names_its_source(&self) -> bool;
}

impl Classify for dem_core::Error {
    fn class(&self) -> ErrorClass {
        use dem_core::Error as E;
        match self {
            E::InvalidParameter { .. } | E::NotFound { .. } | E::Config { .. } => ErrorClass::Input,
            E::Unstable { .. } | E::TimeStepTooLarge { .. } => ErrorClass::Run,
            E::Io { .. } | E::File { .. } => ErrorClass::File,
        }
    }
    fn names_its_source(&self) -> bool {
        matches!(
            self,
            dem_core::Error::Config { .. }
                | dem_core::Error::Io { .. }
                | dem_core::Error::File { .. }
        )
    }
}

impl Classify for lea::Error {
    fn class(&self) -> ErrorClass {
        match self {
            lea::Error::InvalidInput { .. } | lea::Error::Parse { .. } => ErrorClass::Input,
        }
    }
    fn names_its_source(&self) -> bool {
        matches!(self, lea::Error::Parse { .. })
    }
}

impl Classify for geogrid::Error {
    fn class(&self) -> ErrorClass {
        use geogrid::Error as E;
        match self {
            E::InvalidParameter { .. } | E::Config { .. } | E::NoAlphaRoot { .. } => {
                ErrorClass::Input
            }
            // A test that could not reach its target, or was stopped: the run could not go on.
            E::AlphaNotConverged { .. } | E::NotConverged { .. } | E::Stopped { .. } => {
                ErrorClass::Run
            }
            E::Engine(e) => e.class(),
        }
    }
    fn names_its_source(&self) -> bool {
        match self {
            geogrid::Error::Config { .. } => true,
            geogrid::Error::Engine(e) => e.names_its_source(),
            _ => false,
        }
    }
}

impl Classify for triaxial::Error {
    fn class(&self) -> ErrorClass {
        use triaxial::Error as E;
        match self {
            E::InvalidParameter { .. } | E::Config { .. } => ErrorClass::Input,
            E::NotConverged { .. } | E::SpecimenFailed { .. } | E::Stopped { .. } => {
                ErrorClass::Run
            }
            E::Engine(e) => e.class(),
            E::Grid(g) => g.class(),
            E::File { .. } => ErrorClass::File,
        }
    }
    fn names_its_source(&self) -> bool {
        match self {
            triaxial::Error::Config { .. } | triaxial::Error::File { .. } => true,
            triaxial::Error::Engine(e) => e.names_its_source(),
            triaxial::Error::Grid(g) => g.names_its_source(),
            _ => false,
        }
    }
}

/// Why a subcommand failed: a library error with where it came from (a file, a station, an option) when
/// its message does not say it. The one command-error type of the subcommands (`lea_cmd`, `geogrid_cmd`,
/// `triaxial_cmd` and the study commands).
#[derive(Debug)]
pub struct CmdError<E> {
    /// "structure.toml", "basins.csv, station Q", … (`None`: nothing to add).
    pub context: Option<String>,
    /// The library's error, or dem-core's for a file the command itself read or wrote.
    pub error: Failure<E>,
}

/// The error inside a [`CmdError`].
#[derive(Debug)]
pub enum Failure<E> {
    /// The library's own error.
    Lib(E),
    /// A file the command read or wrote itself (dem-core's `Io` / `File`).
    Core(dem_core::Error),
}

impl<E: Classify> CmdError<E> {
    /// A library error from `context`.
    pub fn at(context: impl Into<String>, error: E) -> Self {
        Self {
            context: Some(context.into()),
            error: Failure::Lib(error),
        }
    }
    /// The class of the error (its exit code is `class().exit_code()`).
    pub fn class(&self) -> ErrorClass {
        match &self.error {
            Failure::Lib(e) => e.class(),
            Failure::Core(e) => e.class(),
        }
    }
    /// The CLI's exit code.
    pub fn exit_code(&self) -> i32 {
        self.class().exit_code()
    }
}

impl<E: Classify> std::fmt::Display for CmdError<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (class, names_source, text) = match &self.error {
            Failure::Lib(e) => (e.class(), e.names_its_source(), e.to_string()),
            Failure::Core(e) => (e.class(), e.names_its_source(), e.to_string()),
        };
        match &self.context {
            // Bad input that does not name its source gets the context first.
            Some(c) if class == ErrorClass::Input && !names_source => write!(f, "{c}: {text}"),
            _ => write!(f, "{text}"),
        }
    }
}

impl<E> CmdError<E> {
    fn plain(error: Failure<E>) -> Self {
        Self {
            context: None,
            error,
        }
    }
}

// `?` on a library result in a subcommand; dem-core's error (a file the command read or wrote itself) is
// `Core` beside `lea` and `geogrid`, and stays `triaxial::Error::Engine` (its message, "dem-core: …") beside
// `triaxial`.
impl From<lea::Error> for CmdError<lea::Error> {
    fn from(e: lea::Error) -> Self {
        Self::plain(Failure::Lib(e))
    }
}
impl From<dem_core::Error> for CmdError<lea::Error> {
    fn from(e: dem_core::Error) -> Self {
        Self::plain(Failure::Core(e))
    }
}
impl From<geogrid::Error> for CmdError<geogrid::Error> {
    fn from(e: geogrid::Error) -> Self {
        Self::plain(Failure::Lib(e))
    }
}
impl From<dem_core::Error> for CmdError<geogrid::Error> {
    fn from(e: dem_core::Error) -> Self {
        Self::plain(Failure::Core(e))
    }
}
impl From<triaxial::Error> for CmdError<triaxial::Error> {
    fn from(e: triaxial::Error) -> Self {
        Self::plain(Failure::Lib(e))
    }
}
impl From<dem_core::Error> for CmdError<triaxial::Error> {
    fn from(e: dem_core::Error) -> Self {
        Self::plain(Failure::Lib(triaxial::Error::Engine(e)))
    }
}

/// Prints the error of a subcommand and returns its exit code (0 on success).
pub(crate) fn finish<E: Classify>(res: Result<i32, CmdError<E>>) -> i32 {
    match res {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            e.exit_code()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes_give_the_documented_exit_codes() {
        let bad = lea::Error::InvalidInput {
            field: "layers[1].poisson".into(),
            value: "0.5".into(),
            expected: "must lie in (-1, 0.5)".into(),
        };
        assert_eq!(bad.class().exit_code(), 2);
        let unstable = dem_core::Error::Unstable {
            kind: dem_core::Instability::NonFinite,
            cycle: 3,
            detail: "ball 1".into(),
        };
        assert_eq!(unstable.class().exit_code(), 3);
        let file = triaxial::Error::Engine(dem_core::Error::File {
            path: "x.h5".into(),
            message: "not a pavegrid file".into(),
        });
        assert_eq!(file.class().exit_code(), 4);
        let grid = triaxial::Error::Grid(geogrid::Error::Engine(unstable));
        assert_eq!(grid.class(), ErrorClass::Run);
    }

    #[test]
    fn context_prefixes_only_input_that_does_not_name_its_source() {
        let e = CmdError::at(
            "design.toml",
            lea::Error::InvalidInput {
                field: "gain_factor".into(),
                value: "0".into(),
                expected: "must be finite and > 0".into(),
            },
        );
        assert_eq!(
            e.to_string(),
            "design.toml: gain_factor = 0: must be finite and > 0"
        );
        let p = CmdError::at(
            "design.toml",
            lea::Error::Parse {
                source_name: "design.toml".into(),
                message: "TOML parse error".into(),
            },
        );
        assert_eq!(p.to_string(), "design.toml: TOML parse error");
    }
}
