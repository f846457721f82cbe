//! Parameters of the cellular automaton (preset table `[cells]`).
//!
//! Units: lengths in the unit of the tile size `a` (µm by convention),
//! times in the unit of `step_time` (s by convention), concentrations in an
//! arbitrary unit shared by `c_reservoir`, `k_n·time`, `half_saturation`,
//! `a_n` (nutrient) and `k_w·time`, `a_w` (waste). Diffusion coefficients are
//! length²/time. The quasi-steady solves do not involve `step_time`; only the
//! depleting reservoir does.

use crate::check::{Invalid, count_in, in_range, non_negative, positive};
use serde::{Deserialize, Serialize};

/// One high-density mound of the Fig. 8a inoculum.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Mound {
    /// Centre x, relative to the grid centre (length).
    pub x: f64,
    /// Centre y, relative to the grid centre (length).
    pub y: f64,
    /// Radius (length).
    pub radius: f64,
    /// Height above the agar, including the base layer (length).
    pub height: f64,
}

impl Default for Mound {
    fn default() -> Self {
        Self { x: 0.0, y: 0.0, radius: 8.0, height: 8.0 }
    }
}

/// Shape of the initial colony.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum InoculumShape {
    /// A disc of radius `radius` and thickness `thickness`, centred.
    Disc,
    /// A disc of thickness `thickness` (the thin base layer) carrying the `mounds`.
    Mounds,
}

/// The initial colony (all cells alive).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct InoculumParams {
    /// Disc or disc with mounds. Default: disc.
    pub shape: InoculumShape,
    /// Disc (or base layer) radius (length). Default 24.
    pub radius: f64,
    /// Disc (or base layer) thickness (length). Default 3.
    pub thickness: f64,
    /// Mounds (used by `shape = "mounds"`). Default: three mounds of radius 8,
    /// height 8 on a triangle of circumradius 10.
    pub mounds: Vec<Mound>,
}

impl Default for InoculumParams {
    fn default() -> Self {
        let r = 10.0;
        let mounds = (0..3)
            .map(|q| {
                let t = std::f64::consts::TAU * q as f64 / 3.0 + 0.5;
                Mound { x: r * t.cos(), y: r * t.sin(), radius: 6.0, height: 8.0 }
            })
            .collect();
        Self { shape: InoculumShape::Disc, radius: 24.0, thickness: 3.0, mounds }
    }
}

impl InoculumParams {
    /// Checks ranges (keys relative to `inoculum`).
    pub fn validate(&self) -> Result<(), Invalid> {
        positive("radius", self.radius)?;
        positive("thickness", self.thickness)?;
        for (q, m) in self.mounds.iter().enumerate() {
            let key = |s: &str| format!("mounds[{q}].{s}");
            crate::check::finite(&key("x"), m.x)?;
            crate::check::finite(&key("y"), m.y)?;
            positive(&key("radius"), m.radius)?;
            positive(&key("height"), m.height)?;
        }
        Ok(())
    }
}

