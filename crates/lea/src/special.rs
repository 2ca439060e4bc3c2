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

/// Argument above which the Hankel asymptotic expansion is used.
const BESSEL_ASYMPTOTIC_FROM: f64 = 25.0;
/// Width of the Chebyshev intervals on [1, 25).
const CHEB_WIDTH: f64 = 0.5;
/// Chebyshev coefficients per interval (degree 10 on a half-width of 0.25 reaches ~1e-18).
const CHEB_TERMS: usize = 11;
/// Terms of the Hankel asymptotic series kept (enough for 1e-17 at x = 25).
const HANKEL_TERMS: usize = 14;

struct BesselTables {
    /// `j0[k]`, `j1[k]`: Chebyshev coefficients on [1 + k w, 1 + (k + 1) w], w = [`CHEB_WIDTH`].
    j0: Vec<[f64; CHEB_TERMS]>,
    j1: Vec<[f64; CHEB_TERMS]>,
    /// Hankel asymptotic coefficients a_k(ν) with alternating signs folded in: P = Σ p[k] / x^{2k}, Q = Σ q[k] / x^{2k+1}.
    p0: [f64; HANKEL_TERMS],
    q0: [f64; HANKEL_TERMS],
    p1: [f64; HANKEL_TERMS],
    q1: [f64; HANKEL_TERMS],
}

/// J_n(x) from Bessel's integral J_n(x) = (1/2π) ∫_0^{2π} cos(nτ − x sin τ) dτ by the trapezoidal rule, which
/// converges geometrically for a periodic integrand (error of order J_{N−n}(x), negligible once N > x + 60);
/// used only to build tables and in tests. Accurate to ~1e-15 absolute for moderate x.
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

fn tables() -> &'static BesselTables {
    static T: OnceLock<BesselTables> = OnceLock::new();
    T.get_or_init(|| {
        let n_int = ((BESSEL_ASYMPTOTIC_FROM - 1.0) / CHEB_WIDTH).round() as usize;
        let m = CHEB_TERMS + 4; // collocation nodes
        let mut j0 = Vec::with_capacity(n_int);
        let mut j1 = Vec::with_capacity(n_int);
        for k in 0..n_int {
            let lo = 1.0 + k as f64 * CHEB_WIDTH;
            let mid = lo + 0.5 * CHEB_WIDTH;
            let mut f0 = vec![0.0; m];
            let mut f1 = vec![0.0; m];
            let mut th = vec![0.0; m];
            for i in 0..m {
                let t = std::f64::consts::PI * (i as f64 + 0.5) / m as f64;
                th[i] = t;
                let x = mid + 0.5 * CHEB_WIDTH * t.cos();
                f0[i] = bessel_by_integral(0, x);
                f1[i] = bessel_by_integral(1, x);
            }
            let mut c0 = [0.0; CHEB_TERMS];
            let mut c1 = [0.0; CHEB_TERMS];
            for j in 0..CHEB_TERMS {
                let (mut s0, mut s1) = (0.0, 0.0);
                for i in 0..m {
                    let w = (j as f64 * th[i]).cos();
                    s0 += f0[i] * w;
                    s1 += f1[i] * w;
                }
                c0[j] = 2.0 * s0 / m as f64;
                c1[j] = 2.0 * s1 / m as f64;
            }
            c0[0] *= 0.5;
            c1[0] *= 0.5;
            j0.push(c0);
            j1.push(c1);
        }
        let (p0, q0) = hankel_coefficients(0.0);
        let (p1, q1) = hankel_coefficients(1.0);
        BesselTables {
            j0,
            j1,
            p0,
            q0,
            p1,
            q1,
        }
    })
}

/// Both Chebyshev series at once (two independent recurrences, so they overlap in the pipeline).
#[inline]
fn clenshaw2(c0: &[f64; CHEB_TERMS], c1: &[f64; CHEB_TERMS], t: f64) -> (f64, f64) {
    let (mut a1, mut a2, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0);
    let t2 = 2.0 * t;
    for k in (1..CHEB_TERMS).rev() {
        let a0 = c0[k] + t2 * a1 - a2;
        let b0 = c1[k] + t2 * b1 - b2;
        a2 = a1;
        a1 = a0;
        b2 = b1;
        b1 = b0;
    }
    (c0[0] + t * a1 - a2, c1[0] + t * b1 - b2)
}

