//! The layered solution in Hankel space at one wavenumber m: Burmister's problem for a unit surface pressure
//! mode, solved in a form that never overflows and never loses accuracy as m·h → 0 or → ∞.
//!
//! In each layer the response derives from Love's strain function φ = J0(mr) g(z) with (d²/dz² − m²)² g = 0
//! (Timoshenko & Goodier §135). Writing g = m⁻³ G(mz), the Hankel amplitudes are
//!
//! | field | amplitude (× J0 or J1 of mr) |
//! |---|---|
//! | Ū = 2μ_ref m u_r / … | (μ_ref/μ) G′ (J1) |
//! | W̄ = 2μ_ref m u_z | (μ_ref/μ) [(1−2ν) G″ − 2(1−ν) G] (J0) |
//! | T = τ_rz | ν G″ + (1−ν) G (J1) |
//! | S = σ_z | (1−ν) G‴ − (2−ν) G′ (J0) |
//! | P (σ_r, σ_θ, J0 part) | ν (G‴ − G′) |
//! | Q (σ_r: Q(J0 − J1/mr); σ_θ: Q J1/mr) | G′ |
//!
//! Two bases for G are used per layer: for m·h ≥ 1 the functions that decay away from the layer's top and
//! bottom, e^{−x}, x e^{−x}, e^{−(X−x)}, (X−x) e^{−(X−x)} (x = m·depth in the layer, X = m·h), so that only
//! exp(−m h) ever appears; for m·h < 1 the centred set cosh s, sinh s, s sinh s, s cosh s − sinh s
//! (s = x − X/2), which stays well conditioned as m·h → 0 where the decaying set degenerates. The
//! semi-infinite layer uses e^{−x}, x e^{−x}.
//!
//! The system is solved by an impedance (displacement-to-traction) sweep from the half-space up to the surface
//! and a downward sweep for the coefficients: 2×2 algebra per layer, O(n) in the number of layers, with the
//! reflection of each thick layer expressed through exp(−m h) only. A frictionless interface passes up an
//! impedance with zero shear row.
//!
//! Owns: pure arithmetic, no allocation beyond the output, no `Result`.

use crate::special::cosh_sinh;
use crate::structure::{Interface, Structure};

/// m·h below which a finite layer uses the centred basis.
const CENTRED_BELOW: f64 = 1.0;

pub(crate) const N_FIELDS: usize = 6;
/// Field indices.
pub(crate) const F_U: usize = 0;
pub(crate) const F_W: usize = 1;
pub(crate) const F_T: usize = 2;
pub(crate) const F_S: usize = 3;
pub(crate) const F_P: usize = 4;
pub(crate) const F_Q: usize = 5;

type M2 = [[f64; 2]; 2];
type M4 = [[f64; 4]; 4];
/// [field][generating function][basis function]
type FieldTable = [[[f64; 4]; 4]; N_FIELDS];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Basis {
    Decaying,
    Centred,
    HalfSpace,
}

/// Per-layer constants of a structure (independent of m).
#[derive(Clone, Debug)]
pub(crate) struct LayerConsts {
    pub h: f64,
    pub nu: f64,
    dec: FieldTable,
    cen: FieldTable,
}

