//! Shared helpers of the cross-crate validation suite (`tests/`) and the benches (`benches/`).
//!
//! The root package `pavegrid-suite` exists only to own these two folders; it is never published.

use dem_core::validation::Check;

/// Relative difference |a/b − 1|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Asserts that every check passes, printing the whole table when one does not.
pub fn assert_checks(checks: &[Check]) {
    let table: Vec<String> = checks
        .iter()
        .map(|c| {
            format!(
                "{:>4} {} | {} [{}]: published {:e}, computed {:e}, error {:.2e} (tol {:e}) — {}",
                if c.passes() { "ok" } else { "FAIL" },
                c.problem,
                c.quantity,
                c.unit,
                c.published,
                c.computed,
                c.error(),
                c.tolerance,
                c.source
            )
        })
        .collect();
    assert!(checks.iter().all(|c| c.passes()), "\n{}", table.join("\n"));
}
