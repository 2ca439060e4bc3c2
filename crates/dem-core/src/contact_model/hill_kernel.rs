//! The hill model's ball-ball force kernel, four contacts at a time (AVX2).
//!
//! The hot loop of a dry granular run is the hill law over ball-ball contacts. One contact at a
//! time it is a chain of scalar operations on 3-vectors; here four contacts run side by side in
//! the four lanes of AVX2 registers, so every arithmetic instruction does four contacts' work.
//! The lanes perform exactly the operations of the scalar path
//! ([`crate::contact::scalar_chunk_bb`] with [`Hill::force`]) in the same order — branches
//! become blends, both sides computed — so the results are the same bits (checked by this
//! module's tests on random contacts, and by the determinism tests end to end). No fused
//! multiply-add is used.
//!
//! A first scalar pass over the chunk takes the open dry contacts (about 40 % of a dense
//! packing's tracked pairs) on the fast path at once and queues the others, which then run four
//! at a time, so no lane idles. The moisture step (Eq. 12, only for wet contacts) runs per lane;
//! the slip divisions run only when some lane slides. Machines without AVX2, and energy
//! tracking, run the scalar path.

// `!(a <= b)` is kept where the scalar path has it: it differs from `a > b` for NaN, and the
// lanes must give the scalar path's bits even then.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::contact::{
    ChunkKeys, ContactKernel, ContactOut, StiffRow, scalar_chunk_bb, scalar_row_bb,
};
use crate::contact_model::{Hill, HillState};
use crate::math::Vec3;
use std::sync::atomic::{AtomicBool, Ordering};

/// The hill model's ball-ball force pass and stiffness rows run this file's four-lane kernels (the
/// energy pass, which also needs the works, runs the scalar one).
impl ContactKernel for Hill {
    #[inline(always)]
    fn chunk_bb<const ENERGY: bool>(
        keys: ChunkKeys,
        st: &mut [Self::State],
        os: &mut [ContactOut],
        ws: Option<&mut [[f64; 2]]>,
        dt: f64,
        ratio: f64,
    ) -> usize {
        if ENERGY {
            scalar_chunk_bb::<Self, ENERGY>(keys, st, os, ws, dt, ratio)
        } else {
            hill_chunk_bb(keys, st, os, dt, ratio)
        }
    }
    #[inline(always)]
    fn rows_bb(
        keys: &[(u32, u32)],
        st: &[HillState],
        pos: &[Vec3],
        radius: &[f64],
        out: &mut [StiffRow],
    ) {
        hill_rows_bb(keys, st, pos, radius, out)
    }
}

/// Tests set this to run the scalar paths everywhere, to compare them with the four-lane ones
/// (both give the same bits, so flipping it never changes a result).
pub(crate) static SCALAR_ONLY: AtomicBool = AtomicBool::new(false);

