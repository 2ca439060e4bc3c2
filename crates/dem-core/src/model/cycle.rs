//! The cycle: `cycle` and its observed and controlled variants, `step` as one call per stage (law
//! of motion with the gather, wall motion, detection, force pass, boundary work and servos, clock,
//! time step, kinetic-energy check, histories), the integrator, the force pass, and the
//! deterministic sums the energies use.

use super::*;
use crate::math::sgn;

impl Model {
    // ------------------------------------------------------------------ the cycle

    /// Runs `n` cycles.
    pub fn cycle(&mut self, n: u64) -> Result<()> {
        self.cycle_with(n, |_| true).map(|_| ())
    }

    /// Runs up to `n` cycles, calling `observer` after every cycle (it should be cheap; throttle
    /// any drawing yourself); the run stops early when the observer returns `false`. Returns the
    /// cycles done. Splitting a run into several calls gives the same result as one call.
    pub fn cycle_with(
        &mut self,
        n: u64,
        mut observer: impl FnMut(&Progress) -> bool + Send,
    ) -> Result<u64> {
        let pool = self.pool.clone();
        let mut run = || -> Result<u64> {
            self.prepare_inner()?;
            self.changes.set(Due::CheckDt);
            for k in 0..n {
                self.step()?;
                let last = k + 1 == n;
                if last {
                    self.sync_forces();
                }
                let p = Progress {
                    done: k + 1,
                    total: n,
                    cycle: self.cycle,
                    time: self.time,
                };
                if !observer(&p) {
                    if !last {
                        self.sync_forces();
                    }
                    return Ok(k + 1);
                }
            }
            Ok(n)
        };
        match pool {
            Some(p) => p.install(run),
            None => run(),
        }
    }

    /// Runs up to `n` cycles, handing the model itself to `control` after every cycle, so that a
    /// test protocol can read wall stresses and positions and steer walls, servos, contact
    /// properties or parameters cycle by cycle without the cost of a `cycle(1)` call per cycle.
    /// What `control` changes takes effect from the next cycle (a change that needs the forces
    /// primed or the time step re-estimated gets it before that cycle, as at the start of a
    /// `cycle` call). The run stops early when `control` returns `false`. Returns the cycles
    /// done.
    ///
    /// Ball forces ([`crate::BallStore`]'s `force` column, [`Model::unbalanced_force`],
    /// [`Model::unbalanced_ratio`]) are gathered lazily inside the cycle; call
    /// [`Model::gather_forces`] in `control` before reading them.
    pub fn cycle_controlled(
        &mut self,
        n: u64,
        mut control: impl FnMut(&mut Model, &Progress) -> bool + Send,
    ) -> Result<u64> {
        let pool = self.pool.clone();
        let mut run = || -> Result<u64> {
            self.prepare_inner()?;
            self.changes.set(Due::CheckDt);
            for k in 0..n {
                self.step()?;
                let p = Progress {
                    done: k + 1,
                    total: n,
                    cycle: self.cycle,
                    time: self.time,
                };
                let go = control(self, &p);
                if !go || k + 1 == n {
                    self.sync_forces();
                    return Ok(k + 1);
                }
                if self.changes.is(Due::Prime) || self.changes.is(Due::DtInit) {
                    self.prepare_inner()?;
                }
            }
            Ok(n)
        };
        match pool {
            Some(p) => p.install(run),
            None => run(),
        }
    }

    /// Sets every ball's velocity and spin to zero (PFC's `calm`): used while a cloud of
    /// overlapping grains relaxes, so that the energy stored in its overlaps does not fling the
    /// grains across the vessel.
    pub fn calm(&mut self) {
        for v in self.balls.vel.iter_mut() {
            *v = Vec3::zeros();
        }
        for w in self.balls.spin.iter_mut() {
            *w = Vec3::zeros();
        }
        self.calm_clumps();
    }

    /// Gathers the contact forces and moments of the last force pass onto the balls (the
    /// `force` and `moment` columns), as the end of every `cycle` call does. Only needed inside
    /// [`Model::cycle_controlled`]'s `control`.
    pub fn gather_forces(&mut self) {
        self.sync_forces();
    }

    /// Re-resolves the tables that name groups and walls by index (each group's damping factor,
    /// each servo's wall) when an edit made them due.
    pub(super) fn resolve_indices(&mut self) {
        if self.changes.take(Due::Damping) {
            self.damping = self.damping_by_group();
        }
        if self.changes.take(Due::ServoWalls) {
            self.servo_walls = self
                .servos
                .iter()
                .map(|s| self.wall_index(&s.wall).ok())
                .collect();
        }
    }

