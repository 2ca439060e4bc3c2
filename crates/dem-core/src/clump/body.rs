//! The rigid-body state of one clump and its law of motion (see [`crate::clump`] for the scheme).

use super::template::ClumpTemplate;
use crate::body::Fixity;
use crate::error::{Error, Result, check_finite3, check_positive};
use crate::math::{Mat3, Vec3, sgn, v3};
use nalgebra::{Quaternion, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// At most this many corrector iterations of the implicit midpoint per step.
const MAX_ITERATIONS: u32 = 60;

/// A load on a clump: a force acting at a point, and a moment (for a pebble's contact sums:
/// the pebble centre, the summed contact force on it, and the summed contact moment about its
/// centre; for one contact: the contact point, its force, and zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointLoad {
    /// Where the force acts (m).
    pub point: Vec3,
    /// Force (N).
    pub force: Vec3,
    /// Moment about `point` (N·m).
    pub moment: Vec3,
}

/// The total force and the moment about `centre` of `loads`, summed in the order given (so the
/// result is deterministic for a fixed order): F = Σ f_k, M = Σ (p_k − centre) × f_k + m_k.
pub fn sum_loads(centre: &Vec3, loads: &[PointLoad]) -> (Vec3, Vec3) {
    let mut f = Vec3::zeros();
    let mut m = Vec3::zeros();
    for l in loads {
        f += l.force;
        m += (l.point - centre).cross(&l.force) + l.moment;
    }
    (f, m)
}

/// What one [`ClumpBody::step`] reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Corrector iterations of the implicit midpoint (0 when a rotation component is fixed).
    pub iterations: u32,
    /// False when the iteration did not converge (|ω| Δt far too large): the step is still taken.
    pub converged: bool,
    /// False when the new state is not finite.
    pub finite: bool,
    /// Work of the local-damping force and moment over the step (J, ≤ 0), as the balls count
    /// it: −(F_d·(v₀ + v₁) + M_d·(ω₀ + ω₁)) h/2 over the free components.
    pub damping_work: f64,
}

/// The state of one clump: a rigid body carrying its template's pebbles.
///
/// Velocities, spin and angular momentum live at half steps (t − Δt/2 before a step,
/// t + Δt/2 after it), position and orientation at whole steps, as for the balls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClumpBody {
    /// Centre of mass (m).
    position: Vec3,
    /// Velocity of the centre of mass (m/s).
    velocity: Vec3,
    /// Rotation from the principal frame to the global axes.
    orientation: UnitQuaternion<f64>,
    /// Angular velocity in global axes (rad/s): the midpoint angular velocity of the last step.
    spin: Vec3,
    /// Angular momentum about the centre of mass in global axes (kg·m²/s): the integrated variable.
    angular_momentum: Vec3,
    /// Mass (kg).
    mass: f64,
    /// Principal moments of inertia I₁ ≤ I₂ ≤ I₃ (kg·m²).
    principal_inertia: Vec3,
    /// Fixity flags (global components, as for balls).
    fix: Fixity,
    /// Pebble centres relative to the centre of mass, principal frame (m).
    offsets: Vec<Vec3>,
    /// Pebble radii (m).
    radii: Vec<f64>,
}

/// exp of the rotation vector `v`: the rotation by |v| about v/|v| (accurate for small angles).
pub(crate) fn quat_exp(v: &Vec3) -> UnitQuaternion<f64> {
    let a = v.norm();
    if a == 0.0 {
        return UnitQuaternion::identity();
    }
    let (s, c) = (0.5 * a).sin_cos();
    let u = v * (s / a);
    UnitQuaternion::new_unchecked(Quaternion::new(c, u.x, u.y, u.z))
}

/// The rotation vector of `q` (angle in [0, π] times the axis), via atan2 so that small angles
/// keep their digits.
#[cfg(test)]
pub(crate) fn quat_log(q: &UnitQuaternion<f64>) -> Vec3 {
    let q = q.quaternion();
    let (w, v) = if q.w < 0.0 {
        (-q.w, -q.imag())
    } else {
        (q.w, q.imag())
    };
    let s = v.norm();
    if s == 0.0 {
        return Vec3::zeros();
    }
    v * (2.0 * s.atan2(w) / s)
}

