//! Clumps in the model (issue 11): rigid grains whose pebbles are balls.
//!
//! A clump is a [`ClumpBody`] (centre of mass, orientation, half-step velocity, spin and angular
//! momentum, mass, principal inertia) and its pebbles, which are ordinary balls of the ball store
//! flagged by `BallStore::clump`, so that detection, the contact laws, walls, meshes, bonds and
//! the VTK output see spheres. What differs for a pebble:
//!
//! - **Contacts**: two pebbles of the same clump never form a contact (the candidate pairs of
//!   every rebuild and of [`Model::create_contacts_within`] are filtered).
//! - **Law of motion**: the ball pass gathers each pebble's contact force and moment (in its CSR
//!   order) and leaves it in place; the clump pass then sums its pebbles, in template order, to
//!   F = Σ (f_k + f_applied,k) and M = Σ (m_k + m_applied,k + (x_k − x) × (f_k + f_applied,k))
//!   about the centre of mass, steps the body ([`ClumpBody::step`]: the ball law for
//!   translation, the angular momentum kicked by the torque and the orientation drifted by the
//!   implicit midpoint of Euler's equations; gravity on the clump's mass; local damping per
//!   component with the α of the first pebble's group), and writes each pebble's position
//!   x + R p_k, velocity v + ω × (x_k − x) and spin ω back. The Verlet-skin test sees the
//!   pebbles' displacements (rotation moves them too). Each clump is independent, so the pass is
//!   parallel and the same for any thread count.
//! - **Mass**: a pebble's `mass` and `inertia` columns hold its clump's mass and smallest
//!   principal moment: that is what the contact laws' damping sees (PFC uses the clump's mass
//!   for a pebble's contacts) and what the stiffness estimate divides. Kinetic energy, the
//!   kinetic-energy check's floor and gravity count each clump once, never its pebbles.
//! - **Time step**: a clump's translational stiffness is the sum of its pebbles' rows, against
//!   its mass (per global component, as for a ball). Its rotational stiffness about each
//!   principal axis a is bounded by K_a = Σ_k (k_t,k ρ_a,k² + k_r,k), with k_t,k and k_r,k the
//!   largest components of pebble k's rows and ρ_a,k = (the distance of pebble k's centre from
//!   axis a) + r_k the largest lever arm of a contact on it about that axis, against I_a. The
//!   limit is min(√(m / k_t), min_a √(I_a / K_a)), the rotation left out when every rotation
//!   component is fixed. This is the diagonal estimate the balls use (per degree of freedom,
//!   no coupling), with the pebble's own rotational row added on top of the lever-arm term
//!   (conservative: the shear lever is counted twice). The clump that sets the limit is named
//!   by its first pebble's id.
//! - **Editing**: a pebble's velocity, spin, position, radius and fixity belong to its clump
//!   ([`Model::set_clump_velocity`], [`Model::set_clump_spin`], [`Model::set_clump_fixity`]);
//!   setting them on the ball is an error, as is deleting a pebble (delete the clump). An
//!   applied load on a pebble acts on the clump at the pebble's centre.
//! - **Density scaling** does not scale clumps, so the two are refused together.
//!
//! - **Measurements**: the unbalanced-force ratio counts a clump as one body (its pebbles' sums
//!   and its weight); a measurement sphere counts a pebble's part × its clump's union volume /
//!   its pebbles' summed volume (exact for a clump wholly inside or outside).

use super::cycle::IntegrateReport;
use super::*;
use crate::body::NO_CLUMP;
use crate::clump::{ClumpBody, ClumpTemplate};
use nalgebra::{Quaternion, UnitQuaternion};

/// The clumps of a model, in dense order.
#[derive(Debug, Clone, Default)]
pub(crate) struct ClumpStore {
    pub bodies: Vec<ClumpBody>,
    /// Stable ids (1, 2, … in the order added; ascending in dense order).
    pub id: Vec<u64>,
    /// The pebbles' ball ids of each clump, in template order (the authority: the ball store's
    /// `clump` column and `index` are derived from them).
    pub pebbles: Vec<Vec<u64>>,
    /// Ids issued so far.
    pub issued: u64,
    /// Derived: the pebbles' dense ball indices of clump `c` are `index[start[c]..start[c + 1]]`.
    pub start: Vec<u32>,
    pub index: Vec<u32>,
}