/// Power series of J0(x) and J1(x)/x for |x| ≤ 1 (ten terms reach 1e-19).
#[inline]
fn small_series(x: f64) -> (f64, f64) {
    let y = 0.25 * x * x;
    // J0 = Σ (−y)^k/(k!)², J1/x = ½ Σ (−y)^k/(k!(k+1)!)
    let mut t0 = 1.0;
    let mut t1 = 0.5;
    let mut s0 = 1.0;
    let mut s1 = 0.5;
    for k in 1..11 {
        let kf = k as f64;
        t0 *= -y / (kf * kf);
        t1 *= -y / (kf * (kf + 1.0));
        s0 += t0;
        s1 += t1;
    }
    (s0, s1)
}

/// J0(x) and J1(x) for x ≥ 0, accurate to about 1e-15 absolute (series below 1, piecewise Chebyshev on
/// [1, 25], Hankel's asymptotic expansion above).
#[inline]
pub fn bessel_j0_j1(x: f64) -> (f64, f64) {
    let ax = x.abs();
    let sign1 = if x < 0.0 { -1.0 } else { 1.0 };
    if ax <= 1.0 {
        let (j0, j1x) = small_series(ax);
        return (j0, sign1 * j1x * ax);
    }
    let t = tables();
    if ax < BESSEL_ASYMPTOTIC_FROM {
        let k = (((ax - 1.0) / CHEB_WIDTH) as usize).min(t.j0.len() - 1);
        let u = 2.0 * (ax - (1.0 + k as f64 * CHEB_WIDTH)) / CHEB_WIDTH - 1.0;
        let (j0, j1) = clenshaw2(&t.j0[k], &t.j1[k], u);
        return (j0, sign1 * j1);
    }
    let inv = 1.0 / ax;
    let inv2 = inv * inv;
    let (mut p0, mut q0, mut p1, mut q1) = (0.0, 0.0, 0.0, 0.0);
    // fewer terms suffice far out: the first term left out is below 1e-20 (a_14/60^14, a_20/35^20)
    let terms = if ax >= 60.0 {
        7
    } else if ax >= 35.0 {
        10
    } else {
        HANKEL_TERMS
    };
    for k in (0..terms).rev() {
        p0 = p0 * inv2 + t.p0[k];
        q0 = q0 * inv2 + t.q0[k];
        p1 = p1 * inv2 + t.p1[k];
        q1 = q1 * inv2 + t.q1[k];
    }
    q0 *= inv;
    q1 *= inv;
    let (s, c) = sin_cos(ax);
    let r = std::f64::consts::FRAC_1_SQRT_2;
    // χ0 = x − π/4, χ1 = x − 3π/4
    let (c0, s0) = ((c + s) * r, (s - c) * r);
    let (c1, s1) = ((s - c) * r, -(s + c) * r);
    let amp = (2.0 / (std::f64::consts::PI * ax)).sqrt();
    (amp * (p0 * c0 - q0 * s0), sign1 * amp * (p1 * c1 - q1 * s1))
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
    let k = (x * std::f64::consts::FRAC_2_PI).round();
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
    match (k as i64) & 3 {
        0 => (sr, cr),
        1 => (cr, -sr),
        2 => (-sr, -cr),
        _ => (-cr, sr),
    }
}

/// J0(x), J1(x) and J1(x)/x together (x ≥ 0), the last finite at x = 0 (limit 1/2).
#[inline]
pub fn bessel_j0_j1_j1x(x: f64) -> (f64, f64, f64) {
    if x.abs() <= 1.0 {
        let (j0, j1x) = small_series(x.abs());
        (j0, j1x * x, j1x)
    } else {
        let (j0, j1) = bessel_j0_j1(x);
        (j0, j1, j1 / x)
    }
}

/// J1(x)/x, finite at x = 0 (limit 1/2).
#[inline]
pub fn bessel_j1_over_x(x: f64) -> f64 {
    if x.abs() <= 1.0 {
        small_series(x.abs()).1
    } else {
        bessel_j0_j1(x).1 / x
    }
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
