//! The linear parallel-bond model's ball-ball force kernel, four intact bonds at a time (AVX2).
//!
//! A geogrid is a lattice of bonded balls: its bonds are the largest contact array of a grid
//! specimen and every one of them is evaluated every cycle (a bond is never open). One at a time
//! each is a chain of scalar operations on 3-vectors with a square root and a division for the
//! contact normal and for each of the bond's two history rotations (more where the linear part
//! has a history, slides or is damped, and for a bond with a strength); here four bonds run side by
//! side in the lanes of AVX2 registers ([`crate::contact_model::lanes`]). The lanes perform
//! exactly the operations of the scalar path ([`crate::contact::scalar_chunk_bb`] with
//! [`LinearPbond::force`]) in the same order, branches as blends, so the results are the same
//! bits (this module's tests compare every state and output on random bonds). The strength check
//! runs per lane with the scalar law's own code ([`LinearPbondState::breaks`]), after the
//! lanes' increments.
//!
//! A first pass over each block of the chunk runs the contacts without an intact bond (broken or
//! never bonded: the linear part alone, mostly open) on the scalar path at once and queues the
//! intact bonds, which then run four at a time. Machines without AVX2, and energy tracking, run
//! the scalar path.

use crate::contact::{ChunkKeys, ContactKernel, ContactOut, scalar_chunk_bb};
use crate::contact_model::hill_kernel::four_wide;
use crate::contact_model::pbond::BondState;
use crate::contact_model::{LinearPbond, LinearPbondState};

/// The scalar kernels but for the force pass without energy tracking, which runs this file's
/// four-lane kernel where the CPU has AVX2; a bonded contact's overlap is not checked (grid balls
/// overlap by construction).
impl ContactKernel for LinearPbond {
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
            return scalar_chunk_bb::<Self, ENERGY>(keys, st, os, ws, dt, ratio);
        }
        pbond_chunk_bb(keys, st, os, dt, ratio)
    }
    fn check_overlap(s: &LinearPbondState) -> bool {
        s.bond != BondState::Bonded
    }
}