impl ClumpStore {
    pub fn len(&self) -> usize {
        self.bodies.len()
    }
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }
    /// Dense ball indices of clump `c`'s pebbles, in template order.
    #[inline]
    pub fn pebble_index(&self, c: usize) -> &[u32] {
        &self.index[self.start[c] as usize..self.start[c + 1] as usize]
    }
}

/// A description of one clump to add.
#[derive(Debug, Clone)]
pub struct ClumpSpec {
    /// The template (pebbles in template axes, mass properties of their union).
    pub template: Arc<ClumpTemplate>,
    /// Density (kg/m³), > 0: the clump's mass is density × the union's volume.
    pub density: f64,
    /// Where the template's origin goes (m).
    pub origin: [f64; 3],
    /// Rotation of the template axes, as a quaternion (w, x, y, z): any finite non-zero
    /// quaternion, normalised here.
    pub orientation: [f64; 4],
    /// Group of the pebbles (the assignment table's name); default `"ball"`.
    pub group: String,
    /// Velocity of the centre of mass (m/s).
    pub velocity: [f64; 3],
    /// Angular velocity (rad/s, global axes).
    pub spin: [f64; 3],
}

impl ClumpSpec {
    /// A clump at rest in group `"ball"`, template axes aligned with the global ones.
    pub fn new(template: Arc<ClumpTemplate>, density: f64, origin: [f64; 3]) -> Self {
        ClumpSpec {
            template,
            density,
            origin,
            orientation: [1.0, 0.0, 0.0, 0.0],
            group: crate::body::default_group(),
            velocity: [0.0; 3],
            spin: [0.0; 3],
        }
    }
    /// Sets the group.
    pub fn group(mut self, g: &str) -> Self {
        self.group = g.to_string();
        self
    }
    /// Sets the orientation (w, x, y, z).
    pub fn orientation(mut self, q: [f64; 4]) -> Self {
        self.orientation = q;
        self
    }

    /// The body this spec describes, validated; `at` names the clump in messages.
    fn body(&self, at: &str) -> Result<ClumpBody> {
        let [w, x, y, z] = self.orientation;
        let norm = (w * w + x * x + y * y + z * z).sqrt();
        if !(norm.is_finite() && norm > 1e-12) {
            return Err(Error::invalid(
                format!("{at}.orientation"),
                format!("{:?}", self.orientation),
                "must be a finite, non-zero quaternion (w, x, y, z)",
            ));
        }
        let q = UnitQuaternion::new_normalize(Quaternion::new(w, x, y, z));
        let named = crate::clump::spec::under(at);
        let mut b = ClumpBody::new(&self.template, self.density, self.origin, q).map_err(&named)?;
        b.set_velocity(self.velocity).map_err(&named)?;
        b.set_spin(self.spin).map_err(&named)?;
        if self.group.is_empty() {
            return Err(Error::invalid(
                format!("{at}.group"),
                "\"\"",
                "must be a non-empty name",
            ));
        }
        Ok(b)
    }
}

impl Model {
    // ------------------------------------------------------------------ adding and reading

    /// Adds one clump; returns its id.
    pub fn add_clump(&mut self, spec: &ClumpSpec) -> Result<u64> {
        Ok(self.add_clumps(std::slice::from_ref(spec))?[0])
    }

    /// Adds clumps (validated all-or-nothing): each clump's pebbles become balls of its group;
    /// returns the clump ids ([`Model::clump_pebbles`] gives the pebbles' ball ids).
    pub fn add_clumps(&mut self, specs: &[ClumpSpec]) -> Result<Vec<u64>> {
        if self.params.density_scaling && !specs.is_empty() {
            return Err(Error::invalid(
                "simulation.density_scaling",
                true,
                "must be off in a model with clumps (density scaling does not scale clumps)",
            ));
        }
        let bodies = specs
            .iter()
            .enumerate()
            .map(|(k, s)| s.body(&format!("clumps[{k}]")))
            .collect::<Result<Vec<_>>>()?;
        let mut ids = Vec::with_capacity(specs.len());
        for (s, body) in specs.iter().zip(bodies) {
            let balls: Vec<BallSpec> = (0..body.pebble_count())
                .map(|k| {
                    let p = body.pebble_position(k);
                    let v = body.velocity() + body.spin().cross(&(p - body.position()));
                    BallSpec {
                        position: crate::math::arr(&p),
                        radius: body.pebble_radii()[k],
                        density: s.density,
                        group: s.group.clone(),
                        velocity: crate::math::arr(&v),
                        spin: crate::math::arr(&body.spin()),
                    }
                })
                .collect();
            let pebbles = self.add_balls(&balls)?;
            for &b in &pebbles {
                let i = self.index_of(b)?;
                let bs = &mut self.balls;
                bs.mass[i] = body.mass();
                bs.inertia[i] = body.principal_inertia().x;
                if !bs.inertial_mass.is_empty() {
                    bs.inertial_mass[i] = bs.mass[i];
                    bs.inertial_inertia[i] = bs.inertia[i];
                }
            }
            let c = &mut self.clumps;
            c.issued += 1;
            c.id.push(c.issued);
            c.bodies.push(body);
            c.pebbles.push(pebbles);
            ids.push(c.issued);
        }
        self.rebuild_clump_index();
        self.changes.balls_changed();
        Ok(ids)
    }

