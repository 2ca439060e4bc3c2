//! The distance queries of a mesh wall: the local minima of the distance from a ball centre
//! (see the module docs of [`crate::mesh`]), over the whole mesh or a rebuild's candidates.

use super::{Local, MeshContact, MeshFeature, MeshScratch, MeshWall, PairReach, TriGeom};
use crate::math::{Vec3, dot3, v3};
use nalgebra::Point3;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Vector as PVec;

impl MeshWall {
    #[inline(always)]
    fn sigma(&self, t: usize, k: usize, c: &Vec3) -> f64 {
        self.geom[t].sigma(k, c)
    }

    #[inline(always)]
    fn alpha(&self, e: usize, end: usize, c: &Vec3) -> f64 {
        let [a, b] = self.edges[e];
        let (xa, xb) = (self.x[a as usize], self.x[b as usize]);
        if end == 0 {
            dot3(&(c - xa), &(xb - xa))
        } else {
            dot3(&(c - xb), &(xa - xb))
        }
    }

    /// The contacts of a ball (world centre `center`, `radius`) with the mesh: every local minimum
    /// of the distance to the surface within `radius + skin` of the centre (see the module docs),
    /// sorted by feature.
    pub fn contacts(&self, center: [f64; 3], radius: f64, skin: f64) -> Vec<MeshContact> {
        let mut out = Vec::new();
        self.contacts_into(center, radius, skin, &mut MeshScratch::default(), &mut out);
        out
    }

    /// [`contacts`](Self::contacts) into `out` (cleared first), reusing `scratch`.
    pub fn contacts_into(
        &self,
        center: [f64; 3],
        radius: f64,
        skin: f64,
        scratch: &mut MeshScratch,
        out: &mut Vec<MeshContact>,
    ) {
        out.clear();
        let range = radius + skin;
        if !(range >= 0.0 && range.is_finite()) {
            return;
        }
        let c = self.to_local(center);
        self.bvh_triangles(&c, range, &mut scratch.tris);
        self.minima_into(c, radius, range, scratch, None, out);
    }

    /// The world point `p` in the mesh's local frame.
    #[inline]
    fn to_local(&self, p: [f64; 3]) -> Vec3 {
        self.pose
            .inverse_transform_point(&Point3::from(v3(p)))
            .coords
    }

    /// The triangles whose bounding boxes meet the cube of half side `range` about the local
    /// point `c` (parry's BVH), ascending and without repeats.
    fn bvh_triangles(&self, c: &Vec3, range: f64, tris: &mut Vec<u32>) {
        let r3 = PVec::new(range, range, range);
        let cp = PVec::new(c.x, c.y, c.z);
        let aabb = Aabb::new(cp - r3, cp + r3);
        tris.clear();
        tris.extend(self.trimesh.bvh().intersect_aabb(&aabb));
        tris.sort_unstable();
        tris.dedup();
    }

    /// The triangles within `range` of the world point `center` (closest-point distance),
    /// ascending: the candidates a ball keeps between two neighbour rebuilds. Cleared first.
    pub fn candidates_into(&self, center: [f64; 3], range: f64, out: &mut Vec<u32>) {
        out.clear();
        if !(range >= 0.0 && range.is_finite()) {
            return;
        }
        let c = self.to_local(center);
        self.bvh_triangles(&c, range, out);
        let r2 = range * range;
        out.retain(|&t| {
            let (p, _) = self.closest_on_triangle(t as usize, &c);
            (c - p).norm_squared() <= r2
        });
    }

    /// Appends the distance from the world point `center` to each of `triangles` to `out`;
    /// returns the point in the mesh's local frame (a [`PairReach`]'s centre).
    pub fn distances_into(
        &self,
        center: [f64; 3],
        triangles: &[u32],
        out: &mut Vec<f64>,
    ) -> [f64; 3] {
        let c = self.to_local(center);
        out.extend(triangles.iter().map(|&t| {
            let (p, _) = self.closest_on_triangle(t as usize, &c);
            (c - p).norm()
        }));
        [c.x, c.y, c.z]
    }

