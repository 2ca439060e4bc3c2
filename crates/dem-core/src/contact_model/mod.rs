//! Contact models: the trait every model implements, the contact kinematics handed to it, the one
//! list of the models ([`crate::contact_model_list!`]) and the contact-model assignment table
//! (PFC's CMAT).
//!
//! Each model is a type implementing [`ContactLaw`]; contacts of one model live in their own
//! arrays ([`crate::contact::ContactArray`]), so the force law runs in a monomorphic loop with no
//! virtual call per contact.
//!
//! ## Adding a contact model
//! One file and one line: the file (here, beside `linear.rs`) defines the law type, its
//! properties and its per-contact state, implements [`ContactLaw`] (the state's fields listed once
//! as its `COLUMNS`, from which checkpoints and property reads are served) and the force pass's
//! `ContactKernel` (an empty `impl` takes the scalar kernels), and declares itself with a `mod` line
//! above; the one line goes into [`crate::contact_model_list!`]. Everything that lists the models
//! is generated from that list: the [`ModelProps`] variant (its TOML name is the variant in
//! snake case), the ball-ball and ball-wall arrays of [`crate::contact::Contacts`] and their order,
//! the iteration over them (checkpoints, VTK, measurements, the force pass), the routing of new
//! contacts and the time-step estimate's stiffness rows. `spring.rs` (compiled for the tests
//! only) is such a model, and `model::tests::a_model_added_in_one_line_runs_everywhere` runs it.

pub mod hill;
pub(crate) mod hill_kernel;
#[cfg(target_arch = "x86_64")]
pub(crate) mod lanes;
pub mod linear;
pub mod pbond;
pub(crate) mod pbond_kernel;
#[cfg(test)]
pub(crate) mod spring;
#[cfg(test)]
pub(crate) mod test_bits;

use crate::error::{Error, Result};
use crate::math::{Vec3, dot3};
use serde::{Deserialize, Serialize};

pub use hill::{Hill, HillProps, HillState, Moisture};
pub use linear::{Linear, LinearProps, LinearState};
pub use pbond::{LinearPbond, LinearPbondProps, LinearPbondState};
#[cfg(test)]
pub(crate) use spring::{Spring, SpringProps};

/// The one list of contact models. Each line: `Variant(Law, Props) ball_ball_field ball_wall_field
/// "doc";` (the law and its properties are types of this module, the fields those of
/// [`crate::contact::Contacts`]). The order here is the order of the arrays: every ball-ball array
/// in list order, then every ball-wall array (checkpoints name each array, so reordering the list
/// keeps old files readable, but it changes the order of summation and so the last bits).
///
/// Invoked as `contact_model_list!(generator!(args))`, it calls `generator! { (args) lines }`; the
/// generators are in `contact.rs` (arrays, iteration, new contacts) and below ([`ModelProps`]).
#[macro_export]
#[doc(hidden)]
macro_rules! contact_model_list {
    ($then:ident ! ( $($args:tt)* )) => {
        $crate::$then! { ( $($args)* )
            Linear(Linear, LinearProps) linear_bb linear_bw linear_bm "Linear";
            Hill(Hill, HillProps) hill_bb hill_bw hill_bm "Hill";
            LinearPbond(LinearPbond, LinearPbondProps) pbond_bb pbond_bw pbond_bm "Linear parallel bond";
            #[cfg(test)] Spring(Spring, SpringProps) spring_bb spring_bw spring_bm "Test-only normal spring";
        }
    };
}

/// What a model needs to know about the two ends when a contact is created.
#[derive(Debug, Clone, Copy)]
pub struct PairInfo {
    /// Radius of end 1 (m).
    pub r1: f64,
    /// Radius of end 2 (m); infinite for a wall.
    pub r2: f64,
    /// Mass of end 1 (kg).
    pub m1: f64,
    /// Mass of end 2 (kg); infinite for a wall.
    pub m2: f64,
    /// True when end 2 is a wall.
    pub wall: bool,
}

impl PairInfo {
    /// R_o = min(R1, R2), the smaller radius.
    pub fn r_min(&self) -> f64 {
        self.r1.min(self.r2)
    }
    /// The effective (reduced) mass m_e = (1/m1 + 1/m2)⁻¹ (= m1 against a wall).
    pub fn m_eff(&self) -> f64 {
        if self.wall {
            self.m1
        } else {
            1.0 / (1.0 / self.m1 + 1.0 / self.m2)
        }
    }
    /// The effective radius R_e = (1/R1 + 1/R2)⁻¹ (= R1 against a wall).
    pub fn r_eff(&self) -> f64 {
        if self.wall {
            self.r1
        } else {
            1.0 / (1.0 / self.r1 + 1.0 / self.r2)
        }
    }
    /// The deformability length L = R1 + R2 (= R1 against a wall).
    pub fn length(&self) -> f64 {
        if self.wall {
            self.r1
        } else {
            self.r1 + self.r2
        }
    }
}

