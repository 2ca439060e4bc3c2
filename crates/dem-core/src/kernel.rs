//! The hill model's ball-ball force kernel, four contacts at a time.
//!
//! The hot loop of a dry granular run is the hill law over ball-ball contacts. One contact at a
//! time it is a chain of scalar operations on 3-vectors (two-lane SSE at best, with shuffles);
//! here four contacts run side by side, one contact per lane, so every arithmetic instruction
//! does four contacts' work. The lanes perform exactly the operations of the scalar path
//! ([`crate::contact::scalar_chunk_bb`] with [`Hill::force`]) in the same order — branches
//! become selects, both sides computed — so the results are the same bits (checked by this
//! module's tests on random contacts, and by the determinism tests end to end).
//!
//! Only what is branch-heavy and rare stays scalar, per lane: the moisture step (Eq. 12: the
//! liquid-bridge force and rupture, only for wet contacts) and the tail of a chunk that does not
//! fill four lanes. Energy tracking runs the scalar path.
//!
//! On x86-64 machines with AVX2 the same code is also compiled with AVX2 enabled (four-lane
//! vectors instead of two) and chosen at run time; AVX2 changes the instruction encoding, not
//! the arithmetic (no fused multiply-add is used), so every machine gets the same bits.

// `!(a <= b)` is kept where the scalar path has it: it differs from `a > b` for NaN, and the
// lanes must give the scalar path's bits even then. Lane loops index several arrays at once.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

use crate::contact::{ChunkKeys, ContactOut, scalar_chunk_bb};
use crate::math::Vec3;
use crate::model::{Hill, HillState, Moisture};

/// Lanes per group.
const W: usize = 4;
type V = [f64; W];

#[inline(always)]
fn map2(a: V, b: V, f: impl Fn(f64, f64) -> f64) -> V {
    let mut r = [0.0; W];
    for l in 0..W {
        r[l] = f(a[l], b[l]);
    }
    r
}
#[inline(always)]
fn add(a: V, b: V) -> V {
    map2(a, b, |x, y| x + y)
}
#[inline(always)]
fn sub(a: V, b: V) -> V {
    map2(a, b, |x, y| x - y)
}
#[inline(always)]
fn mul(a: V, b: V) -> V {
    map2(a, b, |x, y| x * y)
}
#[inline(always)]
fn div(a: V, b: V) -> V {
    map2(a, b, |x, y| x / y)
}
#[inline(always)]
fn neg(a: V) -> V {
    a.map(|x| -x)
}
#[inline(always)]
fn sqrt(a: V) -> V {
    a.map(f64::sqrt)
}
#[inline(always)]
fn splat(x: f64) -> V {
    [x; W]
}
/// Lane masks.
type M = [bool; W];
/// Per lane `if m { a } else { b }`.
#[inline(always)]
fn select(m: M, a: V, b: V) -> V {
    let mut r = [0.0; W];
    for l in 0..W {
        r[l] = if m[l] { a[l] } else { b[l] };
    }
    r
}
#[inline(always)]
fn cmp(a: V, b: V, f: impl Fn(f64, f64) -> bool) -> M {
    let mut r = [false; W];
    for l in 0..W {
        r[l] = f(a[l], b[l]);
    }
    r
}

/// Four 3-vectors, one per lane.
#[derive(Clone, Copy)]
struct V3 {
    x: V,
    y: V,
    z: V,
}

impl V3 {
    const ZERO: V3 = V3 {
        x: [0.0; W],
        y: [0.0; W],
        z: [0.0; W],
    };
    #[inline(always)]
    fn add(self, o: V3) -> V3 {
        V3 {
            x: add(self.x, o.x),
            y: add(self.y, o.y),
            z: add(self.z, o.z),
        }
    }
    #[inline(always)]
    fn sub(self, o: V3) -> V3 {
        V3 {
            x: sub(self.x, o.x),
            y: sub(self.y, o.y),
            z: sub(self.z, o.z),
        }
    }
    #[inline(always)]
    fn scale(self, s: V) -> V3 {
        V3 {
            x: mul(self.x, s),
            y: mul(self.y, s),
            z: mul(self.z, s),
        }
    }
    #[inline(always)]
    fn neg(self) -> V3 {
        V3 {
            x: neg(self.x),
            y: neg(self.y),
            z: neg(self.z),
        }
    }
    /// [`crate::math::dot3`] per lane.
    #[inline(always)]
    fn dot(self, o: V3) -> V {
        add(add(mul(self.x, o.x), mul(self.y, o.y)), mul(self.z, o.z))
    }
    /// [`crate::math::cross3`] per lane.
    #[inline(always)]
    fn cross(self, o: V3) -> V3 {
        V3 {
            x: sub(mul(self.y, o.z), mul(self.z, o.y)),
            y: sub(mul(self.z, o.x), mul(self.x, o.z)),
            z: sub(mul(self.x, o.y), mul(self.y, o.x)),
        }
    }
    #[inline(always)]
    fn select(m: M, a: V3, b: V3) -> V3 {
        V3 {
            x: select(m, a.x, b.x),
            y: select(m, a.y, b.y),
            z: select(m, a.z, b.z),
        }
    }
    #[inline(always)]
    fn set(&mut self, l: usize, v: &Vec3) {
        self.x[l] = v.x;
        self.y[l] = v.y;
        self.z[l] = v.z;
    }
    #[inline(always)]
    fn get(&self, l: usize) -> Vec3 {
        Vec3::new(self.x[l], self.y[l], self.z[l])
    }
}

