//! Triangle-mesh walls (issue 11): reading meshes, the mesh as a rigid wall shape, the ball–mesh
//! contact query, and mesh walls in a [`Model`](crate::Model) (see "In a model" below for what is
//! wired and what is still to do).
//!
//! # Storage
//! A [`MeshWall`] holds a `parry3d-f64` [`TriMesh`] (vertices, triangles and its BVH) in the
//! mesh's **local frame**, the adjacency the contact query needs (unique edges with their one or two
//! triangles, the edges around each vertex), and a rigid pose (local → world). Moving or rotating
//! the mesh changes only the pose; a query maps the ball centre into the local frame, asks the BVH
//! there and maps the contacts back, so the BVH is never rebuilt or refitted.
//!
//! Surfaces are two-sided (like the rectangle wall of [`wall`](crate::wall)): a ball meets a
//! triangle from either side; the normal always points from the closest point to the ball centre.
//! Meshes must be manifold (an edge has one or two triangles); open meshes (plates, strips) are
//! fine.
//!
//! # The contact query: one contact per ball and surface patch
//! The distance from the ball centre `c` to the surface, as a function of the surface point, has
//! one local minimum per surface patch the ball faces. The query returns exactly the **local
//! minima** within `radius + skin` of `c`. Every point of the surface lies in exactly one
//! *feature*: the interior of a face, the interior of an edge, or a vertex; so the query runs over
//! features (each edge and vertex once, by its global id, never once per triangle) and keeps a
//! feature when its closest point is a local minimum of the distance over all triangles touching
//! it:
//!
//! - **face** `t`: the projection of `c` on the plane of `t` lies inside `t` — for each edge `k`,
//!   σ(t, k) = (c − a_k)·m_k > 0, where m_k is the in-plane normal of edge `k` pointing into `t`;
//! - **edge** `e = (a, b)`: the projection of `c` on the line falls inside the segment —
//!   α_a = (c − a)·(b − a) > 0 and α_b = (c − b)·(a − b) > 0 — and moving from it into any of
//!   its triangles does not bring the surface closer: σ(u, e) ≤ 0 for each triangle `u` on `e`;
//! - **vertex** `v`: moving from it along any of its edges does not bring the surface closer:
//!   α_v ≤ 0 for every edge at `v`.
//!
//! Each predicate on the two sides of a region boundary is the **same floating-point number**
//! (σ decides face against edge, α decides edge against vertex, computed by one function), so a
//! centre exactly above an edge or a vertex is never claimed by nobody, and never by two features
//! of different kinds except where the two closest points coincide. Minima whose points coincide
//! (within 10⁻⁹ of the search range: two coplanar faces both claiming a point of their shared edge
//! by rounding) are merged into one, the deeper (then the lower feature key) kept. If rounding left
//! every feature unclaimed while some triangle is in range, the global minimum (closest point over
//! the candidate triangles) is returned instead (a safety net).
//!
//! What this gives:
//! - **Flat, tessellated plane**: one contact, wherever the ball is; crossing an edge or passing
//!   through a vertex switches the owning feature where the closest point *is* on that edge or
//!   vertex, so point, normal (the plane's) and overlap are the same on both sides.
//! - **Convex edge** (a ridge) and convex vertex: one contact at the edge or vertex while the
//!   centre is in the edge's wedge, normal = (c − p)/|c − p|, which turns continuously from one face
//!   normal to the next; at the wedge's boundary the closest point on the face is on the edge, so the
//!   face contact that takes over has the same point, normal and overlap. The overlap is the distance
//!   to the surface, continuous everywhere. With a force law of the overlap along the normal the
//!   force is therefore continuous across every crossing: no double force, no jump.
//! - **Concave edge or corner** (the inside of a box): each face whose projection contains the
//!   centre gives its own contact, as each plane wall of an analytic box would. *Limit:* at a
//!   concave edge whose two faces are nearly coplanar (the inside of a finely tessellated cylinder),
//!   a centre in the thin wedge (width ≈ radius × bend angle) where both projections fall inside
//!   their faces gets two nearly parallel contacts, each with nearly the whole overlap — a
//!   temporary ≈ 2× force over that wedge. So face contacts on triangles that share a vertex and whose
//!   normals differ by at most the **smooth-crease angle** ([`MeshWall::set_smooth_angle`],
//!   default [`DEFAULT_SMOOTH_ANGLE_DEG`] = 20°) are one contact, the deepest face's (transitively
//!   along a run of such faces, in depth order). Inside the wedge the two faces are equally deep
//!   where the contact passes from one to the other, so the overlap is continuous; the normal
//!   turns by the bend there (at most the smooth angle). Creases sharper than the angle (a box's
//!   corners) keep one contact per face.
//!
//! Each [`MeshContact`] carries the contact point, the unit normal (mesh → ball), the distance,
//! the overlap (`radius − distance`, > 0 in contact; the gap is its negative, as in the house sign
//! convention), the owning triangle and the [`MeshFeature`].
//!
//! # Contact history across features
//! The feature key changes as a contact slides from a face over an edge onto the next face, but
//! within one patch there is only one contact. [`MeshWall::carry_history`] maps this step's contacts
//! of one ball to last step's: the same feature first, else a feature sharing a vertex with it (the
//! contact moved to a neighbouring feature), else the nearest previous contact point within a
//! reach (a ball faster than a triangle per step); each previous contact is inherited at most once,
//! in a fixed order, so the shear history follows the contact across edges deterministically.
//!
//! # In a model
//! [`crate::Model::add_mesh_wall`] adds a mesh wall ([`MeshBody`]: the mesh, its group and its
//! rigid motion, [`crate::Model::set_mesh_motion`]); contacts with it are found, carried and
//! computed by the `contacts` module (its docs say how: candidates per ball at each rebuild,
//! contacts among them each cycle, one output slot per ball–mesh pair), for every contact model
//! of the assignment table; [`crate::Model::mesh_load`] gives the force and moment on it. Done
//! so far: routing by group, rigid motion (velocity, angular velocity about a reference point;
//! the surface velocity at a contact point is v + ω × (p − q)), the rebuild rule counting the
//! mesh's motion, loads and moment, the time-step estimate, strain energy, ball deletion and
//! reordering. Tests: `model_tests.rs` (six mesh squares give a packing the bits of six plane
//! walls; a ball sliding across edges and vertices keeps one steady contact and its shear
//! history; a moving and a spinning plate carry a ball).
//!
//! Also in: checkpoints (restart bitwise), TOML scenarios ([`MeshWallSpec`] as `[[mesh_walls]]`,
//! stage `mesh_motions`, history items `mesh_force` / `mesh_displacement`), VTK
//! ([`crate::Model::meshes_vtp`]) and Python (`Model.add_mesh_wall`, `set_mesh_motion`,
//! `mesh_load`, `mesh_vertices`). `scenarios/plate_load.toml` is a plate-load test with a mesh
//! plate read from an OBJ file.
//!
//! Also: a servo on a mesh's force ([`crate::servo::MeshServo`]), mesh pairs in the contact
//! table. [`crate::Model::measure`] counts ball-ball contacts only (a plane wall's are not
//! counted either).
//!
//! # Speed
//! Each cycle a ball–mesh pair reads, in order, its candidates' distances from the centre it
//! had at the rebuild ([`PairReach`]): a candidate farther than the radius plus the centre's
//! displacement since is skipped unread; the others' data come from one record per triangle
//! (`TriGeom`: bounding sphere, plane, vertices, edge planes of both sides), which also gives
//! the edges and vertices of a triangle in reach; a triangle holding a face contact has no
//! edge or vertex minimum (see `minima_into`). The force pass asks the CPU for the data of the
//! pair four ahead. `peer_runner --mesh-walls 91` (20k balls, 99,372 triangles): 1.25× the
//! plane walls' instructions per cycle, 1.42× their wall time (benches/README.md).

