//! Tests of the mesh walls at the geometry level (issue 11, "What it must show"): mesh box vs
//! analytic planes to 1e-12 relative; one contact and no jump above 1e-9 relative across edges and
//! vertices of a tessellated plane and of a tessellated convex cylinder; one contact per face in a
//! concave corner; a property test against a brute-force closest-point search; bad files.

use super::*;
use crate::wall::Wall;
use nalgebra::Vector3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Triangle;
use proptest::prelude::*;

fn box_mesh(lo: [f64; 3], hi: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut v = Vec::new();
    for i in 0..8 {
        v.push([
            if i & 1 == 0 { lo[0] } else { hi[0] },
            if i & 2 == 0 { lo[1] } else { hi[1] },
            if i & 4 == 0 { lo[2] } else { hi[2] },
        ]);
    }
    // Outward normals (right hand), two triangles per face.
    let quads = [
        [0, 2, 6, 4], // x lo
        [1, 5, 7, 3], // x hi
        [0, 4, 5, 1], // y lo
        [2, 3, 7, 6], // y hi
        [0, 1, 3, 2], // z lo
        [4, 6, 7, 5], // z hi
    ];
    let mut t = Vec::new();
    for q in quads {
        t.push([q[0], q[1], q[2]]);
        t.push([q[0], q[2], q[3]]);
    }
    (v, t)
}

/// An n × n grid of squares on [0, size]² at z = 0, each split along alternating diagonals (so
/// vertices have 4 or 8 triangles around them).
fn grid_plane(n: usize, size: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let h = size / n as f64;
    let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut v = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            v.push([i as f64 * h, j as f64 * h, 0.0]);
        }
    }
    let mut t = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if (i + j) % 2 == 0 {
                t.push([a, b, c]);
                t.push([a, c, d]);
            } else {
                t.push([a, b, d]);
                t.push([b, c, d]);
            }
        }
    }
    (v, t)
}

/// The side of a prism approximating a cylinder (axis z, circumradius `radius`), `nseg` facets
/// around and `nz` rings of quads, each quad split in two.
fn prism(nseg: usize, nz: usize, radius: f64, height: f64) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut v = Vec::new();
    for j in 0..=nz {
        for i in 0..nseg {
            let th = 2.0 * std::f64::consts::PI * i as f64 / nseg as f64;
            v.push([
                radius * th.cos(),
                radius * th.sin(),
                height * j as f64 / nz as f64,
            ]);
        }
    }
    let id = |i: usize, j: usize| (j * nseg + i % nseg) as u32;
    let mut t = Vec::new();
    for j in 0..nz {
        for i in 0..nseg {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (v, t)
}

/// The corners of `prism`'s cross-section, and the exact 2-D distance from `x` to that polygon's
/// boundary (inside or outside).
fn prism_corners(nseg: usize, radius: f64) -> Vec<[f64; 2]> {
    (0..nseg)
        .map(|i| {
            let th = 2.0 * std::f64::consts::PI * i as f64 / nseg as f64;
            [radius * th.cos(), radius * th.sin()]
        })
        .collect()
}

fn polygon_distance(corners: &[[f64; 2]], x: &[f64; 3]) -> f64 {
    let n = corners.len();
    let mut best = f64::INFINITY;
    for i in 0..n {
        let (a, b) = (corners[i], corners[(i + 1) % n]);
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let s = (((x[0] - a[0]) * ex + (x[1] - a[1]) * ey) / (ex * ex + ey * ey)).clamp(0.0, 1.0);
        let (px, py) = (a[0] + s * ex, a[1] + s * ey);
        best = best.min(((x[0] - px).powi(2) + (x[1] - py).powi(2)).sqrt());
    }
    best
}

fn mesh(v: &[[f64; 3]], t: &[[u32; 3]]) -> MeshWall {
    MeshWall::from_arrays("mesh", v, t, WeldTolerance::default()).unwrap()
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// A test pose: a rotation about a skew axis and a translation.
fn skew_pose() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.3, -0.2, 0.7),
        UnitQuaternion::from_scaled_axis(Vector3::new(0.3, -0.5, 0.8)),
    )
}

