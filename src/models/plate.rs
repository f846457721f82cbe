//! Wrinkled films on agar as a runnable scene (paper §3.1, §3.3, Fig. 9):
//! the Föppl–von Kármán film on a viscoelastic substrate, driven either by
//! a prescribed residual strain (`[residual]`) or, with the `cells` effect,
//! by the automaton's residual strain (`[cells]`, optionally TV-filtered
//! with `denoise`), alternating one automaton step with
//! `coupling.plate_steps` plate steps. With the `poroelastic` effect the
//! film also takes up and moves water (`[poro]`, `docs/poroelastic.md`),
//! which swells and softens it.

use super::cells::CellsModel;
use super::{BuildError, metric};
use crate::field::Field2;
use crate::plate::residual::{ResidualStrain, ResidualStrainSpec};
use crate::plate::{CouplingParams, PlateError, PlatePipeline};
use crate::preset::{Effect, SceneSpec};
use crate::sim::{Model, SimError};
use crate::viz::frame::{Colormap, heat};
use crate::viz::{ImagePanel, Item, Layout, Panel3D};
use serde_json::{Map, Value, json};

/// A runnable plate scene.
pub struct PlateModel {
    /// The film (public for tests and studies).
    pub plate: PlatePipeline,
    /// The automaton driving it, when coupled.
    pub cells: Option<CellsModel>,
    coupling: CouplingParams,
    steps: u64,
    dx: f64,
    /// Symmetric colour range of each [`IN_PLANE`] image, fixed for the run
    /// at the first frame where the field is non-zero (0 = not yet fixed);
    /// with the automaton, widened whenever a frame exceeds it.
    ranges: [f64; 6],
}

/// In-plane fields logged as images: total strain (eq. `strain`,
/// `ε = sym ∇u + ½ ∇ξ⊗∇ξ + ε⁰`) and stress (eq. `stress`), as the step
/// used them. They are by-products of every step; only frames copy them.
const IN_PLANE: [(&str, &str, &str); 6] = [
    ("strain_xx", "plate/strain_xx", "strain ε_xx"),
    ("strain_yy", "plate/strain_yy", "strain ε_yy"),
    ("strain_xy", "plate/strain_xy", "strain ε_xy"),
    ("stress_xx", "plate/stress_xx", "stress σ_xx"),
    ("stress_yy", "plate/stress_yy", "stress σ_yy"),
    ("stress_xy", "plate/stress_xy", "stress σ_xy"),
];

/// Grid points per vertex of the film's surface mesh.
fn surface_stride(n: usize) -> usize {
    (n / 256).max(1)
}

/// A field as an image with the symmetric colour range `[−r, r]`.
fn symmetric_image(path: &str, field: &Field2, r: f64) -> Item {
    Item::Image { path: path.into(), field: field.clone(), range: [-r, r], colormap: Colormap::Turbo }
}

/// `max |f|`, at least `floor`.
fn abs_max(f: &Field2, floor: f64) -> f64 {
    let (lo, hi) = f.min_max();
    lo.abs().max(hi.abs()).max(floor)
}

/// The `q`-quantile of `|f|`, at least `floor`: a colour range that a few
/// tile-scale spikes (at the colony's rim) do not flatten the image under.
/// Allocates one scratch copy: called per logged frame, not per step.
fn abs_quantile(f: &Field2, q: f64, floor: f64) -> f64 {
    let mut v: Vec<f64> = f.data.iter().map(|x| x.abs()).filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return floor;
    }
    let k = ((v.len() - 1) as f64 * q).round() as usize;
    let (_, kth, _) = v.select_nth_unstable_by(k, f64::total_cmp);
    kth.max(floor)
}

fn sim_error(e: PlateError) -> SimError {
    let (place, hint) = match &e {
        PlateError::Poro(_) => ("plate/poro", "try more poro.substeps or a smaller dt (see `biofilm check`)"),
        _ => ("plate", "try a smaller dt or a larger plate.stress_stab (see `biofilm check`)"),
    };
    SimError { message: e.to_string(), place: place.into(), hint: Some(hint.to_string()) }
}

