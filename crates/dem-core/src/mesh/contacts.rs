//! Mesh walls in a model: the wall with its motion ([`MeshBody`]), the ball–mesh pairs of each
//! contact model ([`MeshContactArray`], one per line of [`crate::contact_model_list!`]) and their
//! force pass.
//!
//! # Pairs, candidates and contacts
//! At each neighbour rebuild every ball routed to a mesh (by the assignment table, the ball's
//! group against the mesh's group) keeps the triangles within `radius + skin` of its centre
//! ([`MeshWall::candidates_into`]); a ball with candidates is a **pair** (ball, mesh). Between
//! rebuilds a ball moves less than the skin relative to every surface (the rebuild rule counts the
//! meshes' motion with the walls'), so each cycle the pair's contacts — the local minima of the
//! distance within `radius`, i.e. touching ([`MeshWall::contacts_among`]) — are found among its
//! candidates alone, with the same result as the full query.
//!
//! A pair without a touching contact carries no force. For the time-step estimate it counts as
//! a contact about to close: its fresh state's stiffnesses on every axis (the largest of the
//! normal and shear ones; a plane wall's open contact counts along its normal), so a ball
//! approaching a mesh already has a small enough step.
//!
//! Each cycle a pair's contacts take over the states of the last cycle's by
//! [`MeshWall::carry_history`]'s rule (same feature, else a neighbouring feature, else the
//! nearest point within the ball radius), so shear history follows a contact across edges; a
//! contact with no predecessor starts from the pair's fresh state, as does one that opened and
//! closed again. Mesh contacts are dry: a wet bridge or a bond does not form against a mesh
//! (nothing makes one), and a pair whose ball has no candidate at a rebuild is dropped.
//!
//! # Output and sums
//! A pair writes **one** output slot (after every contact array's slots): the sum of its contacts'
//! forces and moments in feature order, so the balls gather mesh loads through the same CSR list
//! as any contact (a pair is one entry, as end 1). Each mesh's load (force, moment about its
//! reference point, normal force, Σ k_n, power) is summed per chunk of [`MESH_CHUNK`] pairs and
//! the chunk sums are added in chunk order: the same bits at any thread count.

use super::{MeshContact, MeshFeature, MeshScratch, MeshWall, PairReach};
use crate::body::BallStore;
use crate::contact::{ContactKernel, ContactOut, KernelReport, StiffRow, stiff_row, write_out};
use crate::contact_model::{ContactLaw, Kinematics};
use crate::error::{Error, Result};
use crate::math::{Vec3, arr, v3};
use rayon::prelude::*;

/// Ball–mesh pairs per parallel chunk (fixed, so the per-chunk mesh loads, added in chunk order,
/// do not depend on the thread count).
pub(crate) const MESH_CHUNK: usize = 64;

/// How many pairs ahead the force pass asks for its data.
const AHEAD: usize = 4;

/// A mesh wall of a model: its shape and pose, group, and rigid motion.
#[derive(Debug, Clone)]
pub struct MeshBody {
    /// Name (unique among the model's mesh walls).
    pub name: String,
    /// Group name used by the contact-model assignment table.
    pub group: String,
    pub(crate) wall: MeshWall,
    /// Translational velocity (m/s).
    pub(crate) velocity: [f64; 3],
    /// Angular velocity about `about` (rad/s).
    pub(crate) angular_velocity: [f64; 3],
    /// The reference point (world, m): the centre of rotation and of the reported moment; it
    /// moves with the mesh.
    pub(crate) about: [f64; 3],
    /// Translation since the mesh was added (m).
    pub(crate) displacement: [f64; 3],
    /// The largest distance of a vertex from `about` (m); constant under the rigid motion.
    pub(crate) arm: f64,
}