/// Cellular automaton of a biofilm on agar (paper §3.2, §3.3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct CellsParams {
    /// Tiles in x. Default 128.
    pub nx: usize,
    /// Tiles in y. Default 128.
    pub ny: usize,
    /// Biofilm layers (tiles above the agar the colony may fill). Default 12.
    pub nz: usize,
    /// Agar layers below the colony. Default 8.
    pub nz_agar: usize,
    /// Tile size `a` (length; one tile ≈ one cell). Default 1.
    pub a: f64,
    /// Initial colony.
    pub inoculum: InoculumParams,
    /// Nutrient diffusion coefficient in the biofilm (length²/time). Default 0.25.
    pub d_n_biofilm: f64,
    /// Nutrient diffusion coefficient in the agar (length²/time). Default 1.
    pub d_n_agar: f64,
    /// Monod uptake rate `k_n` at live tiles (concentration/time). Default 0.01.
    pub k_n: f64,
    /// Monod half-saturation `K_n` (concentration). Default 0.1.
    pub half_saturation: f64,
    /// Nutrient concentration of the reservoir under the agar. Default 1.
    pub c_reservoir: f64,
    /// Depth of the nutrient reservoir (length). Zero keeps its
    /// concentration fixed; a positive depth makes the reservoir (area
    /// nx·ny·a²) lose the flux it delivers over each `step_time`. Default 0.
    pub reservoir_depth: f64,
    /// Waste diffusion coefficient in the biofilm (length²/time). Default 0.25.
    pub d_w_biofilm: f64,
    /// Waste diffusion coefficient in the agar (length²/time). Default 1.
    pub d_w_agar: f64,
    /// Waste production rate `k_w` at live tiles (concentration/time). Default 0.002.
    pub k_w: f64,
    /// Division constant `a_n` in `P_d = c_n/(c_n + a_n)` (eq. `pdiv`). Default 1.
    pub a_n: f64,
    /// Death constant `a_w` in `P_w = c_w/(c_w + a_w)` (eq. `pdead`). Default 2.
    pub a_w: f64,
    /// Live face neighbours (of 6) a dead cell needs to be reabsorbed. Default 3.
    pub reabsorb_neighbours: usize,
    /// Longest push searched, in tile lengths along the path (a diagonal
    /// move counts √2, measured as 7/5); a division with no free tile
    /// within it is blocked. Default 64, at most 6552 (the distance field
    /// is stored in 16 bits).
    pub max_push: usize,
    /// Relative residual tolerance of the quasi-steady solves: RMS of the
    /// pointwise residual over the domain divided by `k_n` (nutrient) or
    /// `k_w` (waste). Default 1e-6.
    pub tol: f64,
    /// Maximum V-cycles per solve. Default 60.
    pub max_cycles: usize,
    /// Pre- and post-smoothing sweeps per level: V(smooth, smooth) cycles
    /// on the coarse levels, and on the finest, whose residual the stopping
    /// test computes anyway, a correction from that residual followed by
    /// `2 smooth` sweeps (`Multigrid::vcycle_from_residual`). Default 1: at
    /// 512² its 6 + 6 cycles cost 12% less than the 5 + 4 cycles with 2, to
    /// the same tolerance (docs/performance.md).
    pub smooth: usize,
    /// Duration of one automaton step (time). Default 1.
    pub step_time: f64,
    /// Keep the growth vector `w` cumulative over the run (true) or reset it
    /// each step so `ε⁰` shows the last step only (false). Default false.
    pub cumulative_w: bool,
    /// Ensemble members for the averaged `ε⁰` (§3.3); 0 = off. Default 0.
    pub ensemble: usize,
    /// `∇w` next to empty tiles: `zero_outside` (empty tiles have `w = 0`)
    /// or `within_colony` (one-sided inside the colony); see
    /// [`super::growth`]. Default `zero_outside`.
    pub edge_gradient: super::growth::EdgeGradient,
    /// Where the growth vector `w` is counted: `per_tile` (the unit steps of
    /// the shifts that left each tile, the paper's "adding ±1 cumulatively
    /// for each tile shifted" read literally) or `per_cell` (the steps each
    /// cell has been shifted by, carried with it; a newborn starts from its
    /// mother's). Default `per_tile`. See [`GrowthVector`].
    pub growth_vector: GrowthVector,
    /// How the push measures the distance to the interface: `isotropic`
    /// (face and in-plane diagonal moves, chamfer lengths 1 and 7/5: a disc
    /// grows into an octagon, anisotropy 0.024), `euclidean` (straight-line
    /// distance to the nearest interface tile, the path a digital line:
    /// round, anisotropy 0.004 at radius 100, but the division stage costs
    /// several times the chamfer one) or `faces` (face moves only, L1
    /// lengths: a diamond). Default `isotropic`. See [`PushPaths`].
    pub push_paths: PushPaths,
}

/// Lattice moves of the push (`cells.push_paths`): which neighbours a
/// shifted cell may move to, and how the path to the interface is measured
/// ("the shortest distance to the biofilm–air interface", §3.2).
///
/// With face moves only the length is the L1 distance, which is √2 too long
/// along the diagonals: divisions inside a disc push towards the nearest
/// rim point along the axes and the colony grows into a diamond. Adding the
/// in-plane diagonals with the chamfer weights 5 and 7 (lengths 1 and 1.4)
/// measures in-plane distances within −1.0/+7.7% of Euclidean; the colony
/// stays convex but grows into a regular octagon (vertices on the axes and
/// diagonals, `colony_anisotropy` ≈ 0.024 at radius 100). The Euclidean
/// mode measures straight lines ([`super::euclid`]) and stays round (0.004).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PushPaths {
    /// Face and in-plane diagonal moves (10 neighbours), chamfer 5–7.
    #[default]
    Isotropic,
    /// Euclidean distance to the nearest interface tile, the path a
    /// digital straight line through the colony ([`super::euclid`]).
    Euclidean,
    /// Face moves only (6 neighbours), unit lengths.
    Faces,
}

