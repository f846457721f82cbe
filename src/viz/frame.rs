//! What the simulation thread sends to the logger: plain data, no Rerun
//! types, so that models never depend on the viewer and a frame can be
//! built, tested or dropped without touching a recording.

use crate::field::Field2;

/// An RGBA colour.
pub type Rgba = [u8; 4];

/// A colour map for scalar images.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Colormap {
    /// Perceptually uniform, for non-negative quantities.
    Viridis,
    /// Diverging-friendly map used for signed fields with a symmetric range.
    Turbo,
}

/// How a box is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fill {
    /// Edges only.
    Wireframe,
    /// Translucent faces with edges.
    Translucent,
}

/// One piece of logged data at an entity path.
#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    /// Polylines; `colors` holds one colour per strip (or is empty).
    LineStrips {
        /// Entity path.
        path: String,
        /// Strips of points.
        strips: Vec<Vec<[f32; 3]>>,
        /// Line radius.
        radius: f32,
        /// One colour per strip, or empty for the default.
        colors: Vec<Rgba>,
    },
    /// Points with one radius and per-point colours (or none).
    Points {
        /// Entity path.
        path: String,
        /// Positions.
        points: Vec<[f32; 3]>,
        /// Radius of every point.
        radius: f32,
        /// Per-point colours, or empty.
        colors: Vec<Rgba>,
    },
    /// Arrows from origins.
    Arrows {
        /// Entity path.
        path: String,
        /// Arrow origins.
        origins: Vec<[f32; 3]>,
        /// Arrow vectors.
        vectors: Vec<[f32; 3]>,
        /// Colour of all arrows.
        color: Rgba,
    },
    /// A scalar time series sample.
    Scalar {
        /// Entity path (by convention `metrics/<name>`).
        path: String,
        /// Value.
        value: f64,
    },
    /// A colour-mapped scalar image with an explicit value range.
    Image {
        /// Entity path.
        path: String,
        /// The field (row j is image row j).
        field: Field2,
        /// Value range mapped to the colour map ends.
        range: [f64; 2],
        /// Colour map.
        colormap: Colormap,
    },
    /// A triangle mesh.
    Mesh {
        /// Entity path.
        path: String,
        /// Vertex positions, or empty to keep those logged before.
        positions: Vec<[f32; 3]>,
        /// Triangles, or empty to keep those logged before (a static item
        /// holds a fixed grid's triangles once; frames update the vertices).
        triangles: Vec<[u32; 3]>,
        /// Per-vertex colours, or empty.
        colors: Vec<Rgba>,
    },
    /// Axis-aligned boxes.
    Boxes {
        /// Entity path.
        path: String,
        /// Box centres.
        centers: Vec<[f32; 3]>,
        /// Half sizes.
        half_sizes: Vec<[f32; 3]>,
        /// Colour.
        color: Rgba,
        /// Drawing style.
        fill: Fill,
    },
    /// A text message.
    Text {
        /// Entity path.
        path: String,
        /// Message.
        text: String,
        /// True for a warning.
        warning: bool,
    },
    /// Removes whatever is at the path (e.g. no contacts this frame).
    Clear {
        /// Entity path.
        path: String,
    },
}

impl Item {
    /// The entity path.
    pub fn path(&self) -> &str {
        match self {
            Item::LineStrips { path, .. }
            | Item::Points { path, .. }
            | Item::Arrows { path, .. }
            | Item::Scalar { path, .. }
            | Item::Image { path, .. }
            | Item::Mesh { path, .. }
            | Item::Boxes { path, .. }
            | Item::Text { path, .. }
            | Item::Clear { path } => path,
        }
    }

    /// A scalar at `metrics/<name>`.
    pub fn metric(name: &str, value: f64) -> Item {
        Item::Scalar { path: format!("metrics/{name}"), value }
    }
}

/// Everything logged at one time point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// Step number (`step` timeline).
    pub step: u64,
    /// Simulated time (`sim_time` timeline).
    pub time: f64,
    /// What is drawn (geometry, images, text); empty when only the
    /// metrics are wanted (a CSV file, a sweep).
    pub items: Vec<Item>,
    /// The scalar metrics, logged at `metrics/<name>`.
    pub metrics: Vec<(&'static str, f64)>,
}

/// f64 vector to the f32 array the viewer takes.
#[inline]
pub fn f32x3(v: glam::DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// A colour for `t ∈ [0, 1]` on a blue–white–red scale (for per-edge
/// quantities drawn on the centreline).
pub fn heat(t: f64) -> Rgba {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    // Piecewise-linear blue (0) → cyan → yellow → red (1).
    let stops: [(f64, [f64; 3]); 4] = [
        (0.0, [40.0, 90.0, 220.0]),
        (0.35, [60.0, 200.0, 220.0]),
        (0.7, [250.0, 210.0, 60.0]),
        (1.0, [220.0, 40.0, 40.0]),
    ];
    for w in stops.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let s = (t - t0) / (t1 - t0);
            return [
                (c0[0] + s * (c1[0] - c0[0])) as u8,
                (c0[1] + s * (c1[1] - c0[1])) as u8,
                (c0[2] + s * (c1[2] - c0[2])) as u8,
                255,
            ];
        }
    }
    [220, 40, 40, 255]
}