/// The smallest rotation carrying the direction of `a` onto that of `b` (identity when either is
/// zero), from the half-angle form (|a||b| + a·b, a × b), accurate for small angles.
fn rotation_between(a: &Vec3, b: &Vec3) -> UnitQuaternion<f64> {
    let (na, nb) = (a.norm(), b.norm());
    if na == 0.0 || nb == 0.0 {
        return UnitQuaternion::identity();
    }
    let c = a.cross(b);
    let w = na * nb + a.dot(b);
    UnitQuaternion::new_normalize(Quaternion::new(w, c.x, c.y, c.z))
}

/// One torque-free drift of the orientation over `dt` at constant global angular momentum `l`:
/// the implicit midpoint rule on Euler's equations in the principal frame, solved by
/// predictor–corrector iteration, then the orientation advanced by the midpoint angular velocity
/// and projected so that it carries the new body angular momentum onto `l` exactly.
/// Returns (new orientation, the spin of the step in global axes, iterations, converged).
fn drift(
    q: &UnitQuaternion<f64>,
    l: &Vec3,
    inertia: &Vec3,
    dt: f64,
) -> (UnitQuaternion<f64>, Vec3, u32, bool) {
    let inv = inertia.map(|i| 1.0 / i);
    let p0 = q.inverse_transform_vector(l);
    let scale = p0.norm();
    if scale == 0.0 {
        return (*q, Vec3::zeros(), 0, true);
    }
    // Π̇ = Π × ω (Euler's equations, torque-free). Predictor: explicit half step.
    let half = 0.5 * dt;
    let mut mid = p0 + p0.cross(&inv.component_mul(&p0)) * half;
    let mut it = 0;
    let mut converged = false;
    let mut last = f64::INFINITY;
    while it < MAX_ITERATIONS {
        it += 1;
        let next = p0 + mid.cross(&inv.component_mul(&mid)) * half;
        let diff = (next - mid).norm();
        mid = next;
        // Converged at round-off: below 2 ε |Π|, or no longer shrinking once below 1e-13 |Π|.
        if diff <= 2.0 * f64::EPSILON * scale || (diff >= last && diff <= 1e-13 * scale) {
            converged = true;
            break;
        }
        last = diff;
    }
    let p1 = mid * 2.0 - p0;
    let w_mid = inv.component_mul(&mid);
    let pred = q * quat_exp(&(w_mid * dt));
    let corr = rotation_between(&pred.transform_vector(&p1), l);
    // The step's rotation is corr ⊗ exp(Δt R ω̄) (R ω̄ is unchanged by the midpoint rotation
    // about ω̄ itself). Its rotation vector over Δt is R ω̄ up to log(corr)/Δt, which is O(Δt²)
    // relative like the midpoint rule itself, and at |ω|Δt ≪ 1 mostly round-off divided by Δt:
    // it is left out, and so is log(q₁ q₀⁻¹), which loses digits the same way for a slow clump.
    let spin = q.transform_vector(&w_mid);
    (
        UnitQuaternion::new_normalize((corr * pred).into_inner()),
        spin,
        it,
        converged,
    )
}

impl ClumpBody {
    /// A clump of `template` at rest with density `density` (kg/m³, > 0), its template axes
    /// placed at `origin` (m) with rotation `orientation` (template → global). A pebble at `p` in
    /// the template lands at `origin + orientation · p`.
    pub fn new(
        template: &ClumpTemplate,
        density: f64,
        origin: [f64; 3],
        orientation: UnitQuaternion<f64>,
    ) -> Result<Self> {
        check_positive("density", density)?;
        check_finite3("origin", origin)?;
        let q = orientation.quaternion();
        if !(q.w.is_finite() && q.imag().iter().all(|x| x.is_finite())) {
            return Err(Error::invalid(
                "orientation",
                format!("{q:?}"),
                "every component must be finite",
            ));
        }
        let mp = template.mass_properties();
        Ok(ClumpBody {
            position: v3(origin) + orientation.transform_vector(&mp.centroid),
            velocity: Vec3::zeros(),
            orientation: orientation * mp.principal_axes,
            spin: Vec3::zeros(),
            angular_momentum: Vec3::zeros(),
            mass: density * mp.volume,
            principal_inertia: v3(mp.principal_moments) * density,
            fix: Fixity::FREE,
            offsets: template.principal_centres().to_vec(),
            radii: template.pebbles().iter().map(|p| p.radius).collect(),
        })
    }