/// Frame of the growth vector (`cells.growth_vector`).
///
/// Per tile, fewer shifts have passed through the tiles near an advancing
/// front, so a spreading colony's `w` falls towards its edge and `ε⁰` is
/// tensile in an outer annulus (up to +0.74 at radius 105) around a
/// compressive interior. Per cell, the cells at the front are those pushed
/// furthest, `w` grows towards the edge and, with
/// `edge_gradient = "within_colony"`, `ε⁰` is compressive everywhere
/// (−0.023 to 0 at radius 105).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum GrowthVector {
    /// Counted at the tiles the shifts leave (Eulerian).
    #[default]
    PerTile,
    /// Carried by the cells (Lagrangian).
    PerCell,
}

impl Default for CellsParams {
    fn default() -> Self {
        Self {
            nx: 128,
            ny: 128,
            nz: 12,
            nz_agar: 8,
            a: 1.0,
            inoculum: InoculumParams::default(),
            d_n_biofilm: 0.25,
            d_n_agar: 1.0,
            k_n: 0.01,
            half_saturation: 0.1,
            c_reservoir: 1.0,
            reservoir_depth: 0.0,
            d_w_biofilm: 0.25,
            d_w_agar: 1.0,
            k_w: 0.002,
            a_n: 1.0,
            a_w: 2.0,
            reabsorb_neighbours: 3,
            max_push: 64,
            tol: 1e-6,
            max_cycles: 60,
            smooth: 1,
            step_time: 1.0,
            cumulative_w: false,
            ensemble: 0,
            edge_gradient: super::growth::EdgeGradient::ZeroOutside,
            growth_vector: GrowthVector::PerTile,
            push_paths: PushPaths::Isotropic,
        }
    }
}

impl CellsParams {
    /// The largest reaction-to-diffusion ratio the quasi-steady solves can
    /// represent: the concentration scale `k L²/D` (L the depth of biofilm
    /// and agar) must stay far from overflow of the residual norms.
    pub const MAX_REACTION_SCALE: f64 = 1e100;

    /// `k_n L²/(D_n c₀)` and `k_w L²/D_w` below [`Self::MAX_REACTION_SCALE`]:
    /// beyond it the residuals of the solves overflow to infinity at the
    /// first step, whatever the tolerance.
    fn check_reaction_scales(&self) -> Result<(), Invalid> {
        let depth = (self.nz + self.nz_agar) as f64 * self.a;
        let d_n = self.d_n_biofilm.min(self.d_n_agar);
        let d_w = self.d_w_biofilm.min(self.d_w_agar);
        for (key, scale) in
            [("k_n", self.k_n * depth * depth / (d_n * self.c_reservoir)), ("k_w", self.k_w * depth * depth / d_w)]
        {
            if !(scale <= Self::MAX_REACTION_SCALE) {
                return Err(Invalid::new(
                    key,
                    format!("a reaction scale k L²/D = {scale:.3e}"),
                    format!(
                        "k L²/D ≤ {:e} (L = (nz + nz_agar)·a = {depth}, D the smaller diffusion coefficient)",
                        Self::MAX_REACTION_SCALE
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Checks every range; the key names the offending field.
    pub fn validate(&self) -> Result<(), Invalid> {
        count_in("nx", self.nx, 4, 4096)?;
        count_in("ny", self.ny, 4, 4096)?;
        count_in("nz", self.nz, 1, 1024)?;
        count_in("nz_agar", self.nz_agar, 1, 1024)?;
        if self.nx * self.ny * (self.nz + self.nz_agar) > 1 << 30 {
            return Err(Invalid::new("nx", self.nx, "nx·ny·(nz + nz_agar) ≤ 2^30"));
        }
        positive("a", self.a)?;
        self.inoculum.validate().map_err(|e| e.within("inoculum"))?;
        positive("d_n_biofilm", self.d_n_biofilm)?;
        positive("d_n_agar", self.d_n_agar)?;
        non_negative("k_n", self.k_n)?;
        positive("half_saturation", self.half_saturation)?;
        positive("c_reservoir", self.c_reservoir)?;
        non_negative("reservoir_depth", self.reservoir_depth)?;
        positive("d_w_biofilm", self.d_w_biofilm)?;
        positive("d_w_agar", self.d_w_agar)?;
        non_negative("k_w", self.k_w)?;
        self.check_reaction_scales()?;
        positive("a_n", self.a_n)?;
        positive("a_w", self.a_w)?;
        count_in("reabsorb_neighbours", self.reabsorb_neighbours, 0, 6)?;
        count_in("max_push", self.max_push, 1, super::automaton::MAX_HORIZON)?;
        in_range("tol", self.tol, 1e-14, 1.0)?;
        count_in("max_cycles", self.max_cycles, 1, 10_000)?;
        count_in("smooth", self.smooth, 1, 16)?;
        positive("step_time", self.step_time)?;
        count_in("ensemble", self.ensemble, 0, 100_000)?;
        Ok(())
    }
}
