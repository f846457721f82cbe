//! What a plate scene with the `poroelastic` effect shows and reports: the
//! liquid fraction, thickness, intake and liquid flux as images, the
//! biofilm/air surface `ξ + h` as a mesh with flux arrows, and the spread
//! radius, heights and water budget as plots and summary keys.

use crate::plate::PlatePipeline;
use crate::plate::poro::PoroStage;
use crate::plate::poro::metrics::{PoroMetrics, core_ring_rms, fields, metrics};
use crate::viz::frame::{Colormap, heat};
use crate::viz::{ImagePanel, Item, Layout, Panel3D};
use serde_json::{Map, Value, json};

/// Images: (field, entity path, panel name).
const IMAGES: [(&str, &str, &str); 4] = [
    ("liquid_fraction", "poro/liquid_fraction", "liquid fraction φ"),
    ("thickness", "poro/thickness", "thickness h (biofilm/air surface)"),
    ("intake", "poro/intake", "intake J from the agar"),
    ("flux", "poro/flux", "|liquid flux|"),
];

/// Colour ranges fixed for the run: `φ` between the as-prepared value and
/// the equilibria, `h` up to the swollen thickness, `J` within its
/// starting extremes.
fn ranges(p: &PoroStage) -> [[f64; 2]; 3] {
    let law = &p.film.law;
    let (wet, dry) = (law.equilibrium_phi(1.0), law.equilibrium_phi(0.0));
    let (lo, hi) = (law.phi0.min(dry), law.phi0.max(wet));
    let pad = 0.05 * (hi - lo).max(1e-3);
    let h_max = p.colony_thickness() * (1.0 - law.phi0) / (1.0 - hi);
    let j0 = law.l_agar * (law.pi0 + law.psi_agar.abs()).max(1e-12);
    [[lo - pad, hi + pad], [0.0, 1.2 * h_max], [-j0, j0]]
}

/// Grid points per vertex of the surface mesh.
fn surface_stride(n: usize) -> usize {
    (n / 128).max(1)
}

/// The surface mesh's triangles (the grid's, logged once), none without the effect.
pub fn static_items(plate: &PlatePipeline) -> Vec<Item> {
    if plate.poro().is_none() {
        return Vec::new();
    }
    let n = plate.params().n;
    vec![Item::Mesh {
        path: "poro/surface".into(),
        positions: Vec::new(),
        triangles: crate::plate::mesh::surface_triangles(n, n, surface_stride(n)),
        colors: Vec::new(),
    }]
}

/// The frame's items (the plate's deflection `xi` gives the surface's base).
pub fn frame(plate: &PlatePipeline) -> Vec<Item> {
    let Some(p) = plate.poro() else { return Vec::new() };
    let mut items = Vec::new();
    let f = fields(p);
    let [r_phi, r_h, r_j] = ranges(p);
    for (name, path, _) in IMAGES {
        let Some((_, field)) = f.iter().find(|(n, _)| *n == name) else { continue };
        let (range, colormap) = match name {
            "liquid_fraction" => (r_phi, Colormap::Viridis),
            "thickness" => (r_h, Colormap::Viridis),
            "intake" => (r_j, Colormap::Turbo),
            _ => ([0.0, field.min_max().1.max(1e-12)], Colormap::Viridis),
        };
        items.push(Item::Image { path: path.into(), field: field.clone(), range, colormap });
    }
    // The biofilm/air surface z = ξ + h, coloured by φ.
    let n = plate.params().n;
    let dx = plate.params().dx;
    let xi = &plate.state().xi;
    let mut top = xi.clone();
    for (k, z) in top.data.iter_mut().enumerate() {
        *z += p.film.height(k);
    }
    let stride = surface_stride(n);
    let (_, zmax) = top.min_max();
    let z_scale = 0.1 * n as f64 * dx / zmax.abs().max(1e-12);
    let mesh = crate::plate::mesh::surface_mesh(&top, stride, z_scale);
    let colors = mesh
        .positions
        .iter()
        .map(|q| {
            let (i, j) = ((q[0] / dx).round() as usize % n, (q[1] / dx).round() as usize % n);
            heat((p.film.phi(j * n + i) - r_phi[0]) / (r_phi[1] - r_phi[0]))
        })
        .collect();
    // The triangles are static items ([`static_items`]): a frame updates the vertices.
    items.push(Item::Mesh {
        path: "poro/surface".into(),
        positions: mesh.positions.iter().map(|q| [q[0] as f32, q[1] as f32, q[2] as f32]).collect(),
        triangles: Vec::new(),
        colors,
    });
    // Liquid flux arrows on a coarse lattice, just above the surface.
    let (qx, qy) = p.film.liquid_flux();
    let step = (n / 24).max(1);
    let qmax = qx.data.iter().zip(&qy.data).map(|(a, b)| a.hypot(*b)).fold(0.0, f64::max).max(1e-300);
    let len = 1.5 * step as f64 * dx / qmax;
    let (mut origins, mut vectors) = (Vec::new(), Vec::new());
    for j in (0..n).step_by(step) {
        for i in (0..n).step_by(step) {
            let z = z_scale * top.get(i, j) + 0.5;
            origins.push([(i as f64 * dx) as f32, (j as f64 * dx) as f32, z as f32]);
            vectors.push([(len * qx.get(i, j)) as f32, (len * qy.get(i, j)) as f32, 0.0]);
        }
    }
    items.push(Item::Arrows { path: "poro/flux_arrows".into(), origins, vectors, color: [255, 255, 255, 255] });
    items
}

