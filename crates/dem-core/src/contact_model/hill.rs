//! The hill contact model (hill memo §1, Eq. 7-21): Hertz-Mindlin springs in parallel with
//! dashpots, Coulomb friction, and a liquid-bridge moisture force for wet contacts.
//!
//! Properties map to state variables by Table 4:
//! k̃_n = 4/3 E_e √R_e, k̃_s = 8 G_e √R_e, η̃_n = α_h √(m_e k̃_n), η̃_s = α_h √(m_e k̃_s), with
//! R_e = (1/R1 + 1/R2)⁻¹, E_e = ((1−ν1²)/E1 + (1−ν2²)/E2)⁻¹,
//! G_e = (2(1+ν1)(2−ν1)/E1 + 2(1+ν2)(2−ν2)/E2)⁻¹, m_e = (1/m1 + 1/m2)⁻¹.
//!
//! Against a wall (an extension: the memo's implementation supports grain-grain contacts only,
//! footnote 10) the wall is a half-space: R2 → ∞, m2 → ∞, and the wall's E and ν default to the
//! grain's.

use super::{
    Column, ColumnValue, ContactLaw, Kinematics, LawOut, PairInfo, Stiffness, column_value,
    columns, coulomb_slider, dashpot_factor,
};
use crate::error::{Error, Result, check_non_negative, check_poisson, check_positive, check_range};
use crate::math::{Vec3, dot3, rotate_into_plane};
use serde::{Deserialize, Serialize};

/// Moisture state M of a hill contact (Table 4).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u8)]
pub enum Moisture {
    /// M = 0: dry.
    #[default]
    Dry = 0,
    /// M = 1: dry, the liquid bridge has ruptured.
    Ruptured = 1,
    /// M = 2: wet.
    Wet = 2,
}

/// A checkpoint column holds M as its code.
impl ColumnValue for Moisture {
    fn to_column(self) -> f64 {
        self as u8 as f64
    }
    fn from_column(v: f64) -> Self {
        match v as u8 {
            2 => Moisture::Wet,
            1 => Moisture::Ruptured,
            _ => Moisture::Dry,
        }
    }
}

/// Properties of the hill model (Tables 2, 3 and 5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HillProps {
    /// E_g, Young's modulus of the grains (Pa), > 0.
    pub young_modulus: f64,
    /// ν_g, Poisson's ratio of the grains, in (−1, 0.5).
    pub poisson_ratio: f64,
    /// μ, friction coefficient (≥ 0; default 0).
    #[serde(default)]
    pub friction: f64,
    /// α_h, damping constant ([0, 1]; default 0).
    #[serde(default)]
    pub damping_constant: f64,
    /// ψ, suction (Pa, ≥ 0; default 0). Used by contacts made wet; new contacts are dry.
    #[serde(default)]
    pub suction: f64,
    /// Young's modulus of a wall (Pa) for grain-wall contacts; default: the grain's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_young_modulus: Option<f64>,
    /// Poisson's ratio of a wall for grain-wall contacts; default: the grain's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_poisson_ratio: Option<f64>,
}

impl HillProps {
    /// Hill properties for grains of modulus `e` and Poisson's ratio `nu`, dry, no friction.
    pub fn new(e: f64, nu: f64) -> Self {
        HillProps {
            young_modulus: e,
            poisson_ratio: nu,
            friction: 0.0,
            damping_constant: 0.0,
            suction: 0.0,
            wall_young_modulus: None,
            wall_poisson_ratio: None,
        }
    }
    /// Sets μ.
    pub fn friction(mut self, mu: f64) -> Self {
        self.friction = mu;
        self
    }
    /// Sets α_h.
    pub fn damping_constant(mut self, a: f64) -> Self {
        self.damping_constant = a;
        self
    }
    /// Sets ψ (Pa).
    pub fn suction(mut self, psi: f64) -> Self {
        self.suction = psi;
        self
    }

    /// (E, ν) of end 1 and end 2: the grains', or a grain's and the wall's.
    fn ends(&self, wall: bool) -> ((f64, f64), (f64, f64)) {
        let g = (self.young_modulus, self.poisson_ratio);
        let w = (
            self.wall_young_modulus.unwrap_or(g.0),
            self.wall_poisson_ratio.unwrap_or(g.1),
        );
        (g, if wall { w } else { g })
    }

