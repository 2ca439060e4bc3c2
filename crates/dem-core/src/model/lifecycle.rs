//! The contact lifecycle beside detection: the Verlet-skin rebuild, the reorder of balls and contacts
//! for locality, contacts created within a gap, and the preparation before a cycle.

use super::*;
use crate::contact::permute_in_place;

impl Model {
    // ------------------------------------------------------------------ contact detection

    fn default_skin(&self) -> f64 {
        if let Some(s) = self.params.skin {
            return s;
        }
        let n = self.balls.len().max(1) as f64;
        let mean = self.balls.radius.iter().sum::<f64>() / n;
        if mean > 0.0 { 0.2 * mean } else { 1e-3 }
    }

    /// Re-detects contacts: candidate pairs within the skin, merged with existing contacts (which
    /// keep their history) and persistent ones (wet bridges, bonds).
    pub(crate) fn rebuild(&mut self) {
        if self.detect.skin <= 0.0 {
            self.detect.skin = self.default_skin();
        }
        let skin = self.detect.skin;
        self.ensure_routes();
        if self.params.reorder_interval > 0
            && self
                .detect
                .rebuilds
                .is_multiple_of(self.params.reorder_interval)
        {
            self.reorder();
        }
        let mut cand = detect::ball_pairs(&self.balls.pos, &self.balls.radius, skin);
        if !self.clumps.is_empty() {
            cand.retain(|&(i, j)| !self.same_clump(i, j));
        }
        let mut claimed = vec![false; cand.len()];
        let wcand = detect::ball_wall_pairs(&self.balls.pos, &self.balls.radius, &self.walls, skin);
        let mut wclaimed = vec![false; wcand.len()];
        for_each_contact_array!(self.contacts, |a, bb, L| {
            let (c, cl) = if bb {
                (&cand, &mut claimed)
            } else {
                (&wcand, &mut wclaimed)
            };
            let mut p = 0usize;
            let keep: Vec<bool> = (0..a.len())
                .map(|r| {
                    let k = if bb { sort_key(a.keys[r]) } else { a.keys[r] };
                    while p < c.len() && c[p] < k {
                        p += 1;
                    }
                    if p < c.len() && c[p] == k {
                        cl[p] = true;
                        true
                    } else {
                        L::persistent(&a.state[r])
                    }
                })
                .collect();
            a.retain_index(|r| keep[r]);
        });
        // New contacts, routed by the assignment table.
        let new_bb = self.route_ball_pairs(
            cand.iter()
                .zip(&claimed)
                .filter(|(_, c)| !**c)
                .map(|(p, _)| *p),
        );
        let new = self.route_wall_pairs(
            wcand
                .iter()
                .zip(&wclaimed)
                .filter(|(_, c)| !**c)
                .map(|(p, _)| *p),
        );
        // The candidate lists go before the arrays grow and the CSR is rebuilt.
        drop((cand, claimed, wcand, wclaimed));
        new_bb.merge_into(&mut self.contacts, true);
        new.merge_into(&mut self.contacts, false);
        self.detect_mesh_pairs(skin);
        self.detect.pos_at_build.clone_from(&self.balls.pos);
        self.detect.wall_moved = 0.0;
        self.detect.rebuilds += 1;
        self.after_contacts_changed();
        self.changes.done(Due::Rebuild);
    }

    /// Reorders the balls along a Morton curve of the detection cells, for memory locality.
    fn reorder(&mut self) {
        let n = self.balls.len();
        if n < 2 {
            return;
        }
        let r_max = self.balls.radius.iter().cloned().fold(0.0, f64::max);
        let perm = detect::morton_order(&self.balls.pos, 2.0 * r_max + self.detect.skin);
        if perm.iter().enumerate().all(|(k, &p)| k == p as usize) {
            return;
        }
        let mut inv = vec![0u32; n];
        for (k, &p) in perm.iter().enumerate() {
            inv[p as usize] = k as u32;
        }
        self.balls.permute(&perm);
        self.detect.pos_at_build = perm
            .iter()
            .map(|&k| self.detect.pos_at_build[k as usize])
            .collect();
        for_each_contact_array!(self.contacts, |a, bb, L| {
            for k in a.keys.iter_mut() {
                k.0 = inv[k.0 as usize];
                if bb {
                    k.1 = inv[k.1 as usize];
                }
            }
            resort(a, bb);
        });
        crate::for_each_mesh_array!(self.mesh_contacts, |a, L| {
            a.renumber_balls(&inv);
        });
        self.rebuild_id_index();
    }

