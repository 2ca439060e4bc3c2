//! Special functions the layered solution needs, written here so that `lea` has no numerics dependency:
//! Bessel functions J0 and J1 of real argument, zeros of J0, Gauss–Legendre rules, and the complete
//! elliptic integrals of the first, second and third kinds through Carlson's symmetric forms.
//!
//! Owns: pure functions of `f64`, no allocation on the hot path (tables are built once, lazily), no `Result`
//! (arguments are produced by the solver, never by a user).

use std::sync::OnceLock;

// ---------------------------------------------------------------------------------------------------------
// Bessel functions J0, J1
// ---------------------------------------------------------------------------------------------------------

/// Argument above which the Hankel asymptotic expansion is used (below it, the tables).
pub(crate) const BESSEL_ASYMPTOTIC_FROM: f64 = 64.0;
/// The tables' values at interval centres come from Miller's recurrence below this, from Hankel's series above.
const MILLER_BELOW: f64 = 25.0;
/// Terms of the Hankel asymptotic series summed to fit the large-x polynomials (at x = 25 the terms keep
/// decreasing up to k ≈ 2x; the 20th of P is ~1e-30).
const HANKEL_TERMS: usize = 20;
/// Intervals per unit of x of the evaluation table on [1, 64) (width 1/8).
const FINE_PER_UNIT: f64 = 8.0;
/// Taylor coefficients per evaluation interval: degree 8 on a half-width of 1/16, whose remainder is below
/// (1/16)⁹ / 9! ≈ 4e-17 (every derivative of J0 and J1 is at most 1 in magnitude).
const FINE_TERMS: usize = 9;
/// Polynomial coefficients of the large-x fits in v = (64/x)² ∈ (0, 1] (degree 5; fit error below 4e-19).
const ASYM_TERMS: usize = 6;

struct BesselTables {
    /// `fine[k][n] = [J0, J1]`: the Taylor coefficients of e^n on [1 + k/8, 1 + (k+1)/8], in the interval's
    /// own unit e = 8 (x − c_k) ∈ [−½, ½] (c_k its centre; the coefficients of d = x − c_k times 8⁻ⁿ, exact,
    /// so that Horner's rule in e gives the bits it gives in d), paired so that both polynomials
    /// evaluate as one vector.
    fine: Vec<[[f64; 2]; FINE_TERMS]>,
    /// The Hankel amplitudes as polynomials in v = (64/x)² (`asym[n]`: the four coefficients of v^n):
    /// P0 − 1, x·Q0 + 1/8, P1 − 1, x·Q1 − 3/8, with
    /// J0 = √(2/πx) (P0 cos χ0 − Q0 sin χ0), χ0 = x − π/4, and J1 the same with P1, Q1, χ1 = x − 3π/4.
    asym: [[f64; 4]; ASYM_TERMS],
}

/// J_n(x) from Bessel's integral J_n(x) = (1/2π) ∫_0^{2π} cos(nτ − x sin τ) dτ by the trapezoidal rule, which
/// converges geometrically for a periodic integrand (error of order J_{N−n}(x), negligible once N > x + 60);
/// the tests' reference. Accurate to ~1e-15 absolute for moderate x.
#[cfg(test)]
pub(crate) fn bessel_by_integral(n: u32, x: f64) -> f64 {
    let big_n = 96.max((x.abs() * 1.5) as usize + 64);
    let mut s = 0.0;
    for k in 0..big_n {
        let tau = 2.0 * std::f64::consts::PI * (k as f64) / (big_n as f64);
        s += (f64::from(n) * tau - x * tau.sin()).cos();
    }
    s / big_n as f64
}

fn hankel_coefficients(nu: f64) -> ([f64; HANKEL_TERMS], [f64; HANKEL_TERMS]) {
    // a_k(ν) = Π_{j=1..k} (4ν² − (2j−1)²) / (k! 8^k)
    let mu = 4.0 * nu * nu;
    let mut a = [0.0; 2 * HANKEL_TERMS];
    a[0] = 1.0;
    for k in 1..2 * HANKEL_TERMS {
        let j = k as f64;
        a[k] = a[k - 1] * (mu - (2.0 * j - 1.0).powi(2)) / (j * 8.0);
    }
    let mut p = [0.0; HANKEL_TERMS];
    let mut q = [0.0; HANKEL_TERMS];
    for k in 0..HANKEL_TERMS {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        p[k] = sign * a[2 * k];
        q[k] = sign * a[2 * k + 1];
    }
    (p, q)
}

/// Chebyshev coefficients (c₀ halved) of `f` on [−1, 1] from its values at `m` Chebyshev nodes.
fn chebyshev_fit<const N: usize>(m: usize, f: impl Fn(f64) -> f64) -> [f64; N] {
    let th: Vec<f64> = (0..m)
        .map(|i| std::f64::consts::PI * (i as f64 + 0.5) / m as f64)
        .collect();
    let vals: Vec<f64> = th.iter().map(|t| f(t.cos())).collect();
    let mut c = [0.0; N];
    for (j, cj) in c.iter_mut().enumerate() {
        let s: f64 = vals
            .iter()
            .zip(&th)
            .map(|(v, t)| v * (j as f64 * t).cos())
            .sum();
        *cj = 2.0 * s / m as f64;
    }
    c[0] *= 0.5;
    c
}

/// The Chebyshev series Σ c_n T_n(u) rewritten as a polynomial in t, u = α t + β.
fn chebyshev_to_power<const N: usize>(c: &[f64; N], alpha: f64, beta: f64) -> [f64; N] {
    // T_n as powers of u: T_0 = 1, T_1 = u, T_{n+1} = 2u T_n − T_{n−1}
    let mut tn = [[0.0; N]; N];
    tn[0][0] = 1.0;
    if N > 1 {
        tn[1][1] = 1.0;
    }
    for n in 1..N.saturating_sub(1) {
        for k in 0..N {
            let up = if k > 0 { 2.0 * tn[n][k - 1] } else { 0.0 };
            tn[n + 1][k] = up - tn[n - 1][k];
        }
    }
    let mut in_u = [0.0; N];
    for (cn, t) in c.iter().zip(&tn) {
        for (b, tk) in in_u.iter_mut().zip(t) {
            *b += cn * tk;
        }
    }
    // Horner in u = α t + β, on polynomials in t
    let mut out = [0.0; N];
    for k in (0..N).rev() {
        let mut next = [0.0; N];
        for j in 0..N {
            next[j] += beta * out[j];
            if j + 1 < N {
                next[j + 1] += alpha * out[j];
            }
        }
        next[0] += in_u[k];
        out = next;
    }
    out
}

