//! The grains' shape: spheres (the report's grains) or clumps of one template (issue 11).
//!
//! A clumped material draws its grain sizes from the gradation as a spherical one does; each
//! grain is the template scaled to its diameter **by volume-equivalent diameter** (the union of
//! the pebbles has the volume of the sphere of that diameter), so the solid volume, the cloud
//! porosity and the gradation by mass are the spherical material's. Each grain gets a uniformly
//! random orientation (Shoemake's method, `Rng::rotation`, drawn from the packing's generator) and is placed by
//! its bounding sphere (centre of mass, radius max_k |c_k − x_c| + r_k), wholly inside the
//! vessel and clear of the grid, as spherical grains are.

use std::sync::Arc;

use dem_core::clump::ClumpTemplate;
use dem_core::clump::spec::{MassMethodName, template_from_rows};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The grains' shape.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum GrainShape {
    /// Spheres.
    #[default]
    Sphere,
    /// Clumps: every grain the template of `pebbles` (x, y, z, r in any unit, template axes)
    /// scaled to the grain's volume-equivalent diameter.
    Clump {
        /// The pebbles, `[x, y, z, r]` each (at least one; r > 0).
        pebbles: Vec<[f64; 4]>,
    },
}

impl GrainShape {
    /// True for spheres (the default, left out of written specs).
    pub fn is_sphere(&self) -> bool {
        matches!(self, GrainShape::Sphere)
    }

    /// The clumped AG grain of the `ag-clump` presets: **two equal pebbles whose centres are one
    /// radius apart** (length / width = 1.5; our choice: the pavement-design package offers
    /// "spherical or clumped grains" without a published template, and two pebbles are the
    /// simplest elongated grain that interlocks).
    pub fn ag_pair() -> Self {
        GrainShape::Clump {
            pebbles: vec![[-0.5, 0.0, 0.0, 1.0], [0.5, 0.0, 0.0, 1.0]],
        }
    }

    /// The unit template (volume-equivalent diameter 1 m) of a clumped shape; `None` for
    /// spheres.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `material.shape.pebbles` for an empty list, a
    /// non-finite value or a radius ≤ 0.
    pub fn template(&self) -> Result<Option<GrainTemplate>> {
        let GrainShape::Clump { pebbles } = self else {
            return Ok(None);
        };
        // The scenario files' reading of pebble rows: errors name `material.shape.pebbles…`.
        let t = template_from_rows(
            pebbles,
            Some(1.0),
            MassMethodName::Auto,
            None,
            "material.shape",
        )
        .map_err(|e| match e {
            dem_core::Error::InvalidParameter {
                field,
                value,
                allowed,
            } => Error::invalid(field, value, allowed),
            e => e.into(),
        })?;
        let c = t.mass_properties().centroid;
        let bound = t
            .pebbles()
            .iter()
            .map(|p| {
                let d = [p.centre[0] - c.x, p.centre[1] - c.y, p.centre[2] - c.z];
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() + p.radius
            })
            .fold(0.0, f64::max);
        Ok(Some(GrainTemplate {
            unit: Arc::new(t),
            bound,
        }))
    }
}

/// A clumped shape's unit template and its bounding radius.
#[derive(Debug, Clone)]
pub struct GrainTemplate {
    /// The template at volume-equivalent diameter 1 m.
    pub unit: Arc<ClumpTemplate>,
    /// The bounding radius about the centre of mass at diameter 1 m (≥ 0.5).
    pub bound: f64,
}

impl GrainTemplate {
    /// The template scaled to diameter `d` (m).
    pub fn at(&self, d: f64) -> Result<Arc<ClumpTemplate>> {
        self.unit
            .scaled(d)
            .map(Arc::new)
            .map_err(|e| Error::invalid("material.gradation", d, e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ag_pair_is_a_unit_template_with_its_bounding_radius() {
        let t = GrainShape::ag_pair().template().unwrap().unwrap();
        assert!((t.unit.equivalent_diameter() - 1.0).abs() < 1e-14);
        // Two equal pebbles one radius apart: the bound is 1.5 pebble radii, and the union's
        // volume (two balls minus the lens 5π r³/12) is the unit sphere's.
        let r = t.unit.pebbles()[0].radius;
        assert!((t.bound - 1.5 * r).abs() < 1e-14, "{} vs {r}", t.bound);
        let union = 2.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
            - 5.0 * std::f64::consts::PI * r.powi(3) / 12.0;
        assert!((union - std::f64::consts::PI / 6.0).abs() < 1e-12);
        let at = t.at(0.02).unwrap();
        assert!((at.equivalent_diameter() - 0.02).abs() < 1e-15);
        assert!(GrainShape::Sphere.template().unwrap().is_none());
    }

    #[test]
    fn bad_pebbles_name_the_field() {
        let e = GrainShape::Clump { pebbles: vec![] }
            .template()
            .unwrap_err();
        assert!(e.to_string().contains("material.shape.pebbles"), "{e}");
        let e = GrainShape::Clump {
            pebbles: vec![[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, -1.0]],
        }
        .template()
        .unwrap_err();
        assert!(e.to_string().contains("material.shape.pebbles[1]"), "{e}");
    }
}
