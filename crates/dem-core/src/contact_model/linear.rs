//! The linear contact model (PFC's `linear`): linear springs with a Coulomb slider, no tension,
//! optional normal and shear dashpots; shear force updated incrementally.
//!
//! Stiffnesses come from the deformability method: k_n = A E*/L with A = π r̄², r̄ the smaller
//! radius (the ball radius against a wall) and L = R1 + R2 (the ball radius against a wall);
//! k_s = k_n/κ*. Hill memo Eq. 22-23 and Figure 9 give the two-grain check
//! (k_n = 1.8221e8 N/m for E* = 29 GPa, R = 7.5 and 5.0 mm).

use super::{ContactLaw, Kinematics, LawOut, PairInfo, Stiffness, coulomb_slider, dashpot_factor};
use crate::error::{Error, Result, check_non_negative, check_positive, check_range};
use crate::math::{Vec3, rotate_into_plane};
use serde::{Deserialize, Serialize};

/// Properties of the linear model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearProps {
    /// E*, effective modulus of the deformability method (Pa), ≥ 0.
    pub effective_modulus: f64,
    /// κ*, normal-to-shear stiffness ratio (> 0; default 1).
    #[serde(default = "one")]
    pub stiffness_ratio: f64,
    /// μ, friction coefficient (≥ 0; default 0).
    #[serde(default)]
    pub friction: f64,
    /// β_n, normal critical-damping ratio of the dashpot ([0, 1]; default 0).
    #[serde(default)]
    pub normal_damping: f64,
    /// β_s, shear critical-damping ratio of the dashpot ([0, 1]; default 0).
    #[serde(default)]
    pub shear_damping: f64,
}

fn one() -> f64 {
    1.0
}

impl LinearProps {
    /// Linear properties with E* and κ*, no friction, no dashpots.
    pub fn new(effective_modulus: f64, stiffness_ratio: f64) -> Self {
        LinearProps {
            effective_modulus,
            stiffness_ratio,
            friction: 0.0,
            normal_damping: 0.0,
            shear_damping: 0.0,
        }
    }
    /// Sets the friction coefficient.
    pub fn friction(mut self, mu: f64) -> Self {
        self.friction = mu;
        self
    }
}

/// Per-contact state of the linear model.
#[derive(Debug, Clone, Copy, Default)]
pub struct LinearState {
    /// k_n (N/m).
    pub kn: f64,
    /// k_s (N/m).
    pub ks: f64,
    /// μ.
    pub friction: f64,
    /// β_n.
    pub normal_damping: f64,
    /// β_s.
    pub shear_damping: f64,
    /// m_c, effective inertial mass (kg).
    pub m_c: f64,
    /// Linear normal force F_n^l (N), > 0 tension (so ≤ 0 here).
    pub fn_l: f64,
    /// Linear shear force F_s^l (N), on end 2, global axes.
    pub fs_l: Vec3,
    /// Normal dashpot force F_n^d (N), > 0 tension.
    pub fn_d: f64,
    /// Shear dashpot force (N), on end 2.
    pub fs_d: Vec3,
    /// Contact gap of the last update (m).
    pub gap: f64,
}

/// The linear contact model.
#[derive(Debug, Clone, Copy, Default)]
pub struct Linear;

