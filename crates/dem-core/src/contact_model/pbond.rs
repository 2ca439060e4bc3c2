//! The linear parallel-bond model (PFC's `linearpbond`): a linear part (as [`super::Linear`])
//! in parallel with a bonded interface of radius R̄ that carries force and moment.
//!
//! Bond stiffnesses per unit area follow the deformability method: k̄_n = Ē*/L, k̄_s = k̄_n/κ̄*,
//! with L = R1 + R2 (the ball radius against a wall). A = πR̄², I = πR̄⁴/4, J = πR̄⁴/2. The
//! update is incremental (Itasca 2016, linear parallel bond model):
//! F̄_n += k̄_n A Δδ_n (tension > 0), F̄_s −= k̄_s A Δδ_s, M̄_t −= k̄_s J Δθ_t, M̄_b −= k̄_n I Δθ_b.
//! Strength: σ̄ = F̄_n/A + β̄|M̄_b|R̄/I ≤ σ̄_c and τ̄ = |F̄_s|/A + β̄|M̄_t|R̄/J ≤ c̄ − σ̄_n tan φ̄,
//! or infinite (the default, as the geogrid uses). The linear part may have zero stiffness.

use super::linear::{Linear, LinearState};
use super::{
    Column, ColumnValue, ContactLaw, Kinematics, LawOut, PairInfo, Stiffness, column_value,
};
use crate::error::{Error, Result, check_non_negative, check_positive, check_range};
use crate::math::{Vec3, rotate_into_plane};
use serde::{Deserialize, Serialize};

/// Properties of the linear parallel-bond model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearPbondProps {
    /// E*, effective modulus of the linear part (Pa, ≥ 0; default 0: no linear springs).
    #[serde(default)]
    pub effective_modulus: f64,
    /// κ*, stiffness ratio of the linear part (default 1).
    #[serde(default = "one")]
    pub stiffness_ratio: f64,
    /// μ of the linear part (default 0).
    #[serde(default)]
    pub friction: f64,
    /// Ē*, bond effective modulus (Pa, ≥ 0).
    pub pb_effective_modulus: f64,
    /// κ̄*, bond stiffness ratio (> 0; default 1).
    #[serde(default = "one")]
    pub pb_stiffness_ratio: f64,
    /// λ̄, bond radius multiplier: R̄ = λ̄ min(R1, R2) (> 0; default 1). A bond radius set per
    /// contact overrides it.
    #[serde(default = "one")]
    pub pb_radius_multiplier: f64,
    /// σ̄_c, tensile strength (Pa); absent: infinite.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pb_tensile_strength: Option<f64>,
    /// c̄, cohesion (Pa); absent: infinite.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pb_cohesion: Option<f64>,
    /// φ̄, friction angle (degrees, [0, 90); default 0).
    #[serde(default)]
    pub pb_friction_angle: f64,
    /// β̄, moment-contribution factor ([0, 1]; default 1).
    #[serde(default = "one")]
    pub pb_moment_contribution: f64,
}

fn one() -> f64 {
    1.0
}

impl LinearPbondProps {
    /// A bond of effective modulus Ē* and stiffness ratio κ̄*, infinite strength, no linear part.
    pub fn new(pb_effective_modulus: f64, pb_stiffness_ratio: f64) -> Self {
        LinearPbondProps {
            effective_modulus: 0.0,
            stiffness_ratio: 1.0,
            friction: 0.0,
            pb_effective_modulus,
            pb_stiffness_ratio,
            pb_radius_multiplier: 1.0,
            pb_tensile_strength: None,
            pb_cohesion: None,
            pb_friction_angle: 0.0,
            pb_moment_contribution: 1.0,
        }
    }
}

/// How a bond broke.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum BondState {
    /// No bond (never bonded).
    #[default]
    None = 0,
    /// Intact.
    Bonded = 1,
    /// Broken in tension.
    BrokenTension = 2,
    /// Broken in shear.
    BrokenShear = 3,
}

/// A checkpoint column holds the bond state as its code.
impl ColumnValue for BondState {
    fn to_column(self) -> f64 {
        self as u8 as f64
    }
    fn from_column(v: f64) -> Self {
        match v as u8 {
            1 => BondState::Bonded,
            2 => BondState::BrokenTension,
            3 => BondState::BrokenShear,
            _ => BondState::None,
        }
    }
}

