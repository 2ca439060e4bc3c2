//! The contact-model assignment table and the routes it compiles to (group pair → model row), and the
//! routing of new ball-ball and ball-wall pairs into the contact arrays.

use super::*;
use crate::contact::NewContacts;

impl Model {
    // ------------------------------------------------------------------ assignment table

    /// Sets the model for contacts between groups `a` and `b` (ball or wall groups; `"*"` is any).
    /// Applies to contacts created from now on; [`Model::apply_assignments`] re-assigns existing
    /// ones.
    pub fn set_contact_model(&mut self, a: &str, b: &str, props: ModelProps) -> Result<()> {
        self.table.set(a, b, props)?;
        self.changes.table_changed();
        Ok(())
    }

    /// Replaces the whole assignment table (validated).
    pub fn set_assignment_table(&mut self, table: AssignmentTable) -> Result<()> {
        table.validate()?;
        self.table = table;
        self.changes.table_changed();
        Ok(())
    }

    /// The assignment table.
    pub fn assignment_table(&self) -> &AssignmentTable {
        &self.table
    }

    /// Discards every contact that is not a bond and re-creates the contacts from the table (their
    /// history is lost), like PFC's `cmat apply`.
    pub fn apply_assignments(&mut self) {
        for_each_contact_array!(self.contacts, |a, _bb, L| {
            let keep: Vec<bool> = a.state.iter().map(L::bonded).collect();
            a.retain_index(|r| keep[r]);
        });
        self.after_contacts_changed();
        self.changes.contacts_discarded();
    }

    pub(super) fn ensure_routes(&mut self) {
        if !self.changes.take(Due::Routes) {
            return;
        }
        let ng = self.groups.len();
        self.routes_bb = vec![NO_ROUTE; ng * ng];
        for a in 0..ng {
            for b in 0..ng {
                if let Some(r) = self.table.lookup(&self.groups[a], &self.groups[b]) {
                    self.routes_bb[a * ng + b] = r as u32;
                }
            }
        }
        let nw = self.walls.len();
        self.routes_bw = vec![NO_ROUTE; ng * nw];
        for a in 0..ng {
            for (w, wall) in self.walls.iter().enumerate() {
                if let Some(r) = self.table.lookup(&self.groups[a], &wall.group) {
                    self.routes_bw[a * nw + w] = r as u32;
                }
            }
        }
        self.routes_bm = self.mesh_routes();
    }

    pub(super) fn pair_info(&self, i: usize, j: usize) -> PairInfo {
        PairInfo {
            r1: self.balls.radius[i],
            r2: self.balls.radius[j],
            m1: self.balls.mass[i],
            m2: self.balls.mass[j],
            wall: false,
        }
    }

    fn wall_pair_info(&self, i: usize) -> PairInfo {
        PairInfo {
            r1: self.balls.radius[i],
            r2: f64::INFINITY,
            m1: self.balls.mass[i],
            m2: f64::INFINITY,
            wall: true,
        }
    }
}

impl Model {
    /// New contacts for ball pairs (i, j), routed by the assignment table (no row: no contact).
    pub(super) fn route_ball_pairs(
        &self,
        pairs: impl Iterator<Item = (u32, u32)> + Clone,
    ) -> NewContacts {
        let ng = self.groups.len();
        let route = |(i, j): (u32, u32)| {
            self.routes_bb
                [self.balls.group[i as usize] as usize * ng + self.balls.group[j as usize] as usize]
        };
        let mut new = self.reserved(pairs.clone().map(route));
        for (i, j) in pairs {
            let (iu, ju) = (i as usize, j as usize);
            let r = route((i, j));
            if r != NO_ROUTE {
                new.push(
                    &self.table.rows[r as usize].props,
                    (i, j),
                    r,
                    &self.pair_info(iu, ju),
                );
            }
        }
        new
    }

    /// New contacts for (ball, wall) pairs, routed by the assignment table.
    pub(super) fn route_wall_pairs(
        &self,
        pairs: impl Iterator<Item = (u32, u32)> + Clone,
    ) -> NewContacts {
        let nw = self.walls.len();
        let route = |(i, w): (u32, u32)| {
            self.routes_bw[self.balls.group[i as usize] as usize * nw + w as usize]
        };
        let mut new = self.reserved(pairs.clone().map(route));
        for (i, w) in pairs {
            let iu = i as usize;
            let r = route((i, w));
            if r != NO_ROUTE {
                new.push(
                    &self.table.rows[r as usize].props,
                    (i, w),
                    r,
                    &self.wall_pair_info(iu),
                );
            }
        }
        new
    }

    /// New-contact lists with room for exactly the contacts of `routes` (one table row or
    /// `NO_ROUTE` per pair), so that they never grow by doubling.
    fn reserved(&self, routes: impl Iterator<Item = u32>) -> NewContacts {
        let mut count = vec![0usize; self.table.rows.len()];
        for r in routes.filter(|&r| r != NO_ROUTE) {
            count[r as usize] += 1;
        }
        let mut new = NewContacts::default();
        for (row, &k) in self.table.rows.iter().zip(&count) {
            if k > 0 {
                new.reserve_more(&row.props, k);
            }
        }
        new
    }
}
