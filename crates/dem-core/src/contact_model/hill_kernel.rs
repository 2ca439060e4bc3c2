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
    use crate::contact_model::lanes::*;
    use crate::math::{Vec3, dot3};
    use std::arch::x86_64::*;

    /// Contacts per block of the two passes: small enough that the ends read by the first pass
    /// are still in L1 for the second.
    const BLOCK: usize = 128;
    const _: () = assert!(BLOCK.is_power_of_two());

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

    use crate::contact_model::test_bits;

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
                    assert_eq!(
                        test_bits::out(&out_a[c]),
                        test_bits::out(&out_b[c]),
                        "output of contact {c}"
                    );
                    assert_eq!(
                        test_bits::state::<Hill>(&st_a[c]),
                        test_bits::state::<Hill>(&st_b[c]),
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
