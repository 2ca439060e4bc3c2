//! Choosing a study's gain factor for a design: the gain row of one condition and cycle
//! (`pavegrid design --gain-from`, `pavegrid.study.gain_for`), and one per season where the study
//! varies a condition with the season (suction, say).
//!
//! A condition is written `key=value`, one per axis of the condition (the axes other than the
//! grid, porosity and replicate axes); the value is matched as [`value_text`] prints it (`none`,
//! `ss20_c5q 2×2`, `0.001`) or, for numbers, by value (`1e3` matches `1000.0`). Keys left out
//! match any value, so a study with one condition needs none.

use std::collections::BTreeMap;

use serde_json::Value;

use crate::error::{Error, Result};
use crate::study::gain::GainRow;

/// An axis value as conditions and tables show it: a string bare, a grid table as its preset
/// (with its cross elements), anything else as JSON.
pub fn value_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Object(m) if m.contains_key("preset") => {
            let name = m["preset"].as_str().unwrap_or("").to_string();
            match m.get("cross_elements").and_then(Value::as_array) {
                Some(a) if a.len() == 2 => format!("{name} {}×{}", a[0], a[1]),
                _ => name,
            }
        }
        other => other.to_string(),
    }
}

/// A condition as `key=value` items joined by `sep`, or `empty` for the condition of all cases.
pub fn condition_text(c: &BTreeMap<String, Value>, sep: &str, empty: &str) -> String {
    if c.is_empty() {
        return empty.to_string();
    }
    c.iter()
        .map(|(k, v)| format!("{k}={}", value_text(v)))
        .collect::<Vec<_>>()
        .join(sep)
}

/// A gain row in one line: `suction=1000.0 gap=0.001, cycle 4: gain 1.234 (1.100 – 1.400)`.
pub fn row_text(g: &GainRow) -> String {
    let cond = condition_text(&g.condition, " ", "all cases");
    format!(
        "{cond}, cycle {}: gain {:.3} ({:.3} – {:.3})",
        g.cycle, g.gain, g.interval[0], g.interval[1]
    )
}

/// `key=value` items (several may share one string, separated by commas) as pairs; `field`
/// names the option or argument in the error.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `field` for an item without `=` or with an empty key.
pub fn parse_conditions<S: AsRef<str>>(items: &[S], field: &str) -> Result<Vec<(String, String)>> {
    let mut out = Vec::new();
    for item in items {
        for part in item.as_ref().split(',').filter(|p| !p.trim().is_empty()) {
            match part.split_once('=') {
                Some((k, v)) if !k.trim().is_empty() => {
                    out.push((k.trim().to_string(), v.trim().to_string()));
                }
                _ => {
                    return Err(Error::invalid(
                        field,
                        format!("{part:?}"),
                        "write each condition as key=value (an axis of the study and its value)",
                    ));
                }
            }
        }
    }
    Ok(out)
}

fn matches(row: &GainRow, wanted: &[(String, String)]) -> bool {
    wanted.iter().all(|(k, v)| {
        row.condition.get(k).is_some_and(|x| {
            value_text(x) == *v
                || x.as_f64()
                    .zip(v.parse::<f64>().ok())
                    .is_some_and(|(a, b)| a == b)
        })
    })
}

/// The one row of `rows` at `cycle` (default: the last cycle of the rows) whose condition matches
/// every pair of `wanted`; `field` names the option in the error.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `field`: no rows at all, no row or several rows matching
/// (the message lists them, so the caller can choose), or a cycle the rows do not have.
pub fn select_gain<'a>(
    rows: &'a [GainRow],
    wanted: &[(String, String)],
    cycle: Option<usize>,
    field: &str,
) -> Result<&'a GainRow> {
    let shown = || {
        wanted
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    if rows.is_empty() {
        return Err(Error::invalid(
            field,
            shown(),
            "the study has no gain factor yet (no condition with finished cases both with and without a grid)",
        ));
    }
    let last = rows.iter().map(|r| r.cycle).max().unwrap_or(1);
    let cycle = cycle.unwrap_or(last);
    if !rows.iter().any(|r| r.cycle == cycle) {
        return Err(Error::invalid(
            field,
            format!("cycle {cycle}"),
            format!("the study's gain rows have cycles 1 to {last}"),
        ));
    }
    let chosen: Vec<&GainRow> = rows
        .iter()
        .filter(|r| r.cycle == cycle && matches(r, wanted))
        .collect();
    let list =
        |rs: &mut dyn Iterator<Item = &GainRow>| rs.map(row_text).collect::<Vec<_>>().join("\n  ");
    match chosen.as_slice() {
        [one] => Ok(one),
        [] => Err(Error::invalid(
            field,
            shown(),
            format!(
                "no gain row at cycle {cycle} matches; the rows are:\n  {}",
                list(&mut rows.iter().filter(|r| r.cycle == cycle))
            ),
        )),
        many => Err(Error::invalid(
            field,
            shown(),
            format!(
                "{} gain rows match at cycle {cycle}; choose one with key=value:\n  {}",
                many.len(),
                list(&mut many.iter().copied())
            ),
        )),
    }
}