    /// Asks the CPU to start loading what a query reads first of triangle `t` (a hint: no
    /// effect on any result; out of range: nothing).
    #[inline(always)]
    pub(crate) fn prefetch_triangle(&self, t: u32) {
        if let Some(g) = self.geom.get(t as usize) {
            let p = (g as *const TriGeom).cast::<u8>();
            prefetch(p);
            prefetch(p.wrapping_add(64));
        }
    }

    /// [`contacts_into`](Self::contacts_into) over the given triangles only (ascending, no
    /// repeats; e.g. from [`candidates_into`](Self::candidates_into)): the same contacts as the
    /// full query whenever `candidates` holds every triangle within `radius + skin` of the
    /// centre. `reach`: their distances from a reference centre, so that those that cannot be
    /// in reach are skipped unread (`None`: every one is tested; the same result).
    #[allow(clippy::too_many_arguments)]
    pub fn contacts_among(
        &self,
        center: [f64; 3],
        radius: f64,
        skin: f64,
        candidates: &[u32],
        reach: Option<PairReach>,
        scratch: &mut MeshScratch,
        out: &mut Vec<MeshContact>,
    ) {
        out.clear();
        let range = radius + skin;
        if !(range >= 0.0 && range.is_finite()) || candidates.is_empty() {
            return;
        }
        let c = self.to_local(center);
        if let Some(r) = reach
            && r.least > beyond(range, (c - v3(r.centre)).norm(), &c, &r.centre)
        {
            return;
        }
        scratch.tris.clear();
        scratch.tris.extend_from_slice(candidates);
        self.minima_into(c, radius, range, scratch, reach, out);
    }