/// Issue 11: "a packing in a box of six mesh planes and in a box of six plane walls gives the same
/// contact forces to 1e-12 relative". At the geometry level: the same contacts (count, point,
/// normal, overlap) to 1e-12 relative, for centres near the faces, edges and corners from inside,
/// with the identity pose and a skew pose.
#[test]
fn mesh_box_matches_analytic_planes() {
    let (lo, hi) = ([0.0, 0.0, 0.0], [0.1, 0.08, 0.12]);
    let (v, t) = box_mesh(lo, hi);
    let r = 5e-3;
    let skin = 1e-3;
    let mut rng = crate::rng::Rng::new(11);
    for pose in [Isometry3::identity(), skew_pose()] {
        let mut m = mesh(&v, &t);
        m.set_pose(pose);
        let planes: Vec<Wall> = crate::wall::cuboid_vessel(lo, hi, 0)
            .unwrap()
            .into_iter()
            .map(|mut w| {
                if let crate::wall::WallShape::Plane { point, normal } = &mut w.shape {
                    let p = pose * Point3::from(v3(*point));
                    let n = pose.rotation * v3(*normal);
                    *point = [p.x, p.y, p.z];
                    *normal = [n.x, n.y, n.z];
                }
                w
            })
            .collect();
        let (mut worst, mut n_contacts, mut n_multi) = (0.0f64, 0, 0);
        for i in 0..4000 {
            // Each coordinate near a face (from inside) with probability 1/2: faces, edges, corners.
            let mut x = [0.0; 3];
            for k in 0..3 {
                let u = rng.next_f64();
                let span = hi[k] - lo[k];
                x[k] = if rng.next_f64() < 0.5 {
                    let d = r * (0.9 + 0.3 * u); // overlap up to 10 % of r, or a gap within the skin
                    if i % 2 == 0 { lo[k] + d } else { hi[k] - d }
                } else {
                    lo[k] + span * (0.1 + 0.8 * u)
                };
            }
            let xw = pose * Point3::from(v3(x));
            let got = m.contacts([xw.x, xw.y, xw.z], r, skin);
            let mut want = Vec::new();
            for w in &planes {
                let g = w.contact_geom(&xw.coords, r).unwrap();
                if g.gap <= skin {
                    want.push(g);
                }
            }
            assert_eq!(got.len(), want.len(), "centre {x:?}: {got:?}");
            n_contacts += got.len();
            n_multi += usize::from(got.len() > 1);
            for g in &want {
                let n = -g.n;
                let c = got
                    .iter()
                    .find(|c| (v3(c.normal) - n).norm() < 1e-6)
                    .expect("a mesh contact for each plane");
                let dist = g.gap + r;
                let p = xw.coords - n * dist;
                worst = worst
                    .max((v3(c.normal) - n).norm())
                    .max((c.overlap + g.gap).abs() / r)
                    .max((v3(c.point) - p).norm() / 0.1);
            }
        }
        println!(
            "box vs planes: worst relative difference {worst:e} over {n_contacts} contacts, {n_multi} centres with 2-3"
        );
        assert!(worst <= 1e-12, "worst relative difference {worst:e}");
        assert!(n_contacts > 3000 && n_multi > 500, "{n_contacts} {n_multi}");
    }
}

/// Issue 11 (at a box's corner from inside): one contact per face, each with the plane's overlap.
#[test]
fn mesh_box_concave_corner_one_contact_per_face() {
    let (v, t) = box_mesh([0.0; 3], [1.0; 3]);
    let m = mesh(&v, &t);
    let r = 0.1;
    let c = m.contacts([0.099, 0.0995, 0.098], r, 0.0);
    assert_eq!(c.len(), 3, "{c:?}");
    let mut ov: Vec<f64> = c.iter().map(|c| c.overlap).collect();
    ov.sort_by(f64::total_cmp);
    for (o, want) in ov.iter().zip([0.0005, 0.001, 0.002]) {
        assert!((o - want).abs() <= 1e-12 * r, "{o} vs {want}");
    }
    assert!(c.iter().all(|c| matches!(c.feature, MeshFeature::Face(_))));
    // Near an edge of the box: two.
    assert_eq!(m.contacts([0.5, 0.095, 0.098], r, 0.0).len(), 2);
}

