//! The automatic time-step estimate: per-ball stiffnesses from the contact states, the stable limit
//! √(m/k), and the checks of a fixed step.

use super::*;
use crate::contact::ContactKernel;

/// Where the per-ball sums read each contact's stiffness row.
#[derive(Clone, Copy)]
enum Rows<'a> {
    /// A table of every contact's row, filled in one pass over the contact arrays.
    Table(&'a [StiffRow]),
    /// Each row evaluated where it is summed, once per end of its contact.
    Each,
}

/// A stable limit m/k (squared) and the index of the ball that sets it (`usize::MAX`: none).
type Limit = (f64, usize);

/// Every ball's diagonal stiffnesses (translational, rotational).
type BallSums = (Vec<Vec3>, Vec<Vec3>);

impl Model {
    /// Whether the estimate runs every cycle (the automatic step or density scaling, with a
    /// `timestep_interval` of 1): only then is the row table kept between estimates.
    fn estimates_every_cycle(&self) -> bool {
        (matches!(self.params.time_step, TimeStep::Auto(_)) || self.params.density_scaling)
            && self.params.timestep_interval == 1
    }

    /// Every contact's stiffness row into `rows` (global contact order), in a pass over the
    /// contact arrays in memory order.
    #[allow(unused_assignments)] // the last array of `for_each_contact_array!` advances offsets nobody reads
    fn fill_rows(&self, rows: &mut Vec<StiffRow>) {
        let c = &self.contacts;
        // Every row is overwritten below, so only a grown buffer is initialised.
        rows.resize(c.len() + self.mesh_contacts.len(), StiffRow::default());
        let (balls, walls) = (&self.balls, &self.walls);
        // Each array's rows, in the arrays' fixed order (the order `Csr::build` numbers them).
        let mut rest: &mut [StiffRow] = rows;
        for_each_contact_array_ref!(c, |a, bb, L| {
            let (rs, tail) = std::mem::take(&mut rest).split_at_mut(a.len());
            rest = tail;
            rs.par_chunks_mut(CHUNK).enumerate().for_each(|(ci, rs)| {
                let r = ci * CHUNK..ci * CHUNK + rs.len();
                if bb {
                    L::rows_bb(
                        &a.keys[r.clone()],
                        &a.state[r],
                        &balls.pos,
                        &balls.radius,
                        rs,
                    );
                } else {
                    for (k, row) in r.zip(rs.iter_mut()) {
                        *row = contact::stiffness_row_bw(a, balls, walls, k);
                    }
                }
            });
        });
        crate::for_each_mesh_array_ref!(self.mesh_contacts, |a, L| {
            let (rs, tail) = std::mem::take(&mut rest).split_at_mut(a.len());
            rest = tail;
            a.rows(balls, rs);
        });
    }

    /// The stiffness row of contact `g` (global contact order), evaluated as [`Self::fill_rows`]
    /// does (the per-contact row of a model's `rows_bb` gives the same bits as
    /// [`contact::scalar_row_bb`]).
    #[inline]
    #[allow(unused_assignments)] // the last array of the macros advances an offset nobody reads
    fn contact_row(&self, g: usize) -> StiffRow {
        let (balls, walls) = (&self.balls, &self.walls);
        let mut off = 0usize;
        for_each_contact_array_ref!(self.contacts, |a, bb, L| {
            if g < off + a.len() {
                let k = g - off;
                return if bb {
                    contact::scalar_row_bb::<L>(a.keys[k], &a.state[k], &balls.pos, &balls.radius)
                } else {
                    contact::stiffness_row_bw(a, balls, walls, k)
                };
            }
            off += a.len();
        });
        crate::for_each_mesh_array_ref!(self.mesh_contacts, |a, L| {
            if g < off + a.len() {
                return a.row(balls, g - off);
            }
            off += a.len();
        });
        unreachable!("contact {g} beyond the contact arrays")
    }

    /// Ball `b`'s diagonal stiffnesses (translational, rotational): its contacts' rows summed in
    /// its CSR order (those where it is end 1, then those where it is end 2, each in the global
    /// order), from either source of rows: the same bits.
    #[inline]
    fn ball_sums(&self, rows: Rows, b: usize) -> (Vec3, Vec3) {
        let (as_end1, as_end2) = self.csr.of(b);
        match rows {
            Rows::Table(t) => sum_rows(as_end1, as_end2, |g| &t[g as usize]),
            Rows::Each => sum_rows(as_end1, as_end2, |g| self.contact_row(g as usize)),
        }
    }