/// Taylor coefficients about x = c of the solution of Bessel's equation of order ν with value f and slope
/// df at c. With x = c + t in x² f″ + x f′ + (x² − ν²) f = 0, the coefficient of t^k gives
/// c²(k+1)(k+2) a_{k+2} = −[c(k+1)(2k+1) a_{k+1} + (k² + c² − ν²) a_k + 2c a_{k−1} + a_{k−2}].
fn taylor<const N: usize>(nu: f64, c: f64, f: f64, df: f64) -> [f64; N] {
    let mut a = [0.0; N];
    a[0] = f;
    a[1] = df;
    for k in 0..N - 2 {
        let kf = k as f64;
        let am1 = if k >= 1 { a[k - 1] } else { 0.0 };
        let am2 = if k >= 2 { a[k - 2] } else { 0.0 };
        let rhs = c * (kf + 1.0) * (2.0 * kf + 1.0) * a[k + 1]
            + (kf * kf + c * c - nu * nu) * a[k]
            + 2.0 * c * am1
            + am2;
        a[k + 2] = -rhs / (c * c * (kf + 1.0) * (kf + 2.0));
    }
    a
}

/// J0(x) and J1(x) for 1 ≤ x ≤ 25 by Miller's backward recurrence J_{n−1} = (2n/x) J_n − J_{n+1} from
/// n = x + 60, normalised by J0 + 2 Σ J_{2k} = 1: within 2.2e-16 of 30-digit values on [1, 25] (mpmath),
/// for building the tables.
fn bessel_by_recurrence(x: f64) -> (f64, f64) {
    let top = x as usize + 60;
    let top = top + top % 2;
    let (mut above, mut j) = (0.0, 1e-30); // J_{n+1}, J_n up to a common factor
    let mut j1 = 0.0;
    let mut even = Vec::with_capacity(top / 2 + 1);
    for n in (1..=top).rev() {
        let below = 2.0 * n as f64 / x * j - above;
        above = j;
        j = below; // now J_{n−1}
        if n == 2 {
            j1 = j;
        }
        if n % 2 == 1 && n > 1 {
            even.push(2.0 * j); // J_{n−1}, n − 1 even and > 0
        }
    }
    even.push(j);
    // the normalisation sum, smallest terms first
    let norm: f64 = even.iter().sum();
    (j / norm, j1 / norm)
}

/// J0(x) and J1(x) from the amplitudes P, x·Q of Hankel's expansion (`amp[0..4]` = P0, x·Q0, P1, x·Q1):
/// J_ν = √(2/πx) (P_ν cos χ_ν − Q_ν sin χ_ν), χ0 = x − π/4, χ1 = x − 3π/4.
#[inline(always)]
fn hankel_form(x: f64, inv: f64, p0: f64, xq0: f64, p1: f64, xq1: f64) -> (f64, f64) {
    let (q0, q1) = (xq0 * inv, xq1 * inv);
    let (s, c) = sin_cos(x);
    let r = std::f64::consts::FRAC_1_SQRT_2;
    let (c0, s0) = ((c + s) * r, (s - c) * r);
    let (c1, s1) = ((s - c) * r, -(s + c) * r);
    let amp = (2.0 / std::f64::consts::PI * inv).sqrt();
    (amp * (p0 * c0 - q0 * s0), amp * (p1 * c1 - q1 * s1))
}

fn tables() -> &'static BesselTables {
    static T: OnceLock<BesselTables> = OnceLock::new();
    T.get_or_init(|| {
        let (p0, q0) = hankel_coefficients(0.0);
        let (p1, q1) = hankel_coefficients(1.0);
        // Σ_{k≥1} c_k y^k: the part of P or x·Q beyond its leading constant, y = 1/x²
        let tail = |c: &[f64; HANKEL_TERMS], y: f64| {
            c[1..].iter().rev().fold(0.0, |acc, ck| (acc + ck) * y)
        };
        // the evaluation table: Taylor polynomials about the centres of eighth-unit intervals, seeded by
        // Miller's recurrence below 25 and by the 20-term Hankel series above (within 1e-16 there)
        let n_fine = ((BESSEL_ASYMPTOTIC_FROM - 1.0) * FINE_PER_UNIT).round() as usize;
        let fine = (0..n_fine)
            .map(|k| {
                let c = 1.0 + (k as f64 + 0.5) / FINE_PER_UNIT;
                let (j0, j1) = if c < MILLER_BELOW {
                    bessel_by_recurrence(c)
                } else {
                    let inv = 1.0 / c;
                    let y = inv * inv;
                    hankel_form(
                        c,
                        inv,
                        1.0 + tail(&p0, y),
                        q0[0] + tail(&q0, y),
                        1.0 + tail(&p1, y),
                        q1[0] + tail(&q1, y),
                    )
                };
                // J0′ = −J1, J1′ = J0 − J1/x
                let (t0, t1): ([f64; FINE_TERMS], [f64; FINE_TERMS]) =
                    (taylor(0.0, c, j0, -j1), taylor(1.0, c, j1, j0 - j1 / c));
                let unit = |n: usize| FINE_PER_UNIT.powi(-(n as i32)); // exact: a power of two
                std::array::from_fn(|n| [t0[n] * unit(n), t1[n] * unit(n)])
            })
            .collect();
        // the large-x amplitudes from the asymptotic series, fitted in v = (X/x)² on [0, 1] (u = 2v − 1),
        // X = BESSEL_ASYMPTOTIC_FROM
        let fit = |c: &[f64; HANKEL_TERMS]| {
            let x2 = BESSEL_ASYMPTOTIC_FROM * BESSEL_ASYMPTOTIC_FROM;
            let ch: [f64; ASYM_TERMS] =
                chebyshev_fit(2 * ASYM_TERMS, |u| tail(c, 0.5 * (u + 1.0) / x2));
            chebyshev_to_power(&ch, 2.0, -1.0)
        };
        BesselTables {
            fine,
            asym: {
                let f = [fit(&p0), fit(&q0), fit(&p1), fit(&q1)];
                std::array::from_fn(|n| [f[0][n], f[1][n], f[2][n], f[3][n]])
            },
        }
    })
}

