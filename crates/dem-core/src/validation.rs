//! The reference report's test problems (hill memo §2, report lines 2920-3080), each returning
//! its published values beside the values computed here. `pavegrid demo` prints them; the
//! validation tests assert them.

use crate::body::{BallSpec, Fixity};
use crate::contact_model::{HillProps, LinearProps, ModelProps, Moisture};
use crate::error::Result;
use crate::model::Model;
use crate::params::{SimParams, TimeStep};
use serde::Serialize;

/// One published number and the value computed for it.
#[derive(Debug, Clone, Serialize)]
pub struct Check {
    /// Test problem.
    pub problem: &'static str,
    /// Quantity.
    pub quantity: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// Published value.
    pub published: f64,
    /// Computed value.
    pub computed: f64,
    /// Allowed relative error (absolute error when `published` is 0).
    pub tolerance: f64,
    /// Where the published value stands.
    pub source: &'static str,
}

impl Check {
    /// The relative error (absolute when the published value is 0).
    pub fn error(&self) -> f64 {
        if self.published == 0.0 {
            self.computed.abs()
        } else {
            (self.computed / self.published - 1.0).abs()
        }
    }
    /// True when the error is within the tolerance.
    pub fn passes(&self) -> bool {
        self.error() <= self.tolerance
    }
}

/// Granite (Figure 9): density (kg/m³), Young's modulus (Pa), Poisson's ratio.
pub const GRANITE: (f64, f64, f64) = (2650.0, 29e9, 0.15);
/// Radii of the bottom and top grains (m) (Eq. 24).
pub const TWO_GRAIN_RADII: (f64, f64) = (7.5e-3, 5.0e-3);
const TOL: f64 = 1e-4;

/// The two-grain problem (Figure 8): bottom grain (7.5 mm) at the origin, top grain (5 mm)
/// touching it from above, both with imposed motion, dt = 1 µs, local damping 0.7. Returns the
/// model and the two ids (bottom, top).
pub fn two_grains(props: ModelProps) -> Result<(Model, u64, u64)> {
    let (rho, _, _) = GRANITE;
    let (r1, r2) = TWO_GRAIN_RADII;
    let mut m = Model::new(SimParams {
        time_step: TimeStep::Fixed(1e-6),
        local_damping: 0.7,
        ..Default::default()
    })?;
    let bottom = m.add_ball(&BallSpec::new([0.0, 0.0, 0.0], r1, rho).group("grain"))?;
    let top = m.add_ball(&BallSpec::new([0.0, 0.0, r1 + r2], r2, rho).group("grain"))?;
    m.set_contact_model("grain", "grain", props)?;
    m.set_fixity(bottom, Fixity::ALL)?;
    m.set_fixity(top, Fixity::ALL)?;
    Ok((m, bottom, top))
}

/// Loading stage A: the top grain moves down 0.1 mm (1000 cycles at 0.1 m/s).
pub fn stage_a(m: &mut Model, top: u64) -> Result<()> {
    m.set_velocity(top, [0.0, 0.0, -0.1])?;
    m.cycle(1000)?;
    m.set_velocity(top, [0.0, 0.0, 0.0])
}

/// Loading stage B: the top grain rotates 0.02 rad about +y (1000 cycles at 20 rad/s); its
/// contact point moves −99.0 µm along x (lever 4.95 mm).
pub fn stage_b(m: &mut Model, top: u64) -> Result<()> {
    m.set_spin(top, [0.0, 20.0, 0.0])?;
    m.cycle(1000)?;
    m.set_spin(top, [0.0, 0.0, 0.0])
}

fn granite_hill(friction: f64, damping: f64, suction: f64) -> HillProps {
    let (_, e, nu) = GRANITE;
    HillProps::new(e, nu)
        .friction(friction)
        .damping_constant(damping)
        .suction(suction)
}

fn prop(m: &Model, a: u64, b: u64, name: &str) -> Result<f64> {
    let c = m
        .contact_between(a, b)?
        .ok_or_else(|| crate::Error::NotFound {
            kind: "contact",
            name: format!("({a}, {b})"),
            hint: String::new(),
        })?;
    Ok(c.get(name).unwrap_or(f64::NAN))
}