/// Walks `path(s)`, s in [0, 1], in `steps` steps; asserts one contact at every step; at every
/// change of feature between two steps, bisects to an interval of 1e-14 and measures the jump of
/// overlap (relative) and normal across it. Returns (changes, max overlap jump, max normal jump,
/// vertex contacts seen).
fn walk(
    m: &MeshWall,
    path: &dyn Fn(f64) -> [f64; 3],
    r: f64,
    steps: usize,
    check: &dyn Fn(&[f64; 3], &MeshContact),
) -> (usize, f64, f64, usize) {
    let one = |s: f64| {
        let c = m.contacts(path(s), r, 0.0);
        assert_eq!(c.len(), 1, "s = {s}: {c:?}");
        check(&path(s), &c[0]);
        c[0]
    };
    let (mut changes, mut jo, mut jn, mut nvert) = (0, 0.0f64, 0.0f64, 0);
    let mut prev = one(0.0);
    for i in 1..=steps {
        let s = i as f64 / steps as f64;
        let cur = one(s);
        nvert += usize::from(matches!(cur.feature, MeshFeature::Vertex(_)));
        if cur.feature != prev.feature {
            changes += 1;
            let (mut a, mut b) = ((i - 1) as f64 / steps as f64, s);
            let (mut ca, mut cb) = (prev, cur);
            while b - a > 1e-14 {
                let mid = 0.5 * (a + b);
                let cm = one(mid);
                if cm.feature == ca.feature {
                    (a, ca) = (mid, cm);
                } else {
                    (b, cb) = (mid, cm);
                }
            }
            jo = jo.max((cb.overlap - ca.overlap).abs() / ca.overlap.abs());
            jn = jn.max(norm(sub(cb.normal, ca.normal)));
        }
        prev = cur;
    }
    (changes, jo, jn, nvert)
}

/// Issue 11: "a ball rolling and sliding over a tessellated surface and across edges and vertices
/// sees a continuous normal force (no jump above 1e-9 relative at an edge crossing)". A plane of
/// 2 × 20² triangles (tilted and moved by a skew pose), walked along an edge line, along a line
/// through vertices, and obliquely, descending so the overlap changes: exactly one contact at
/// every step, equal to the analytic plane's to 1e-12, and no jump above 1e-9 at any crossing.
#[test]
fn flat_tessellated_plane_one_contact_no_jump() {
    let (v, t) = grid_plane(20, 1.0);
    let mut m = mesh(&v, &t);
    let pose = skew_pose();
    m.set_pose(pose);
    let r = 0.08;
    let to_world = move |p: [f64; 3]| {
        let q = pose * Point3::from(v3(p));
        [q.x, q.y, q.z]
    };
    let n_plane = pose.rotation * Vec3::z();
    let o_plane = pose * Point3::origin();
    let check = |x: &[f64; 3], c: &MeshContact| {
        let d = (v3(*x) - o_plane.coords).dot(&n_plane);
        assert!((c.overlap - (r - d)).abs() <= 1e-12 * r, "{c:?} vs d = {d}");
        assert!((v3(c.normal) - n_plane).norm() <= 1e-12);
        assert!((v3(c.point) - (v3(*x) - n_plane * d)).norm() <= 1e-12);
    };
    let paths: [Box<dyn Fn(f64) -> [f64; 3]>; 3] = [
        // Along the grid line y = 0.5 (on edges all the way, through vertices).
        Box::new(move |s| to_world([0.1 + 0.8 * s, 0.5, 0.079 - 0.01 * s])),
        // Along the diagonal x = y: through vertices and along the diagonals of half the squares.
        Box::new(move |s| to_world([0.1 + 0.8 * s, 0.1 + 0.8 * s, 0.078 - 0.01 * s])),
        // Oblique.
        Box::new(move |s| to_world([0.13 + 0.71 * s, 0.27 + 0.43 * s, 0.0795 - 0.003 * s])),
    ];
    let mut total = 0;
    for p in &paths {
        let (changes, jo, jn, nvert) = walk(&m, p.as_ref(), r, 4000, &check);
        println!(
            "plane walk: {changes} feature changes, {nvert} vertex contacts, jumps: overlap {jo:e}, normal {jn:e}"
        );
        assert!(changes >= 10, "{changes}");
        assert!(jo <= 1e-9 && jn <= 1e-9, "jumps {jo:e} {jn:e}");
        total += nvert;
    }
    assert!(total > 0, "the walks pass exactly through vertices");
}

