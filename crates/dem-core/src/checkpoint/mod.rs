//! HDF5 checkpoints: the full state of a model (balls, walls, contacts with their history,
//! bonds, servos, generator state, cycle counter), readable with h5py. A restart continues
//! bitwise identically.
//!
//! Layout (under the root of a checkpoint file, or under any group of a results file):
//! - attributes `format = "pavegrid-checkpoint"`, `version`, `cycle`, `time`, `time_step`, and
//!   JSON strings `params`, `assignment_table`, `walls`, `servos`, `groups`, `energy`,
//!   `history_items`;
//! - `balls/` one dataset per column (`id`, `position` (n×3), `velocity`, `spin`, `force`,
//!   `moment`, `applied_force`, `applied_moment`, `radius`, `density`, `mass`, `inertia`,
//!   `inertial_mass`, `inertial_inertia`, `fixity`, `group`, `position_at_build`);
//! - `contacts/<model>_<ball_ball|ball_wall>/` with `keys` (m×2), `entry`, `state` (m×k, the
//!   column names in its attribute `fields`) and `output` (m×9: force on end 2, moments on ends 1
//!   and 2);
//! - `history` (rows × columns, labels in its attribute `labels`), `rng_state`, `wall_loads`;
//! - `mesh_walls/` and `clumps/` when the model has them (see `mesh.rs`, `clump.rs`).
//!
//! Writes go to a temporary file that is renamed into place, so a failed write never damages an
//! earlier checkpoint.

use crate::body::Fixity;
use crate::contact::{ContactArray, ContactOut};
use crate::contact_model::ContactLaw;
use crate::error::{Error, Result};
use crate::for_each_contact_array;
use crate::for_each_contact_array_ref;
use crate::math::Vec3;
use crate::model::Model;
use hdf5::types::VarLenUnicode;

mod clump;
mod mesh;
use std::path::Path;

const FORMAT: &str = "pavegrid-checkpoint";
const VERSION: u32 = 2;

fn h5err(path: &Path) -> impl Fn(hdf5::Error) -> Error + '_ {
    move |e| Error::File {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn vec3_rows(v: &[Vec3]) -> ndarray::Array2<f64> {
    let mut a = ndarray::Array2::<f64>::zeros((v.len(), 3));
    for (i, x) in v.iter().enumerate() {
        a[[i, 0]] = x.x;
        a[[i, 1]] = x.y;
        a[[i, 2]] = x.z;
    }
    a
}

fn rows_vec3(a: &ndarray::Array2<f64>) -> Vec<Vec3> {
    (0..a.nrows())
        .map(|i| Vec3::new(a[[i, 0]], a[[i, 1]], a[[i, 2]]))
        .collect()
}

fn str_attr(g: &hdf5::Group, name: &str, s: &str) -> hdf5::Result<()> {
    let v: VarLenUnicode = s.parse().map_err(|e| hdf5::Error::from(format!("{e:?}")))?;
    g.new_attr::<VarLenUnicode>().create(name)?.write_scalar(&v)
}

fn read_str_attr(g: &hdf5::Group, name: &str) -> hdf5::Result<String> {
    let v: VarLenUnicode = g.attr(name)?.read_scalar()?;
    Ok(v.as_str().to_string())
}

pub(super) fn json<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "null".into())
}

fn array_name(law: &str, bb: bool) -> String {
    format!("{law}_{}", if bb { "ball_ball" } else { "ball_wall" })
}