    /// The stable-step estimate (see [`Self::stable_limit`]) and, when `sums` is asked for or
    /// clumps need them, every ball's diagonal stiffnesses (translational, rotational).
    ///
    /// The rows come from a table kept by the model when the estimate runs every cycle (one pass
    /// over the contacts, in memory order); otherwise each is evaluated where a ball sums it
    /// (twice per contact, nothing kept: a fixed step's check after a rebuild needs no buffer
    /// of 72 B per contact). Without per-ball sums to return, each chunk of balls sums into a
    /// chunk-sized buffer and takes its limit straight away.
    pub(super) fn estimate(&mut self, sums: bool) -> (Limit, Option<BallSums>) {
        let table = if self.estimates_every_cycle() {
            let mut t = std::mem::take(&mut self.stiff_rows);
            self.fill_rows(&mut t);
            Some(t)
        } else {
            self.stiff_rows = Vec::new();
            None
        };
        let rows = table.as_deref().map_or(Rows::Each, Rows::Table);
        let out = if sums || !self.clumps.is_empty() {
            let n = self.balls.len();
            let mut kt = vec![Vec3::zeros(); n];
            let mut kr = vec![Vec3::zeros(); n];
            kt.par_chunks_mut(CHUNK)
                .zip(kr.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(|(ci, (ts, rs))| {
                    for (k, (t, r)) in ts.iter_mut().zip(rs.iter_mut()).enumerate() {
                        (*t, *r) = self.ball_sums(rows, ci * CHUNK + k);
                    }
                });
            let limit = self.stable_limit(&kt, &kr);
            (limit, Some((kt, kr)))
        } else {
            // Each ball's limit as soon as its sums are known (no chunk-sized buffers to clear
            // and read back): the same comparisons in the same order as `chunk_limit`.
            // (No clumps here, so no pebble to leave to its clump.)
            let (t2, who) = self.fold_limits(|r| {
                let mut best = (f64::INFINITY, usize::MAX);
                for i in r {
                    let (kt, kr) = self.ball_sums(rows, i);
                    self.ball_limit(i, &kt, &kr, &mut best);
                }
                best
            });
            ((t2.sqrt(), who), None)
        };
        if let Some(t) = table {
            self.stiff_rows = t;
        }
        out
    }

    /// The stable-step estimate min √(m/k) over balls and their free components (PFC), and the
    /// index of the ball that sets it (`usize::MAX` when no contact constrains any ball).
    fn stable_limit(&self, kt: &[Vec3], kr: &[Vec3]) -> Limit {
        let (mut t2, mut who) = self.fold_limits(|r| {
            let (a, b) = (&kt[r.clone()], &kr[r.clone()]);
            self.chunk_limit(r, a, b)
        });
        if !self.clumps.is_empty() {
            let c = self.clump_limit(kt, kr);
            if c.0 < t2 {
                (t2, who) = c;
            }
        }
        (t2.sqrt(), who)
    }

    /// `chunk(r)` for every chunk of `CHUNK` balls (in parallel), the smallest first one
    /// (`(∞, usize::MAX)` for none). Fixed chunks, so the same bits for any thread count.
    fn fold_limits(&self, chunk: impl Fn(std::ops::Range<usize>) -> Limit + Sync) -> Limit {
        let n = self.balls.len();
        let limits: Vec<Limit> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|ci| chunk(ci * CHUNK..((ci + 1) * CHUNK).min(n)))
            .collect();
        limits.into_iter().fold(
            (f64::INFINITY, usize::MAX),
            |a, x| if x.0 < a.0 { x } else { a },
        )
    }

    /// The smallest m/k (squared limit) of balls `r` (their stiffnesses `kt`, `kr`, indexed
    /// from `r.start`), and the ball that sets it.
    fn chunk_limit(&self, r: std::ops::Range<usize>, kt: &[Vec3], kr: &[Vec3]) -> Limit {
        let b = &self.balls;
        // √ and m/k are monotone and correctly rounded, so min √(m/k) = √(m / max k): one
        // division per ball and kind and one square root in all give the same bits as taking
        // √(m/k) of every component. (Only which ball is named can differ, and only where two
        // balls' limits differ by less than the rounding of √.)
        let mut best = (f64::INFINITY, usize::MAX);
        for (i, (kt, kr)) in r.zip(kt.iter().zip(kr)) {
            // A fixed component is not integrated, so it sets no limit (its contacts
            // still stiffen the free balls they touch).
            if b.is_pebble(i) {
                // Its clump's limit is taken below.
                continue;
            }
            self.ball_limit(i, kt, kr, &mut best);
        }
        best
    }

