//! Errors of a rod step. Each says what failed and where; the simulation
//! layer adds the step number and simulated time.

use super::geometry::GeometryError;
use super::projection::ProjectionError;
use super::twist::TwistError;

/// A rod step failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RodError {
    /// Frames could not be built (collapsed edge, folded rod).
    #[error(transparent)]
    Geometry(#[from] GeometryError),
    /// The inextensibility projection did not converge.
    #[error(transparent)]
    Projection(#[from] ProjectionError),
    /// The quasistatic twist solve did not converge.
    #[error(transparent)]
    Twist(#[from] TwistError),
    /// A non-finite value appeared.
    #[error("non-finite {quantity} at node {node} after stage `{stage}`")]
    NonFinite {
        /// Which quantity.
        quantity: &'static str,
        /// Node (or edge) index.
        node: usize,
        /// Stage after which it was detected.
        stage: &'static str,
    },
    /// The overdamped step's linear system is not positive definite (a node
    /// without drag: no mobility).
    #[error("overdamped step: {0}; every free node needs a drag (fluid_drag or damping)")]
    Overdamped(#[from] super::banded::NotPositiveDefinite),
    /// Growth exceeded the capacity reserved for nodes.
    #[error("growth: {nodes} nodes exceed the limit of {limit} (rod.max_nodes)")]
    TooManyNodes {
        /// Nodes requested.
        nodes: usize,
        /// Limit.
        limit: usize,
    },
}