    /// Deletes clumps by id, with their pebbles and the pebbles' contacts.
    pub fn delete_clumps(&mut self, ids: &[u64]) -> Result<()> {
        let mut kill = vec![false; self.clumps.len()];
        for &id in ids {
            kill[self.clump_index(id)?] = true;
        }
        fn drop_killed<T>(v: &mut Vec<T>, kill: &[bool]) {
            let mut k = kill.iter();
            v.retain(|_| !k.next().copied().unwrap_or(false));
        }
        let c = &mut self.clumps;
        let balls: Vec<u64> = (0..c.len())
            .filter(|&k| kill[k])
            .flat_map(|k| c.pebbles[k].iter().copied())
            .collect();
        drop_killed(&mut c.bodies, &kill);
        drop_killed(&mut c.id, &kill);
        drop_killed(&mut c.pebbles, &kill);
        // The deleted pebbles are no longer anybody's: free them, then delete them as balls.
        for &b in &balls {
            let i = self.index_of(b)?;
            self.balls.clump[i] = NO_CLUMP;
        }
        self.rebuild_clump_index();
        self.delete_balls(&balls)
    }

    /// Number of clumps.
    pub fn clump_count(&self) -> usize {
        self.clumps.len()
    }
    /// Clump ids in dense order.
    pub fn clump_ids(&self) -> &[u64] {
        &self.clumps.id
    }
    /// The clumps' bodies in dense order.
    pub fn clumps(&self) -> &[ClumpBody] {
        &self.clumps.bodies
    }
    /// The dense index of a clump id.
    pub fn clump_index(&self, id: u64) -> Result<usize> {
        self.clumps
            .id
            .binary_search(&id)
            .map_err(|_| Error::NotFound {
                kind: "clump id",
                name: id.to_string(),
                hint: String::new(),
            })
    }
    /// The body of a clump.
    pub fn clump(&self, id: u64) -> Result<&ClumpBody> {
        Ok(&self.clumps.bodies[self.clump_index(id)?])
    }
    /// The ball ids of a clump's pebbles, in template order.
    pub fn clump_pebbles(&self, id: u64) -> Result<&[u64]> {
        Ok(&self.clumps.pebbles[self.clump_index(id)?])
    }
    /// The clump a ball belongs to (`None`: the ball is not a pebble).
    pub fn clump_of_ball(&self, ball: u64) -> Result<Option<u64>> {
        let i = self.index_of(ball)?;
        Ok(match self.balls.clump[i] {
            NO_CLUMP => None,
            c => Some(self.clumps.id[c as usize]),
        })
    }

    // ------------------------------------------------------------------ editing

    /// Sets a clump's velocity (m/s); its pebbles' velocities follow.
    pub fn set_clump_velocity(&mut self, id: u64, v: [f64; 3]) -> Result<()> {
        let c = self.clump_index(id)?;
        self.clumps.bodies[c].set_velocity(v)?;
        self.write_pebbles(c);
        Ok(())
    }

    /// Sets a clump's angular velocity (rad/s, global axes; the angular momentum follows at the
    /// current orientation); its pebbles' velocities and spins follow.
    pub fn set_clump_spin(&mut self, id: u64, w: [f64; 3]) -> Result<()> {
        let c = self.clump_index(id)?;
        self.clumps.bodies[c].set_spin(w)?;
        self.write_pebbles(c);
        Ok(())
    }

    /// Sets a clump's fixity (global components). A fixed component sets no time-step limit, so
    /// the step is re-estimated before the next cycle when it changes.
    pub fn set_clump_fixity(&mut self, id: u64, fix: Fixity) -> Result<()> {
        let c = self.clump_index(id)?;
        if self.clumps.bodies[c].fixity() != fix {
            self.clumps.bodies[c].set_fixity(fix);
            self.changes.fixity_changed();
        }
        Ok(())
    }

