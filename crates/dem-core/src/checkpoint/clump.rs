//! Clumps in checkpoints (group `clumps`, absent when a model has none, so files written before
//! clumps existed read as models without them):
//!
//! - attribute `issued` (clump ids issued so far);
//! - `id` (n), `fixity` (n, the bits of [`crate::Fixity`]);
//! - `body` (n × 20): position (3), velocity (3), orientation as the unit quaternion i, j, k, w
//!   (4), spin (3), angular momentum (3), mass (1), principal moments (3) — velocity, spin and
//!   angular momentum at the half step, all as stored, so a restart is bitwise;
//! - `pebble_start` (n + 1) and, per pebble in template order, `pebble_id` (ball id),
//!   `pebble_offset` (centre relative to the centre of mass, principal frame, × 3) and
//!   `pebble_radius`.
//!
//! The pebbles themselves are balls, stored with the balls.

use super::h5err;
use crate::body::Fixity;
use crate::clump::ClumpBody;
use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::model::Model;
use nalgebra::{Quaternion, UnitQuaternion};
use ndarray::Array2;
use std::path::Path;

const BODY: usize = 20;

fn err(e: impl std::fmt::Display) -> hdf5::Error {
    hdf5::Error::from(e.to_string())
}

/// Writes the clumps; nothing when the model has none.
pub(super) fn write(m: &Model, g: &hdf5::Group) -> hdf5::Result<()> {
    let c = &m.clumps;
    if c.is_empty() && c.issued == 0 {
        return Ok(());
    }
    let cg = g.create_group("clumps")?;
    cg.new_attr::<u64>()
        .create("issued")?
        .write_scalar(&c.issued)?;
    cg.new_dataset_builder().with_data(&c.id[..]).create("id")?;
    let fix: Vec<u8> = c.bodies.iter().map(|b| b.fixity().0).collect();
    cg.new_dataset_builder()
        .with_data(&fix[..])
        .create("fixity")?;
    let mut body = Vec::with_capacity(c.len() * BODY);
    let (mut start, mut ids) = (vec![0u64], Vec::<u64>::new());
    let (mut offsets, mut radii) = (Vec::<f64>::new(), Vec::<f64>::new());
    for (k, b) in c.bodies.iter().enumerate() {
        let q = b.orientation().into_inner().coords;
        body.extend(b.position().iter());
        body.extend(b.velocity().iter());
        body.extend([q.x, q.y, q.z, q.w]);
        body.extend(b.spin().iter());
        body.extend(b.angular_momentum().iter());
        body.push(b.mass());
        body.extend(b.principal_inertia().iter());
        ids.extend_from_slice(&c.pebbles[k]);
        for o in b.offsets() {
            offsets.extend(o.iter());
        }
        radii.extend_from_slice(b.pebble_radii());
        start.push(ids.len() as u64);
    }
    let body = Array2::from_shape_vec((c.len(), BODY), body).map_err(err)?;
    cg.new_dataset_builder().with_data(&body).create("body")?;
    cg.new_dataset_builder()
        .with_data(&start[..])
        .create("pebble_start")?;
    cg.new_dataset_builder()
        .with_data(&ids[..])
        .create("pebble_id")?;
    let offsets = Array2::from_shape_vec((radii.len(), 3), offsets).map_err(err)?;
    cg.new_dataset_builder()
        .with_data(&offsets)
        .create("pebble_offset")?;
    cg.new_dataset_builder()
        .with_data(&radii[..])
        .create("pebble_radius")?;
    Ok(())
}

/// Reads the clumps into `m` (whose balls are read already); the ball store's `clump` column is
/// derived afterwards by `rebuild_id_index`.
pub(super) fn read(m: &mut Model, g: &hdf5::Group, path: &Path) -> Result<()> {
    let e = h5err(path);
    let bad = |what: &str, msg: String| Error::File {
        path: path.to_path_buf(),
        message: format!("clumps/{what}: {msg}"),
    };
    m.balls.clump = vec![crate::body::NO_CLUMP; m.balls.len()];
    let Ok(cg) = g.group("clumps") else {
        return Ok(());
    };
    let issued: u64 = cg
        .attr("issued")
        .and_then(|a| a.read_scalar())
        .map_err(&e)?;
    let id: Vec<u64> = cg.dataset("id").and_then(|d| d.read_raw()).map_err(&e)?;
    let n = id.len();
    let fix: Vec<u8> = cg
        .dataset("fixity")
        .and_then(|d| d.read_raw())
        .map_err(&e)?;
    let body = cg
        .dataset("body")
        .and_then(|d| d.read_2d::<f64>())
        .map_err(&e)?;
    let start: Vec<u64> = cg
        .dataset("pebble_start")
        .and_then(|d| d.read_raw())
        .map_err(&e)?;
    let pid: Vec<u64> = cg
        .dataset("pebble_id")
        .and_then(|d| d.read_raw())
        .map_err(&e)?;
    let off = cg
        .dataset("pebble_offset")
        .and_then(|d| d.read_2d::<f64>())
        .map_err(&e)?;
    let rad: Vec<f64> = cg
        .dataset("pebble_radius")
        .and_then(|d| d.read_raw())
        .map_err(&e)?;
    let np = pid.len();
    if fix.len() != n || body.nrows() != n || start.len() != n + 1 {
        return Err(bad(
            "body",
            format!(
                "{} fixities, {} bodies, {} starts for {n} clumps",
                fix.len(),
                body.nrows(),
                start.len()
            ),
        ));
    }
    if n > 0 && body.ncols() != BODY {
        return Err(bad(
            "body",
            format!("{} columns, expected {BODY}", body.ncols()),
        ));
    }
    if off.nrows() != np || rad.len() != np || (np > 0 && off.ncols() != 3) {
        return Err(bad(
            "pebble_offset",
            format!(
                "{} offsets, {} radii for {np} pebbles",
                off.nrows(),
                rad.len()
            ),
        ));
    }
    if start.first() != Some(&0)
        || start.last().copied() != Some(np as u64)
        || start.windows(2).any(|w| w[0] >= w[1])
    {
        return Err(bad(
            "pebble_start",
            "not increasing from 0 to the pebble count".into(),
        ));
    }
    let c = &mut m.clumps;
    c.issued = issued;
    c.id = id;
    c.bodies.clear();
    c.pebbles.clear();
    for k in 0..n {
        let r = body.row(k);
        let v = |a: usize| Vec3::new(r[a], r[a + 1], r[a + 2]);
        let q = UnitQuaternion::new_unchecked(Quaternion::new(r[9], r[6], r[7], r[8]));
        let (s, t) = (start[k] as usize, start[k + 1] as usize);
        let offsets = (s..t)
            .map(|p| Vec3::new(off[[p, 0]], off[[p, 1]], off[[p, 2]]))
            .collect();
        c.bodies.push(ClumpBody::from_parts(
            v(0),
            v(3),
            q,
            v(10),
            v(13),
            r[16],
            v(17),
            Fixity(fix[k]),
            offsets,
            rad[s..t].to_vec(),
        ));
        c.pebbles.push(pid[s..t].to_vec());
    }
    let balls: std::collections::HashSet<u64> = m.balls.id.iter().copied().collect();
    let mut seen = std::collections::HashSet::new();
    for p in &pid {
        if !balls.contains(p) || !seen.insert(*p) {
            return Err(bad(
                "pebble_id",
                format!("ball id {p} is not a ball of the checkpoint, or is a pebble twice"),
            ));
        }
    }
    Ok(())
}