impl Model {
    /// Writes a checkpoint file at `path` (atomically).
    pub fn save(&self, path: &Path) -> Result<()> {
        let tmp = crate::tmp_path(path);
        let res = (|| -> Result<()> {
            let f = hdf5::File::create(&tmp).map_err(h5err(path))?;
            self.write_checkpoint(&f).map_err(h5err(path))?;
            f.close().map_err(h5err(path))?;
            Ok(())
        })();
        if let Err(e) = res {
            let _ = std::fs::remove_file(&tmp);
            return Err(e);
        }
        std::fs::rename(&tmp, path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })
    }

    /// Reads a checkpoint file.
    pub fn load(path: &Path) -> Result<Model> {
        if !path.exists() {
            return Err(Error::Io {
                path: path.to_path_buf(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
            });
        }
        let f = hdf5::File::open(path).map_err(h5err(path))?;
        let g = if f.attr("format").is_ok() {
            f.as_group().map_err(h5err(path))?
        } else {
            f.group("checkpoint").map_err(|_| Error::File {
                path: path.to_path_buf(),
                message:
                    "not a pavegrid checkpoint (no `format` attribute and no `checkpoint` group)"
                        .into(),
            })?
        };
        Model::read_checkpoint(&g, path)
    }

    /// Writes the checkpoint into an HDF5 group.
    #[allow(unused_assignments)] // the last array of `for_each_contact_array!` advances offsets nobody reads
    pub fn write_checkpoint(&self, g: &hdf5::Group) -> hdf5::Result<()> {
        str_attr(g, "format", FORMAT)?;
        g.new_attr::<u32>()
            .create("version")?
            .write_scalar(&VERSION)?;
        g.new_attr::<u64>()
            .create("cycle")?
            .write_scalar(&self.cycle)?;
        g.new_attr::<f64>()
            .create("time")?
            .write_scalar(&self.time)?;
        g.new_attr::<f64>()
            .create("time_step")?
            .write_scalar(&self.dt)?;
        g.new_attr::<f64>()
            .create("previous_time_step")?
            .write_scalar(&self.prev_dt)?;
        g.new_attr::<u64>()
            .create("next_id")?
            .write_scalar(&self.next_id)?;
        g.new_attr::<f64>()
            .create("ke_checked")?
            .write_scalar(&self.ke_checked)?;
        g.new_attr::<u64>()
            .create("rebuilds")?
            .write_scalar(&self.detect.rebuilds)?;
        g.new_attr::<f64>()
            .create("skin")?
            .write_scalar(&self.detect.skin)?;
        g.new_attr::<f64>()
            .create("wall_moved")?
            .write_scalar(&self.detect.wall_moved)?;
        g.new_attr::<f64>()
            .create("dt_limit")?
            .write_scalar(&self.dt_limit.0)?;
        g.new_attr::<u64>()
            .create("dt_limit_ball")?
            .write_scalar(&self.dt_limit.1)?;
        let flags: u8 = self.changes.checkpoint_bits();
        g.new_attr::<u8>().create("flags")?.write_scalar(&flags)?;
        str_attr(g, "params", &json(&self.params))?;
        str_attr(g, "assignment_table", &json(&self.table))?;
        str_attr(g, "walls", &json(&self.walls))?;
        str_attr(g, "servos", &json(&self.servos))?;
        str_attr(g, "group_damping", &json(&self.group_damping))?;
        str_attr(g, "groups", &json(&self.groups))?;
        str_attr(g, "energy", &json(&self.energy))?;
        str_attr(g, "history_items", &json(&self.history.items))?;
        g.new_attr::<u64>()
            .create("history_every")?
            .write_scalar(&self.history.every)?;
        g.new_dataset_builder()
            .with_data(&self.rng.state())
            .create("rng_state")?;

        let b = &self.balls;
        let bg = g.create_group("balls")?;
        bg.new_dataset_builder().with_data(&b.id).create("id")?;
        // Columns that hold only their defaults are kept empty in memory and written in full
        // (the format does not change).
        let zeros = || vec![Vec3::zeros(); b.len()];
        let (af, am) = if b.applied_force.is_empty() {
            (zeros(), zeros())
        } else {
            (Vec::new(), Vec::new())
        };
        let (af, am) = if b.applied_force.is_empty() {
            (&af, &am)
        } else {
            (&b.applied_force, &b.applied_moment)
        };
        let (im, ii) = b.inertial_columns();
        for (name, col) in [
            ("position", &b.pos),
            ("velocity", &b.vel),
            ("spin", &b.spin),
            ("force", &b.force),
            ("moment", &b.moment),
            ("applied_force", af),
            ("applied_moment", am),
            ("position_at_build", &self.detect.pos_at_build),
        ] {
            bg.new_dataset_builder()
                .with_data(&vec3_rows(col))
                .create(name)?;
        }
        for (name, col) in [
            ("radius", &b.radius[..]),
            ("density", &b.density),
            ("mass", &b.mass),
            ("inertia", &b.inertia),
            ("inertial_mass", im),
            ("inertial_inertia", ii),
        ] {
            bg.new_dataset_builder().with_data(col).create(name)?;
        }
        let fix: Vec<u8> = b.fix.iter().map(|f| f.0).collect();
        bg.new_dataset_builder().with_data(&fix).create("fixity")?;
        bg.new_dataset_builder()
            .with_data(&b.group)
            .create("group")?;

        let cg = g.create_group("contacts")?;
        let mut off = 0usize;
        let mut err: Option<hdf5::Error> = None;
        for_each_contact_array_ref!(self.contacts, |a, bb, L| {
            if err.is_none()
                && let Err(e) = write_array::<L>(
                    &cg,
                    &array_name(L::NAME, bb),
                    a,
                    &self.out[off..off + a.len()],
                )
            {
                err = Some(e);
            }
            off += a.len();
        });
        if let Some(e) = err {
            return Err(e);
        }
        mesh::write(self, g, &self.out[off..])?;
        clump::write(self, g)?;
        let nw = self.walls.len();
        let mut wl = ndarray::Array2::<f64>::zeros((nw, 7));
        for w in 0..nw {
            let l = self.wall_loads.get(w).copied().unwrap_or_default();
            let f = l.force;
            wl[[w, 0]] = f.x;
            wl[[w, 1]] = f.y;
            wl[[w, 2]] = f.z;
            wl[[w, 3]] = l.normal_force;
            wl[[w, 4]] = l.kn;
            wl[[w, 5]] = l.contacts as f64;
            wl[[w, 6]] = l.power;
        }
        g.new_dataset_builder()
            .with_data(&wl)
            .create("wall_loads")?;
        let h = &self.history;
        let cols = h.items.len();
        let mut ha = ndarray::Array2::<f64>::zeros((h.rows.len(), cols));
        for (r, row) in h.rows.iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                ha[[r, c]] = *v;
            }
        }
        let hd = g.new_dataset_builder().with_data(&ha).create("history")?;
        let labels: Vec<VarLenUnicode> = h.labels().iter().filter_map(|s| s.parse().ok()).collect();
        hd.new_attr_builder().with_data(&labels).create("labels")?;
        Ok(())
    }

    /// Reads a checkpoint from an HDF5 group (`path` names the file in errors).
    pub fn read_checkpoint(g: &hdf5::Group, path: &Path) -> Result<Model> {
        let e = h5err(path);
        let fmt = read_str_attr(g, "format").map_err(&e)?;
        if fmt != FORMAT {
            return Err(Error::File {
                path: path.into(),
                message: format!("format `{fmt}` is not `{FORMAT}`"),
            });
        }
        let version: u32 = g
            .attr("version")
            .and_then(|a| a.read_scalar())
            .map_err(&e)?;
        if version != VERSION {
            return Err(Error::File {
                path: path.into(),
                message: format!("checkpoint version {version}, this program reads {VERSION}"),
            });
        }
        let bad = |what: &str, m: String| Error::File {
            path: path.into(),
            message: format!("{what}: {m}"),
        };
        let from_json = |name: &str| -> Result<String> { read_str_attr(g, name).map_err(&e) };
        let params = serde_json::from_str(&from_json("params")?)
            .map_err(|x| bad("params", x.to_string()))?;
        let mut m = Model::new(params)?;
        let sc = |name: &str| -> Result<f64> {
            g.attr(name)
                .and_then(|a| a.read_scalar::<f64>())
                .map_err(&e)
        };
        let su = |name: &str| -> Result<u64> {
            g.attr(name)
                .and_then(|a| a.read_scalar::<u64>())
                .map_err(&e)
        };
        m.cycle = su("cycle")?;
        m.time = sc("time")?;
        m.dt = sc("time_step")?;
        m.prev_dt = sc("previous_time_step")?;
        m.next_id = su("next_id")?;
        m.ke_checked = sc("ke_checked")?;
        m.detect.rebuilds = su("rebuilds")?;
        m.detect.skin = sc("skin")?;
        m.detect.wall_moved = sc("wall_moved")?;
        m.dt_limit = (sc("dt_limit")?, su("dt_limit_ball")?);
        let flags: u8 = g.attr("flags").and_then(|a| a.read_scalar()).map_err(&e)?;
        m.table = serde_json::from_str(&from_json("assignment_table")?)
            .map_err(|x| bad("assignment_table", x.to_string()))?;
        m.walls =
            serde_json::from_str(&from_json("walls")?).map_err(|x| bad("walls", x.to_string()))?;
        m.servos = serde_json::from_str(&from_json("servos")?)
            .map_err(|x| bad("servos", x.to_string()))?;
        m.group_damping = serde_json::from_str(&from_json("group_damping")?)
            .map_err(|x| bad("group_damping", x.to_string()))?;
        m.groups = serde_json::from_str(&from_json("groups")?)
            .map_err(|x| bad("groups", x.to_string()))?;
        m.energy = serde_json::from_str(&from_json("energy")?)
            .map_err(|x| bad("energy", x.to_string()))?;
        m.history.items = serde_json::from_str(&from_json("history_items")?)
            .map_err(|x| bad("history_items", x.to_string()))?;
        m.history.every = su("history_every")?;
        let rs: Vec<u64> = g
            .dataset("rng_state")
            .and_then(|d| d.read_raw())
            .map_err(&e)?;
        if rs.len() != 4 {
            return Err(bad("rng_state", format!("{} values, expected 4", rs.len())));
        }
        m.rng = crate::rng::Rng::from_state([rs[0], rs[1], rs[2], rs[3]]);

        let bg = g.group("balls").map_err(&e)?;
        let v3c = |name: &str| -> Result<Vec<Vec3>> {
            Ok(rows_vec3(
                &bg.dataset(name)
                    .and_then(|d| d.read_2d::<f64>())
                    .map_err(&e)?,
            ))
        };
        let f64c = |name: &str| -> Result<Vec<f64>> {
            bg.dataset(name)
                .and_then(|d| d.read_raw::<f64>())
                .map_err(&e)
        };
        let b = &mut m.balls;
        b.id = bg.dataset("id").and_then(|d| d.read_raw()).map_err(&e)?;
        let n = b.id.len();
        b.pos = v3c("position")?;
        b.vel = v3c("velocity")?;
        b.spin = v3c("spin")?;
        b.force = v3c("force")?;
        b.moment = v3c("moment")?;
        b.applied_force = v3c("applied_force")?;
        b.applied_moment = v3c("applied_moment")?;
        b.radius = f64c("radius")?;
        b.density = f64c("density")?;
        b.mass = f64c("mass")?;
        b.inertia = f64c("inertia")?;
        b.inertial_mass = f64c("inertial_mass")?;
        b.inertial_inertia = f64c("inertial_inertia")?;
        let fix: Vec<u8> = bg
            .dataset("fixity")
            .and_then(|d| d.read_raw())
            .map_err(&e)?;
        b.fix = fix.into_iter().map(Fixity).collect();
        b.group = bg.dataset("group").and_then(|d| d.read_raw()).map_err(&e)?;
        m.detect.pos_at_build = v3c("position_at_build")?;
        for (name, len) in [
            ("position", b.pos.len()),
            ("velocity", b.vel.len()),
            ("spin", b.spin.len()),
            ("radius", b.radius.len()),
            ("mass", b.mass.len()),
            ("fixity", b.fix.len()),
            ("group", b.group.len()),
            ("position_at_build", m.detect.pos_at_build.len()),
            ("applied_force", b.applied_force.len()),
            ("applied_moment", b.applied_moment.len()),
            ("inertial_mass", b.inertial_mass.len()),
            ("inertial_inertia", b.inertial_inertia.len()),
        ] {
            if len != n {
                return Err(bad(
                    &format!("balls/{name}"),
                    format!("{len} rows, expected {n}"),
                ));
            }
        }
        // Columns that hold only their defaults are kept empty in memory.
        m.balls.drop_default_columns();
        let cg = g.group("contacts").map_err(&e)?;
        let mut outs: Vec<ContactOut> = Vec::new();
        let mut err: Option<Error> = None;
        for_each_contact_array!(m.contacts, |a, bb, L| {
            if err.is_none() {
                match read_array::<L>(&cg, &array_name(L::NAME, bb), path) {
                    Ok((arr, o)) => {
                        *a = arr;
                        outs.extend(o);
                    }
                    Err(x) => err = Some(x),
                }
            }
        });
        if let Some(x) = err {
            return Err(x);
        }
        let wl = g
            .dataset("wall_loads")
            .and_then(|d| d.read_2d::<f64>())
            .map_err(&e)?;
        let nw = m.walls.len();
        if wl.nrows() != nw {
            return Err(bad(
                "wall_loads",
                format!("{} rows, expected {nw}", wl.nrows()),
            ));
        }
        if nw > 0 && wl.ncols() < 7 {
            return Err(bad(
                "wall_loads",
                format!("{} columns, expected 7", wl.ncols()),
            ));
        }
        m.wall_loads = (0..nw)
            .map(|w| crate::contact::WallAcc {
                force: Vec3::new(wl[[w, 0]], wl[[w, 1]], wl[[w, 2]]),
                normal_force: wl[[w, 3]],
                kn: wl[[w, 4]],
                contacts: wl[[w, 5]] as u32,
                power: wl[[w, 6]],
            })
            .collect();
        let hist = g
            .dataset("history")
            .and_then(|d| d.read_2d::<f64>())
            .map_err(&e)?;
        m.history.rows = hist.rows().into_iter().map(|r| r.to_vec()).collect();

        outs.extend(mesh::read(&mut m, g, path)?);
        clump::read(&mut m, g, path)?;
        m.rebuild_id_index();
        m.after_contacts_changed();
        m.out = outs;
        m.changes = crate::model::Changes::from_checkpoint_bits(flags);
        Ok(m)
    }
}