    /// Centre of mass (m).
    pub fn position(&self) -> Vec3 {
        self.position
    }
    /// Velocity of the centre of mass (m/s, half step).
    pub fn velocity(&self) -> Vec3 {
        self.velocity
    }
    /// Rotation from the principal frame to the global axes.
    pub fn orientation(&self) -> UnitQuaternion<f64> {
        self.orientation
    }
    /// Angular velocity in global axes (rad/s, half step).
    pub fn spin(&self) -> Vec3 {
        self.spin
    }
    /// Angular momentum about the centre of mass, global axes (kg·m²/s, half step).
    pub fn angular_momentum(&self) -> Vec3 {
        self.angular_momentum
    }
    /// Mass (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Principal moments of inertia, ascending (kg·m²).
    pub fn principal_inertia(&self) -> Vec3 {
        self.principal_inertia
    }
    /// Fixity flags.
    pub fn fixity(&self) -> Fixity {
        self.fix
    }
    /// Pebble radii (m).
    pub fn pebble_radii(&self) -> &[f64] {
        &self.radii
    }

    /// The inertia tensor in global axes at the current orientation, R diag(I) Rᵀ (kg·m²).
    pub fn inertia_global(&self) -> Mat3 {
        let r = self.orientation.to_rotation_matrix();
        let r = r.matrix();
        r * Mat3::from_diagonal(&self.principal_inertia) * r.transpose()
    }

    /// The angular velocity in the principal frame at the current (whole-step) orientation,
    /// ω' = I⁻¹ Rᵀ L (rad/s).
    pub fn body_spin(&self) -> Vec3 {
        self.orientation
            .inverse_transform_vector(&self.angular_momentum)
            .component_div(&self.principal_inertia)
    }

    /// Translational kinetic energy ½ m |v|² (J).
    pub fn translational_energy(&self) -> f64 {
        0.5 * self.mass * self.velocity.norm_squared()
    }

    /// Rotational kinetic energy ½ Π·I⁻¹Π with Π = Rᵀ L the body angular momentum (J).
    pub fn rotational_energy(&self) -> f64 {
        let p = self
            .orientation
            .inverse_transform_vector(&self.angular_momentum);
        0.5 * p.dot(&p.component_div(&self.principal_inertia))
    }

    /// Sets the velocity of the centre of mass (m/s).
    pub fn set_velocity(&mut self, v: [f64; 3]) -> Result<()> {
        check_finite3("velocity", v)?;
        self.velocity = v3(v);
        Ok(())
    }

    /// Sets the angular velocity (global axes, rad/s); the angular momentum follows,
    /// L = I(q) ω at the current orientation.
    pub fn set_spin(&mut self, w: [f64; 3]) -> Result<()> {
        check_finite3("spin", w)?;
        self.spin = v3(w);
        self.angular_momentum = self.inertia_global() * self.spin;
        Ok(())
    }

    /// Sets the fixity flags (global components: a fixed component keeps its velocity or spin).
    pub fn set_fixity(&mut self, fix: Fixity) {
        self.fix = fix;
    }

    /// Pebble centres in global axes (m), in template order.
    pub fn pebble_positions(&self) -> Vec<Vec3> {
        self.offsets
            .iter()
            .map(|o| self.position + self.orientation.transform_vector(o))
            .collect()
    }

    /// Pebble centre velocities v + ω × (x_k − x) (m/s), in template order.
    pub fn pebble_velocities(&self) -> Vec<Vec3> {
        self.offsets
            .iter()
            .map(|o| self.velocity + self.spin.cross(&self.orientation.transform_vector(o)))
            .collect()
    }

    /// Centre of pebble `k` in global axes (m): the same bits as [`ClumpBody::pebble_positions`].
    #[inline]
    pub(crate) fn pebble_position(&self, k: usize) -> Vec3 {
        self.position + self.orientation.transform_vector(&self.offsets[k])
    }

    /// Pebble centres relative to the centre of mass, principal frame (m).
    pub(crate) fn offsets(&self) -> &[Vec3] {
        &self.offsets
    }

