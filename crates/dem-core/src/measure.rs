//! Measurement: measurement spheres (average stress, porosity, coordination number), energies,
//! and the unbalanced-force ratio.

use crate::contact::sort_key;
use crate::contact_model::ContactLaw;
pub use crate::energy::{Energies, EnergyReport};
use crate::error::{Result, check_finite3, check_positive};
use crate::for_each_contact_array_ref;
use crate::math::{Mat3, Vec3, v3};
use crate::model::{Model, det_sum};
use serde::{Deserialize, Serialize};

/// What a measurement sphere reports.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Measurement {
    /// Average stress tensor (Pa), tension positive: σ = −(1/V) Σ F⁽ᶜ⁾ ⊗ L⁽ᶜ⁾ over the
    /// ball-ball contacts whose contact point lies inside the sphere (L: branch vector from end 1
    /// to end 2, F: force on end 2).
    pub stress: [[f64; 3]; 3],
    /// Porosity: 1 − (volume of balls inside the sphere, by exact sphere-sphere intersection) / V.
    /// A pebble's part counts × its clump's union volume / the sum of its pebbles' volumes: exact
    /// for a clump wholly inside or outside the sphere; a clump cut by the sphere's surface
    /// shares its overlaps out in proportion to the pebbles' parts inside.
    pub porosity: f64,
    /// Coordination number: active contacts per ball over the balls whose centres are inside.
    pub coordination: f64,
    /// Balls whose centres are inside.
    pub balls: usize,
    /// Active ball-ball contacts whose contact point is inside.
    pub contacts: usize,
}

/// Volume of the intersection of two spheres of radii `r` and `big_r` whose centres are `d`
/// apart (exact lens volume).
pub fn sphere_intersection_volume(r: f64, big_r: f64, d: f64) -> f64 {
    use std::f64::consts::PI;
    if d >= r + big_r {
        return 0.0;
    }
    let small = r.min(big_r);
    if d <= (r - big_r).abs() {
        return 4.0 / 3.0 * PI * small.powi(3);
    }
    let s = r + big_r - d;
    PI * s
        * s
        * (d * d + 2.0 * d * r - 3.0 * r * r + 2.0 * d * big_r + 6.0 * r * big_r
            - 3.0 * big_r * big_r)
        / (12.0 * d)
}

impl Model {
    /// Measures inside the sphere of `center` (m) and `radius` (m).
    #[allow(unused_assignments)] // the last array of `for_each_contact_array!` advances offsets nobody reads
    pub fn measure(&self, center: [f64; 3], radius: f64) -> Result<Measurement> {
        check_finite3("measure.center", center)?;
        check_positive("measure.radius", radius)?;
        let c = v3(center);
        let b = &self.balls;
        let vol = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        let shares = self.clump_volume_shares();
        let solid = det_sum(b.len(), |i| {
            let v = sphere_intersection_volume(b.radius[i], radius, (b.pos[i] - c).norm());
            match b.clump[i] {
                crate::body::NO_CLUMP => v,
                k => v * shares[k as usize],
            }
        });
        let inside: Vec<bool> = (0..b.len())
            .map(|i| (b.pos[i] - c).norm() < radius)
            .collect();
        let mut per_ball = vec![0u32; b.len()];
        let mut sigma = Mat3::zeros();
        let mut n_contacts = 0;
        let mut off = 0usize;
        for_each_contact_array_ref!(self.contacts, |a, bb, L| {
            for (k, &(i, j)) in a.keys.iter().enumerate() {
                if !L::active(&a.state[k]) {
                    continue;
                }
                let (iu, ju) = (i as usize, j as usize);
                per_ball[iu] += 1;
                if bb {
                    per_ball[ju] += 1;
                    let l = b.pos[ju] - b.pos[iu];
                    let dist = l.norm();
                    let n = if dist > 0.0 { l / dist } else { Vec3::x() };
                    let gap = dist - b.radius[iu] - b.radius[ju];
                    let xc = b.pos[iu] + n * (b.radius[iu] + 0.5 * gap);
                    if (xc - c).norm() < radius {
                        let f = self.out[off + k].force;
                        sigma -= f * l.transpose();
                        n_contacts += 1;
                    }
                }
            }
            off += a.len();
        });
        sigma /= vol;
        let nb = inside.iter().filter(|&&x| x).count();
        let coord = if nb > 0 {
            (0..b.len())
                .filter(|&i| inside[i])
                .map(|i| per_ball[i] as f64)
                .sum::<f64>()
                / nb as f64
        } else {
            0.0
        };
        let mut st = [[0.0; 3]; 3];
        for (r, row) in st.iter_mut().enumerate() {
            for (col, x) in row.iter_mut().enumerate() {
                *x = sigma[(r, col)];
            }
        }
        Ok(Measurement {
            stress: st,
            porosity: 1.0 - solid / vol,
            coordination: coord,
            balls: nb,
            contacts: n_contacts,
        })
    }