    /// An error when ball index `i` is a pebble: `what` of a pebble belongs to its clump.
    pub(super) fn not_a_pebble(&self, i: usize, what: &str) -> Result<()> {
        match self.balls.clump[i] {
            NO_CLUMP => Ok(()),
            c => Err(Error::invalid(
                "ball id",
                self.balls.id[i],
                format!(
                    "is a pebble of clump {}: its {what} is the clump's (use the clump's setter, or delete the clump)",
                    self.clumps.id[c as usize]
                ),
            )),
        }
    }

    /// Are balls `i` and `j` pebbles of the same clump?
    #[inline]
    pub(super) fn same_clump(&self, i: u32, j: u32) -> bool {
        let c = self.balls.clump[i as usize];
        c != NO_CLUMP && c == self.balls.clump[j as usize]
    }

    /// Re-derives the pebbles' dense indices and the ball store's `clump` column from the
    /// clumps' pebble ids (after any change of the dense ball order).
    pub(crate) fn rebuild_clump_index(&mut self) {
        let c = &mut self.clumps;
        c.start.clear();
        c.index.clear();
        c.start.push(0);
        for (k, p) in c.pebbles.iter().enumerate() {
            for id in p {
                let i = self.id_index[id];
                c.index.push(i);
                self.balls.clump[i as usize] = k as u32;
            }
            c.start.push(c.index.len() as u32);
        }
    }

    /// Writes clump `c`'s pebble positions, velocities and spins from its body.
    fn write_pebbles(&mut self, c: usize) {
        place_pebbles(
            &self.clumps.bodies[c],
            self.clumps.pebble_index(c),
            &mut self.balls,
        );
    }

    // ------------------------------------------------------------------ the cycle's clump pass

    /// The clump pass of the law of motion, after the ball pass has gathered every pebble's
    /// contact sums into the `force` and `moment` columns (see the module notes). Returns the
    /// pebbles' largest squared displacement since the last rebuild, the first pebble of a clump
    /// whose state is not finite, and the clumps' damping and body work.
    pub(super) fn move_clumps(&mut self, h: f64, dt: f64) -> IntegrateReport {
        let g = v3(self.params.gravity);
        let alphas = &self.damping;
        let b = &self.balls;
        let cs = &mut self.clumps;
        let (start, index) = (&cs.start, &cs.index);
        let reps: Vec<(f64, f64, bool)> = cs
            .bodies
            .par_iter_mut()
            .enumerate()
            .map(|(c, body)| {
                let peb = &index[start[c] as usize..start[c + 1] as usize];
                let x = body.position();
                let (mut f, mut m) = (Vec3::zeros(), Vec3::zeros());
                let (mut fa, mut ma) = (Vec3::zeros(), Vec3::zeros());
                for (k, &i) in peb.iter().enumerate() {
                    let i = i as usize;
                    let d = body.pebble_position(k) - x;
                    let (af, am) = b.applied(i);
                    let fi = b.force[i] + af;
                    f += fi;
                    m += b.moment[i] + am + d.cross(&fi);
                    fa += af;
                    ma += am + d.cross(&af);
                }
                let alpha = alphas[b.group[peb[0] as usize] as usize];
                let rep = body.step(&f, &m, &g, alpha, h, dt);
                let dx = body.position() - x;
                let body_work = (g * body.mass() + fa).dot(&dx) + ma.dot(&(body.spin() * dt));
                (rep.damping_work, body_work, rep.finite)
            })
            .collect();
        let mut out = IntegrateReport::default();
        let build = &self.detect.pos_at_build;
        let bs = &mut self.balls;
        for (c, (body, r)) in cs.bodies.iter().zip(&reps).enumerate() {
            out.damping_work += r.0;
            out.body_work += r.1;
            let peb = &index[start[c] as usize..start[c + 1] as usize];
            if !r.2 && out.bad.is_none() {
                out.bad = Some(peb[0] as usize);
            }
            place_pebbles(body, peb, bs);
            for &i in peb {
                let d2 = (bs.pos[i as usize] - build[i as usize]).norm_squared();
                if d2 > out.max_disp2 {
                    out.max_disp2 = d2;
                }
            }
        }
        out
    }