    /// E_e of Table 4 for two grains (or a grain and the wall).
    pub fn effective_young(&self, wall: bool) -> f64 {
        let ((e1, n1), (e2, n2)) = self.ends(wall);
        1.0 / ((1.0 - n1 * n1) / e1 + (1.0 - n2 * n2) / e2)
    }

    /// G_e of Table 4.
    pub fn effective_shear(&self, wall: bool) -> f64 {
        let ((e1, n1), (e2, n2)) = self.ends(wall);
        1.0 / (2.0 * (1.0 + n1) * (2.0 - n1) / e1 + 2.0 * (1.0 + n2) * (2.0 - n2) / e2)
    }
}

/// Per-contact state of the hill model (Table 4).
#[derive(Debug, Clone, Copy, Default)]
pub struct HillState {
    /// k̃_n, normal stiffness coefficient (N·m^-3/2).
    pub kn_coef: f64,
    /// k̃_s, shear stiffness coefficient (N·m^-3/2).
    pub ks_coef: f64,
    /// η̃_n, normal damping coefficient (kg·m^-1/4·s^-1).
    pub eta_n: f64,
    /// η̃_s, shear damping coefficient (kg·m^-1/4·s^-1).
    pub eta_s: f64,
    /// μ.
    pub friction: f64,
    /// α_h.
    pub damping_constant: f64,
    /// ψ (Pa).
    pub suction: f64,
    /// m_e (kg).
    pub m_e: f64,
    /// R_o = s_cr = min(R1, R2) (m).
    pub r_o: f64,
    /// Moisture state M.
    pub moisture: Moisture,
    /// δ_o, overlap of the last update (m), > 0 is overlap.
    pub overlap: f64,
    /// F_s^h, Hertz-Mindlin shear force (N), on end 2, global axes: the shear history.
    pub fs_h: Vec3,
}

impl HillState {
    /// F^m_max = ψ π R_o² (Eq. 12).
    #[inline(always)]
    pub fn max_moisture_force(&self) -> f64 {
        self.suction * std::f64::consts::PI * self.r_o * self.r_o
    }
    /// Eq. 12 at gap `g` for a wet contact: F^m_max while overlapping, decaying as
    /// exp(−g / 2 s_cr) up to the rupture distance 2 s_cr, `None` beyond it.
    #[inline(always)]
    fn bridge_force(&self, g: f64) -> Option<f64> {
        if g < 0.0 {
            Some(self.max_moisture_force())
        } else if g <= 2.0 * self.r_o {
            Some(self.max_moisture_force() * (-g / (2.0 * self.r_o)).exp())
        } else {
            None
        }
    }
    /// F^m of the last update (Eq. 12), from the moisture state and the overlap.
    pub fn moisture_force(&self) -> f64 {
        if self.moisture != Moisture::Wet {
            return 0.0;
        }
        self.bridge_force(-self.overlap).unwrap_or(0.0)
    }
    /// Step 1 of the force update (Eq. 12): the moisture force F^m at gap `g`; a wet contact
    /// whose gap exceeds 2 s_cr ruptures (the state becomes [`Moisture::Ruptured`]).
    #[inline(always)]
    pub(crate) fn moisture_step(&mut self, g: f64) -> f64 {
        if self.moisture != Moisture::Wet {
            return 0.0;
        }
        self.bridge_force(g).unwrap_or_else(|| {
            self.moisture = Moisture::Ruptured;
            0.0
        })
    }
    fn update_damping(&mut self) {
        self.eta_n = self.damping_constant * (self.m_e * self.kn_coef).sqrt();
        self.eta_s = self.damping_constant * (self.m_e * self.ks_coef).sqrt();
    }
    /// Adds moisture (make_wet) with suction ψ: the state becomes wet (§1.8).
    pub fn make_wet(&mut self, suction: f64) {
        self.suction = suction;
        self.moisture = Moisture::Wet;
    }
    /// Removes moisture (make_dry): the state becomes dry (§1.8).
    pub fn make_dry(&mut self) {
        self.moisture = Moisture::Dry;
    }
}