/// The parallel-bond force pass over one chunk of ball-ball contacts (no energy tracking); the
/// same contract and the same bits as [`scalar_chunk_bb`] for [`LinearPbond`].
pub(crate) fn pbond_chunk_bb(
    keys: ChunkKeys,
    st: &mut [LinearPbondState],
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
    scalar_chunk_bb::<LinearPbond, false>(keys, st, os, None, dt, ratio)
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;
    use crate::contact_model::lanes::*;
    use std::arch::x86_64::*;

    /// Contacts per block of the two passes: the length of the queue of intact bonds.
    const BLOCK: usize = 128;

    /// [`super::pbond_chunk_bb`] with AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) fn chunk(
        keys: ChunkKeys,
        st: &mut [LinearPbondState],
        os: &mut [ContactOut],
        dt: f64,
        ratio: f64,
    ) -> usize {
        let n = st.len().min(os.len()).min(keys.len());
        let mut bad = usize::MAX;
        let mut queue = [0usize; BLOCK];
        let scalar = |k: usize, st: &mut [LinearPbondState], os: &mut [ContactOut]| {
            scalar_chunk_bb::<LinearPbond, false>(
                keys.part(k..k + 1),
                &mut st[k..k + 1],
                &mut os[k..k + 1],
                None,
                dt,
                ratio,
            ) != usize::MAX
        };
        for b0 in (0..n).step_by(BLOCK) {
            let b1 = (b0 + BLOCK).min(n);
            // Pass 1: contacts without an intact bond on the scalar path, the bonds queued.
            let mut queued = 0;
            for k in b0..b1 {
                if st[k].bond == BondState::Bonded {
                    queue[queued] = k;
                    queued += 1;
                } else if scalar(k, st, os) {
                    bad = bad.min(k);
                }
            }
            // Pass 2: the bonds, four at a time; the last one to three on the scalar path.
            let full = queued - queued % W;
            for q in (0..full).step_by(W) {
                let idx = [queue[q], queue[q + 1], queue[q + 2], queue[q + 3]];
                // SAFETY: the queue holds contacts of `b0..b1`, below `n`, the length of the
                // shortest of `keys`, `st` and `os`; each at most once.
                #[allow(unsafe_code)]
                let b = unsafe { group(keys, idx, st, os, dt, ratio) };
                bad = bad.min(b);
            }
            for &k in &queue[full..queued] {
                if scalar(k, st, os) {
                    bad = bad.min(k);
                }
            }
        }
        bad
    }

    /// Four intact bonds at indices `idx` (each index once): [`crate::contact::scalar_chunk_bb`]'s
    /// kinematics, [`crate::contact_model::Linear::update`], the bond increments of
    /// [`LinearPbond::force`], its strength check per lane and `write_out_bb`. Returns the
    /// smallest index among those that broke and overlap more than `ratio` × the smaller
    /// radius, or `usize::MAX`.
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
        st: &mut [LinearPbondState],
        os: &mut [ContactOut],
        dt: f64,
        ratio: f64,
    ) -> usize {
        debug_assert!(
            idx.iter()
                .all(|&k| k < keys.len() && k < st.len() && k < os.len())
        );
        // SAFETY (here and at every read and write of `st` and `os` below): the caller's
        // contract.
        let e = unsafe {
            [
                keys.ends_unchecked(idx[0]),
                keys.ends_unchecked(idx[1]),
                keys.ends_unchecked(idx[2]),
                keys.ends_unchecked(idx[3]),
            ]
        };
        let s: [&LinearPbondState; W] = unsafe {
            [
                st.get_unchecked(idx[0]),
                st.get_unchecked(idx[1]),
                st.get_unchecked(idx[2]),
                st.get_unchecked(idx[3]),
            ]
        };
        // One field (or method) of the four states, as lanes (no closure: a closure would not
        // inherit this function's target features).
        macro_rules! of {
            ($($f:tt)+) => {
                lanes([s[0].$($f)+, s[1].$($f)+, s[2].$($f)+, s[3].$($f)+])
            };
        }
        let zero = _mm256_setzero_pd();
        let vdt = splat(dt);
        // Geometry (contact::scalar_chunk_bb and contact::kin_ball_ball_from).
        // (Spelled out as in the hill kernel's group: the same geometry from a shared function
        // returning a struct cost the hill group ~95 more instructions per particle-step in the
        // peer benchmark, spills of the returned lanes.)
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
        let w1 = V3::gather([e[0].0.2, e[1].0.2, e[2].0.2, e[3].0.2]);
        let w2 = V3::gather([e[0].1.2, e[1].1.2, e[2].1.2, e[3].1.2]);
        let arm = w1.scale(l1).add(w2.scale(l2));
        let v1 = V3::gather([e[0].0.1, e[1].0.1, e[2].0.1, e[3].0.1]);
        let v2 = V3::gather([e[0].1.1, e[1].1.1, e[2].1.1, e[3].1.1]);
        let vel = v2.sub(v1).sub(arm.cross(nrm));
        let spin = w2.sub(w1);
        let vn = vel.dot(nrm);
        let vs = vel.sub(nrm.scale(vn));

        // Linear::update: the springs where the balls overlap (!(g ≥ 0)), nothing where not.
        let closed = _mm256_cmp_pd::<_CMP_NGE_UQ>(gap, zero);
        let kn = of!(linear.kn);
        let ks = of!(linear.ks);
        let fn_l = _mm256_mul_pd(kn, gap);
        let cap = _mm256_mul_pd(neg(of!(linear.friction)), fn_l);
        let fs_old = V3::gather([
            &s[0].linear.fs_l,
            &s[1].linear.fs_l,
            &s[2].linear.fs_l,
            &s[3].linear.fs_l,
        ]);
        let trial = rotate_into_plane_or_zero(fs_old, nrm).sub(vs.scale(_mm256_mul_pd(ks, vdt)));
        // contact_model::coulomb_slider (no slip work without energy tracking).
        let tm2 = trial.dot(trial);
        let stick = _mm256_cmp_pd::<_CMP_LE_OQ>(tm2, _mm256_mul_pd(cap, cap));
        let fs_l = if _mm256_movemask_pd(stick) == 0b1111 {
            trial
        } else {
            V3::select(
                stick,
                trial,
                trial.scale(_mm256_div_pd(cap, _mm256_sqrt_pd(tm2))),
            )
        };
        let m_c = of!(linear.m_c);
        let two = splat(2.0);
        let beta_n = of!(linear.normal_damping);
        // The dashpots' square roots only where some lane has one (a grid bond has none).
        let damped_n = _mm256_cmp_pd::<_CMP_GT_OQ>(beta_n, zero);
        let fn_d = if _mm256_movemask_pd(damped_n) == 0 {
            zero
        } else {
            _mm256_and_pd(
                _mm256_mul_pd(
                    _mm256_mul_pd(
                        _mm256_mul_pd(two, beta_n),
                        _mm256_sqrt_pd(_mm256_mul_pd(m_c, kn)),
                    ),
                    vn,
                ),
                damped_n,
            )
        };
        let beta_s = of!(linear.shear_damping);
        let damped_s = _mm256_cmp_pd::<_CMP_GT_OQ>(beta_s, zero);
        let fs_d = if _mm256_movemask_pd(damped_s) == 0 {
            V3::zero()
        } else {
            V3::select(
                damped_s,
                vs.neg().scale(_mm256_mul_pd(
                    _mm256_mul_pd(two, beta_s),
                    _mm256_sqrt_pd(_mm256_mul_pd(m_c, ks)),
                )),
                V3::zero(),
            )
        };
        // An open lane's springs and dashpots are cleared and its linear force is +0.
        let fn_l = _mm256_and_pd(fn_l, closed);
        let fn_d = _mm256_and_pd(fn_d, closed);
        let fs_l = V3::select(closed, fs_l, V3::zero());
        let fs_d = V3::select(closed, fs_d, V3::zero());
        let lin_force = V3::select(
            closed,
            nrm.neg()
                .scale(_mm256_add_pd(fn_l, fn_d))
                .add(fs_l)
                .add(fs_d),
            V3::zero(),
        );

        // LinearPbond::force: the bond's increments.
        let area = of!(area());
        let inertia = of!(inertia());
        let polar = of!(polar());
        let kn_b = of!(kn);
        let ks_b = of!(ks);
        let wt = spin.dot(nrm);
        let wb = spin.sub(nrm.scale(wt));
        let fn_b = _mm256_add_pd(
            of!(fn_b),
            _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(kn_b, area), vn), vdt),
        );
        let fs_b_old = V3::gather([&s[0].fs_b, &s[1].fs_b, &s[2].fs_b, &s[3].fs_b]);
        let fs_b = rotate_into_plane(fs_b_old, nrm)
            .sub(vs.scale(_mm256_mul_pd(_mm256_mul_pd(ks_b, area), vdt)));
        let mt_b = _mm256_sub_pd(
            of!(mt_b),
            _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(ks_b, polar), wt), vdt),
        );
        let mb_b_old = V3::gather([&s[0].mb_b, &s[1].mb_b, &s[2].mb_b, &s[3].mb_b]);
        let mb_b = rotate_into_plane(mb_b_old, nrm)
            .sub(wb.scale(_mm256_mul_pd(_mm256_mul_pd(kn_b, inertia), vdt)));
        let bond_force = lin_force.add(nrm.neg().scale(fn_b).add(fs_b));
        let bond_moment = nrm.scale(mt_b).add(mb_b);
        // LinearPbondState::breaks in lanes, to learn whether any lane breaks (rare): σ̄ > σ̄_c,
        // or τ̄ > c̄ − σ̄_n tan φ̄, where a strength is finite. Only then does the scalar check
        // run, on the lanes that break (it reaches the same verdict: the same operations).
        let inf = splat(f64::INFINITY);
        let tensile = of!(tensile_strength);
        let cohesion = of!(cohesion);
        let finite = |x: F| _mm256_cmp_pd::<_CMP_LT_OQ>(abs(x), inf);
        let strong = _mm256_or_pd(finite(tensile), finite(cohesion));
        // (No strength in any lane, as in a grid's bonds: nothing to compute.)
        let breaking = if _mm256_movemask_pd(strong) == 0 {
            0
        } else {
            let beta = of!(moment_contribution);
            let rb = of!(radius);
            let sn = _mm256_div_pd(fn_b, area);
            let sigma = _mm256_add_pd(
                sn,
                _mm256_div_pd(
                    _mm256_mul_pd(_mm256_mul_pd(beta, _mm256_sqrt_pd(mb_b.dot(mb_b))), rb),
                    inertia,
                ),
            );
            let tau = _mm256_add_pd(
                _mm256_div_pd(_mm256_sqrt_pd(fs_b.dot(fs_b)), area),
                _mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(beta, abs(mt_b)), rb), polar),
            );
            let tau_c = _mm256_sub_pd(cohesion, _mm256_mul_pd(sn, of!(tan_phi)));
            let breaking = _mm256_and_pd(
                strong,
                _mm256_or_pd(
                    _mm256_cmp_pd::<_CMP_GT_OQ>(sigma, tensile),
                    _mm256_cmp_pd::<_CMP_GT_OQ>(tau, tau_c),
                ),
            );
            _mm256_movemask_pd(breaking)
        };

        // The state, and the strength check per lane with the scalar law's code.
        let (gap_l, fn_l, fn_d, fn_b, mt_b) =
            (arr(gap), arr(fn_l), arr(fn_d), arr(fn_b), arr(mt_b));
        let (fs_l, fs_d, fs_b, mb_b) = (fs_l.rows(), fs_d.rows(), fs_b.rows(), mb_b.rows());
        let (area, inertia, polar) = (arr(area), arr(inertia), arr(polar));
        let mut broken = [0.0f64; W];
        for l in 0..W {
            let s = unsafe { st.get_unchecked_mut(idx[l]) };
            let lin = &mut s.linear;
            lin.gap = gap_l[l];
            lin.fn_l = fn_l[l];
            put(&mut lin.fs_l, fs_l[l]);
            lin.fn_d = fn_d[l];
            put(&mut lin.fs_d, fs_d[l]);
            s.fn_b = fn_b[l];
            put(&mut s.fs_b, fs_b[l]);
            s.mt_b = mt_b[l];
            put(&mut s.mb_b, mb_b[l]);
            if breaking & (1 << l) != 0 && s.breaks(area[l], inertia[l], polar[l]) {
                broken[l] = f64::from_bits(u64::MAX);
            }
        }
        // A broken lane keeps its linear force and no moment (the scalar law returns there).
        let broken = lanes(broken);
        let force = V3::select(broken, lin_force, bond_force);
        let moment = V3::select(broken, V3::zero(), bond_moment);
        // contact::write_out_bb.
        let t = nrm.cross(force);
        let m1 = t.scale(l1).neg().sub(moment);
        let m2 = t.scale(l2).neg().add(moment);
        let (force, m1, m2) = (force.rows(), m1.rows(), m2.rows());
        let mut bad = usize::MAX;
        for l in 0..W {
            let k = idx[l];
            let o = unsafe { os.get_unchecked_mut(k) };
            put(&mut o.force, force[l]);
            put(&mut o.moment1, m1[l]);
            put(&mut o.moment2, m2[l]);
            // The scalar path's overlap check: only a bond that broke here is checked.
            let (ri, rj) = (e[l].0.3, e[l].1.3);
            if -gap_l[l] > ratio * ri.min(rj)
                && unsafe { st.get_unchecked(k) }.bond != BondState::Bonded
            {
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
    use crate::contact_model::{ContactLaw, LinearPbondProps, PairInfo};
    use crate::math::Vec3;
    use crate::rng::Rng;

    use crate::contact_model::test_bits;

    fn random_vec(rng: &mut Rng, scale: f64) -> Vec3 {
        Vec3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        ) * scale
    }

    /// Random ball pairs around touching, most of them bonded (intact bonds with and without
    /// strengths, loaded so that some break in tension and some in shear this step; broken and
    /// never-bonded contacts mixed in; the linear part open and closed, sticking and sliding,
    /// damped and undamped, frictionless; zero histories; a run of grid-like bonds without linear
    /// springs or strength): the four-lane kernel gives the
    /// scalar path's bits, state and output, on every contact, and flags the same first deep
    /// overlap.
    #[test]
    fn four_lanes_give_the_scalar_bits() {
        #[cfg(target_arch = "x86_64")]
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("this CPU has no AVX2: both sides run the scalar path");
        }
        let mut rng = Rng::new(17);
        let mut balls = BallStore::default();
        let n_pairs = 4003; // not a multiple of four: the scalar tails run too
        let mut keys = Vec::new();
        let mut states = Vec::new();
        let mut props = LinearPbondProps::new(1.2e9, 1.5);
        props.effective_modulus = 5e8;
        props.friction = 0.3;
        for c in 0..n_pairs {
            let r1 = 0.002 + 0.002 * rng.next_f64();
            let r2 = 0.002 + 0.002 * rng.next_f64();
            let dir = random_vec(&mut rng, 1.0).normalize();
            let gap = (rng.next_f64() - 0.5) * 1e-4 * if c % 13 == 0 { 40.0 } else { 1.0 };
            let p1 = Vec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64());
            let p2 = p1 + dir * (r1 + r2 + gap);
            for (p, r) in [(p1, r1), (p2, r2)] {
                balls.push(
                    balls.len() as u64 + 1,
                    &crate::BallSpec::new([p.x, p.y, p.z], r, 1000.0),
                    0,
                );
                let k = balls.len() - 1;
                balls.vel[k] = random_vec(&mut rng, 0.05);
                balls.spin[k] = random_vec(&mut rng, 3.0);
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
            let mut s = LinearPbond::new_state(&props, &pair);
            // Intact bonds mostly (every ninth never bonded, every eleventh broken).
            if c % 9 != 0 {
                s.bond();
            }
            if c % 11 == 0 {
                s.bond = BondState::BrokenShear;
            }
            // Bond loads: none, moderate, and large enough to break a weak bond.
            match c % 4 {
                0 => {}
                1 => {
                    s.fn_b = rng.uniform(-1.0, 1.0) * 5.0;
                    s.fs_b = random_vec(&mut rng, 5.0);
                    s.mt_b = rng.uniform(-1.0, 1.0) * 1e-3;
                    s.mb_b = random_vec(&mut rng, 1e-3);
                }
                _ => {
                    s.fn_b = rng.uniform(-1.0, 1.0) * 80.0;
                    s.fs_b = random_vec(&mut rng, 80.0);
                    s.mt_b = rng.uniform(-1.0, 1.0) * 2e-2;
                    s.mb_b = random_vec(&mut rng, 2e-2);
                }
            }
            // Strengths: none, or finite (σ̄_c, c̄ of a few MPa; a friction angle).
            if c % 5 != 0 {
                s.tensile_strength = 2e6 + 4e6 * rng.next_f64();
                s.cohesion = 2e6 + 4e6 * rng.next_f64();
                s.tan_phi = (20.0f64).to_radians().tan();
            }
            if c % 6 == 0 {
                s.linear.normal_damping = 0.2;
            }
            if c % 10 == 0 {
                s.linear.shear_damping = 0.3;
            }
            if c % 7 == 0 {
                s.linear.friction = 0.0;
            }
            // Linear shear histories: none, sticking, and beyond the slider's cap.
            if c % 3 == 1 {
                s.linear.fs_l = random_vec(&mut rng, 0.5);
            } else if c % 3 == 2 {
                s.linear.fs_l = random_vec(&mut rng, 1e3);
            }
            // The last fifth as a geogrid's bonds: no linear springs, no dashpots, no strength
            // (so whole lane groups take the short cuts past the zero history, the dashpots and
            // the strength check).
            if c >= 3200 {
                s.linear = LinearPbond::new_state(&LinearPbondProps::new(1.2e9, 1.5), &pair).linear;
                s.tensile_strength = f64::INFINITY;
                s.cohesion = f64::INFINITY;
            }
            states.push(s);
        }
        let view = crate::contact::BallView::new(&balls);
        let keys = view.check(&keys);
        let (mut st_a, mut st_b) = (states.clone(), states);
        let mut out_a = vec![ContactOut::default(); n_pairs];
        let mut out_b = out_a.clone();
        let bonded =
            |st: &[LinearPbondState]| st.iter().filter(|s| s.bond == BondState::Bonded).count();
        let bonded_before = bonded(&st_a);
        for ratio in [0.01, 1.0] {
            for _step in 0..3 {
                let ba = scalar_chunk_bb::<LinearPbond, false>(
                    keys, &mut st_a, &mut out_a, None, 1e-6, ratio,
                );
                let bb = pbond_chunk_bb(keys, &mut st_b, &mut out_b, 1e-6, ratio);
                assert_eq!(ba, bb, "first deep overlap");
                for c in 0..n_pairs {
                    assert_eq!(
                        test_bits::out(&out_a[c]),
                        test_bits::out(&out_b[c]),
                        "output of contact {c}"
                    );
                    assert_eq!(
                        test_bits::state::<LinearPbond>(&st_a[c]),
                        test_bits::state::<LinearPbond>(&st_b[c]),
                        "state of contact {c}"
                    );
                }
            }
        }
        // The mix above exercised every branch: bonds that broke in tension and in shear, intact
        // ones, the linear part open and closed, and a deep overlap of a broken bond flagged.
        let count = |b: BondState| st_a.iter().filter(|s| s.bond == b).count();
        let (tension, shear) = (
            count(BondState::BrokenTension),
            count(BondState::BrokenShear),
        );
        let intact = bonded(&st_a);
        assert!(intact > 1500, "intact {intact}");
        assert!(
            bonded_before - intact > 200,
            "broke {}",
            bonded_before - intact
        );
        assert!(
            tension > 50 && shear > 400,
            "tension {tension}, shear {shear}"
        );
        let closed = st_a.iter().filter(|s| s.linear.gap < 0.0).count();
        assert!(closed > 1000 && closed < n_pairs - 1000, "closed {closed}");
        let sliding = st_a
            .iter()
            .filter(|s| {
                s.linear.gap < 0.0
                    && s.linear.fs_l.norm() >= 0.999 * s.linear.friction * -s.linear.fn_l
                    && s.linear.friction > 0.0
            })
            .count();
        assert!(sliding > 100, "sliding {sliding}");
        let ba =
            scalar_chunk_bb::<LinearPbond, false>(keys, &mut st_a, &mut out_a, None, 1e-6, 0.01);
        assert_ne!(ba, usize::MAX, "no deep overlap flagged");
    }
}