    /// The local minima of the distance within `range` of the local point `c` over the
    /// triangles in `scratch.tris` (see the module docs), into `out` in the world frame.
    ///
    /// Triangles out of reach (by `reach`, their bounding sphere, their plane or their in-plane
    /// distance beyond the range) are skipped with their edges and vertices: every point of
    /// them is farther than the range. The edges and vertices of the triangles in reach are
    /// tested once each, in id order, with the points from a triangle's record (the mesh's
    /// values), except those of a triangle that holds a face contact (below).
    fn minima_into(
        &self,
        c: Vec3,
        radius: f64,
        range: f64,
        s: &mut MeshScratch,
        reach: Option<PairReach>,
        out: &mut Vec<MeshContact>,
    ) {
        if s.tris.is_empty() {
            return;
        }
        s.found.clear();
        s.edges.clear();
        s.verts.clear();
        s.near.clear();
        // A candidate whose distance from the reach's centre exceeds `far` is out of range.
        let (far, dist) = match reach {
            Some(r) => (
                beyond(range, (c - v3(r.centre)).norm(), &c, &r.centre),
                r.dist,
            ),
            None => (f64::INFINITY, &[][..]),
        };
        for (j, &t) in s.tris.iter().enumerate() {
            if dist.get(j).is_some_and(|&d| d > far) {
                continue;
            }
            let g = &self.geom[t as usize];
            let bound = range + g.br;
            let cb2 = (c - g.bc).norm_squared();
            if cb2 > bound * bound {
                // The triangle's bounding sphere is out of range, so is every point of it.
                continue;
            }
            let n = g.n;
            let h = dot3(&(c - g.v[0]), &n);
            if h.abs() > range {
                // The plane is out of range, so is every point of the triangle.
                continue;
            }
            // In the plane: the centre's projection is `dq` from the sphere's centre (which lies
            // in the plane), so every point of the triangle is at least `dq − br` from it and
            // at least √(h² + (dq − br)²) from the centre (padded for rounding).
            let (dq, br) = ((cb2 - h * h).max(0.0).sqrt(), g.br);
            if dq > br && h * h + (dq - br) * (dq - br) > range * range * (1.0 + 1e-9) + 1e-12 * cb2
            {
                continue;
            }
            s.near.push(t);
            if (0..3).all(|k| g.sigma(k, &c) > 0.0) {
                s.found.push(Local {
                    p: c - n * h,
                    n: if h < 0.0 { -n } else { n },
                    d: h.abs(),
                    tri: t,
                    feature: MeshFeature::Face(t),
                });
                // Its edges and vertices are not minima: an edge's test below needs σ ≤ 0 on
                // each of its triangles (this one's is > 0, the same bits), a vertex's needs
                // α ≤ 0 along each of its edges, and with the projection inside the triangle
                // one of its two edges there has α > 0 (Cauchy–Schwarz). Another triangle in
                // reach may still list them.
                continue;
            }
            for k in 0..3 {
                s.edges.push((g.e[k], t, k as u8));
                s.verts.push((g.tri[k], t, k as u8));
            }
        }
        // Each feature once (the lowest triangle's record: the points are the same values).
        s.edges.sort_unstable();
        s.edges.dedup_by_key(|x| x.0);
        s.verts.sort_unstable();
        s.verts.dedup_by_key(|x| x.0);
        for &(e, t, k) in &s.edges {
            let g = &self.geom[t as usize];
            let [xa, xb] = g.edge_points(k as usize);
            let a0 = dot3(&(c - xa), &(xb - xa));
            if !(a0 > 0.0 && dot3(&(c - xb), &(xa - xb)) > 0.0) {
                continue;
            }
            let de = xb - xa;
            let p = xa + de * (a0 / dot3(&de, &de));
            // The range test first (push_point repeats it): cheaper than the faces' predicates.
            if (c - p).norm() > range {
                continue;
            }
            // On neither triangle's side of the edge (both σ from this record: the same bits).
            if !g.outside_edge(k as usize, &c) {
                continue;
            }
            let owner = self.edge_tris[e as usize][0].0;
            self.push_point(&mut s.found, c, p, range, owner, MeshFeature::Edge(e));
        }
        for &(v, t, k) in &s.verts {
            let xv = self.geom[t as usize].v[k as usize];
            // The range test first (push_point repeats it), then the edges' predicates.
            if (c - xv).norm() > range {
                continue;
            }
            let vu = v as usize;
            let (lo, hi) = (self.vert_edge_start[vu], self.vert_edge_start[vu + 1]);
            let local_min = self.vert_edge[lo as usize..hi as usize].iter().all(|&e| {
                let end = if self.edges[e as usize][0] == v { 0 } else { 1 };
                self.alpha(e as usize, end, &c) <= 0.0
            });
            if local_min {
                let owner = self.vert_owner[vu];
                self.push_point(&mut s.found, c, xv, range, owner, MeshFeature::Vertex(v));
            }
        }
        if s.near.is_empty() {
            // No triangle in reach: nothing within the range.
            return;
        }
        if s.found.is_empty() {
            // Safety net: rounding left the global minimum unclaimed (only triangles in reach
            // can hold a point within the range).
            let mut best: Option<Local> = None;
            for &t in &s.near {
                let (p, f) = self.closest_on_triangle(t as usize, &c);
                let d = (c - p).norm();
                if d <= range && best.is_none_or(|b| d < b.d) {
                    let mut tmp = Vec::new();
                    let owner = match f {
                        MeshFeature::Face(t) => t,
                        MeshFeature::Edge(e) => self.edge_tris[e as usize][0].0,
                        MeshFeature::Vertex(v) => self.vert_owner[v as usize],
                    };
                    self.push_point(&mut tmp, c, p, range, owner, f);
                    best = tmp.first().copied();
                }
            }
            s.found.extend(best);
        }
        // Merge minima whose points coincide (the deeper, then the lower key, is kept).
        s.found
            .sort_by(|a, b| a.d.total_cmp(&b.d).then(a.feature.cmp(&b.feature)));
        let tol = 1e-9 * range;
        let (kept, smooth) = (&mut s.kept, &mut s.smooth);
        kept.clear();
        smooth.clear();
        for l in &s.found {
            if kept.iter().any(|k| (k.p - l.p).norm() <= tol) {
                continue;
            }
            if let MeshFeature::Face(t) = l.feature
                && self.smooth_cos <= 1.0
            {
                let crease = smooth
                    .iter()
                    .any(|&(u, n)| dot3(&n, &l.n) >= self.smooth_cos && self.share_vertex(u, t));
                smooth.push((t, l.n));
                if crease {
                    continue;
                }
            }
            kept.push(*l);
        }
        kept.sort_by_key(|a| a.feature);
        for l in kept.iter() {
            let p = self.pose * Point3::from(l.p);
            let n = self.pose.rotation * l.n;
            out.push(MeshContact {
                point: [p.x, p.y, p.z],
                normal: [n.x, n.y, n.z],
                distance: l.d,
                overlap: radius - l.d,
                triangle: l.tri,
                feature: l.feature,
            });
        }
    }