impl MeshBody {
    /// A mesh wall at rest whose reference point is the mean of its vertices (world).
    pub(crate) fn new(name: &str, group: &str, wall: MeshWall) -> Result<Self> {
        if name.is_empty() {
            return Err(Error::invalid(
                "mesh_wall.name",
                "\"\"",
                "must be a non-empty name",
            ));
        }
        let nv = wall.num_vertices().max(1) as f64;
        let mut c = [0.0; 3];
        for v in 0..wall.num_vertices() as u32 {
            let p = wall.world_vertex(v);
            (0..3).for_each(|k| c[k] += p[k] / nv);
        }
        let mut b = MeshBody {
            name: name.into(),
            group: group.into(),
            wall,
            velocity: [0.0; 3],
            angular_velocity: [0.0; 3],
            about: c,
            displacement: [0.0; 3],
            arm: 0.0,
        };
        b.arm = b.arm_about(c);
        Ok(b)
    }

    fn arm_about(&self, q: [f64; 3]) -> f64 {
        (0..self.wall.num_vertices() as u32)
            .map(|v| (v3(self.wall.world_vertex(v)) - v3(q)).norm())
            .fold(0.0, f64::max)
    }

    /// Sets the rigid motion: velocity (m/s) and angular velocity (rad/s) about the world point
    /// `about` (m), which then moves with the mesh.
    pub(crate) fn set_motion(
        &mut self,
        velocity: [f64; 3],
        angular_velocity: [f64; 3],
        about: [f64; 3],
    ) -> Result<()> {
        super::spec::check_motion("mesh_wall", velocity, angular_velocity, Some(about))?;
        self.velocity = velocity;
        self.angular_velocity = angular_velocity;
        if about != self.about {
            self.about = about;
            self.arm = self.arm_about(about);
        }
        Ok(())
    }

    /// The mesh (shape and current pose).
    pub fn wall(&self) -> &MeshWall {
        &self.wall
    }
    /// Translational velocity (m/s).
    pub fn velocity(&self) -> [f64; 3] {
        self.velocity
    }
    /// Angular velocity about [`MeshBody::about`] (rad/s).
    pub fn angular_velocity(&self) -> [f64; 3] {
        self.angular_velocity
    }
    /// The reference point (world, m): centre of rotation and of [`crate::Model::mesh_load`].
    pub fn about(&self) -> [f64; 3] {
        self.about
    }
    /// Translation since the mesh was added (m).
    pub fn displacement(&self) -> [f64; 3] {
        self.displacement
    }

    fn spinning(&self) -> bool {
        self.angular_velocity != [0.0; 3]
    }

    /// Moves the mesh by its motion over `dt`.
    pub(crate) fn advance(&mut self, dt: f64) {
        let d = self.velocity.map(|v| v * dt);
        if self.spinning() {
            self.wall
                .move_rigidly(d, self.angular_velocity.map(|w| w * dt), self.about);
        } else {
            self.wall.move_rigidly(d, [0.0; 3], self.about);
        }
        (0..3).for_each(|k| {
            self.about[k] += d[k];
            self.displacement[k] += d[k];
        });
    }

    /// A bound of the speed of any point of the surface (m/s): |v| + |ω| · arm.
    pub(crate) fn surface_speed(&self) -> f64 {
        v3(self.velocity).norm() + v3(self.angular_velocity).norm() * self.arm
    }

    /// The velocity of the mesh surface at world point `p` (m/s).
    #[inline]
    fn velocity_at(&self, p: &Vec3) -> Vec3 {
        let v = v3(self.velocity);
        if self.spinning() {
            v + v3(self.angular_velocity).cross(&(p - v3(self.about)))
        } else {
            v
        }
    }
}

/// One contact of a ball–mesh pair, as the last force pass left it.
#[derive(Debug, Clone, Copy)]
pub struct MeshSlot<S> {
    /// The feature the contact point lies on.
    pub feature: MeshFeature,
    /// The contact point on the mesh (world, m).
    pub point: [f64; 3],
    /// Unit normal from the ball centre towards the mesh.
    pub normal: [f64; 3],
    /// Gap (m): < 0 in overlap.
    pub gap: f64,
    /// The contact model's state.
    pub state: S,
}

/// Lists of u32, one per pair, in one buffer: pair k's are `items[start[k]..start[k + 1]]`.
#[derive(Debug, Clone)]
pub(crate) struct Lists {
    pub(crate) start: Vec<u32>,
    pub(crate) items: Vec<u32>,
}

impl Default for Lists {
    fn default() -> Self {
        Lists {
            start: vec![0],
            items: Vec::new(),
        }
    }
}