/// The derivatives (G, G′, G″, G‴) of each generating function, as coefficients on the basis functions.
fn derivative_tables(centred: bool) -> [[[f64; 4]; 4]; 4] {
    // [generating j][derivative order][basis φ]
    if !centred {
        [
            [
                [1., 0., 0., 0.],
                [-1., 0., 0., 0.],
                [1., 0., 0., 0.],
                [-1., 0., 0., 0.],
            ],
            [
                [0., 1., 0., 0.],
                [1., -1., 0., 0.],
                [-2., 1., 0., 0.],
                [3., -1., 0., 0.],
            ],
            [
                [0., 0., 1., 0.],
                [0., 0., 1., 0.],
                [0., 0., 1., 0.],
                [0., 0., 1., 0.],
            ],
            [
                [0., 0., 0., 1.],
                [0., 0., -1., 1.],
                [0., 0., -2., 1.],
                [0., 0., -3., 1.],
            ],
        ]
    } else {
        // φ = (cosh s, sinh s, s cosh s, s sinh s); F0 = cosh, F1 = sinh, F2 = s sinh, F3 = s cosh − sinh
        [
            [
                [1., 0., 0., 0.],
                [0., 1., 0., 0.],
                [1., 0., 0., 0.],
                [0., 1., 0., 0.],
            ],
            [
                [0., 1., 0., 0.],
                [1., 0., 0., 0.],
                [0., 1., 0., 0.],
                [1., 0., 0., 0.],
            ],
            [
                [0., 0., 0., 1.],
                [0., 1., 1., 0.],
                [2., 0., 0., 1.],
                [0., 3., 1., 0.],
            ],
            [
                [0., -1., 1., 0.],
                [0., 0., 0., 1.],
                [0., 1., 1., 0.],
                [2., 0., 0., 1.],
            ],
        ]
    }
}

fn field_table(nu: f64, ratio: f64, centred: bool) -> FieldTable {
    let d = derivative_tables(centred);
    let mut t = [[[0.0; 4]; 4]; N_FIELDS];
    for j in 0..4 {
        for p in 0..4 {
            let (g, g1, g2, g3) = (d[j][0][p], d[j][1][p], d[j][2][p], d[j][3][p]);
            t[F_U][j][p] = ratio * g1;
            t[F_W][j][p] = ratio * ((1.0 - 2.0 * nu) * g2 - 2.0 * (1.0 - nu) * g);
            t[F_T][j][p] = nu * g2 + (1.0 - nu) * g;
            t[F_S][j][p] = (1.0 - nu) * g3 - (2.0 - nu) * g1;
            t[F_P][j][p] = nu * (g3 - g1);
            t[F_Q][j][p] = g1;
        }
    }
    t
}

impl LayerConsts {
    pub(crate) fn for_structure(s: &Structure) -> Vec<LayerConsts> {
        let mu_ref = s.layers()[0].shear_modulus();
        s.layers()
            .iter()
            .map(|l| {
                let ratio = mu_ref / l.shear_modulus();
                LayerConsts {
                    h: l.thickness,
                    nu: l.poisson,
                    dec: field_table(l.poisson, ratio, false),
                    cen: field_table(l.poisson, ratio, true),
                }
            })
            .collect()
    }
}

/// Coefficients of the six fields on the layer's basis functions at one m.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LayerKernel {
    pub basis: Basis,
    /// `coef[basis function][field]` (basis-major, so that the six fields evaluate as vectors).
    pub coef: [[f64; N_FIELDS]; 4],
    /// exp(−m h) of the layer (0 for the half-space), so that evaluation needs one exponential.
    pub e_h: f64,
}

/// The basis functions of a layer at local depth `zl` (m) for wavenumber `m`.
#[inline]
pub(crate) fn basis_at(basis: Basis, m: f64, zl: f64, h: f64, e_h: f64) -> [f64; 4] {
    match basis {
        Basis::Decaying => {
            let x = m * zl;
            let y = m * (h - zl);
            let ex = (-x).exp();
            // exp(−y) = exp(−m h)/exp(−x) while exp(−x) has not underflowed
            let ey = if ex > 1e-250 {
                (e_h / ex).min(1.0)
            } else {
                (-y).exp()
            };
            [ex, x * ex, ey, y * ey]
        }
        Basis::Centred => {
            let s = m * (zl - 0.5 * h);
            let (c, sh) = cosh_sinh(s);
            [c, sh, s * c, s * sh]
        }
        Basis::HalfSpace => {
            let x = m * zl;
            let ex = (-x).exp();
            [ex, x * ex, 0.0, 0.0]
        }
    }
}