/// The kinematic state of a contact in this cycle (hill memo §1.3, Eq. 3-6).
#[derive(Debug, Clone, Copy)]
pub struct Kinematics {
    /// Contact-plane normal n̂_c, unit, from end 1 towards end 2.
    pub n: Vec3,
    /// Contact gap g_c (m), > 0 is open.
    pub gap: f64,
    /// Relative translational velocity at the contact point, δ̇ = ẋ_c⁽²⁾ − ẋ_c⁽¹⁾ (m/s).
    pub vel: Vec3,
    /// Relative rotational velocity θ̇ = ω⁽²⁾ − ω⁽¹⁾ (rad/s).
    pub spin: Vec3,
    /// Time step Δt (s).
    pub dt: f64,
}

/// What a force law returns: the contact force and moment acting on end 2 (end 1 receives the
/// opposite), and this step's dissipated energies when energy tracking is on.
#[derive(Debug, Clone, Copy, Default)]
pub struct LawOut {
    /// Contact force F_c on end 2 (N).
    pub force: Vec3,
    /// Contact moment M_c on end 2 (N·m).
    pub moment: Vec3,
    /// Energy dissipated by friction slip in this step (J).
    pub slip: f64,
    /// Energy dissipated by dashpots in this step (J).
    pub dashpot: f64,
}

/// Translational and rotational stiffnesses of a contact for the time-step estimate.
#[derive(Debug, Clone, Copy, Default)]
pub struct Stiffness {
    /// Normal translational stiffness (N/m).
    pub kn: f64,
    /// Shear translational stiffness (N/m).
    pub ks: f64,
    /// Twisting rotational stiffness (N·m/rad).
    pub kt: f64,
    /// Bending rotational stiffness (N·m/rad).
    pub kb: f64,
}

/// The Coulomb slider the models share: the trial shear force `trial` kept within the shear
/// strength `cap` (≥ 0) — the trial itself while |trial| ≤ cap, else the trial scaled back to the
/// strength. With `ENERGY` and a spring stiffness `ks` > 0 it also returns the energy the slip
/// dissipates, cap (|trial| − cap) / ks (0 when the contact sticks). The hill four-lane kernel
/// (`hill_kernel.rs`) performs the same operations lane by lane.
#[inline(always)]
pub(crate) fn coulomb_slider<const ENERGY: bool>(trial: Vec3, cap: f64, ks: f64) -> (Vec3, f64) {
    let tm2 = dot3(&trial, &trial);
    if tm2 <= cap * cap {
        return (trial, 0.0);
    }
    let tm = tm2.sqrt();
    let slip = if ENERGY && ks > 0.0 {
        cap * (tm - cap) / ks
    } else {
        0.0
    };
    (trial * (cap / tm), slip)
}

/// F(ξ) = √(1+ξ²) − ξ of Eq. 20: the stiffness increase that accounts for dashpots. F(0) is
/// exactly 1 (√1 − 0), returned without the square root: undamped contacts (the grid's bonds, the
/// vessel's linear contacts) have their stiffness rows re-evaluated every cycle.
#[inline]
pub(crate) fn dashpot_factor(xi: f64) -> f64 {
    if xi == 0.0 {
        return 1.0;
    }
    (1.0 + xi * xi).sqrt() - xi
}