fn write_array<L: ContactLaw>(
    cg: &hdf5::Group,
    name: &str,
    a: &ContactArray<L>,
    out: &[ContactOut],
) -> hdf5::Result<()> {
    let g = cg.create_group(name)?;
    let m = a.len();
    let mut keys = ndarray::Array2::<u32>::zeros((m, 2));
    for (c, k) in a.keys.iter().enumerate() {
        keys[[c, 0]] = k.0;
        keys[[c, 1]] = k.1;
    }
    g.new_dataset_builder().with_data(&keys).create("keys")?;
    g.new_dataset_builder()
        .with_data(&a.entry)
        .create("entry")?;
    let nf = L::COLUMNS.len();
    let mut flat = Vec::with_capacity(m * nf);
    for s in &a.state {
        L::pack(s, &mut flat);
    }
    let st = ndarray::Array2::from_shape_vec((m, nf), flat)
        .map_err(|e| hdf5::Error::from(e.to_string()))?;
    let ds = g.new_dataset_builder().with_data(&st).create("state")?;
    let fields: Vec<VarLenUnicode> = L::COLUMNS
        .iter()
        .filter_map(|c| c.name.parse().ok())
        .collect();
    ds.new_attr_builder().with_data(&fields).create("fields")?;
    let mut o = ndarray::Array2::<f64>::zeros((m, 9));
    for (c, x) in out.iter().enumerate() {
        for k in 0..3 {
            o[[c, k]] = x.force[k];
            o[[c, 3 + k]] = x.moment1[k];
            o[[c, 6 + k]] = x.moment2[k];
        }
    }
    g.new_dataset_builder().with_data(&o).create("output")?;
    Ok(())
}