impl PlateModel {
    /// Builds the film, its residual strain and (with `cells`) the automaton.
    pub fn build(scene: &SceneSpec) -> Result<Self, BuildError> {
        let p = &scene.preset;
        let mut params = p.plate.clone().ok_or_else(|| BuildError::Setup("no [plate] table".into()))?;
        params.dt = p.dt;
        let coupling = p.coupling.unwrap_or_default();
        let mut cells = if scene.has(Effect::Cells) { Some(CellsModel::build(scene)?) } else { None };
        if let Some(c) = &mut cells {
            // The TV filter's μ refers to the strain the film sees.
            c.set_strain_scale(coupling.strain_scale).map_err(|e| BuildError::Setup(e.message))?;
        }
        let spec = p.residual.clone().unwrap_or(ResidualStrainSpec::None);
        let plate = PlatePipeline::new(&params, spec, p.seed).map_err(|e| BuildError::Setup(e.to_string()))?;
        let mut m = Self { plate, cells, coupling, steps: 0, dx: params.dx, ranges: [0.0; 6] };
        m.couple().map_err(|e| BuildError::Setup(e.message))?;
        // After the automaton's first footprint: the colony's water starts there.
        if scene.has(Effect::Poroelastic)
            && let Some(po) = &p.poro
        {
            m.plate.enable_poro(po).map_err(|e| BuildError::Setup(e.to_string()))?;
        }
        Ok(m)
    }

    /// Hands the automaton's smoothed ε⁰ and footprint to the film. The
    /// strain is kept only on the footprint (times its mask, which has a
    /// `tanh` edge of width `coupling.footprint_width`): the TV filter runs
    /// over the whole grid and spreads ε⁰ a few tiles past the colony's
    /// edge, where the film is `outside_ratio` times softer, and a
    /// compressed soft film buckles at the grid scale (k_m² = σh/2D grows
    /// as D falls).
    fn couple(&mut self) -> Result<(), SimError> {
        let Some(c) = &self.cells else { return Ok(()) };
        let s = self.coupling.strain_scale;
        let height = c.cells.fields().into_iter().find(|(k, _)| *k == "height").map(|(_, f)| f.clone());
        // The footprint (tiles with material), sharp or with a tanh edge.
        let mask = height.map(|h| {
            let inside: Vec<bool> = h.data.iter().map(|v| *v > 0.0).collect();
            crate::plate::film::smooth_footprint(&inside, h.nx, h.dx, self.coupling.footprint_width)
        });
        let weight = |k: usize| mask.as_ref().map_or(1.0, |m| m.data[k]);
        let scaled = |f: &Field2| Field2 {
            data: f
                .data
                .iter()
                .enumerate()
                .map(|(k, v)| if weight(k) > 0.0 { s * v * weight(k) } else { 0.0 })
                .collect(),
            ..f.clone()
        };
        let [xx, xy, yy] = c.strain();
        let r = ResidualStrain { xx: scaled(xx), yy: scaled(yy), xy: scaled(xy) };
        self.plate.set_residual_strain(r).map_err(sim_error)?;
        if let Some(m) = &mask {
            self.plate.set_mask(m).map_err(sim_error)?;
        }
        // The wrinkle metrics' annuli follow the colony, not the layout's disc.
        self.plate.set_pattern_radius(metric(&c.cells.metrics(), "radius"));
        Ok(())
    }

    fn field(&self, name: &str) -> Option<&Field2> {
        self.plate.fields().into_iter().find(|(k, _)| *k == name).map(|(_, f)| f)
    }

    /// Radius of the film (dx): the automaton's colony, else the pattern radius.
    fn colony_radius_dx(&self) -> f64 {
        match &self.cells {
            Some(c) => metric(&c.cells.metrics(), "radius") / self.dx,
            None => self.plate.pattern_radius() / self.dx,
        }
    }
}

impl Model for PlateModel {
    fn step(&mut self) -> Result<(), SimError> {
        if let Some(c) = &mut self.cells
            && self.steps > 0
            && self.steps.is_multiple_of(self.coupling.plate_steps)
        {
            c.step()?;
            self.couple()?;
        }
        // The real-space fields are written when an observer asks (`frame`,
        // `summary`, `status`), not every step.
        self.plate.step_spectra().map_err(sim_error)?;
        self.steps += 1;
        Ok(())
    }

    fn time(&self) -> f64 {
        self.plate.time()
    }

