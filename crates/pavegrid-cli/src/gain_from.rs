//! `pavegrid design --gain-from STUDY`: the gain factor (and its interval) of a study folder's
//! gain rows, chosen by condition and cycle (`triaxial::study::select_gain`), for all seasons or
//! one per season (`--season-condition SEASON:key=value`).

use std::path::Path;

use lea::damage::{Design, GainComparison};
use triaxial::study::{
    GainRow, StudyDir, gain_factors, parse_conditions, parse_season_conditions, row_text,
    select_gain, select_season_gains,
};

/// The chosen gain: one for every season, or one per season of the design.
pub(crate) enum StudyGain {
    /// The same gain in every season (times each season's own gain factor).
    Uniform {
        /// The gain factor.
        gain: f64,
        /// Its bootstrap interval.
        interval: [f64; 2],
    },
    /// One gain per season, in the design's season order (each times the season's own factor).
    PerSeason {
        /// The seasons' names.
        seasons: Vec<String>,
        /// Their gains.
        gains: Vec<f64>,
        /// Their intervals.
        intervals: Vec<[f64; 2]>,
    },
}

/// Where the gain came from, for the output: one line per chosen row.
pub(crate) struct StudyChoice {
    /// The gain(s).
    pub gain: StudyGain,
    /// What was chosen (study, condition, cycle, n*), one line per season or one in all.
    pub what: Vec<String>,
}

fn describe(dir: &StudyDir, folder: &Path, g: &GainRow) -> String {
    let warning = g
        .unbounded_reason()
        .map(|why| format!(" (its interval is unbounded: {why}, so the life interval below is not a confidence interval)"))
        .unwrap_or_default();
    format!(
        "study {:?} ({}), {} at matched porosity {:.4}{warning}",
        dir.plan.study.name,
        folder.display(),
        row_text(g),
        g.porosity
    )
}

/// Reads the study folder's gain rows and picks the one of `conditions` (`key=value`, the axis
/// values as `pavegrid study gain` prints them) at `cycle` (default: the last cycle); with
/// `season_conditions` (`SEASON:key=value[,key=value]`), one row per season of `seasons`, each
/// season's keys replacing those of `conditions`.
///
/// # Errors
/// A message naming the option: not a study folder, no gain rows, a malformed condition, none or
/// several rows left (listed), a season the design does not have.
pub(crate) fn gain_from_study(
    folder: &Path,
    conditions: &[String],
    season_conditions: &[String],
    cycle: Option<usize>,
    seasons: &[String],
) -> Result<StudyChoice, String> {
    let dir = StudyDir::open(folder).map_err(|e| format!("--gain-from: {e}"))?;
    let records = dir.records().map_err(|e| format!("--gain-from: {e}"))?;
    let rows = gain_factors(&records, &dir.plan.study.gain);
    let wanted = parse_conditions(conditions, "--condition").map_err(|e| e.to_string())?;
    if season_conditions.is_empty() {
        let one = select_gain(&rows, &wanted, cycle, "--condition").map_err(|e| e.to_string())?;
        return Ok(StudyChoice {
            gain: StudyGain::Uniform {
                gain: one.gain,
                interval: one.interval,
            },
            what: vec![describe(&dir, folder, one)],
        });
    }
    let per = parse_season_conditions(season_conditions, "--season-condition")
        .map_err(|e| e.to_string())?;
    let chosen = select_season_gains(&rows, seasons, &wanted, &per, cycle, "--season-condition")
        .map_err(|e| e.to_string())?;
    Ok(StudyChoice {
        what: seasons
            .iter()
            .zip(&chosen)
            .map(|(s, g)| format!("season {s}: {}", describe(&dir, folder, g)))
            .collect(),
        gain: StudyGain::PerSeason {
            seasons: seasons.to_vec(),
            gains: chosen.iter().map(|g| g.gain).collect(),
            intervals: chosen.iter().map(|g| g.interval).collect(),
        },
    })
}

/// Which gain of a [`StudyGain`]: the estimate or an end of its interval.
#[derive(Clone, Copy)]
pub(crate) enum End {
    /// The gain itself.
    Estimate,
    /// The interval's lower (0) or upper (1) end.
    Interval(usize),
}

/// `d` with the season gains of `g` at `end` applied: the comparison without geogrid (every
/// season's factor 1) and with it. Interval ends below 1e-3 are raised to 1e-3 (a gain must be
/// > 0).
pub(crate) fn compare(d: &Design, g: &StudyGain, end: End) -> lea::Result<GainComparison> {
    let pick = |gain: f64, interval: [f64; 2]| match end {
        End::Estimate => gain,
        End::Interval(k) => interval[k].max(1e-3),
    };
    match g {
        StudyGain::Uniform { gain, interval } => d.compare_gain(pick(*gain, *interval)),
        StudyGain::PerSeason {
            seasons,
            gains,
            intervals,
        } => {
            let mut with = d.clone();
            for s in &mut with.seasons {
                // The selection ran over this design's seasons; names are unique per design.
                if let Some(k) = seasons.iter().position(|n| *n == s.name) {
                    s.gain_factor *= pick(gains[k], intervals[k]);
                }
            }
            with.compare_gain(1.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_season_gains_are_the_uniform_gain_bit_for_bit() {
        let (designs, _) = lea::appendix_c::design_runs().unwrap();
        let mut d = designs[0].1.clone();
        d.seasons = lea::damage::Season::mnpave_five(d.structure.len());
        let names: Vec<String> = d.seasons.iter().map(|s| s.name.clone()).collect();
        let uniform = StudyGain::Uniform {
            gain: 1.4,
            interval: [1.1, 1.7],
        };
        let per = StudyGain::PerSeason {
            seasons: names.clone(),
            gains: vec![1.4; names.len()],
            intervals: vec![[1.1, 1.7]; names.len()],
        };
        for end in [End::Estimate, End::Interval(0), End::Interval(1)] {
            let a = compare(&d, &uniform, end).unwrap();
            let b = compare(&d, &per, end).unwrap();
            assert_eq!(a.life_ratio.to_bits(), b.life_ratio.to_bits());
            assert_eq!(
                a.with.rutting_damage.to_bits(),
                b.with.rutting_damage.to_bits()
            );
        }
        // A gain in one season only moves the life less than the same gain in all five.
        let mut gains = vec![1.0; names.len()];
        gains[0] = 1.4;
        let one = StudyGain::PerSeason {
            seasons: names.clone(),
            gains,
            intervals: vec![[1.0, 1.0]; names.len()],
        };
        let all = compare(&d, &uniform, End::Estimate).unwrap();
        let only = compare(&d, &one, End::Estimate).unwrap();
        assert!(
            (only.life_ratio - 1.0).abs() < (all.life_ratio - 1.0).abs(),
            "{} vs {}",
            only.life_ratio,
            all.life_ratio
        );
        assert!(only.without.life_years == all.without.life_years);
    }
}