/// Issue 11 (convex surface): a ball rolling around the outside of a tessellated cylinder (24
/// facets, 6 rings) on a helix and on the level of a ring (exactly through its vertices): one
/// contact at every step, its overlap equal to the exact distance to the prism to 1e-12, and no
/// jump of overlap or normal above 1e-9 relative where it crosses convex edges and vertices.
#[test]
fn convex_tessellated_cylinder_one_contact_no_jump() {
    let (nseg, radius, height) = (24, 0.05, 0.12);
    let (v, t) = prism(nseg, 6, radius, height);
    let m = mesh(&v, &t);
    let r = 0.01;
    let corners = prism_corners(nseg, radius);
    // Exact distance to the prism's side (2-D distance to the convex polygon, the point outside).
    let exact = move |x: &[f64; 3]| polygon_distance(&corners, x);
    let check = |x: &[f64; 3], c: &MeshContact| {
        assert!((c.overlap - (r - exact(x))).abs() <= 1e-12 * r, "{c:?}");
        assert!(c.normal[2].abs() <= 1e-12);
    };
    // Overlap from 1e-4 (over the facets' middles) to 5.3e-4 (over the edges) of a 1e-2 radius.
    let rho = radius * (std::f64::consts::PI / nseg as f64).cos() + 0.99 * r;
    let helix = |s: f64| {
        let th = 0.1 + 2.0 * std::f64::consts::PI * s;
        [rho * th.cos(), rho * th.sin(), 0.01 + 0.1 * s]
    };
    let ring = |s: f64| {
        let th = 0.05 + 2.0 * std::f64::consts::PI * s;
        // Exactly the height of ring 2, computed as `prism` does.
        [rho * th.cos(), rho * th.sin(), height * 2.0 / 6.0]
    };
    let (changes, jo, jn, _) = walk(&m, &helix, r, 6000, &check);
    println!("cylinder helix: {changes} feature changes, jumps: overlap {jo:e}, normal {jn:e}");
    assert!(changes >= 2 * nseg, "{changes}");
    assert!(jo <= 1e-9 && jn <= 1e-9, "helix jumps {jo:e} {jn:e}");
    let (changes, jo, jn, nvert) = walk(&m, &ring, r, 6000, &check);
    println!(
        "cylinder ring: {changes} feature changes, {nvert} vertex contacts, jumps: overlap {jo:e}, normal {jn:e}"
    );
    assert!(changes >= 2 * nseg && nvert > 0, "{changes} {nvert}");
    assert!(jo <= 1e-9 && jn <= 1e-9, "ring jumps {jo:e} {jn:e}");
}