/// [`crate::math::rotate_into_plane`] per lane.
#[inline(always)]
fn rotate_into_plane(f: V3, n: V3) -> V3 {
    let mag2 = f.dot(f);
    let t = f.sub(n.scale(f.dot(n)));
    let t2 = t.dot(t);
    let scaled = t.scale(sqrt(div(mag2, t2)));
    let zero = splat(0.0);
    let r = V3::select(cmp(t2, mag2, |a, b| a == b), t, scaled);
    let r = V3::select(cmp(t2, zero, |a, b| a == b), V3::ZERO, r);
    V3::select(cmp(mag2, zero, |a, b| a == b), f, r)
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
    {
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            #[allow(unsafe_code)]
            return unsafe { hill_chunk_bb_avx2(keys, st, os, dt, ratio) };
        }
    }
    hill_chunk_bb_impl(keys, st, os, dt, ratio)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(unsafe_code)]
unsafe fn hill_chunk_bb_avx2(
    keys: ChunkKeys,
    st: &mut [HillState],
    os: &mut [ContactOut],
    dt: f64,
    ratio: f64,
) -> usize {
    hill_chunk_bb_impl(keys, st, os, dt, ratio)
}

#[inline(always)]
fn hill_chunk_bb_impl(
    keys: ChunkKeys,
    st: &mut [HillState],
    os: &mut [ContactOut],
    dt: f64,
    ratio: f64,
) -> usize {
    let n = st.len().min(os.len()).min(keys.len());
    let full = n - n % W;
    let mut bad = usize::MAX;
    for g in (0..full).step_by(W) {
        let b = group(
            keys.part(g..g + W),
            &mut st[g..g + W],
            &mut os[g..g + W],
            dt,
            ratio,
        );
        if bad == usize::MAX && b != usize::MAX {
            bad = g + b;
        }
    }
    let b = scalar_chunk_bb::<Hill, false>(
        keys.part(full..n),
        &mut st[full..n],
        &mut os[full..n],
        None,
        dt,
        ratio,
    );
    if bad == usize::MAX && b != usize::MAX {
        bad = full + b;
    }
    bad
}