    /// One cycle, one call per stage (PFC's order; each stage is documented where it is
    /// defined, and [`Stage`] names them for [`Model::set_stage_timing`]):
    ///
    /// 1. [law of motion](Model::law_of_motion) — the gather of the last force pass runs
    ///    inside it, ball by ball;
    /// 2. [wall motion](Model::move_walls);
    /// 3. [contact detection](Model::detect_if_needed), when needed;
    /// 4. [force pass](Model::force_pass) over every contact array;
    /// 5. [boundary work and servos](Model::after_forces);
    /// 6. the clock advances ([`Model::advance_clock`], not timed);
    /// 7. [time step](Model::next_time_step) for the next cycle;
    /// 8. [kinetic-energy check](Model::check_kinetic_energy);
    /// 9. [history samples](Model::record_history).
    fn step(&mut self) -> Result<()> {
        self.resolve_indices();
        let dt = self.dt;
        let rep = self.timed(Stage::LawOfMotion, |m| m.law_of_motion(dt))?;
        self.timed(Stage::WallMotion, |m| m.move_walls(dt));
        self.timed(Stage::Detection, |m| m.detect_if_needed(rep.max_disp2));
        self.timed(Stage::ForcePass, |m| m.force_pass(dt))?;
        self.timed(Stage::Servos, |m| m.after_forces(dt));
        self.advance_clock(dt, &rep);
        self.timed(Stage::TimeStep, |m| m.next_time_step())?;
        self.timed(Stage::EnergyCheck, |m| m.check_kinetic_energy())?;
        self.timed(Stage::History, |m| m.record_history());
        Ok(())
    }

    /// Stage 1, the law of motion, parallel over balls: each ball first sums the contact forces
    /// and moments of the last force pass (the gather, in its fixed CSR order), then moves by
    /// central differences with local damping. Velocities are at half steps: the update from
    /// v(t − Δt_prev/2) to v(t + Δt/2) spans ½(Δt_prev + Δt), which is Δt for a constant step.
    /// Errors when some ball's state is not finite.
    fn law_of_motion(&mut self, dt: f64) -> Result<IntegrateReport> {
        let h = if self.prev_dt > 0.0 {
            0.5 * (self.prev_dt + dt)
        } else {
            dt
        };
        let mut rep = self.integrate(h, dt);
        if !self.clumps.is_empty() {
            let c = self.move_clumps(h, dt);
            rep.max_disp2 = rep.max_disp2.max(c.max_disp2);
            rep.bad = rep.bad.or(c.bad);
            rep.damping_work += c.damping_work;
            rep.body_work += c.body_work;
        }
        if let Some(i) = rep.bad {
            return Err(Error::Unstable {
                kind: Instability::NonFinite,
                cycle: self.cycle + 1,
                detail: format!(
                    "ball id {} has a non-finite position, velocity or spin (position {:?}, velocity {:?})",
                    self.balls.id[i],
                    crate::math::arr(&self.balls.pos[i]),
                    crate::math::arr(&self.balls.vel[i])
                ),
            });
        }
        Ok(rep)
    }

    /// Stage 2: every wall moves by its velocity over `dt`; the bound of the wall motion since
    /// the last detection grows by each wall's surface speed.
    fn move_walls(&mut self, dt: f64) {
        for w in self.walls.iter_mut() {
            self.detect.wall_moved += w.surface_speed() * dt;
            w.advance(dt);
        }
        self.move_meshes(dt);
    }

    /// Stage 3: contact detection (the Verlet-skin [`rebuild`](Model::rebuild)) when an edit
    /// asked for it, some ball moved more than half the skin since the last one (`max_disp2`:
    /// the largest squared displacement), or a ball's and the walls' motions together may have
    /// closed the skin. The time step is checked after a rebuild.
    fn detect_if_needed(&mut self, max_disp2: f64) {
        let md = max_disp2.sqrt();
        let skin = self.detect.skin;
        if self.changes.is(Due::Rebuild) || 2.0 * md >= skin || md + self.detect.wall_moved >= skin
        {
            self.rebuild();
            self.changes.set(Due::CheckDt);
        }
    }