/// Issue 11's concave limit, fixed by the smooth-crease angle: a ball rolling around the inside of
/// a tessellated cylinder (24 facets, a 15° bend at each edge) sees one contact at every step, the
/// deepest facet's (overlap = r − the exact distance to the prism, to 1e-12), and no overlap jump
/// above 1e-9 relative where the contact passes from one facet to the next (the normal turns by
/// the bend there). With the merging off, the thin wedge at each edge gives two contacts, each
/// with nearly the whole overlap: the ≈ 2× force the merging removes.
#[test]
fn concave_tessellated_cylinder_one_contact_no_jump() {
    let (nseg, radius, height) = (24, 0.05, 0.12);
    let (v, t) = prism(nseg, 6, radius, height);
    let mut m = mesh(&v, &t);
    let r = 0.01;
    let corners = prism_corners(nseg, radius);
    let exact = |x: &[f64; 3]| polygon_distance(&corners, x);
    let check = |x: &[f64; 3], c: &MeshContact| {
        assert!((c.overlap - (r - exact(x))).abs() <= 1e-12 * r, "{c:?}");
        assert!(c.normal[2].abs() <= 1e-12);
    };
    // Inside, 0.99 r from the facets' planes where it faces an edge (overlap 1e-4 there), closer
    // to the facets' middles (inside a polygon the distance to a facet's plane grows towards its
    // edges).
    let half = std::f64::consts::PI / nseg as f64;
    let rho = (radius * half.cos() - 0.99 * r) / half.cos();
    let helix = |s: f64| {
        let th = 0.1 + 2.0 * std::f64::consts::PI * s;
        [rho * th.cos(), rho * th.sin(), 0.01 + 0.1 * s]
    };
    let bend = 2.0 * half.sin(); // |Δn| across a 15° bend
    let (changes, jo, jn, _) = walk(&m, &helix, r, 6000, &check);
    println!("concave helix: {changes} feature changes, jumps: overlap {jo:e}, normal {jn:e}");
    assert!(changes >= nseg, "{changes}");
    assert!(jo <= 1e-9, "overlap jump {jo:e}");
    assert!(
        jn <= bend * (1.0 + 1e-9),
        "normal jump {jn:e} beyond the bend {bend:e}"
    );
    // The wedge at the edge through θ = 0 (vertex 0 of each ring): both facets are minima there.
    let at_edge = [rho, 1e-5, 0.05];
    let one = m.contacts(at_edge, r, 0.0);
    assert_eq!(one.len(), 1, "{one:?}");
    m.set_smooth_angle(0.0).unwrap();
    let two = m.contacts(at_edge, r, 0.0);
    assert_eq!(two.len(), 2, "{two:?}");
    assert!(
        two.iter().all(|c| c.overlap > 0.9 * one[0].overlap),
        "{two:?}"
    );
    assert!(m.set_smooth_angle(90.0).is_err() && m.set_smooth_angle(f64::NAN).is_err());
}

/// The contact history follows the one contact across features: each step's contact takes over
/// the previous step's (same feature, or a feature sharing a vertex).
#[test]
fn history_follows_contact_across_edges() {
    let (v, t) = grid_plane(10, 1.0);
    let m = mesh(&v, &t);
    let r = 0.05;
    let mut prev = m.contacts([0.05, 0.05, 0.049], r, 0.0);
    let mut moves = 0;
    for i in 1..=2000 {
        let s = i as f64 / 2000.0;
        let cur = m.contacts([0.05 + 0.9 * s, 0.05 + 0.5 * s, 0.049], r, 0.0);
        let map = m.carry_history(&prev, &cur, 0.0);
        assert_eq!(map, vec![Some(0)], "step {i}");
        if cur[0].feature != prev[0].feature {
            moves += 1;
            let (a, na) = m.feature_vertices(cur[0].feature);
            let (b, nb) = m.feature_vertices(prev[0].feature);
            assert!(a[..na].iter().any(|x| b[..nb].contains(x)));
        }
        prev = cur;
    }
    assert!(moves > 10, "{moves}");
    // A contact far from any previous one with no reach is new.
    let far = m.contacts([0.9, 0.9, 0.049], r, 0.0);
    let near = m.contacts([0.1, 0.1, 0.049], r, 0.0);
    assert_eq!(m.carry_history(&near, &far, 0.0), vec![None]);
    assert_eq!(m.carry_history(&near, &far, 2.0), vec![Some(0)]);
}

