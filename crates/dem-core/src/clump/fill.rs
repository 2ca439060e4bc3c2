//! Clump templates from a closed surface mesh: greedy filling with inscribed spheres.
//!
//! The method ([`ClumpTemplate::from_mesh`], [`FillOptions`]):
//!
//! 1. **Samples.** The mesh's bounding box is cut into cubic cells of side h = (longest side) /
//!    `resolution`; a cell centre is inside the grain when its winding number about the surface
//!    (Σ of the triangles' signed solid angles / 4π, the van Oosterom–Strackee formula) exceeds
//!    ½. That test needs no consistent orientation of the triangles beyond a closed surface and
//!    is exact for any closed mesh.
//! 2. **Inscribed radii.** Each inside sample's distance to the surface (the exact point-triangle
//!    distance over all triangles) is the radius of the largest sphere centred there that stays
//!    inside.
//! 3. **Greedy cover.** Repeatedly the uncovered sample with the largest inscribed radius becomes
//!    a pebble (its centre, that radius), and every sample within it is covered, until the
//!    covered share of the samples reaches `coverage`, `max_pebbles` pebbles are placed, or the
//!    largest remaining radius falls below `min_radius` × the first pebble's radius. Ties go to
//!    the lower sample index, so the result is deterministic.
//!
//! Every pebble lies inside the surface, so the union is an inscribed approximation of the
//! grain: its volume is below the mesh's, by a share reported as [`Filled::volume_ratio`] (the
//! union's exact volume over the mesh's, by the divergence theorem) beside the covered share
//! of the samples. The mass properties are then those of the union (the template's usual
//! methods). Finer `resolution` and higher `coverage` bring the union closer to the mesh at the
//! cost of more, smaller pebbles.

use super::template::{ClumpTemplate, MassMethod, Pebble};
use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::mesh::MeshWall;

/// How to fill a mesh with pebbles (see the module notes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FillOptions {
    /// Sample cells along the bounding box's longest side (4 to 200; default 24).
    pub resolution: usize,
    /// Stop once this share of the inside samples is covered ((0, 1]; default 0.95).
    pub coverage: f64,
    /// At most this many pebbles (≥ 1; default 20).
    pub max_pebbles: usize,
    /// Stop when the largest remaining inscribed radius is below this fraction of the first
    /// pebble's ([0, 1); default 0.2).
    pub min_radius: f64,
    /// How the union's mass properties are computed (default: the cap quadrature at relative
    /// tolerance [`FILL_TOLERANCE`] = 1e-6, the accuracy for inertia; many overlapping
    /// pebbles make 1e-10 slow — tens of seconds for 15 pebbles).
    pub mass: MassMethod,
}

/// The relative tolerance of a filled template's mass quadrature when none is given (1e-6; a
/// template of given pebbles defaults to [`super::DEFAULT_TOLERANCE`], 1e-10).
pub const FILL_TOLERANCE: f64 = 1e-6;

/// `at.name`, or `name` alone when `at` is empty (also [`super::spec`]'s).
pub(crate) fn field(at: &str, name: &str) -> String {
    match at {
        "" => name.to_string(),
        _ => format!("{at}.{name}"),
    }
}

impl Default for FillOptions {
    fn default() -> Self {
        FillOptions {
            resolution: 24,
            coverage: 0.95,
            max_pebbles: 20,
            min_radius: 0.2,
            mass: MassMethod::CapQuadrature {
                tolerance: FILL_TOLERANCE,
            },
        }
    }
}

impl FillOptions {
    /// Checks the ranges; `at` names the options in messages (may be empty).
    pub fn validate(&self, at: &str) -> Result<()> {
        if !(4..=200).contains(&self.resolution) {
            return Err(Error::invalid(
                field(at, "resolution"),
                self.resolution,
                "must be in [4, 200]",
            ));
        }
        if !(self.coverage > 0.0 && self.coverage <= 1.0) {
            return Err(Error::invalid(
                field(at, "coverage"),
                self.coverage,
                "must be in (0, 1]",
            ));
        }
        if self.max_pebbles == 0 {
            return Err(Error::invalid(field(at, "max_pebbles"), 0, "must be >= 1"));
        }
        if !(self.min_radius >= 0.0 && self.min_radius < 1.0) {
            return Err(Error::invalid(
                field(at, "min_radius"),
                self.min_radius,
                "must be in [0, 1)",
            ));
        }
        Ok(())
    }
}