    /// Stage 6 (not timed): the forces are current, and the cycle counter, the time, the last
    /// step and the energies of the law of motion advance.
    fn advance_clock(&mut self, dt: f64, rep: &IntegrateReport) {
        self.changes.done(Due::Prime);
        self.cycle += 1;
        self.prev_dt = dt;
        self.time += dt;
        if self.params.energy_tracking {
            self.energy.local_damping += rep.damping_work;
            self.energy.body_work += rep.body_work;
        }
        if let Some(t) = self.stage_times.as_deref_mut() {
            t.cycles += 1;
        }
    }

    /// Stage 7: the time step of the next cycle. With the automatic step (or density scaling) it
    /// is re-estimated every `timestep_interval` cycles; otherwise a fixed step is checked against
    /// the stable limit when something made a check due (a rebuild, the start of a run).
    fn next_time_step(&mut self) -> Result<()> {
        let auto =
            matches!(self.params.time_step, TimeStep::Auto(_)) || self.params.density_scaling;
        let check = self.changes.take(Due::CheckDt);
        if auto && self.cycle.is_multiple_of(self.params.timestep_interval) {
            self.update_time_step()
        } else if check {
            self.check_time_step()
        } else {
            Ok(())
        }
    }

    /// Stage 8: every `check_interval` cycles, the kinetic energy must be finite and must not
    /// have grown more than `kinetic_energy_growth_limit` times since the last check (the floor of
    /// the reference is ½ Σm · 1 m²/s²).
    fn check_kinetic_energy(&mut self) -> Result<()> {
        if !self.cycle.is_multiple_of(self.params.check_interval) {
            return Ok(());
        }
        let ke = self.kinetic_energy();
        let floor = if self.clumps.is_empty() {
            0.5 * self.balls.mass.iter().sum::<f64>()
        } else {
            0.5 * self.total_mass()
        };
        let reference = self.ke_checked.max(floor);
        if !ke.is_finite() || ke > self.params.kinetic_energy_growth_limit * reference {
            return Err(Error::Unstable {
                kind: Instability::KineticEnergyBlowUp,
                cycle: self.cycle,
                detail: format!(
                    "kinetic energy {ke:e} J grew more than {}× since cycle {} ({:e} J)",
                    self.params.kinetic_energy_growth_limit,
                    self.cycle - self.params.check_interval,
                    self.ke_checked
                ),
            });
        }
        self.ke_checked = ke;
        Ok(())
    }

    /// Stage 9: a history row when one is due (the ball forces are gathered for it first).
    fn record_history(&mut self) {
        if self.history.due(self.cycle) {
            self.sync_forces();
            let row = self.history_row();
            self.history.push(row);
        }
    }

    fn integrate(&mut self, h: f64, dt: f64) -> IntegrateReport {
        // Without clumps the pebble test is compiled out (no column read per ball).
        match (self.params.energy_tracking, self.clumps.is_empty()) {
            (true, true) => self.integrate_impl::<true, false>(h, dt),
            (true, false) => self.integrate_impl::<true, true>(h, dt),
            (false, true) => self.integrate_impl::<false, false>(h, dt),
            (false, false) => self.integrate_impl::<false, true>(h, dt),
        }
    }

