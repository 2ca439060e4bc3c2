//! Mesh walls in the model: adding them, their rigid motion and loads, and the detection of the
//! ball–mesh pairs at each neighbour rebuild (the contacts themselves: [`crate::mesh`]).

use super::*;
use crate::mesh::{MeshWall, NewMeshPairs};

impl Model {
    /// Adds a mesh wall named `name` in contact group `group` (the assignment table routes
    /// contacts with it as with any wall group); returns its index among the mesh walls. The
    /// mesh starts at rest, its reference point (the centre of rotation and of the reported
    /// moment) at the mean of its vertices.
    pub fn add_mesh_wall(&mut self, name: &str, group: &str, wall: MeshWall) -> Result<usize> {
        let at = format!("mesh_walls[{}]", self.meshes.len());
        if self.meshes.iter().any(|m| m.name == name) {
            return Err(Error::invalid(
                format!("{at}.name"),
                name,
                "must be unique among the mesh walls",
            ));
        }
        if group.is_empty() {
            return Err(Error::invalid(
                format!("{at}.group"),
                "\"\"",
                "must be a non-empty group name",
            ));
        }
        let body = MeshBody::new(name, group, wall)?;
        self.group_index(group)?;
        self.meshes.push(body);
        self.mesh_loads = vec![MeshAcc::default(); self.meshes.len()];
        self.changes.walls_changed();
        Ok(self.meshes.len() - 1)
    }

    /// The mesh walls.
    pub fn mesh_walls(&self) -> &[MeshBody] {
        &self.meshes
    }

