//! Mesh walls in checkpoints (group `mesh_walls`, absent when a model has none, so files written
//! before mesh walls existed read as models without them):
//!
//! - `mesh_walls/<k>`: attributes `name`, `group`; datasets `vertices` (local frame, welded,
//!   n × 3), `triangles` (n × 3), `pose` (translation, then the unit quaternion i, j, k, w),
//!   `motion` (velocity, angular velocity, reference point, displacement, arm, cosine of the
//!   smooth-crease angle);
//! - `mesh_walls/loads` (mesh × 10: force, moment, normal force, Σ k_n, contacts, power);
//! - `mesh_walls` attribute `servos` (JSON, when a mesh is force-controlled);
//! - `mesh_walls/contacts/<model>`: the ball–mesh pairs of one contact model — `keys` (ball
//!   index, mesh index), `entry`, `fresh` (the state a new contact starts from, the model's
//!   columns), `cand_start` / `cands` (candidate triangles), `slot_start`, `slot_feature` (kind
//!   0 face / 1 edge / 2 vertex, id), `slot_geometry` (point, normal, gap), `slot_state`,
//!   `output` (the pair's force, moment on the ball, unused moment: 9 columns).
//!
//! The mesh is rebuilt from its welded vertices without welding again, so vertex, edge and face
//! ids (the contacts' features) are the same, and a restart continues bitwise.

use super::{h5err, read_str_attr, str_attr};
use crate::contact::ContactOut;
use crate::contact_model::ContactLaw;
use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::mesh::{Lists, MeshAcc, MeshBody, MeshContactArray, MeshFeature, MeshSlot, MeshWall};
use crate::model::Model;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use ndarray::Array2;
use std::path::Path;

fn err(e: impl std::fmt::Display) -> hdf5::Error {
    hdf5::Error::from(e.to_string())
}

fn rows<const N: usize>(v: &[[f64; N]]) -> hdf5::Result<Array2<f64>> {
    Array2::from_shape_vec((v.len(), N), v.iter().flatten().copied().collect()).map_err(err)
}

/// Writes the mesh walls, their pairs (`out`: the pairs' output slots, in the global order) and
/// loads; nothing when the model has no mesh wall.
#[allow(unused_assignments)] // the last array of `for_each_mesh_array!` advances an offset nobody reads
pub(super) fn write(m: &Model, g: &hdf5::Group, out: &[ContactOut]) -> hdf5::Result<()> {
    if m.meshes.is_empty() {
        return Ok(());
    }
    let mg = g.create_group("mesh_walls")?;
    for (k, b) in m.meshes.iter().enumerate() {
        let wg = mg.create_group(&k.to_string())?;
        str_attr(&wg, "name", &b.name)?;
        str_attr(&wg, "group", &b.group)?;
        let w = &b.wall;
        let verts: Vec<[f64; 3]> = (0..w.num_vertices() as u32)
            .map(|v| w.local_vertex(v))
            .collect();
        wg.new_dataset_builder()
            .with_data(&rows(&verts)?)
            .create("vertices")?;
        let tris = w.triangles();
        let ta = Array2::from_shape_vec((tris.len(), 3), tris.iter().flatten().copied().collect())
            .map_err(err)?;
        wg.new_dataset_builder()
            .with_data(&ta)
            .create("triangles")?;
        let p = w.pose();
        let (t, q) = (p.translation.vector, p.rotation.quaternion().coords);
        let pose = [t.x, t.y, t.z, q.x, q.y, q.z, q.w];
        wg.new_dataset_builder()
            .with_data(&pose[..])
            .create("pose")?;
        let mut motion = Vec::with_capacity(14);
        for a in [b.velocity, b.angular_velocity, b.about, b.displacement] {
            motion.extend(a);
        }
        motion.extend([b.arm, w.smooth_cos()]);
        wg.new_dataset_builder()
            .with_data(&motion[..])
            .create("motion")?;
    }
    let loads: Vec<[f64; 10]> = m
        .mesh_loads
        .iter()
        .map(|l| {
            let (f, t) = (l.force, l.moment);
            [
                f.x,
                f.y,
                f.z,
                t.x,
                t.y,
                t.z,
                l.normal_force,
                l.kn,
                l.contacts as f64,
                l.power,
            ]
        })
        .collect();
    mg.new_dataset_builder()
        .with_data(&rows(&loads)?)
        .create("loads")?;
    if !m.mesh_servos.is_empty() {
        str_attr(&mg, "servos", &super::json(&m.mesh_servos))?;
    }
    let cg = mg.create_group("contacts")?;
    let mut off = 0;
    let mut res = Ok(());
    crate::for_each_mesh_array_ref!(m.mesh_contacts, |a, L| {
        if res.is_ok() && !a.is_empty() {
            res = write_pairs::<L>(&cg, a, &out[off..off + a.len()]);
        }
        off += a.len();
    });
    res
}