//! # Dependency
//! `parry3d-f64` 0.31.1 (`default-features = false`, features `required-features`, `std`, `alloc`): the
//! f64 build of parry, for the [`TriMesh`] and its BVH (`Bvh::intersect_aabb`). The closest-point
//! and feature tests are done here, so that the feature predicates are the shared numbers described
//! above.

mod carry;
mod contacts;
mod io;
#[cfg(test)]
mod model_tests;
mod query;
mod spec;
#[cfg(test)]
mod tests;

pub(crate) use contacts::{Lists, NewMeshPairs, forces_ball_mesh};
pub use contacts::{MeshAcc, MeshBody, MeshContactArray, MeshContacts, MeshSlot};
pub use io::{SourceLocation, TriangleSoup, WeldTolerance, parse_obj, parse_stl, read_soup, weld};
pub use spec::{MeshMotion, MeshWallSpec};

use crate::error::{Error, Result};
use crate::math::{Vec3, dot3, v3};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::shape::TriMesh;
use std::path::Path;

/// A feature of a mesh: the interior of a face, the interior of an edge, or a vertex.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum MeshFeature {
    /// The interior of triangle `t`.
    Face(u32),
    /// The interior of edge `e` (see [`MeshWall::edge_vertices`]).
    Edge(u32),
    /// Vertex `v`.
    Vertex(u32),
}