    /// The film's stages; in the coupled scene the automaton's first,
    /// each prefixed by its model (`cells/…`, `couple`, `plate/…`).
    fn stages(&self) -> Vec<String> {
        let plate = self.plate.stage_names().into_iter();
        let Some(c) = &self.cells else { return plate.map(String::from).collect() };
        let mut s: Vec<String> = c.stages().into_iter().map(|n| format!("cells/{n}")).collect();
        s.push("couple".into());
        s.extend(plate.map(|n| format!("plate/{n}")));
        s
    }

    fn frame(&mut self) -> Vec<Item> {
        self.plate.sync_fields();
        let mut items = Vec::new();
        if let Some(xi) = self.field("xi") {
            let r = abs_max(xi, 1e-12);
            items.push(symmetric_image("plate/height", xi, r));
            let stride = surface_stride(self.plate.params().n);
            // Heights exaggerated so that ±max|ξ| spans a tenth of the domain.
            let z_scale = 0.1 * self.plate.params().n as f64 * self.dx / r;
            let mesh = self.plate.surface_mesh(stride, z_scale);
            let colors = mesh.positions.iter().map(|p| heat(0.5 + 0.5 * p[2] / (r * z_scale))).collect();
            // The triangles are static items: a frame updates the vertices.
            items.push(Item::Mesh {
                path: "plate/surface".into(),
                positions: mesh.positions.iter().map(|p| [p[0] as f32, p[1] as f32, p[2] as f32]).collect(),
                triangles: Vec::new(),
                colors,
            });
        }
        if let Some(f) = self.field("residual_xx") {
            items.push(symmetric_image("plate/residual_xx", f, abs_max(f, 1e-12)));
        }
        // A range fixed for the run keeps the colours comparable between
        // frames (relaxation and wrinkling change the extremes); it is at
        // least the scale the residual strain sets, so that a field which
        // starts near zero does not saturate later. The scales are only
        // needed until every range is fixed.
        let (strain_scale, stress_scale) = if self.ranges.contains(&0.0) {
            let m = self.plate.material();
            let r = &m.residual;
            let strain = abs_max(&r.xx, 0.0).max(abs_max(&r.yy, 0.0)).max(abs_max(&r.xy, 0.0));
            let p = self.plate.params();
            let (_, e_max) = m.young.min_max();
            (strain, p.e_bar_of(e_max) * (1.0 + p.poisson) * strain)
        } else {
            (0.0, 0.0)
        };
        let fields = self.plate.fields();
        for (k, (name, path, _)) in IN_PLANE.iter().enumerate() {
            let Some((_, f)) = fields.iter().find(|(n, _)| n == name) else { continue };
            // With the automaton, ε⁰ grows with the colony: a range fixed at
            // the first frames would saturate, so it only ever widens, to
            // the 99.5% quantile (the rim's tile-scale spikes would set the
            // maximum and leave the rest of the image one colour).
            let widen = self.cells.is_some();
            if self.ranges[k] == 0.0 || widen {
                let floor = if k < 3 { strain_scale } else { stress_scale };
                let m = if widen { abs_quantile(f, 0.995, 0.0) } else { abs_max(f, floor) };
                if m > self.ranges[k].max(1e-12) && m.is_finite() {
                    self.ranges[k] = m;
                }
            }
            let r = if self.ranges[k] > 0.0 { self.ranges[k] } else { 1e-12 };
            items.push(symmetric_image(path, f, r));
        }
        if let Some(c) = &mut self.cells {
            items.extend(c.frame());
        }
        items.extend(super::poro_view::frame(&self.plate));
        items
    }

    fn metrics(&mut self) -> Vec<(&'static str, f64)> {
        self.plate.sync_fields();
        let mut m = self.plate.metrics();
        m.extend(super::poro_view::plot_metrics(&self.plate));
        if let Some(c) = &mut self.cells {
            m.extend(c.metrics());
        }
        m
    }

    fn static_items(&self) -> Vec<Item> {
        let mut items = super::poro_view::static_items(&self.plate);
        if let Some(xi) = self.field("xi") {
            let stride = surface_stride(self.plate.params().n);
            items.push(Item::Mesh {
                path: "plate/surface".into(),
                positions: Vec::new(),
                triangles: crate::plate::mesh::surface_triangles(xi.nx, xi.ny, stride),
                colors: Vec::new(),
            });
        }
        items
    }