/// Σ_p t(p)·v[p] over the basis functions p that generating function `idx` of a layer's table involves
/// (or, the table being block-symmetric, over the generating functions p that basis function `idx`
/// involves), left to right as the full sum: the decaying set's top pair (e^{−x}, x e^{−x}) and bottom
/// pair never mix (`derivative_tables`: p < 2 with j < 2, p ≥ 2 with j ≥ 2), the centred set mixes all
/// four. The terms skipped are exact zeros, so the bits are those of the full sum, in half the operations.
#[inline(always)]
fn support_dot<const CENTRED: bool>(idx: usize, t: impl Fn(usize) -> f64, v: &[f64; 4]) -> f64 {
    let (first, len) = if CENTRED { (0, 4) } else { (idx & 2, 2) };
    let mut acc = t(first) * v[first];
    for (p, vp) in (first + 1..).zip(&v[first + 1..first + len]) {
        acc += t(p) * vp;
    }
    acc
}

/// The state rows (Ū, W̄, T, S) of the first `n_gen` generating functions (columns) from the basis values `phi`.
fn states<const CENTRED: bool>(t: &FieldTable, phi: &[f64; 4], n_gen: usize) -> M4 {
    let mut m = [[0.0; 4]; 4];
    for (s, field) in [F_U, F_W, F_T, F_S].into_iter().enumerate() {
        for j in 0..n_gen {
            m[s][j] = support_dot::<CENTRED>(j, |p| t[field][j][p], phi);
        }
    }
    m
}

#[inline]
fn inv2(a: &M2) -> M2 {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let r = 1.0 / det;
    [[a[1][1] * r, -a[0][1] * r], [-a[1][0] * r, a[0][0] * r]]
}

#[inline]
fn mul2(a: &M2, b: &M2) -> M2 {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

#[inline]
fn mulv2(a: &M2, v: [f64; 2]) -> [f64; 2] {
    [
        a[0][0] * v[0] + a[0][1] * v[1],
        a[1][0] * v[0] + a[1][1] * v[1],
    ]
}

/// Inverse of a 4×4 matrix by Gauss–Jordan elimination with partial pivoting.
fn inv4(a: &M4) -> M4 {
    let mut m = *a;
    let mut inv = [[0.0; 4]; 4];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for col in 0..4 {
        let mut piv = col;
        for r in col + 1..4 {
            if m[r][col].abs() > m[piv][col].abs() {
                piv = r;
            }
        }
        m.swap(col, piv);
        inv.swap(col, piv);
        let d = 1.0 / m[col][col];
        for c in 0..4 {
            m[col][c] *= d;
            inv[col][c] *= d;
        }
        for r in 0..4 {
            if r != col {
                let f = m[r][col];
                if f != 0.0 {
                    for c in 0..4 {
                        m[r][c] -= f * m[col][c];
                        inv[r][c] -= f * inv[col][c];
                    }
                }
            }
        }
    }
    inv
}

fn mul4(a: &M4, b: &M4) -> M4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for k in 0..4 {
            let aik = a[i][k];
            for j in 0..4 {
                c[i][j] += aik * b[k][j];
            }
        }
    }
    c
}

fn mulv4(a: &M4, v: &[f64; 4]) -> [f64; 4] {
    let mut out = [0.0; 4];
    for i in 0..4 {
        out[i] = a[i][0] * v[0] + a[i][1] * v[1] + a[i][2] * v[2] + a[i][3] * v[3];
    }
    out
}

fn blocks(m: &M4) -> (M2, M2, M2, M2) {
    (
        [[m[0][0], m[0][1]], [m[1][0], m[1][1]]],
        [[m[0][2], m[0][3]], [m[1][2], m[1][3]]],
        [[m[2][0], m[2][1]], [m[3][0], m[3][1]]],
        [[m[2][2], m[2][3]], [m[3][2], m[3][3]]],
    )
}

/// What the downward sweep needs from the upward one, per layer.
#[derive(Clone)]
enum Down {
    /// b = r·a; a = dinv·(disp at top); `e_h` = exp(−m h).
    Thick { r: M2, dinv: M2, mbot: M4, e_h: f64 },
    /// c = mtop_inv · (state at top).
    Thin { mtop_inv: M4, mbot: M4 },
    /// c = dinv·(disp at top).
    Half { dinv: M2 },
}

