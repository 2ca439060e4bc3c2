//! Four 3-vectors in the lanes of AVX2 registers, for the four-lane contact kernels
//! (`hill_kernel.rs`, `pbond_kernel.rs`): each operation is the scalar one of `crate::math`
//! per lane, in the same order (no fused multiply-add), so the lanes give the scalar bits.

use crate::math::Vec3;
use std::arch::x86_64::*;

pub(crate) const W: usize = 4;
pub(crate) type F = __m256d;

/// Four 3-vectors, one per lane.
#[derive(Clone, Copy)]
pub(crate) struct V3 {
    pub(crate) x: F,
    pub(crate) y: F,
    pub(crate) z: F,
}

#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn lanes(a: [f64; W]) -> F {
    _mm256_set_pd(a[3], a[2], a[1], a[0])
}
#[target_feature(enable = "avx2")]
#[inline]
#[allow(unsafe_code)]
pub(crate) fn arr(v: F) -> [f64; W] {
    // SAFETY: __m256d and [f64; 4] have the same size, and every bit pattern is valid for
    // both.
    unsafe { std::mem::transmute::<F, [f64; W]>(v) }
}
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn splat(x: f64) -> F {
    _mm256_set1_pd(x)
}
/// −a (flips the sign bit, as scalar negation does).
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn neg(a: F) -> F {
    _mm256_xor_pd(a, _mm256_set1_pd(-0.0))
}
/// |a| (clears the sign bit, as `f64::abs` does).
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn abs(a: F) -> F {
    _mm256_andnot_pd(_mm256_set1_pd(-0.0), a)
}
/// Per lane `if m { a } else { b }` (m: all-ones or all-zeros lanes from a comparison).
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn select(m: F, a: F, b: F) -> F {
    _mm256_blendv_pd(b, a, m)
}

/// Writes one lane of [`V3::rows`] into `dst`.
#[target_feature(enable = "avx2")]
#[inline]
#[allow(unsafe_code)]
pub(crate) fn put(dst: &mut Vec3, (xy, z): (__m128d, __m128d)) {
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
    pub(crate) fn zero() -> V3 {
        let z = _mm256_setzero_pd();
        V3 { x: z, y: z, z }
    }
    /// The lanes of four 3-vectors: each vector's (x, y) pair in one 128-bit load, the
    /// pairs of lanes 0 and 2 and of 1 and 3 in one register each, and x and y split out
    /// by two unpacks (pure moves: the bits are the vectors').
    #[target_feature(enable = "avx2")]
    #[inline]
    #[allow(unsafe_code)]
    pub(crate) fn gather(v: [&Vec3; W]) -> V3 {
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
    pub(crate) fn rows(self) -> [(__m128d, __m128d); W] {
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
    pub(crate) fn add(self, o: V3) -> V3 {
        V3 {
            x: _mm256_add_pd(self.x, o.x),
            y: _mm256_add_pd(self.y, o.y),
            z: _mm256_add_pd(self.z, o.z),
        }
    }
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(crate) fn sub(self, o: V3) -> V3 {
        V3 {
            x: _mm256_sub_pd(self.x, o.x),
            y: _mm256_sub_pd(self.y, o.y),
            z: _mm256_sub_pd(self.z, o.z),
        }
    }
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(crate) fn scale(self, s: F) -> V3 {
        V3 {
            x: _mm256_mul_pd(self.x, s),
            y: _mm256_mul_pd(self.y, s),
            z: _mm256_mul_pd(self.z, s),
        }
    }
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(crate) fn neg(self) -> V3 {
        V3 {
            x: neg(self.x),
            y: neg(self.y),
            z: neg(self.z),
        }
    }
    /// [`crate::math::dot3`] per lane: (x x' + y y') + z z'.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(crate) fn dot(self, o: V3) -> F {
        _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(self.x, o.x), _mm256_mul_pd(self.y, o.y)),
            _mm256_mul_pd(self.z, o.z),
        )
    }
    /// [`crate::math::cross3`] per lane.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(crate) fn cross(self, o: V3) -> V3 {
        V3 {
            x: _mm256_sub_pd(_mm256_mul_pd(self.y, o.z), _mm256_mul_pd(self.z, o.y)),
            y: _mm256_sub_pd(_mm256_mul_pd(self.z, o.x), _mm256_mul_pd(self.x, o.z)),
            z: _mm256_sub_pd(_mm256_mul_pd(self.x, o.y), _mm256_mul_pd(self.y, o.x)),
        }
    }
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(crate) fn select(m: F, a: V3, b: V3) -> V3 {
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
pub(crate) fn rotate_into_plane(f: V3, n: V3) -> V3 {
    let mag2 = f.dot(f);
    let t = f.sub(n.scale(f.dot(n)));
    let t2 = t.dot(t);
    let scaled = t.scale(_mm256_sqrt_pd(_mm256_div_pd(mag2, t2)));
    let zero = _mm256_setzero_pd();
    let r = V3::select(_mm256_cmp_pd::<_CMP_EQ_OQ>(t2, mag2), t, scaled);
    let r = V3::select(_mm256_cmp_pd::<_CMP_EQ_OQ>(t2, zero), V3::zero(), r);
    V3::select(_mm256_cmp_pd::<_CMP_EQ_OQ>(mag2, zero), f, r)
}

/// [`rotate_into_plane`] for histories that are often zero in every lane (a grid bond's
/// linear part, which has no springs): when every lane's `f` is zero the result is `f` (as the
/// scalar function returns it), without the division and the square root.
#[target_feature(enable = "avx2")]
#[inline]
pub(crate) fn rotate_into_plane_or_zero(f: V3, n: V3) -> V3 {
    let mag2 = f.dot(f);
    if _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_EQ_OQ>(mag2, _mm256_setzero_pd())) == 0b1111 {
        return f;
    }
    rotate_into_plane(f, n)
}