type ReadArray<L> = (ContactArray<L>, Vec<ContactOut>);

fn read_array<L: ContactLaw>(cg: &hdf5::Group, name: &str, path: &Path) -> Result<ReadArray<L>> {
    let e = h5err(path);
    let g = cg.group(name).map_err(&e)?;
    let keys = g
        .dataset("keys")
        .and_then(|d| d.read_2d::<u32>())
        .map_err(&e)?;
    let entry: Vec<u32> = g.dataset("entry").and_then(|d| d.read_raw()).map_err(&e)?;
    let st = g
        .dataset("state")
        .and_then(|d| d.read_2d::<f64>())
        .map_err(&e)?;
    let o = g
        .dataset("output")
        .and_then(|d| d.read_2d::<f64>())
        .map_err(&e)?;
    let m = keys.nrows();
    let nf = L::COLUMNS.len();
    if entry.len() != m
        || st.nrows() != m
        || o.nrows() != m
        || (m > 0 && (st.ncols() != nf || o.ncols() != 9))
    {
        return Err(Error::File {
            path: path.into(),
            message: format!("contacts/{name}: inconsistent shapes"),
        });
    }
    let mut arr = ContactArray::<L>::default();
    let mut outs = Vec::with_capacity(m);
    for c in 0..m {
        arr.keys.push((keys[[c, 0]], keys[[c, 1]]));
        let row: Vec<f64> = st.row(c).to_vec();
        arr.state.push(L::unpack(&row));
        outs.push(ContactOut {
            force: Vec3::new(o[[c, 0]], o[[c, 1]], o[[c, 2]]),
            moment1: Vec3::new(o[[c, 3]], o[[c, 4]], o[[c, 5]]),
            moment2: Vec3::new(o[[c, 6]], o[[c, 7]], o[[c, 8]]),
        });
    }
    arr.entry = entry;
    Ok((arr, outs))
}

