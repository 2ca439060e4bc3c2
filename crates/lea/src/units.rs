//! The edge units of lea's files and tables, in one place: a value in the named unit times the
//! constant is SI (`thickness_mm * MM` is metres).

/// One millimetre (m).
pub const MM: f64 = 1e-3;
/// One inch (m).
pub const INCH: f64 = 0.0254;
/// One megapascal (Pa).
pub const MPA: f64 = 1e6;
/// One kilopascal (Pa).
pub const KPA: f64 = 1e3;
/// One kilonewton (N).
pub const KN: f64 = 1e3;
