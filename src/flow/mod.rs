//! Unperturbed flow fields U(x) that drive the rod through Cox's slender-body
//! force (seed §2.2.4, eq. `force`) and that the logger draws (seed Fig. 6a).
//!
//! Every field implements [`VelocityField`]: a velocity at a point, the
//! bounding box of the fluid, an inside test and a name. Points outside the
//! fluid return zero velocity (the no-slip wall and the solid beyond it).
//!
//! | field | file | what it is |
//! |---|---|---|
//! | [`Poiseuille`] | `poiseuille.rs` | Hagen–Poiseuille flow in a circular tube along +z (helix scene) |
//! | [`RectangularDuct`] | `duct.rs` | fully developed flow in a straight rectangular duct, Bruus eq. 3.48 series |
//! | [`CornerFlow`] | `corner/` | steady Stokes flow in a rectangular channel with a 90° bend, solved here on a MAC grid and cached |
//! | [`Uniform`] | `uniform.rs` | the same velocity everywhere (streamers in a wide channel, closed-form checks) |
//! | [`GridField`] | `grid_field.rs` | any field given on a regular grid of nodes, trilinearly interpolated (the corner solver's output and imported fields) |
//!
//! [`import`] reads COMSOL / OpenFOAM text exports (`x y z u v w`) into a
//! [`GridField`]. [`sampling`] and [`streamline`] turn a field into what the
//! logger shows: |U| on a plane and a few streamlines.
//!
//! What this module does not model: inertia (all fields are Stokes/creeping
//! flows, Re ≪ 1), time dependence, and the perturbation of the flow by the
//! thread itself (the seed, after Cox 1970, ignores it too).

pub mod corner;
pub mod duct;
pub mod grid_field;
pub mod import;
pub mod poiseuille;
pub mod sampling;
pub mod streamline;
pub mod uniform;

pub use corner::{CornerChannel, CornerFlow, StokesParams};
pub use duct::RectangularDuct;
pub use grid_field::GridField;
pub use poiseuille::Poiseuille;
pub use uniform::Uniform;

use glam::DVec3;

/// A steady velocity field U(x) in the scene's length and velocity units.
///
/// Implementations must be cheap to query (the rod integrator calls
/// [`VelocityField::velocity`] once per node per step from several threads):
/// no allocation and no locks in `velocity`.
pub trait VelocityField: Send + Sync {
    /// Fluid velocity at `p`; exactly zero outside the fluid.
    fn velocity(&self, p: DVec3) -> DVec3;

    /// Axis-aligned bounding box `(min, max)` of the fluid region.
    fn bounds(&self) -> (DVec3, DVec3);

    /// True when `p` lies in the fluid (closed set: points on a wall count as inside).
    fn inside(&self, p: DVec3) -> bool;

    /// Short human-readable name, e.g. `"poiseuille"` or `"corner-stokes"`.
    fn name(&self) -> &str;

    /// |U| sampled on the plane `z = const` with pixel size `dx`
    /// (see [`sampling::speed_on_z_plane`] for the pixel layout).
    fn speed_on_z_plane(&self, z: f64, dx: f64) -> crate::field::Field2 {
        sampling::speed_on_z_plane(self, z, dx)
    }

    /// A streamline through `seed`, at most `max_points` points spaced `step`
    /// in arc length (see [`streamline::trace`]).
    fn streamline(&self, seed: DVec3, step: f64, max_points: usize) -> Vec<DVec3> {
        streamline::trace(self, seed, step, max_points)
    }
}