    /// Stops every clump (part of [`Model::calm`]).
    pub(super) fn calm_clumps(&mut self) {
        for c in 0..self.clumps.len() {
            self.clumps.bodies[c].calm();
            self.write_pebbles(c);
        }
    }

    /// Σ of the clumps' kinetic energies, translational and rotational (J), in dense order.
    pub(super) fn clump_kinetic_energy(&self) -> f64 {
        self.clumps
            .bodies
            .iter()
            .map(|b| b.translational_energy() + b.rotational_energy())
            .sum()
    }

    /// Σ over the free clumps of |Σ_k (f_k + f_applied,k) + m g| (N), and how many are free.
    pub(crate) fn clump_unbalanced(&self) -> (f64, usize) {
        let g = v3(self.params.gravity);
        let b = &self.balls;
        let (mut sum, mut free) = (0.0, 0);
        for (c, body) in self.clumps.bodies.iter().enumerate() {
            if body.fixity().0 != 0 {
                continue;
            }
            let mut f = g * body.mass();
            for &i in self.clumps.pebble_index(c) {
                f += b.force[i as usize] + b.applied(i as usize).0;
            }
            sum += f.norm();
            free += 1;
        }
        (sum, free)
    }

    /// Each clump's union volume over the sum of its pebbles' volumes (≤ 1), for the measured
    /// porosity.
    pub(crate) fn clump_volume_shares(&self) -> Vec<f64> {
        let b = &self.balls;
        (0..self.clumps.len())
            .map(|c| {
                let peb = self.clumps.pebble_index(c);
                let sum: f64 = peb
                    .iter()
                    .map(|&i| 4.0 / 3.0 * std::f64::consts::PI * b.radius[i as usize].powi(3))
                    .sum();
                let union = self.clumps.bodies[c].mass() / b.density[peb[0] as usize];
                union / sum
            })
            .collect()
    }

    /// The gravitational mass of the model: free balls and clumps, each clump once (kg).
    pub(super) fn total_mass(&self) -> f64 {
        let b = &self.balls;
        let balls: f64 = (0..b.len())
            .filter(|&i| !b.is_pebble(i))
            .map(|i| b.mass[i])
            .sum();
        balls + self.clumps.bodies.iter().map(|c| c.mass()).sum::<f64>()
    }

    /// The clumps' stable-step estimate: the smallest t² = m / k over clumps and free components
    /// (see the module notes) and the first pebble of the clump that sets it.
    pub(super) fn clump_limit(&self, kt: &[Vec3], kr: &[Vec3]) -> (f64, usize) {
        let mut best = (f64::INFINITY, usize::MAX);
        for (c, body) in self.clumps.bodies.iter().enumerate() {
            let peb = self.clumps.pebble_index(c);
            let offsets = body.offsets();
            let mut t = Vec3::zeros();
            // Rotational stiffness about each principal axis.
            let mut r = Vec3::zeros();
            for (k, &i) in peb.iter().enumerate() {
                let i = i as usize;
                t += kt[i];
                let (ktm, krm, rad) = (kt[i].max(), kr[i].max(), self.balls.radius[i]);
                let o = offsets[k];
                for a in 0..3 {
                    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                    let arm = (o[b] * o[b] + o[c] * o[c]).sqrt() + rad;
                    r[a] += ktm * arm * arm + krm;
                }
            }
            let fix = body.fixity();
            let mut t_max = 0.0f64;
            for a in 0..3 {
                if t[a] > t_max && !fix.translation(a) {
                    t_max = t[a];
                }
            }
            if t_max > 0.0 && body.mass() / t_max < best.0 {
                best = (body.mass() / t_max, peb[0] as usize);
            }
            if (0..3).all(|a| fix.rotation(a)) {
                continue;
            }
            let inertia = body.principal_inertia();
            for a in 0..3 {
                if r[a] > 0.0 && inertia[a] / r[a] < best.0 {
                    best = (inertia[a] / r[a], peb[0] as usize);
                }
            }
        }
        best
    }
}

/// Writes the pebbles `peb` (dense ball indices, template order) of `body`: position
/// x + R p_k, velocity v + ω × (x_k − x), spin ω.
fn place_pebbles(body: &ClumpBody, peb: &[u32], b: &mut BallStore) {
    let (x, v, w) = (body.position(), body.velocity(), body.spin());
    for (k, &i) in peb.iter().enumerate() {
        let p = body.pebble_position(k);
        let i = i as usize;
        b.pos[i] = p;
        b.vel[i] = v + w.cross(&(p - x));
        b.spin[i] = w;
    }
}