    fn layout(&self) -> Layout {
        let mut images = vec![
            ImagePanel { name: "height ξ".into(), path: "plate/height".into() },
            ImagePanel { name: "residual ε⁰ₓₓ".into(), path: "plate/residual_xx".into() },
        ];
        images.extend(IN_PLANE.iter().map(|(_, path, name)| ImagePanel { name: (*name).into(), path: (*path).into() }));
        if self.cells.is_some() {
            images.push(ImagePanel { name: "cells (top view)".into(), path: "cells/state".into() });
        }
        let mut layout = Layout {
            views3d: vec![Panel3D { name: "film".into(), contents: vec!["plate/surface".into()] }],
            plots: vec![
                Layout::plot("max |ξ|", &["max_abs_xi"]),
                Layout::plot("dominant wavelength", &["dominant_wavelength_dx"]),
                Layout::plot("radial wrinkles", &["wrinkles_r25", "wrinkles_r50", "wrinkles_r75", "wrinkles_r95"]),
                Layout::plot("orientation order", &["radial_order_inner", "radial_order_outer"]),
                Layout::plot("energy", &["energy_stretch", "energy_bend", "energy_substrate"]),
            ],
            images,
        };
        super::poro_view::extend_layout(&self.plate, &mut layout);
        layout
    }

    fn summary(&mut self) -> Map<String, Value> {
        self.plate.sync_fields();
        let mut m = Map::new();
        let plate = self.plate.summary();
        for (k, v) in &plate {
            m.insert((*k).into(), json!(v));
        }
        m.insert("max_height".into(), json!(metric(&plate, "max_abs_xi")));
        m.insert("height_range".into(), json!(metric(&plate, "height_range_dx")));
        m.insert("dominant_wavelength".into(), json!(metric(&plate, "dominant_wavelength")));
        let radius = self.colony_radius_dx();
        m.insert("colony_radius".into(), json!(radius));
        let radii: Vec<f64> = (1..=8).map(|k| k as f64 * radius.max(1.0) / 8.0).collect();
        let counts = self.plate.radial_wrinkle_counts(&radii);
        let pairs: Vec<[f64; 2]> = radii.iter().zip(&counts).map(|(r, c)| [*r, *c]).collect();
        m.insert("radial_wrinkles_by_radius".into(), json!(pairs));
        m.insert("orientation_by_annulus".into(), json!(self.plate.orientation_profile(8)));
        let (core, corona) = self.plate.core_corona_rms();
        m.insert("core_rms_height".into(), json!(core));
        m.insert("corona_rms_height".into(), json!(corona));
        m.insert("groups".into(), json!(format!("{:?}", self.plate.groups())));
        super::poro_view::summary(&self.plate, &mut m);
        if let Some(c) = &mut self.cells {
            for (k, v) in c.summary() {
                m.insert(format!("cells_{k}").replace("cells_cells_", "cells_"), v);
            }
        }
        m
    }