fn shear_x(m: &Model, a: u64, b: u64) -> Result<f64> {
    Ok(m.contact_between(a, b)?
        .map(|c| c.force_on_b.x)
        .unwrap_or(f64::NAN))
}

/// Eq. 22-23: the linear model (E* = 29 GPa, κ* = 1, μ = 0.4) at the end of stage B.
pub fn linear_two_grains() -> Result<Vec<Check>> {
    let (mut m, bottom, top) = two_grains(ModelProps::Linear(
        LinearProps::new(29e9, 1.0).friction(0.4),
    ))?;
    stage_a(&mut m, top)?;
    stage_b(&mut m, top)?;
    let p = "two grains, linear";
    let src = "hill memo Eq. 22-23 (report lines 2965-2985)";
    Ok(vec![
        Check {
            problem: p,
            quantity: "k_n",
            unit: "N/m",
            published: 1.8221e8,
            computed: prop(&m, bottom, top, "kn")?,
            tolerance: TOL,
            source: src,
        },
        Check {
            problem: p,
            quantity: "F_n",
            unit: "N",
            published: -1.8221e4,
            computed: prop(&m, bottom, top, "normal_force")?,
            tolerance: TOL,
            source: src,
        },
        Check {
            problem: p,
            quantity: "F_ss (slip)",
            unit: "N",
            published: 7.2884e3,
            computed: shear_x(&m, bottom, top)?,
            tolerance: TOL,
            source: src,
        },
    ])
}

/// Eq. 24-25: the hill model at the end of stage B.
pub fn hill_two_grains() -> Result<Vec<Check>> {
    let props = granite_hill(0.4, 0.07, 200e3);
    let (ee, ge) = (props.effective_young(false), props.effective_shear(false));
    let (mut m, bottom, top) = two_grains(ModelProps::Hill(props))?;
    stage_a(&mut m, top)?;
    stage_b(&mut m, top)?;
    let p = "two grains, hill";
    let src = "hill memo Eq. 24-25 (report lines 2990-3012)";
    Ok(vec![
        Check {
            problem: p,
            quantity: "E_e",
            unit: "Pa",
            published: 14.834e9,
            computed: ee,
            tolerance: TOL,
            source: src,
        },
        Check {
            problem: p,
            quantity: "k~_n",
            unit: "N m^-3/2",
            published: 1.0833e9,
            computed: prop(&m, bottom, top, "kn_coef")?,
            tolerance: TOL,
            source: src,
        },
        Check {
            problem: p,
            quantity: "F_n",
            unit: "N",
            published: -1.0833e3,
            computed: prop(&m, bottom, top, "normal_force")?,
            tolerance: TOL,
            source: src,
        },
        Check {
            problem: p,
            quantity: "G_e",
            unit: "Pa",
            published: 3.4078e9,
            computed: ge,
            tolerance: TOL,
            source: src,
        },
        Check {
            problem: p,
            quantity: "k~_s",
            unit: "N m^-3/2",
            published: 1.4932e9,
            computed: prop(&m, bottom, top, "ks_coef")?,
            tolerance: TOL,
            source: src,
        },
        Check {
            problem: p,
            quantity: "F_ss (slip)",
            unit: "N",
            published: 4.3332e2,
            computed: shear_x(&m, bottom, top)?,
            tolerance: TOL,
            source: src,
        },
    ])
}