    /// Energies now, with the balance check.
    pub fn energies(&self) -> EnergyReport {
        let kinetic = self.kinetic_energy();
        let strain = self.strain_energy();
        let e = self.energy;
        EnergyReport {
            kinetic,
            strain,
            accumulated: e,
            balance: kinetic + strain + e.local_damping + e.slip + e.dashpot
                - e.body_work
                - e.boundary_work,
        }
    }

    /// Strain energy (J) stored in the contacts and bonds whose two ends are both balls of the
    /// given groups (e.g. the geogrid's bond energy E_g, `gd_Estr`).
    pub fn strain_energy_within(&self, groups: &[&str]) -> Result<f64> {
        let mut sel = vec![false; self.groups.len()];
        for g in groups {
            let k =
                self.groups
                    .iter()
                    .position(|x| x == g)
                    .ok_or_else(|| crate::Error::NotFound {
                        kind: "group",
                        name: g.to_string(),
                        hint: format!(" (known: {})", self.groups.join(", ")),
                    })?;
            sel[k] = true;
        }
        let b = &self.balls;
        let mut e = 0.0;
        for_each_contact_array_ref!(self.contacts, |a, bb, L| {
            if bb {
                e += det_sum(a.len(), |c| {
                    let (i, j) = a.keys[c];
                    if sel[b.group[i as usize] as usize] && sel[b.group[j as usize] as usize] {
                        L::strain_energy(&a.state[c])
                    } else {
                        0.0
                    }
                });
            }
        });
        Ok(e)
    }

    /// The unbalanced-force ratio: mean |out-of-balance force| over the free bodies (balls that
    /// are not pebbles, and clumps: the sum over the pebbles plus the weight) divided by the mean
    /// |contact force| over the active contacts (PFC's mechanical ratio); 0 with no contacts.
    #[allow(unused_assignments)] // the last array of `for_each_contact_array!` advances offsets nobody reads
    pub fn unbalanced_ratio(&self) -> f64 {
        let b = &self.balls;
        let n = b.len();
        if n == 0 {
            return 0.0;
        }
        let mut unb = det_sum(n, |i| {
            if b.fix[i].0 == 0 && !b.is_pebble(i) {
                self.unbalanced_force(i).norm()
            } else {
                0.0
            }
        });
        let mut free = (0..n)
            .filter(|&i| b.fix[i].0 == 0 && !b.is_pebble(i))
            .count();
        if !self.clumps.is_empty() {
            // A clump is one body: its pebbles' sums and its weight.
            let (u, f) = self.clump_unbalanced();
            unb += u;
            free += f;
        }
        let free = free.max(1) as f64;
        let mut fsum = 0.0;
        let mut count = 0usize;
        let mut off = 0;
        for_each_contact_array_ref!(self.contacts, |a, _bb, L| {
            for k in 0..a.len() {
                if L::active(&a.state[k]) {
                    fsum += self.out[off + k].force.norm();
                    count += 1;
                }
            }
            off += a.len();
        });
        if count == 0 || fsum == 0.0 {
            return 0.0;
        }
        (unb / free) / (fsum / count as f64)
    }

    /// The contact between two balls (by id), if any: model name and its force on the ball of
    /// `b` (end 2 when the contact is (a, b)).
    #[allow(unused_assignments)] // the last array of `for_each_contact_array!` advances offsets nobody reads
    pub fn contact_between(&self, a: u64, b: u64) -> Result<Option<ContactView>> {
        let (i, j) = (self.index_of(a)? as u32, self.index_of(b)? as u32);
        let key = sort_key((i, j));
        let mut found = None;
        let mut off = 0;
        for_each_contact_array_ref!(self.contacts, |arr, bb, L| {
            if bb
                && found.is_none()
                && let Ok(k) = arr.keys.binary_search_by_key(&key, |x| sort_key(*x))
            {
                {
                    let (e1, e2) = arr.keys[k];
                    let f = self.out[off + k].force;
                    let sign = if e1 == i { 1.0 } else { -1.0 };
                    let b = &self.balls;
                    let d = b.pos[e2 as usize] - b.pos[e1 as usize];
                    let dist = d.norm();
                    let n = if dist > 0.0 { d / dist } else { Vec3::x() };
                    let mut props = Vec::new();
                    for name in PROPERTY_NAMES {
                        let s = &arr.state[k];
                        if let Some(v) =
                            L::derived(s, name, &f, &n).or_else(|| L::property(s, name))
                        {
                            props.push((name.to_string(), v));
                        }
                    }
                    found = Some(ContactView {
                        model: L::NAME,
                        force_on_b: f * sign,
                        active: L::active(&arr.state[k]),
                        properties: props,
                    });
                }
            }
            off += arr.len();
        });
        Ok(found)
    }
}