/// Per-contact state of the linear parallel-bond model.
#[derive(Debug, Clone, Copy, Default)]
pub struct LinearPbondState {
    /// The linear part.
    pub linear: LinearState,
    /// Bond state.
    pub bond: BondState,
    /// R̄, bond radius (m).
    pub radius: f64,
    /// k̄_n, bond normal stiffness per area (Pa/m).
    pub kn: f64,
    /// k̄_s, bond shear stiffness per area (Pa/m).
    pub ks: f64,
    /// σ̄_c (Pa), infinite when unset.
    pub tensile_strength: f64,
    /// c̄ (Pa), infinite when unset.
    pub cohesion: f64,
    /// tan φ̄.
    pub tan_phi: f64,
    /// β̄.
    pub moment_contribution: f64,
    /// F̄_n, bond normal force (N), > 0 tension.
    pub fn_b: f64,
    /// F̄_s, bond shear force on end 2 (N).
    pub fs_b: Vec3,
    /// M̄_t, bond twisting moment (N·m).
    pub mt_b: f64,
    /// M̄_b, bond bending moment on end 2 (N·m).
    pub mb_b: Vec3,
}

impl LinearPbondState {
    /// A = πR̄².
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.radius * self.radius
    }
    /// I = πR̄⁴/4.
    pub fn inertia(&self) -> f64 {
        0.25 * std::f64::consts::PI * self.radius.powi(4)
    }
    /// J = πR̄⁴/2.
    pub fn polar(&self) -> f64 {
        0.5 * std::f64::consts::PI * self.radius.powi(4)
    }
    /// The strength check of an intact bond after its increments (A, I, J as [`Self::area`],
    /// [`Self::inertia`], [`Self::polar`]): where σ̄ > σ̄_c (tension) or τ̄ > c̄ − σ̄_n tan φ̄
    /// (shear) the bond breaks, its forces and moments are cleared, and `true` is returned.
    /// Without a finite strength nothing breaks. (Shared by the scalar law and the four-lane
    /// kernel, so both break the same bonds.)
    #[inline(always)]
    pub(crate) fn breaks(&mut self, a: f64, i: f64, j: f64) -> bool {
        if !(self.tensile_strength.is_finite() || self.cohesion.is_finite()) {
            return false;
        }
        let r = self.radius;
        let sigma = self.fn_b / a + self.moment_contribution * self.mb_b.norm() * r / i;
        let tau = self.fs_b.norm() / a + self.moment_contribution * self.mt_b.abs() * r / j;
        let tau_c = self.cohesion - self.fn_b / a * self.tan_phi;
        if sigma > self.tensile_strength {
            self.bond = BondState::BrokenTension;
        } else if tau > tau_c {
            self.bond = BondState::BrokenShear;
        }
        if self.bond == BondState::Bonded {
            return false;
        }
        self.fn_b = 0.0;
        self.fs_b = Vec3::zeros();
        self.mt_b = 0.0;
        self.mb_b = Vec3::zeros();
        true
    }
    /// Installs an intact, stress-free bond.
    pub fn bond(&mut self) {
        self.bond = BondState::Bonded;
        self.fn_b = 0.0;
        self.fs_b = Vec3::zeros();
        self.mt_b = 0.0;
        self.mb_b = Vec3::zeros();
    }
    /// Bond strain energy ½(F̄_n²/(A k̄_n) + |F̄_s|²/(A k̄_s) + M̄_t²/(J k̄_s) + |M̄_b|²/(I k̄_n)).
    pub fn bond_energy(&self) -> f64 {
        if self.bond != BondState::Bonded {
            return 0.0;
        }
        let (a, i, j) = (self.area(), self.inertia(), self.polar());
        let q = |f2: f64, k: f64| if k > 0.0 { 0.5 * f2 / k } else { 0.0 };
        q(self.fn_b * self.fn_b, a * self.kn)
            + q(self.fs_b.norm_squared(), a * self.ks)
            + q(self.mt_b * self.mt_b, j * self.ks)
            + q(self.mb_b.norm_squared(), i * self.kn)
    }
}

/// The linear parallel-bond model.
#[derive(Debug, Clone, Copy, Default)]
pub struct LinearPbond;