impl Linear {
    /// The linear part's force update, shared by the linear parallel-bond model.
    #[inline(always)]
    pub(crate) fn update<const ENERGY: bool>(s: &mut LinearState, k: &Kinematics) -> LawOut {
        s.gap = k.gap;
        if k.gap >= 0.0 {
            s.fn_l = 0.0;
            s.fs_l = Vec3::zeros();
            s.fn_d = 0.0;
            s.fs_d = Vec3::zeros();
            return LawOut::default();
        }
        let n = k.n;
        let vn = k.vel.dot(&n);
        let vs = k.vel - n * vn;
        let fn_l = s.kn * k.gap;
        let cap = -s.friction * fn_l;
        let trial = rotate_into_plane(&s.fs_l, &n) - vs * (s.ks * k.dt);
        let mut out = LawOut::default();
        let (fs_l, slip) = coulomb_slider::<ENERGY>(trial, cap, s.ks);
        out.slip = slip;
        let (mut fn_d, mut fs_d) = (0.0, Vec3::zeros());
        if s.normal_damping > 0.0 {
            fn_d = 2.0 * s.normal_damping * (s.m_c * s.kn).sqrt() * vn;
        }
        if s.shear_damping > 0.0 {
            fs_d = -vs * (2.0 * s.shear_damping * (s.m_c * s.ks).sqrt());
        }
        if ENERGY {
            out.dashpot = (fn_d * vn - fs_d.dot(&vs)) * k.dt;
        }
        s.fn_l = fn_l;
        s.fs_l = fs_l;
        s.fn_d = fn_d;
        s.fs_d = fs_d;
        out.force = -n * (fn_l + fn_d) + fs_l + fs_d;
        out
    }

    /// The springs' stiffnesses, open or closed (a contact in the list may close next step).
    /// The open-contact fast path of the linear part.
    #[inline(always)]
    pub(crate) fn open_linear(s: &mut LinearState, gap: f64) -> bool {
        if gap < 0.0 {
            return false;
        }
        if s.gap < 0.0 {
            s.fn_l = 0.0;
            s.fs_l = Vec3::zeros();
            s.fn_d = 0.0;
            s.fs_d = Vec3::zeros();
        }
        s.gap = gap;
        true
    }

    pub(crate) fn stiffness_of(s: &LinearState) -> Stiffness {
        Stiffness {
            kn: s.kn / dashpot_factor(s.normal_damping).powi(2),
            ks: s.ks / dashpot_factor(s.shear_damping).powi(2),
            kt: 0.0,
            kb: 0.0,
        }
    }

    pub(crate) fn energy_of(s: &LinearState) -> f64 {
        let mut e = 0.0;
        if s.kn > 0.0 {
            e += 0.5 * s.fn_l * s.fn_l / s.kn;
        }
        if s.ks > 0.0 {
            e += 0.5 * s.fs_l.norm_squared() / s.ks;
        }
        e
    }

    pub(crate) fn validate_parts(p: &LinearProps, at: &str) -> Result<()> {
        check_non_negative(&format!("{at}.effective_modulus"), p.effective_modulus)?;
        check_positive(&format!("{at}.stiffness_ratio"), p.stiffness_ratio)?;
        check_non_negative(&format!("{at}.friction"), p.friction)?;
        check_range(&format!("{at}.normal_damping"), p.normal_damping, 0.0, 1.0)?;
        check_range(&format!("{at}.shear_damping"), p.shear_damping, 0.0, 1.0)?;
        Ok(())
    }

    pub(crate) fn state_of(p: &LinearProps, pair: &PairInfo) -> LinearState {
        let rbar = pair.r_min();
        let kn = std::f64::consts::PI * rbar * rbar * p.effective_modulus / pair.length();
        LinearState {
            kn,
            ks: kn / p.stiffness_ratio,
            friction: p.friction,
            normal_damping: p.normal_damping,
            shear_damping: p.shear_damping,
            m_c: pair.m_eff(),
            fn_l: 0.0,
            fs_l: Vec3::zeros(),
            fn_d: 0.0,
            fs_d: Vec3::zeros(),
            gap: f64::INFINITY,
        }
    }

    pub(crate) fn set_linear_property(s: &mut LinearState, name: &str, value: f64) -> Result<bool> {
        match name {
            "friction" => {
                check_non_negative(name, value)?;
                s.friction = value
            }
            "normal_damping" => {
                check_range(name, value, 0.0, 1.0)?;
                s.normal_damping = value
            }
            "shear_damping" => {
                check_range(name, value, 0.0, 1.0)?;
                s.shear_damping = value
            }
            "kn" => {
                check_non_negative(name, value)?;
                s.kn = value
            }
            "ks" => {
                check_non_negative(name, value)?;
                s.ks = value
            }
            _ => return Ok(false),
        }
        Ok(true)
    }

