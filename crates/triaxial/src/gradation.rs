//! Grain-size distributions: uniform by number, binned by volume fraction, sieve curves; drawing
//! a sample that fills a solid volume reproducibly from a seed; percent-passing tables.
//!
//! Sizes are diameters in metres. A *bin* {D_l, D_u, φ} holds the volume (= mass, for one grain
//! density) fraction φ of the material, with diameters uniformly distributed by number within
//! it — the memo's "grain diameters uniformly distributed from 14 to 20 mm" (line 2427) is the
//! one-bin case, and Table 7 of the hill memo (lines 3082-3100) lists the C5b bins this way.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use dem_core::rng::Rng;

/// One bin of a binned distribution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bin {
    /// D_l, smallest diameter of the bin (m), > 0.
    pub d_lower: f64,
    /// D_u, largest diameter of the bin (m), ≥ D_l.
    pub d_upper: f64,
    /// φ, the volume (= mass) fraction of the material in this bin, in (0, 1]; the fractions
    /// of a distribution sum to 1.
    pub fraction: f64,
}

/// What a sieve curve does with the material finer than its cut-off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fines {
    /// Lumped into the lowest bin, from the cut-off to the next sieve (as the C5b distribution
    /// of Table 7 lumps everything below 6 mm into its 4.8-6 mm bin) (default).
    #[default]
    Lump,
    /// Dropped: the fractions above the cut-off are scaled to sum to 1.
    Drop,
}

/// A grain-size distribution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Gradation {
    /// Diameters uniformly distributed by number in [d_min, d_max] (the memo's "uniformly
    /// distributed").
    Uniform {
        /// Smallest diameter (m), > 0.
        d_min: f64,
        /// Largest diameter (m), ≥ d_min.
        d_max: f64,
    },
    /// Bins {D_l, D_u, φ}; φ are volume fractions summing to 1 (within 1e-6).
    Bins {
        /// The bins, in any order, not overlapping.
        bins: Vec<Bin>,
    },
    /// A sieve curve: percent passing (by mass) at sieve openings, read as bins between
    /// consecutive sieves; the material finer than `cutoff` is lumped or dropped (`fines`).
    Sieve {
        /// Sieve openings (m), strictly increasing.
        sizes: Vec<f64>,
        /// Percent passing at each opening, non-decreasing, the last 100.
        passing: Vec<f64>,
        /// The smallest grain diameter modelled (m): the lower cut-off, ≥ the smallest sieve and
        /// < the largest.
        cutoff: f64,
        /// What happens to the material finer than the cut-off (default: lump).
        #[serde(default)]
        fines: Fines,
    },
}

/// The preset names of [`Gradation::preset`].
pub const PRESETS: [&str; 4] = ["ag", "c5n", "c5b", "c5q"];

const MM: f64 = 1e-3;

impl Gradation {
    /// The report's distributions by name:
    /// - `ag`: AG, 14-20 mm uniform (pavement-design memo, line 2427);
    /// - `c5n`: narrow Class 5, 14-20 mm uniform (hill memo §2.3, line 3079);
    /// - `c5b`: broad "upper end of Class 5", Table 7's eight bins (hill memo lines 3082-3100);
    /// - `c5q`: 5-38 mm within the Class 5Q band. **The memo prints no bins** for C5Q (Figure 28
    ///   is a plot; report line 516 says only "5-38 mm"), so this is our choice, stated here and
    ///   in the docs: percent passing 100 at 37.5 mm, 85 at 25 mm, 70 at 19 mm, 57 at 12.5 mm,
    ///   50 at 9.5 mm, 40 at 6.3 mm, and the 40 % finer than 6.3 mm lumped into a 5-6.3 mm bin,
    ///   the way Table 7 lumps C5b's fines into 4.8-6 mm (within the 5Q band at 25, 19 and
    ///   9.5 mm as `notes/triaxial-spec.md` §1 gives it; truncated below 5 mm, where the moisture
    ///   gap stands in for the fines, report line 514).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `material.gradation.preset` for an unknown name.
    pub fn preset(name: &str) -> Result<Self> {
        let bins = |b: &[(f64, f64, f64)]| Gradation::Bins {
            bins: b
                .iter()
                .map(|&(l, u, f)| Bin {
                    d_lower: l * MM,
                    d_upper: u * MM,
                    fraction: f,
                })
                .collect(),
        };
        Ok(match name {
            "ag" | "c5n" => Gradation::Uniform {
                d_min: 14.0 * MM,
                d_max: 20.0 * MM,
            },
            "c5b" => bins(&[
                (19.0, 23.0, 0.07),
                (16.5, 19.0, 0.10),
                (14.0, 16.5, 0.09),
                (12.0, 14.0, 0.09),
                (9.5, 12.0, 0.09),
                (7.0, 9.5, 0.07),
                (6.0, 7.0, 0.10),
                (4.8, 6.0, 0.39),
            ]),
            "c5q" => bins(&[
                (25.0, 37.5, 0.15),
                (19.0, 25.0, 0.15),
                (12.5, 19.0, 0.13),
                (9.5, 12.5, 0.07),
                (6.3, 9.5, 0.10),
                (5.0, 6.3, 0.40),
            ]),
            _ => {
                return Err(Error::invalid(
                    "material.gradation.preset",
                    format!("{name:?}"),
                    format!("must be one of {}", PRESETS.join(", ")),
                ));
            }
        })
    }