    /// The law of motion (central differences with PFC local damping F_d = −α|F| sign(v), per
    /// component); reports the largest displacement since the last rebuild and the first ball
    /// whose state is not finite.
    fn integrate_impl<const ENERGY: bool, const CLUMPS: bool>(
        &mut self,
        h: f64,
        dt: f64,
    ) -> IntegrateReport {
        let alphas = &self.damping;
        let g = v3(self.params.gravity);
        let b = &mut self.balls;
        let build = &self.detect.pos_at_build;
        let (pos, vel, spin) = (&mut b.pos, &mut b.vel, &mut b.spin);
        let (force, moment) = (&mut b.force, &mut b.moment);
        let (af, am) = (&b.applied_force, &b.applied_moment);
        let applied = !af.is_empty();
        let (csr, out) = (&self.csr, &self.out);
        // The masses themselves while no inertial mass differs from them (the same values).
        let (im, ii) = if b.inertial_mass.is_empty() {
            (&b.mass, &b.inertia)
        } else {
            (&b.inertial_mass, &b.inertial_inertia)
        };
        let (mass, im, ii, fix, group, clump) = (&b.mass, im, ii, &b.fix, &b.group, &b.clump);
        let reports: Vec<IntegrateReport> = pos
            .par_chunks_mut(BALL_CHUNK)
            .zip(vel.par_chunks_mut(BALL_CHUNK))
            .zip(spin.par_chunks_mut(BALL_CHUNK))
            .zip(force.par_chunks_mut(BALL_CHUNK))
            .zip(moment.par_chunks_mut(BALL_CHUNK))
            .enumerate()
            .map(|(ci, ((((ps, vs), ws), fs), ms))| {
                let mut r = IntegrateReport::default();
                let r0 = ci * BALL_CHUNK;
                let n = ps.len();
                // Every column cut to the chunk's length, so that the loop below indexes them
                // without bounds checks.
                let (vs, ws, fs, ms) = (&mut vs[..n], &mut ws[..n], &mut fs[..n], &mut ms[..n]);
                let rg = r0..r0 + n;
                let sums = csr.view(out, rg.clone());
                let (af, am) = if applied {
                    (&af[rg.clone()], &am[rg.clone()])
                } else {
                    (&af[..0], &am[..0])
                };
                let (mass, im, ii, fix, group, clump) = (
                    &mass[rg.clone()],
                    &im[rg.clone()],
                    &ii[rg.clone()],
                    &fix[rg.clone()],
                    &group[rg.clone()],
                    &clump[rg.clone()],
                );
                let build = &build[rg];
                for k in 0..n {
                    // The contact sums of the last force pass (gathered here, not in a pass of
                    // their own: one parallel region less per cycle).
                    let (fc, mc) = sums.sum(k);
                    fs[k] = fc;
                    ms[k] = mc;
                    if CLUMPS && clump[k] != crate::body::NO_CLUMP {
                        // A pebble: its clump moves it (`move_clumps`).
                        continue;
                    }
                    // Zero applied loads are added all the same (the same bits: x + 0 is not
                    // always x, e.g. for x = −0).
                    let (afk, amk) = if applied {
                        (af[k], am[k])
                    } else {
                        (Vec3::zeros(), Vec3::zeros())
                    };
                    let f = fc + g * mass[k] + afk;
                    let m = mc + amk;
                    let (v0, w0) = (vs[k], ws[k]);
                    let (dtm, dti) = (h / im[k], h / ii[k]);
                    let alpha = alphas[group[k] as usize];
                    let fd = f.abs().component_mul(&v0.map(sgn)) * -alpha;
                    let md = m.abs().component_mul(&w0.map(sgn)) * -alpha;
                    let mut v = v0 + (f + fd) * dtm;
                    let mut w = w0 + (m + md) * dti;
                    let fx = fix[k];
                    if fx.0 != 0 {
                        for a in 0..3 {
                            if fx.translation(a) {
                                v[a] = v0[a];
                            }
                            if fx.rotation(a) {
                                w[a] = w0[a];
                            }
                        }
                    }
                    let dx = v * dt;
                    if ENERGY {
                        let (fdx, mdw) = fx.free_parts(fd, md);
                        r.damping_work -= (fdx.dot(&(v0 + v)) + mdw.dot(&(w0 + w))) * 0.5 * h;
                        r.body_work += (g * mass[k]).dot(&dx) + afk.dot(&dx) + amk.dot(&(w * dt));
                    }
                    let p = ps[k] + dx;
                    ps[k] = p;
                    vs[k] = v;
                    ws[k] = w;
                    let d2 = (p - build[k]).norm_squared();
                    if !(d2 + v.norm_squared() + w.norm_squared()).is_finite() {
                        if r.bad.is_none() {
                            r.bad = Some(r0 + k);
                        }
                    } else if d2 > r.max_disp2 {
                        r.max_disp2 = d2;
                    }
                }
                r
            })
            .collect();
        let mut out = IntegrateReport::default();
        for r in reports {
            out.max_disp2 = out.max_disp2.max(r.max_disp2);
            if out.bad.is_none() {
                out.bad = r.bad;
            }
            out.damping_work += r.damping_work;
            out.body_work += r.body_work;
        }
        out
    }

    /// Stage 4, the force pass: every contact array's kernel in the fixed array order, parallel
    /// over chunks of contacts; each contact writes only its own output slot, and the ball-wall
    /// kernels sum their wall loads per chunk (added in chunk order). Errors on an overlap beyond
    /// `max_overlap_ratio` × the smaller radius.
    pub(crate) fn force_pass(&mut self, dt: f64) -> Result<()> {
        if self.params.energy_tracking {
            self.work.resize(self.out.len(), [0.0; 2]);
            self.force_pass_impl::<true>(dt)
        } else {
            self.force_pass_impl::<false>(dt)
        }
    }