/// L polynomials in the same t by Horner's rule, s ← s·t + c_k lane by lane (each lane the same operations
/// as its own scalar chain, so the same bits, evaluated as vector chains); `c[n][lane]` is the coefficient
/// of t^n (N is a constant: unrolled).
#[inline(always)]
fn horner_lanes<const L: usize, const N: usize>(c: &[[f64; L]; N], t: f64) -> [f64; L] {
    let mut s = c[N - 1];
    for ck in c[..N - 1].iter().rev() {
        for (sl, cl) in s.iter_mut().zip(ck) {
            *sl = *sl * t + cl;
        }
    }
    s
}

/// c₀ + c₁·t, lane by lane.
#[inline(always)]
fn pair<const L: usize>(c0: &[f64; L], c1: &[f64; L], t: f64) -> [f64; L] {
    std::array::from_fn(|l| c0[l] + c1[l] * t)
}

/// L polynomials of degree 8 (or, [`estrin10`], 9) in the same t by Estrin's scheme: the coefficients
/// paired as c₂ᵢ + c₂ᵢ₊₁·t, those paired with t², then with t⁴, the last coefficient added times t⁸, lane
/// by lane. The dependency chain is four multiply-adds deep, not eight or nine as in Horner's rule
/// ([`horner_lanes`]), so that the node loops, which evaluate one polynomial per node, are less bound
/// by its latency; for |t| ≤ 1 and decreasing coefficients it rounds about as well as Horner's rule
/// (the results differ from it in the last bit or two). `c[n][lane]` is the coefficient of tⁿ.
#[inline(always)]
fn estrin9<const L: usize>(c: &[[f64; L]; 9], t: f64) -> [f64; L] {
    let t2 = t * t;
    let t4 = t2 * t2;
    let (q0, q1) = (pair(&c[0], &c[1], t), pair(&c[2], &c[3], t));
    let (q2, q3) = (pair(&c[4], &c[5], t), pair(&c[6], &c[7], t));
    let (r0, r1) = (pair(&q0, &q1, t2), pair(&q2, &q3, t2));
    let s = pair(&r0, &r1, t4);
    pair(&s, &c[8], t4 * t4)
}

/// [`estrin9`] for degree 9: the last pair (c₈ + c₉·t) added times t⁸.
#[inline(always)]
fn estrin10<const L: usize>(c: &[[f64; L]; 10], t: f64) -> [f64; L] {
    let t2 = t * t;
    let t4 = t2 * t2;
    let (q0, q1) = (pair(&c[0], &c[1], t), pair(&c[2], &c[3], t));
    let (q2, q3) = (pair(&c[4], &c[5], t), pair(&c[6], &c[7], t));
    let q4 = pair(&c[8], &c[9], t);
    let (r0, r1) = (pair(&q0, &q1, t2), pair(&q2, &q3, t2));
    let s = pair(&r0, &r1, t4);
    pair(&s, &q4, t4 * t4)
}

/// Power-series coefficients in y = x²/4, `[J0, J1/x]` lanes: J0 = Σ (−y)^k/(k!)², J1/x = ½ Σ (−y)^k/(k!(k+1)!),
/// k < 10 (the first terms left out are below 1e-19 for |x| ≤ 1).
const SMALL_SERIES: [[f64; 2]; 10] = {
    let mut c = [[0.0; 2]; 10];
    let (mut t0, mut t1) = (1.0, 0.5);
    let mut k = 0;
    while k < 10 {
        c[k] = [t0, t1];
        let kf = (k + 1) as f64;
        t0 = -t0 / (kf * kf);
        t1 = -t1 / (kf * (kf + 1.0));
        k += 1;
    }
    c
};

/// Power series of J0(x) and J1(x)/x for |x| ≤ 1 (one Horner chain of two lanes).
#[inline]
fn small_series(x: f64) -> (f64, f64) {
    let y = 0.25 * x * x;
    let [j0, j1x] = estrin10(&SMALL_SERIES, y);
    (j0, j1x)
}

/// 1.5·2⁵²: adding it to |v| < 2⁵¹ rounds v to an integer held in the low bits of the sum's mantissa.
const ROUND_MAGIC: f64 = 6_755_399_441_055_744.0;

/// Up to this x, J0 and J1 come from their power series ([`BesselPieces::series`]).
pub(crate) const BESSEL_SERIES_TO: f64 = 1.0;
/// The table's intervals per unit of x ([`BesselPieces::table_eighths`] takes 8x).
pub(crate) const BESSEL_TABLE_PER_UNIT: f64 = FINE_PER_UNIT;

/// The three evaluations of J0(x), J1(x) and J1(x)/x for x ≥ 0, each for its own range: the power series
/// for x ≤ [`BESSEL_SERIES_TO`], the eighth-unit polynomials on (1, [`BESSEL_ASYMPTOTIC_FROM`]), the Hankel
/// amplitudes fitted in (64/x)² from there. [`bessel_j0_j1`] and the others pick one by x; the solver's node
/// loops, whose x = m·r increase along a grid, run each over its own run of nodes (no choice per node).
#[derive(Clone, Copy)]
pub(crate) struct BesselPieces {
    t: &'static BesselTables,
}