/// A human-readable summary of what an HDF5 file written by pavegrid holds (for `pavegrid info`).
pub fn describe(path: &Path) -> Result<String> {
    let e = h5err(path);
    if !path.exists() {
        return Err(Error::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        });
    }
    let f = hdf5::File::open(path).map_err(&e)?;
    let mut s = format!("{}\n", path.display());
    fn walk(g: &hdf5::Group, indent: usize, s: &mut String) -> hdf5::Result<()> {
        let pad = "  ".repeat(indent);
        for a in g.attr_names()? {
            let attr = g.attr(&a)?;
            let val = if let Ok(v) = attr.read_scalar::<VarLenUnicode>() {
                let t = v.as_str();
                if t.len() > 80 {
                    format!(
                        "\"{}…\" ({} chars)",
                        &t[..t.char_indices().nth(77).map(|x| x.0).unwrap_or(t.len())],
                        t.len()
                    )
                } else {
                    format!("\"{t}\"")
                }
            } else if let Ok(v) = attr.read_scalar::<f64>() {
                format!("{v}")
            } else if let Ok(v) = attr.read_scalar::<u64>() {
                format!("{v}")
            } else {
                format!("shape {:?}", attr.shape())
            };
            s.push_str(&format!("{pad}@{a} = {val}\n"));
        }
        for name in g.member_names()? {
            if let Ok(sub) = g.group(&name) {
                s.push_str(&format!("{pad}{name}/\n"));
                walk(&sub, indent + 1, s)?;
            } else if let Ok(d) = g.dataset(&name) {
                s.push_str(&format!("{pad}{name}  shape {:?}\n", d.shape()));
            }
        }
        Ok(())
    }
    walk(&f, 0, &mut s).map_err(&e)?;
    Ok(s)
}

