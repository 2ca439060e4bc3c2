//! Walls and their servos: adding walls and vessels, wall motion, the stress and area of a wall, and
//! the servos that drive a wall's stress to a target.

use super::*;

impl Model {
    // ------------------------------------------------------------------ walls

    /// Adds a wall (validated); returns its index.
    pub fn add_wall(&mut self, mut wall: Wall) -> Result<usize> {
        let at = format!("walls[{}]", self.walls.len());
        wall.validate(&at)?;
        if self.walls.iter().any(|w| w.name == wall.name) {
            return Err(Error::invalid(
                format!("{at}.name"),
                &wall.name,
                "must be unique among the walls",
            ));
        }
        self.group_index(&wall.group)?;
        self.walls.push(wall);
        self.changes.walls_changed();
        self.wall_loads = vec![WallAcc::default(); self.walls.len()];
        Ok(self.walls.len() - 1)
    }

    /// Removes a wall by name, with its contacts and its servo; returns it. The other walls keep
    /// their order (their indices above it shift down by one); a wall whose area followed the
    /// removed one (a face of a cuboid vessel, a cylinder's lateral wall or platen) keeps the
    /// area it has now.
    pub fn remove_wall(&mut self, name: &str) -> Result<Wall> {
        let w = self.wall_index(name)?;
        let wu = w as u32;
        for_each_contact_array!(self.contacts, |a, bb, L| {
            if !bb {
                let keep: Vec<bool> = a.keys.iter().map(|k| k.1 != wu).collect();
                a.retain_index(|r| keep[r]);
                // Keys are sorted by (ball, wall): shifting the walls above `w` down keeps them
                // sorted.
                for k in a.keys.iter_mut() {
                    if k.1 > wu {
                        k.1 -= 1;
                    }
                }
            }
        });
        // Walls whose area follows the removed one keep the area they have now; the indices
        // in the other rules shift.
        let areas: Vec<f64> = (0..self.walls.len()).map(|k| self.wall_area(k)).collect();
        for (k, other) in self.walls.iter_mut().enumerate() {
            let refs: &mut [usize] = match &mut other.area {
                AreaRule::Fixed { .. } => &mut [],
                AreaRule::CuboidFace { others } => others,
                AreaRule::CylinderLateral { platens } => platens,
                AreaRule::CylinderPlaten { lateral } => std::slice::from_mut(lateral),
            };
            if refs.contains(&w) {
                other.area = AreaRule::Fixed { area: areas[k] };
            } else {
                for r in refs.iter_mut() {
                    if *r > w {
                        *r -= 1;
                    }
                }
            }
        }
        let wall = self.walls.remove(w);
        if w < self.wall_loads.len() {
            self.wall_loads.remove(w);
        }
        self.servos.retain(|s| s.wall != name);
        self.after_contacts_changed();
        self.changes.walls_changed();
        self.changes.servos_changed();
        Ok(wall)
    }

    /// Adds the six walls of a polyaxial cuboid vessel (see [`crate::wall::cuboid_vessel`]).
    pub fn add_cuboid_vessel(&mut self, lo: [f64; 3], hi: [f64; 3]) -> Result<Vec<usize>> {
        let ws = crate::wall::cuboid_vessel(lo, hi, self.walls.len())?;
        ws.into_iter().map(|w| self.add_wall(w)).collect()
    }