/// A template filled from a mesh, with what the filling achieved.
#[derive(Debug, Clone)]
pub struct Filled {
    /// The template (mass properties of the union of its pebbles, by [`FillOptions::mass`]).
    pub template: ClumpTemplate,
    /// Share of the inside samples covered by the pebbles.
    pub covered: f64,
    /// The union's volume over the mesh's (≤ 1 up to round-off: every pebble is inscribed).
    pub volume_ratio: f64,
    /// The mesh's volume (divergence theorem, m³ in the mesh's units).
    pub mesh_volume: f64,
    /// Inside samples used.
    pub samples: usize,
}

/// Signed solid angle of triangle (a, b, c) seen from the origin (van Oosterom–Strackee).
fn solid_angle(a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
    let num = a.dot(&b.cross(&c));
    let den = la * lb * lc + a.dot(&b) * lc + a.dot(&c) * lb + b.dot(&c) * la;
    2.0 * num.atan2(den)
}

/// Distance from `p` to triangle (a, b, c) (Ericson's closest-point regions).
fn triangle_distance(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.norm();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.norm();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (p - (a + ab * v)).norm();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.norm();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (p - (a + ac * w)).norm();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (p - (b + (c - b) * w)).norm();
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    (p - (a + ab * v + ac * w)).norm()
}