    /// Ball `i`'s limits m / max k (translation) and I / max k (rotation) over its free
    /// components, each taken into `best` where smaller.
    #[inline(always)]
    fn ball_limit(&self, i: usize, kt: &Vec3, kr: &Vec3, best: &mut Limit) {
        let b = &self.balls;
        let fix = b.fix[i];
        let (mut kt_max, mut kr_max) = (0.0f64, 0.0f64);
        for a in 0..3 {
            if kt[a] > kt_max && !fix.translation(a) {
                kt_max = kt[a];
            }
            if kr[a] > kr_max && !fix.rotation(a) {
                kr_max = kr[a];
            }
        }
        if kt_max > 0.0 {
            let t2 = b.mass[i] / kt_max;
            if t2 < best.0 {
                *best = (t2, i);
            }
        }
        if kr_max > 0.0 {
            let t2 = b.inertia[i] / kr_max;
            if t2 < best.0 {
                *best = (t2, i);
            }
        }
    }

    fn record_limit(&mut self, limit: f64, who: usize) {
        let who_id = if who == usize::MAX {
            0
        } else {
            self.balls.id[who]
        };
        self.dt_limit = (limit, who_id);
    }

    /// Recomputes the stable limit and, with the automatic step, the next step; with density
    /// scaling, the inertial masses.
    pub(super) fn update_time_step(&mut self) -> Result<()> {
        if self.balls.is_empty() {
            return Ok(());
        }
        let ((limit, who), sums) = self.estimate(self.params.density_scaling);
        self.record_limit(limit, who);
        if let Some((kt, kr)) = sums.filter(|_| self.params.density_scaling) {
            let dt = self.dt;
            let s = self.params.safety_factor;
            let b = &mut self.balls;
            b.ensure_inertial();
            for i in 0..b.len() {
                if b.is_pebble(i) {
                    continue; // never: clumps refuse density scaling
                }
                let kmax = kt[i].max();
                let rmax = kr[i].max();
                b.inertial_mass[i] = if kmax > 0.0 {
                    kmax * (dt / s).powi(2)
                } else {
                    b.mass[i]
                };
                b.inertial_inertia[i] = if rmax > 0.0 {
                    rmax * (dt / s).powi(2)
                } else {
                    b.inertia[i]
                };
            }
            return Ok(());
        }
        match self.params.time_step {
            TimeStep::Auto(_) => {
                self.dt = if limit.is_finite() {
                    (self.params.safety_factor * limit).min(self.params.max_time_step)
                } else {
                    self.params.max_time_step
                };
                Ok(())
            }
            TimeStep::Fixed(dt) => {
                self.dt = dt;
                self.check_fixed_step(limit, who)
            }
        }
    }

    /// A fixed step above the stable limit is an error. Changes nothing but the recorded limit, so
    /// an extra check never changes the trajectory (restarts stay bitwise).
    pub(super) fn check_time_step(&mut self) -> Result<()> {
        if self.balls.is_empty()
            || self.params.density_scaling
            || !matches!(self.params.time_step, TimeStep::Fixed(_))
        {
            return Ok(());
        }
        let ((limit, who), _) = self.estimate(false);
        self.record_limit(limit, who);
        self.check_fixed_step(limit, who)
    }

    fn check_fixed_step(&self, limit: f64, who: usize) -> Result<()> {
        match self.params.time_step {
            TimeStep::Fixed(dt) if dt > limit => Err(Error::TimeStepTooLarge {
                dt,
                limit,
                ball: if who == usize::MAX {
                    0
                } else {
                    self.balls.id[who]
                },
                cycle: self.cycle,
            }),
            _ => Ok(()),
        }
    }

    /// The stable-step estimate of the last time-step update (s) and the id of the ball setting it.
    pub fn stable_time_step(&self) -> (f64, u64) {
        self.dt_limit
    }
}

/// A ball's diagonal stiffnesses from its CSR entries `as_end1`, `as_end2` in that order, each
/// row from `row` (a reference into the table, read in place: a row copied whole to the stack
/// and read back in other halves stalled on store forwarding, 63 % of `ball_sums`' samples on one
/// load in AG_SS20's genesis; or a row evaluated where it is summed).
#[inline(always)]
fn sum_rows<R: std::borrow::Borrow<StiffRow>>(
    as_end1: &[u32],
    as_end2: &[u32],
    row: impl Fn(u32) -> R,
) -> (Vec3, Vec3) {
    let (mut t, mut r) = (Vec3::zeros(), Vec3::zeros());
    for &g in as_end1 {
        let x = row(g);
        t += x.borrow().trans;
        r += x.borrow().rot1;
    }
    for &g in as_end2 {
        let x = row(g);
        t += x.borrow().trans;
        r += x.borrow().rot2;
    }
    (t, r)
}