    /// Validates the distribution; `at` is the key path (e.g. `material.gradation`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field: a diameter ≤ 0, bins whose fractions do not
    /// sum to 1, overlapping bins, a sieve curve that is not monotone or does not end at 100 %.
    pub fn validate(&self, at: &str) -> Result<()> {
        self.bins_at(at).map(|_| ())
    }

    /// The distribution as bins (validated), largest first.
    ///
    /// # Errors
    /// As [`Gradation::validate`].
    pub fn bins(&self) -> Result<Vec<Bin>> {
        self.bins_at("material.gradation")
    }

    fn bins_at(&self, at: &str) -> Result<Vec<Bin>> {
        let pos = |f: String, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(
                    f,
                    format!("{v} m"),
                    "must be finite and > 0",
                ))
            }
        };
        let mut bins = match self {
            Gradation::Uniform { d_min, d_max } => {
                pos(format!("{at}.d_min"), *d_min)?;
                if !(d_max.is_finite() && d_max >= d_min) {
                    return Err(Error::invalid(
                        format!("{at}.d_max"),
                        format!("{d_max} m"),
                        format!("must be >= {at}.d_min = {d_min} m"),
                    ));
                }
                vec![Bin {
                    d_lower: *d_min,
                    d_upper: *d_max,
                    fraction: 1.0,
                }]
            }
            Gradation::Bins { bins } => {
                if bins.is_empty() {
                    return Err(Error::invalid(
                        format!("{at}.bins"),
                        "[]",
                        "must list at least one bin",
                    ));
                }
                for (k, b) in bins.iter().enumerate() {
                    pos(format!("{at}.bins[{k}].d_lower"), b.d_lower)?;
                    if !(b.d_upper.is_finite() && b.d_upper >= b.d_lower) {
                        return Err(Error::invalid(
                            format!("{at}.bins[{k}].d_upper"),
                            format!("{} m", b.d_upper),
                            format!("must be >= d_lower = {} m", b.d_lower),
                        ));
                    }
                    if !(b.fraction.is_finite() && b.fraction > 0.0 && b.fraction <= 1.0) {
                        return Err(Error::invalid(
                            format!("{at}.bins[{k}].fraction"),
                            b.fraction,
                            "must lie in (0, 1]",
                        ));
                    }
                }
                let sum: f64 = bins.iter().map(|b| b.fraction).sum();
                if (sum - 1.0).abs() > 1e-6 {
                    return Err(Error::invalid(
                        format!("{at}.bins[*].fraction"),
                        format!("sum {sum}"),
                        "the volume fractions must sum to 1 (within 1e-6)",
                    ));
                }
                bins.clone()
            }
            Gradation::Sieve {
                sizes,
                passing,
                cutoff,
                fines,
            } => {
                if sizes.len() < 2 || sizes.len() != passing.len() {
                    return Err(Error::invalid(
                        format!("{at}.passing"),
                        format!("{} values for {} sizes", passing.len(), sizes.len()),
                        "must give one percent passing per sieve size, at least two sieves",
                    ));
                }
                for k in 0..sizes.len() {
                    pos(format!("{at}.sizes[{k}]"), sizes[k])?;
                    if k > 0 && sizes[k] <= sizes[k - 1] {
                        return Err(Error::invalid(
                            format!("{at}.sizes[{k}]"),
                            format!("{} m", sizes[k]),
                            format!(
                                "must be > sizes[{}] = {} m (increasing)",
                                k - 1,
                                sizes[k - 1]
                            ),
                        ));
                    }
                    let p = passing[k];
                    if !(p.is_finite() && (0.0..=100.0).contains(&p)) {
                        return Err(Error::invalid(
                            format!("{at}.passing[{k}]"),
                            p,
                            "must lie in [0, 100] %",
                        ));
                    }
                    if k > 0 && p < passing[k - 1] {
                        return Err(Error::invalid(
                            format!("{at}.passing[{k}]"),
                            p,
                            format!(
                                "must be >= passing[{}] = {} (non-decreasing)",
                                k - 1,
                                passing[k - 1]
                            ),
                        ));
                    }
                }
                let last = *passing.last().unwrap_or(&0.0);
                if (last - 100.0).abs() > 1e-9 {
                    return Err(Error::invalid(
                        format!("{at}.passing[{}]", passing.len() - 1),
                        last,
                        "the largest sieve must pass 100 %",
                    ));
                }
                let top = sizes[sizes.len() - 1];
                if !(cutoff.is_finite() && *cutoff >= sizes[0] && *cutoff < top) {
                    return Err(Error::invalid(
                        format!("{at}.cutoff"),
                        format!("{cutoff} m"),
                        format!("must lie in [{} m, {top} m)", sizes[0]),
                    ));
                }
                // Percent passing at the cut-off, by linear interpolation.
                let p_cut = interpolate(sizes, passing, *cutoff);
                let mut bins = Vec::new();
                for k in 1..sizes.len() {
                    let (lo, hi) = (sizes[k - 1].max(*cutoff), sizes[k]);
                    if hi <= *cutoff {
                        continue;
                    }
                    let p_lo = if sizes[k - 1] < *cutoff {
                        p_cut
                    } else {
                        passing[k - 1]
                    };
                    let f = (passing[k] - p_lo) / 100.0;
                    if f > 0.0 {
                        bins.push(Bin {
                            d_lower: lo,
                            d_upper: hi,
                            fraction: f,
                        });
                    }
                }
                let fine = p_cut / 100.0;
                match fines {
                    Fines::Lump => {
                        if fine > 0.0
                            && let Some(b) = bins.first_mut()
                        {
                            b.fraction += fine;
                        }
                    }
                    Fines::Drop => {
                        let s: f64 = bins.iter().map(|b| b.fraction).sum();
                        for b in &mut bins {
                            b.fraction /= s;
                        }
                    }
                }
                if bins.is_empty() {
                    return Err(Error::invalid(
                        format!("{at}.passing"),
                        "no material above the cut-off",
                        "some material must be coarser than the cut-off",
                    ));
                }
                bins
            }
        };
        bins.sort_by(|a, b| b.d_upper.total_cmp(&a.d_upper));
        for k in 1..bins.len() {
            if bins[k].d_upper > bins[k - 1].d_lower + 1e-12 {
                return Err(Error::invalid(
                    format!("{at}.bins"),
                    format!(
                        "[{} m, {} m] and [{} m, {} m]",
                        bins[k].d_lower,
                        bins[k].d_upper,
                        bins[k - 1].d_lower,
                        bins[k - 1].d_upper
                    ),
                    "bins must not overlap",
                ));
            }
        }
        Ok(bins)
    }

    /// The smallest and largest diameter (m).
    ///
    /// # Errors
    /// As [`Gradation::validate`].
    pub fn range(&self) -> Result<(f64, f64)> {
        let b = self.bins()?;
        let lo = b.iter().map(|b| b.d_lower).fold(f64::INFINITY, f64::min);
        let hi = b.iter().map(|b| b.d_upper).fold(0.0, f64::max);
        Ok((lo, hi))
    }

    /// The mean grain volume (m³) of the distribution: Σ (number fraction × mean volume) over
    /// the bins.
    ///
    /// # Errors
    /// As [`Gradation::validate`].
    pub fn mean_grain_volume(&self) -> Result<f64> {
        let bins = self.bins()?;
        // Number fraction of bin i ∝ φ_i / v̄_i, so the mean volume is 1 / Σ (φ_i / v̄_i).
        let s: f64 = bins.iter().map(|b| b.fraction / bin_mean_volume(b)).sum();
        Ok(1.0 / s)
    }

    /// Draws diameters (m) whose volumes fill `solid_volume` (m³): each bin is filled to φ_i ×
    /// `solid_volume`, largest bin first, by drawing diameters uniformly within it until the next
    /// grain would bring the bin's volume farther from its target than it is. Reproducible from
    /// the generator's state.
    ///
    /// # Errors
    /// As [`Gradation::validate`]; [`Error::InvalidParameter`] when the volume is not > 0 or the
    /// draw would exceed `max_grains`.
    pub fn sample_volume(
        &self,
        solid_volume: f64,
        rng: &mut Rng,
        max_grains: usize,
    ) -> Result<Vec<f64>> {
        let bins = self.bins()?;
        if !(solid_volume.is_finite() && solid_volume > 0.0) {
            return Err(Error::invalid(
                "packing.solid_volume",
                format!("{solid_volume} m³"),
                "must be finite and > 0",
            ));
        }
        let mut out = Vec::new();
        for b in &bins {
            let target = b.fraction * solid_volume;
            let mut v = 0.0;
            loop {
                let d = rng.uniform(b.d_lower, b.d_upper);
                let vd = sphere_volume(d);
                // Take the grain if the bin ends closer to its target with it than without.
                if (v + vd - target).abs() > (target - v).abs() {
                    break;
                }
                v += vd;
                out.push(d);
                if out.len() > max_grains {
                    return Err(Error::invalid(
                        "packing",
                        format!("more than {max_grains} grains"),
                        "the vessel and distribution ask for too many grains (raise packing.max_grains, or use a smaller vessel or coarser grains)",
                    ));
                }
            }
        }
        Ok(out)
    }

    /// Draws exactly `count` diameters (m): a bin is chosen with its number probability
    /// (∝ φ_i / v̄_i), then a diameter uniformly within it.
    ///
    /// # Errors
    /// As [`Gradation::validate`].
    pub fn sample_count(&self, count: usize, rng: &mut Rng) -> Result<Vec<f64>> {
        let bins = self.bins()?;
        let w: Vec<f64> = bins
            .iter()
            .map(|b| b.fraction / bin_mean_volume(b))
            .collect();
        let total: f64 = w.iter().sum();
        let mut out = Vec::with_capacity(count);
        for _ in 0..count {
            let mut u = rng.next_f64() * total;
            let mut k = 0;
            while k + 1 < bins.len() && u >= w[k] {
                u -= w[k];
                k += 1;
            }
            out.push(rng.uniform(bins[k].d_lower, bins[k].d_upper));
        }
        Ok(out)
    }

    /// Percent passing (by volume = mass) of the distribution at sieve opening `d` (m).
    ///
    /// # Errors
    /// As [`Gradation::validate`].
    pub fn percent_passing(&self, d: f64) -> Result<f64> {
        let bins = self.bins()?;
        let mut p = 0.0;
        for b in &bins {
            if d >= b.d_upper {
                p += b.fraction;
            } else if d > b.d_lower {
                // Within a number-uniform bin the volume below d grows as d⁴.
                let (l4, u4) = (b.d_lower.powi(4), b.d_upper.powi(4));
                p += b.fraction * (d.powi(4) - l4) / (u4 - l4);
            }
        }
        Ok(100.0 * p)
    }

    /// Sieve openings (m) for a percent-passing table: the bin edges, ascending.
    ///
    /// # Errors
    /// As [`Gradation::validate`].
    pub fn sieve_sizes(&self) -> Result<Vec<f64>> {
        let mut s: Vec<f64> = self
            .bins()?
            .iter()
            .flat_map(|b| [b.d_lower, b.d_upper])
            .collect();
        s.sort_by(f64::total_cmp);
        s.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        Ok(s)
    }
}