impl Lists {
    fn clear(&mut self) {
        self.start.clear();
        self.start.push(0);
        self.items.clear();
    }
    /// Closes the list of the next pair (its items were appended to `items`).
    fn close(&mut self) {
        self.start.push(self.items.len() as u32);
    }
    fn push(&mut self, v: &[u32]) {
        self.items.extend_from_slice(v);
        self.close();
    }
    /// Pair k's list.
    pub(crate) fn get(&self, k: usize) -> &[u32] {
        &self.items[self.start[k] as usize..self.start[k + 1] as usize]
    }
}

/// The ball–mesh pairs of one contact model, sorted by (ball index, mesh index).
#[derive(Debug, Clone)]
pub struct MeshContactArray<L: ContactLaw> {
    /// (ball index, mesh index).
    pub keys: Vec<(u32, u32)>,
    /// Assignment-table row that created the pair.
    pub entry: Vec<u32>,
    /// The state a new contact of the pair starts from.
    pub(crate) fresh: Vec<L::State>,
    /// Each pair's candidate triangles (from the rebuild).
    pub(crate) cands: Lists,
    /// Each pair's contacts, in feature order.
    pub slots: Vec<Vec<MeshSlot<L::State>>>,
    /// Which candidates a force pass may skip unread ([`Reach`]; derived, not checkpointed).
    pub(crate) reach: Reach,
}

/// The candidates' distances from a reference centre, so that the force pass skips, without
/// reading its geometry, a candidate that cannot be within reach: the distance from the centre
/// now is at least the one from the reference less the centre's displacement from it (both in
/// the mesh's frame, so the mesh's motion counts). Skipping a triangle beyond reach changes
/// nothing (the query finds nothing on it), so results do not depend on when the distances
/// were taken. Taken at each rebuild and checkpoint load from the balls' positions, carried by
/// renumbering; empty (nothing skipped) when they do not match the candidates.
#[derive(Debug, Clone, Default)]
pub(crate) struct Reach {
    /// Per pair: the reference centre (the mesh's frame).
    pub(crate) centre: Vec<[f64; 3]>,
    /// Per pair: the least of its candidates' distances.
    pub(crate) least: Vec<f64>,
    /// Aligned with `cands.items`: each candidate's distance from its pair's centre.
    pub(crate) dist: Vec<f64>,
    /// Per pair: its nearest candidate (the first with the least distance), fetched ahead.
    pub(crate) nearest: Vec<u32>,
}

impl Reach {
    /// Pair `k`'s, if taken for the candidates `cands`.
    fn pair<'a>(&'a self, cands: &Lists, k: usize) -> Option<PairReach<'a>> {
        let n = cands.start.len() - 1;
        let taken = self.centre.len() == n && self.dist.len() == cands.items.len();
        (taken && k < n).then(|| PairReach {
            centre: self.centre[k],
            least: self.least[k],
            dist: &self.dist[cands.start[k] as usize..cands.start[k + 1] as usize],
        })
    }
}

impl<L: ContactLaw> Default for MeshContactArray<L> {
    fn default() -> Self {
        MeshContactArray {
            keys: Vec::new(),
            entry: Vec::new(),
            fresh: Vec::new(),
            cands: Lists::default(),
            slots: Vec::new(),
            reach: Reach::default(),
        }
    }
}

/// A pair found at a rebuild: (key, table row, fresh state, candidate triangles).
pub(crate) type NewPair<S> = ((u32, u32), u32, S, Vec<u32>);