/// Generating-function coefficients of the top layer's half-space kernel (same material, no interface below).
fn half_space_coefficients(basis: Basis, nu: f64, x_h: f64) -> [f64; 4] {
    match basis {
        // G = −(2ν + x) e^{−x}
        Basis::Decaying | Basis::HalfSpace => [-2.0 * nu, -1.0, 0.0, 0.0],
        Basis::Centred => {
            let e = (-0.5 * x_h).exp();
            [
                e * (-2.0 * nu - 0.5 * x_h),
                e * (2.0 * nu - 1.0 + 0.5 * x_h),
                e,
                -e,
            ]
        }
    }
}

/// The half-space's impedance and what the downward sweep needs from it.
fn half_space_top(c: &LayerConsts) -> (M2, Down) {
    let mt = states::<false>(&c.dec, &[1.0, 0.0, 0.0, 0.0], 2);
    let d: M2 = [[mt[0][0], mt[0][1]], [mt[1][0], mt[1][1]]];
    let t: M2 = [[mt[2][0], mt[2][1]], [mt[3][0], mt[3][1]]];
    let dinv = inv2(&d);
    (mul2(&t, &dinv), Down::Half { dinv })
}

/// The impedance a layer sees at its bottom: the top impedance `z_below` of the layer under it, or, through a
/// frictionless interface, only its normal part (no shear: T = 0, S = z_eff W̄).
fn bottom_impedance(z_below: &M2, interface: Interface) -> M2 {
    match interface {
        Interface::Bonded => *z_below,
        Interface::Frictionless => {
            let z = z_below[1][1] - z_below[1][0] * z_below[0][1] / z_below[0][0];
            [[0.0, 0.0], [0.0, z]]
        }
    }
}

/// One step of the upward sweep through finite layer `c` at wavenumber `m`: from the impedance at its bottom
/// to the impedance at its top, and what the downward sweep needs.
fn layer_up(c: &LayerConsts, m: f64, zb: &M2) -> (M2, Down, Basis) {
    let xh = m * c.h;
    if xh >= CENTRED_BELOW {
        let e = (-xh).exp();
        let mtop = states::<false>(&c.dec, &[1.0, 0.0, e, xh * e], 4);
        let mbot = states::<false>(&c.dec, &[e, xh * e, 1.0, 0.0], 4);
        // bottom constraint rows: traction − Zb·disp = 0, split into a (top-decaying) and b parts
        let mut ca: M2 = [[0.0; 2]; 2];
        let mut cb: M2 = [[0.0; 2]; 2];
        for r in 0..2 {
            for j in 0..2 {
                ca[r][j] = mbot[2 + r][j] - zb[r][0] * mbot[0][j] - zb[r][1] * mbot[1][j];
                cb[r][j] =
                    mbot[2 + r][2 + j] - zb[r][0] * mbot[0][2 + j] - zb[r][1] * mbot[1][2 + j];
            }
        }
        // b = R a with R = −Cb⁻¹ Ca: the reflection at the bottom, O(exp(−m h))
        let mut r = mul2(&inv2(&cb), &ca);
        for row in r.iter_mut() {
            for v in row.iter_mut() {
                *v = -*v;
            }
        }
        // N = Mtop_a + Mtop_b R  (4×2), Z_top = N_traction N_disp⁻¹
        let mut nd: M2 = [[0.0; 2]; 2];
        let mut nt: M2 = [[0.0; 2]; 2];
        for s in 0..4 {
            for j in 0..2 {
                let v = mtop[s][j] + mtop[s][2] * r[0][j] + mtop[s][3] * r[1][j];
                if s < 2 {
                    nd[s][j] = v;
                } else {
                    nt[s - 2][j] = v;
                }
            }
        }
        let dinv = inv2(&nd);
        (
            mul2(&nt, &dinv),
            Down::Thick {
                r,
                dinv,
                mbot,
                e_h: e,
            },
            Basis::Decaying,
        )
    } else {
        let (ch, sh) = cosh_sinh(0.5 * xh);
        let hx = 0.5 * xh;
        let mtop = states::<true>(&c.cen, &[ch, -sh, -hx * ch, hx * sh], 4);
        let mbot = states::<true>(&c.cen, &[ch, sh, hx * ch, hx * sh], 4);
        let mtop_inv = inv4(&mtop);
        let tm = mul4(&mbot, &mtop_inv);
        let (a, b, cc, d) = blocks(&tm);
        // Z_t = (D − Zb B)⁻¹ (Zb A − C), the transfer matrix being well conditioned for m h < 1
        let zbb = mul2(zb, &b);
        let zba = mul2(zb, &a);
        let lhs: M2 = [
            [d[0][0] - zbb[0][0], d[0][1] - zbb[0][1]],
            [d[1][0] - zbb[1][0], d[1][1] - zbb[1][1]],
        ];
        let rhs: M2 = [
            [zba[0][0] - cc[0][0], zba[0][1] - cc[0][1]],
            [zba[1][0] - cc[1][0], zba[1][1] - cc[1][1]],
        ];
        (
            mul2(&inv2(&lhs), &rhs),
            Down::Thin { mtop_inv, mbot },
            Basis::Centred,
        )
    }
}