/// One ball–mesh contact (a local minimum of the distance to the surface).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshContact {
    /// The closest point on the mesh (world frame, m).
    pub point: [f64; 3],
    /// Unit normal from the mesh towards the ball centre (world frame). The plane walls'
    /// contact geometry uses the opposite direction (ball → wall).
    pub normal: [f64; 3],
    /// Distance from the ball centre to `point` (m).
    pub distance: f64,
    /// `radius − distance` (m): > 0 in contact; the contact gap is `−overlap`.
    pub overlap: f64,
    /// The triangle that owns the contact: the face itself, or the lowest-numbered triangle on the
    /// edge or at the vertex.
    pub triangle: u32,
    /// The feature the closest point lies on: the contact's key.
    pub feature: MeshFeature,
}

/// The distances of a ball's candidate triangles from a reference centre (the mesh's frame):
/// a triangle's distance from the centre `c` is at least its distance from the reference less
/// `|c − centre|`.
#[derive(Debug, Clone, Copy)]
pub struct PairReach<'a> {
    /// The reference centre (the mesh's local frame, m).
    pub centre: [f64; 3],
    /// The least of `dist`.
    pub least: f64,
    /// Per candidate: its distance from the centre (m).
    pub dist: &'a [f64],
}

/// Reusable buffers of a query (avoid allocations in the hot loop).
#[derive(Debug, Default, Clone)]
pub struct MeshScratch {
    tris: Vec<u32>,
    /// The edges and the vertices of the triangles in reach that hold no face contact:
    /// (id, triangle, local index), the triangle's record giving the points.
    edges: Vec<(u32, u32, u8)>,
    verts: Vec<(u32, u32, u8)>,
    found: Vec<Local>,
    /// The triangles in reach.
    near: Vec<u32>,
    /// The minima kept, and the faces absorbed into a kept contact across smooth creases
    /// (triangle, contact normal).
    kept: Vec<Local>,
    smooth: Vec<(u32, Vec3)>,
}

#[derive(Debug, Clone, Copy)]
struct Local {
    p: Vec3,
    n: Vec3,
    d: f64,
    tri: u32,
    feature: MeshFeature,
}

const NONE: u32 = u32::MAX;

/// A rigid triangle-mesh wall shape: the mesh in its local frame, its adjacency and its pose.
#[derive(Clone)]
pub struct MeshWall {
    trimesh: TriMesh,
    x: Vec<Vec3>,
    tris: Vec<[u32; 3]>,
    /// Global edge id of edge k = (tris[t][k], tris[t][(k + 1) % 3]).
    tri_edges: Vec<[u32; 3]>,
    /// Edge end vertices, lower id first.
    edges: Vec<[u32; 2]>,
    /// The one or two (triangle, local edge index) on each edge; the second is `NONE` on a
    /// boundary edge; sorted by triangle id.
    edge_tris: Vec<[(u32, u8); 2]>,
    vert_edge_start: Vec<u32>,
    vert_edge: Vec<u32>,
    /// Lowest-numbered triangle at each vertex (`NONE` for unused vertices).
    vert_owner: Vec<u32>,
    origins: Vec<SourceLocation>,
    pose: Isometry3<f64>,
    /// cos of the smooth-crease angle (see [`MeshWall::set_smooth_angle`]); above 1: off.
    smooth_cos: f64,
    /// What the distance queries read of each triangle, in one record per triangle.
    geom: Vec<TriGeom>,
}