    /// Number of pebbles.
    pub fn pebble_count(&self) -> usize {
        self.offsets.len()
    }

    /// Stops the clump: velocity, spin and angular momentum zero (PFC's `calm`).
    pub(crate) fn calm(&mut self) {
        self.velocity = Vec3::zeros();
        self.spin = Vec3::zeros();
        self.angular_momentum = Vec3::zeros();
    }

    /// A clump from every field, as a checkpoint stores them (no check: the caller validates).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn from_parts(
        position: Vec3,
        velocity: Vec3,
        orientation: UnitQuaternion<f64>,
        spin: Vec3,
        angular_momentum: Vec3,
        mass: f64,
        principal_inertia: Vec3,
        fix: Fixity,
        offsets: Vec<Vec3>,
        radii: Vec<f64>,
    ) -> Self {
        ClumpBody {
            position,
            velocity,
            orientation,
            spin,
            angular_momentum,
            mass,
            principal_inertia,
            fix,
            offsets,
            radii,
        }
    }

    /// One step of the law of motion.
    ///
    /// `force` and `moment` are the out-of-balance force and the moment about the centre of mass
    /// from contacts and applied loads (N, N·m, e.g. from [`sum_loads`]); gravity adds
    /// `gravity · mass`. `local_damping` is PFC's α, applied per global component as for the
    /// balls: F_d = −α |F| sign(v), M_d = −α |M| sign(ω) with v, ω of the previous half step.
    /// `h` is the span of the velocity update (½(Δt_prev + Δt), Δt for a constant step) and
    /// `dt` the step that moves the position and orientation.
    pub fn step(
        &mut self,
        force: &Vec3,
        moment: &Vec3,
        gravity: &Vec3,
        local_damping: f64,
        h: f64,
        dt: f64,
    ) -> StepReport {
        let alpha = local_damping;
        let fx = self.fix;
        // Translation: the ball law.
        let f = force + gravity * self.mass;
        let v0 = self.velocity;
        let fd = f.abs().component_mul(&v0.map(sgn)) * -alpha;
        let mut v = v0 + (f + fd) * (h / self.mass);
        for a in 0..3 {
            if fx.translation(a) {
                v[a] = v0[a];
            }
        }
        self.velocity = v;
        self.position += v * dt;
        // Rotation: kick the angular momentum, then drift the orientation.
        let w0 = self.spin;
        let md = moment.abs().component_mul(&w0.map(sgn)) * -alpha;
        let l = self.angular_momentum + (moment + md) * h;
        let free = (0..3).all(|a| !fx.rotation(a));
        let mut report = StepReport {
            iterations: 0,
            converged: true,
            finite: true,
            damping_work: 0.0,
        };
        let q0 = self.orientation;
        if free {
            let (q1, w, it, ok) = drift(&q0, &l, &self.principal_inertia, dt);
            self.orientation = q1;
            self.angular_momentum = l;
            self.spin = w;
            report.iterations = it;
            report.converged = ok;
        } else {
            // A fixed component keeps its spin; the free ones follow from L_free = (I ω)_free
            // with the tensor at the current orientation; the orientation turns by ω Δt.
            let ig = self.inertia_global();
            let mut a = Mat3::zeros();
            let mut rhs = Vec3::zeros();
            for k in 0..3 {
                if fx.rotation(k) {
                    a[(k, k)] = 1.0;
                    rhs[k] = w0[k];
                } else {
                    for c in 0..3 {
                        a[(k, c)] = ig[(k, c)];
                    }
                    rhs[k] = l[k];
                }
            }
            let w = a.lu().solve(&rhs).unwrap_or(w0);
            self.spin = w;
            self.angular_momentum = ig * w;
            self.orientation = quat_exp(&(w * dt)) * q0;
        }
        let (fdx, mdw) = fx.free_parts(fd, md);
        report.damping_work =
            -(fdx.dot(&(v0 + self.velocity)) + mdw.dot(&(w0 + self.spin))) * 0.5 * h;
        let q = self.orientation.quaternion();
        report.finite = (self.position.norm_squared()
            + self.velocity.norm_squared()
            + self.spin.norm_squared()
            + self.angular_momentum.norm_squared()
            + q.norm_squared())
        .is_finite();
        report
    }
}