/// A contact model (force-displacement law) with its properties and per-contact state.
///
/// The hot path is [`ContactLaw::force`]: it must not allocate, lock or fail.
pub trait ContactLaw: Send + Sync + 'static {
    /// Name in configs, checkpoints and messages (`"linear"`, `"hill"`, `"linear_pbond"`).
    const NAME: &'static str;
    /// Assignment-table properties (serde).
    type Props: Clone + std::fmt::Debug + PartialEq + Send + Sync;
    /// Per-contact parameters and history (`Default`: the blank state [`ContactLaw::unpack`]
    /// fills column by column).
    type State: Copy + Clone + std::fmt::Debug + Default + Send + Sync;
    /// The state's fields, listed once as `f64` columns (checkpoint names, readers, writers):
    /// [`ContactLaw::pack`], [`ContactLaw::unpack`] and the default [`ContactLaw::property`] all
    /// read this list. Made with `columns!`.
    const COLUMNS: &'static [Column<Self::State>];

    /// Validates properties; `at` names the table entry in messages.
    fn validate(props: &Self::Props, at: &str) -> Result<()>;
    /// The state of a new contact.
    fn new_state(props: &Self::Props, pair: &PairInfo) -> Self::State;
    /// Updates the contact force, returning force and moment on end 2.
    fn force<const ENERGY: bool>(s: &mut Self::State, k: &Kinematics) -> LawOut;
    /// The fast path of the force pass: when the contact carries no force at gap `gap` (open, no
    /// bridge, no bond), updates the state for it and returns true; the kernel then writes a zero
    /// output without computing the relative motion. The default never takes the fast path.
    #[inline(always)]
    fn open_update(_s: &mut Self::State, _gap: f64) -> bool {
        false
    }
    /// True when the contact must be kept even if the pair is beyond the detection distance
    /// (a wet liquid bridge, an intact bond).
    fn persistent(s: &Self::State) -> bool;
    /// True when the contact is an intact bond: [`crate::Model::apply_assignments`] keeps it and
    /// contact tables mark it bonded. The default: never.
    fn bonded(_s: &Self::State) -> bool {
        false
    }
    /// True when the contact carries force (the model's activity criterion).
    fn active(s: &Self::State) -> bool;
    /// Stiffnesses for the time-step estimate, from the state of the last force update.
    fn stiffness(s: &Self::State) -> Stiffness;
    /// Elastic strain energy stored in the contact (J).
    fn strain_energy(s: &Self::State) -> f64;
    /// Sets a modifiable property of an existing contact by name.
    fn set_property(s: &mut Self::State, name: &str, value: f64) -> Result<()>;
    /// Reads a property or state variable of a contact by name. The default reads the column of
    /// that name; a model adds its derived quantities and aliases in front.
    fn property(s: &Self::State, name: &str) -> Option<f64> {
        column_value::<Self>(s, name)
    }
    /// A quantity derived from the state and the contact force on end 2 (`force`) with normal
    /// `n` (e.g. the hill model's surface normal force, which it does not store); `None`: ask
    /// [`ContactLaw::property`].
    fn derived(_s: &Self::State, _name: &str, _force: &Vec3, _n: &Vec3) -> Option<f64> {
        None
    }
    /// Packs the state into `COLUMNS.len()` numbers (exactly: restarts are bitwise).
    fn pack(s: &Self::State, out: &mut Vec<f64>) {
        out.extend(Self::COLUMNS.iter().map(|c| (c.get)(s)));
    }
    /// Unpacks a state written by [`ContactLaw::pack`].
    fn unpack(v: &[f64]) -> Self::State {
        let mut s = Self::State::default();
        for (c, &x) in Self::COLUMNS.iter().zip(v) {
            (c.set)(&mut s, x);
        }
        s
    }
}

/// One `f64` column of a packed per-contact state: its name in checkpoints and messages, and how
/// to read it from and write it into a state (exactly, so restarts are bitwise).
pub struct Column<S: 'static> {
    /// Name (checkpoint column, property name).
    pub name: &'static str,
    /// Reads the column.
    pub get: fn(&S) -> f64,
    /// Writes the column.
    pub set: fn(&mut S, f64),
}

/// The column `name` of state `s` of model `L`, if it has one.
pub fn column_value<L: ContactLaw + ?Sized>(s: &L::State, name: &str) -> Option<f64> {
    L::COLUMNS
        .iter()
        .find(|c| c.name == name)
        .map(|c| (c.get)(s))
}

/// A field type a state column can hold: `f64` itself, or an enum stored as its code.
pub(crate) trait ColumnValue: Copy {
    fn to_column(self) -> f64;
    fn from_column(v: f64) -> Self;
}

impl ColumnValue for f64 {
    #[inline(always)]
    fn to_column(self) -> f64 {
        self
    }
    #[inline(always)]
    fn from_column(v: f64) -> Self {
        v
    }
}

/// A state's columns, listed once: `columns![State; "name" => field.path, plain_field, …]` (a
/// plain field is named after itself). Each entry reads and writes its field through
/// `ColumnValue`.
macro_rules! columns {
    (@name $name:literal ; $($f:ident).+) => { $name };
    (@name ; $f:ident) => { stringify!($f) };
    ($S:ty; $( $($name:literal =>)? $($f:ident).+ ),* $(,)?) => {
        &[ $(
            $crate::contact_model::Column::<$S> {
                name: $crate::contact_model::columns!(@name $($name)? ; $($f).+),
                get: |s: &$S| $crate::contact_model::ColumnValue::to_column(s.$($f).+),
                set: |s: &mut $S, v: f64| s.$($f).+ = $crate::contact_model::ColumnValue::from_column(v),
            },
        )* ]
    };
}
pub(crate) use columns;