    fn force_pass_impl<const E: bool>(&mut self, dt: f64) -> Result<()> {
        let ratio = self.params.max_overlap_ratio;
        let balls = &self.balls;
        let walls = &self.walls;
        let mut out: &mut [ContactOut] = &mut self.out;
        let mut work: &mut [[f64; 2]] = if E { &mut self.work } else { &mut [] };
        let mut bad: Option<(bool, u32, u32, f64)> = None;
        let mut slip = 0.0;
        let mut dash = 0.0;
        let mut loads = std::mem::take(&mut self.wall_loads);
        loads.clear();
        loads.resize(walls.len(), WallAcc::default());
        for_each_contact_array!(self.contacts, |a, bb, L| {
            let (o, w) = next_slots::<E>(&mut out, &mut work, a.len());
            let rep = if bb {
                contact::forces_ball_ball::<L, E>(a, balls, dt, o, w, ratio)
            } else {
                contact::forces_ball_wall::<L, E>(a, balls, walls, dt, o, w, &mut loads, ratio)
            };
            if let (Some(c), None) = (rep.first_overlap, bad) {
                let (i, j) = a.keys[c];
                let gap = if bb {
                    (balls.pos[j as usize] - balls.pos[i as usize]).norm()
                        - balls.radius[i as usize]
                        - balls.radius[j as usize]
                } else {
                    walls[j as usize]
                        .contact_geom(&balls.pos[i as usize], balls.radius[i as usize])
                        .map(|g| g.gap)
                        .unwrap_or(0.0)
                };
                bad = Some((bb, i, j, -gap));
            }
            if E {
                let (s, d) = det_sum2(w);
                slip += s;
                dash += d;
            }
        });
        self.wall_loads = loads;
        // The ball–mesh pairs: one output slot each, after every contact array's.
        let meshes = &self.meshes;
        let mut mloads = std::mem::take(&mut self.mesh_loads);
        mloads.clear();
        mloads.resize(meshes.len(), MeshAcc::default());
        let mut mbad: Option<(u32, u32)> = None;
        crate::for_each_mesh_array!(self.mesh_contacts, |a, L| {
            let (o, w) = next_slots::<E>(&mut out, &mut work, a.len());
            let rep = crate::mesh::forces_ball_mesh::<L, E>(
                a,
                balls,
                meshes,
                dt,
                o,
                w,
                &mut mloads,
                ratio,
            );
            if let (Some(c), None, None) = (rep.first_overlap, bad, mbad) {
                mbad = Some(a.keys[c]);
            }
            if E {
                let (s, d) = det_sum2(w);
                slip += s;
                dash += d;
            }
        });
        self.mesh_loads = mloads;
        if E {
            self.energy.slip += slip;
            self.energy.dashpot += dash;
        }
        if let (None, Some((i, m))) = (bad, mbad) {
            let iu = i as usize;
            let deepest = self
                .mesh_contacts_of(iu, m as usize)
                .into_iter()
                .fold(0.0f64, |a, g| a.max(-g));
            return Err(Error::Unstable {
                kind: Instability::ExcessiveOverlap,
                cycle: self.cycle + 1,
                detail: format!(
                    "contact between ball id {} and mesh wall `{}` overlaps {deepest:e} m, more than {} × the radius {:e} m",
                    self.balls.id[iu], self.meshes[m as usize].name, ratio, self.balls.radius[iu]
                ),
            });
        }
        if let Some((bb, i, j, ov)) = bad {
            let ri = self.balls.radius[i as usize];
            let detail = if bb {
                let rj = self.balls.radius[j as usize];
                format!(
                    "contact between ball ids {} and {} overlaps {ov:e} m, more than {} × the smaller radius {:e} m",
                    self.balls.id[i as usize],
                    self.balls.id[j as usize],
                    ratio,
                    ri.min(rj)
                )
            } else {
                format!(
                    "contact between ball id {} and wall `{}` overlaps {ov:e} m, more than {} × the radius {ri:e} m",
                    self.balls.id[i as usize], self.walls[j as usize].name, ratio
                )
            };
            return Err(Error::Unstable {
                kind: Instability::ExcessiveOverlap,
                cycle: self.cycle + 1,
                detail,
            });
        }
        Ok(())
    }