    fn status(&self) -> Vec<(&'static str, f64)> {
        // From the spectra: current after lean steps, and no transform on
        // every progress report.
        let lambda = self.plate.dominant_wavelength().unwrap_or(f64::NAN);
        vec![("rms ξ", self.plate.rms_deflection()), ("λ", lambda)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bundled `preset` with `sets` applied, built.
    fn model(preset: &str, sets: &[&str]) -> PlateModel {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        PlateModel::build(&crate::preset::load(preset, &sets).unwrap()).unwrap()
    }

    /// The image logged at `path` in a frame, and its colour range.
    fn image<'a>(items: &'a [Item], path: &str) -> (&'a Field2, [f64; 2]) {
        for i in items {
            if let Item::Image { path: p, field, range, .. } = i
                && p == path
            {
                return (field, *range);
            }
        }
        panic!("no image {path}")
    }

    /// A uniform film under a uniform equibiaxial residual strain, no
    /// noise: ξ stays 0 and ∇·σ = 0, so u stays 0 and the total strain is
    /// ε⁰ = −σ₀(1−ν)/E exactly, the stress −σ₀ on the diagonal.
    #[test]
    fn in_plane_images_have_grid_shape_fixed_ranges_and_the_applied_strain() {
        let sets = [
            "plate.n=32",
            "plate.noise=0",
            "plate.layout={ kind = \"uniform\" }",
            "residual={ kind = \"equibiaxial\", sigma0 = 0.02 }",
        ];
        let mut m = model("wrinkles_uniform", &sets);
        let (e, nu) = (m.plate.params().young, m.plate.params().poisson);
        let eps = -0.02 * (1.0 - nu) / e;
        let want = [eps, eps, 0.0, -0.02, -0.02, 0.0];
        let mut first_ranges = None;
        for _ in 0..3 {
            for _ in 0..10 {
                m.step().unwrap();
            }
            let items = m.frame();
            let mut ranges = Vec::new();
            for ((_, path, _), w) in IN_PLANE.iter().zip(want) {
                let (field, range) = image(&items, path);
                assert_eq!((field.nx, field.ny), (32, 32), "{path}");
                assert_eq!(range[0], -range[1], "{path}: symmetric");
                let err = field.data.iter().map(|v| (v - w).abs()).fold(0.0, f64::max);
                assert!(err <= 1e-12 * 0.02, "{path}: max |{path} − {w:e}| = {err:e}");
                ranges.push(range[1]);
            }
            // ε_xx spans its range; the shear images get the residual's
            // scale instead of a vanishing one.
            assert!((ranges[0] - eps.abs()).abs() < 1e-15 && ranges[2] == ranges[0], "{ranges:?}");
            match &first_ranges {
                None => first_ranges = Some(ranges),
                Some(r0) => assert_eq!(r0, &ranges, "ranges fixed for the run"),
            }
        }
    }

    /// ROF is not scale invariant (`filter(s g; μ) = s filter(g; sμ)`): the
    /// coupled scene's `[denoise]` parameters refer to the strain the film
    /// sees, so the film's ε⁰ is the filter, with the preset's μ, λ and
    /// tol, of `strain_scale ×` the automaton's strain; and every
    /// component's report is kept (`tv_converged` is all three).
    #[test]
    fn coupled_tv_filter_acts_on_the_scaled_strain_and_reports_every_component() {
        use crate::denoise::denoise;
        let sets = [
            "plate.n=32",
            "cells.nx=32",
            "cells.ny=32",
            "plate.layout={ kind = \"disc\", radius = 14.0, edge = 3.0 }",
            "cells.inoculum.radius=6.0",
            "coupling.plate_steps=2",
        ];
        let spec = crate::preset::load("wrinkles_growth", &sets.map(String::from)).unwrap();
        let tv = spec.preset.denoise.unwrap();
        let mut m = PlateModel::build(&spec).unwrap();
        for _ in 0..6 {
            m.step().unwrap();
        }
        let s = m.coupling.strain_scale;
        assert!(s != 1.0, "the preset scales the strain");
        // The wrinkle metrics' annuli follow the colony, not the layout's
        // disc of radius 14.
        let radius = metric(&m.cells.as_ref().unwrap().cells.metrics(), "radius");
        assert!(radius > 6.0 && radius != 14.0, "colony radius {radius}");
        assert_eq!(m.plate.pattern_radius(), radius);
        let c = m.cells.as_ref().unwrap();
        for (k, (src, got)) in c.strain_source().iter().zip(c.strain()).enumerate() {
            let scaled = Field2 { data: src.data.iter().map(|v| s * v).collect(), ..(*src).clone() };
            let (want, rep) = denoise(&scaled, &tv).unwrap();
            let scale = want.data.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let err = want.data.iter().zip(&got.data).fold(0.0f64, |a, (w, g)| a.max((w - s * g).abs()));
            assert!(scale > 0.0 && err <= 1e-9 * scale, "component {k}: {err:e} (scale {scale:e})");
            assert_eq!(rep.iterations, c.tv_reports().unwrap()[k].iterations, "component {k}");
            // Filtering first and scaling after (the old order) differs.
            let (old, _) = denoise(src, &tv).unwrap();
            let d = want.data.iter().zip(&old.data).fold(0.0f64, |a, (w, o)| a.max((w - s * o).abs()));
            assert!(d > 1e-3 * scale, "component {k}: the order matters ({d:e})");
        }
        let mut cm = m.cells.take().unwrap();
        let sum = cm.summary();
        let all = ["xx", "xy", "yy"].iter().all(|c| sum[&format!("tv_converged_{c}")].as_bool().unwrap());
        assert_eq!(sum["tv_converged"].as_bool().unwrap(), all);
        let its: Vec<u64> =
            ["xx", "xy", "yy"].iter().map(|c| sum[&format!("tv_iterations_{c}")].as_u64().unwrap()).collect();
        assert_eq!(sum["tv_iterations"].as_u64().unwrap(), *its.iter().max().unwrap());
    }

    /// The coupled scene: ε⁰ grows with the colony, and the strain and
    /// stress images stay readable: at every frame at most 0.5% of the
    /// grid lies outside the colour range (ranges fixed at the first
    /// frames left most of the colony saturated).
    #[test]
    fn coupled_in_plane_images_never_saturate_the_colony() {
        let sets = [
            "plate.n=64",
            "cells.nx=64",
            "cells.ny=64",
            "plate.layout={ kind = \"disc\", radius = 30.0, edge = 3.0 }",
            "cells.inoculum.radius=8.0",
            "coupling.plate_steps=20",
        ];
        let mut m = model("wrinkles_growth", &sets);
        let mut widened = false;
        let mut last = [0.0; 6];
        for frame in 0..8 {
            for _ in 0..40 {
                m.step().unwrap();
            }
            let items = m.frame();
            for (k, (_, path, _)) in IN_PLANE.iter().enumerate() {
                let (field, range) = image(&items, path);
                let out = field.data.iter().filter(|v| v.abs() > range[1]).count();
                assert!(out as f64 <= 0.005 * field.data.len() as f64, "frame {frame} {path}: {out} saturated");
                assert!(range[1] >= last[k], "{path}: the range narrowed");
                widened |= frame > 0 && range[1] > last[k];
                last[k] = range[1];
            }
        }
        assert!(widened, "the colony's strain never outgrew the first ranges");
    }

    /// "Free when off": the bundled film presets build the stage lists they
    /// had before the effect existed, with no poroelastic stage; and the
    /// effect with nothing to do (no osmotic pressure, no intake, no
    /// swelling, no softening) leaves the film's deflection bit for bit as
    /// without it, so its stage hands the film exactly what it was given.
    #[test]
    fn without_the_poroelastic_effect_the_film_scenes_are_unchanged() {
        let film = ["column_pass", "bending_remainder", "row_pass", "finite_check"];
        let cells = [
            "cells/geometry",
            "cells/nutrient",
            "cells/waste",
            "cells/reabsorption",
            "cells/death",
            "cells/division",
            "cells/growth_tensor",
            "cells/denoise",
            "couple",
        ];
        let coupled: Vec<String> =
            cells.iter().map(|s| s.to_string()).chain(film.iter().map(|s| format!("plate/{s}"))).collect();
        for (preset, want) in [
            ("wrinkles_uniform", film.iter().map(|s| s.to_string()).collect::<Vec<_>>()),
            ("wrinkles_corona", film.iter().map(|s| s.to_string()).collect()),
            ("wrinkles_growth", coupled),
        ] {
            let m = model(preset, &[]);
            assert_eq!(m.stages(), want, "{preset}");
            assert!(m.plate.poro().is_none(), "{preset}");
        }
        let inert = [
            "effects=[\"poroelastic\"]",
            "poro.osmotic_pressure=0.0",
            "poro.agar_conductance=0.0",
            "poro.swelling_coefficient=0.0",
            "poro.modulus_exponent=0.0",
        ];
        let mut off = model("wrinkles_corona", &[]);
        let mut on = model("wrinkles_corona", &inert);
        assert!(on.stages().iter().any(|s| s == "poro_transport") && on.plate.poro().is_some());
        for _ in 0..100 {
            off.step().unwrap();
            on.step().unwrap();
        }
        off.plate.sync_fields();
        on.plate.sync_fields();
        let (a, b) = (&off.plate.state().xi.data, &on.plate.state().xi.data);
        assert!(a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()), "the deflections differ");
        assert!(on.plate.poro().unwrap().substeps_taken == 100);
        assert!(off.plate.rms_deflection() > 0.0);
    }
}