/// A numeric table for a results file: column labels and rows.
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Dataset name.
    pub name: String,
    /// Column labels (stored in the dataset's `labels` attribute).
    pub labels: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<f64>>,
}

/// Writes a results file (atomically): string attributes at the root (inputs, summaries as
/// JSON), numeric tables as datasets, the model's history as `history`, and the model's full
/// state under the group `checkpoint` (so `Model::load` reads the file too).
pub fn write_results(
    path: &Path,
    model: &Model,
    attributes: &[(String, String)],
    tables: &[Table],
) -> Result<()> {
    let tmp = crate::tmp_path(path);
    let res = (|| -> hdf5::Result<()> {
        let f = hdf5::File::create(&tmp)?;
        for (k, v) in attributes {
            str_attr(&f, k, v)?;
        }
        for t in tables {
            let cols = t.labels.len();
            let mut a = ndarray::Array2::<f64>::zeros((t.rows.len(), cols));
            for (r, row) in t.rows.iter().enumerate() {
                for (c, v) in row.iter().enumerate().take(cols) {
                    a[[r, c]] = *v;
                }
            }
            let d = f
                .new_dataset_builder()
                .with_data(&a)
                .create(t.name.as_str())?;
            let labels: Vec<VarLenUnicode> =
                t.labels.iter().filter_map(|s| s.parse().ok()).collect();
            d.new_attr_builder().with_data(&labels).create("labels")?;
        }
        let g = f.create_group("checkpoint")?;
        model.write_checkpoint(&g)?;
        f.close()
    })();
    if let Err(e) = res {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::File {
            path: path.to_path_buf(),
            message: e.to_string(),
        });
    }
    std::fs::rename(&tmp, path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })
}

