//! Balls, stored as structure-of-arrays with dense indices; stable ids only at the API edge.

use crate::error::{Error, Result, check_finite3, check_positive};
use crate::math::{Vec3, v3};
use serde::{Deserialize, Serialize};

/// Fixity flags of one ball: which velocity components the law of motion leaves as they are.
///
/// A fixed component keeps its (imposed) velocity; the ball still moves with it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fixity(pub u8);

impl Fixity {
    /// Nothing fixed.
    pub const FREE: Fixity = Fixity(0);
    /// All translation and rotation fixed.
    pub const ALL: Fixity = Fixity(0b11_1111);
    /// Translation fixed (x, y, z), rotation free.
    pub const TRANSLATION: Fixity = Fixity(0b00_0111);
    /// Rotation fixed (x, y, z), translation free.
    pub const ROTATION: Fixity = Fixity(0b11_1000);
    /// Builds flags from three translation and three rotation booleans.
    pub fn new(translation: [bool; 3], rotation: [bool; 3]) -> Self {
        let mut b = 0u8;
        for k in 0..3 {
            if translation[k] {
                b |= 1 << k;
            }
            if rotation[k] {
                b |= 1 << (k + 3);
            }
        }
        Fixity(b)
    }
    /// Is translation component `k` fixed?
    #[inline(always)]
    pub fn translation(self, k: usize) -> bool {
        self.0 & (1 << k) != 0
    }
    /// Is rotation component `k` fixed?
    #[inline(always)]
    pub fn rotation(self, k: usize) -> bool {
        self.0 & (1 << (k + 3)) != 0
    }
    /// `t` and `r` with their fixed components (translation, rotation) set to zero: the parts
    /// of a damping force and moment that do work.
    #[inline(always)]
    pub(crate) fn free_parts(self, mut t: Vec3, mut r: Vec3) -> (Vec3, Vec3) {
        for a in 0..3 {
            if self.translation(a) {
                t[a] = 0.0;
            }
            if self.rotation(a) {
                r[a] = 0.0;
            }
        }
        (t, r)
    }
}

/// A description of one ball to add.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallSpec {
    /// Centre (m).
    pub position: [f64; 3],
    /// Radius (m), > 0.
    pub radius: f64,
    /// Density (kg/m³), > 0.
    pub density: f64,
    /// Group name (used by the contact-model assignment table); default `"ball"`.
    #[serde(default = "default_group")]
    pub group: String,
    /// Initial velocity (m/s).
    #[serde(default)]
    pub velocity: [f64; 3],
    /// Initial angular velocity (rad/s).
    #[serde(default)]
    pub spin: [f64; 3],
}

pub(crate) fn default_group() -> String {
    "ball".to_string()
}

impl BallSpec {
    /// A ball at rest in group `"ball"`.
    pub fn new(position: [f64; 3], radius: f64, density: f64) -> Self {
        BallSpec {
            position,
            radius,
            density,
            group: default_group(),
            velocity: [0.0; 3],
            spin: [0.0; 3],
        }
    }
    /// Sets the group.
    pub fn group(mut self, g: &str) -> Self {
        self.group = g.to_string();
        self
    }
    /// Validates the fields; `at` names the ball in messages (e.g. `balls[3]`).
    pub fn validate(&self, at: &str) -> Result<()> {
        check_finite3(&format!("{at}.position"), self.position)?;
        check_positive(&format!("{at}.radius"), self.radius)?;
        check_positive(&format!("{at}.density"), self.density)?;
        check_finite3(&format!("{at}.velocity"), self.velocity)?;
        check_finite3(&format!("{at}.spin"), self.spin)?;
        if self.group.is_empty() {
            return Err(Error::invalid(
                format!("{at}.group"),
                "\"\"",
                "must be a non-empty name",
            ));
        }
        Ok(())
    }
}