fn write_pairs<L: ContactLaw>(
    cg: &hdf5::Group,
    a: &MeshContactArray<L>,
    out: &[ContactOut],
) -> hdf5::Result<()> {
    let g = cg.create_group(L::NAME)?;
    let n = a.len();
    let keys = Array2::from_shape_vec((n, 2), a.keys.iter().flat_map(|k| [k.0, k.1]).collect())
        .map_err(err)?;
    g.new_dataset_builder().with_data(&keys).create("keys")?;
    g.new_dataset_builder()
        .with_data(&a.entry)
        .create("entry")?;
    let nf = L::COLUMNS.len();
    let states = |s: &mut dyn Iterator<Item = &L::State>, rows: usize| {
        let mut flat = Vec::with_capacity(rows * nf);
        s.for_each(|x| L::pack(x, &mut flat));
        Array2::from_shape_vec((rows, nf), flat).map_err(err)
    };
    g.new_dataset_builder()
        .with_data(&states(&mut a.fresh.iter(), n)?)
        .create("fresh")?;
    g.new_dataset_builder()
        .with_data(&a.cands.start)
        .create("cand_start")?;
    g.new_dataset_builder()
        .with_data(&a.cands.items)
        .create("cands")?;
    let mut slot_start = vec![0u32];
    let mut feature = Vec::new();
    let mut geom = Vec::new();
    for sl in &a.slots {
        for s in sl {
            feature.extend(match s.feature {
                MeshFeature::Face(t) => [0, t],
                MeshFeature::Edge(e) => [1, e],
                MeshFeature::Vertex(v) => [2, v],
            });
            let (p, q) = (s.point, s.normal);
            geom.push([p[0], p[1], p[2], q[0], q[1], q[2], s.gap]);
        }
        slot_start.push(geom.len() as u32);
    }
    let ns = geom.len();
    g.new_dataset_builder()
        .with_data(&slot_start)
        .create("slot_start")?;
    g.new_dataset_builder()
        .with_data(&Array2::from_shape_vec((ns, 2), feature).map_err(err)?)
        .create("slot_feature")?;
    g.new_dataset_builder()
        .with_data(&rows(&geom)?)
        .create("slot_geometry")?;
    g.new_dataset_builder()
        .with_data(&states(
            &mut a.slots.iter().flatten().map(|s| &s.state),
            ns,
        )?)
        .create("slot_state")?;
    let o: Vec<[f64; 9]> = out
        .iter()
        .map(|x| {
            let (f, a, b) = (x.force, x.moment1, x.moment2);
            [f.x, f.y, f.z, a.x, a.y, a.z, b.x, b.y, b.z]
        })
        .collect();
    g.new_dataset_builder()
        .with_data(&rows(&o)?)
        .create("output")?;
    Ok(())
}