/// Four consecutive contacts: `keys`, `st` and `os` hold exactly [`W`] items. Returns the
/// first lane whose overlap is too large, or `usize::MAX`.
#[inline(always)]
fn group(
    keys: ChunkKeys,
    st: &mut [HillState],
    os: &mut [ContactOut],
    dt: f64,
    ratio: f64,
) -> usize {
    // Gather the two ends and the states into lanes.
    let (mut r1, mut r2) = ([0.0; W], [0.0; W]);
    let (mut p1, mut p2, mut v1, mut v2, mut w1, mut w2) =
        (V3::ZERO, V3::ZERO, V3::ZERO, V3::ZERO, V3::ZERO, V3::ZERO);
    let (mut kn, mut ks, mut eta_n, mut eta_s, mut mu, mut old) =
        ([0.0; W], [0.0; W], [0.0; W], [0.0; W], [0.0; W], [0.0; W]);
    let mut fs_old = V3::ZERO;
    let mut wet = [false; W];
    for l in 0..W {
        let ((a1, b1, c1, ra), (a2, b2, c2, rb)) = keys.ends(l);
        p1.set(l, a1);
        v1.set(l, b1);
        w1.set(l, c1);
        p2.set(l, a2);
        v2.set(l, b2);
        w2.set(l, c2);
        r1[l] = ra;
        r2[l] = rb;
        let s = &st[l];
        kn[l] = s.kn_coef;
        ks[l] = s.ks_coef;
        eta_n[l] = s.eta_n;
        eta_s[l] = s.eta_s;
        mu[l] = s.friction;
        old[l] = s.overlap;
        fs_old.set(l, &s.fs_h);
        wet[l] = s.moisture == Moisture::Wet;
    }
    // Geometry (contact::scalar_chunk_bb and contact::kin_ball_ball_from).
    let d = p2.sub(p1);
    let dist = sqrt(d.dot(d));
    let gap = sub(sub(dist, r1), r2);
    let zero = splat(0.0);
    // Hill::open_update: dry (or ruptured) and open.
    let mut open = cmp(gap, zero, |g, _| !(g <= 0.0));
    for l in 0..W {
        open[l] &= !wet[l];
    }
    let inv = div(splat(1.0), dist);
    let nd = d.scale(inv);
    let dist_pos = cmp(dist, zero, |a, b| a > b);
    let xhat = V3 {
        x: splat(1.0),
        y: zero,
        z: zero,
    };
    let nrm = V3::select(dist_pos, nd, xhat);
    let half_gap = mul(splat(0.5), gap);
    let l1 = add(r1, half_gap);
    let l2 = add(r2, half_gap);
    let arm = w1.scale(l1).add(w2.scale(l2));
    let vel = v2.sub(v1).sub(arm.cross(nrm));
    // Step 1 (Eq. 12), per lane and only for wet contacts: the moisture force and rupture.
    let mut f_m = [0.0; W];
    for l in 0..W {
        if wet[l] {
            f_m[l] = st[l].moisture_step(gap[l]);
        }
    }
    // Hill::force, Eq. 13-18.
    let dov = neg(gap);
    let closed = cmp(dov, zero, |a, b| !(a <= b));
    let vn = vel.dot(nrm);
    let vs = vel.sub(nrm.scale(vn));
    let sd = sqrt(dov);
    let qd = sqrt(sd);
    let fn_d = mul(mul(eta_n, qd), vn);
    let fn_s = add(mul(mul(neg(kn), dov), sd), fn_d);
    let cap = map2(neg(mu), fn_s, |a, b| (a * b).max(0.0));
    let ks_t = mul(ks, sd);
    let fs_h0 = rotate_into_plane(fs_old, nrm);
    let trial = fs_h0.sub(vs.scale(mul(ks_t, splat(dt))));
    let tm2 = trial.dot(trial);
    let cap2 = mul(cap, cap);
    let stick = cmp(tm2, cap2, |a, b| a <= b);
    let fs_h = V3::select(stick, trial, trial.scale(div(cap, sqrt(tm2))));
    let fs_d = vs.neg().scale(mul(eta_s, qd));
    let total = fs_h.add(fs_d);
    let t2 = total.dot(total);
    let capped = cmp(t2, cap2, |a, b| a > b);
    let fs = V3::select(capped, total.scale(div(cap, sqrt(t2))), total);
    let f_closed = nrm.neg().scale(add(fn_s, f_m)).add(fs);
    // δ_o ≤ 0 (a wet contact, open): the bridge force alone, shear history cleared.
    let f_open = nrm.neg().scale(f_m);
    let force = V3::select(closed, f_closed, f_open);
    let fs_new = V3::select(closed, fs_h, V3::ZERO);
    // contact::write_out_bb with a zero contact moment.
    let t = nrm.cross(force);
    let m1 = t.scale(l1).neg().sub(V3::ZERO);
    let m2 = t.scale(l2).neg().add(V3::ZERO);
    // Write back: the fast path (open and dry) or the full update.
    let min_r = map2(r1, r2, f64::min);
    let mut bad = usize::MAX;
    for l in 0..W {
        let s = &mut st[l];
        let o = &mut os[l];
        if open[l] {
            if old[l] > 0.0 {
                s.fs_h = Vec3::zeros();
            }
            s.overlap = -gap[l];
            *o = ContactOut::default();
            continue;
        }
        s.overlap = dov[l];
        s.fs_h = fs_new.get(l);
        o.force = force.get(l);
        o.moment1 = m1.get(l);
        o.moment2 = m2.get(l);
        if bad == usize::MAX && -gap[l] > ratio * min_r[l] {
            bad = l;
        }
    }
    bad
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::BallStore;
    use crate::contact::scalar_chunk_bb;
    use crate::model::{ContactLaw, HillProps, PairInfo};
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

    /// Random ball pairs around touching (open, closing, closed, deep, wet, ruptured, sliding,
    /// sticking, zero history): the four-lane kernel gives the scalar path's bits, state and
    /// output, on every contact, and flags the same first deep overlap.
    #[test]
    fn four_lanes_give_the_scalar_bits() {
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
                let bb = hill_chunk_bb_impl(keys, &mut st_b, &mut out_b, 1e-6, ratio);
                assert_eq!(ba, bb, "first deep overlap");
                for c in 0..n_pairs {
                    assert_eq!(bits(&out_a[c]), bits(&out_b[c]), "output of contact {c}");
                    assert_eq!(
                        state_bits(&st_a[c]),
                        state_bits(&st_b[c]),
                        "state of contact {c}"
                    );
                }
                // The dispatching entry point (AVX2 where the CPU has it) too.
                let mut st_c = st_a.clone();
                let mut out_c = out_a.clone();
                let mut st_d = st_a.clone();
                let mut out_d = out_a.clone();
                scalar_chunk_bb::<Hill, false>(keys, &mut st_c, &mut out_c, None, 1e-6, ratio);
                hill_chunk_bb(keys, &mut st_d, &mut out_d, 1e-6, ratio);
                for c in 0..n_pairs {
                    assert_eq!(
                        bits(&out_c[c]),
                        bits(&out_d[c]),
                        "dispatched output of contact {c}"
                    );
                    assert_eq!(
                        state_bits(&st_c[c]),
                        state_bits(&st_d[c]),
                        "dispatched state of contact {c}"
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