    /// True when triangles `a` and `b` share a vertex (an edge or a corner: on a triangulated
    /// curved surface the two faces a ball meets across a crease may touch only at a corner).
    fn share_vertex(&self, a: u32, b: u32) -> bool {
        let vb = &self.tris[b as usize];
        self.tris[a as usize].iter().any(|v| vb.contains(v))
    }

    fn push_point(
        &self,
        found: &mut Vec<Local>,
        c: Vec3,
        p: Vec3,
        range: f64,
        owner: u32,
        feature: MeshFeature,
    ) {
        let dv = c - p;
        let d = dv.norm();
        if d > range {
            return;
        }
        let n = if d > 0.0 {
            dv / d
        } else {
            self.geom[owner as usize].n
        };
        found.push(Local {
            p,
            n,
            d,
            tri: owner,
            feature,
        });
    }

    /// Closest point of triangle `t` to `c` and its feature (face interior when the projection is
    /// inside; else the nearest of the three edges, clamped to a vertex at its ends).
    fn closest_on_triangle(&self, t: usize, c: &Vec3) -> (Vec3, MeshFeature) {
        if (0..3).all(|k| self.sigma(t, k, c) > 0.0) {
            let g = &self.geom[t];
            let (n, h) = (g.n, dot3(&(c - g.v[0]), &g.n));
            return (c - n * h, MeshFeature::Face(t as u32));
        }
        let mut best = (Vec3::zeros(), MeshFeature::Face(t as u32), f64::INFINITY);
        for k in 0..3 {
            let e = self.tri_edges[t][k];
            let [a, b] = self.edges[e as usize];
            let (xa, xb) = (self.x[a as usize], self.x[b as usize]);
            let de = xb - xa;
            let s = dot3(&(c - xa), &de) / dot3(&de, &de);
            let (p, f) = if s <= 0.0 {
                (xa, MeshFeature::Vertex(a))
            } else if s >= 1.0 {
                (xb, MeshFeature::Vertex(b))
            } else {
                (xa + de * s, MeshFeature::Edge(e))
            };
            let d = (c - p).norm_squared();
            if d < best.2 {
                best = (p, f, d);
            }
        }
        (best.0, best.1)
    }
}

/// The distance from a reference centre `r` beyond which a point is farther than `range` from
/// `c`, `moved` = |c − r| away (the triangle inequality), padded for the rounding of the
/// distances (1e-9 relative, 1e-12 of the coordinates' size).
#[inline]
fn beyond(range: f64, moved: f64, c: &Vec3, r: &[f64; 3]) -> f64 {
    let size = c.amax().max(r.iter().fold(0.0, |a: f64, x| a.max(x.abs())));
    (range + moved) * (1.0 + 1e-9) + 1e-12 * size
}

/// A hint to load the cache line holding `p` (no effect on results; a no-op off x86-64).
#[inline(always)]
pub(crate) fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        // SAFETY: SSE is part of every x86-64 target; a prefetch does not dereference its
        // pointer (any address is allowed, an invalid one is ignored).
        #[allow(unsafe_code)]
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>(p.cast());
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}