impl<L: ContactLaw> MeshContactArray<L> {
    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.keys.len()
    }
    /// True when there is no pair.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }
    /// Number of contacts (of all pairs) after the last force pass.
    pub fn contact_count(&self) -> usize {
        self.slots.iter().map(Vec::len).sum()
    }

    /// Replaces the pairs by `new` (sorted by key): a pair that existed before with the same key
    /// and table row keeps its contacts (and so their history).
    pub(crate) fn rebuild_from(
        &mut self,
        new: Vec<NewPair<L::State>>,
        meshes: &[MeshBody],
        pos: &[Vec3],
    ) {
        let mut old_slots = std::mem::take(&mut self.slots);
        let old_keys = std::mem::take(&mut self.keys);
        let old_entry = std::mem::take(&mut self.entry);
        self.fresh.clear();
        self.cands.clear();
        let mut p = 0;
        for (key, row, fresh, cands) in new {
            while p < old_keys.len() && old_keys[p] < key {
                p += 1;
            }
            let slots = if p < old_keys.len() && old_keys[p] == key && old_entry[p] == row {
                std::mem::take(&mut old_slots[p])
            } else {
                Vec::new()
            };
            self.keys.push(key);
            self.entry.push(row);
            self.fresh.push(fresh);
            self.cands.push(&cands);
            self.slots.push(slots);
        }
        self.measure_reach(meshes, pos);
    }

    /// Takes [`Reach`] from the balls' positions `pos`.
    pub(crate) fn measure_reach(&mut self, meshes: &[MeshBody], pos: &[Vec3]) {
        let r = &mut self.reach;
        r.centre.clear();
        r.least.clear();
        r.dist.clear();
        r.nearest.clear();
        for (k, key) in self.keys.iter().enumerate() {
            let cands = self.cands.get(k);
            let from = r.dist.len();
            let c = meshes[key.1 as usize].wall.distances_into(
                arr(&pos[key.0 as usize]),
                cands,
                &mut r.dist,
            );
            let (mut best, mut least) = (0, f64::INFINITY);
            for (j, &d) in r.dist[from..].iter().enumerate() {
                if d < least {
                    (best, least) = (j, d);
                }
            }
            r.least.push(least);
            r.nearest.push(cands.get(best).copied().unwrap_or(u32::MAX));
            r.centre.push(c);
        }
    }

    /// The reach of pair `k`, if taken for the current candidates.
    fn reach_of(&self, k: usize) -> Option<PairReach<'_>> {
        self.reach.pair(&self.cands, k)
    }

    /// Renumbers the balls (`map[old] = new`, `u32::MAX`: deleted, its pairs dropped) and
    /// re-sorts the pairs.
    pub(crate) fn renumber_balls(&mut self, map: &[u32]) {
        let mut idx: Vec<usize> = (0..self.len())
            .filter(|&k| map[self.keys[k].0 as usize] != u32::MAX)
            .collect();
        let key = |k: usize| (map[self.keys[k].0 as usize], self.keys[k].1);
        idx.sort_by_key(|&k| key(k));
        let keys = idx.iter().map(|&k| key(k)).collect();
        let entry = idx.iter().map(|&k| self.entry[k]).collect();
        let fresh = idx.iter().map(|&k| self.fresh[k]).collect();
        let mut cands = Lists::default();
        let mut reach = Reach::default();
        for &k in &idx {
            cands.push(self.cands.get(k));
            if let Some(r) = self.reach_of(k) {
                reach.centre.push(r.centre);
                reach.least.push(r.least);
                reach.dist.extend_from_slice(r.dist);
                reach.nearest.push(self.reach.nearest[k]);
            }
        }
        let slots = idx
            .iter()
            .map(|&k| std::mem::take(&mut self.slots[k]))
            .collect();
        *self = MeshContactArray {
            keys,
            entry,
            fresh,
            cands,
            slots,
            reach,
        };
    }

    /// Elastic strain energy of every contact (J), in pair order.
    pub(crate) fn strain_energy(&self) -> f64 {
        self.slots
            .iter()
            .map(|s| s.iter().map(|c| L::strain_energy(&c.state)).sum::<f64>())
            .sum()
    }

    /// The time-step estimate's row of each pair (see [`Self::row`]).
    pub(crate) fn rows(&self, balls: &BallStore, out: &mut [StiffRow]) {
        for (k, row) in out.iter_mut().enumerate().take(self.len()) {
            *row = self.row(balls, k);
        }
    }

    /// The time-step estimate's row of pair `k`: the sum of its contacts' rows, or for a pair
    /// without a touching contact its fresh state's stiffnesses on every axis (see the module
    /// docs).
    #[inline]
    pub(crate) fn row(&self, balls: &BallStore, k: usize) -> StiffRow {
        let (i, _) = self.keys[k];
        let (slots, fresh) = (&self.slots[k], &self.fresh[k]);
        let r = balls.radius[i as usize];
        let mut acc = StiffRow::default();
        for c in slots {
            let x = stiff_row(&L::stiffness(&c.state), &v3(c.normal), r + 0.5 * c.gap, 0.0);
            acc.trans += x.trans;
            acc.rot1 += x.rot1;
        }
        if slots.is_empty() {
            let st = L::stiffness(fresh);
            let k = st.kn.max(st.ks);
            acc.trans = Vec3::repeat(k);
            acc.rot1 = Vec3::repeat(st.ks * r * r + st.kb + st.kt);
        }
        acc
    }
}