    /// Called whenever the set of contacts changed: the CSR and output buffers follow.
    pub(crate) fn after_contacts_changed(&mut self) {
        let mesh_balls = self.mesh_contacts.balls();
        // The old list goes before the new one is built, so the two are never alive together.
        self.csr = Csr::default();
        self.csr = Csr::build(self.balls.len(), &self.contacts, &mesh_balls);
        let n = self.contacts.len() + mesh_balls.len();
        // Grown to the exact count: `resize` alone would double the capacity (72 B per contact).
        self.out.reserve_exact(n.saturating_sub(self.out.len()));
        self.out.resize(n, ContactOut::default());
        if self.params.energy_tracking {
            self.work.reserve_exact(n.saturating_sub(self.work.len()));
            self.work.resize(n, [0.0; 2]);
        } else {
            self.work.clear();
        }
        self.changes.contacts_changed();
    }

    /// Makes sure contacts exist for every routed pair of balls whose gap is at most `gap`
    /// (beyond the skin too), keeping existing contacts. Used by make_wet and bonding.
    pub fn create_contacts_within(&mut self, gap: f64) -> Result<usize> {
        crate::error::check_non_negative("gap", gap)?;
        self.prepare_detection();
        self.ensure_routes();
        let r_max = self.balls.radius.iter().cloned().fold(0.0, f64::max);
        let cand: Vec<(u32, u32)> = detect::ball_pairs(
            &self.balls.pos,
            &self.balls.radius,
            gap + 4.0 * TOUCH * r_max,
        )
        .into_iter()
        .filter(|&(i, j)| {
            if self.same_clump(i, j) {
                return false;
            }
            let (iu, ju) = (i as usize, j as usize);
            let d = (self.balls.pos[ju] - self.balls.pos[iu]).norm();
            d - self.balls.radius[iu] - self.balls.radius[ju]
                <= gap + touch_tol(self.balls.radius[iu], self.balls.radius[ju])
        })
        .collect();
        let mut exists = vec![false; cand.len()];
        for_each_contact_array_ref!(self.contacts, |a, bb, L| {
            if bb {
                for k in &a.keys {
                    if let Ok(p) = cand.binary_search(&sort_key(*k)) {
                        exists[p] = true;
                    }
                }
            }
        });
        let new = self.route_ball_pairs(
            cand.iter()
                .zip(&exists)
                .filter(|(_, e)| !**e)
                .map(|(p, _)| *p),
        );
        let added = new.len();
        drop((cand, exists));
        new.merge_into(&mut self.contacts, true);
        if added > 0 {
            self.after_contacts_changed();
        }
        Ok(added)
    }

    fn prepare_detection(&mut self) {
        if self.changes.is(Due::Rebuild) {
            self.rebuild();
        }
    }

    /// Brings contacts and forces up to date with the current configuration (done automatically
    /// before cycling): rebuilds contacts if needed and runs a force pass with a zero time step
    /// so forces, overlaps and stiffnesses are current.
    pub fn prepare(&mut self) -> Result<()> {
        let pool = self.pool.clone();
        match pool {
            Some(p) => p.install(|| self.prepare_inner()),
            None => self.prepare_inner(),
        }
    }

    pub(super) fn prepare_inner(&mut self) -> Result<()> {
        self.resolve_indices();
        self.prepare_detection();
        if self.changes.is(Due::Prime) {
            self.force_pass(0.0)?;
            self.after_forces(0.0);
            self.sync_forces();
            self.changes.primed();
        }
        if self.changes.take(Due::CheckDt) {
            if self.changes.take(Due::DtInit) {
                self.update_time_step()?;
            } else {
                self.check_time_step()?;
            }
        }
        Ok(())
    }
}

fn resort<L: ContactLaw>(a: &mut ContactArray<L>, bb: bool) {
    let mut idx: Vec<u32> = (0..a.len() as u32).collect();
    if bb {
        idx.sort_by_key(|&k| sort_key(a.keys[k as usize]));
    } else {
        idx.sort_by_key(|&k| a.keys[k as usize]);
    }
    let mut seen = vec![false; idx.len()];
    permute_in_place(&mut a.keys, &idx, &mut seen);
    permute_in_place(&mut a.entry, &idx, &mut seen);
    permute_in_place(&mut a.state, &idx, &mut seen);
}