    /// Sums the last force pass into the balls' force and moment columns. The law of motion
    /// does this itself at the start of each cycle; it is needed only where the columns are
    /// read between cycles (the end of a run, after priming, history samples).
    pub(crate) fn sync_forces(&mut self) {
        contact::gather(
            &self.csr,
            &self.out,
            &mut self.balls.force,
            &mut self.balls.moment,
        );
    }

    /// Stage 5, after a force pass: the boundary work of the wall loads (summed by the ball-wall
    /// kernels in parallel chunks of [`crate::contact::WALL_CHUNK`] contacts, the chunk sums
    /// added in chunk order) and, for every enabled servo, its wall's velocity for the next
    /// cycle.
    pub(super) fn after_forces(&mut self, dt: f64) {
        if self.params.energy_tracking {
            let power: f64 = self.wall_loads.iter().map(|l| l.power).sum();
            self.energy.boundary_work -= power * dt;
        }
        self.mesh_servo_velocities();
        // Servos set the wall velocities for the next cycle.
        for k in 0..self.servos.len() {
            let s = &self.servos[k];
            if !s.enabled {
                continue;
            }
            let Some(w) = self.servo_walls[k] else {
                continue;
            };
            let speed = s.speed(
                self.wall_stress(w),
                self.wall_area(w),
                self.wall_loads.get(w).map(|l| l.kn).unwrap_or(0.0),
                self.dt,
            );
            let wall = &mut self.walls[w];
            match &wall.shape {
                WallShape::Plane { normal, .. } => {
                    wall.velocity = [normal[0] * speed, normal[1] * speed, normal[2] * speed]
                }
                WallShape::Rectangle { u, v, .. } => {
                    let n = v3(*u).cross(&v3(*v));
                    wall.velocity = [n.x * speed, n.y * speed, n.z * speed];
                }
                WallShape::Cylinder { .. } => wall.radial_velocity = -speed,
            }
        }
    }

    /// Kinetic energy Σ ½ m v² + ½ I ω² (J), with the inertial masses.
    pub fn kinetic_energy(&self) -> f64 {
        let b = &self.balls;
        let balls = det_sum(b.len(), |i| {
            if b.is_pebble(i) {
                return 0.0;
            }
            let (im, ii) = b.inertial(i);
            0.5 * im * b.vel[i].norm_squared() + 0.5 * ii * b.spin[i].norm_squared()
        });
        if self.clumps.is_empty() {
            balls
        } else {
            balls + self.clump_kinetic_energy()
        }
    }

    /// Strain energy stored in all contacts and bonds (J).
    pub fn strain_energy(&self) -> f64 {
        let mut e = 0.0;
        for_each_contact_array_ref!(self.contacts, |a, _bb, L| {
            e += det_sum(a.len(), |c| L::strain_energy(&a.state[c]));
        });
        crate::for_each_mesh_array_ref!(self.mesh_contacts, |a, L| {
            e += a.strain_energy();
        });
        e
    }
}

#[derive(Debug, Clone, Copy, Default)]
pub(super) struct IntegrateReport {
    pub max_disp2: f64,
    pub bad: Option<usize>,
    pub damping_work: f64,
    pub body_work: f64,
}

/// The next `n` output slots (and, with energy tracking, work slots) of a force pass: split off
/// the front of `out` and `work`, in the arrays' fixed order.
fn next_slots<'a, const E: bool>(
    out: &mut &'a mut [ContactOut],
    work: &mut &'a mut [[f64; 2]],
    n: usize,
) -> (&'a mut [ContactOut], &'a mut [[f64; 2]]) {
    let (o, rest) = std::mem::take(out).split_at_mut(n);
    *out = rest;
    if !E {
        return (o, &mut []);
    }
    let (w, rest) = std::mem::take(work).split_at_mut(n);
    *work = rest;
    (o, w)
}

/// A sum over `0..n` with fixed chunking: the same result for any thread count.
pub(crate) fn det_sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let parts: Vec<f64> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| (c * CHUNK..((c + 1) * CHUNK).min(n)).map(&f).sum())
        .collect();
    parts.into_iter().sum()
}

fn det_sum2(w: &[[f64; 2]]) -> (f64, f64) {
    (det_sum(w.len(), |k| w[k][0]), det_sum(w.len(), |k| w[k][1]))
}