/// Reusable working space of [`solve_into`] (one per thread: no allocation per wavenumber).
#[derive(Default)]
pub(crate) struct Scratch {
    down: Vec<Down>,
    z_top: Vec<M2>,
    kinds: Vec<Basis>,
}

impl LayerKernel {
    /// A placeholder, overwritten by [`solve_into`].
    pub(crate) const EMPTY: LayerKernel = LayerKernel {
        basis: Basis::HalfSpace,
        coef: [[0.0; N_FIELDS]; 4],
        e_h: 0.0,
    };
}

/// Solves the layered problem for a unit compressive surface pressure mode (S = −1, T = 0 at z = 0) at
/// wavenumber `m` > 0. With `subtract_top`, the top layer's coefficients are those of the layered solution
/// minus the homogeneous half-space of the top layer's material, so that they decay like exp(−m(2h₀ − z)).
#[cfg(test)]
pub(crate) fn solve(
    consts: &[LayerConsts],
    interfaces: &[Interface],
    m: f64,
    subtract_top: bool,
) -> Vec<LayerKernel> {
    let mut out = vec![LayerKernel::EMPTY; consts.len()];
    solve_into(
        consts,
        interfaces,
        m,
        subtract_top,
        &mut Scratch::default(),
        &mut out,
    );
    out
}