/// The balls of a model, as columns indexed by a dense index `0..len()`.
///
/// Dense indices change when balls are deleted or reordered for locality; ids never do.
#[derive(Debug, Clone, Default)]
pub struct BallStore {
    /// Stable id.
    pub id: Vec<u64>,
    /// Centre (m).
    pub pos: Vec<Vec3>,
    /// Velocity (m/s).
    pub vel: Vec<Vec3>,
    /// Angular velocity (rad/s).
    pub spin: Vec<Vec3>,
    /// Out-of-balance force of the last cycle, gravity and applied force included (N).
    pub force: Vec<Vec3>,
    /// Out-of-balance moment of the last cycle (N·m).
    pub moment: Vec<Vec3>,
    /// Applied (external) force, constant until changed (N). Empty while no ball was given an
    /// applied load (every ball's is then zero; see [`BallStore::applied`]).
    pub applied_force: Vec<Vec3>,
    /// Applied (external) moment (N·m); empty exactly when `applied_force` is.
    pub applied_moment: Vec<Vec3>,
    /// Radius (m).
    pub radius: Vec<f64>,
    /// Density (kg/m³).
    pub density: Vec<f64>,
    /// Gravitational mass (kg).
    pub mass: Vec<f64>,
    /// Moment of inertia 2/5 m r² (kg·m²).
    pub inertia: Vec<f64>,
    /// Inertial mass used by the law of motion (= mass unless density scaling is on). Empty while
    /// it is `mass` for every ball (density scaling never set it; see [`BallStore::inertial`]).
    pub inertial_mass: Vec<f64>,
    /// Inertial moment of inertia used by the law of motion; empty exactly when
    /// `inertial_mass` is (it is then `inertia`).
    pub inertial_inertia: Vec<f64>,
    /// Fixity flags.
    pub fix: Vec<Fixity>,
    /// Group index (into the model's group names).
    pub group: Vec<u16>,
    /// The clump a ball belongs to as a pebble (dense clump index), or [`NO_CLUMP`]. A pebble's
    /// `mass` and `inertia` are its clump's mass and smallest principal moment (what the contact
    /// laws' damping and the stiffness estimates see, as in PFC); it is moved by its clump.
    pub clump: Vec<u32>,
}

/// The `clump` of a ball that is not a pebble.
pub const NO_CLUMP: u32 = u32::MAX;