/// What the distance queries read of one triangle, in one record: a query's loop over its
/// triangles reads one record each (and the edges and vertices of a triangle in reach from it),
/// in place of arrays reached through vertex and edge ids, whose dependent loads were most of
/// its time. Every value is a copy of the mesh's arrays, so results are the same bits.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct TriGeom {
    /// Bounding sphere: centre of the vertices, radius to the farthest one padded by 1e-12
    /// relative; a triangle farther than the range from a ball by it is skipped with its edges
    /// and vertices.
    bc: Vec3,
    br: f64,
    /// Unit normal, by the vertex order (right hand).
    n: Vec3,
    /// The vertices' points, in the triangle's order, and their ids.
    v: [Vec3; 3],
    tri: [u32; 3],
    /// Per local edge k (from vertex k to vertex k + 1): its id, the place (0-2) of its lower-id
    /// end (the edge's first vertex), and its in-plane normal pointing into the triangle (length
    /// = edge length).
    e: [u32; 3],
    lo: [u8; 3],
    m: [Vec3; 3],
    /// Per local edge k: whether another triangle shares it, and that triangle's in-plane
    /// normal of it (its σ of the edge is `(c − v[lo[k]])·m_adj[k]`: the same end point).
    adj: [bool; 3],
    m_adj: [Vec3; 3],
}

impl TriGeom {
    /// σ of local edge k at `c`: > 0 on the triangle's side (the module docs).
    #[inline(always)]
    fn sigma(&self, k: usize, c: &Vec3) -> f64 {
        dot3(&(c - self.v[self.lo[k] as usize]), &self.m[k])
    }
    /// Whether `c` is on no triangle's side of local edge k (σ ≤ 0 on each triangle of the
    /// edge): the edge can hold a local minimum.
    #[inline(always)]
    fn outside_edge(&self, k: usize, c: &Vec3) -> bool {
        let d = c - self.v[self.lo[k] as usize];
        dot3(&d, &self.m[k]) <= 0.0 && (!self.adj[k] || dot3(&d, &self.m_adj[k]) <= 0.0)
    }
    /// Local edge k's end points, lower vertex id first (as [`MeshWall::edge_vertices`]).
    #[inline(always)]
    fn edge_points(&self, k: usize) -> [Vec3; 2] {
        let a = self.lo[k] as usize;
        let b = if a == k { (k + 1) % 3 } else { k };
        [self.v[a], self.v[b]]
    }
}

/// The default smooth-crease angle (degrees): face contacts on two triangles that share a vertex
/// and whose contact normals differ by at most this are one contact. 20° covers a cylinder of 18
/// or more facets (not exactly at the threshold: 24 facets bend by 15°); a box's 90° corners keep
/// one contact per face.
pub const DEFAULT_SMOOTH_ANGLE_DEG: f64 = 20.0;

impl std::fmt::Debug for MeshWall {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshWall")
            .field("vertices", &self.x.len())
            .field("triangles", &self.tris.len())
            .field("edges", &self.edges.len())
            .field("pose", &self.pose)
            .finish()
    }
}

/// Names the mesh in build errors: a file (errors name the line or facet) or arrays (errors name
/// the field).
struct Ctx<'a> {
    name: &'a str,
    from_file: bool,
}

impl Ctx<'_> {
    /// An error about one triangle (`tri`, its vertex indices, is the value named for arrays).
    fn err(&self, loc: SourceLocation, tri: [u32; 3], msg: impl std::fmt::Display) -> Error {
        if self.from_file {
            Error::File {
                path: self.name.into(),
                message: format!("{loc}: {msg}"),
            }
        } else {
            Error::invalid(
                format!("{}.{loc}", self.name),
                format!("{tri:?}"),
                msg.to_string(),
            )
        }
    }
    fn whole(&self, msg: impl std::fmt::Display) -> Error {
        if self.from_file {
            Error::File {
                path: self.name.into(),
                message: msg.to_string(),
            }
        } else {
            Error::invalid(self.name.to_string(), "", msg.to_string())
        }
    }
}