impl BesselPieces {
    /// The pieces, with the tables built on first use.
    #[inline]
    pub(crate) fn get() -> BesselPieces {
        BesselPieces { t: tables() }
    }

    /// The power series, |x| ≤ [`BESSEL_SERIES_TO`].
    #[inline(always)]
    pub(crate) fn series(x: f64) -> (f64, f64, f64) {
        let (j0, j1x) = small_series(x);
        (j0, j1x * x, j1x)
    }

    /// The eighth-unit Taylor polynomials, [`BESSEL_SERIES_TO`] < x < [`BESSEL_ASYMPTOTIC_FROM`].
    #[inline(always)]
    pub(crate) fn table(self, x: f64) -> (f64, f64, f64) {
        self.table_eighths(x * FINE_PER_UNIT)
    }

    /// [`BesselPieces::table`] of x = `x8`/8, for a caller that has 8x at the cost of x: m·(8r) is
    /// 8·(m·r) to the bit (scaling by a power of two commutes with rounding), a product less per node.
    #[inline(always)]
    pub(crate) fn table_eighths(self, x8: f64) -> (f64, f64, f64) {
        let x = x8 * (1.0 / FINE_PER_UNIT); // exact
        // the interval: k = round(u), u = (x − 1)·8 − 1/2 = 8x − 8.5 (exact: 8x and u lie on the grid of
        // 8x's last bit, 8.5 on a coarser one), by adding 1.5·2⁵² (the integer lands in the low mantissa
        // bits; no float-to-integer conversion). At an interval boundary either neighbour may be
        // chosen, and both reach it (|e| ≤ 1/2).
        let u = x8 - (FINE_PER_UNIT + 0.5);
        let y = u + ROUND_MAGIC;
        let kf = y - ROUND_MAGIC; // exact
        let k = (y.to_bits() & 0xffff_ffff) as usize;
        // e = 8 (x − c_k), exact
        let [j0, j1] = estrin9(&self.t.fine[k], u - kf);
        (j0, j1, j1 / x)
    }

    /// Hankel's expansion with the fitted amplitudes, x ≥ [`BESSEL_ASYMPTOTIC_FROM`].
    #[inline(always)]
    pub(crate) fn hankel(self, x: f64) -> (f64, f64, f64) {
        let inv = 1.0 / x;
        let v = (BESSEL_ASYMPTOTIC_FROM * BESSEL_ASYMPTOTIC_FROM) * (inv * inv);
        let a = horner_lanes(&self.t.asym, v);
        let (j0, j1) = hankel_form(x, inv, 1.0 + a[0], a[1] - 0.125, 1.0 + a[2], a[3] + 0.375);
        (j0, j1, j1 * inv)
    }
}

/// J0(x), J1(x) and J1(x)/x for x ≥ 0, from the piece of [`BesselPieces`] that serves x.
#[inline(always)]
fn j0_j1_j1x(x: f64) -> (f64, f64, f64) {
    if x <= BESSEL_SERIES_TO {
        return BesselPieces::series(x);
    }
    let p = BesselPieces::get();
    if x < BESSEL_ASYMPTOTIC_FROM {
        p.table(x)
    } else {
        p.hankel(x)
    }
}

/// J0(x) and J1(x), accurate to about 3e-16 absolute (series below 1, piecewise polynomials on [1, 64),
/// Hankel's asymptotic amplitudes above).
#[inline]
pub fn bessel_j0_j1(x: f64) -> (f64, f64) {
    let (j0, j1, _) = j0_j1_j1x(x.abs());
    (j0, if x < 0.0 { -j1 } else { j1 })
}

/// π/2 in three parts (Cody–Waite): the first two have 33 significant bits, so k·part is exact for k < 2²⁰,
/// and their sum is π/2 to about 2⁻¹²⁰ (split from a 300-bit π with mpmath: c1 = ⌊2³² π/2⌋/2³², c2 the next
/// 33 bits, c3 the rest rounded).
const PIO2_1: f64 = f64::from_bits(0x3ff921fb54400000); // 1.5707963267341256
const PIO2_2: f64 = f64::from_bits(0x3dd0b4611a600000); // 6.077100506303966e-11
const PIO2_3: f64 = f64::from_bits(0x3ba3198a2e037073); // 2.0222662487959506e-21
/// Below this, k = round(x·2/π) < 2²⁰ and the reduction is exact to the last part.
const SIN_COS_REDUCED_BELOW: f64 = 1.0e6;

/// sin x and cos x with one shared range reduction, for the Hankel expansion (x ≥ 25): x = k π/2 + r with
/// |r| ≤ π/4, then the Taylor series of sin r (to r¹⁷) and cos r (to r¹⁸), whose first omitted terms are below
/// 1e-19 on |r| ≤ π/4; within about an ulp of `f64::sin_cos` (tested). Beyond 1e6 it defers to `f64::sin_cos`.
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() >= SIN_COS_REDUCED_BELOW {
        return x.sin_cos();
    }
    // k = x·2/π rounded to an integer by adding 1.5·2⁵² (its low mantissa bits give the quadrant; a tie
    // goes to the even neighbour, and either leaves |r| ≤ π/4)
    let y = x * std::f64::consts::FRAC_2_PI + ROUND_MAGIC;
    let k = y - ROUND_MAGIC; // exact
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_3;
    let z = r * r;
    // 1/n! for odd n = 3..17 and even n = 4..18, signs alternating
    let sp = -1.0 / 6.0
        + z * (1.0 / 120.0
            + z * (-1.0 / 5040.0
                + z * (1.0 / 362880.0
                    + z * (-1.0 / 39916800.0
                        + z * (1.0 / 6227020800.0
                            + z * (-1.0 / 1307674368000.0 + z * (1.0 / 355687428096000.0)))))));
    let cp = 1.0 / 24.0
        + z * (-1.0 / 720.0
            + z * (1.0 / 40320.0
                + z * (-1.0 / 3628800.0
                    + z * (1.0 / 479001600.0
                        + z * (-1.0 / 87178291200.0
                            + z * (1.0 / 20922789888000.0 + z * (-1.0 / 6402373705728000.0)))))));
    let sr = r + r * z * sp;
    let cr = 1.0 - 0.5 * z + z * z * cp;
    match y.to_bits() & 3 {
        0 => (sr, cr),
        1 => (cr, -sr),
        2 => (-sr, -cr),
        _ => (-cr, sr),
    }
}

