//! Turns a scene's [`Layout`] into a Rerun blueprint: 3D views on the
//! left, time series and images stacked on the right (many images in a
//! grid below the plots), side panels collapsed so that the data fills the
//! window.

use super::layout::Layout;
use rerun::blueprint::components::{PanelState, PlayState};
use rerun::blueprint::{
    Blueprint, BlueprintPanel, ContainerLike, Grid, Horizontal, SelectionPanel, Spatial2DView, Spatial3DView,
    TimePanel, TimeSeriesView, Vertical,
};

/// From this many images on, the right column shows them in a grid of
/// [`GRID_COLUMNS`] columns instead of one stacked row each (the plate's
/// height, residual strain, three strains, three stresses and cells).
const GRID_FROM: usize = 5;

/// Columns of the image grid.
const GRID_COLUMNS: usize = 3;

/// The blueprint for `layout`. `follow` makes the time panel follow the
/// newest data (live runs and screenshots of the final state).
pub fn blueprint(layout: &Layout, follow: bool) -> Blueprint {
    let mut left: Vec<ContainerLike> = layout
        .views3d
        .iter()
        .map(|v| Spatial3DView::new(v.name.clone()).with_origin("/").with_contents(v.contents.clone()).into())
        .collect();
    let mut right: Vec<ContainerLike> = layout
        .plots
        .iter()
        .map(|p| TimeSeriesView::new(p.name.clone()).with_origin("/").with_contents(p.contents.clone()).into())
        .collect();
    let images: Vec<ContainerLike> =
        layout.images.iter().map(|i| Spatial2DView::new(i.name.clone()).with_origin(i.path.clone()).into()).collect();
    let root: ContainerLike = if left.is_empty() {
        // Plate and cell scenes: images on the left, plots on the right.
        left = images;
        Horizontal::new([Vertical::new(left).into(), Vertical::new(right).into()]).into()
    } else if images.len() >= GRID_FROM {
        // Each plot keeps one share; the grid gets one per image row, so its
        // images are about as tall as a plot.
        let mut shares = vec![1.0f32; right.len()];
        shares.push(images.len().div_ceil(GRID_COLUMNS) as f32 * 1.6);
        right.push(Grid::new(images).with_grid_columns(GRID_COLUMNS as u32).into());
        Horizontal::new([Vertical::new(left).into(), Vertical::new(right).with_row_shares(shares).into()])
            .with_column_shares([0.55, 0.45])
            .into()
    } else {
        right.extend(images);
        Horizontal::new([Vertical::new(left).into(), Vertical::new(right).into()]).with_column_shares([0.6, 0.4]).into()
    };
    Blueprint::new(root)
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_state(PanelState::Collapsed).with_play_state(if follow {
            PlayState::Following
        } else {
            PlayState::Playing
        }))
}