/// Eq. 26-27: the dashpots (tolerance 1e-3).
pub fn hill_dashpots() -> Result<Vec<Check>> {
    let p = "two grains, hill dashpots";
    let src = "hill memo Eq. 26-27 (report lines 3015-3035)";
    // Normal: α_h = 0 to the end of stage B, then α_h = 0.07 and 100 m/s down for one step.
    let (mut m, bottom, top) = two_grains(ModelProps::Hill(granite_hill(0.4, 0.0, 0.0)))?;
    stage_a(&mut m, top)?;
    stage_b(&mut m, top)?;
    m.set_contact_property("hill", None, "damping_constant", 0.07)?;
    m.set_velocity(top, [0.0, 0.0, -100.0])?;
    m.cycle(1)?;
    let eta_n = prop(&m, bottom, top, "eta_n")?;
    let moving = prop(&m, bottom, top, "normal_force")?;
    m.set_velocity(top, [0.0, 0.0, 0.0])?;
    m.cycle(1)?;
    let rest = prop(&m, bottom, top, "normal_force")?;
    // Shear: α_h = 0 and μ = 1000 to the end of stage B, then α_h = 0.07 and 1000 rad/s.
    let (mut m, bottom, top) = two_grains(ModelProps::Hill(granite_hill(1000.0, 0.0, 0.0)))?;
    stage_a(&mut m, top)?;
    stage_b(&mut m, top)?;
    let before = shear_x(&m, bottom, top)?;
    m.set_contact_property("hill", None, "damping_constant", 0.07)?;
    m.set_spin(top, [0.0, 1000.0, 0.0])?;
    m.cycle(1)?;
    let eta_s = prop(&m, bottom, top, "eta_s")?;
    let rotating = shear_x(&m, bottom, top)?;
    m.set_spin(top, [0.0, 0.0, 0.0])?;
    m.cycle(1)?;
    let srest = shear_x(&m, bottom, top)?;
    let c = |q, u, published, computed| Check {
        problem: p,
        quantity: q,
        unit: u,
        published,
        computed,
        tolerance: 1e-3,
        source: src,
    };
    Ok(vec![
        c("eta~_n", "kg m^-1/4 s^-1", 75.378, eta_n),
        c("F_n moving (100 m/s)", "N", -3.9604e3, moving),
        c("F_n at rest", "N", -3.0640e3, rest),
        c("F_ss end of stage B (mu = 1000)", "N", 1.4783e3, before),
        c("eta~_s", "kg m^-1/4 s^-1", 88.497, eta_s),
        c("F_ss rotating (1000 rad/s)", "N", 1.5960e3, rotating),
        c("F_ss at rest", "N", 1.5522e3, srest),
    ])
}

/// Figures 13-16: the moisture sequence. Returns the checks and the final model.
pub fn hill_moisture() -> Result<(Vec<Check>, Model)> {
    let p = "two grains, hill moisture";
    let src = "hill memo Figures 13-16 (report lines 3037-3060)";
    let (mut m, bottom, top) = two_grains(ModelProps::Hill(granite_hill(0.4, 0.07, 200e3)))?;
    m.set_fixity(top, Fixity::FREE)?;
    let mut checks = Vec::new();
    let c = |q, u, published, computed, tolerance| Check {
        problem: p,
        quantity: q,
        unit: u,
        published,
        computed,
        tolerance,
        source: src,
    };
    let wetted = m.make_wet(200e3, 0.0)? as f64;
    checks.push(c("contacts made wet", "-", 1.0, wetted, 0.0));
    let settle = |m: &mut Model| -> Result<f64> {
        m.cycle(20_000)?;
        prop(m, bottom, top, "overlap")
    };
    let gap = |m: &Model| -> Result<f64> {
        let b = m.balls();
        let (i, j) = (m.index_of(bottom)?, m.index_of(top)?);
        Ok((b.pos[j] - b.pos[i]).norm() - b.radius[i] - b.radius[j])
    };
    // Moves the top grain by dz at 1 µm per cycle (imposed), then releases it.
    let lift = |m: &mut Model, dz: f64| -> Result<()> {
        m.set_fixity(top, Fixity::ALL)?;
        let n = (dz.abs() / 1e-6).round() as u64;
        m.set_velocity(top, [0.0, 0.0, dz.signum() * 1e-6 / m.time_step()])?;
        m.cycle(n)?;
        m.set_velocity(top, [0.0, 0.0, 0.0])?;
        m.set_fixity(top, Fixity::FREE)
    };
    let d = settle(&mut m)?;
    checks.push(c("equilibrium overlap", "m", 5.9463e-6, d, TOL));
    checks.push(c(
        "F^m at equilibrium",
        "N",
        15.708,
        prop(&m, bottom, top, "moisture_force")?,
        TOL,
    ));
    lift(&mut m, 1.0e-3)?;
    let fm_lifted = prop(&m, bottom, top, "moisture_force")?;
    checks.push(c(
        "moisture force lifted 1 mm (0 < F^m < F^m_max)",
        "-",
        1.0,
        (fm_lifted > 0.0 && fm_lifted < 15.708) as u8 as f64,
        0.0,
    ));
    checks.push(c(
        "overlap after lift and release",
        "m",
        5.9463e-6,
        settle(&mut m)?,
        TOL,
    ));
    lift(&mut m, 9.9e-3)?;
    m.set_fixity(top, Fixity::ALL)?;
    checks.push(c(
        "state at a gap below 2 s_cr = 10 mm (2 = wet)",
        "-",
        Moisture::Wet as u8 as f64,
        prop(&m, bottom, top, "moisture")?,
        0.0,
    ));
    lift(&mut m, 0.2e-3)?;
    m.set_fixity(top, Fixity::ALL)?;
    m.cycle(1)?;
    let ruptured = match m.contact_between(bottom, top)? {
        Some(v) => v.get("moisture").unwrap_or(f64::NAN),
        None => Moisture::Ruptured as u8 as f64,
    };
    checks.push(c(
        "state beyond 2 s_cr (1 = ruptured)",
        "-",
        Moisture::Ruptured as u8 as f64,
        ruptured,
        0.0,
    ));
    lift(&mut m, 2.0e-3)?;
    m.set_fixity(top, Fixity::ALL)?;
    m.cycle(1)?;
    checks.push(c(
        "contacts left after rupture",
        "-",
        0.0,
        m.contact_between(bottom, top)?.is_some() as u8 as f64,
        0.0,
    ));
    let g = gap(&m)?;
    lift(&mut m, -(g - 1.99e-3))?;
    m.set_fixity(top, Fixity::ALL)?;
    checks.push(c("gap before re-wetting", "m", 1.99e-3, gap(&m)?, 1e-3));
    let wetted = m.make_wet(200e3, 2.5e-3)? as f64;
    checks.push(c("contacts wetted within 2.5 mm", "-", 1.0, wetted, 0.0));
    m.set_fixity(top, Fixity::FREE)?;
    checks.push(c(
        "overlap after re-wetting and release",
        "m",
        5.9463e-6,
        settle(&mut m)?,
        TOL,
    ));
    checks.push(c(
        "F^m after re-wetting",
        "N",
        15.708,
        prop(&m, bottom, top, "moisture_force")?,
        TOL,
    ));
    Ok((checks, m))
}