impl ClumpTemplate {
    /// A template filling the closed surface `mesh` (its own frame, [`MeshWall::local_vertex`])
    /// with inscribed pebbles, by the greedy method of [`crate::clump::fill`]'s notes.
    ///
    /// # Errors
    /// Options out of range (named under `at`, which may be empty); a mesh that is not closed
    /// (an edge with one triangle: `at.mesh` names it) or encloses no sample (too thin for the
    /// resolution).
    pub fn from_mesh(mesh: &MeshWall, options: &FillOptions, at: &str) -> Result<Filled> {
        options.validate(at)?;
        for e in 0..mesh.num_edges() as u32 {
            if mesh.edge_triangles(e).count() != 2 {
                let [a, b] = mesh.edge_vertices(e);
                return Err(Error::invalid(
                    field(at, "mesh"),
                    format!("edge {e} (vertices {a}, {b}) has one triangle"),
                    "must be a closed surface (every edge shared by two triangles)",
                ));
            }
        }
        let verts: Vec<Vec3> = (0..mesh.num_vertices() as u32)
            .map(|v| crate::math::v3(mesh.local_vertex(v)))
            .collect();
        let tris: Vec<[Vec3; 3]> = mesh
            .triangles()
            .iter()
            .map(|t| {
                [
                    verts[t[0] as usize],
                    verts[t[1] as usize],
                    verts[t[2] as usize],
                ]
            })
            .collect();
        let (mut lo, mut hi) = (verts[0], verts[0]);
        for v in &verts {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        let side = hi - lo;
        let h = side.max() / options.resolution as f64;
        let n = side.map(|s| ((s / h).ceil() as usize).max(1));
        // Inside samples: cell centres with winding number > ½.
        let mut pts = Vec::new();
        for k in 0..n.z {
            for j in 0..n.y {
                for i in 0..n.x {
                    let p = lo + Vec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * h;
                    let w: f64 = tris
                        .iter()
                        .map(|t| solid_angle(t[0] - p, t[1] - p, t[2] - p))
                        .sum::<f64>()
                        / (4.0 * std::f64::consts::PI);
                    if w.abs() > 0.5 {
                        pts.push(p);
                    }
                }
            }
        }
        if pts.is_empty() {
            return Err(Error::invalid(
                field(at, "resolution"),
                options.resolution,
                "no sample falls inside the mesh: raise the resolution",
            ));
        }
        let radius: Vec<f64> = pts
            .iter()
            .map(|&p| {
                tris.iter()
                    .map(|t| triangle_distance(p, t[0], t[1], t[2]))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let mut covered = vec![false; pts.len()];
        let mut n_covered = 0usize;
        let mut pebbles: Vec<Pebble> = Vec::new();
        while pebbles.len() < options.max_pebbles
            && (n_covered as f64) < options.coverage * pts.len() as f64
        {
            let mut best: Option<usize> = None;
            for (k, &r) in radius.iter().enumerate() {
                if !covered[k] && best.is_none_or(|b| r > radius[b]) {
                    best = Some(k);
                }
            }
            let Some(b) = best else { break };
            let (c, r) = (pts[b], radius[b]);
            if let Some(first) = pebbles.first()
                && r < options.min_radius * first.radius
            {
                break;
            }
            for (k, p) in pts.iter().enumerate() {
                if !covered[k] && (p - c).norm() <= r {
                    covered[k] = true;
                    n_covered += 1;
                }
            }
            // The sample itself is covered even when its radius is zero (on the surface).
            if !covered[b] {
                covered[b] = true;
                n_covered += 1;
            }
            if r > 0.0 {
                pebbles.push(Pebble::new([c.x, c.y, c.z], r));
            }
        }
        if pebbles.is_empty() {
            return Err(Error::invalid(
                field(at, "resolution"),
                options.resolution,
                "every inside sample lies on the surface: raise the resolution",
            ));
        }
        let template = ClumpTemplate::new(pebbles, options.mass)?;
        // The mesh's volume by the divergence theorem (|Σ a · (b × c)| / 6).
        let mesh_volume = (tris
            .iter()
            .map(|t| t[0].dot(&t[1].cross(&t[2])))
            .sum::<f64>()
            / 6.0)
            .abs();
        let volume_ratio = template.mass_properties().volume / mesh_volume;
        Ok(Filled {
            template,
            covered: n_covered as f64 / pts.len() as f64,
            volume_ratio,
            mesh_volume,
            samples: pts.len(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::WeldTolerance;

    /// A closed box [0, a] × [0, b] × [0, c] (12 triangles).
    fn cuboid(a: f64, b: f64, c: f64) -> MeshWall {
        let v = [
            [0.0, 0.0, 0.0],
            [a, 0.0, 0.0],
            [a, b, 0.0],
            [0.0, b, 0.0],
            [0.0, 0.0, c],
            [a, 0.0, c],
            [a, b, c],
            [0.0, b, c],
        ];
        let t = [
            [0, 2, 1],
            [0, 3, 2],
            [4, 5, 6],
            [4, 6, 7],
            [0, 1, 5],
            [0, 5, 4],
            [1, 2, 6],
            [1, 6, 5],
            [2, 3, 7],
            [2, 7, 6],
            [3, 0, 4],
            [3, 4, 7],
        ];
        MeshWall::from_arrays("box", &v, &t, WeldTolerance::default()).unwrap()
    }

    #[test]
    fn a_cube_is_filled_from_its_centre_with_inscribed_pebbles() {
        let m = cuboid(1.0, 1.0, 1.0);
        let f = ClumpTemplate::from_mesh(&m, &FillOptions::default(), "t").unwrap();
        let p = f.template.pebbles();
        eprintln!(
            "cube: {} pebbles, covered {:.3}, volume ratio {:.3}, {} samples",
            p.len(),
            f.covered,
            f.volume_ratio,
            f.samples
        );
        // The first pebble is the inscribed sphere (radius ½ to the sample spacing), centred.
        let h = 1.0 / 24.0;
        assert!((p[0].radius - 0.5).abs() <= h, "{:?}", p[0]);
        for c in p[0].centre {
            assert!((c - 0.5).abs() <= h);
        }
        // Every pebble is inside; the union is below the cube's volume.
        for q in p {
            for c in q.centre {
                assert!(
                    c - q.radius >= -1e-12 && c + q.radius <= 1.0 + 1e-12,
                    "{q:?}"
                );
            }
        }
        assert!((f.mesh_volume - 1.0).abs() < 1e-12);
        assert!(
            f.volume_ratio <= 1.0 && f.volume_ratio > 0.6,
            "{}",
            f.volume_ratio
        );
        assert!(p.len() <= 20);
        assert!(f.covered > 0.5, "{}", f.covered);
    }

    #[test]
    fn an_elongated_box_gives_an_elongated_clump_along_its_long_axis() {
        let m = cuboid(3.0, 1.0, 1.0);
        let opts = FillOptions {
            coverage: 0.9,
            ..FillOptions::default()
        };
        let f = ClumpTemplate::from_mesh(&m, &opts, "t").unwrap();
        let p = f.template.pebbles();
        eprintln!(
            "3:1:1 box: {} pebbles, covered {:.3}, volume ratio {:.3}",
            p.len(),
            f.covered,
            f.volume_ratio
        );
        assert!(p.len() >= 3, "{} pebbles", p.len());
        // The smallest principal moment is about the long (x) axis.
        let mp = f.template.mass_properties();
        let axis = mp.principal_axes.transform_vector(&Vec3::x());
        assert!(axis.x.abs() > 0.99, "{axis:?}");
        assert!(
            f.covered >= 0.9 || p.len() == opts.max_pebbles,
            "{}",
            f.covered
        );
        // Deterministic.
        let g = ClumpTemplate::from_mesh(&m, &opts, "t").unwrap();
        assert_eq!(g.template.pebbles(), p);
    }

    #[test]
    fn an_open_mesh_and_bad_options_name_the_field() {
        let v = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let open = MeshWall::from_arrays(
            "tet",
            &v,
            &[[0, 2, 1], [0, 1, 3], [1, 2, 3]],
            WeldTolerance::default(),
        )
        .unwrap();
        let e = ClumpTemplate::from_mesh(&open, &FillOptions::default(), "grain").unwrap_err();
        assert!(e.to_string().contains("grain.mesh"), "{e}");
        let cube = cuboid(1.0, 1.0, 1.0);
        for (o, want) in [
            (
                FillOptions {
                    resolution: 2,
                    ..FillOptions::default()
                },
                "grain.resolution",
            ),
            (
                FillOptions {
                    coverage: 0.0,
                    ..FillOptions::default()
                },
                "grain.coverage",
            ),
            (
                FillOptions {
                    max_pebbles: 0,
                    ..FillOptions::default()
                },
                "grain.max_pebbles",
            ),
            (
                FillOptions {
                    min_radius: 1.0,
                    ..FillOptions::default()
                },
                "grain.min_radius",
            ),
        ] {
            let e = ClumpTemplate::from_mesh(&cube, &o, "grain").unwrap_err();
            assert!(e.to_string().contains(want), "{e}");
        }
    }

    #[test]
    fn the_point_triangle_distance_matches_brute_force() {
        let (a, b, c) = (
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.2, 0.0),
            Vec3::new(0.3, 0.9, 0.1),
        );
        let mut rng = crate::rng::Rng::new(3);
        for _ in 0..200 {
            let p = Vec3::new(
                rng.uniform(-1.0, 2.0),
                rng.uniform(-1.0, 2.0),
                rng.uniform(-1.0, 1.0),
            );
            let mut best = f64::INFINITY;
            let n = 300;
            for i in 0..=n {
                for j in 0..=(n - i) {
                    let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                    let q = a + (b - a) * u + (c - a) * v;
                    best = best.min((p - q).norm());
                }
            }
            let d = triangle_distance(p, a, b, c);
            assert!(d <= best + 1e-12 && best - d < 5e-3, "{d} vs {best}");
        }
    }
}