fn weld_abs(vertices: &[[f64; 3]], tol: WeldTolerance) -> f64 {
    match tol {
        WeldTolerance::Absolute(a) => a,
        WeldTolerance::Relative(r) => {
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for p in vertices {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            let diag = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
            if diag.is_finite() { r * diag } else { 0.0 }
        }
    }
}

impl MeshWall {
    /// Reads a mesh file (`.stl` binary or ASCII, `.obj`), welds its vertices and builds the wall
    /// (identity pose). Errors name the file and the line or facet.
    pub fn read(path: &Path, weld_tolerance: WeldTolerance) -> Result<Self> {
        let soup = read_soup(path)?;
        Self::from_soup(soup, weld_tolerance, &path.display().to_string(), true)
    }

    /// Builds a wall from vertices and triangles (indices into `vertices`, counter-clockwise seen
    /// from the side the normal points to), welding vertices closer than `weld_tolerance`.
    /// `name` names the mesh in error messages (`name.triangles[i]`).
    pub fn from_arrays(
        name: &str,
        vertices: &[[f64; 3]],
        triangles: &[[u32; 3]],
        weld_tolerance: WeldTolerance,
    ) -> Result<Self> {
        let soup = TriangleSoup {
            vertices: vertices.to_vec(),
            triangles: triangles.to_vec(),
            origins: (0..triangles.len()).map(SourceLocation::Index).collect(),
        };
        Self::from_soup(soup, weld_tolerance, name, false)
    }

    fn from_soup(
        soup: TriangleSoup,
        tol: WeldTolerance,
        name: &str,
        from_file: bool,
    ) -> Result<Self> {
        let ctx = Ctx { name, from_file };
        if soup.triangles.is_empty() {
            return Err(ctx.whole("the mesh has no triangles: at least one is needed"));
        }
        for (i, p) in soup.vertices.iter().enumerate() {
            if p.iter().any(|c| !c.is_finite()) {
                return Err(ctx.whole(format!(
                    "vertex {i} = [{}, {}, {}]: coordinates must be finite",
                    p[0], p[1], p[2]
                )));
            }
        }
        let nv = soup.vertices.len();
        for (t, o) in soup.triangles.iter().zip(&soup.origins) {
            if let Some(&bad) = t.iter().find(|&&i| i as usize >= nv) {
                return Err(ctx.err(
                    *o,
                    *t,
                    format!("vertex index {bad}: must be < the number of vertices ({nv})"),
                ));
            }
        }
        let tol_abs = weld_abs(&soup.vertices, tol);
        if !(tol_abs.is_finite() && tol_abs >= 0.0) {
            return Err(Error::invalid(
                "weld_tolerance",
                format!("{tol:?}"),
                "must be finite and >= 0",
            ));
        }
        let (verts, map) = weld(&soup.vertices, tol_abs);
        let tris: Vec<[u32; 3]> = soup
            .triangles
            .iter()
            .map(|t| t.map(|i| map[i as usize]))
            .collect();
        Self::build(&ctx, verts, tris, soup.origins, tol_abs)
    }

    fn build(
        ctx: &Ctx,
        verts: Vec<[f64; 3]>,
        tris: Vec<[u32; 3]>,
        origins: Vec<SourceLocation>,
        tol_abs: f64,
    ) -> Result<Self> {
        let x: Vec<Vec3> = verts.iter().map(|p| v3(*p)).collect();
        let nt = tris.len();
        let mut normal = Vec::with_capacity(nt);
        for (t, tri) in tris.iter().enumerate() {
            let [i, j, k] = *tri;
            if i == j || j == k || i == k {
                return Err(ctx.err(
                    origins[t],
                    *tri,
                    format!(
                        "degenerate triangle: two of its corners are the same point (after welding vertices closer than {tol_abs:e} m)"
                    ),
                ));
            }
            let (a, b, c) = (x[i as usize], x[j as usize], x[k as usize]);
            let cr = (b - a).cross(&(c - a));
            let longest = (b - a)
                .norm_squared()
                .max((c - a).norm_squared())
                .max((c - b).norm_squared());
            // 2·area / longest² is the height-to-length ratio of the triangle.
            if cr.norm().partial_cmp(&(1e-10 * longest)) != Some(std::cmp::Ordering::Greater) {
                return Err(ctx.err(
                    origins[t],
                    *tri,
                    format!(
                        "degenerate triangle (corners [{}, {}, {}], [{}, {}, {}], [{}, {}, {}]): its height is below 1e-10 of its longest side",
                        a.x, a.y, a.z, b.x, b.y, b.z, c.x, c.y, c.z
                    ),
                ));
            }
            normal.push(cr / cr.norm());
        }
        // Duplicate triangles (same three vertices) would give two contacts at one place.
        let mut sorted: Vec<([u32; 3], u32)> = tris
            .iter()
            .enumerate()
            .map(|(t, tri)| {
                let mut s = *tri;
                s.sort_unstable();
                (s, t as u32)
            })
            .collect();
        sorted.sort_unstable();
        for w in sorted.windows(2) {
            if w[0].0 == w[1].0 {
                return Err(ctx.err(
                    origins[w[1].1 as usize],
                    tris[w[1].1 as usize],
                    format!(
                        "this triangle repeats the one at {} (same three vertices)",
                        origins[w[0].1 as usize]
                    ),
                ));
            }
        }
        // Unique edges, by sorting (deterministic).
        let mut half: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(3 * nt);
        for (t, tri) in tris.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                half.push((a.min(b), a.max(b), t as u32, k as u8));
            }
        }
        half.sort_unstable();
        let mut edges: Vec<[u32; 2]> = Vec::new();
        let mut edge_tris: Vec<[(u32, u8); 2]> = Vec::new();
        let mut tri_edges = vec![[0u32; 3]; nt];
        let mut i = 0;
        while i < half.len() {
            let mut j = i + 1;
            while j < half.len() && half[j].0 == half[i].0 && half[j].1 == half[i].1 {
                j += 1;
            }
            if j - i > 2 {
                let list: Vec<String> = half[i..j]
                    .iter()
                    .map(|h| origins[h.2 as usize].to_string())
                    .collect();
                return Err(ctx.err(
                    origins[half[i].2 as usize],
                    tris[half[i].2 as usize],
                    format!(
                        "non-manifold mesh: the edge between vertices {} and {} is shared by {} triangles ({}); at most 2 are allowed",
                        half[i].0,
                        half[i].1,
                        j - i,
                        list.join(", ")
                    ),
                ));
            }
            let e = edges.len() as u32;
            edges.push([half[i].0, half[i].1]);
            let second = if j - i == 2 {
                (half[i + 1].2, half[i + 1].3)
            } else {
                (NONE, 0)
            };
            edge_tris.push([(half[i].2, half[i].3), second]);
            for h in &half[i..j] {
                tri_edges[h.2 as usize][h.3 as usize] = e;
            }
            i = j;
        }
        // In-plane inward edge normals.
        let mut edge_m = Vec::with_capacity(nt);
        for (t, tri) in tris.iter().enumerate() {
            let mut ms = [Vec3::zeros(); 3];
            for (k, m) in ms.iter_mut().enumerate() {
                let [a, b] = edges[tri_edges[t][k] as usize];
                let w = tri[(k + 2) % 3];
                let (xa, xb, xw) = (x[a as usize], x[b as usize], x[w as usize]);
                let mm = normal[t].cross(&(xb - xa));
                *m = if mm.dot(&(xw - xa)) >= 0.0 { mm } else { -mm };
            }
            edge_m.push(ms);
        }
        // Vertex → edges (CSR) and the lowest triangle at each vertex.
        let nv = x.len();
        let mut count = vec![0u32; nv + 1];
        for e in &edges {
            count[e[0] as usize + 1] += 1;
            count[e[1] as usize + 1] += 1;
        }
        for v in 0..nv {
            count[v + 1] += count[v];
        }
        let mut fill = count.clone();
        let mut vert_edge = vec![0u32; 2 * edges.len()];
        for (e, ab) in edges.iter().enumerate() {
            for &v in ab {
                vert_edge[fill[v as usize] as usize] = e as u32;
                fill[v as usize] += 1;
            }
        }
        let mut vert_owner = vec![NONE; nv];
        for (t, tri) in tris.iter().enumerate() {
            for &v in tri {
                vert_owner[v as usize] = vert_owner[v as usize].min(t as u32);
            }
        }
        let geom = tris
            .iter()
            .enumerate()
            .map(|(t, tri)| {
                let p = tri.map(|i| x[i as usize]);
                let c = (p[0] + p[1] + p[2]) / 3.0;
                let r = p.iter().map(|q| (q - c).norm()).fold(0.0, f64::max);
                let lo = [0, 1, 2].map(|k| {
                    let first = edges[tri_edges[t][k] as usize][0];
                    if tri[k] == first {
                        k as u8
                    } else {
                        ((k + 1) % 3) as u8
                    }
                });
                let other = tri_edges[t].map(|e| {
                    edge_tris[e as usize]
                        .into_iter()
                        .find(|h| h.0 != NONE && h.0 != t as u32)
                });
                TriGeom {
                    bc: c,
                    br: r * (1.0 + 1e-12),
                    n: normal[t],
                    v: p,
                    tri: *tri,
                    e: tri_edges[t],
                    lo,
                    m: edge_m[t],
                    adj: other.map(|o| o.is_some()),
                    m_adj: other
                        .map(|o| o.map_or(Vec3::zeros(), |h| edge_m[h.0 as usize][h.1 as usize])),
                }
            })
            .collect();
        let pverts: Vec<PVec> = verts.iter().map(|p| PVec::new(p[0], p[1], p[2])).collect();
        let trimesh = TriMesh::new(pverts, tris.clone())
            .map_err(|e| ctx.whole(format!("parry could not build the triangle mesh: {e:?}")))?;
        Ok(MeshWall {
            trimesh,
            x,
            tris,
            tri_edges,
            edges,
            edge_tris,
            vert_edge_start: count,
            vert_edge,
            vert_owner,
            origins,
            pose: Isometry3::identity(),
            smooth_cos: DEFAULT_SMOOTH_ANGLE_DEG.to_radians().cos(),
            geom,
        })
    }

    /// A flat rectangle `origin + s u + t v` (s, t ∈ [0, 1]) tessellated into `nu × nv` quads of
    /// two triangles each (2 nu nv triangles, the quads split along their `(0, 0)–(1, 1)`
    /// diagonals), named `name` in errors: a test surface and a mesh plane of any resolution.
    pub fn grid_rectangle(
        name: &str,
        origin: [f64; 3],
        u: [f64; 3],
        v: [f64; 3],
        nu: u32,
        nv: u32,
    ) -> Result<Self> {
        if nu == 0 || nv == 0 {
            return Err(Error::invalid(
                format!("{name}.quads"),
                format!("{nu} × {nv}"),
                "must be at least 1 × 1",
            ));
        }
        let mut x = Vec::with_capacity(((nu + 1) * (nv + 1)) as usize);
        for j in 0..=nv {
            for i in 0..=nu {
                let (s, t) = (i as f64 / nu as f64, j as f64 / nv as f64);
                x.push([0, 1, 2].map(|k| origin[k] + s * u[k] + t * v[k]));
            }
        }
        let id = |i: u32, j: u32| j * (nu + 1) + i;
        let mut tris = Vec::with_capacity((2 * nu * nv) as usize);
        for j in 0..nv {
            for i in 0..nu {
                tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Self::from_arrays(name, &x, &tris, WeldTolerance::Absolute(0.0))
    }

    /// The six faces of the cuboid `lo`..`hi` as mesh walls named as the plane walls of
    /// [`crate::wall::cuboid_vessel`] (`x_lo, x_hi, y_lo, y_hi, z_lo, z_hi`): rectangles of
    /// `n × n` quads ([`MeshWall::grid_rectangle`]) in the face planes, each reaching `margin`
    /// beyond the cuboid on every side (so a ball inside never meets a rim).
    pub fn cuboid_faces(
        lo: [f64; 3],
        hi: [f64; 3],
        margin: f64,
        n: u32,
    ) -> Result<Vec<(&'static str, MeshWall)>> {
        let names = [["x_lo", "x_hi"], ["y_lo", "y_hi"], ["z_lo", "z_hi"]];
        let mut out = Vec::with_capacity(6);
        for a in 0..3 {
            // The face normal to axis `a` spans the next two axes.
            let (b, c) = ((a + 1) % 3, (a + 2) % 3);
            let (mut u, mut v) = ([0.0; 3], [0.0; 3]);
            u[b] = hi[b] - lo[b] + 2.0 * margin;
            v[c] = hi[c] - lo[c] + 2.0 * margin;
            for (side, at) in [lo[a], hi[a]].into_iter().enumerate() {
                let mut o = [0.0; 3];
                o[a] = at;
                o[b] = lo[b] - margin;
                o[c] = lo[c] - margin;
                let name = names[a][side];
                out.push((name, Self::grid_rectangle(name, o, u, v, n, n)?));
            }
        }
        Ok(out)
    }

    /// Rebuilds a wall from its welded local vertices and triangles (as
    /// [`MeshWall::local_vertex`] and [`MeshWall::triangles`] give them), a pose and the cosine of
    /// its smooth-crease angle, without welding, so vertex, edge and face ids are kept (for
    /// checkpoints; `name` names it in errors).
    pub(crate) fn from_parts(
        name: &str,
        verts: Vec<[f64; 3]>,
        tris: Vec<[u32; 3]>,
        pose: Isometry3<f64>,
        smooth_cos: f64,
    ) -> Result<Self> {
        let ctx = Ctx {
            name,
            from_file: false,
        };
        if tris.is_empty() {
            return Err(ctx.whole("the mesh has no triangles: at least one is needed"));
        }
        let nv = verts.len();
        if let Some(t) = tris.iter().find(|t| t.iter().any(|&i| i as usize >= nv)) {
            return Err(ctx.whole(format!("triangle {t:?}: a vertex index is >= {nv}")));
        }
        let origins = (0..tris.len()).map(SourceLocation::Index).collect();
        let mut w = Self::build(&ctx, verts, tris, origins, 0.0)?;
        w.pose = pose;
        w.smooth_cos = smooth_cos;
        Ok(w)
    }

    /// The cosine of the smooth-crease angle (above 1: merging off).
    pub(crate) fn smooth_cos(&self) -> f64 {
        self.smooth_cos
    }

    /// The parry mesh (local frame), with its BVH.
    pub fn trimesh(&self) -> &TriMesh {
        &self.trimesh
    }
    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.tris.len()
    }
    /// Number of (welded) vertices.
    pub fn num_vertices(&self) -> usize {
        self.x.len()
    }
    /// Number of unique edges.
    pub fn num_edges(&self) -> usize {
        self.edges.len()
    }
    /// The triangles (indices into the welded vertices).
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.tris
    }
    /// Vertex `i` in the local frame.
    pub fn local_vertex(&self, i: u32) -> [f64; 3] {
        let p = self.x[i as usize];
        [p.x, p.y, p.z]
    }
    /// Vertex `i` in the world frame (current pose).
    pub fn world_vertex(&self, i: u32) -> [f64; 3] {
        let p = self.pose * Point3::from(self.x[i as usize]);
        [p.x, p.y, p.z]
    }
    /// The two vertices of edge `e`, lower id first.
    pub fn edge_vertices(&self, e: u32) -> [u32; 2] {
        self.edges[e as usize]
    }
    /// The triangles on edge `e` (one on a boundary edge, else two), ascending.
    pub fn edge_triangles(&self, e: u32) -> impl Iterator<Item = u32> + '_ {
        self.edge_tris[e as usize]
            .iter()
            .map(|h| h.0)
            .filter(|&t| t != NONE)
    }
    /// Where triangle `t` came from (file line, facet or array index).
    pub fn triangle_origin(&self, t: u32) -> SourceLocation {
        self.origins[t as usize]
    }
    /// The vertices of a feature and how many there are (1, 2 or 3; the rest are `u32::MAX`).
    pub fn feature_vertices(&self, f: MeshFeature) -> ([u32; 3], usize) {
        match f {
            MeshFeature::Face(t) => (self.tris[t as usize], 3),
            MeshFeature::Edge(e) => {
                let [a, b] = self.edges[e as usize];
                ([a, b, NONE], 2)
            }
            MeshFeature::Vertex(v) => ([v, NONE, NONE], 1),
        }
    }

    /// The pose (local → world).
    pub fn pose(&self) -> &Isometry3<f64> {
        &self.pose
    }
    /// Sets the smooth-crease angle (degrees, in [0, 90); default [`DEFAULT_SMOOTH_ANGLE_DEG`]).
    /// Where a ball faces two triangles that share a vertex and bend towards it by at most this
    /// angle (a concave crease of a tessellated curved surface), both faces are local minima of
    /// the distance, each with nearly the whole overlap; they are then one contact, the deeper
    /// face's (transitively over a run of such faces). The overlap stays continuous as the ball
    /// crosses the crease (the deeper face changes where both are equally deep); the normal turns
    /// by the bend there. 0 turns the merging off (every face its own contact, as analytic
    /// walls would give for a real crease).
    pub fn set_smooth_angle(&mut self, degrees: f64) -> Result<()> {
        if !(degrees.is_finite() && (0.0..90.0).contains(&degrees)) {
            return Err(Error::invalid(
                "smooth_angle",
                degrees.to_string(),
                "must be in [0, 90) degrees",
            ));
        }
        self.smooth_cos = if degrees == 0.0 {
            f64::INFINITY
        } else {
            degrees.to_radians().cos()
        };
        Ok(())
    }
    /// Sets the pose (local → world); the BVH is untouched.
    pub fn set_pose(&mut self, pose: Isometry3<f64>) {
        self.pose = pose;
    }
    /// Moves the mesh rigidly: a rotation by `rotation_vector` (axis × angle, rad) about the world
    /// point `about`, then a translation by `translation` (m). One call per time step with
    /// `v dt` and `ω dt` gives the rigid motion of the wiring checklist.
    pub fn move_rigidly(
        &mut self,
        translation: [f64; 3],
        rotation_vector: [f64; 3],
        about: [f64; 3],
    ) {
        let r = UnitQuaternion::from_scaled_axis(v3(rotation_vector));
        let q = v3(about);
        let shift = q + v3(translation) - r * q;
        self.pose = Isometry3::from_parts(Translation3::from(shift), r) * self.pose;
    }
}
