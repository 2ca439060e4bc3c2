//! The automatic time-step estimate: per-ball stiffnesses from the contact states, the stable limit
//! √(m/k), and the checks of a fixed step.

use super::*;
use crate::contact::ContactKernel;

impl Model {
    /// Per-ball diagonal stiffnesses (translational, rotational) from the current contact states.
    ///
    /// Each contact's stiffness row is evaluated once, in a pass over the contact arrays in
    /// memory order, into a scratch buffer kept by the model; each ball then sums its rows in its
    /// CSR order (the same order, so the same bits, as evaluating each contact once per end).
    #[allow(unused_assignments)] // the last array of `for_each_contact_array!` advances offsets nobody reads
    fn ball_stiffness(&mut self) -> (Vec<Vec3>, Vec<Vec3>) {
        let mut rows = std::mem::take(&mut self.stiff_rows);
        let n = self.balls.len();
        let c = &self.contacts;
        // Every row is overwritten below, so only a grown buffer is initialised.
        rows.resize(c.len() + self.mesh_contacts.len(), StiffRow::default());
        let (balls, walls) = (&self.balls, &self.walls);
        // Each array's rows, in the arrays' fixed order (the order `Csr::build` numbers them).
        let mut rest: &mut [StiffRow] = &mut rows;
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
        let mut kt = vec![Vec3::zeros(); n];
        let mut kr = vec![Vec3::zeros(); n];
        let csr = &self.csr;
        let table = &rows;
        kt.par_chunks_mut(CHUNK)
            .zip(kr.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(ci, (ts, rs))| {
                for (k, (t, r)) in ts.iter_mut().zip(rs.iter_mut()).enumerate() {
                    let b = ci * CHUNK + k;
                    let (as_end1, as_end2) = csr.of(b);
                    for &g in as_end1 {
                        let x = &table[g as usize];
                        *t += x.trans;
                        *r += x.rot1;
                    }
                    for &g in as_end2 {
                        let x = &table[g as usize];
                        *t += x.trans;
                        *r += x.rot2;
                    }
                }
            });
        self.stiff_rows = rows;
        (kt, kr)
    }

    /// The stable-step estimate min √(m/k) over balls and their free components (PFC), and the
    /// index of the ball that sets it (`usize::MAX` when no contact constrains any ball).
    fn stable_limit(&self, kt: &[Vec3], kr: &[Vec3]) -> (f64, usize) {
        let b = &self.balls;
        let n = b.len();
        // √ and m/k are monotone and correctly rounded, so min √(m/k) = √(m / max k): one
        // division per ball and kind and one square root in all give the same bits as taking
        // √(m/k) of every component. (Only which ball is named can differ, and only where two
        // balls' limits differ by less than the rounding of √.)
        let limits: Vec<(f64, usize)> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|ci| {
                let mut best = (f64::INFINITY, usize::MAX);
                for i in ci * CHUNK..((ci + 1) * CHUNK).min(n) {
                    // A fixed component is not integrated, so it sets no limit (its contacts
                    // still stiffen the free balls they touch).
                    if b.is_pebble(i) {
                        // Its clump's limit is taken below.
                        continue;
                    }
                    let fix = b.fix[i];
                    let (mut kt_max, mut kr_max) = (0.0f64, 0.0f64);
                    for a in 0..3 {
                        if kt[i][a] > kt_max && !fix.translation(a) {
                            kt_max = kt[i][a];
                        }
                        if kr[i][a] > kr_max && !fix.rotation(a) {
                            kr_max = kr[i][a];
                        }
                    }
                    if kt_max > 0.0 {
                        let t2 = b.mass[i] / kt_max;
                        if t2 < best.0 {
                            best = (t2, i);
                        }
                    }
                    if kr_max > 0.0 {
                        let t2 = b.inertia[i] / kr_max;
                        if t2 < best.0 {
                            best = (t2, i);
                        }
                    }
                }
                best
            })
            .collect();
        let (mut t2, mut who) =
            limits.into_iter().fold(
                (f64::INFINITY, usize::MAX),
                |a, x| if x.0 < a.0 { x } else { a },
            );
        if !self.clumps.is_empty() {
            let c = self.clump_limit(kt, kr);
            if c.0 < t2 {
                (t2, who) = c;
            }
        }
        (t2.sqrt(), who)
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
        let (kt, kr) = self.ball_stiffness();
        let (limit, who) = self.stable_limit(&kt, &kr);
        self.record_limit(limit, who);
        if self.params.density_scaling {
            let dt = self.dt;
            let s = self.params.safety_factor;
            let b = &mut self.balls;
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
        let (kt, kr) = self.ball_stiffness();
        let (limit, who) = self.stable_limit(&kt, &kr);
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
