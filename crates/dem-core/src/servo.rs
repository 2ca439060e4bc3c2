//! Servo control of walls: drive a wall's stress to a target, or a mesh wall's force
//! ([`MeshServo`]).
//!
//! The velocity follows PFC's servo: v = G (σ_target − σ), G = α A / (Σk_n Δt), where Σk_n is
//! the current normal stiffness of the wall's contacts and α a relaxation factor; |v| is capped.
//! A plane moves along its normal (towards the balls when the stress is too low); a cylinder
//! changes its radius.

use crate::error::{Result, check_non_negative, check_positive, check_range};
use serde::{Deserialize, Serialize};

/// α of a servo when none is given (a scenario's `gain` left out, [`Servo::new`], Python's
/// `Model.set_servo(gain=None)`, triaxial's `packing.servo_gain`).
pub const DEFAULT_GAIN: f64 = 0.5;

/// A servo's velocity cap (m/s) when none is given (a scenario's `max_velocity` left out,
/// [`Servo::new`], Python's `Model.set_servo(max_velocity=None)`).
pub const DEFAULT_MAX_VELOCITY: f64 = 1.0;

/// A stress-controlled wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Servo {
    /// Name of the controlled wall.
    pub wall: String,
    /// Target stress (Pa), compression positive.
    pub target_stress: f64,
    /// α, relaxation factor in (0, 1] (default: 0.5).
    #[serde(default = "half")]
    pub gain: f64,
    /// Velocity cap (m/s) (default: 1.0).
    #[serde(default = "one")]
    pub max_velocity: f64,
    /// Whether the servo acts (default: true).
    #[serde(default = "yes")]
    pub enabled: bool,
}

fn half() -> f64 {
    DEFAULT_GAIN
}
fn one() -> f64 {
    DEFAULT_MAX_VELOCITY
}
fn yes() -> bool {
    true
}

impl Servo {
    /// A servo on `wall` with target `stress` (Pa), gain 0.5, cap 1 m/s.
    pub fn new(wall: &str, stress: f64) -> Self {
        Servo {
            wall: wall.into(),
            target_stress: stress,
            gain: DEFAULT_GAIN,
            max_velocity: DEFAULT_MAX_VELOCITY,
            enabled: true,
        }
    }
    /// Validates the fields.
    pub fn validate(&self, at: &str) -> Result<()> {
        check_non_negative(&format!("{at}.target_stress"), self.target_stress)?;
        check_range(&format!("{at}.gain"), self.gain, 1e-12, 1.0)?;
        check_positive(&format!("{at}.max_velocity"), self.max_velocity)?;
        Ok(())
    }
    /// The inward speed (m/s) for measured stress `sigma`, area `area`, wall-contact stiffness
    /// `kn_sum` and time step `dt`.
    pub fn speed(&self, sigma: f64, area: f64, kn_sum: f64, dt: f64) -> f64 {
        servo_speed(
            self.gain * area,
            self.max_velocity,
            self.target_stress - sigma,
            kn_sum,
            dt,
        )
    }
}

/// PFC's servo law: v = g err / (Σk_n Δt), at most `max_velocity`, with `g` the gain (× the
/// area for a stress error); without contact stiffness (or Δt = 0) the cap with the error's
/// sign. (The products are in the order the wall servo always used, so its bits are kept.)
pub(crate) fn servo_speed(g: f64, max_velocity: f64, err: f64, kn_sum: f64, dt: f64) -> f64 {
    let v = if err == 0.0 {
        0.0
    } else if kn_sum > 0.0 && dt > 0.0 {
        g * err / (kn_sum * dt)
    } else {
        max_velocity * err.signum()
    };
    v.clamp(-max_velocity, max_velocity)
}

/// A force-controlled mesh wall: it translates along `axis` (towards the balls it presses) so
/// that the balls' push back along the axis, −F·â with F the force on the mesh, reaches
/// `target_force`, by the same law as a wall servo (the area cancels out: v = α (F_target −
/// F_a) / (Σk_n Δt), capped). Its angular velocity is left as set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshServo {
    /// Name of the controlled mesh wall.
    pub mesh: String,
    /// Direction in which the mesh presses (normalised when used; non-zero).
    pub axis: [f64; 3],
    /// Target force (N), compression positive.
    pub target_force: f64,
    /// α, relaxation factor in (0, 1] (default: 0.5).
    #[serde(default = "half")]
    pub gain: f64,
    /// Velocity cap (m/s) (default: 1.0).
    #[serde(default = "one")]
    pub max_velocity: f64,
    /// Whether the servo acts (default: true).
    #[serde(default = "yes")]
    pub enabled: bool,
}

impl MeshServo {
    /// A servo pressing `mesh` along `axis` to `force` (N), gain 0.5, cap 1 m/s.
    pub fn new(mesh: &str, axis: [f64; 3], force: f64) -> Self {
        MeshServo {
            mesh: mesh.into(),
            axis,
            target_force: force,
            gain: DEFAULT_GAIN,
            max_velocity: DEFAULT_MAX_VELOCITY,
            enabled: true,
        }
    }
    /// Validates the fields; `at` names the servo in messages.
    pub fn validate(&self, at: &str) -> Result<()> {
        crate::error::check_finite3(&format!("{at}.axis"), self.axis)?;
        let n = self.axis.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n == 0.0 {
            return Err(crate::error::Error::invalid(
                format!("{at}.axis"),
                "[0, 0, 0]",
                "must be a non-zero direction",
            ));
        }
        check_non_negative(&format!("{at}.target_force"), self.target_force)?;
        check_range(&format!("{at}.gain"), self.gain, 1e-12, 1.0)?;
        check_positive(&format!("{at}.max_velocity"), self.max_velocity)?;
        Ok(())
    }
    /// The unit axis.
    pub fn unit_axis(&self) -> [f64; 3] {
        let n = self.axis.iter().map(|x| x * x).sum::<f64>().sqrt();
        [self.axis[0] / n, self.axis[1] / n, self.axis[2] / n]
    }
    /// The speed along the axis (m/s) for the measured push-back `force` (N), the mesh
    /// contacts' Σk_n and the time step.
    pub fn speed(&self, force: f64, kn_sum: f64, dt: f64) -> f64 {
        servo_speed(
            self.gain,
            self.max_velocity,
            self.target_force - force,
            kn_sum,
            dt,
        )
    }
}
