//! Scenes: a validated [`SceneSpec`] turned into a
//! runnable [`Model`] — the model's state, the stages
//! its effects call for, the metrics it reports and the layout it is
//! viewed in.

pub mod cells;
pub mod draw;
pub mod flow_field;
pub mod helix;
pub mod plate;
pub mod poro_view;
pub mod rod;

use crate::preset::{ModelKind, SceneSpec};
use crate::sim::Model;

/// A scene could not be built (its inputs were valid but unusable).
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// A file the scene needs (e.g. an imported flow field) is bad.
    #[error("{0}")]
    Input(String),
    /// A start-up computation failed.
    #[error("{0}")]
    Setup(String),
}

/// How much of the scene to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BuildMode {
    /// Everything, ready to run.
    Run,
    /// The stage list only: expensive start-up computations (the corner
    /// flow solve) are replaced by a zero field of the same geometry.
    Plan,
}

/// The value of `name` in a metrics list (NaN when absent).
pub(crate) fn metric(metrics: &[(&'static str, f64)], name: &str) -> f64 {
    metrics.iter().find(|(k, _)| *k == name).map_or(f64::NAN, |(_, v)| *v)
}

/// Builds the model of a scene.
pub fn build(scene: &SceneSpec, mode: BuildMode) -> Result<Box<dyn Model>, BuildError> {
    match scene.preset.model {
        ModelKind::Rod => Ok(Box::new(rod::RodModel::build(scene, mode)?)),
        ModelKind::Cells => Ok(Box::new(cells::CellsModel::build(scene)?)),
        ModelKind::Plate => Ok(Box::new(plate::PlateModel::build(scene)?)),
    }
}

#[cfg(test)]
mod tests;