/// What the balls do to one mesh wall in a force pass.
#[derive(Debug, Clone, Copy, Default)]
pub struct MeshAcc {
    /// Total force on the mesh (N).
    pub force: Vec3,
    /// Total moment on the mesh about its reference point (N·m).
    pub moment: Vec3,
    /// Σ F_c·n̂_c over its contacts (compressive > 0) (N).
    pub normal_force: f64,
    /// Σ k_n of the active contacts (N/m).
    pub kn: f64,
    /// Number of active contacts.
    pub contacts: u32,
    /// Σ F_c·v_mesh (W).
    pub power: f64,
}

impl MeshAcc {
    fn add(&mut self, o: &MeshAcc) {
        self.force += o.force;
        self.moment += o.moment;
        self.normal_force += o.normal_force;
        self.kn += o.kn;
        self.contacts += o.contacts;
        self.power += o.power;
    }
}

/// Per-chunk buffers of the mesh force pass.
#[derive(Default)]
struct Scratch<S> {
    query: MeshScratch,
    found: Vec<MeshContact>,
    taken: Vec<bool>,
    from: Vec<Option<usize>>,
    next: Vec<MeshSlot<S>>,
}

/// The force pass over one model's ball–mesh pairs, in parallel chunks of [`MESH_CHUNK`]: each
/// pair finds its contacts among its candidates, carries their history, runs the law on each and
/// writes the sum to its output slot; each chunk sums the mesh loads, added to `loads` in chunk
/// order. Reports the first pair with a contact overlapping beyond `ratio` × the ball radius.
#[allow(clippy::too_many_arguments)]
pub(crate) fn forces_ball_mesh<L: ContactKernel, const ENERGY: bool>(
    pairs: &mut MeshContactArray<L>,
    balls: &BallStore,
    meshes: &[MeshBody],
    dt: f64,
    out: &mut [ContactOut],
    work: &mut [[f64; 2]],
    loads: &mut [MeshAcc],
    ratio: f64,
) -> KernelReport {
    let n = pairs.keys.len();
    let nm = meshes.len();
    if n == 0 || nm == 0 {
        return KernelReport::default();
    }
    let (keys, fresh) = (&pairs.keys, &pairs.fresh);
    let (cands, reach) = (&pairs.cands, &pairs.reach);
    let mut partial = vec![MeshAcc::default(); n.div_ceil(MESH_CHUNK) * nm];
    let body = |c0: usize,
                sl: &mut [Vec<MeshSlot<L::State>>],
                os: &mut [ContactOut],
                mut ws: Option<&mut [[f64; 2]]>,
                acc: &mut [MeshAcc]|
     -> usize {
        let mut bad = usize::MAX;
        let mut s = Scratch::<L::State>::default();
        for k in 0..sl.len() {
            let pk = c0 + k;
            // Start loading what the pair AHEAD places on reads first (hints only).
            if let (Some(ahead), Some(&t)) = (sl.get(k + AHEAD), reach.nearest.get(pk + AHEAD)) {
                let (ia, ma) = (keys[pk + AHEAD].0 as usize, keys[pk + AHEAD].1 as usize);
                let w = &meshes[ma].wall;
                w.prefetch_triangle(t);
                // And the other candidates that were within the radius (likely in reach).
                if let Some(r) = reach.pair(cands, pk + AHEAD) {
                    let ra = balls.radius[ia];
                    for (&t2, &d) in cands.get(pk + AHEAD).iter().zip(r.dist) {
                        if d <= ra && t2 != t {
                            w.prefetch_triangle(t2);
                        }
                    }
                }
                super::query::prefetch(ahead.as_ptr());
                super::query::prefetch(&balls.pos[ia]);
                super::query::prefetch(&balls.vel[ia]);
                super::query::prefetch(&balls.spin[ia]);
                super::query::prefetch(&balls.radius[ia]);
            }
            let (slots, o) = (&mut sl[k], &mut os[k]);
            let (i, m) = (keys[pk].0 as usize, keys[pk].1 as usize);
            let mb = &meshes[m];
            let r = balls.radius[i];
            let x = balls.pos[i];
            mb.wall.contacts_among(
                arr(&x),
                r,
                0.0,
                cands.get(pk),
                reach.pair(cands, pk),
                &mut s.query,
                &mut s.found,
            );
            mb.wall.carry_with(
                slots.len(),
                |q| (slots[q].feature, slots[q].point),
                &s.found,
                r,
                &mut s.taken,
                &mut s.from,
            );
            s.next.clear();
            *o = ContactOut::default();
            let mut first = true;
            let mut energy = [0.0f64; 2];
            let a = &mut acc[m];
            for (c, from) in s.found.iter().zip(&s.from) {
                let mut st = match from {
                    Some(q) => slots[*q].state,
                    None => fresh[pk],
                };
                let nv = -v3(c.normal);
                let gap = c.distance - r;
                let p = v3(c.point);
                let wall_vel = mb.velocity_at(&p);
                let open = L::open_update(&mut st, gap);
                if !open {
                    let rc1 = nv * (r + 0.5 * gap);
                    let vc1 = balls.vel[i] + balls.spin[i].cross(&rc1);
                    let spin = if mb.spinning() {
                        v3(mb.angular_velocity) - balls.spin[i]
                    } else {
                        -balls.spin[i]
                    };
                    let kin = Kinematics {
                        n: nv,
                        gap,
                        vel: wall_vel - vc1,
                        spin,
                        dt,
                    };
                    let lo = L::force::<ENERGY>(&mut st, &kin);
                    if first {
                        write_out(o, &lo, &rc1, &Vec3::zeros());
                        first = false;
                    } else {
                        o.force += lo.force;
                        o.moment1 += rc1.cross(&(-lo.force)) - lo.moment;
                    }
                    if ENERGY {
                        energy[0] += lo.slip;
                        energy[1] += lo.dashpot;
                    }
                    a.force += lo.force;
                    a.moment += (p - v3(mb.about)).cross(&lo.force) + lo.moment;
                    a.normal_force += lo.force.dot(&nv);
                    a.power += lo.force.dot(&wall_vel);
                    if L::active(&st) {
                        a.kn += L::stiffness(&st).kn;
                        a.contacts += 1;
                    }
                    if -gap > ratio * r && L::check_overlap(&st) && bad == usize::MAX {
                        bad = pk;
                    }
                }
                s.next.push(MeshSlot {
                    feature: c.feature,
                    point: c.point,
                    normal: arr(&nv),
                    gap,
                    state: st,
                });
            }
            if ENERGY && let Some(w) = ws.as_deref_mut() {
                w[k] = energy;
            }
            slots.clear();
            slots.extend_from_slice(&s.next);
        }
        bad
    };
    let first = if ENERGY {
        pairs
            .slots
            .par_chunks_mut(MESH_CHUNK)
            .zip(out.par_chunks_mut(MESH_CHUNK))
            .zip(work.par_chunks_mut(MESH_CHUNK))
            .zip(partial.par_chunks_mut(nm))
            .enumerate()
            .map(|(ci, (((sl, os), ws), acc))| body(ci * MESH_CHUNK, sl, os, Some(ws), acc))
            .min()
    } else {
        pairs
            .slots
            .par_chunks_mut(MESH_CHUNK)
            .zip(out.par_chunks_mut(MESH_CHUNK))
            .zip(partial.par_chunks_mut(nm))
            .enumerate()
            .map(|(ci, ((sl, os), acc))| body(ci * MESH_CHUNK, sl, os, None, acc))
            .min()
    };
    for chunk in partial.chunks(nm) {
        for (l, p) in loads.iter_mut().zip(chunk) {
            l.add(p);
        }
    }
    KernelReport {
        first_overlap: first.filter(|&b| b != usize::MAX),
    }
}