/// The hill contact model.
#[derive(Debug, Clone, Copy, Default)]
pub struct Hill;

/// The hill state's columns.
const COLUMNS: &[Column<HillState>] = columns![HillState;
    kn_coef, ks_coef, eta_n, eta_s, friction, damping_constant, suction, m_e, r_o, moisture, overlap,
    "fs_h_x" => fs_h.x, "fs_h_y" => fs_h.y, "fs_h_z" => fs_h.z,
];

impl ContactLaw for Hill {
    const NAME: &'static str = "hill";
    type Props = HillProps;
    type State = HillState;
    const COLUMNS: &'static [Column<HillState>] = COLUMNS;

    fn validate(p: &HillProps, at: &str) -> Result<()> {
        check_positive(&format!("{at}.young_modulus"), p.young_modulus)?;
        check_poisson(&format!("{at}.poisson_ratio"), p.poisson_ratio)?;
        check_non_negative(&format!("{at}.friction"), p.friction)?;
        check_range(
            &format!("{at}.damping_constant"),
            p.damping_constant,
            0.0,
            1.0,
        )?;
        check_non_negative(&format!("{at}.suction"), p.suction)?;
        if let Some(e) = p.wall_young_modulus {
            check_positive(&format!("{at}.wall_young_modulus"), e)?;
        }
        if let Some(n) = p.wall_poisson_ratio {
            check_poisson(&format!("{at}.wall_poisson_ratio"), n)?;
        }
        Ok(())
    }

    fn new_state(p: &HillProps, pair: &PairInfo) -> HillState {
        let re = pair.r_eff();
        let kn_coef = 4.0 / 3.0 * p.effective_young(pair.wall) * re.sqrt();
        let ks_coef = 8.0 * p.effective_shear(pair.wall) * re.sqrt();
        let mut s = HillState {
            kn_coef,
            ks_coef,
            eta_n: 0.0,
            eta_s: 0.0,
            friction: p.friction,
            damping_constant: p.damping_constant,
            suction: p.suction,
            m_e: pair.m_eff(),
            r_o: pair.r_min(),
            moisture: Moisture::Dry,
            overlap: f64::NEG_INFINITY,
            fs_h: Vec3::zeros(),
        };
        s.update_damping();
        s
    }

    #[inline(always)]
    fn force<const ENERGY: bool>(s: &mut HillState, k: &Kinematics) -> LawOut {
        let g = k.gap;
        let f_m = s.moisture_step(g);
        let d = -g;
        s.overlap = d;
        let n = k.n;
        let mut out = LawOut::default();
        if d <= 0.0 {
            // Eq. 13, 16, 18 for δ_o ≤ 0: no surface force, shear history cleared.
            s.fs_h = Vec3::zeros();
            out.force = -n * f_m;
            return out;
        }
        let vn = dot3(&k.vel, &n); // δ̇_n > 0 opening; δ̇_o = −δ̇_n
        let vs = k.vel - n * vn;
        let sd = d.sqrt();
        let qd = sd.sqrt();
        // Step 2, Eq. 13: F_n^s = −k̃_n δ_o^3/2 − η̃_n δ_o^1/4 δ̇_o.
        let fn_d = s.eta_n * qd * vn;
        let fn_s = -s.kn_coef * d * sd + fn_d;
        // Step 3, Eq. 14: shear strength (never negative: a dashpot may briefly make F_n^s tensile).
        let c = -s.friction * fn_s;
        let cap = if c > 0.0 { c } else { 0.0 };
        // Eq. 15-16: trial Hertz-Mindlin shear force, kept in the no-slip region.
        let ks_t = s.ks_coef * sd;
        let fs_h0 = rotate_into_plane(&s.fs_h, &n);
        let trial = fs_h0 - vs * (ks_t * k.dt);
        let (fs_h, spring_slip) = coulomb_slider::<ENERGY>(trial, cap, ks_t);
        // Eq. 17-18: add the shear dashpot, keep the total in the no-slip region.
        let fs_d = -vs * (s.eta_s * qd);
        let total = fs_h + fs_d;
        let t2 = dot3(&total, &total);
        let capped = t2 > cap * cap;
        let fs = if capped {
            total * (cap / t2.sqrt())
        } else {
            total
        };
        if ENERGY {
            // Normal dashpot: η̃_n δ^1/4 δ̇_n² Δt.
            out.dashpot = fn_d * vn * k.dt;
            if capped {
                // Sliding: everything the shear force does beyond what the spring stores is
                // friction, −F_s·Δδ_s − ΔE_spring (at the current spring stiffness).
                let e_old = if ks_t > 0.0 {
                    0.5 * fs_h0.norm_squared() / ks_t
                } else {
                    0.0
                };
                let e_new = if ks_t > 0.0 {
                    0.5 * fs_h.norm_squared() / ks_t
                } else {
                    0.0
                };
                out.slip = -fs.dot(&vs) * k.dt - (e_new - e_old);
            } else {
                out.slip = spring_slip;
                out.dashpot -= fs_d.dot(&vs) * k.dt;
            }
        }
        s.fs_h = fs_h;
        // Eq. 7-11: F_c = F^s + F^m = −F_n^s n̂ + F_s − F^m n̂.
        out.force = -n * (fn_s + f_m) + fs;
        out
    }

