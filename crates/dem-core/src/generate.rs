//! Packing generators: regular lattices and random non-overlapping clouds, reproducible from a
//! seed.

use crate::body::BallSpec;
use crate::error::{Error, Result, check_finite3, check_positive};
use crate::rng::Rng;
use serde::{Deserialize, Serialize};

/// A simple-cubic lattice of `counts` balls of radius `radius` with spacing `spacing` (centre to
/// centre), starting at `origin` (the first centre).
pub fn cubic_lattice(
    origin: [f64; 3],
    counts: [usize; 3],
    spacing: f64,
    radius: f64,
    density: f64,
    group: &str,
) -> Result<Vec<BallSpec>> {
    check_finite3("lattice.origin", origin)?;
    check_positive("lattice.spacing", spacing)?;
    check_positive("lattice.radius", radius)?;
    check_positive("lattice.density", density)?;
    let mut v = Vec::with_capacity(counts.iter().product());
    for k in 0..counts[2] {
        for j in 0..counts[1] {
            for i in 0..counts[0] {
                let p = [
                    origin[0] + i as f64 * spacing,
                    origin[1] + j as f64 * spacing,
                    origin[2] + k as f64 * spacing,
                ];
                v.push(BallSpec::new(p, radius, density).group(group));
            }
        }
    }
    Ok(v)
}

/// A random cloud: balls with radii uniform in [`radius_min`, `radius_max`] placed without
/// overlap inside the box `lo`..`hi` (each ball wholly inside) by random sequential addition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomCloud {
    /// Number of balls.
    pub count: usize,
    /// Smallest radius (m).
    pub radius_min: f64,
    /// Largest radius (m).
    pub radius_max: f64,
    /// Density (kg/m³).
    pub density: f64,
    /// Box corner (m).
    pub lo: [f64; 3],
    /// Opposite box corner (m).
    pub hi: [f64; 3],
    /// Group name (default `"ball"`).
    #[serde(default = "crate::body::default_group")]
    pub group: String,
    /// Seed of the generator (default 1).
    #[serde(default = "one")]
    pub seed: u64,
    /// Placement attempts per ball before giving up (default 10000).
    #[serde(default = "tries")]
    pub max_attempts: u32,
}

fn one() -> u64 {
    1
}
fn tries() -> u32 {
    10_000
}

impl RandomCloud {
    /// Generates the balls.
    pub fn generate(&self) -> Result<Vec<BallSpec>> {
        check_positive("cloud.radius_min", self.radius_min)?;
        if !(self.radius_max.is_finite() && self.radius_max >= self.radius_min) {
            return Err(Error::invalid(
                "cloud.radius_max",
                self.radius_max,
                format!("must be >= cloud.radius_min = {}", self.radius_min),
            ));
        }
        check_positive("cloud.density", self.density)?;
        check_finite3("cloud.lo", self.lo)?;
        check_finite3("cloud.hi", self.hi)?;
        for k in 0..3 {
            if self.hi[k] - self.lo[k] <= 2.0 * self.radius_max {
                return Err(Error::invalid(
                    format!("cloud.hi[{k}]"),
                    self.hi[k],
                    "the box must be wider than the largest ball",
                ));
            }
        }
        let mut rng = Rng::new(self.seed);
        let (rmin, rmax) = (self.radius_min, self.radius_max);
        let placed = place_without_overlap(
            &mut rng,
            self.count,
            self.radius_max,
            self.lo,
            self.hi,
            self.max_attempts,
            |rng| rng.uniform(rmin, rmax),
        )
        .map_err(|n| {
            Error::invalid(
                "cloud.count",
                self.count,
                format!(
                    "only {n} balls fit without overlap after {} attempts; use a bigger box or fewer balls",
                    self.max_attempts
                ),
            )
        })?;
        Ok(placed
            .into_iter()
            .map(|(p, r)| BallSpec::new(p, r, self.density).group(&self.group))
            .collect())
    }
}

/// Random sequential addition of `count` spheres without overlap, each wholly inside the box
/// `lo`..`hi`: for each sphere a radius from `radius` (at most `r_max`), then up to
/// `max_attempts` uniform centres until one overlaps no sphere placed before. Returns the centres
/// and radii, or how many were placed when one could not be. The box must be wider than
/// `2 r_max` on every axis (the callers check, naming their fields).
pub(crate) fn place_without_overlap(
    rng: &mut Rng,
    count: usize,
    r_max: f64,
    lo: [f64; 3],
    hi: [f64; 3],
    max_attempts: u32,
    mut radius: impl FnMut(&mut Rng) -> f64,
) -> std::result::Result<Vec<([f64; 3], f64)>, usize> {
    let h = 2.0 * r_max;
    let dims: Vec<usize> = (0..3)
        .map(|k| (((hi[k] - lo[k]) / h).ceil() as usize).max(1))
        .collect();
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); dims[0] * dims[1] * dims[2]];
    let cell = |p: &[f64; 3]| -> [usize; 3] {
        let mut c = [0usize; 3];
        for k in 0..3 {
            c[k] = (((p[k] - lo[k]) / h) as usize).min(dims[k] - 1);
        }
        c
    };
    let mut out: Vec<([f64; 3], f64)> = Vec::with_capacity(count);
    for n in 0..count {
        let r = radius(rng);
        let mut placed = false;
        for _ in 0..max_attempts {
            let p = [
                rng.uniform(lo[0] + r, hi[0] - r),
                rng.uniform(lo[1] + r, hi[1] - r),
                rng.uniform(lo[2] + r, hi[2] - r),
            ];
            let c = cell(&p);
            let mut ok = true;
            'scan: for dx in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dz in -1i64..=1 {
                        let q = [c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz];
                        if q.iter().zip(&dims).any(|(&a, &d)| a < 0 || a >= d as i64) {
                            continue;
                        }
                        let idx =
                            (q[2] as usize * dims[1] + q[1] as usize) * dims[0] + q[0] as usize;
                        for &o in &grid[idx] {
                            let (bp, br) = &out[o as usize];
                            let d2: f64 = (0..3).map(|k| (bp[k] - p[k]).powi(2)).sum();
                            if d2 < (br + r).powi(2) {
                                ok = false;
                                break 'scan;
                            }
                        }
                    }
                }
            }
            if ok {
                let idx = (c[2] * dims[1] + c[1]) * dims[0] + c[0];
                grid[idx].push(out.len() as u32);
                out.push((p, r));
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(n);
        }
    }
    Ok(out)
}