/// [`solve`] into `out` (one kernel per layer), with reusable working space.
pub(crate) fn solve_into(
    consts: &[LayerConsts],
    interfaces: &[Interface],
    m: f64,
    subtract_top: bool,
    scratch: &mut Scratch,
    out: &mut [LayerKernel],
) {
    let n = consts.len();
    let Scratch { down, z_top, kinds } = scratch;
    // every entry is written by the upward sweep (indexed by layer)
    down.clear();
    down.resize(
        n,
        Down::Half {
            dinv: [[0.0; 2]; 2],
        },
    );
    z_top.clear();
    z_top.resize(n, [[0.0; 2]; 2]);
    kinds.clear();
    kinds.resize(n, Basis::HalfSpace);

    // ---- upward sweep: impedance Z (disp → traction) at the top of each layer ----
    let (z, d) = half_space_top(&consts[n - 1]);
    z_top[n - 1] = z;
    down[n - 1] = d;
    for i in (0..n - 1).rev() {
        let zb = bottom_impedance(&z_top[i + 1], interfaces[i]);
        let (z, d, kind) = layer_up(&consts[i], m, &zb);
        z_top[i] = z;
        kinds[i] = kind;
        down[i] = d;
    }

    // ---- surface: T = 0, S = −1 ----
    let disp0 = mulv2(&inv2(&z_top[0]), [0.0, -1.0]);
    let mut v_top = [disp0[0], disp0[1], 0.0, -1.0];

    // ---- downward sweep ----
    for i in 0..n {
        let c = &consts[i];
        let (mut coefs, v_bot) = match &down[i] {
            Down::Thick { r, dinv, mbot, .. } => {
                let a = mulv2(dinv, [v_top[0], v_top[1]]);
                let b = mulv2(r, a);
                let cf = [a[0], a[1], b[0], b[1]];
                (cf, mulv4(mbot, &cf))
            }
            Down::Thin { mtop_inv, mbot } => {
                let cf = mulv4(mtop_inv, &v_top);
                (cf, mulv4(mbot, &cf))
            }
            Down::Half { dinv } => {
                let a = mulv2(dinv, [v_top[0], v_top[1]]);
                ([a[0], a[1], 0.0, 0.0], [0.0; 4])
            }
        };
        if i == 0 && subtract_top {
            let hs = half_space_coefficients(kinds[0], c.nu, m * c.h);
            for (cf, h) in coefs.iter_mut().zip(hs) {
                *cf -= h;
            }
        }
        let coef = if kinds[i] == Basis::Centred {
            basis_coefficients::<true>(&c.cen, &coefs)
        } else {
            basis_coefficients::<false>(&c.dec, &coefs)
        };
        let e_h = match &down[i] {
            Down::Thick { e_h, .. } => *e_h, // the upward sweep's exp(−m h)
            Down::Thin { .. } => (-m * c.h).exp(),
            Down::Half { .. } => 0.0,
        };
        out[i] = LayerKernel {
            basis: kinds[i],
            coef,
            e_h,
        };
        if i + 1 < n {
            v_top = match interfaces[i] {
                Interface::Bonded => v_bot,
                Interface::Frictionless => {
                    let zn = z_top[i + 1];
                    let w = v_bot[1];
                    [-zn[0][1] * w / zn[0][0], w, 0.0, v_bot[3]]
                }
            };
        }
    }
}

/// The six fields' coefficients on the basis functions, `[basis][field]`, from the generating functions'
/// coefficients `coefs` (Σ_j table[f][j][p] coefs[j], over the j that involve p: [`support_dot`]).
#[inline(always)]
fn basis_coefficients<const CENTRED: bool>(
    table: &FieldTable,
    coefs: &[f64; 4],
) -> [[f64; N_FIELDS]; 4] {
    let mut coef = [[0.0; N_FIELDS]; 4];
    for f in 0..N_FIELDS {
        for (p, row) in coef.iter_mut().enumerate() {
            row[f] = support_dot::<CENTRED>(p, |j| table[f][j][p], coefs);
        }
    }
    coef
}

/// W̄ at the surface (= 2 μ_ref m u_z for the unit pressure mode): only the upward sweep is needed. Used by
/// FWD basins and backcalculation.
pub(crate) fn surface_deflection(consts: &[LayerConsts], interfaces: &[Interface], m: f64) -> f64 {
    let n = consts.len();
    let mut z = half_space_top(&consts[n - 1]).0;
    for i in (0..n - 1).rev() {
        let zb = bottom_impedance(&z, interfaces[i]);
        z = layer_up(&consts[i], m, &zb).0;
    }
    mulv2(&inv2(&z), [0.0, -1.0])[1]
}