/// Reads a string attribute at the root of a results file written by [`write_results`] (the
/// inputs and summaries a crate stores there), or `None` when the file has no such attribute.
///
/// # Errors
/// [`Error::Io`] when the file does not exist, [`Error::File`] when it is not HDF5 or the
/// attribute is not a string.
pub fn read_attribute(path: &Path, name: &str) -> Result<Option<String>> {
    if !path.exists() {
        return Err(Error::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        });
    }
    let f = hdf5::File::open(path).map_err(h5err(path))?;
    if f.attr(name).is_err() {
        return Ok(None);
    }
    let g = f.as_group().map_err(h5err(path))?;
    read_str_attr(&g, name).map(Some).map_err(h5err(path))
}

/// Reads a numeric table written by [`write_results`] (a 2-D dataset at the root with its
/// `labels` attribute), or `None` when the file has no dataset of that name.
///
/// # Errors
/// [`Error::Io`] when the file does not exist, [`Error::File`] when it is not HDF5 or the
/// dataset is not a labelled 2-D table of numbers.
pub fn read_table(path: &Path, name: &str) -> Result<Option<Table>> {
    if !path.exists() {
        return Err(Error::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        });
    }
    let f = hdf5::File::open(path).map_err(h5err(path))?;
    let Ok(d) = f.dataset(name) else {
        return Ok(None);
    };
    let a: ndarray::Array2<f64> = d.read_2d().map_err(h5err(path))?;
    let labels: Vec<VarLenUnicode> = d
        .attr("labels")
        .and_then(|l| l.read_raw())
        .map_err(h5err(path))?;
    let labels: Vec<String> = labels.iter().map(|s| s.as_str().to_string()).collect();
    if labels.len() != a.ncols() {
        return Err(Error::File {
            path: path.to_path_buf(),
            message: format!(
                "dataset `{name}`: {} labels for {} columns",
                labels.len(),
                a.ncols()
            ),
        });
    }
    Ok(Some(Table {
        name: name.to_string(),
        labels,
        rows: a.rows().into_iter().map(|r| r.to_vec()).collect(),
    }))
}