/// Generates [`MeshContacts`] from [`crate::contact_model_list!`].
#[macro_export]
#[doc(hidden)]
macro_rules! __mesh_arrays {
    (() $( $(#[$cfg:meta])* $variant:ident($law:ident, $props:ident) $bb:ident $bw:ident $bm:ident $doc:literal; )*) => {
        /// The ball–mesh pairs of a model: one array per line of [`crate::contact_model_list!`].
        #[derive(Debug, Clone, Default)]
        pub struct MeshContacts {
            $(
                $(#[$cfg])*
                #[doc = concat!($doc, ", ball-mesh.")]
                pub $bm: MeshContactArray<$crate::contact_model::$law>,
            )*
        }

        /// Pairs found at a rebuild, one list per model, routed by their row's props.
        #[derive(Default)]
        pub(crate) struct NewMeshPairs {
            $( $(#[$cfg])* $bm: Vec<NewPair<<$crate::contact_model::$law as ContactLaw>::State>>, )*
        }

        impl NewMeshPairs {
            /// Adds pair `key` made by table row `row` (`props`).
            pub(crate) fn push(
                &mut self,
                props: &$crate::contact_model::ModelProps,
                key: (u32, u32),
                row: u32,
                pair: &$crate::contact_model::PairInfo,
                cands: Vec<u32>,
            ) {
                match props {
                    $(
                        $(#[$cfg])*
                        $crate::contact_model::ModelProps::$variant(p) => self.$bm.push((
                            key,
                            row,
                            $crate::contact_model::$law::new_state(p, pair),
                            cands,
                        )),
                    )*
                }
            }
            /// Replaces the pairs of `c` by these (sorted by key per model); `pos`: the balls'
            /// positions.
            pub(crate) fn replace(
                self,
                c: &mut MeshContacts,
                meshes: &[MeshBody],
                pos: &[$crate::math::Vec3],
            ) {
                $(
                    $(#[$cfg])*
                    {
                        let mut v = self.$bm;
                        v.sort_by_key(|x| x.0);
                        c.$bm.rebuild_from(v, meshes, pos);
                    }
                )*
            }
        }
    };
}
crate::contact_model_list!(__mesh_arrays!());

/// Applies `$body` to every ball–mesh array in the order of [`crate::contact_model_list!`],
/// binding the array to `$arr` and the law type to `$law`.
#[macro_export]
#[doc(hidden)]
macro_rules! for_each_mesh_array {
    ($contacts:expr, |$arr:ident, $law:ident| $body:block) => {
        $crate::contact_model_list!(__each_mesh_array!(__borrow_mut ($contacts) $arr $law $body))
    };
}

/// Same as [`for_each_mesh_array!`] with shared references.
#[macro_export]
#[doc(hidden)]
macro_rules! for_each_mesh_array_ref {
    ($contacts:expr, |$arr:ident, $law:ident| $body:block) => {
        $crate::contact_model_list!(__each_mesh_array!(__borrow_ref ($contacts) $arr $law $body))
    };
}

/// The expansion of [`for_each_mesh_array!`].
#[macro_export]
#[doc(hidden)]
macro_rules! __each_mesh_array {
    (($borrow:ident ($contacts:expr) $arr:ident $lawv:ident $body:block)
     $( $(#[$cfg:meta])* $variant:ident($law:ident, $props:ident) $bb:ident $bw:ident $bm:ident $doc:literal; )*) => {{
        $(
            $(#[$cfg])*
            {
                #[allow(dead_code)]
                type $lawv = $crate::contact_model::$law;
                let $arr = $crate::$borrow!($contacts.$bm);
                $body
            }
        )*
    }};
}

impl MeshContacts {
    /// Number of pairs (output slots) over every model.
    pub fn len(&self) -> usize {
        let mut n = 0;
        for_each_mesh_array_ref!(self, |a, L| {
            n += a.len();
        });
        n
    }
    /// True when there is no pair.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The ball index of every pair, in the global order of the output slots.
    pub(crate) fn balls(&self) -> Vec<u32> {
        let mut v = Vec::with_capacity(self.len());
        for_each_mesh_array_ref!(self, |a, L| {
            v.extend(a.keys.iter().map(|k| k.0));
        });
        v
    }
}