impl ContactLaw for LinearPbond {
    const NAME: &'static str = "linear_pbond";
    type Props = LinearPbondProps;
    type State = LinearPbondState;
    const COLUMNS: &'static [Column<LinearPbondState>] = super::linear::linear_columns!(
        LinearPbondState; linear.;
        bond,
        radius,
        "pb_kn" => kn,
        "pb_ks" => ks,
        tensile_strength,
        cohesion,
        tan_phi,
        moment_contribution,
        fn_b,
        "fs_b_x" => fs_b.x,
        "fs_b_y" => fs_b.y,
        "fs_b_z" => fs_b.z,
        mt_b,
        "mb_b_x" => mb_b.x,
        "mb_b_y" => mb_b.y,
        "mb_b_z" => mb_b.z,
    );

    fn validate(p: &LinearPbondProps, at: &str) -> Result<()> {
        check_non_negative(&format!("{at}.effective_modulus"), p.effective_modulus)?;
        check_positive(&format!("{at}.stiffness_ratio"), p.stiffness_ratio)?;
        check_non_negative(&format!("{at}.friction"), p.friction)?;
        check_non_negative(
            &format!("{at}.pb_effective_modulus"),
            p.pb_effective_modulus,
        )?;
        check_positive(&format!("{at}.pb_stiffness_ratio"), p.pb_stiffness_ratio)?;
        check_positive(
            &format!("{at}.pb_radius_multiplier"),
            p.pb_radius_multiplier,
        )?;
        if let Some(s) = p.pb_tensile_strength {
            check_non_negative(&format!("{at}.pb_tensile_strength"), s)?;
        }
        if let Some(c) = p.pb_cohesion {
            check_non_negative(&format!("{at}.pb_cohesion"), c)?;
        }
        if !(p.pb_friction_angle.is_finite() && (0.0..90.0).contains(&p.pb_friction_angle)) {
            return Err(Error::invalid(
                format!("{at}.pb_friction_angle"),
                p.pb_friction_angle,
                "must be in [0, 90) degrees",
            ));
        }
        check_range(
            &format!("{at}.pb_moment_contribution"),
            p.pb_moment_contribution,
            0.0,
            1.0,
        )?;
        Ok(())
    }

    fn new_state(p: &LinearPbondProps, pair: &PairInfo) -> LinearPbondState {
        let lin = super::LinearProps {
            effective_modulus: p.effective_modulus,
            stiffness_ratio: p.stiffness_ratio,
            friction: p.friction,
            normal_damping: 0.0,
            shear_damping: 0.0,
        };
        let kn = p.pb_effective_modulus / pair.length();
        LinearPbondState {
            linear: Linear::state_of(&lin, pair),
            bond: BondState::None,
            radius: p.pb_radius_multiplier * pair.r_min(),
            kn,
            ks: kn / p.pb_stiffness_ratio,
            tensile_strength: p.pb_tensile_strength.unwrap_or(f64::INFINITY),
            cohesion: p.pb_cohesion.unwrap_or(f64::INFINITY),
            tan_phi: p.pb_friction_angle.to_radians().tan(),
            moment_contribution: p.pb_moment_contribution,
            fn_b: 0.0,
            fs_b: Vec3::zeros(),
            mt_b: 0.0,
            mb_b: Vec3::zeros(),
        }
    }

    #[inline(always)]
    fn force<const ENERGY: bool>(s: &mut LinearPbondState, k: &Kinematics) -> LawOut {
        let mut out = Linear::update::<ENERGY>(&mut s.linear, k);
        if s.bond != BondState::Bonded {
            return out;
        }
        let n = k.n;
        let vn = k.vel.dot(&n);
        let vs = k.vel - n * vn;
        let wt = k.spin.dot(&n);
        let wb = k.spin - n * wt;
        let (a, i, j) = (s.area(), s.inertia(), s.polar());
        s.fn_b += s.kn * a * vn * k.dt;
        s.fs_b = rotate_into_plane(&s.fs_b, &n) - vs * (s.ks * a * k.dt);
        s.mt_b -= s.ks * j * wt * k.dt;
        s.mb_b = rotate_into_plane(&s.mb_b, &n) - wb * (s.kn * i * k.dt);
        if s.breaks(a, i, j) {
            return out;
        }
        out.force += -n * s.fn_b + s.fs_b;
        out.moment = n * s.mt_b + s.mb_b;
        out
    }

    #[inline(always)]
    fn open_update(s: &mut LinearPbondState, gap: f64) -> bool {
        s.bond != BondState::Bonded && Linear::open_linear(&mut s.linear, gap)
    }

    fn persistent(s: &LinearPbondState) -> bool {
        s.bond == BondState::Bonded
    }

    fn bonded(s: &LinearPbondState) -> bool {
        s.bond == BondState::Bonded
    }

    fn active(s: &LinearPbondState) -> bool {
        s.bond == BondState::Bonded || s.linear.gap < 0.0
    }

    fn stiffness(s: &LinearPbondState) -> Stiffness {
        let mut k = Linear::stiffness_of(&s.linear);
        if s.bond == BondState::Bonded {
            let a = s.area();
            k.kn += s.kn * a;
            k.ks += s.ks * a;
            k.kt += s.ks * s.polar();
            k.kb += s.kn * s.inertia();
        }
        k
    }

    fn strain_energy(s: &LinearPbondState) -> f64 {
        Linear::energy_of(&s.linear) + s.bond_energy()
    }

    fn set_property(s: &mut LinearPbondState, name: &str, value: f64) -> Result<()> {
        if Linear::set_linear_property(&mut s.linear, name, value)? {
            return Ok(());
        }
        match name {
            "pb_radius" => {
                check_positive(name, value)?;
                s.radius = value;
            }
            "pb_kn" => {
                check_non_negative(name, value)?;
                s.kn = value;
            }
            "pb_ks" => {
                check_non_negative(name, value)?;
                s.ks = value;
            }
            "pb_tensile_strength" => {
                check_non_negative(name, value)?;
                s.tensile_strength = value;
            }
            "pb_cohesion" => {
                check_non_negative(name, value)?;
                s.cohesion = value;
            }
            _ => {
                return Err(Error::NotFound {
                    kind: "linear_pbond property",
                    name: name.into(),
                    hint: " (modifiable: friction, normal_damping, shear_damping, kn, ks, pb_radius, pb_kn, pb_ks, pb_tensile_strength, pb_cohesion)".into(),
                });
            }
        }
        Ok(())
    }

    fn property(s: &LinearPbondState, name: &str) -> Option<f64> {
        if let Some(v) = Linear::linear_property(&s.linear, name) {
            return Some(v);
        }
        Some(match name {
            "pb_state" => s.bond as u8 as f64,
            "pb_radius" => s.radius,
            "pb_kn" => s.kn,
            "pb_ks" => s.ks,
            "pb_normal_force" => s.fn_b,
            "pb_shear_force" => s.fs_b.norm(),
            "pb_twist_moment" => s.mt_b,
            "pb_bend_moment" => s.mb_b.norm(),
            "pb_strain_energy" => s.bond_energy(),
            _ => return column_value::<LinearPbond>(s, name),
        })
    }
}