/// The scalar metrics (plotted and in the CSV), none without the effect.
pub fn plot_metrics(plate: &PlatePipeline) -> Vec<(&'static str, f64)> {
    plate.poro().map_or(Vec::new(), |p| scalars(&metrics(p)))
}

fn scalars(m: &PoroMetrics) -> Vec<(&'static str, f64)> {
    vec![
        ("spread_radius", m.spread_radius),
        ("height_center", m.height_center),
        ("height_max", m.height_max),
        ("mean_liquid_fraction", m.mean_phi),
        ("max_liquid_fraction", m.max_phi),
        ("liquid_volume", m.liquid_volume),
        ("solid_volume", m.solid_volume),
        ("intake_volume", m.intake_volume),
        ("intake_rate", m.intake_rate),
    ]
}

/// Panels and plots of the effect, added to the film's layout.
pub fn extend_layout(plate: &PlatePipeline, layout: &mut Layout) {
    if plate.poro().is_none() {
        return;
    }
    layout.views3d.push(Panel3D {
        name: "biofilm/air surface ξ + h".into(),
        contents: vec!["poro/surface".into(), "poro/flux_arrows".into()],
    });
    layout.plots.extend([
        Layout::plot("spread radius", &["spread_radius"]),
        Layout::plot("thickness", &["height_center", "height_max"]),
        Layout::plot("liquid fraction", &["mean_liquid_fraction", "max_liquid_fraction"]),
        Layout::plot("water budget", &["liquid_volume", "intake_volume"]),
    ]);
    layout
        .images
        .extend(IMAGES.iter().map(|(_, path, name)| ImagePanel { name: (*name).into(), path: (*path).into() }));
}

/// Summary keys `poro_<metric>` and the derived time scales.
pub fn summary(plate: &PlatePipeline, m: &mut Map<String, Value>) {
    let Some(p) = plate.poro() else { return };
    for (k, v) in scalars(&metrics(p)) {
        m.insert(format!("poro_{k}"), json!(v));
    }
    m.insert("poro_explicit_number".into(), json!(p.film.explicit_number));
    m.insert("poro_grown_volume".into(), json!(p.film.grown_volume));
    if let Some((core, ring)) = core_ring_rms(p, &plate.state().xi) {
        m.insert("poro_core_rms_height".into(), json!(core));
        m.insert("poro_ring_rms_height".into(), json!(ring));
    }
    let n = plate.params().n;
    m.insert("poro_center_liquid_fraction".into(), json!(p.film.phi((n / 2) * n + n / 2)));
    let g = p.params.groups(plate.params(), plate.params().dt);
    m.insert("poro_groups".into(), json!(g));
}