    /// The index of a mesh wall by name.
    pub fn mesh_index(&self, name: &str) -> Result<usize> {
        self.meshes
            .iter()
            .position(|m| m.name == name)
            .ok_or_else(|| Error::NotFound {
                kind: "mesh wall",
                name: name.into(),
                hint: format!(
                    " (known: {})",
                    self.meshes
                        .iter()
                        .map(|m| m.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
    }

    /// Sets a mesh wall's rigid motion: velocity (m/s) and angular velocity (rad/s) about the
    /// world point `about` (m; `None` keeps the current reference point). The reference point
    /// moves with the mesh.
    pub fn set_mesh_motion(
        &mut self,
        name: &str,
        velocity: [f64; 3],
        angular_velocity: [f64; 3],
        about: Option<[f64; 3]>,
    ) -> Result<()> {
        let k = self.mesh_index(name)?;
        let m = &mut self.meshes[k];
        let q = about.unwrap_or(m.about);
        m.set_motion(velocity, angular_velocity, q)
    }

    /// Puts mesh wall `servo.mesh` under force control (replacing any servo it had).
    pub fn set_mesh_servo(&mut self, servo: crate::servo::MeshServo) -> Result<()> {
        servo.validate("mesh_servo")?;
        self.mesh_index(&servo.mesh)?;
        self.mesh_servos.retain(|s| s.mesh != servo.mesh);
        self.mesh_servos.push(servo);
        Ok(())
    }

    /// Removes the servo of a mesh wall; returns it (`None`: it had none). The mesh keeps the
    /// velocity the servo last gave it.
    pub fn remove_mesh_servo(&mut self, mesh: &str) -> Option<crate::servo::MeshServo> {
        let k = self.mesh_servos.iter().position(|s| s.mesh == mesh)?;
        Some(self.mesh_servos.remove(k))
    }

    /// The mesh servos.
    pub fn mesh_servos(&self) -> &[crate::servo::MeshServo] {
        &self.mesh_servos
    }

    /// After a force pass: every enabled mesh servo sets its mesh's velocity for the next cycle
    /// along its axis (the angular velocity is kept).
    pub(super) fn mesh_servo_velocities(&mut self) {
        for s in &self.mesh_servos {
            if !s.enabled {
                continue;
            }
            let Some(k) = self.meshes.iter().position(|m| m.name == s.mesh) else {
                continue;
            };
            let a = s.unit_axis();
            let l = self.mesh_loads.get(k).copied().unwrap_or_default();
            let push = -(l.force.x * a[0] + l.force.y * a[1] + l.force.z * a[2]);
            let v = s.speed(push, l.kn, self.dt);
            let m = &mut self.meshes[k];
            let (w, q) = (m.angular_velocity, m.about);
            // Finite by construction (validated axis, capped speed).
            let _ = m.set_motion([a[0] * v, a[1] * v, a[2] * v], w, q);
        }
    }

    /// What the balls did to mesh wall `k` in the last force pass (force, moment about its
    /// reference point, normal force, Σ k_n, contacts, power); zero for an unknown index.
    pub fn mesh_load(&self, k: usize) -> MeshAcc {
        self.mesh_loads.get(k).copied().unwrap_or_default()
    }

    /// The ball–mesh pairs and their contacts (after the last force pass).
    pub fn mesh_contacts(&self) -> &MeshContacts {
        &self.mesh_contacts
    }

    /// Stage 2 for the meshes: each moves by its motion over `dt`; the bound of the surface
    /// motion since the last detection grows by its surface speed.
    pub(super) fn move_meshes(&mut self, dt: f64) {
        for m in self.meshes.iter_mut() {
            self.detect.wall_moved += m.surface_speed() * dt;
            m.advance(dt);
        }
    }

    /// The routes of (ball group, mesh) pairs.
    pub(super) fn mesh_routes(&self) -> Vec<u32> {
        let ng = self.groups.len();
        let nm = self.meshes.len();
        let mut routes = vec![NO_ROUTE; ng * nm];
        for a in 0..ng {
            for (k, m) in self.meshes.iter().enumerate() {
                if let Some(r) = self.table.lookup(&self.groups[a], &m.group) {
                    routes[a * nm + k] = r as u32;
                }
            }
        }
        routes
    }

    /// Detection for the meshes (part of a rebuild, after any reorder): every routed ball keeps
    /// the triangles within `radius + skin` (see [`crate::mesh`]'s contacts module); pairs
    /// that existed keep their contacts.
    pub(super) fn detect_mesh_pairs(&mut self, skin: f64) {
        if self.meshes.is_empty() {
            return;
        }
        let nm = self.meshes.len();
        let ng = self.groups.len();
        let (balls, meshes, routes) = (&self.balls, &self.meshes, &self.routes_bm);
        // Candidates per chunk of balls, in parallel; ball-major, then mesh order: sorted keys.
        // (ball, mesh, table row, candidate triangles).
        type Found = (u32, u32, u32, Vec<u32>);
        let found: Vec<Vec<Found>> = (0..balls.len().div_ceil(BALL_CHUNK))
            .into_par_iter()
            .map(|ci| {
                let mut v = Vec::new();
                let mut cands = Vec::new();
                for i in ci * BALL_CHUNK..((ci + 1) * BALL_CHUNK).min(balls.len()) {
                    let g = balls.group[i] as usize;
                    for (k, m) in meshes.iter().enumerate() {
                        let r = routes[g * nm + k];
                        if r == NO_ROUTE {
                            continue;
                        }
                        let range = balls.radius[i] + skin;
                        m.wall
                            .candidates_into(crate::math::arr(&balls.pos[i]), range, &mut cands);
                        if !cands.is_empty() {
                            v.push((i as u32, k as u32, r, cands.clone()));
                        }
                    }
                }
                v
            })
            .collect();
        debug_assert!(ng * nm == routes.len());
        let mut new = NewMeshPairs::default();
        for (i, k, r, cands) in found.into_iter().flatten() {
            let iu = i as usize;
            let pair = PairInfo {
                r1: self.balls.radius[iu],
                r2: f64::INFINITY,
                m1: self.balls.mass[iu],
                m2: f64::INFINITY,
                wall: true,
            };
            new.push(&self.table.rows[r as usize].props, (i, k), r, &pair, cands);
        }
        new.replace(&mut self.mesh_contacts, &self.meshes, &self.balls.pos);
    }
}

impl Model {
    /// The gaps of the contacts of ball index `i` with mesh `m` after the last force pass.
    pub(super) fn mesh_contacts_of(&self, i: usize, m: usize) -> Vec<f64> {
        let mut v = Vec::new();
        crate::for_each_mesh_array_ref!(self.mesh_contacts, |a, L| {
            if let Ok(k) = a.keys.binary_search(&(i as u32, m as u32)) {
                v.extend(a.slots[k].iter().map(|s| s.gap));
            }
        });
        v
    }
}