/// Generates [`ModelProps`] from [`crate::contact_model_list!`].
#[macro_export]
#[doc(hidden)]
macro_rules! __model_props {
    (() $( $(#[$cfg:meta])* $variant:ident($law:ident, $props:ident) $bb:ident $bw:ident $bm:ident $doc:literal; )*) => {
        /// The properties of one assignment-table entry, tagged by model name (`model = "hill"`):
        /// one variant per line of [`crate::contact_model_list!`].
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
        pub enum ModelProps {
            $(
                $(#[$cfg])*
                #[doc = concat!("The ", $doc, " model.")]
                $variant($props),
            )*
        }

        impl ModelProps {
            /// The names of every model, in the list's order.
            #[allow(clippy::vec_init_then_push)] // the lines may carry `#[cfg]`, which `vec![]` cannot
            pub fn names() -> Vec<&'static str> {
                let mut v = Vec::new();
                $( $(#[$cfg])* v.push($law::NAME); )*
                v
            }
            /// The model name.
            pub fn name(&self) -> &'static str {
                match self {
                    $( $(#[$cfg])* ModelProps::$variant(_) => $law::NAME, )*
                }
            }
            /// Validates the properties.
            pub fn validate(&self, at: &str) -> Result<()> {
                match self {
                    $( $(#[$cfg])* ModelProps::$variant(p) => $law::validate(p, at), )*
                }
            }
        }
    };
}
crate::contact_model_list!(__model_props!());

/// One row of the contact-model assignment table: contacts between balls of group `between[0]`
/// and balls (or walls) of group `between[1]` get model `props`. `"*"` matches any group.
///
/// In TOML the model name and its properties sit beside `between`:
/// `{ between = ["grain", "grain"], model = "hill", young_modulus = 29e9, poisson_ratio = 0.15 }`;
/// unknown keys are errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "AssignmentRaw", into = "AssignmentRaw")]
pub struct Assignment {
    /// The two groups.
    pub between: [String; 2],
    /// The model and its properties.
    pub props: ModelProps,
}

#[derive(Serialize, Deserialize)]
struct AssignmentRaw {
    between: [String; 2],
    #[serde(flatten)]
    rest: serde_json::Map<String, serde_json::Value>,
}

impl TryFrom<AssignmentRaw> for Assignment {
    type Error = String;
    fn try_from(r: AssignmentRaw) -> std::result::Result<Self, String> {
        let props: ModelProps = serde_json::from_value(serde_json::Value::Object(r.rest))
            .map_err(|e| format!("contact model between {:?}: {e}", r.between))?;
        Ok(Assignment {
            between: r.between,
            props,
        })
    }
}

impl From<Assignment> for AssignmentRaw {
    fn from(a: Assignment) -> Self {
        let rest = match serde_json::to_value(&a.props) {
            Ok(serde_json::Value::Object(m)) => m,
            _ => serde_json::Map::new(),
        };
        AssignmentRaw {
            between: a.between,
            rest,
        }
    }
}

impl Assignment {
    fn matches_exactly(&self, a: &str, b: &str) -> bool {
        let [ra, rb] = &self.between;
        (ra == a && rb == b) || (ra == b && rb == a)
    }
}

/// The contact-model assignment table: an ordered list of rows; the first exact (a, b) or (b, a)
/// match wins, then rows with a `"*"`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct AssignmentTable {
    /// The rows.
    pub rows: Vec<Assignment>,
}

impl AssignmentTable {
    /// Adds or replaces the row for (a, b).
    pub fn set(&mut self, a: &str, b: &str, props: ModelProps) -> Result<()> {
        props.validate(&format!("contact_models[{a}, {b}]"))?;
        if a.is_empty() || b.is_empty() {
            return Err(Error::invalid(
                "contact_models.a/b",
                "\"\"",
                "group names must be non-empty (or \"*\")",
            ));
        }
        let row = Assignment {
            between: [a.into(), b.into()],
            props,
        };
        if let Some(r) = self.rows.iter_mut().find(|r| r.matches_exactly(a, b)) {
            *r = row;
        } else {
            self.rows.push(row);
        }
        Ok(())
    }

    /// Validates every row.
    pub fn validate(&self) -> Result<()> {
        for (k, r) in self.rows.iter().enumerate() {
            r.props.validate(&format!("contact_models[{k}]"))?;
        }
        Ok(())
    }

    /// The row index for groups (a, b), if any.
    pub fn lookup(&self, a: &str, b: &str) -> Option<usize> {
        if let Some(k) = self.rows.iter().position(|r| r.matches_exactly(a, b)) {
            return Some(k);
        }
        let m = |x: &str, y: &str| x == "*" || x == y;
        self.rows.iter().position(|r| {
            let [ra, rb] = &r.between;
            (m(ra, a) && m(rb, b)) || (m(ra, b) && m(rb, a))
        })
    }
}
