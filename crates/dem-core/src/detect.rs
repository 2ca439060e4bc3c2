//! Contact detection: a uniform-cell spatial hash with a Verlet skin.
//!
//! Cells have the size 2 r_max + margin, so every pair closer than `r_i + r_j + margin` lies in
//! the same or a neighbouring cell. Balls are counting-sorted by the hash of their cell; each
//! ball scans the (deduplicated) buckets of its 27 neighbour cells. The output is sorted by
//! (i, j), whatever the thread count.

use crate::math::Vec3;
use crate::wall::Wall;
use rayon::prelude::*;

const BALLS_PER_TASK: usize = 512;

/// Tasks of [`ball_pairs`] run together before their pairs are appended (64 Ki balls).
const TASKS_PER_WAVE: usize = 128;

#[inline(always)]
fn cell_of(x: &Vec3, inv_h: f64) -> [i64; 3] {
    [
        (x.x * inv_h).floor() as i64,
        (x.y * inv_h).floor() as i64,
        (x.z * inv_h).floor() as i64,
    ]
}

#[inline(always)]
fn hash(c: [i64; 3], mask: u64) -> usize {
    let h = (c[0] as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (c[1] as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ (c[2] as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
    ((h ^ (h >> 29)) & mask) as usize
}

/// A spatial hash of ball centres.
pub(crate) struct SpatialHash {
    inv_h: f64,
    mask: u64,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl SpatialHash {
    /// Builds the hash of `pos` with cell size `h`.
    pub(crate) fn new(pos: &[Vec3], h: f64) -> Self {
        let n = pos.len();
        let size = (2 * n).next_power_of_two().max(64);
        let mask = (size - 1) as u64;
        let inv_h = 1.0 / h;
        let buckets: Vec<u32> = pos
            .par_iter()
            .map(|x| hash(cell_of(x, inv_h), mask) as u32)
            .collect();
        let mut start = vec![0u32; size + 1];
        for &b in &buckets {
            start[b as usize + 1] += 1;
        }
        for k in 0..size {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; n];
        for (i, &b) in buckets.iter().enumerate() {
            items[fill[b as usize] as usize] = i as u32;
            fill[b as usize] += 1;
        }
        SpatialHash {
            inv_h,
            mask,
            start,
            items,
        }
    }

    /// Calls `f(j)` for every ball in the cells around `x` (each candidate once).
    #[inline]
    pub(crate) fn for_each_near(&self, x: &Vec3, mut f: impl FnMut(usize)) {
        let c = cell_of(x, self.inv_h);
        let mut seen = [usize::MAX; 27];
        let mut ns = 0;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let b = hash([c[0] + dx, c[1] + dy, c[2] + dz], self.mask);
                    if seen[..ns].contains(&b) {
                        continue;
                    }
                    seen[ns] = b;
                    ns += 1;
                    for &j in &self.items[self.start[b] as usize..self.start[b + 1] as usize] {
                        f(j as usize);
                    }
                }
            }
        }
    }
}

/// All ball pairs (i < j) with `|x_i − x_j| < r_i + r_j + margin`, sorted.
pub(crate) fn ball_pairs(pos: &[Vec3], radius: &[f64], margin: f64) -> Vec<(u32, u32)> {
    let n = pos.len();
    if n < 2 {
        return Vec::new();
    }
    let r_max = radius.iter().cloned().fold(0.0, f64::max);
    let h = 2.0 * r_max + margin;
    let grid = SpatialHash::new(pos, h);
    let pairs_of = |t: usize| {
        let mut v = Vec::new();
        let mut mine = Vec::new();
        for i in t * BALLS_PER_TASK..((t + 1) * BALLS_PER_TASK).min(n) {
            mine.clear();
            let (xi, ri) = (pos[i], radius[i]);
            grid.for_each_near(&xi, |j| {
                if j > i {
                    let reach = ri + radius[j] + margin;
                    if (pos[j] - xi).norm_squared() < reach * reach {
                        mine.push(j as u32);
                    }
                }
            });
            mine.sort_unstable();
            v.extend(mine.iter().map(|&j| (i as u32, j)));
        }
        v
    };
    // The tasks run in waves, each wave's lists appended (in task order) and freed before the
    // next, so the per-task lists never hold a second copy of all the pairs (8 B per pair).
    let tasks = n.div_ceil(BALLS_PER_TASK);
    let mut out: Vec<(u32, u32)> = Vec::new();
    for w in (0..tasks).step_by(TASKS_PER_WAVE) {
        let end = (w + TASKS_PER_WAVE).min(tasks);
        let wave: Vec<Vec<(u32, u32)>> = (w..end).into_par_iter().map(pairs_of).collect();
        let k: usize = wave.iter().map(Vec::len).sum();
        if out.capacity() - out.len() < k {
            // Room for the rest at the pairs per task so far (+5 %), not a doubling.
            let rest = (out.len() + k) * (tasks - end) / end;
            out.reserve_exact(k + rest + rest / 20);
        }
        for v in wave {
            out.extend_from_slice(&v);
        }
    }
    out
}

/// All (ball, wall) pairs with a gap below `margin`, sorted by ball then wall.
pub(crate) fn ball_wall_pairs(
    pos: &[Vec3],
    radius: &[f64],
    walls: &[Wall],
    margin: f64,
) -> Vec<(u32, u32)> {
    if walls.is_empty() {
        return Vec::new();
    }
    let n = pos.len();
    let chunks: Vec<Vec<(u32, u32)>> = (0..n.div_ceil(BALLS_PER_TASK))
        .into_par_iter()
        .map(|t| {
            let mut v = Vec::new();
            for i in t * BALLS_PER_TASK..((t + 1) * BALLS_PER_TASK).min(n) {
                for (w, wall) in walls.iter().enumerate() {
                    if let Some(g) = wall.contact_geom(&pos[i], radius[i])
                        && g.gap < margin
                    {
                        v.push((i as u32, w as u32));
                    }
                }
            }
            v
        })
        .collect();
    chunks.concat()
}

/// A spatial (Morton) order of the balls: a permutation `perm` with new index k = old `perm[k]`.
pub(crate) fn morton_order(pos: &[Vec3], h: f64) -> Vec<u32> {
    if pos.is_empty() {
        return Vec::new();
    }
    let mut lo = pos[0];
    for x in pos {
        lo = lo.inf(x);
    }
    let inv_h = 1.0 / h;
    let spread = |v: u64| -> u64 {
        let mut x = v & 0x1f_ffff;
        x = (x | x << 32) & 0x1f_0000_0000_ffff;
        x = (x | x << 16) & 0x1f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        x = (x | x << 2) & 0x1249_2492_4924_9249;
        x
    };
    let mut keyed: Vec<(u64, u32)> = pos
        .iter()
        .enumerate()
        .map(|(i, x)| {
            let c = (x - lo) * inv_h;
            let code = spread(c.x.max(0.0) as u64)
                | spread(c.y.max(0.0) as u64) << 1
                | spread(c.z.max(0.0) as u64) << 2;
            (code, i as u32)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(pos: &[Vec3], r: &[f64], m: f64) -> Vec<(u32, u32)> {
        let mut v = Vec::new();
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                let reach = r[i] + r[j] + m;
                if (pos[j] - pos[i]).norm_squared() < reach * reach {
                    v.push((i as u32, j as u32));
                }
            }
        }
        v
    }

    proptest::proptest! {
        #[test]
        fn hash_equals_brute_force(seed in 0u64..1000, n in 2usize..300, margin in 0.0f64..0.3) {
            let mut rng = crate::rng::Rng::new(seed);
            let pos: Vec<Vec3> = (0..n).map(|_| Vec3::new(rng.uniform(-1.0, 2.0), rng.uniform(-1.0, 1.0), rng.uniform(0.0, 3.0))).collect();
            let r: Vec<f64> = (0..n).map(|_| rng.uniform(0.01, 0.2)).collect();
            proptest::prop_assert_eq!(ball_pairs(&pos, &r, margin), brute(&pos, &r, margin));
        }
    }
}