/// Brute force over all triangles with parry's own point projection.
fn brute(m: &MeshWall, c: [f64; 3]) -> (f64, Vec<f64>) {
    let cl = m.pose().inverse_transform_point(&Point3::from(v3(c)));
    let q = PVec::new(cl.x, cl.y, cl.z);
    let per: Vec<f64> = m
        .triangles()
        .iter()
        .map(|t| {
            let p = t.map(|i| {
                let x = m.local_vertex(i);
                PVec::new(x[0], x[1], x[2])
            });
            let proj = Triangle::new(p[0], p[1], p[2]).project_local_point(q, false);
            (proj.point - q).length()
        })
        .collect();
    (per.iter().copied().fold(f64::INFINITY, f64::min), per)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]
    /// Random bumpy height fields (convex and concave edges), random poses and balls, against a
    /// brute-force closest-point search: the deepest contact is the global minimum (to 1e-12),
    /// every contact lies on the surface, is a local minimum over the triangles around it, and no
    /// two coincide; no contact when the surface is out of range.
    #[test]
    fn contacts_match_brute_force(
        seed in 0u64..1_000_000,
        cx in 0.05f64..0.95, cy in 0.05f64..0.95, cz in -0.3f64..0.3,
        r in 0.02f64..0.3, skin in 0.0f64..0.05, rot in -3.0f64..3.0,
        dx in -1.0f64..1.0, dy in -1.0f64..1.0, dz in -1.0f64..1.0,
    ) {
        let n = 6;
        let (mut v, t) = grid_plane(n, 1.0);
        let mut rng = crate::rng::Rng::new(seed);
        for p in v.iter_mut() {
            p[2] = 0.15 * (rng.next_f64() - 0.5);
        }
        let mut m = mesh(&v, &t);
        m.set_pose(Isometry3::from_parts(
            Translation3::new(0.2, 0.1, -0.3),
            UnitQuaternion::from_scaled_axis(Vector3::new(0.2 * rot, rot, -0.5)),
        ));
        let cw = m.pose() * Point3::new(cx, cy, cz);
        let c = [cw.x, cw.y, cw.z];
        let got = m.contacts(c, r, skin);
        // The per-cycle query, over a rebuild's candidates (found with a larger range) and their
        // edges and vertices, gives the same contacts.
        let mut cands = Vec::new();
        m.candidates_into(c, r + 2.0 * skin + 0.01, &mut cands);
        let mut among = Vec::new();
        let mut scratch = MeshScratch::default();
        m.contacts_among(c, r, skin, &cands, None, &mut scratch, &mut among);
        prop_assert_eq!(&among, &got);
        // The same with the candidates' distances from a reference centre up to 0.02 away
        // (the rebuild's), which let the query skip those that cannot be in reach.
        let away = [dx, dy, dz].map(|x| 0.02 * x / 3f64.sqrt());
        let cref = [c[0] + away[0], c[1] + away[1], c[2] + away[2]];
        let mut cands = Vec::new();
        m.candidates_into(cref, r + skin + 0.021, &mut cands);
        let mut dist = Vec::new();
        let centre = m.distances_into(cref, &cands, &mut dist);
        let least = dist.iter().copied().fold(f64::INFINITY, f64::min);
        let reach = Some(PairReach { centre, least, dist: &dist });
        m.contacts_among(c, r, skin, &cands, reach, &mut scratch, &mut among);
        prop_assert_eq!(&among, &got);
        let (dmin, per) = brute(&m, c);
        if dmin > r + skin {
            prop_assert!(got.is_empty());
            return Ok(());
        }
        prop_assert!(!got.is_empty());
        let dbest = got.iter().map(|c| c.distance).fold(f64::INFINITY, f64::min);
        prop_assert!((dbest - dmin).abs() <= 1e-12, "{} vs {}", dbest, dmin);
        for (i, k) in got.iter().enumerate() {
            prop_assert!(k.distance <= r + skin);
            prop_assert!((k.overlap - (r - k.distance)).abs() <= 1e-15);
            prop_assert!((norm(k.normal) - 1.0).abs() <= 1e-12);
            let d = norm(sub(c, k.point));
            prop_assert!((d - k.distance).abs() <= 1e-12);
            if d > 1e-9 {
                let dir = sub(c, k.point).map(|x| x / d);
                prop_assert!(norm(sub(dir, k.normal)) <= 1e-9);
            }
            // On the surface.
            let (on, per_p) = brute(&m, k.point);
            prop_assert!(on <= 1e-12);
            // A local minimum: no triangle touching the point is closer to the centre.
            for (tt, &dp) in per_p.iter().enumerate() {
                if dp <= 1e-10 {
                    prop_assert!(per[tt] >= k.distance - 1e-12, "triangle {} closer", tt);
                }
            }
            for k2 in &got[i + 1..] {
                prop_assert!(norm(sub(k.point, k2.point)) > 1e-9);
            }
        }
    }
}

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("pavegrid-mesh-{}-{name}", std::process::id()))
}

