//! VTK XML PolyData (`.vtp`) snapshots for ParaView: balls as points (with radius, id, group,
//! the clump id of pebbles when the model has clumps,
//! velocity, spin, force) and contacts as lines between ball centres (with force data).

use crate::contact_model::ContactLaw;
use crate::error::Result;
use crate::for_each_contact_array_ref;
use crate::model::Model;
use std::fmt::Write as _;
use std::path::Path;

fn data_array(s: &mut String, name: &str, comps: usize, vals: impl Iterator<Item = f64>) {
    let _ = write!(
        s,
        "        <DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\">\n          "
    );
    for v in vals {
        let _ = write!(s, "{v:e} ");
    }
    s.push_str("\n        </DataArray>\n");
}

impl Model {
    /// The balls as a VTK PolyData document.
    pub fn balls_vtp(&self) -> String {
        let b = self.balls();
        let n = b.len();
        let mut s = String::with_capacity(200 * n + 1000);
        s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PolyData>\n");
        let _ = writeln!(
            s,
            "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
        );
        s.push_str("      <Points>\n");
        data_array(
            &mut s,
            "Points",
            3,
            b.pos.iter().flat_map(|p| [p.x, p.y, p.z]),
        );
        s.push_str("      </Points>\n      <PointData Scalars=\"radius\">\n");
        data_array(&mut s, "radius", 1, b.radius.iter().copied());
        data_array(&mut s, "id", 1, b.id.iter().map(|&i| i as f64));
        data_array(&mut s, "group", 1, b.group.iter().map(|&g| g as f64));
        if self.clump_count() > 0 {
            // The clump id of each pebble, 0 for a ball that is not one.
            let ids = self.clump_ids();
            data_array(
                &mut s,
                "clump",
                1,
                b.clump.iter().map(|&c| match c {
                    crate::body::NO_CLUMP => 0.0,
                    c => ids[c as usize] as f64,
                }),
            );
        }
        data_array(
            &mut s,
            "velocity",
            3,
            b.vel.iter().flat_map(|p| [p.x, p.y, p.z]),
        );
        data_array(
            &mut s,
            "spin",
            3,
            b.spin.iter().flat_map(|p| [p.x, p.y, p.z]),
        );
        data_array(
            &mut s,
            "force",
            3,
            (0..n).flat_map(|i| {
                let f = self.unbalanced_force(i);
                [f.x, f.y, f.z]
            }),
        );
        s.push_str("      </PointData>\n      <Verts>\n");
        s.push_str(
            "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n          ",
        );
        for i in 0..n {
            let _ = write!(s, "{i} ");
        }
        s.push_str("\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n          ");
        for i in 0..n {
            let _ = write!(s, "{} ", i + 1);
        }
        s.push_str(
            "\n        </DataArray>\n      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n",
        );
        s
    }

    /// The active ball-ball contacts as lines with their force vector and magnitude.
    #[allow(unused_assignments)] // the last array of `for_each_contact_array!` advances offsets nobody reads
    pub fn contacts_vtp(&self) -> String {
        let b = self.balls();
        let mut lines: Vec<(u32, u32, [f64; 3])> = Vec::new();
        let mut off = 0;
        for_each_contact_array_ref!(self.contacts, |a, bb, L| {
            if bb {
                for (k, &(i, j)) in a.keys.iter().enumerate() {
                    if L::active(&a.state[k]) {
                        let f = self.out[off + k].force;
                        lines.push((i, j, [f.x, f.y, f.z]));
                    }
                }
            }
            off += a.len();
        });
        let n = b.len();
        let mut s = String::new();
        s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PolyData>\n");
        let _ = writeln!(
            s,
            "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">",
            lines.len()
        );
        s.push_str("      <Points>\n");
        data_array(
            &mut s,
            "Points",
            3,
            b.pos.iter().flat_map(|p| [p.x, p.y, p.z]),
        );
        s.push_str("      </Points>\n      <CellData Scalars=\"force_magnitude\">\n");
        data_array(
            &mut s,
            "force_magnitude",
            1,
            lines
                .iter()
                .map(|l| (l.2[0] * l.2[0] + l.2[1] * l.2[1] + l.2[2] * l.2[2]).sqrt()),
        );
        data_array(&mut s, "force", 3, lines.iter().flat_map(|l| l.2));
        s.push_str("      </CellData>\n      <Lines>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n          ");
        for l in &lines {
            let _ = write!(s, "{} {} ", l.0, l.1);
        }
        s.push_str("\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n          ");
        for k in 0..lines.len() {
            let _ = write!(s, "{} ", 2 * (k + 1));
        }
        s.push_str(
            "\n        </DataArray>\n      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n",
        );
        s
    }