/// §2.2, Figure 17: the 27-grain assembly under gravity. Returns the checks and the final model.
pub fn assembly_27() -> Result<(Vec<Check>, Model)> {
    let (rho, _, _) = GRANITE;
    let r = 5e-3;
    let mut m = Model::new(SimParams {
        gravity: [0.0, 0.0, -9.81],
        local_damping: 0.7,
        ..Default::default()
    })?;
    let side = 0.05;
    m.add_cuboid_vessel([0.0; 3], [side; 3])?;
    let start = 0.5 * side - 2.0 * r;
    m.add_balls(&crate::generate::cubic_lattice(
        [start; 3],
        [3, 3, 3],
        2.0 * r,
        r,
        rho,
        "grain",
    )?)?;
    m.set_contact_model(
        "grain",
        "grain",
        ModelProps::Hill(granite_hill(0.4, 0.07, 200e3)),
    )?;
    m.set_contact_model(
        "grain",
        "wall",
        ModelProps::Linear(LinearProps::new(29e6, 1.0).friction(0.4)),
    )?;
    for _ in 0..40 {
        m.cycle(2000)?;
        if m.kinetic_energy() < 1e-14 && m.cycle_count() > 20_000 {
            break;
        }
    }
    let weight = 27.0 * rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3) * 9.81;
    let bottom = m.wall_index("z_lo")?;
    let src = "hill memo §2.2 (report lines 3070-3080)";
    let p = "27-grain assembly";
    let checks = vec![
        Check {
            problem: p,
            quantity: "total weight W (report rounds to 3 digits)",
            unit: "N",
            published: 0.368,
            computed: weight,
            tolerance: 1.4e-3,
            source: src,
        },
        Check {
            problem: p,
            quantity: "bottom-wall force / W",
            unit: "-",
            published: 1.0,
            computed: -m.wall_force(bottom).z / weight,
            tolerance: 1e-3,
            source: src,
        },
    ];
    Ok((checks, m))
}