impl BallStore {
    /// Number of balls.
    #[inline]
    pub fn len(&self) -> usize {
        self.id.len()
    }
    /// True when there are no balls.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    pub(crate) fn push(&mut self, id: u64, s: &BallSpec, group: u16) {
        let m = s.density * 4.0 / 3.0 * std::f64::consts::PI * s.radius.powi(3);
        let i = 0.4 * m * s.radius * s.radius;
        self.id.push(id);
        self.pos.push(v3(s.position));
        self.vel.push(v3(s.velocity));
        self.spin.push(v3(s.spin));
        self.force.push(Vec3::zeros());
        self.moment.push(Vec3::zeros());
        if !self.applied_force.is_empty() {
            self.applied_force.push(Vec3::zeros());
            self.applied_moment.push(Vec3::zeros());
        }
        self.radius.push(s.radius);
        self.density.push(s.density);
        self.mass.push(m);
        self.inertia.push(i);
        if !self.inertial_mass.is_empty() {
            self.inertial_mass.push(m);
            self.inertial_inertia.push(i);
        }
        self.fix.push(Fixity::FREE);
        self.group.push(group);
        self.clump.push(NO_CLUMP);
    }

    /// The applied force and moment of ball `i` (zero while the columns are empty).
    #[inline(always)]
    pub fn applied(&self, i: usize) -> (Vec3, Vec3) {
        if self.applied_force.is_empty() {
            (Vec3::zeros(), Vec3::zeros())
        } else {
            (self.applied_force[i], self.applied_moment[i])
        }
    }
    /// The inertial mass and moment of inertia of ball `i` (its mass and inertia while the
    /// columns are empty).
    #[inline(always)]
    pub fn inertial(&self, i: usize) -> (f64, f64) {
        if self.inertial_mass.is_empty() {
            (self.mass[i], self.inertia[i])
        } else {
            (self.inertial_mass[i], self.inertial_inertia[i])
        }
    }
    /// The inertial mass and inertia columns (`mass`, `inertia` while they are empty).
    #[inline]
    pub fn inertial_columns(&self) -> (&[f64], &[f64]) {
        if self.inertial_mass.is_empty() {
            (&self.mass, &self.inertia)
        } else {
            (&self.inertial_mass, &self.inertial_inertia)
        }
    }
    /// Makes the applied-load columns full (zeros), to be written.
    pub(crate) fn ensure_applied(&mut self) {
        if self.applied_force.is_empty() && !self.is_empty() {
            self.applied_force = vec![Vec3::zeros(); self.len()];
            self.applied_moment = vec![Vec3::zeros(); self.len()];
        }
    }
    /// Makes the inertial columns full (copies of mass and inertia), to be written.
    pub(crate) fn ensure_inertial(&mut self) {
        if self.inertial_mass.is_empty() && !self.is_empty() {
            self.inertial_mass = self.mass.clone();
            self.inertial_inertia = self.inertia.clone();
        }
    }
    /// Empties the columns that hold only their defaults (applied loads all +0.0, inertial
    /// masses and inertias bitwise equal to the masses and inertias), e.g. after a load.
    pub(crate) fn drop_default_columns(&mut self) {
        let zero = |v: &[Vec3]| v.iter().all(|x| x.iter().all(|c| c.to_bits() == 0));
        if zero(&self.applied_force) && zero(&self.applied_moment) {
            self.applied_force = Vec::new();
            self.applied_moment = Vec::new();
        }
        let same = |a: &[f64], b: &[f64]| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        if same(&self.inertial_mass, &self.mass) && same(&self.inertial_inertia, &self.inertia) {
            self.inertial_mass = Vec::new();
            self.inertial_inertia = Vec::new();
        }
    }

    /// Is ball `i` a pebble of some clump?
    #[inline(always)]
    pub fn is_pebble(&self, i: usize) -> bool {
        self.clump[i] != NO_CLUMP
    }

    /// Recomputes mass and inertia of ball `i` from its radius and density.
    pub(crate) fn update_mass(&mut self, i: usize) {
        let r = self.radius[i];
        let m = self.density[i] * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        self.mass[i] = m;
        self.inertia[i] = 0.4 * m * r * r;
        if !self.inertial_mass.is_empty() {
            self.inertial_mass[i] = m;
            self.inertial_inertia[i] = self.inertia[i];
        }
    }

    /// Applies a permutation: new index `k` takes old index `perm[k]`.
    pub(crate) fn permute(&mut self, perm: &[u32]) {
        fn p<T: Clone>(v: &mut Vec<T>, perm: &[u32]) {
            if v.is_empty() {
                return; // a column that holds only its defaults
            }
            let n: Vec<T> = perm.iter().map(|&k| v[k as usize].clone()).collect();
            *v = n;
        }
        p(&mut self.id, perm);
        p(&mut self.pos, perm);
        p(&mut self.vel, perm);
        p(&mut self.spin, perm);
        p(&mut self.force, perm);
        p(&mut self.moment, perm);
        p(&mut self.applied_force, perm);
        p(&mut self.applied_moment, perm);
        p(&mut self.radius, perm);
        p(&mut self.density, perm);
        p(&mut self.mass, perm);
        p(&mut self.inertia, perm);
        p(&mut self.inertial_mass, perm);
        p(&mut self.inertial_inertia, perm);
        p(&mut self.fix, perm);
        p(&mut self.group, perm);
        p(&mut self.clump, perm);
    }
}