    /// A property of the linear part: the derived forces, else a column of [`LINEAR_COLUMNS`].
    pub(crate) fn linear_property(s: &LinearState, name: &str) -> Option<f64> {
        match name {
            "normal_force" => Some(s.fn_l + s.fn_d),
            "linear_normal_force" => Some(s.fn_l),
            "shear_force" => Some((s.fs_l + s.fs_d).norm()),
            _ => super::column_value::<Linear>(s, name),
        }
    }
}

/// The columns of the linear state, read through the path `$($pre).*` of a state that holds it
/// (the linear parallel-bond state's `linear`), followed by `$extra` (more `columns!` entries):
/// the one list of the linear state's fields, for both models.
macro_rules! linear_columns {
    ($S:ty; $($pre:ident .)*; $($extra:tt)*) => {
        $crate::contact_model::columns![$S;
            "kn" => $($pre .)* kn,
            "ks" => $($pre .)* ks,
            "friction" => $($pre .)* friction,
            "normal_damping" => $($pre .)* normal_damping,
            "shear_damping" => $($pre .)* shear_damping,
            "m_c" => $($pre .)* m_c,
            "fn_l" => $($pre .)* fn_l,
            "fs_l_x" => $($pre .)* fs_l.x,
            "fs_l_y" => $($pre .)* fs_l.y,
            "fs_l_z" => $($pre .)* fs_l.z,
            "fn_d" => $($pre .)* fn_d,
            "fs_d_x" => $($pre .)* fs_d.x,
            "fs_d_y" => $($pre .)* fs_d.y,
            "fs_d_z" => $($pre .)* fs_d.z,
            "gap" => $($pre .)* gap,
            $($extra)*
        ]
    };
}
pub(crate) use linear_columns;

/// The linear state's columns.
pub(crate) const LINEAR_COLUMNS: &[super::Column<LinearState>] = linear_columns!(LinearState;;);

impl ContactLaw for Linear {
    const NAME: &'static str = "linear";
    type Props = LinearProps;
    type State = LinearState;
    const COLUMNS: &'static [super::Column<LinearState>] = LINEAR_COLUMNS;

    fn validate(p: &LinearProps, at: &str) -> Result<()> {
        Self::validate_parts(p, at)
    }
    fn new_state(p: &LinearProps, pair: &PairInfo) -> LinearState {
        Self::state_of(p, pair)
    }
    #[inline(always)]
    fn force<const ENERGY: bool>(s: &mut LinearState, k: &Kinematics) -> LawOut {
        Self::update::<ENERGY>(s, k)
    }
    #[inline(always)]
    fn open_update(s: &mut LinearState, gap: f64) -> bool {
        Self::open_linear(s, gap)
    }
    fn persistent(_s: &LinearState) -> bool {
        false
    }
    fn active(s: &LinearState) -> bool {
        s.gap < 0.0
    }
    fn stiffness(s: &LinearState) -> Stiffness {
        Self::stiffness_of(s)
    }
    fn strain_energy(s: &LinearState) -> f64 {
        Self::energy_of(s)
    }
    fn set_property(s: &mut LinearState, name: &str, value: f64) -> Result<()> {
        if Self::set_linear_property(s, name, value)? {
            Ok(())
        } else {
            Err(Error::NotFound {
                kind: "linear-model property",
                name: name.into(),
                hint: " (modifiable: friction, normal_damping, shear_damping, kn, ks)".into(),
            })
        }
    }
    fn property(s: &LinearState, name: &str) -> Option<f64> {
        Self::linear_property(s, name)
    }
}

/// The scalar kernels of the force pass and the time-step estimate.
impl crate::contact::ContactKernel for Linear {}