/// J0(x), J1(x) and J1(x)/x together (x ≥ 0), the last finite at x = 0 (limit 1/2).
#[inline]
pub fn bessel_j0_j1_j1x(x: f64) -> (f64, f64, f64) {
    let (j0, j1, j1x) = j0_j1_j1x(x.abs());
    (j0, if x < 0.0 { -j1 } else { j1 }, j1x)
}

/// J1(x)/x, finite at x = 0 (limit 1/2).
#[inline]
pub fn bessel_j1_over_x(x: f64) -> f64 {
    j0_j1_j1x(x.abs()).2
}

/// Below this |x|, [`cosh_sinh`] sums Taylor series (the centred basis of the layer kernel has |x| < 1/2).
const COSH_SINH_SERIES_BELOW: f64 = 0.5;

/// cosh x and sinh x together: for |x| ≤ 1/2 their Taylor series (to x¹⁶ and x¹⁵, first omitted terms
/// below 1e-20), else `f64::cosh`, `f64::sinh`; within 0.6 ulp on [−1/2, 1/2] (tested).
#[inline]
pub(crate) fn cosh_sinh(x: f64) -> (f64, f64) {
    if x.abs() > COSH_SINH_SERIES_BELOW {
        return (x.cosh(), x.sinh());
    }
    let z = x * x;
    // 1/n! for even n = 4..16 and odd n = 3..15
    let cp = 1.0 / 24.0
        + z * (1.0 / 720.0
            + z * (1.0 / 40320.0
                + z * (1.0 / 3628800.0
                    + z * (1.0 / 479001600.0
                        + z * (1.0 / 87178291200.0 + z * (1.0 / 20922789888000.0))))));
    let sp = 1.0 / 6.0
        + z * (1.0 / 120.0
            + z * (1.0 / 5040.0
                + z * (1.0 / 362880.0
                    + z * (1.0 / 39916800.0
                        + z * (1.0 / 6227020800.0 + z * (1.0 / 1307674368000.0))))));
    // the small parts first, so that each result is rounded once after them
    (1.0 + (0.5 * z + z * z * cp), x + x * z * sp)
}

/// The first `n` positive zeros of J0 (McMahon's expansion refined by Newton's method).
pub fn bessel_j0_zeros(n: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(n);
    for k in 1..=n {
        let beta = (k as f64 - 0.25) * std::f64::consts::PI;
        let b8 = 8.0 * beta;
        let mut x = beta + 1.0 / b8 - 124.0 / (3.0 * b8.powi(3)) + 120928.0 / (15.0 * b8.powi(5));
        for _ in 0..4 {
            let (j0, j1) = bessel_j0_j1(x);
            // d/dx J0 = −J1
            x += j0 / j1;
        }
        out.push(x);
    }
    out
}

// ---------------------------------------------------------------------------------------------------------
// Gauss–Legendre
// ---------------------------------------------------------------------------------------------------------