/// Names a [`ContactView`] lists when the model knows them.
const PROPERTY_NAMES: &[&str] = &[
    "kn",
    "ks",
    "kn_coef",
    "ks_coef",
    "eta_n",
    "eta_s",
    "friction",
    "damping_constant",
    "suction",
    "overlap",
    "gap",
    "moisture",
    "normal_force",
    "moisture_force",
    "shear_force",
    "pb_state",
    "pb_radius",
    "pb_kn",
    "pb_ks",
    "pb_normal_force",
    "pb_shear_force",
    "pb_twist_moment",
    "pb_bend_moment",
    "pb_strain_energy",
    "m_e",
];

/// A read-only view of one contact.
#[derive(Debug, Clone)]
pub struct ContactView {
    /// Model name.
    pub model: &'static str,
    /// The contact force on the second ball asked for (N).
    pub force_on_b: Vec3,
    /// Whether the contact is active.
    pub active: bool,
    /// Named properties and state variables of the model.
    pub properties: Vec<(String, f64)>,
}

impl ContactView {
    /// A named property, if the model has it.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.properties
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }
}

/// All contacts as columns (for Python, files and plots).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct ContactTable {
    /// Model name of each contact.
    pub model: Vec<String>,
    /// Id of the ball at end 1.
    pub ball1: Vec<u64>,
    /// Id of the ball at end 2, or `None` for a wall contact.
    pub ball2: Vec<Option<u64>>,
    /// Wall name for a wall contact (the mesh wall's name for a ball–mesh pair).
    pub wall: Vec<Option<String>>,
    /// Whether the contact carries force (the model's activity criterion).
    pub active: Vec<bool>,
    /// Whether it is an intact parallel bond.
    pub bonded: Vec<bool>,
    /// Contact force on end 2 (N).
    pub force: Vec<[f64; 3]>,
    /// Contact moment on end 2 (N·m) (parallel bonds).
    pub moment: Vec<[f64; 3]>,
    /// Unit normal from end 1 to end 2.
    pub normal: Vec<[f64; 3]>,
    /// Contact gap (m), > 0 open.
    pub gap: Vec<f64>,
}

impl Model {
    /// Every contact (all models, ball-ball then ball-wall, then the ball–mesh pairs touching a
    /// mesh wall, named in `wall`), as columns.
    #[allow(unused_assignments)] // the last array of `for_each_contact_array!` advances offsets nobody reads
    pub fn contact_table(&self) -> ContactTable {
        let b = &self.balls;
        let mut t = ContactTable::default();
        let mut off = 0;
        for_each_contact_array_ref!(self.contacts, |a, bb, L| {
            for (k, &(i, j)) in a.keys.iter().enumerate() {
                let (iu, ju) = (i as usize, j as usize);
                let (n, gap) = if bb {
                    let d = b.pos[ju] - b.pos[iu];
                    let dist = d.norm();
                    (
                        if dist > 0.0 { d / dist } else { Vec3::x() },
                        dist - b.radius[iu] - b.radius[ju],
                    )
                } else {
                    match self.walls[ju].contact_geom(&b.pos[iu], b.radius[iu]) {
                        Some(g) => (g.n, g.gap),
                        None => (Vec3::x(), f64::INFINITY),
                    }
                };
                let o = &self.out[off + k];
                let mc = if bb {
                    let rc2 = b.pos[iu] + n * (b.radius[iu] + 0.5 * gap) - b.pos[ju];
                    o.moment2 - rc2.cross(&o.force)
                } else {
                    Vec3::zeros()
                };
                t.model.push(L::NAME.to_string());
                t.ball1.push(b.id[iu]);
                t.ball2.push(if bb { Some(b.id[ju]) } else { None });
                t.wall.push(if bb {
                    None
                } else {
                    Some(self.walls[ju].name.clone())
                });
                t.active.push(L::active(&a.state[k]));
                t.bonded.push(L::bonded(&a.state[k]));
                t.force.push([o.force.x, o.force.y, o.force.z]);
                t.moment.push([mc.x, mc.y, mc.z]);
                t.normal.push([n.x, n.y, n.z]);
                t.gap.push(gap);
            }
            off += a.len();
        });
        // Ball–mesh pairs touching the mesh: one row each (the pair's summed force on the mesh;
        // the normal and gap of its deepest contact), after every contact array's.
        crate::for_each_mesh_array_ref!(self.mesh_contacts, |a, L| {
            for (k, &(i, mi)) in a.keys.iter().enumerate() {
                let slots = &a.slots[k];
                let Some(deep) = slots.iter().min_by(|x, y| x.gap.total_cmp(&y.gap)) else {
                    continue;
                };
                let o = &self.out[off + k];
                t.model.push(L::NAME.to_string());
                t.ball1.push(b.id[i as usize]);
                t.ball2.push(None);
                t.wall.push(Some(self.meshes[mi as usize].name.clone()));
                t.active.push(slots.iter().any(|s| L::active(&s.state)));
                t.bonded.push(false);
                t.force.push([o.force.x, o.force.y, o.force.z]);
                t.moment.push([0.0; 3]);
                t.normal.push(deep.normal);
                t.gap.push(deep.gap);
            }
            off += a.len();
        });
        t
    }
}