/// Reads the mesh walls into `m` (none when the group is absent); returns the pairs' output
/// slots in the global order.
pub(super) fn read(m: &mut Model, g: &hdf5::Group, path: &Path) -> Result<Vec<ContactOut>> {
    let Ok(mg) = g.group("mesh_walls") else {
        return Ok(Vec::new());
    };
    let e = h5err(path);
    let bad = |what: &str, msg: String| Error::File {
        path: path.into(),
        message: format!("mesh_walls/{what}: {msg}"),
    };
    let loads = mg
        .dataset("loads")
        .and_then(|d| d.read_2d::<f64>())
        .map_err(&e)?;
    let nm = loads.nrows();
    for k in 0..nm {
        let wg = mg.group(&k.to_string()).map_err(&e)?;
        let name = read_str_attr(&wg, "name").map_err(&e)?;
        let group = read_str_attr(&wg, "group").map_err(&e)?;
        let va = wg
            .dataset("vertices")
            .and_then(|d| d.read_2d::<f64>())
            .map_err(&e)?;
        let ta = wg
            .dataset("triangles")
            .and_then(|d| d.read_2d::<u32>())
            .map_err(&e)?;
        let pose: Vec<f64> = wg.dataset("pose").and_then(|d| d.read_raw()).map_err(&e)?;
        let motion: Vec<f64> = wg
            .dataset("motion")
            .and_then(|d| d.read_raw())
            .map_err(&e)?;
        if va.ncols() != 3 || ta.ncols() != 3 || pose.len() != 7 || motion.len() != 14 {
            return Err(bad(&k.to_string(), "inconsistent shapes".into()));
        }
        let verts = va.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
        let tris = ta.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
        let rot =
            UnitQuaternion::new_unchecked(Quaternion::new(pose[6], pose[3], pose[4], pose[5]));
        let iso = Isometry3::from_parts(Translation3::new(pose[0], pose[1], pose[2]), rot);
        let at = format!("{}: mesh_walls/{k}", path.display());
        let wall = MeshWall::from_parts(&at, verts, tris, iso, motion[13])?;
        let v3 = |i: usize| [motion[i], motion[i + 1], motion[i + 2]];
        m.meshes.push(MeshBody {
            name,
            group,
            wall,
            velocity: v3(0),
            angular_velocity: v3(3),
            about: v3(6),
            displacement: v3(9),
            arm: motion[12],
        });
    }
    if loads.nrows() > 0 && loads.ncols() != 10 {
        return Err(bad(
            "loads",
            format!("{} columns, expected 10", loads.ncols()),
        ));
    }
    m.mesh_loads = loads
        .rows()
        .into_iter()
        .map(|r| MeshAcc {
            force: Vec3::new(r[0], r[1], r[2]),
            moment: Vec3::new(r[3], r[4], r[5]),
            normal_force: r[6],
            kn: r[7],
            contacts: r[8] as u32,
            power: r[9],
        })
        .collect();
    if mg.attr("servos").is_ok() {
        let s = read_str_attr(&mg, "servos").map_err(&e)?;
        m.mesh_servos = serde_json::from_str(&s).map_err(|x| bad("servos", x.to_string()))?;
    }
    let cg = mg.group("contacts").map_err(&e)?;
    let n_balls = m.balls.len();
    let sizes: Vec<[usize; 3]> = m
        .meshes
        .iter()
        .map(|b| {
            let w = &b.wall;
            [w.num_triangles(), w.num_edges(), w.num_vertices()]
        })
        .collect();
    let mut outs = Vec::new();
    let mut res = Ok(());
    crate::for_each_mesh_array!(m.mesh_contacts, |a, L| {
        if res.is_ok() && cg.group(L::NAME).is_ok() {
            match read_pairs::<L>(&cg, path, n_balls, &sizes) {
                Ok((mut arr, o)) => {
                    arr.measure_reach(&m.meshes, &m.balls.pos);
                    *a = arr;
                    outs.extend(o);
                }
                Err(x) => res = Err(x),
            }
        }
    });
    res.map(|_| outs)
}

type ReadPairs<L> = (MeshContactArray<L>, Vec<ContactOut>);