/// One gain row per season: `per_season` holds `(season, conditions)` (`season:key=value,...`
/// items parsed by [`parse_season_conditions`]); every season takes `default` (the conditions for
/// all seasons) with its own keys replacing the default's. Returns the rows in the order of
/// `seasons`.
///
/// # Errors
/// As [`select_gain`], the field naming the season; a season in `per_season` that is not one of
/// `seasons` (the names are listed).
pub fn select_season_gains<'a>(
    rows: &'a [GainRow],
    seasons: &[String],
    default: &[(String, String)],
    per_season: &[(String, Vec<(String, String)>)],
    cycle: Option<usize>,
    field: &str,
) -> Result<Vec<&'a GainRow>> {
    for (s, _) in per_season {
        if !seasons.contains(s) {
            return Err(Error::invalid(
                field,
                s,
                format!("a season of the design: {}", seasons.join(", ")),
            ));
        }
    }
    seasons
        .iter()
        .map(|s| {
            let own: Vec<(String, String)> = per_season
                .iter()
                .filter(|(name, _)| name == s)
                .flat_map(|(_, c)| c.iter().cloned())
                .collect();
            // The season's own keys replace the default's.
            let mut wanted: Vec<(String, String)> = default
                .iter()
                .filter(|(k, _)| !own.iter().any(|(o, _)| o == k))
                .cloned()
                .collect();
            wanted.extend(own);
            select_gain(rows, &wanted, cycle, &format!("{field} (season {s:?})"))
        })
        .collect()
}

/// A condition: `key=value` pairs.
pub type Condition = Vec<(String, String)>;

/// `season:key=value[,key=value]` items as `(season, conditions)`.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `field` for an item without `season:` or with a malformed
/// condition.
pub fn parse_season_conditions<S: AsRef<str>>(
    items: &[S],
    field: &str,
) -> Result<Vec<(String, Condition)>> {
    items
        .iter()
        .map(|item| {
            let item = item.as_ref();
            match item.split_once(':') {
                Some((season, conds)) if !season.trim().is_empty() => Ok((
                    season.trim().to_string(),
                    parse_conditions(&[conds], field)?,
                )),
                _ => Err(Error::invalid(
                    field,
                    format!("{item:?}"),
                    "write it as SEASON:key=value[,key=value] (a season of the design, then its condition)",
                )),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::gain::Curve;

    fn row(suction: f64, cycle: usize, gain: f64) -> GainRow {
        let mut condition = BTreeMap::new();
        condition.insert("suction".to_string(), serde_json::json!(suction));
        condition.insert("gap".to_string(), serde_json::json!(0.001));
        GainRow {
            condition,
            cycle,
            target: 5e-4,
            porosity: 0.4,
            matched: true,
            common_range: [0.39, 0.41],
            mr_grid: gain * 1e8,
            mr_no_grid: 1e8,
            gain,
            gain_over_range: [gain, gain],
            interval: [gain - 0.1, gain + 0.1],
            bounded: true,
            nonpositive_resamples: 0,
            confidence: 0.95,
            resamples: 10,
            excluded: 0,
            grid: Curve::default(),
            no_grid: Curve::default(),
        }
    }

    #[test]
    fn a_condition_and_a_cycle_pick_one_row() {
        let rows = vec![
            row(1e3, 1, 1.1),
            row(1e3, 2, 1.2),
            row(3e4, 1, 1.3),
            row(3e4, 2, 1.4),
        ];
        let w = parse_conditions(&["suction=1e3"], "--condition").unwrap();
        assert_eq!(select_gain(&rows, &w, None, "c").unwrap().gain, 1.2);
        assert_eq!(select_gain(&rows, &w, Some(1), "c").unwrap().gain, 1.1);
        let w = parse_conditions(&["suction=30000.0,gap=0.001"], "c").unwrap();
        assert_eq!(select_gain(&rows, &w, None, "c").unwrap().gain, 1.4);
        let e = select_gain(&rows, &[], None, "--condition")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--condition") && e.contains("2 gain rows match"),
            "{e}"
        );
        let w = parse_conditions(&["suction=5"], "c").unwrap();
        let e = select_gain(&rows, &w, None, "c").unwrap_err().to_string();
        assert!(
            e.contains("no gain row") && e.contains("suction=1000.0"),
            "{e}"
        );
        let e = select_gain(&rows, &[], Some(7), "c")
            .unwrap_err()
            .to_string();
        assert!(e.contains("cycles 1 to 2"), "{e}");
        assert!(select_gain(&[], &[], None, "c").is_err());
        let e = parse_conditions(&["suction"], "--condition")
            .unwrap_err()
            .to_string();
        assert!(e.contains("--condition") && e.contains("key=value"), "{e}");
    }

    #[test]
    fn each_season_takes_its_own_condition_or_the_default() {
        let rows = vec![row(1e3, 1, 1.1), row(3e4, 1, 1.3)];
        let seasons: Vec<String> = ["spring", "summer", "fall"].map(String::from).to_vec();
        let per =
            parse_season_conditions(&["spring:suction=1e3", "summer:suction=3e4"], "s").unwrap();
        let default = parse_conditions(&["suction=3e4"], "c").unwrap();
        // Without a default, fall has no condition and both rows match.
        let e = select_season_gains(&rows, &seasons, &[], &per, None, "s")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("season \"fall\"") && e.contains("2 gain rows"),
            "{e}"
        );
        // A season's own key replaces the default's.
        let got = select_season_gains(&rows, &seasons, &default, &per, None, "s").unwrap();
        assert_eq!(
            got.iter().map(|r| r.gain).collect::<Vec<_>>(),
            [1.1, 1.3, 1.3]
        );
        let only = select_season_gains(&rows, &seasons, &default, &[], None, "s").unwrap();
        assert!(only.iter().all(|r| r.gain == 1.3));
        let e = select_season_gains(
            &rows,
            &seasons,
            &[],
            &parse_season_conditions(&["winter:suction=1e3"], "s").unwrap(),
            None,
            "--season-condition",
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("winter") && e.contains("spring, summer, fall"),
            "{e}"
        );
        let e = parse_season_conditions(&["suction=1e3"], "--season-condition")
            .unwrap_err()
            .to_string();
        assert!(e.contains("SEASON:key=value"), "{e}");
    }
}