/// Percent passing (by volume) of a drawn sample of diameters at opening `d`: the volume of the
/// grains smaller than `d` over the total.
pub fn sample_percent_passing(diameters: &[f64], d: f64) -> f64 {
    let total: f64 = diameters.iter().map(|&x| sphere_volume(x)).sum();
    if total == 0.0 {
        return 0.0;
    }
    let below: f64 = diameters
        .iter()
        .filter(|&&x| x < d)
        .map(|&x| sphere_volume(x))
        .sum();
    100.0 * below / total
}

/// The volume of a sphere of diameter `d` (m³).
pub fn sphere_volume(d: f64) -> f64 {
    std::f64::consts::PI / 6.0 * d * d * d
}

/// Mean volume of a grain of a number-uniform bin: π/6 E[d³] = π/6 (u⁴ − l⁴) / (4 (u − l)).
fn bin_mean_volume(b: &Bin) -> f64 {
    let (l, u) = (b.d_lower, b.d_upper);
    if u - l <= 1e-15 * u {
        return sphere_volume(u);
    }
    std::f64::consts::PI / 6.0 * (u.powi(4) - l.powi(4)) / (4.0 * (u - l))
}

fn interpolate(x: &[f64], y: &[f64], at: f64) -> f64 {
    for k in 1..x.len() {
        if at <= x[k] {
            let t = (at - x[k - 1]) / (x[k] - x[k - 1]);
            return y[k - 1] + t * (y[k] - y[k - 1]);
        }
    }
    y[y.len() - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ag_mean_volume_gives_the_memos_grain_count() {
        // Memo: 0.42 × 240 × 120 × 120 mm³ / 2652.6 mm³ = 547 ≈ "approximately 550" (line 2427).
        let g = Gradation::preset("ag").unwrap();
        let v = g.mean_grain_volume().unwrap();
        assert!((v / 2652.6e-9 - 1.0).abs() < 1e-4, "{v}");
        let n = 0.42 * 0.24 * 0.12 * 0.12 / v;
        assert!((n - 547.0).abs() < 1.0, "{n}");
    }

    #[test]
    fn c5b_percent_passing_matches_table_7() {
        let g = Gradation::preset("c5b").unwrap();
        for (d, p) in [
            (23.0, 100.0),
            (19.0, 93.0),
            (16.5, 83.0),
            (14.0, 74.0),
            (12.0, 65.0),
            (9.5, 56.0),
            (7.0, 49.0),
            (6.0, 39.0),
            (4.8, 0.0),
        ] {
            let got = g.percent_passing(d * MM).unwrap();
            assert!((got - p).abs() < 1e-9, "{d} mm: {got} vs {p}");
        }
    }

    #[test]
    fn a_drawn_sample_follows_its_curve() {
        let g = Gradation::preset("c5b").unwrap();
        let mut rng = Rng::new(7);
        let d = g.sample_volume(2e-3, &mut rng, 1_000_000).unwrap();
        for s in g.sieve_sizes().unwrap() {
            let want = g.percent_passing(s).unwrap();
            let got = sample_percent_passing(&d, s);
            assert!((got - want).abs() < 1.0, "{s}: {got} vs {want}");
        }
        // Reproducible from the seed.
        let mut rng2 = Rng::new(7);
        assert_eq!(d, g.sample_volume(2e-3, &mut rng2, 1_000_000).unwrap());
    }

    #[test]
    fn sample_count_fills_bins_by_volume() {
        let g = Gradation::preset("c5q").unwrap();
        let mut rng = Rng::new(3);
        let d = g.sample_count(40_000, &mut rng).unwrap();
        assert_eq!(d.len(), 40_000);
        let got = sample_percent_passing(&d, 6.3 * MM);
        assert!((got - 40.0).abs() < 2.0, "{got}");
    }

    #[test]
    fn sieve_curves_become_bins() {
        let g = Gradation::Sieve {
            sizes: vec![
                4.8 * MM,
                6.0 * MM,
                7.0 * MM,
                9.5 * MM,
                12.0 * MM,
                14.0 * MM,
                16.5 * MM,
                19.0 * MM,
                23.0 * MM,
            ],
            passing: vec![20.0, 39.0, 49.0, 56.0, 65.0, 74.0, 83.0, 93.0, 100.0],
            cutoff: 4.8 * MM,
            fines: Fines::Lump,
        };
        let b = g.bins().unwrap();
        assert_eq!(b.len(), 8);
        assert!((b[7].fraction - 0.39).abs() < 1e-12);
        let c5b = Gradation::preset("c5b").unwrap();
        for s in c5b.sieve_sizes().unwrap() {
            assert!((g.percent_passing(s).unwrap() - c5b.percent_passing(s).unwrap()).abs() < 1e-9);
        }
    }

    #[test]
    fn bad_distributions_name_the_field() {
        let g = Gradation::Bins {
            bins: vec![
                Bin {
                    d_lower: 0.01,
                    d_upper: 0.02,
                    fraction: 0.5,
                },
                Bin {
                    d_lower: 0.005,
                    d_upper: 0.01,
                    fraction: 0.4,
                },
            ],
        };
        let e = g.validate("material.gradation").unwrap_err().to_string();
        assert!(
            e.contains("material.gradation.bins[*].fraction") && e.contains("sum to 1"),
            "{e}"
        );
        let e = Gradation::Uniform {
            d_min: 0.02,
            d_max: 0.01,
        }
        .validate("m.g")
        .unwrap_err()
        .to_string();
        assert!(e.contains("m.g.d_max"), "{e}");
        let e = Gradation::preset("c6").unwrap_err().to_string();
        assert!(e.contains("c5q"), "{e}");
    }
}