// The kernels (`ContactKernel`) are in `pbond_kernel.rs`.

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact_model::{Hill, HillState, Moisture};

    /// The checkpoint column names are the file format: pinned here, so that a change to a
    /// state's column list that renames or reorders a column fails loudly.
    #[test]
    fn checkpoint_columns_are_the_formats() {
        fn names<S>(c: &[Column<S>]) -> String {
            c.iter().map(|c| c.name).collect::<Vec<_>>().join(" ")
        }
        let linear = "kn ks friction normal_damping shear_damping m_c fn_l fs_l_x fs_l_y fs_l_z \
                      fn_d fs_d_x fs_d_y fs_d_z gap";
        assert_eq!(names(Linear::COLUMNS), linear);
        assert_eq!(
            names(LinearPbond::COLUMNS),
            format!(
                "{linear} bond radius pb_kn pb_ks tensile_strength cohesion tan_phi \
                 moment_contribution fn_b fs_b_x fs_b_y fs_b_z mt_b mb_b_x mb_b_y mb_b_z"
            )
        );
        assert_eq!(
            names(Hill::COLUMNS),
            "kn_coef ks_coef eta_n eta_s friction damping_constant suction m_e r_o moisture \
             overlap fs_h_x fs_h_y fs_h_z"
        );
    }

    /// Packs, unpacks and packs again a state whose every column holds a distinct value (codes
    /// for the enums): the same bits, and every field was written by some column.
    fn round_trip<L: ContactLaw>(s: L::State) {
        let mut a = Vec::new();
        L::pack(&s, &mut a);
        assert_eq!(a.len(), L::COLUMNS.len());
        let back = L::unpack(&a);
        let mut b = Vec::new();
        L::pack(&back, &mut b);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "{}", L::NAME);
        assert_eq!(format!("{s:?}"), format!("{back:?}"), "{}", L::NAME);
    }

    #[test]
    fn states_round_trip_through_their_columns() {
        let fill = |cols: usize| (0..cols).map(|k| 0.1 + k as f64 * 1.37).collect::<Vec<_>>();
        let mut v = fill(LinearPbond::COLUMNS.len());
        v[15] = 2.0; // bond: broken in tension
        round_trip::<LinearPbond>(LinearPbond::unpack(&v));
        round_trip::<Linear>(Linear::unpack(&fill(Linear::COLUMNS.len())));
        let mut h = fill(Hill::COLUMNS.len());
        h[9] = 2.0; // wet
        let hs: HillState = Hill::unpack(&h);
        assert_eq!(hs.moisture, Moisture::Wet);
        assert_eq!(hs.fs_h.z, h[13]);
        round_trip::<Hill>(hs);
    }
}