fn stl_binary(v: &[[f64; 3]], t: &[[u32; 3]]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend((t.len() as u32).to_le_bytes());
    for tri in t {
        b.extend([0u8; 12]);
        for &i in tri {
            for x in v[i as usize] {
                b.extend((x as f32).to_le_bytes());
            }
        }
        b.extend([0u8; 2]);
    }
    b
}

fn stl_ascii(v: &[[f64; 3]], t: &[[u32; 3]]) -> String {
    let mut s = String::from("solid box\n");
    for tri in t {
        s += "  facet normal 0 0 0\n    outer loop\n";
        for &i in tri {
            let p = v[i as usize];
            s += &format!("      vertex {} {} {}\n", p[0], p[1], p[2]);
        }
        s += "    endloop\n  endfacet\n";
    }
    s + "endsolid box\n"
}

/// The same box as binary STL, ASCII STL and OBJ (quads, `v/t/n` and negative indices): welded
/// to 8 vertices and 18 edges, and the same contacts as from the arrays.
#[test]
fn reads_stl_binary_ascii_and_obj() {
    let (v, t) = box_mesh([0.0; 3], [1.0, 0.5, 0.25]);
    let reference = mesh(&v, &t);
    let bin = tmp("box.stl");
    std::fs::write(&bin, stl_binary(&v, &t)).unwrap();
    let asc = tmp("box_ascii.STL");
    std::fs::write(&asc, stl_ascii(&v, &t)).unwrap();
    let obj = tmp("box.obj");
    let mut o = String::from("# a box\no box\n");
    for p in &v {
        o += &format!("v {} {} {}\nvt 0 0\n", p[0], p[1], p[2]);
    }
    o += "vn 0 0 1\n";
    let quads = [
        [0, 2, 6, 4],
        [1, 5, 7, 3],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 1, 3, 2],
        [4, 6, 7, 5],
    ];
    for (k, q) in quads.iter().enumerate() {
        if k % 2 == 0 {
            o += &format!(
                "f {}/1/1 {}/1/1 {}//1 {}\n",
                q[0] + 1,
                q[1] + 1,
                q[2] + 1,
                q[3] + 1
            );
        } else {
            let neg = |i: u32| i as i64 - 8;
            o += &format!(
                "f {} {} {} {}\n",
                neg(q[0]),
                neg(q[1]),
                neg(q[2]),
                neg(q[3])
            );
        }
    }
    std::fs::write(&obj, o).unwrap();
    for path in [&bin, &asc, &obj] {
        let m = MeshWall::read(path, WeldTolerance::default()).unwrap();
        assert_eq!(
            (m.num_vertices(), m.num_triangles(), m.num_edges()),
            (8, 12, 18),
            "{path:?}"
        );
        for x in [[0.05, 0.2, 0.1], [0.5, 0.45, 0.24], [0.97, 0.04, 0.03]] {
            let a = m.contacts(x, 0.06, 0.0);
            let b = reference.contacts(x, 0.06, 0.0);
            assert_eq!(a.len(), b.len());
            for (a, b) in a.iter().zip(&b) {
                assert!(
                    (a.overlap - b.overlap).abs() < 1e-12 && norm(sub(a.normal, b.normal)) < 1e-12
                );
            }
        }
        std::fs::remove_file(path).unwrap();
    }
}

fn read_err(name: &str, bytes: &[u8]) -> String {
    let p = tmp(name);
    std::fs::write(&p, bytes).unwrap();
    let e = MeshWall::read(&p, WeldTolerance::default())
        .unwrap_err()
        .to_string();
    std::fs::remove_file(&p).unwrap();
    assert!(e.contains(&p.display().to_string()), "names the file: {e}");
    e
}

