//! Walls that confine a rod: tubes (with an optional stenosis or
//! junction) and rectangular channels, built on parry3d shapes in double
//! precision (`parry3d-f64`: contact normals stay exact for overlaps far
//! below f32's 1e-7 of the scene size), and the two
//! treatments of paper §2.2.4: a penalty force pushing nodes back inside,
//! or projection onto the effective wall (`r_t − r_filament`) with the
//! normal velocity removed.
//!
//! What is modelled: point contact of the rod's nodes with a rigid,
//! frictionless wall, with the rod's radius as clearance. What is not:
//! contact of edges between nodes (an edge's midpoint may graze the wall by
//! its sagitta), friction, adhesion.

pub mod channel;
pub mod penalty;
pub mod projection;
pub mod tube;

pub use channel::BoxUnionWall;
pub use penalty::WallPenalty;
pub use projection::{RootFillet, WallProjector};
pub use tube::{TubeProfile, TubeWall};

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Nearest wall point to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallQuery {
    /// Signed distance to the wall: positive inside the fluid.
    pub distance: f64,
    /// Nearest point on the wall.
    pub point: DVec3,
    /// Unit normal of the wall at `point`, pointing into the fluid.
    pub normal: DVec3,
}

/// What a wall looks like, for drawing.
#[derive(Clone, Debug, PartialEq)]
pub enum WallOutline {
    /// An axisymmetric tube along +z: `(z, radius)` profile points.
    Tube(Vec<(f64, f64)>),
    /// A union of axis-aligned boxes `(min, max)`.
    Boxes(Vec<(DVec3, DVec3)>),
}

/// A rigid wall geometry.
pub trait WallGeometry: Send + Sync {
    /// Nearest wall point, signed distance and inward normal.
    fn query(&self, p: DVec3) -> WallQuery;
    /// Cheap conservative test: true when `p` is certainly inside the fluid
    /// and farther than `margin` from every wall (no full query needed).
    fn surely_clear(&self, p: DVec3, margin: f64) -> bool;
    /// Shape, for drawing.
    fn outline(&self) -> WallOutline;
    /// Short description.
    fn name(&self) -> &str;
}

/// How walls act on the rod (`[walls] treatment`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Treatment {
    /// A spring force `k · penetration` along the inward normal.
    Penalty,
    /// Nodes put back on the effective wall inside the inextensibility
    /// projection; their normal velocity is removed.
    #[default]
    Projection,
}

/// Converts to parry's vector type (f64; parry's glam is another version).
#[inline]
pub(crate) fn to_parry(p: DVec3) -> parry3d_f64::math::Vector {
    parry3d_f64::math::Vector::new(p.x, p.y, p.z)
}

/// Converts from parry's vector type.
#[inline]
pub(crate) fn from_parry(p: parry3d_f64::math::Vector) -> DVec3 {
    DVec3::new(p.x, p.y, p.z)
}