    #[inline(always)]
    fn open_update(s: &mut HillState, gap: f64) -> bool {
        if gap <= 0.0 || s.moisture == Moisture::Wet {
            return false;
        }
        if s.overlap > 0.0 {
            s.fs_h = Vec3::zeros();
        }
        s.overlap = -gap;
        true
    }

    fn persistent(s: &HillState) -> bool {
        s.moisture == Moisture::Wet
    }

    fn active(s: &HillState) -> bool {
        s.moisture == Moisture::Wet || s.overlap > 0.0
    }

    fn stiffness(s: &HillState) -> Stiffness {
        // Eq. 19-21. For δ_o ≤ 0 (a wet bridge, or a contact about to close) the stiffness at
        // δ_o = 2e-4 R_o, so the step is already small when a contact starts to carry load.
        let d = if s.overlap > 2.0e-4 * s.r_o {
            s.overlap
        } else {
            2.0e-4 * s.r_o
        };
        let f = dashpot_factor(0.5 * s.damping_constant).powi(2);
        Stiffness {
            kn: 1.5 * s.kn_coef * d.sqrt() / f,
            ks: s.ks_coef * d.sqrt() / f,
            kt: 0.0,
            kb: 0.0,
        }
    }

    fn strain_energy(s: &HillState) -> f64 {
        if s.overlap <= 0.0 {
            return 0.0;
        }
        let d = s.overlap;
        // Hertz: ∫ k̃_n δ^3/2 dδ = 2/5 k̃_n δ^5/2; shear spring of stiffness k̃_s δ^1/2.
        let ks = s.ks_coef * d.sqrt();
        0.4 * s.kn_coef * d * d * d.sqrt()
            + if ks > 0.0 {
                0.5 * s.fs_h.norm_squared() / ks
            } else {
                0.0
            }
    }

    fn set_property(s: &mut HillState, name: &str, value: f64) -> Result<()> {
        match name {
            "friction" => {
                check_non_negative(name, value)?;
                s.friction = value;
            }
            "damping_constant" => {
                check_range(name, value, 0.0, 1.0)?;
                s.damping_constant = value;
                s.update_damping();
            }
            "suction" => {
                check_non_negative(name, value)?;
                s.suction = value;
            }
            _ => {
                return Err(Error::NotFound {
                    kind: "hill-model property",
                    name: name.into(),
                    hint: " (modifiable: friction, damping_constant, suction)".into(),
                });
            }
        }
        Ok(())
    }

    fn property(s: &HillState, name: &str) -> Option<f64> {
        match name {
            "moisture_force" => Some(s.moisture_force()),
            _ => column_value::<Hill>(s, name),
        }
    }

    fn derived(s: &HillState, name: &str, force: &Vec3, n: &Vec3) -> Option<f64> {
        // F_c = −(F_n^s + F^m) n̂ + F_s (Eq. 7-11).
        let fnc = force.dot(n);
        match name {
            "normal_force" => Some(-fnc - s.moisture_force()),
            "shear_force" => Some((force - n * fnc).norm()),
            _ => None,
        }
    }
}