/// Nodes and weights of the n-point Gauss–Legendre rule on [−1, 1], nodes ascending.
pub fn gauss_legendre(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    let nf = n as f64;
    for i in 0..n.div_ceil(2) {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (nf + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let kf = k as f64;
                let p2 = ((2.0 * kf - 1.0) * z * p1 - (kf - 1.0) * p0) / kf;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pn1 = if n == 0 { 0.0 } else { p0 };
            dp = nf * (z * pn - pn1) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = -z;
        x[n - 1 - i] = z;
        let wi = 2.0 / ((1.0 - z * z) * dp * dp);
        w[i] = wi;
        w[n - 1 - i] = wi;
    }
    (x, w)
}

// ---------------------------------------------------------------------------------------------------------
// Carlson symmetric elliptic integrals and the complete integrals built from them
// ---------------------------------------------------------------------------------------------------------

/// Relative accuracy target of the duplication algorithms (Carlson 1995, Numer. Algorithms 10:13-26).
const CARLSON_R: f64 = 1e-16;

/// R_C(x, y) = ½ ∫_0^∞ (t+x)^{-1/2} (t+y)^{-1} dt, for x ≥ 0, y > 0.
pub fn carlson_rc(x: f64, y: f64) -> f64 {
    if x == y {
        return 1.0 / x.sqrt();
    }
    if x < y {
        let r = (x / y).sqrt();
        r.acos() / (y - x).sqrt()
    } else {
        let r = (x / y).sqrt();
        r.acosh() / (x - y).sqrt()
    }
}

/// R_C(1, 1 + e) for e > −1, without cancellation when e is small.
fn carlson_rc_one_plus(e: f64) -> f64 {
    if e.abs() < 1e-3 {
        // Σ (−e)^k / (2k+1)
        let mut s = 0.0;
        let mut t = 1.0;
        for k in 0..8 {
            s += t / (2 * k + 1) as f64;
            t *= -e;
        }
        s
    } else if e > 0.0 {
        let r = e.sqrt();
        r.atan() / r
    } else {
        let r = (-e).sqrt();
        r.atanh() / r
    }
}

/// R_F(x, y, z) = ½ ∫_0^∞ [(t+x)(t+y)(t+z)]^{-1/2} dt, for x, y, z ≥ 0, at most one of them zero.
pub fn carlson_rf(x: f64, y: f64, z: f64) -> f64 {
    let (mut x, mut y, mut z) = (x, y, z);
    let a0 = (x + y + z) / 3.0;
    let q =
        (3.0 * CARLSON_R).powf(-1.0 / 6.0) * (a0 - x).abs().max((a0 - y).abs()).max((a0 - z).abs());
    let mut a = a0;
    let mut f = 1.0; // 4^-n
    while f * q >= a.abs() {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lam = sx * sy + sy * sz + sz * sx;
        x = 0.25 * (x + lam);
        y = 0.25 * (y + lam);
        z = 0.25 * (z + lam);
        a = 0.25 * (a + lam);
        f *= 0.25;
    }
    // (A0 − x0)/(4^n A_n) = (A_n − x_n)/A_n, since differences shrink by 4 at each duplication.
    let xn = (a - x) / a;
    let yn = (a - y) / a;
    let zn = -(xn + yn);
    let e2 = xn * yn - zn * zn;
    let e3 = xn * yn * zn;
    (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0) / a.sqrt()
}

/// R_D(x, y, z) = R_J(x, y, z, z), for x, y ≥ 0 (at most one zero), z > 0.
pub fn carlson_rd(x: f64, y: f64, z: f64) -> f64 {
    let (mut x, mut y, mut z) = (x, y, z);
    let a0 = (x + y + 3.0 * z) / 5.0;
    let q = (0.25 * CARLSON_R).powf(-1.0 / 6.0)
        * (a0 - x).abs().max((a0 - y).abs()).max((a0 - z).abs());
    let mut a = a0;
    let mut f = 1.0;
    let mut sum = 0.0;
    while f * q >= a.abs() {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lam = sx * sy + sy * sz + sz * sx;
        sum += f / (sz * (z + lam));
        x = 0.25 * (x + lam);
        y = 0.25 * (y + lam);
        z = 0.25 * (z + lam);
        a = 0.25 * (a + lam);
        f *= 0.25;
    }
    let xn = (a - x) / a;
    let yn = (a - y) / a;
    let zn = -(xn + yn) / 3.0;
    let xy = xn * yn;
    let z2 = zn * zn;
    let e2 = xy - 6.0 * z2;
    let e3 = (3.0 * xy - 8.0 * z2) * zn;
    let e4 = 3.0 * (xy - z2) * z2;
    let e5 = xy * z2 * zn;
    let series = 1.0 - 3.0 * e2 / 14.0 + e3 / 6.0 + 9.0 * e2 * e2 / 88.0
        - 3.0 * e4 / 22.0
        - 9.0 * e2 * e3 / 52.0
        + 3.0 * e5 / 26.0;
    f * series / (a * a.sqrt()) + 3.0 * sum
}

/// R_J(x, y, z, p) for x, y, z ≥ 0 (at most one zero) and p > 0.
pub fn carlson_rj(x: f64, y: f64, z: f64, p: f64) -> f64 {
    let (mut x, mut y, mut z, mut p) = (x, y, z, p);
    let a0 = (x + y + z + 2.0 * p) / 5.0;
    let delta = (p - x) * (p - y) * (p - z);
    let q = (0.25 * CARLSON_R).powf(-1.0 / 6.0)
        * (a0 - x)
            .abs()
            .max((a0 - y).abs())
            .max((a0 - z).abs())
            .max((a0 - p).abs());
    let mut a = a0;
    let mut f = 1.0;
    let mut f3 = 1.0; // 4^-3n
    let mut sum = 0.0;
    while f * q >= a.abs() {
        let (sx, sy, sz, sp) = (x.sqrt(), y.sqrt(), z.sqrt(), p.sqrt());
        let lam = sx * sy + sy * sz + sz * sx;
        let d = (sp + sx) * (sp + sy) * (sp + sz);
        let e = f3 * delta / (d * d);
        sum += f * carlson_rc_one_plus(e) / d;
        x = 0.25 * (x + lam);
        y = 0.25 * (y + lam);
        z = 0.25 * (z + lam);
        p = 0.25 * (p + lam);
        a = 0.25 * (a + lam);
        f *= 0.25;
        f3 *= 1.0 / 64.0;
    }
    let xn = (a - x) / a;
    let yn = (a - y) / a;
    let zn = (a - z) / a;
    let pn = -(xn + yn + zn) / 2.0;
    let e2 = xn * yn + xn * zn + yn * zn - 3.0 * pn * pn;
    let e3 = xn * yn * zn + 2.0 * e2 * pn + 4.0 * pn * pn * pn;
    let e4 = (2.0 * xn * yn * zn + e2 * pn + 3.0 * pn * pn * pn) * pn;
    let e5 = xn * yn * zn * pn * pn;
    let series = 1.0 - 3.0 * e2 / 14.0 + e3 / 6.0 + 9.0 * e2 * e2 / 88.0
        - 3.0 * e4 / 22.0
        - 9.0 * e2 * e3 / 52.0
        + 3.0 * e5 / 26.0;
    f * series / (a * a.sqrt()) + 6.0 * sum
}

/// Complete elliptic integrals for parameter m = k², given also the complementary parameter m1 = 1 − m
/// (passed separately so that it keeps its relative accuracy when m → 1).
#[derive(Clone, Copy, Debug)]
pub struct CompleteElliptic {
    /// K(m), first kind.
    pub k: f64,
    /// E(m), second kind.
    pub e: f64,
    /// D(m) = (K − E)/m.
    pub d: f64,
}

/// K, E and D = (K − E)/m from Carlson's R_F and R_D; `m1` = 1 − m must be > 0.
pub fn complete_elliptic(m: f64, m1: f64) -> CompleteElliptic {
    let k = carlson_rf(0.0, m1, 1.0);
    let d = carlson_rd(0.0, m1, 1.0) / 3.0;
    CompleteElliptic { k, e: k - m * d, d }
}

/// Π(n, m) = ∫_0^{π/2} dθ / ((1 − n sin²θ) √(1 − m sin²θ)) for n < 1, given n1 = 1 − n > 0 and m1 = 1 − m.
pub fn complete_elliptic_third(n: f64, n1: f64, m1: f64) -> f64 {
    carlson_rf(0.0, m1, 1.0) + n / 3.0 * carlson_rj(0.0, m1, 1.0, n1)
}

/// Δ̃(m) = (4D − 2K)/m, which tends to π/8 as m → 0; computed from its power series for small m so that
/// the near-axis half-space functions keep full relative accuracy.
pub fn delta_tilde(m: f64, ell: &CompleteElliptic) -> f64 {
    if m < 0.1 {
        // K = (π/2) Σ a_n m^n, a_n = [(1/2)_n/n!]²; 4D − 2K = π Σ_{n≥1} [2 a_{n+1}(2n+2)/(2n+1) − a_n] m^n.
        let mut a = 1.0; // a_0
        let mut s = 0.0;
        let mut mp = 1.0; // m^{n-1}
        for n in 0..40 {
            let nf = n as f64;
            let a_next = a * ((2.0 * nf + 1.0) / (2.0 * nf + 2.0)).powi(2);
            if n >= 1 {
                let c = 2.0 * a_next * (2.0 * nf + 2.0) / (2.0 * nf + 1.0) - a;
                let term = c * mp;
                s += term;
                mp *= m;
                if term.abs() < 1e-18 * s.abs() {
                    break;
                }
            }
            a = a_next;
        }
        std::f64::consts::PI * s
    } else {
        (4.0 * ell.d - 2.0 * ell.k) / m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn bessel_matches_integral_representation() {
        let mut x = 0.0;
        let mut worst: f64 = 0.0;
        while x < 30.0 {
            let (j0, j1) = bessel_j0_j1(x);
            worst = worst.max((j0 - bessel_by_integral(0, x)).abs());
            worst = worst.max((j1 - bessel_by_integral(1, x)).abs());
            x += 0.0137;
        }
        assert!(worst < 2e-15, "worst abs error {worst:e}");
    }

    #[test]
    fn bessel_asymptotic_range() {
        for &x in &[
            25.0, 26.0, 34.9, 35.0, 40.0, 59.9, 60.0, 61.0, 100.0, 1234.5, 4321.0,
        ] {
            let (j0, j1) = bessel_j0_j1(x);
            let (r0, r1) = (bessel_by_integral(0, x), bessel_by_integral(1, x));
            // the reference sums N ~ 1.5x terms, so its own rounding grows like sqrt(N)·1e-16
            let tol = 2e-15 * (1.0 + (x / 25.0).sqrt());
            assert!(
                (j0 - r0).abs() < tol && (j1 - r1).abs() < tol,
                "x={x}: {j0} {r0} / {j1} {r1}"
            );
        }
        // continuity at the switch to the asymptotic form
        let a = bessel_j0_j1(BESSEL_ASYMPTOTIC_FROM - 1e-12);
        let b = bessel_j0_j1(BESSEL_ASYMPTOTIC_FROM + 1e-12);
        assert!((a.0 - b.0).abs() < 2e-15 + 2e-12 && (a.1 - b.1).abs() < 2e-15 + 2e-12);
        assert!((bessel_j1_over_x(1e-9) - 0.5).abs() < 1e-18);
    }

    #[test]
    fn shared_reduction_sin_cos_matches_std() {
        // within an ulp or so of 1 (the absolute accuracy the Hankel expansion needs), over the range it serves
        let mut worst: f64 = 0.0;
        let mut x: f64 = 25.0;
        while x < 2.0e6 {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
            x = x * 1.000_03 + 0.001;
        }
        for k in 16..200_000 {
            // near multiples of π/2, where the reduction cancels most
            let x = k as f64 * std::f64::consts::FRAC_PI_2;
            for d in [-1e-9, 0.0, 1e-9] {
                let (s, c) = sin_cos(x + d);
                let (s0, c0) = (x + d).sin_cos();
                worst = worst.max((s - s0).abs()).max((c - c0).abs());
            }
        }
        assert!(worst <= 2.3e-16, "worst abs difference {worst:e}");
    }

    #[test]
    fn bessel_matches_high_precision_values() {
        // J0, J1 to 30 digits (mpmath 1.3, mp.dps = 30), rounded to f64: every branch and both switches
        let table = [
            (0.3, 0.9776262465382961, 0.148318816273104),
            (0.999, 0.7656375745159795, 0.43972527610888246),
            (1.0001, 0.7651536798737107, 0.440083098829241),
            (1.25001, 0.6459009790268118, 0.5106256343759631),
            (2.5, -0.048383776468198, 0.49709410246427405),
            (7.77, 0.221362201866217, 0.1955697370919988),
            (13.1, 0.21288819752206037, -0.04885247333422378),
            (18.2654, 0.0360597203982815, -0.18222276903097326),
            (24.9951, 0.09565135355414865, -0.125845069608833),
            (25.0001, 0.09627931779449196, -0.12534012089548935),
            (33.3, 0.06333848594752126, 0.12386214790148009),
            (61.0, -0.08853714630150045, -0.051690235942420434),
            (250.5, -0.0021425350229667415, -0.05037104019052766),
            (1234.5, -0.013550379618035721, 0.0182175083373925),
        ];
        for (x, r0, r1) in table {
            let (j0, j1) = bessel_j0_j1(x);
            assert!(
                (j0 - r0).abs() <= 3e-16 && (j1 - r1).abs() <= 3e-16,
                "x={x}: {j0} vs {r0}, {j1} vs {r1}"
            );
            let (k0, k1, k1x) = bessel_j0_j1_j1x(x);
            assert!(k0 == j0 && k1 == j1 && (k1x - r1 / x).abs() <= 3e-16 / x);
        }
    }

    #[test]
    fn cosh_sinh_matches_std_and_high_precision() {
        // within 0.6 ulp of 40-digit values on (−0.5, 0.5] (mpmath, 20000 points; glibc's cosh and sinh
        // are off by up to 0.8 and 1.7 ulp there), so within 2.5 ulp of `f64::cosh`, `f64::sinh`
        let (mut worst_c, mut worst_s): (f64, f64) = (0.0, 0.0);
        for i in -5000..=5000 {
            let x = i as f64 * 1.0e-4 + 1.0e-7;
            let (c, s) = cosh_sinh(x);
            worst_c = worst_c.max((c - x.cosh()).abs() / x.cosh());
            worst_s = worst_s.max((s - x.sinh()).abs() / x.sinh().abs());
        }
        assert!(
            worst_c <= 5.6e-16 && worst_s <= 5.6e-16,
            "{worst_c:e} {worst_s:e}"
        );
        let table = [
            (-0.49, 1.1224713070698975, -0.5098449128854814),
            (-0.3, 1.0453385141288605, -0.3045202934471426),
            (-0.0123, 1.0000756459536992, -0.012300310146846096),
            (1e-05, 1.00000000005, 1.0000000000166668e-05),
            (0.0777, 1.0030201640086007, 0.07777820650953644),
            (0.25, 1.0314130998795732, 0.2526123168081683),
            (0.4999, 1.1275738613138744, 0.5209825455025153),
        ];
        for (x, rc, rs) in table {
            let (c, s) = cosh_sinh(x);
            assert!((c - rc).abs() <= f64::EPSILON * rc, "{x}: {c} vs {rc}");
            assert!(
                (s - rs).abs() <= f64::EPSILON * rs.abs(),
                "{x}: {s} vs {rs}"
            );
        }
        assert_eq!(cosh_sinh(3.0), (3.0f64.cosh(), 3.0f64.sinh()));
    }

    #[test]
    fn estrin_matches_horner() {
        // the table and the series by Estrin's scheme against the same polynomials by Horner's rule:
        // within two units of 2⁻⁵³ (J0, J1 ≤ 1)
        let p = BesselPieces::get();
        let (mut worst, mut worst_series): (f64, f64) = (0.0, 0.0);
        let mut x: f64 = 1.0 + 1e-9;
        while x < BESSEL_ASYMPTOTIC_FROM {
            let x8 = x * FINE_PER_UNIT;
            let u = x8 - (FINE_PER_UNIT + 0.5);
            let y = u + ROUND_MAGIC;
            let kf = y - ROUND_MAGIC;
            let k = (y.to_bits() & 0xffff_ffff) as usize;
            let h = horner_lanes(&p.t.fine[k], u - kf);
            let (j0, j1, _) = p.table_eighths(x8);
            worst = worst.max((j0 - h[0]).abs()).max((j1 - h[1]).abs());
            x += 0.000_37;
        }
        let mut x: f64 = 0.0;
        while x <= BESSEL_SERIES_TO {
            let h = horner_lanes(&SMALL_SERIES, 0.25 * x * x);
            let (j0, _, j1x) = BesselPieces::series(x);
            worst_series = worst_series.max((j0 - h[0]).abs()).max((j1x - h[1]).abs());
            x += 0.000_013;
        }
        assert!(
            worst <= 2.3e-16 && worst_series <= 2.3e-16,
            "{worst:e} {worst_series:e}"
        );
    }

    #[test]
    fn j0_zeros() {
        let z = bessel_j0_zeros(5);
        let known = [
            2.404825557695773,
            5.520078110286311,
            8.653727912911013,
            11.79153443901428,
            14.93091770848779,
        ];
        for (a, b) in z.iter().zip(known) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
    }

    #[test]
    fn gauss_legendre_integrates_polynomials() {
        let (x, w) = gauss_legendre(8);
        let s: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(14)).sum();
        assert!((s - 2.0 / 15.0).abs() < 1e-15);
        let s: f64 = w.iter().sum();
        assert!((s - 2.0).abs() < 1e-14);
    }

    fn agm_k_e(m: f64) -> (f64, f64) {
        // K = π/(2 AGM(1, k')), E via the Gauss sum
        let mut a = 1.0;
        let mut b = (1.0 - m).sqrt();
        let mut c2sum = 0.5 * m; // Σ 2^{n-1} c_n², c_0² = m
        let mut pow = 0.5;
        for _ in 0..30 {
            let an = 0.5 * (a + b);
            let bn = (a * b).sqrt();
            let cn = 0.5 * (a - b);
            pow *= 2.0;
            c2sum += pow * cn * cn;
            a = an;
            b = bn;
        }
        let k = PI / (2.0 * a);
        (k, k * (1.0 - c2sum))
    }

    #[test]
    fn complete_elliptic_matches_agm() {
        for &m in &[0.0, 1e-8, 0.1, 0.5, 0.9, 0.999999] {
            let ce = complete_elliptic(m, 1.0 - m);
            let (k, e) = agm_k_e(m);
            assert!((ce.k - k).abs() < 1e-14 * k, "K({m}) {} vs {k}", ce.k);
            assert!(
                (ce.e - e).abs() < 1e-14 * e.max(1.0),
                "E({m}) {} vs {e}",
                ce.e
            );
        }
    }

    #[test]
    fn third_kind_matches_quadrature() {
        let (x, w) = gauss_legendre(64);
        for &(n, m) in &[(0.3, 0.2), (0.9, 0.5), (0.5, 0.0), (0.99, 0.98)] {
            // ∫_0^{π/2}; integrand is smooth for these n, m
            let mut s = 0.0;
            for (xi, wi) in x.iter().zip(&w) {
                let t = 0.25 * PI * (xi + 1.0);
                let s2 = t.sin().powi(2);
                s += wi * 0.25 * PI / ((1.0 - n * s2) * (1.0 - m * s2).sqrt());
            }
            let p = complete_elliptic_third(n, 1.0 - n, 1.0 - m);
            assert!((p - s).abs() < 1e-12 * s, "Pi({n},{m}) {p} vs {s}");
        }
    }

    #[test]
    fn delta_tilde_series_matches_direct() {
        // just below the switch the direct form loses only ~1 digit, so the two must agree closely
        for &m in &[0.05, 0.0999] {
            let ce = complete_elliptic(m, 1.0 - m);
            let series = delta_tilde(m, &ce);
            let direct = (4.0 * ce.d - 2.0 * ce.k) / m;
            assert!((series - direct).abs() < 1e-13, "{series} vs {direct}");
        }
        let ce = complete_elliptic(0.0, 1.0);
        assert!((delta_tilde(0.0, &ce) - PI / 8.0).abs() < 1e-16);
    }
}
