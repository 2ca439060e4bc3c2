//! A trivial contact model, compiled for the tests only: a normal spring of fixed stiffness, no
//! shear, no tension. It exists to show (and test) that adding a model is this one file, its `mod`
//! line and one line in [`crate::contact_model_list!`]; `model::tests` runs it through detection,
//! the force pass, the time-step estimate, contact tables and a checkpoint.

use super::{Column, ContactLaw, Kinematics, LawOut, PairInfo, Stiffness, columns};
use crate::error::{Error, Result, check_positive};
use serde::{Deserialize, Serialize};

/// Properties of the test spring.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringProps {
    /// Normal stiffness (N/m), > 0.
    pub stiffness: f64,
}

/// Per-contact state of the test spring.
#[derive(Debug, Clone, Copy, Default)]
pub struct SpringState {
    /// Normal stiffness (N/m).
    pub kn: f64,
    /// Contact gap of the last update (m).
    pub gap: f64,
}

/// The test spring: F = −k g n̂ on end 2 while the gap g is negative.
#[derive(Debug, Clone, Copy, Default)]
pub struct Spring;

impl ContactLaw for Spring {
    const NAME: &'static str = "spring";
    type Props = SpringProps;
    type State = SpringState;
    const COLUMNS: &'static [Column<SpringState>] = columns![SpringState; kn, gap];

    fn validate(p: &SpringProps, at: &str) -> Result<()> {
        check_positive(&format!("{at}.stiffness"), p.stiffness)
    }
    fn new_state(p: &SpringProps, _pair: &PairInfo) -> SpringState {
        SpringState {
            kn: p.stiffness,
            gap: f64::INFINITY,
        }
    }
    fn force<const ENERGY: bool>(s: &mut SpringState, k: &Kinematics) -> LawOut {
        s.gap = k.gap;
        LawOut {
            force: -k.n * (s.kn * k.gap.min(0.0)),
            ..LawOut::default()
        }
    }
    fn persistent(_s: &SpringState) -> bool {
        false
    }
    fn active(s: &SpringState) -> bool {
        s.gap < 0.0
    }
    fn stiffness(s: &SpringState) -> Stiffness {
        Stiffness {
            kn: s.kn,
            ..Stiffness::default()
        }
    }
    fn strain_energy(s: &SpringState) -> f64 {
        let g = s.gap.min(0.0);
        0.5 * s.kn * g * g
    }
    fn set_property(s: &mut SpringState, name: &str, value: f64) -> Result<()> {
        match name {
            "kn" => {
                check_positive(name, value)?;
                s.kn = value;
                Ok(())
            }
            _ => Err(Error::NotFound {
                kind: "spring-model property",
                name: name.into(),
                hint: " (modifiable: kn)".into(),
            }),
        }
    }
}

/// The scalar kernels.
impl crate::contact::ContactKernel for Spring {}