/// Issue 11, bad input: an STL that cannot be parsed (file and line/offset named), degenerate
/// triangles, NaN, a non-manifold or empty mesh — each a clear error.
#[test]
fn bad_mesh_files_give_clear_errors() {
    let (v, t) = box_mesh([0.0; 3], [1.0; 3]);
    let mut b = stl_binary(&v, &t);
    b.truncate(b.len() - 30);
    let e = read_err("trunc.stl", &b);
    assert!(
        e.contains("declares 12 facets") && e.contains("truncated in facet 11"),
        "{e}"
    );
    let e = read_err("short.stl", b"abc");
    assert!(e.contains("too short"), "{e}");
    let mut bad = stl_binary(&v, &t);
    bad[84 + 50 * 3 + 12..84 + 50 * 3 + 16].copy_from_slice(&f32::NAN.to_le_bytes());
    let e = read_err("nan.stl", &bad);
    assert!(
        e.contains("facet 3 (byte offset 234)") && e.contains("finite"),
        "{e}"
    );

    let asc = stl_ascii(&v, &t);
    let e = read_err(
        "nan_ascii.stl",
        asc.replacen("vertex 1 0 0", "vertex 1 NaN 0", 1).as_bytes(),
    );
    assert!(
        e.contains("line ") && e.contains("must be a finite number"),
        "{e}"
    );
    let e = read_err(
        "noloop.stl",
        asc.replacen("endloop", "endlop", 1).as_bytes(),
    );
    assert!(
        e.contains("line 7: `endloop` expected, found `endlop`"),
        "{e}"
    );
    let e = read_err("cut.stl", &asc.as_bytes()[..asc.len() / 2]);
    assert!(e.contains("ends inside a solid"), "{e}");
    let degenerate = "solid d\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 2 0 0\nendloop\nendfacet\nendsolid\n";
    let e = read_err("degenerate.stl", degenerate.as_bytes());
    assert!(e.contains("line 2: degenerate triangle"), "{e}");

    let e = read_err("empty.obj", b"# nothing\nv 0 0 0\n");
    assert!(e.contains("no triangles"), "{e}");
    let e = read_err("index.obj", b"v 0 0 0\nv 1 0 0\nf 1 2 9\n");
    assert!(e.contains("line 3: vertex index 9"), "{e}");
    let e = read_err(
        "fin.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n",
    );
    assert!(
        e.contains("non-manifold") && e.contains("shared by 3 triangles"),
        "{e}"
    );
    let e = read_err("dup.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 3 2 1\n");
    assert!(
        e.contains("line 5: this triangle repeats the one at line 4"),
        "{e}"
    );
    let e = read_err("mesh.ply", b"ply\n");
    assert!(e.contains("expected .stl or .obj"), "{e}");

    // From arrays: the field is named.
    let e = MeshWall::from_arrays("plate", &v, &[[0, 1, 1]], WeldTolerance::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("plate.triangles[0]") && e.contains("degenerate"),
        "{e}"
    );
}

/// Welding: STL-style repeated vertices within the tolerance become one; farther ones do not.
#[test]
fn weld_merges_within_tolerance_only() {
    let pts = [
        [0.0, 0.0, 0.0],
        [1e-9, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [-0.0, 0.0, 0.0],
        [2e-6, 0.0, 0.0],
    ];
    let (out, map) = weld(&pts, 1e-8);
    assert_eq!(map, vec![0, 0, 1, 0, 2]);
    assert_eq!(out.len(), 3);
    let (out, map) = weld(&pts, 0.0);
    assert_eq!((out.len(), map), (4, vec![0, 1, 2, 0, 3]));
}

/// Moving the mesh rigidly moves its contacts with it (no BVH rebuild).
#[test]
fn rigid_motion_moves_contacts() {
    let (v, t) = grid_plane(4, 1.0);
    let mut m = mesh(&v, &t);
    let before = m.contacts([0.3, 0.4, 0.05], 0.1, 0.0);
    // Rotate a quarter turn about z through (0.5, 0.5, 0), then lift by 0.01.
    m.move_rigidly(
        [0.0, 0.0, 0.01],
        [0.0, 0.0, std::f64::consts::FRAC_PI_2],
        [0.5, 0.5, 0.0],
    );
    let after = m.contacts([0.6, 0.3, 0.05], 0.1, 0.0);
    assert_eq!((before.len(), after.len()), (1, 1));
    assert!((after[0].overlap - (before[0].overlap + 0.01)).abs() < 1e-12);
    assert!(norm(sub(after[0].point, [0.6, 0.3, 0.01])) < 1e-12);
    let w = m.world_vertex(0);
    assert!(norm(sub(w, [1.0, 0.0, 0.01])) < 1e-12, "{w:?}");
}