    /// Adds a cylindrical vessel (see [`crate::wall::cylinder_vessel`]).
    pub fn add_cylinder_vessel(
        &mut self,
        center_xy: [f64; 2],
        radius: f64,
        z_lo: f64,
        z_hi: f64,
    ) -> Result<Vec<usize>> {
        let ws = crate::wall::cylinder_vessel(center_xy, radius, z_lo, z_hi, self.walls.len())?;
        ws.into_iter().map(|w| self.add_wall(w)).collect()
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The index of a wall by name.
    pub fn wall_index(&self, name: &str) -> Result<usize> {
        self.walls
            .iter()
            .position(|w| w.name == name)
            .ok_or_else(|| Error::NotFound {
                kind: "wall",
                name: name.into(),
                hint: format!(
                    " (known: {})",
                    self.walls
                        .iter()
                        .map(|w| w.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
    }

    /// Sets a wall's velocity (m/s) and, for a cylinder, its radial velocity (m/s).
    pub fn set_wall_velocity(&mut self, name: &str, v: [f64; 3], radial: f64) -> Result<()> {
        crate::error::check_finite3("wall.velocity", v)?;
        if !radial.is_finite() {
            return Err(Error::invalid(
                "wall.radial_velocity",
                radial,
                "must be finite",
            ));
        }
        let w = self.wall_index(name)?;
        self.walls[w].velocity = v;
        self.walls[w].radial_velocity = radial;
        Ok(())
    }

    /// Total force the balls exert on wall `w` in the last cycle (N).
    pub fn wall_force(&self, w: usize) -> Vec3 {
        self.wall_loads.get(w).map(|l| l.force).unwrap_or_default()
    }

    /// The current area of wall `w` by its area rule (m²); 0 for an unknown index.
    pub fn wall_area(&self, w: usize) -> f64 {
        if w >= self.walls.len() {
            return 0.0;
        }
        let plane_gap = |a: usize, b: usize| -> f64 {
            match (&self.walls[a].shape, &self.walls[b].shape) {
                (
                    WallShape::Plane {
                        point: pa,
                        normal: na,
                    },
                    WallShape::Plane { point: pb, .. },
                ) => (v3(*pb) - v3(*pa)).dot(&v3(*na)).abs(),
                _ => 0.0,
            }
        };
        match &self.walls[w].area {
            AreaRule::Fixed { area } => *area,
            AreaRule::CuboidFace { others } => {
                plane_gap(others[0], others[1]) * plane_gap(others[2], others[3])
            }
            AreaRule::CylinderLateral { platens } => {
                let r = match self.walls[w].shape {
                    WallShape::Cylinder { radius, .. } => radius,
                    _ => 0.0,
                };
                2.0 * std::f64::consts::PI * r * plane_gap(platens[0], platens[1])
            }
            AreaRule::CylinderPlaten { lateral } => match self.walls[*lateral].shape {
                WallShape::Cylinder { radius, .. } => std::f64::consts::PI * radius * radius,
                _ => 0.0,
            },
        }
    }

    /// The normal stress on wall `w` in the last cycle (Pa), compression positive.
    pub fn wall_stress(&self, w: usize) -> f64 {
        let a = self.wall_area(w);
        let f = self
            .wall_loads
            .get(w)
            .map(|l| l.normal_force)
            .unwrap_or(0.0);
        if a > 0.0 { f / a } else { 0.0 }
    }

    /// Σ k_n of the active contacts of wall `w` (N/m), as the servo uses it.
    pub fn wall_contact_stiffness(&self, w: usize) -> f64 {
        self.wall_loads.get(w).map(|l| l.kn).unwrap_or(0.0)
    }

    // ------------------------------------------------------------------ servos

    /// Adds (or replaces, by wall name) a servo.
    pub fn set_servo(&mut self, servo: Servo) -> Result<()> {
        servo.validate(&format!("servo[{}]", servo.wall))?;
        self.wall_index(&servo.wall)?;
        if let Some(s) = self.servos.iter_mut().find(|s| s.wall == servo.wall) {
            *s = servo;
        } else {
            self.servos.push(servo);
        }
        self.changes.servos_changed();
        Ok(())
    }

    /// Removes the servo of a wall (the wall keeps its last velocity) and returns it.
    pub fn remove_servo(&mut self, wall: &str) -> Option<Servo> {
        let k = self.servos.iter().position(|s| s.wall == wall)?;
        self.changes.servos_changed();
        Some(self.servos.remove(k))
    }

    /// The servos.
    pub fn servos(&self) -> &[Servo] {
        &self.servos
    }
}