/// One model's pairs; `sizes[k]` = (triangles, edges, vertices) of mesh k, against which every
/// index read is checked (with `n_balls`), so a damaged file is an error, not a panic later.
fn read_pairs<L: ContactLaw>(
    cg: &hdf5::Group,
    path: &Path,
    n_balls: usize,
    sizes: &[[usize; 3]],
) -> Result<ReadPairs<L>> {
    let e = h5err(path);
    let g = cg.group(L::NAME).map_err(&e)?;
    let d2f = |name: &str| g.dataset(name).and_then(|d| d.read_2d::<f64>()).map_err(&e);
    let d2u = |name: &str| g.dataset(name).and_then(|d| d.read_2d::<u32>()).map_err(&e);
    let d1u =
        |name: &str| -> Result<Vec<u32>> { g.dataset(name).and_then(|d| d.read_raw()).map_err(&e) };
    let (keys, entry, fresh) = (d2u("keys")?, d1u("entry")?, d2f("fresh")?);
    let (cand_start, cands, slot_start) = (d1u("cand_start")?, d1u("cands")?, d1u("slot_start")?);
    let (feat, geom, state, out) = (
        d2u("slot_feature")?,
        d2f("slot_geometry")?,
        d2f("slot_state")?,
        d2f("output")?,
    );
    let n = keys.nrows();
    let ns = feat.nrows();
    let nf = L::COLUMNS.len();
    let shapes_ok = entry.len() == n
        && fresh.nrows() == n
        && cand_start.len() == n + 1
        && slot_start.len() == n + 1
        && out.nrows() == n
        && geom.nrows() == ns
        && state.nrows() == ns
        && cand_start
            .last()
            .is_some_and(|&c| c as usize == cands.len())
        && slot_start.last().is_some_and(|&s| s as usize == ns)
        && cand_start.windows(2).all(|w| w[0] <= w[1])
        && slot_start.windows(2).all(|w| w[0] <= w[1])
        && (n == 0 || (fresh.ncols() == nf && out.ncols() == 9 && keys.ncols() == 2))
        && (ns == 0 || (feat.ncols() == 2 && geom.ncols() == 7 && state.ncols() == nf));
    let bad = |what: &str| Error::File {
        path: path.into(),
        message: format!("mesh_walls/contacts/{}: {what}", L::NAME),
    };
    if !shapes_ok {
        return Err(bad("inconsistent shapes"));
    }
    for k in 0..n {
        let (i, mk) = (keys[[k, 0]] as usize, keys[[k, 1]] as usize);
        if i >= n_balls || mk >= sizes.len() {
            return Err(bad(&format!(
                "pair {k} names ball index {i} / mesh {mk}: out of range"
            )));
        }
        let [nt, ne, nv] = sizes[mk];
        let r = cand_start[k] as usize..cand_start[k + 1] as usize;
        if cands[r].iter().any(|&t| t as usize >= nt) {
            return Err(bad(&format!("pair {k}: a candidate triangle is >= {nt}")));
        }
        for s in slot_start[k] as usize..slot_start[k + 1] as usize {
            let lim = [nt, ne, nv]
                .get(feat[[s, 0]] as usize)
                .copied()
                .unwrap_or(0);
            if feat[[s, 1]] as usize >= lim {
                return Err(bad(&format!(
                    "contact {s}: feature {:?} out of range",
                    feat.row(s)
                )));
            }
        }
    }
    let mut a = MeshContactArray::<L> {
        keys: keys.rows().into_iter().map(|r| (r[0], r[1])).collect(),
        entry,
        fresh: fresh
            .rows()
            .into_iter()
            .map(|r| L::unpack(&r.to_vec()))
            .collect(),
        cands: Lists {
            start: cand_start,
            items: cands,
        },
        slots: Vec::with_capacity(n),
        reach: Default::default(),
    };
    for k in 0..n {
        let mut sl = Vec::new();
        for s in slot_start[k] as usize..slot_start[k + 1] as usize {
            let id = feat[[s, 1]];
            let feature = match feat[[s, 0]] {
                0 => MeshFeature::Face(id),
                1 => MeshFeature::Edge(id),
                _ => MeshFeature::Vertex(id),
            };
            let gm = geom.row(s);
            sl.push(MeshSlot {
                feature,
                point: [gm[0], gm[1], gm[2]],
                normal: [gm[3], gm[4], gm[5]],
                gap: gm[6],
                state: L::unpack(&state.row(s).to_vec()),
            });
        }
        a.slots.push(sl);
    }
    let outs = out
        .rows()
        .into_iter()
        .map(|r| ContactOut {
            force: Vec3::new(r[0], r[1], r[2]),
            moment1: Vec3::new(r[3], r[4], r[5]),
            moment2: Vec3::new(r[6], r[7], r[8]),
        })
        .collect();
    Ok((a, outs))
}
