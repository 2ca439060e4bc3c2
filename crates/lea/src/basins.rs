//! The basin CSV reader: falling-weight-deflectometer basins, one station per row (sensor columns
//! `d<offset mm>_um`, an optional `load_kn`), for `pavegrid backcalc` and
//! [`crate::backcalc::backcalculate_stations`]. Beside the output writers ([`crate::output`]).

use crate::error::{Error, Result};
use crate::fwd::Basin;
use crate::units::{KN, MM};

/// One station of a basin CSV.
#[derive(Clone, Debug, PartialEq)]
pub struct Station {
    /// Station name (first column, or the `station` / `section` column).
    pub name: String,
    /// Plate load (N) if the file has a `load_kn` column.
    pub load: Option<f64>,
    /// The basin (SI).
    pub basin: Basin,
}

/// Reads a basin CSV: sensor columns are named `d<offset mm>_um` (e.g. `d0_um, d203_um, …`, as in
/// `tests/data/reference/table_2_2_th72_average_basins.csv`); an optional `load_kn` column gives each station's load;
/// the station name is the `station` or `section` column, else the first column. Other columns are ignored.
pub fn parse_basins_csv(text: &str, source_name: &str) -> Result<Vec<Station>> {
    let perr = |line: usize, msg: String| Error::Parse {
        source_name: source_name.into(),
        message: format!("line {line}: {msg}"),
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (hl, header) = lines.next().ok_or_else(|| {
        perr(
            1,
            "empty file: expected a header with d<mm>_um columns".into(),
        )
    })?;
    let cols: Vec<String> = header
        .split(',')
        .map(|c| c.trim().to_ascii_lowercase())
        .collect();
    let mut sensors: Vec<(usize, f64)> = Vec::new();
    for (i, c) in cols.iter().enumerate() {
        if let Some(mm) = c.strip_prefix('d').and_then(|r| r.strip_suffix("_um")) {
            let off: f64 = mm.parse().map_err(|_| {
                perr(
                    hl + 1,
                    format!("column `{c}`: offset `{mm}` is not a number"),
                )
            })?;
            sensors.push((i, off * MM));
        }
    }
    if sensors.is_empty() {
        return Err(perr(
            hl + 1,
            "no sensor columns: name them d<offset mm>_um, e.g. d0_um,d203_um,d305_um".into(),
        ));
    }
    let load_col = cols.iter().position(|c| c == "load_kn");
    let name_col = cols
        .iter()
        .position(|c| c == "station" || c == "section")
        .unwrap_or(0);
    let mut out = Vec::new();
    for (ln, line) in lines {
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != cols.len() {
            return Err(perr(
                ln + 1,
                format!("{} fields, the header has {}", f.len(), cols.len()),
            ));
        }
        let num = |i: usize| -> Result<f64> {
            f[i].parse::<f64>().map_err(|_| {
                perr(
                    ln + 1,
                    format!("column `{}`: `{}` is not a number", cols[i], f[i]),
                )
            })
        };
        let mut deflections = Vec::with_capacity(sensors.len());
        for &(i, _) in &sensors {
            let d = num(i)?;
            if !(d.is_finite() && d > 0.0) {
                return Err(perr(
                    ln + 1,
                    format!("column `{}` = {d}: a deflection must be > 0 µm", cols[i]),
                ));
            }
            deflections.push(d * 1e-6);
        }
        let load = match load_col {
            Some(i) => {
                let l = num(i)?;
                if !(l.is_finite() && l > 0.0) {
                    return Err(perr(ln + 1, format!("column `load_kn` = {l}: must be > 0")));
                }
                Some(l * KN)
            }
            None => None,
        };
        out.push(Station {
            name: f[name_col].to_string(),
            load,
            basin: Basin {
                offsets: sensors.iter().map(|s| s.1).collect(),
                deflections,
            },
        });
    }
    if out.is_empty() {
        return Err(perr(hl + 1, "no data rows after the header".into()));
    }
    Ok(out)
}
