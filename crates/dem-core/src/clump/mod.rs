//! Clumps: rigid grains made of overlapping spheres ("pebbles"), issue 11.
//!
//! Templates with the mass properties of the pebbles' union, the rigid-body state of one clump
//! and its law of motion, the pebble positions and velocities, and the sum of pebble loads onto
//! the body; in a [`crate::Model`] (see the end) the pebbles are balls moved by their clump.
//!
//! ```
//! use dem_core::clump::{ClumpBody, ClumpTemplate, MassMethod, Pebble};
//! use dem_core::math::Vec3;
//! use nalgebra::UnitQuaternion;
//! // A two-pebble grain of 10 mm volume-equivalent diameter.
//! let t = ClumpTemplate::new(
//!     vec![Pebble::new([-0.6, 0.0, 0.0], 1.0), Pebble::new([0.6, 0.0, 0.0], 1.0)],
//!     MassMethod::Auto,
//! ).unwrap().scaled_to_diameter(10e-3).unwrap();
//! assert!((t.equivalent_diameter() - 10e-3).abs() < 1e-15);
//! let mut c = ClumpBody::new(&t, 2650.0, [0.0; 3], UnitQuaternion::identity()).unwrap();
//! c.set_spin([0.0, 0.0, 50.0]).unwrap();
//! let g = Vec3::new(0.0, 0.0, -9.81);
//! for _ in 0..1000 {
//!     c.step(&Vec3::zeros(), &Vec3::zeros(), &g, 0.0, 1e-5, 1e-5);
//! }
//! assert!((c.velocity().z + 9.81 * 1e-2).abs() < 1e-12);
//! ```
//!
//! # Mass properties of the union
//!
//! The mass, centre and inertia are those of the **union** of the pebbles (an overlap counted
//! once), per unit density, in the template's axes ([`ClumpTemplate`], [`MassProperties`]):
//!
//! - **One pebble, two pebbles: closed form.** Two spheres are both balls minus their lens; the
//!   lens is the two spherical caps cut by the plane of the intersection circle. A cap's volume,
//!   first moment and both second moments are polynomials in its height (`mass.rs`), so the
//!   result is exact to round-off (checked against an independent slice integration to 1e-12).
//!   Disjoint, touching and nested pairs are covered.
//! - **Three or more: closed form plus a cap-overlap quadrature** ([`MassMethod::CapQuadrature`],
//!   the default). Every pebble is cut by its power (Laguerre) cell, whose faces are the radical
//!   planes of the overlapping pairs; the cells partition the union exactly. Each pebble minus its
//!   radical caps is closed form; where two caps of one pebble overlap (a region shared by three
//!   or more pebbles) the closed form subtracts twice, and that correction is integrated by
//!   adaptive ray quadrature: rays from the pebble centre meet the caps in intervals found
//!   exactly, the radial integrals are polynomials, and only the directions are integrated
//!   numerically (cubed sphere, adaptive 4 × 4 Gauss–Legendre patches, deterministic). Without
//!   triple overlaps the correction is exactly zero. Relative tolerance 1e-10 by default.
//! - **The check: [`MassMethod::RayQuadrature`]**, the same ray quadrature over the whole of every
//!   power cell, with no closed form. A patch whose rays and corners see different active bounds
//!   (a kink crosses it) is refined down to a side of 100 √tol; without that test, kinks that cut
//!   a patch between its Gauss points left a bias of 1.6e-8 whatever the tolerance. Measured on
//!   two overlapping equal spheres (r = 1, centres 1.2 apart) against the closed form, largest
//!   relative error of the principal moments (volume): 7.5e-8 (5.0e-8) at tolerance 1e-6,
//!   3.1e-10 (2.0e-10) at 1e-8, 4.7e-11 (3.1e-11) at 1e-9, 2.9e-12 (4.4e-12) at 1e-10
//!   (`clump_template_ray_quadrature_converges_to_closed_form`). The issue's 1e-6 is met from
//!   tolerance 1e-6 on; the cost is about 5e5 rays at 1e-6 and 2e7 at 1e-10.
//! - **Given**: [`ClumpTemplate::with_given_mass`] takes a volume, centroid and inertia tensor (as
//!   PFC allows), validated as symmetric, positive and physically possible.
//!
//! Principal moments are sorted ascending; `principal_axes` rotates the principal frame to the
//! template axes (right-handed; an isotropic tensor gets the identity). Scaling a template to a
//! volume-equivalent diameter ([`ClumpTemplate::scaled_to_diameter`]) scales the numbers exactly:
//! lengths × s, volume × s³, inertia × s⁵.
//!
//! # Law of motion ([`ClumpBody::step`])
//!
//! Velocities, spin and angular momentum live at half steps, positions and orientation at whole
//! steps, as for the balls (`model/cycle.rs`).
//!
//! - **Translation**: the ball law exactly: v(t+Δt/2) = v(t−Δt/2) + h (F + F_d)/m with
//!   F_d = −α |F| sign(v(t−Δt/2)) per component, x += Δt v; fixed components keep their velocity.
//! - **Rotation, the integrated variable is the global angular momentum L** (kick–drift):
//!   1. Kick: L(t+Δt/2) = L(t−Δt/2) + h (M + M_d), M_d = −α |M| sign(ω(t−Δt/2)) per global
//!      component, the ball's law with L in place of I ω.
//!   2. Drift at constant L over Δt: Euler's equations in the principal frame,
//!      I ω̇ + ω × (I ω) = 0, written for the body angular momentum Π = Rᵀ L as Π̇ = Π × I⁻¹Π,
//!      advanced by the **implicit midpoint rule** Π₁ = Π₀ + Δt Π̄ × I⁻¹Π̄, Π̄ = ½(Π₀ + Π₁),
//!      solved by predictor–corrector iteration (predictor: an explicit half step; corrector:
//!      fixed-point iterations until the change is below 2 ε |Π|, typically 4–6 at |ω|Δt = 1e-3).
//!      The orientation advances by the midpoint angular velocity in the body frame,
//!      q ← q ⊗ exp(Δt I⁻¹Π̄), and is then turned by the smallest rotation that carries R Π₁ onto
//!      L (an O(Δt³) correction).
//!   3. The reported spin ω(t+Δt/2) = R(q(t)) I⁻¹Π̄, the midpoint angular velocity in global
//!      axes: the step's rotation divided by Δt to O(Δt²), without the round-off that
//!      log(q(t+Δt) q(t)⁻¹)/Δt carries for a slowly turning clump.
//!
//!   PFC integrates the same Euler equations in the principal frame with the angular velocity at
//!   the mid-interval found by predictor–corrector iteration, and updates the orientation
//!   quaternion; what we add is the choice of L as the variable the torque kicks, and the final
//!   projection. What this buys, torque-free: L is constant to the bit (the kick adds zero);
//!   |Π| and the energy ½ Π·I⁻¹Π are quadratic invariants, which the implicit midpoint rule
//!   conserves exactly, so both are conserved to round-off; the projection keeps R Π = L, so
//!   the next step starts from the same Π. The orientation is second-order accurate (measured
//!   order 2.0 in `clump_body_orientation_is_second_order`), and the body-frame precession rate
//!   has the implicit midpoint's phase error (ΩΔt)²/12. Measured at |ω|Δt = 1e-3 over 10⁵ steps
//!   of an asymmetric three-pebble clump: |ΔL|/|L| = 0 (bitwise), max |ΔE|/E = 5.1e-13, 3.8
//!   corrector iterations per step; precession of a two-pebble clump over 10⁵ steps: 2.0e-8
//!   (body frame) and 4.1e-9 (space frame) relative; orientation error order 2.00 and 2.00 over
//!   two halvings of Δt. With a fixed rotation component the free components follow from
//!   L_free = (I ω)_free at the current orientation and the orientation turns by ω Δt (no
//!   invariant to keep there; its accuracy has not been studied).
//!
//! Pebble positions x_k = x + R p_k and velocities v + ω × (x_k − x) come from the body state;
//! [`sum_loads`] gathers pebble (or contact-point) forces and moments into F and M about the
//! centre of mass, in a fixed order.
//!
//! # In the model
//!
//! [`crate::Model::add_clump`] / [`crate::Model::add_clumps`] take a [`crate::ClumpSpec`]
//! (template, density, origin, orientation, group, velocity, spin); the pebbles become balls
//! flagged with their clump, and the model's room `model/clumps.rs` documents what differs for
//! them: no contact inside a clump, the clump pass of the law of motion (pebble sums in
//! template order, [`ClumpBody::step`], pebbles written back), masses, the time step, editing,
//! deletion. Checkpoints store every field of the bodies (restart bitwise), VTK files carry each
//! pebble's clump id. Tested in `model_tests.rs`: a two-pebble clump resting on a plane
//! (reaction = weight and the lever-rule pebble forces to 1e-9), a free clump in a model (L
//! bitwise, energy to 1e-11, pebbles rigid), a packing of clumps and balls bitwise at 1, 2 and
//! 8 threads and across a restart with no contact inside a clump, the time step, the editing
//! rules.
//!
//! In scenario files: `[[clump_templates]]`, `[[clumps]]` and `[[clump_clouds]]` ([`spec`];
//! the shipped example `scenarios/clumps.toml` settles 41 clumps in a box, tested through the
//! CLI). From Python: `Model.add_clump(s)`, `clump_state`, the clump setters and
//! `pavegrid.clump_template_mass` (templates through [`spec::template_from_rows`]; tested in
//! `py/tests/test_clumps.py`).
//!
//! Templates from a closed surface mesh: [`ClumpTemplate::from_mesh`], greedy filling with
//! inscribed spheres (the method and its accuracy in [`fill`]); in scenario files
//! `[[clump_templates]]` with `mesh = "x.obj"` and the fill options, from Python
//! `pavegrid.clump_template_from_mesh`, both through [`spec::template_from_mesh`] (tested in
//! `spec_tests.rs` and `py/tests/test_clump_mesh.py`). Genesis draws clumped grains
//! (the triaxial crate's `material.shape`, presets `ag-clump`, `ag-clump-ss20`), each its
//! template scaled by volume-equivalent diameter.
//!
//! What remains:
//! - [ ] History items for clumps (a clump's position, velocity, spin by id).
//! - [ ] Density scaling of clumps (refused today).

mod body;
pub mod fill;
mod mass;
mod quadrature;
pub mod spec;
mod template;

pub use body::{ClumpBody, PointLoad, StepReport, sum_loads};
pub use fill::{FillOptions, Filled};
pub use template::{
    ClumpTemplate, DEFAULT_TOLERANCE, MassMethod, MassProperties, MassSource, Pebble,
};

#[cfg(test)]
mod model_tests;
#[cfg(test)]
mod spec_tests;
#[cfg(test)]
mod tests;
