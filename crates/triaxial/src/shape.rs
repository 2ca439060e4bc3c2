//! The grains' shape: spheres (the report's grains), clumps of one template, or clumps of a
//! template per gradation bin (issue 11).
//!
//! A clumped material draws its grain sizes from the gradation as a spherical one does; each
//! grain is its template (the one template, or its bin's: the first bin, in the gradation's
//! order, whose [D_l, D_u] holds the diameter) scaled to its diameter **by volume-equivalent
//! diameter** (the union of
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
    /// Clumps with a template per gradation bin, in the bins' order (as many templates as
    /// bins), each scaled to its grains' volume-equivalent diameters.
    ClumpsByBin {
        /// Per bin, the pebbles `[x, y, z, r]` of its template.
        templates: Vec<Vec<[f64; 4]>>,
    },
}

/// The templates of a clumped material: which one each grain diameter takes.
#[derive(Debug, Clone)]
pub struct GrainTemplates {
    /// (D_l, D_u, template) per bin; one entry spanning every size for a single template.
    by_size: Vec<(f64, f64, GrainTemplate)>,
}

impl GrainTemplates {
    /// The template of a grain of diameter `d` (m): the first whose size range holds it (the
    /// last for a diameter beyond every range, which the gradation does not draw).
    pub fn for_diameter(&self, d: f64) -> &GrainTemplate {
        self.by_size
            .iter()
            .find(|(lo, hi, _)| *lo <= d && d <= *hi)
            .map_or(&self.by_size[self.by_size.len() - 1].2, |e| &e.2)
    }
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
        unit_template(pebbles, "material.shape").map(Some)
    }

    /// The templates of the material for the gradation's `bins` (`None` for spheres).
    ///
    /// # Errors
    /// As [`GrainShape::template`]; for [`GrainShape::ClumpsByBin`], errors name
    /// `material.shape.templates[k].pebbles…`, and a count of templates other than the bins'
    /// names `material.shape.templates`.
    pub fn templates(&self, bins: &[crate::gradation::Bin]) -> Result<Option<GrainTemplates>> {
        match self {
            GrainShape::Sphere => Ok(None),
            GrainShape::Clump { .. } => Ok(self.template()?.map(|t| GrainTemplates {
                by_size: vec![(0.0, f64::INFINITY, t)],
            })),
            GrainShape::ClumpsByBin { templates } => {
                if templates.len() != bins.len() {
                    return Err(Error::invalid(
                        "material.shape.templates",
                        format!("{} templates", templates.len()),
                        format!("must hold one template per gradation bin ({})", bins.len()),
                    ));
                }
                let by_size = templates
                    .iter()
                    .zip(bins)
                    .enumerate()
                    .map(|(k, (p, b))| {
                        let t = unit_template(p, &format!("material.shape.templates[{k}]"))?;
                        Ok((b.d_lower, b.d_upper, t))
                    })
                    .collect::<Result<_>>()?;
                Ok(Some(GrainTemplates { by_size }))
            }
        }
    }
}

/// The unit template (volume-equivalent diameter 1 m) of pebble rows and its bounding radius;
/// errors name `at.pebbles…`.
fn unit_template(pebbles: &[[f64; 4]], at: &str) -> Result<GrainTemplate> {
    let t = template_from_rows(pebbles, Some(1.0), MassMethodName::Auto, None, at).map_err(
        |e| match e {
            dem_core::Error::InvalidParameter {
                field,
                value,
                allowed,
            } => Error::invalid(field, value, allowed),
            e => e.into(),
        },
    )?;
    let c = t.mass_properties().centroid;
    let bound = t
        .pebbles()
        .iter()
        .map(|p| {
            let d = [p.centre[0] - c.x, p.centre[1] - c.y, p.centre[2] - c.z];
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() + p.radius
        })
        .fold(0.0, f64::max);
    Ok(GrainTemplate {
        unit: Arc::new(t),
        bound,
    })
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

    /// A template per bin: each diameter takes its bin's (the first bin holding it), scaled
    /// to it; a count other than the bins' and a bad pebble row name their fields.
    #[test]
    fn a_template_per_bin_goes_with_its_bins_sizes() {
        use crate::gradation::Bin;
        let bins = [
            Bin {
                d_lower: 0.010,
                d_upper: 0.014,
                fraction: 0.5,
            },
            Bin {
                d_lower: 0.014,
                d_upper: 0.020,
                fraction: 0.5,
            },
        ];
        let pair = vec![[-0.5, 0.0, 0.0, 1.0], [0.5, 0.0, 0.0, 1.0]];
        let triple = vec![
            [-0.5, 0.0, 0.0, 1.0],
            [0.0, 0.0, 0.0, 1.0],
            [0.5, 0.0, 0.0, 1.0],
        ];
        let s = GrainShape::ClumpsByBin {
            templates: vec![pair, triple.clone()],
        };
        let t = s.templates(&bins).unwrap().unwrap();
        for (d, n) in [(0.010, 2), (0.012, 2), (0.014, 2), (0.0141, 3), (0.020, 3)] {
            let g = t.for_diameter(d);
            assert_eq!(g.unit.pebbles().len(), n, "d = {d}");
            assert!((g.at(d).unwrap().equivalent_diameter() - d).abs() < 1e-15);
        }
        let one = GrainShape::Clump {
            pebbles: triple.clone(),
        }
        .templates(&bins)
        .unwrap()
        .unwrap();
        assert_eq!(one.for_diameter(0.011).unit.pebbles().len(), 3);
        assert!(GrainShape::Sphere.templates(&bins).unwrap().is_none());
        let e = GrainShape::ClumpsByBin {
            templates: vec![triple.clone()],
        }
        .templates(&bins)
        .unwrap_err();
        assert!(e.to_string().contains("material.shape.templates"), "{e}");
        assert!(
            e.to_string().contains("one template per gradation bin (2)"),
            "{e}"
        );
        let bad = vec![[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, -1.0]];
        let e = GrainShape::ClumpsByBin {
            templates: vec![triple, bad],
        }
        .templates(&bins)
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("material.shape.templates[1].pebbles[1]"),
            "{e}"
        );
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