    /// The mesh walls in their current poses as one VTK PolyData document: triangles (polys) with
    /// the cell data `mesh` (index among the mesh walls) and `triangle` (index in its mesh), and
    /// each mesh's last load spread as `mesh_force` (N, the mesh total on each of its cells).
    pub fn meshes_vtp(&self) -> String {
        let meshes = self.mesh_walls();
        let nv: usize = meshes.iter().map(|m| m.wall().num_vertices()).sum();
        let nt: usize = meshes.iter().map(|m| m.wall().num_triangles()).sum();
        let mut s = String::with_capacity(100 * (nv + nt) + 1000);
        s.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PolyData>\n");
        let _ = writeln!(
            s,
            "    <Piece NumberOfPoints=\"{nv}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{nt}\">"
        );
        s.push_str("      <Points>\n");
        data_array(
            &mut s,
            "Points",
            3,
            meshes.iter().flat_map(|m| {
                let w = m.wall();
                (0..w.num_vertices() as u32).flat_map(|v| w.world_vertex(v))
            }),
        );
        s.push_str("      </Points>\n      <CellData Scalars=\"mesh\">\n");
        let per_cell = |f: &dyn Fn(usize, usize) -> f64| {
            meshes
                .iter()
                .enumerate()
                .flat_map(move |(k, m)| (0..m.wall().num_triangles()).map(move |t| f(k, t)))
                .collect::<Vec<f64>>()
        };
        data_array(&mut s, "mesh", 1, per_cell(&|k, _| k as f64).into_iter());
        data_array(
            &mut s,
            "triangle",
            1,
            per_cell(&|_, t| t as f64).into_iter(),
        );
        data_array(
            &mut s,
            "mesh_force",
            3,
            meshes.iter().enumerate().flat_map(|(k, m)| {
                let f = self.mesh_load(k).force;
                (0..m.wall().num_triangles()).flat_map(move |_| [f.x, f.y, f.z])
            }),
        );
        s.push_str("      </CellData>\n      <Polys>\n");
        s.push_str(
            "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n          ",
        );
        let mut base = 0usize;
        for m in meshes {
            for t in m.wall().triangles() {
                let _ = write!(
                    s,
                    "{} {} {} ",
                    base + t[0] as usize,
                    base + t[1] as usize,
                    base + t[2] as usize
                );
            }
            base += m.wall().num_vertices();
        }
        s.push_str("\n        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n          ");
        for k in 0..nt {
            let _ = write!(s, "{} ", 3 * (k + 1));
        }
        s.push_str(
            "\n        </DataArray>\n      </Polys>\n    </Piece>\n  </PolyData>\n</VTKFile>\n",
        );
        s
    }

    /// Writes the mesh-wall snapshot (`path`) atomically.
    pub fn write_meshes_vtp(&self, path: &Path) -> Result<()> {
        crate::write_atomic(path, self.meshes_vtp().as_bytes())
    }

    /// Writes the balls snapshot (`path`) atomically.
    pub fn write_balls_vtp(&self, path: &Path) -> Result<()> {
        crate::write_atomic(path, self.balls_vtp().as_bytes())
    }

    /// Writes the contact-force snapshot (`path`) atomically.
    pub fn write_contacts_vtp(&self, path: &Path) -> Result<()> {
        crate::write_atomic(path, self.contacts_vtp().as_bytes())
    }
}
