//! A small, seedable, serialisable random-number generator (xoshiro256**), so generated packings
//! are reproducible and the generator state can be checkpointed.

/// xoshiro256** (Blackman & Vigna), seeded through splitmix64.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// A generator seeded from `seed`.
    pub fn new(seed: u64) -> Self {
        let mut z = seed;
        let mut next = || {
            z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut x = z;
            x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            x ^ (x >> 31)
        };
        Rng {
            s: [next(), next(), next(), next()],
        }
    }
    /// The raw state (for checkpoints).
    pub fn state(&self) -> [u64; 4] {
        self.s
    }
    /// Restores a raw state.
    pub fn from_state(s: [u64; 4]) -> Self {
        Rng { s }
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let r = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        r
    }
    /// A uniform number in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// A uniform number in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
    /// A rotation drawn uniformly (Haar measure), as a unit quaternion (w, x, y, z): Shoemake's
    /// method (Graphics Gems III, 1992, "Uniform random rotations"): three uniform numbers u₁,
    /// u₂, u₃ give (x, y, z, w) = (√(1−u₁) sin 2πu₂, √(1−u₁) cos 2πu₂, √u₁ sin 2πu₃,
    /// √u₁ cos 2πu₃), a point uniform on the unit 3-sphere. Three draws per rotation.
    pub fn rotation(&mut self) -> [f64; 4] {
        let tau = std::f64::consts::TAU;
        let (u1, u2, u3) = (self.next_f64(), self.next_f64(), self.next_f64());
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        [
            b * (tau * u3).cos(),
            a * (tau * u2).sin(),
            a * (tau * u2).cos(),
            b * (tau * u3).sin(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::Rng;

    /// Uniform rotations: the quaternion is uniform on the 3-sphere (E q_i = 0, E q_i² = 1/4,
    /// E q_i² q_j² = 1/24 for i ≠ j) and a rotated axis is uniform on the 2-sphere (E z = 0,
    /// E z² = 1/3). 200,000 draws: the standard errors are about 1e-3 or less, the bounds 5e-3.
    #[test]
    fn rotations_are_uniform() {
        let mut rng = Rng::new(7);
        let n = 200_000;
        let (mut m1, mut m2) = ([0.0f64; 4], [0.0f64; 4]);
        let (mut cross, mut z1, mut z2) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let q = rng.rotation();
            let norm: f64 = q.iter().map(|x| x * x).sum();
            assert!((norm - 1.0).abs() < 1e-14);
            for k in 0..4 {
                m1[k] += q[k];
                m2[k] += q[k] * q[k];
            }
            cross += q[0] * q[0] * q[3] * q[3];
            // z component of the rotated x axis: 2 (x z − w y).
            let z = 2.0 * (q[1] * q[3] - q[0] * q[2]);
            z1 += z;
            z2 += z * z;
        }
        let n = n as f64;
        for k in 0..4 {
            assert!((m1[k] / n).abs() < 5e-3, "mean q[{k}] = {}", m1[k] / n);
            assert!(
                (m2[k] / n - 0.25).abs() < 5e-3,
                "mean q[{k}]² = {}",
                m2[k] / n
            );
        }
        assert!((cross / n - 1.0 / 24.0).abs() < 5e-3);
        assert!((z1 / n).abs() < 5e-3 && (z2 / n - 1.0 / 3.0).abs() < 5e-3);
    }
}