/// True when the four-lane kernel runs: x86-64 with AVX2, and not switched off by
/// [`SCALAR_ONLY`].
pub(crate) fn four_wide() -> bool {
    if SCALAR_ONLY.load(Ordering::Relaxed) {
        return false;
    }
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The hill force pass over one chunk of ball-ball contacts (no energy tracking); the same
/// contract and the same bits as [`scalar_chunk_bb`] for [`Hill`].
pub(crate) fn hill_chunk_bb(
    keys: ChunkKeys,
    st: &mut [HillState],
    os: &mut [ContactOut],
    dt: f64,
    ratio: f64,
) -> usize {
    #[cfg(target_arch = "x86_64")]
    if four_wide() {
        // SAFETY: `four_wide` is true only where the CPU supports AVX2.
        #[allow(unsafe_code)]
        return unsafe { avx2::chunk(keys, st, os, dt, ratio) };
    }
    scalar_chunk_bb::<Hill, false>(keys, st, os, None, dt, ratio)
}

/// The time-step estimate's stiffness rows of a run of hill ball-ball contacts (`keys[k]`,
/// `st[k]` → `out[k]`); the same bits as [`crate::contact::scalar_row_bb`] for [`Hill`]
/// (checked by this module's tests).
pub(crate) fn hill_rows_bb(
    keys: &[(u32, u32)],
    st: &[HillState],
    pos: &[Vec3],
    radius: &[f64],
    out: &mut [StiffRow],
) {
    #[cfg(target_arch = "x86_64")]
    if four_wide() {
        // SAFETY: `four_wide` is true only where the CPU supports AVX2.
        #[allow(unsafe_code)]
        unsafe {
            avx2::rows(keys, st, pos, radius, out)
        };
        return;
    }
    for k in 0..out.len() {
        out[k] = scalar_row_bb::<Hill>(keys[k], &st[k], pos, radius);
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;
    use crate::contact_model::Moisture;
    use crate::math::{Vec3, dot3};
    use std::arch::x86_64::*;

    const W: usize = 4;
    type F = __m256d;
    /// Contacts per block of the two passes: small enough that the ends read by the first pass
    /// are still in L1 for the second.
    const BLOCK: usize = 128;
    const _: () = assert!(BLOCK.is_power_of_two());

    /// Four 3-vectors, one per lane.
    #[derive(Clone, Copy)]
    struct V3 {
        x: F,
        y: F,
        z: F,
    }

    #[target_feature(enable = "avx2")]
    #[inline]
    fn lanes(a: [f64; W]) -> F {
        _mm256_set_pd(a[3], a[2], a[1], a[0])
    }
    #[target_feature(enable = "avx2")]
    #[inline]
    #[allow(unsafe_code)]
    fn arr(v: F) -> [f64; W] {
        // SAFETY: __m256d and [f64; 4] have the same size, and every bit pattern is valid for
        // both.
        unsafe { std::mem::transmute::<F, [f64; W]>(v) }
    }
    #[target_feature(enable = "avx2")]
    #[inline]
    fn splat(x: f64) -> F {
        _mm256_set1_pd(x)
    }
    /// −a (flips the sign bit, as scalar negation does).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn neg(a: F) -> F {
        _mm256_xor_pd(a, _mm256_set1_pd(-0.0))
    }
    /// Per lane `if m { a } else { b }` (m: all-ones or all-zeros lanes from a comparison).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn select(m: F, a: F, b: F) -> F {
        _mm256_blendv_pd(b, a, m)
    }

    /// Writes one lane of [`V3::rows`] into `dst`.
    #[target_feature(enable = "avx2")]
    #[inline]
    #[allow(unsafe_code)]
    fn put(dst: &mut Vec3, (xy, z): (__m128d, __m128d)) {
        let p = dst.as_mut_ptr();
        // SAFETY: a `Vec3` is three contiguous f64: (x, y) at `p`, z at `p + 2`.
        unsafe {
            _mm_storeu_pd(p, xy);
            _mm_store_sd(p.add(2), z);
        }
    }

    impl V3 {
        #[target_feature(enable = "avx2")]
        #[inline]
        fn zero() -> V3 {
            let z = _mm256_setzero_pd();
            V3 { x: z, y: z, z }
        }
        /// The lanes of four 3-vectors: each vector's (x, y) pair in one 128-bit load, the
        /// pairs of lanes 0 and 2 and of 1 and 3 in one register each, and x and y split out
        /// by two unpacks (pure moves: the bits are the vectors').
        #[target_feature(enable = "avx2")]
        #[inline]
        #[allow(unsafe_code)]
        fn gather(v: [&Vec3; W]) -> V3 {
            // SAFETY: a `Vec3` is three contiguous f64 (nalgebra's array storage), so each
            // pointer reads two f64 inside its vector.
            let (a, b, c, d) = unsafe {
                (
                    _mm_loadu_pd(v[0].as_ptr()),
                    _mm_loadu_pd(v[1].as_ptr()),
                    _mm_loadu_pd(v[2].as_ptr()),
                    _mm_loadu_pd(v[3].as_ptr()),
                )
            };
            let ac = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(a), c); // x0 y0 x2 y2
            let bd = _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(b), d); // x1 y1 x3 y3
            V3 {
                x: _mm256_unpacklo_pd(ac, bd),
                y: _mm256_unpackhi_pd(ac, bd),
                z: _mm256_set_pd(v[3].z, v[2].z, v[1].z, v[0].z),
            }
        }
        /// Lane `l`'s vector as (x, y) and (z, ·) halves, for [`put`]: the inverse moves of
        /// [`V3::gather`].
        #[target_feature(enable = "avx2")]
        #[inline]
        fn rows(self) -> [(__m128d, __m128d); W] {
            let lo = _mm256_unpacklo_pd(self.x, self.y); // x0 y0 x2 y2
            let hi = _mm256_unpackhi_pd(self.x, self.y); // x1 y1 x3 y3
            let z01 = _mm256_castpd256_pd128(self.z);
            let z23 = _mm256_extractf128_pd::<1>(self.z);
            [
                (_mm256_castpd256_pd128(lo), z01),
                (_mm256_castpd256_pd128(hi), _mm_unpackhi_pd(z01, z01)),
                (_mm256_extractf128_pd::<1>(lo), z23),
                (_mm256_extractf128_pd::<1>(hi), _mm_unpackhi_pd(z23, z23)),
            ]
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn add(self, o: V3) -> V3 {
            V3 {
                x: _mm256_add_pd(self.x, o.x),
                y: _mm256_add_pd(self.y, o.y),
                z: _mm256_add_pd(self.z, o.z),
            }
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn sub(self, o: V3) -> V3 {
            V3 {
                x: _mm256_sub_pd(self.x, o.x),
                y: _mm256_sub_pd(self.y, o.y),
                z: _mm256_sub_pd(self.z, o.z),
            }
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn scale(self, s: F) -> V3 {
            V3 {
                x: _mm256_mul_pd(self.x, s),
                y: _mm256_mul_pd(self.y, s),
                z: _mm256_mul_pd(self.z, s),
            }
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn neg(self) -> V3 {
            V3 {
                x: neg(self.x),
                y: neg(self.y),
                z: neg(self.z),
            }
        }
        /// [`crate::math::dot3`] per lane: (x x' + y y') + z z'.
        #[target_feature(enable = "avx2")]
        #[inline]
        fn dot(self, o: V3) -> F {
            _mm256_add_pd(
                _mm256_add_pd(_mm256_mul_pd(self.x, o.x), _mm256_mul_pd(self.y, o.y)),
                _mm256_mul_pd(self.z, o.z),
            )
        }
        /// [`crate::math::cross3`] per lane.
        #[target_feature(enable = "avx2")]
        #[inline]
        fn cross(self, o: V3) -> V3 {
            V3 {
                x: _mm256_sub_pd(_mm256_mul_pd(self.y, o.z), _mm256_mul_pd(self.z, o.y)),
                y: _mm256_sub_pd(_mm256_mul_pd(self.z, o.x), _mm256_mul_pd(self.x, o.z)),
                z: _mm256_sub_pd(_mm256_mul_pd(self.x, o.y), _mm256_mul_pd(self.y, o.x)),
            }
        }
        #[target_feature(enable = "avx2")]
        #[inline]
        fn select(m: F, a: V3, b: V3) -> V3 {
            V3 {
                x: select(m, a.x, b.x),
                y: select(m, a.y, b.y),
                z: select(m, a.z, b.z),
            }
        }
    }

    /// [`crate::math::rotate_into_plane`] per lane.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn rotate_into_plane(f: V3, n: V3) -> V3 {
        let mag2 = f.dot(f);
        let t = f.sub(n.scale(f.dot(n)));
        let t2 = t.dot(t);
        let scaled = t.scale(_mm256_sqrt_pd(_mm256_div_pd(mag2, t2)));
        let zero = _mm256_setzero_pd();
        let r = V3::select(_mm256_cmp_pd::<_CMP_EQ_OQ>(t2, mag2), t, scaled);
        let r = V3::select(_mm256_cmp_pd::<_CMP_EQ_OQ>(t2, zero), V3::zero(), r);
        V3::select(_mm256_cmp_pd::<_CMP_EQ_OQ>(mag2, zero), f, r)
    }

    /// [`super::hill_rows_bb`] with AVX2: four contacts per lane group, the scalar tail by
    /// [`scalar_row_bb`]. Every lane performs the scalar operations in their order
    /// (Eq. 19-21, then PFC's diagonal row); branches are blends.
    #[target_feature(enable = "avx2")]
    pub(super) fn rows(
        keys: &[(u32, u32)],
        st: &[HillState],
        pos: &[Vec3],
        radius: &[f64],
        out: &mut [StiffRow],
    ) {
        let n = out.len();
        let full = n - n % W;
        let one = splat(1.0);
        let half = splat(0.5);
        let zero = _mm256_setzero_pd();
        for k in (0..full).step_by(W) {
            let key: [(usize, usize); W] =
                std::array::from_fn(|l| (keys[k + l].0 as usize, keys[k + l].1 as usize));
            let s: [&HillState; W] = std::array::from_fn(|l| &st[k + l]);
            // Hill::stiffness.
            let r_o = lanes(std::array::from_fn(|l| s[l].r_o));
            let overlap = lanes(std::array::from_fn(|l| s[l].overlap));
            let floor = _mm256_mul_pd(splat(2.0e-4), r_o);
            let d = select(_mm256_cmp_pd::<_CMP_GT_OQ>(overlap, floor), overlap, floor);
            let alpha = lanes(std::array::from_fn(|l| s[l].damping_constant));
            let xi = _mm256_mul_pd(half, alpha);
            let fx = _mm256_sub_pd(
                _mm256_sqrt_pd(_mm256_add_pd(one, _mm256_mul_pd(xi, xi))),
                xi,
            );
            let f = select(
                _mm256_cmp_pd::<_CMP_EQ_OQ>(alpha, zero),
                one,
                _mm256_mul_pd(fx, fx),
            );
            let sq = _mm256_sqrt_pd(d);
            let kn_coef = lanes(std::array::from_fn(|l| s[l].kn_coef));
            let ks_coef = lanes(std::array::from_fn(|l| s[l].ks_coef));
            let kn = _mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(splat(1.5), kn_coef), sq), f);
            let ks = _mm256_div_pd(_mm256_mul_pd(ks_coef, sq), f);
            // kt = kb = 0 for hill; kept in the operations, as the scalar row has them.
            let (kt, kb) = (zero, zero);
            // The row (contact::stiffness_row_from).
            let p1 = V3::gather(std::array::from_fn(|l| &pos[key[l].0]));
            let p2 = V3::gather(std::array::from_fn(|l| &pos[key[l].1]));
            let r1 = lanes(std::array::from_fn(|l| radius[key[l].0]));
            let r2 = lanes(std::array::from_fn(|l| radius[key[l].1]));
            let dv = p2.sub(p1);
            let dist = _mm256_sqrt_pd(dv.dot(dv));
            let pos_dist = _mm256_cmp_pd::<_CMP_GT_OQ>(dist, zero);
            let nv = V3::select(
                pos_dist,
                V3 {
                    x: _mm256_div_pd(dv.x, dist),
                    y: _mm256_div_pd(dv.y, dist),
                    z: _mm256_div_pd(dv.z, dist),
                },
                V3 {
                    x: one,
                    y: zero,
                    z: zero,
                },
            );
            let gap = _mm256_sub_pd(_mm256_sub_pd(dist, r1), r2);
            let l1 = _mm256_add_pd(r1, _mm256_mul_pd(half, gap));
            let l2 = _mm256_add_pd(r2, _mm256_mul_pd(half, gap));
            let n2 = V3 {
                x: _mm256_mul_pd(nv.x, nv.x),
                y: _mm256_mul_pd(nv.y, nv.y),
                z: _mm256_mul_pd(nv.z, nv.z),
            };
            let perp = V3 {
                x: _mm256_sub_pd(one, n2.x),
                y: _mm256_sub_pd(one, n2.y),
                z: _mm256_sub_pd(one, n2.z),
            };
            let s1 = _mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(ks, l1), l1), kb);
            let s2 = _mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(ks, l2), l2), kb);
            let trans = n2.scale(kn).add(perp.scale(ks));
            let rot1 = perp.scale(s1).add(n2.scale(kt));
            let rot2 = perp.scale(s2).add(n2.scale(kt));
            let (t, a, b) = (trans.rows(), rot1.rows(), rot2.rows());
            for l in 0..W {
                let r = &mut out[k + l];
                put(&mut r.trans, t[l]);
                put(&mut r.rot1, a[l]);
                put(&mut r.rot2, b[l]);
            }
        }
        for k in full..n {
            out[k] = scalar_row_bb::<Hill>(keys[k], &st[k], pos, radius);
        }
    }

    /// [`super::hill_chunk_bb`] with AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) fn chunk(
        keys: ChunkKeys,
        st: &mut [HillState],
        os: &mut [ContactOut],
        dt: f64,
        ratio: f64,
    ) -> usize {
        let n = st.len().min(os.len()).min(keys.len());
        let mut bad = usize::MAX;
        // Blocks small enough that the ends read by the first pass are still in L1 for the
        // second.
        let mut queue = [0usize; BLOCK];
        for b0 in (0..n).step_by(BLOCK) {
            let b1 = (b0 + BLOCK).min(n);
            // Pass 1, without data-dependent branches (open and closed contacts mix at random,
            // so a branch would mispredict often): every contact takes Hill::open_update's
            // writes — the output cleared, δ_o = −g (the full update writes the same δ_o) — and
            // those off the fast path (closed, or wet) join the queue. The gaps four at a time
            // (the scalar path's operations per lane), the rest per contact.
            let mut queued = 0;
            let quads = b0 + (b1 - b0) / W * W;
            for k in (b0..quads).step_by(W) {
                // SAFETY: `k + 3 < b1 <= n`, the length of the shortest of `keys`, `st`, `os`.
                #[allow(unsafe_code)]
                let gap = unsafe { gaps4(&keys, k) };
                for (l, &g) in gap.iter().enumerate() {
                    // SAFETY: as above.
                    #[allow(unsafe_code)]
                    let s = unsafe { st.get_unchecked_mut(k + l) };
                    open_writes(s, g, k + l, &mut queue, &mut queued);
                }
                os[k..k + W].fill(ContactOut::default());
            }
            for k in quads..b1 {
                let ((p1, _, _, ri), (p2, _, _, rj)) = keys.ends(k);
                let d = p2 - p1;
                let gap = dot3(&d, &d).sqrt() - ri - rj;
                open_writes(&mut st[k], gap, k, &mut queue, &mut queued);
                os[k] = ContactOut::default();
            }
            // Pass 2: the queue, four at a time.
            let full = queued - queued % W;
            for q in (0..full).step_by(W) {
                let idx = [queue[q], queue[q + 1], queue[q + 2], queue[q + 3]];
                // SAFETY: the queue holds contacts `k` of `b0..b1`, below `n`, the length of
                // the shortest of `keys`, `st` and `os`; each at most once.
                #[allow(unsafe_code)]
                let b = unsafe { group(keys, idx, st, os, dt, ratio) };
                bad = bad.min(b);
            }
            // The last one to three: the scalar path (its fast-path test fails again, and a
            // failing `open_update` changes nothing).
            for &k in &queue[full..queued] {
                let b = scalar_chunk_bb::<Hill, false>(
                    keys.part(k..k + 1),
                    &mut st[k..k + 1],
                    &mut os[k..k + 1],
                    None,
                    dt,
                    ratio,
                );
                if b != usize::MAX {
                    bad = bad.min(k);
                }
            }
        }
        bad
    }

    /// The gaps of contacts `k..k + 4`: (|x₂ − x₁| − R₁) − R₂ per lane, as the scalar path.
    ///
    /// # Safety
    /// `k + 3` is below `keys.len()`.
    #[target_feature(enable = "avx2")]
    #[inline]
    #[allow(unsafe_code)]
    unsafe fn gaps4(keys: &ChunkKeys, k: usize) -> [f64; W] {
        // SAFETY: the caller's contract.
        let e = unsafe {
            [
                keys.ends_unchecked(k),
                keys.ends_unchecked(k + 1),
                keys.ends_unchecked(k + 2),
                keys.ends_unchecked(k + 3),
            ]
        };
        let p1 = V3::gather([e[0].0.0, e[1].0.0, e[2].0.0, e[3].0.0]);
        let p2 = V3::gather([e[0].1.0, e[1].1.0, e[2].1.0, e[3].1.0]);
        let r1 = lanes([e[0].0.3, e[1].0.3, e[2].0.3, e[3].0.3]);
        let r2 = lanes([e[0].1.3, e[1].1.3, e[2].1.3, e[3].1.3]);
        let d = p2.sub(p1);
        arr(_mm256_sub_pd(
            _mm256_sub_pd(_mm256_sqrt_pd(d.dot(d)), r1),
            r2,
        ))
    }

    /// Pass 1's writes to contact `k`'s state at gap `gap` (the output is cleared by the
    /// caller), and `k` queued unless it is on the fast path (open and dry).
    #[inline(always)]
    fn open_writes(
        s: &mut HillState,
        gap: f64,
        k: usize,
        queue: &mut [usize; BLOCK],
        queued: &mut usize,
    ) {
        // `&`, not `&&`: no branch on `fast` (open and closed contacts mix at random).
        let fast = !(gap <= 0.0) & (s.moisture != Moisture::Wet);
        // A contact that just opened loses its shear history (fs_h ← +0): rare, so a branch
        // (predicted) costs less than masking every contact's history.
        if fast & (s.overlap > 0.0) {
            s.fs_h = Vec3::zeros();
        }
        s.overlap = -gap;
        // `queued < BLOCK` here (a block queues at most its BLOCK contacts): the mask only
        // spares the bounds check.
        queue[*queued & (BLOCK - 1)] = k;
        *queued += (!fast) as usize;
    }

    /// The moisture step (Eq. 12) of the wet ones among contacts `idx` at gaps `gaps`: their
    /// bridge forces (0 for the dry lanes), and the ruptures.
    ///
    /// # Safety
    /// Every index of `idx` is below `st.len()`.
    #[cold]
    #[inline(never)]
    #[allow(unsafe_code)]
    unsafe fn moisture4(
        st: &mut [HillState],
        idx: [usize; W],
        wet: [bool; W],
        gaps: [f64; W],
    ) -> [f64; W] {
        let mut f_m = [0.0; W];
        for l in 0..W {
            if wet[l] {
                // SAFETY: the caller's contract.
                f_m[l] = unsafe { st.get_unchecked_mut(idx[l]) }.moisture_step(gaps[l]);
            }
        }
        f_m
    }

    /// Four contacts off the fast path (closed, or wet) at indices `idx`; returns the smallest
    /// of them that overlaps more than `ratio` × the smaller radius, or `usize::MAX`.
    ///
    /// # Safety
    /// Every index of `idx` is below the lengths of `keys`, `st` and `os` (they are read and
    /// written without bounds checks).
    #[target_feature(enable = "avx2")]
    #[inline(never)]
    #[allow(unsafe_code)]
    unsafe fn group(
        keys: ChunkKeys,
        idx: [usize; W],
        st: &mut [HillState],
        os: &mut [ContactOut],
        dt: f64,
        ratio: f64,
    ) -> usize {
        // Explicit lanes, no closures: a closure here once stayed out of line (an extra call
        // per field and group).
        debug_assert!(
            idx.iter()
                .all(|&k| k < keys.len() && k < st.len() && k < os.len())
        );
        // SAFETY (here and at the reads and writes of `st`, `os` below): the caller's contract.
        let e = unsafe {
            [
                keys.ends_unchecked(idx[0]),
                keys.ends_unchecked(idx[1]),
                keys.ends_unchecked(idx[2]),
                keys.ends_unchecked(idx[3]),
            ]
        };
        let s: [&HillState; W] = unsafe {
            [
                st.get_unchecked(idx[0]),
                st.get_unchecked(idx[1]),
                st.get_unchecked(idx[2]),
                st.get_unchecked(idx[3]),
            ]
        };
        // Each input is read just before its first use, so that fewer values are live at once
        // (16 registers hold the four lanes of 16 numbers; the rest spill to the stack).
        let wet = [
            s[0].moisture == Moisture::Wet,
            s[1].moisture == Moisture::Wet,
            s[2].moisture == Moisture::Wet,
            s[3].moisture == Moisture::Wet,
        ];
        // Geometry (contact::scalar_chunk_bb and contact::kin_ball_ball_from).
        let zero = _mm256_setzero_pd();
        let p1 = V3::gather([e[0].0.0, e[1].0.0, e[2].0.0, e[3].0.0]);
        let p2 = V3::gather([e[0].1.0, e[1].1.0, e[2].1.0, e[3].1.0]);
        let d = p2.sub(p1);
        let dist = _mm256_sqrt_pd(d.dot(d));
        let r1 = lanes([e[0].0.3, e[1].0.3, e[2].0.3, e[3].0.3]);
        let r2 = lanes([e[0].1.3, e[1].1.3, e[2].1.3, e[3].1.3]);
        let gap = _mm256_sub_pd(_mm256_sub_pd(dist, r1), r2);
        let nd = d.scale(_mm256_div_pd(splat(1.0), dist));
        let xhat = V3 {
            x: splat(1.0),
            y: zero,
            z: zero,
        };
        let nrm = V3::select(_mm256_cmp_pd::<_CMP_GT_OQ>(dist, zero), nd, xhat);
        let half_gap = _mm256_mul_pd(splat(0.5), gap);
        let l1 = _mm256_add_pd(r1, half_gap);
        let l2 = _mm256_add_pd(r2, half_gap);
        let min_r = arr(_mm256_min_pd(r1, r2));
        let w1 = V3::gather([e[0].0.2, e[1].0.2, e[2].0.2, e[3].0.2]);
        let w2 = V3::gather([e[0].1.2, e[1].1.2, e[2].1.2, e[3].1.2]);
        let arm = w1.scale(l1).add(w2.scale(l2));
        let v1 = V3::gather([e[0].0.1, e[1].0.1, e[2].0.1, e[3].0.1]);
        let v2 = V3::gather([e[0].1.1, e[1].1.1, e[2].1.1, e[3].1.1]);
        let vel = v2.sub(v1).sub(arm.cross(nrm));
        // Step 1 (Eq. 12), per lane and only for wet contacts: the moisture force and rupture.
        // Out of line, so that a dry group (the common case) keeps its registers across it.
        let f_m = if wet.iter().any(|&w| w) {
            // SAFETY: the caller's contract.
            lanes(unsafe { moisture4(st, idx, wet, arr(gap)) })
        } else {
            zero
        };
        // Hill::force, Eq. 13-18 (the moisture step changes no field read below but `moisture`).
        // SAFETY: the caller's contract.
        let s: [&HillState; W] = unsafe {
            [
                st.get_unchecked(idx[0]),
                st.get_unchecked(idx[1]),
                st.get_unchecked(idx[2]),
                st.get_unchecked(idx[3]),
            ]
        };
        let dov = neg(gap);
        let closed = _mm256_cmp_pd::<_CMP_NLE_UQ>(dov, zero); // !(δ ≤ 0)
        let vn = vel.dot(nrm);
        let vs = vel.sub(nrm.scale(vn));
        let sd = _mm256_sqrt_pd(dov);
        let qd = _mm256_sqrt_pd(sd);
        let eta_n = lanes([s[0].eta_n, s[1].eta_n, s[2].eta_n, s[3].eta_n]);
        let fn_d = _mm256_mul_pd(_mm256_mul_pd(eta_n, qd), vn);
        let kn = lanes([s[0].kn_coef, s[1].kn_coef, s[2].kn_coef, s[3].kn_coef]);
        let fn_s = _mm256_add_pd(_mm256_mul_pd(_mm256_mul_pd(neg(kn), dov), sd), fn_d);
        let mu = lanes([s[0].friction, s[1].friction, s[2].friction, s[3].friction]);
        let c = _mm256_mul_pd(neg(mu), fn_s);
        let cap = _mm256_and_pd(c, _mm256_cmp_pd::<_CMP_GT_OQ>(c, zero)); // c > 0 ? c : 0
        let ks = lanes([s[0].ks_coef, s[1].ks_coef, s[2].ks_coef, s[3].ks_coef]);
        let ks_t = _mm256_mul_pd(ks, sd);
        let fs_old = V3::gather([&s[0].fs_h, &s[1].fs_h, &s[2].fs_h, &s[3].fs_h]);
        let fs_h0 = rotate_into_plane(fs_old, nrm);
        let trial = fs_h0.sub(vs.scale(_mm256_mul_pd(ks_t, splat(dt))));
        let tm2 = trial.dot(trial);
        let cap2 = _mm256_mul_pd(cap, cap);
        let stick = _mm256_cmp_pd::<_CMP_LE_OQ>(tm2, cap2);
        // Sliding is the exception in a dense packing: divide only when some lane slides.
        let fs_h = if _mm256_movemask_pd(stick) == 0b1111 {
            trial
        } else {
            V3::select(
                stick,
                trial,
                trial.scale(_mm256_div_pd(cap, _mm256_sqrt_pd(tm2))),
            )
        };
        let eta_s = lanes([s[0].eta_s, s[1].eta_s, s[2].eta_s, s[3].eta_s]);
        let fs_d = vs.neg().scale(_mm256_mul_pd(eta_s, qd));
        // The state written back as soon as it is known (δ_o ≤ 0, a wet contact open: shear
        // history cleared).
        let fs_new = V3::select(closed, fs_h, V3::zero()).rows();
        let dov_l = arr(dov);
        for l in 0..W {
            let s = unsafe { st.get_unchecked_mut(idx[l]) };
            s.overlap = dov_l[l];
            put(&mut s.fs_h, fs_new[l]);
        }
        let total = fs_h.add(fs_d);
        let t2 = total.dot(total);
        let capped = _mm256_cmp_pd::<_CMP_GT_OQ>(t2, cap2);
        let fs = if _mm256_movemask_pd(capped) == 0 {
            total
        } else {
            V3::select(
                capped,
                total.scale(_mm256_div_pd(cap, _mm256_sqrt_pd(t2))),
                total,
            )
        };
        let f_closed = nrm.neg().scale(_mm256_add_pd(fn_s, f_m)).add(fs);
        // δ_o ≤ 0 (a wet contact, open): the bridge force alone.
        let f_open = nrm.neg().scale(f_m);
        let force = V3::select(closed, f_closed, f_open);
        // contact::write_out_bb with a zero contact moment.
        let t = nrm.cross(force);
        let m1 = t.scale(l1).neg().sub(V3::zero());
        let m2 = t.scale(l2).neg().add(V3::zero());
        // The output.
        let (force, m1, m2) = (force.rows(), m1.rows(), m2.rows());
        let mut bad = usize::MAX;
        for l in 0..W {
            let k = idx[l];
            let o = unsafe { os.get_unchecked_mut(k) };
            put(&mut o.force, force[l]);
            put(&mut o.moment1, m1[l]);
            put(&mut o.moment2, m2[l]);
            // The scalar path compares with ri.min(rj); min_pd differs from f64::min only for
            // NaN radii, which validation rules out.
            if dov_l[l] > ratio * min_r[l] {
                bad = bad.min(k);
            }
        }
        bad
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::BallStore;
    use crate::contact::scalar_chunk_bb;
    use crate::contact_model::{ContactLaw, HillProps, Moisture, PairInfo};
    use crate::math::Vec3;
    use crate::rng::Rng;

    fn bits(o: &ContactOut) -> [u64; 9] {
        let mut b = [0u64; 9];
        for k in 0..3 {
            b[k] = o.force[k].to_bits();
            b[3 + k] = o.moment1[k].to_bits();
            b[6 + k] = o.moment2[k].to_bits();
        }
        b
    }

    fn state_bits(s: &HillState) -> Vec<u64> {
        let mut v = Vec::new();
        Hill::pack(s, &mut v);
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// Stiffness rows of random hill contacts (open, shallow, deep, damped and undamped, one pair
    /// of coincident balls): the four-lane rows are the scalar rows' bits.
    #[test]
    fn four_lane_stiffness_rows_give_the_scalar_bits() {
        let mut rng = Rng::new(11);
        let n = 1027; // the scalar tail runs too
        let mut pos = Vec::new();
        let mut radius = Vec::new();
        let mut keys = Vec::new();
        let mut states = Vec::new();
        for c in 0..n {
            let r1 = 0.002 + 0.01 * rng.next_f64();
            let r2 = 0.002 + 0.01 * rng.next_f64();
            let dir = Vec3::new(
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            )
            .normalize();
            let gap = (rng.next_f64() - 0.7) * 1e-3;
            let p1 = Vec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64());
            let p2 = if c == 5 {
                p1
            } else {
                p1 + dir * (r1 + r2 + gap)
            };
            pos.extend([p1, p2]);
            radius.extend([r1, r2]);
            keys.push(((2 * c) as u32, (2 * c + 1) as u32));
            let alpha = if c % 3 == 0 {
                0.0
            } else {
                0.9 * rng.next_f64()
            };
            let props = HillProps::new(29e9, 0.15).damping_constant(alpha);
            let pair = PairInfo {
                r1,
                r2,
                m1: 1.0,
                m2: 1.0,
                wall: false,
            };
            let mut s = Hill::new_state(&props, &pair);
            s.overlap = match c % 4 {
                0 => -gap.abs(),
                1 => 1e-9,
                _ => gap.abs() * 0.1,
            };
            states.push(s);
        }
        let mut lanes = vec![StiffRow::default(); n];
        hill_rows_bb(&keys, &states, &pos, &radius, &mut lanes);
        let b = |v: &Vec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
        for c in 0..n {
            let want = scalar_row_bb::<Hill>(keys[c], &states[c], &pos, &radius);
            let got = &lanes[c];
            assert_eq!(b(&got.trans), b(&want.trans), "trans of contact {c}");
            assert_eq!(b(&got.rot1), b(&want.rot1), "rot1 of contact {c}");
            assert_eq!(b(&got.rot2), b(&want.rot2), "rot2 of contact {c}");
        }
    }

    /// Random ball pairs around touching (open, closing, closed, deep, wet, ruptured, sliding,
    /// sticking, frictionless, zero history): the four-lane kernel gives the scalar path's bits,
    /// state and output, on every contact, and flags the same first deep overlap.
    #[test]
    fn four_lanes_give_the_scalar_bits() {
        #[cfg(target_arch = "x86_64")]
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("this CPU has no AVX2: both sides run the scalar path");
        }
        let mut rng = Rng::new(7);
        let mut balls = BallStore::default();
        let n_pairs = 4003; // not a multiple of four: the scalar tail runs too
        let mut keys = Vec::new();
        let mut states = Vec::new();
        let props = HillProps::new(29e9, 0.15)
            .friction(0.4)
            .damping_constant(0.48)
            .suction(2e4);
        for c in 0..n_pairs {
            let r1 = 0.007 + 0.003 * rng.next_f64();
            let r2 = 0.007 + 0.003 * rng.next_f64();
            let dir = Vec3::new(
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            )
            .normalize();
            let gap = (rng.next_f64() - 0.6) * 2e-4 * if c % 17 == 0 { 40.0 } else { 1.0 };
            let p1 = Vec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64());
            let p2 = p1 + dir * (r1 + r2 + gap);
            for (p, r) in [(p1, r1), (p2, r2)] {
                balls.push(
                    balls.len() as u64 + 1,
                    &crate::BallSpec::new([p.x, p.y, p.z], r, 2650.0),
                    0,
                );
                let k = balls.len() - 1;
                balls.vel[k] = Vec3::new(
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                ) * 0.05;
                balls.spin[k] = Vec3::new(
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(-1.0, 1.0),
                ) * 3.0;
            }
            let (i, j) = ((2 * c) as u32, (2 * c + 1) as u32);
            keys.push(if c % 3 == 0 { (j, i) } else { (i, j) });
            let pair = PairInfo {
                r1,
                r2,
                m1: balls.mass[2 * c],
                m2: balls.mass[2 * c + 1],
                wall: false,
            };
            let mut s = Hill::new_state(&props, &pair);
            match c % 5 {
                0 => {}
                1 => {
                    s.overlap = 1e-5;
                    s.fs_h = Vec3::new(
                        rng.uniform(-1.0, 1.0),
                        rng.uniform(-1.0, 1.0),
                        rng.uniform(-1.0, 1.0),
                    ) * 50.0;
                }
                2 => {
                    s.overlap = 1e-5;
                    s.fs_h = Vec3::new(
                        rng.uniform(-1.0, 1.0),
                        rng.uniform(-1.0, 1.0),
                        rng.uniform(-1.0, 1.0),
                    ) * 1e4;
                }
                3 => s.make_wet(2e4),
                _ => {
                    s.make_wet(2e4);
                    s.fs_h = Vec3::new(rng.uniform(-1.0, 1.0), 0.0, 0.0) * 10.0;
                    s.overlap = 2e-6;
                }
            }
            if c % 11 == 0 {
                s.moisture = Moisture::Ruptured;
            }
            if c % 7 == 0 {
                s.friction = 0.0;
            }
            states.push(s);
        }
        let view = crate::contact::BallView::new(&balls);
        let keys = view.check(&keys);
        let (mut st_a, mut st_b) = (states.clone(), states);
        let mut out_a = vec![ContactOut::default(); n_pairs];
        let mut out_b = out_a.clone();
        for ratio in [0.01, 1.0] {
            for _step in 0..3 {
                let ba =
                    scalar_chunk_bb::<Hill, false>(keys, &mut st_a, &mut out_a, None, 1e-6, ratio);
                let bb = hill_chunk_bb(keys, &mut st_b, &mut out_b, 1e-6, ratio);
                assert_eq!(ba, bb, "first deep overlap");
                for c in 0..n_pairs {
                    assert_eq!(bits(&out_a[c]), bits(&out_b[c]), "output of contact {c}");
                    assert_eq!(
                        state_bits(&st_a[c]),
                        state_bits(&st_b[c]),
                        "state of contact {c}"
                    );
                }
            }
        }
        // The mix above exercised every branch.
        let closed = st_a.iter().filter(|s| s.overlap > 0.0).count();
        let wet = st_a.iter().filter(|s| s.moisture == Moisture::Wet).count();
        let ruptured = st_a
            .iter()
            .filter(|s| s.moisture == Moisture::Ruptured)
            .count();
        assert!(closed > 500 && closed < n_pairs - 500, "closed {closed}");
        assert!(
            wet > 300 && ruptured > 100,
            "wet {wet}, ruptured {ruptured}"
        );
    }
}