/// Evaluates the six field amplitudes of a layer kernel at local depth `zl`.
#[inline]
pub(crate) fn fields_at(k: &LayerKernel, m: f64, zl: f64, h: f64) -> [f64; N_FIELDS] {
    let phi = basis_at(k.basis, m, zl, h, k.e_h);
    // per field c₀φ₀ + c₁φ₁ + c₂φ₂ + c₃φ₃, summed left to right
    let mut out = [0.0; N_FIELDS];
    for (o, c) in out.iter_mut().zip(&k.coef[0]) {
        *o = c * phi[0];
    }
    for (row, p) in k.coef[1..].iter().zip(&phi[1..]) {
        for (o, c) in out.iter_mut().zip(row) {
            *o += c * p;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::Layer;

    fn fields(s: &Structure, m: f64, z: f64) -> [f64; N_FIELDS] {
        let consts = LayerConsts::for_structure(s);
        let k = solve(&consts, s.interfaces(), m, false);
        let (i, zl) = s.locate(z, crate::structure::InterfaceSide::Below);
        fields_at(&k[i], m, zl, consts[i].h)
    }

    #[test]
    fn one_layer_is_the_half_space_kernel() {
        let s = Structure::new(vec![Layer::half_space(1e8, 0.3)]).unwrap();
        for &m in &[1e-3, 0.7, 30.0] {
            for &z in &[0.0, 0.1, 0.5] {
                let f = fields(&s, m, z);
                let x = m * z;
                let e = (-x).exp();
                let nu = 0.3;
                let want = [
                    (2.0 * nu - 1.0 + x) * e,
                    (2.0 * (1.0 - nu) + x) * e,
                    -x * e,
                    -(1.0 + x) * e,
                    -2.0 * nu * e,
                    (2.0 * nu - 1.0 + x) * e,
                ];
                for (a, b) in f.iter().zip(want) {
                    assert!((a - b).abs() < 1e-13, "m={m} z={z}: {f:?} vs {want:?}");
                }
            }
        }
    }

    #[test]
    fn identical_layers_equal_one_layer_for_all_m() {
        let one = Structure::new(vec![Layer::half_space(2e8, 0.35)]).unwrap();
        let many = Structure::new(vec![
            Layer::new(0.02, 2e8, 0.35),
            Layer::new(0.3, 2e8, 0.35),
            Layer::new(1.7, 2e8, 0.35),
            Layer::half_space(2e8, 0.35),
        ])
        .unwrap();
        for &m in &[1e-6, 1e-3, 0.05, 0.9, 3.0, 20.0, 400.0] {
            for &z in &[0.0, 0.01, 0.02, 0.2, 0.32, 1.0, 2.5] {
                let a = fields(&one, m, z);
                let b = fields(&many, m, z);
                for f in 0..N_FIELDS {
                    let scale = (-m * z).exp().max(a[f].abs());
                    assert!(
                        (a[f] - b[f]).abs() < 1e-12 * scale.max(1e-300),
                        "m={m} z={z} field {f}: {} vs {}",
                        a[f],
                        b[f]
                    );
                }
            }
        }
        // surface deflection shortcut
        let consts = LayerConsts::for_structure(&many);
        for &m in &[1e-4, 0.3, 50.0] {
            let w = surface_deflection(&consts, many.interfaces(), m);
            assert!((w - 2.0 * (1.0 - 0.35)).abs() < 1e-12, "{w}");
        }
    }

    #[test]
    fn frictionless_interface_conditions() {
        let s = Structure::with_interfaces(
            vec![
                Layer::new(0.15, 3e9, 0.35),
                Layer::new(0.3, 1e8, 0.4),
                Layer::half_space(3e7, 0.45),
            ],
            vec![Interface::Frictionless, Interface::Bonded],
        )
        .unwrap();
        let consts = LayerConsts::for_structure(&s);
        for &m in &[0.01, 2.0, 25.0] {
            let k = solve(&consts, s.interfaces(), m, false);
            let above = fields_at(&k[0], m, 0.15, 0.15);
            let below = fields_at(&k[1], m, 0.0, 0.3);
            let scale = (-m * 0.15).exp();
            assert!(above[F_T].abs() < 1e-12 * scale && below[F_T].abs() < 1e-12 * scale);
            assert!((above[F_W] - below[F_W]).abs() < 1e-12 * scale);
            assert!((above[F_S] - below[F_S]).abs() < 1e-12 * scale);
            // and the second (bonded) interface is continuous in all four
            let a2 = fields_at(&k[1], m, 0.3, 0.3);
            let b2 = fields_at(&k[2], m, 0.0, f64::INFINITY);
            for f in [F_U, F_W, F_T, F_S] {
                assert!(
                    (a2[f] - b2[f]).abs() < 1e-11 * scale.max(1e-300),
                    "m={m} f={f}"
                );
            }
        }
    }
}
