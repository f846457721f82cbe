//! Length growth (paper §2.2.5): edges are lengthened at a prescribed
//! rate with the reference configuration reset, and when an edge exceeds a
//! maximum length a node is inserted into it (directional mass addition).
//! The `growth` effect.
//!
//! The inextensibility projection of the next step then realises the new
//! reference lengths. Edges whose two nodes are both held by a clamp never
//! grow. The mass per unit length is kept: node masses follow the rest
//! lengths (`Rod::update_masses`), so a growing rod gains mass and a split
//! only redistributes it.
//!
//! A node is inserted on the smooth curve through the neighbours, not on
//! the chord: at the edge midpoint moved by the sagitta `Δ²|κ|/8` away
//! from the centre of curvature, `−Δ²κ/8` with κ the curvature vector of
//! the edge (the mean of the discrete curvature vectors
//! `2(tᵏ − tᵏ⁻¹)/(|eᵏ⁻¹| + |eᵏ|)` at its two vertices, made perpendicular
//! to the edge, pointing to the centre), which is the arc midpoint of the osculating
//! circle to O(Δ⁴κ³). On the chord, one split raises the discrete bending
//! energy by about two thirds of one vertex's share (the two old vertices
//! keep their turning angle over a shorter Voronoi length); on the arc the
//! turning angle is shared, φ → 3φ/4, φ/2, 3φ/4, and the energy changes
//! only at second order in Δ (`tests`). The new node moves with the mean
//! of its neighbours' velocities (which conserves momentum with Voronoi
//! masses), and the twist angles of the two halves share the twist of the
//! old vertices in proportion to the new Voronoi lengths. At most
//! `max_splits` edges split per step, the longest first, so that a rod
//! growing uniformly does not insert a node in every edge at once.

use super::dof::Dof;
use super::error::RodError;
use super::stages::Stage;
use super::world::RodWorld;
use crate::check::{self, Invalid};
use crate::math::DVec3;
use crate::walls::WallGeometry;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Which edges lengthen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum GrowthMode {
    /// Every free edge, in proportion to its length (biomass production
    /// along the thread, Fig. 4).
    #[default]
    Uniform,
    /// Only the last free edge (growth at the free end, Figs. 6–7).
    Tip,
}

/// Growth parameters (`[growth]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct GrowthParams {
    /// Which edges lengthen. Default `uniform`.
    pub mode: GrowthMode,
    /// Rate of increase of the total length dL/dt [length / time]. Default 0.01.
    pub speed: f64,
    /// Optional schedule of `[time, speed]` pairs, piecewise linear in time
    /// (held constant past the last point); replaces `speed` when given.
    pub schedule: Vec<[f64; 2]>,
    /// An edge longer than `split_factor ×` the initial edge length is
    /// split in two by a new node. Default 1.5.
    pub split_factor: f64,
    /// Growth stops when the total length reaches this value \[length\]
    /// (0: never). Default 0.
    pub stop_length: f64,
    /// Largest number of nodes growth may create (memory is reserved up
    /// front, so the step never reallocates). Default 4000.
    pub max_nodes: usize,
    /// Most edges split in one step (the longest first). Default 1.
    pub max_splits: usize,
}

impl Default for GrowthParams {
    fn default() -> Self {
        Self {
            mode: GrowthMode::Uniform,
            speed: 0.01,
            schedule: Vec::new(),
            split_factor: 1.5,
            stop_length: 0.0,
            max_nodes: 4000,
            max_splits: 1,
        }
    }
}

impl GrowthParams {
    /// Range-checks every value.
    pub fn validate(&self) -> Result<(), Invalid> {
        check::non_negative("speed", self.speed)?;
        check::in_range("split_factor", self.split_factor, 1.05, 10.0)?;
        check::non_negative("stop_length", self.stop_length)?;
        check::count_in("max_nodes", self.max_nodes, 3, 10_000_000)?;
        check::count_in("max_splits", self.max_splits, 1, 10_000_000)?;
        let mut last = f64::NEG_INFINITY;
        for (k, [t, s]) in self.schedule.iter().enumerate() {
            check::finite(&format!("schedule[{k}][0]"), *t)?;
            check::non_negative(&format!("schedule[{k}][1]"), *s)?;
            if *t <= last {
                return Err(Invalid::new(format!("schedule[{k}][0]"), t, "times in increasing order"));
            }
            last = *t;
        }
        Ok(())
    }

    /// dL/dt at time `t`.
    pub fn speed_at(&self, t: f64) -> f64 {
        let s = &self.schedule;
        match s.len() {
            0 => self.speed,
            _ if t <= s[0][0] => s[0][1],
            _ => s
                .windows(2)
                .find(|w| t <= w[1][0])
                .map(|w| w[0][1] + (w[1][1] - w[0][1]) * (t - w[0][0]) / (w[1][0] - w[0][0]))
                .unwrap_or(s[s.len() - 1][1]),
        }
    }
}

/// The growth stage.
pub struct Growth {
    params: GrowthParams,
    /// Initial edge length, the reference for splitting.
    split_length: f64,
    /// Walls the inserted node must keep clear of, and the clearance.
    walls: Option<(Arc<dyn WallGeometry>, f64)>,
}

impl Growth {
    /// A growth stage for a rod whose initial edges have length `edge_length`.
    pub fn new(params: GrowthParams, edge_length: f64) -> Self {
        let split_length = params.split_factor * edge_length;
        Self { params, split_length, walls: None }
    }

    /// Keeps inserted nodes `clearance` inside `wall`: on a rod wrapped
    /// against a wall the arc midpoint lies outside the chord, up to the
    /// sagitta Δ²κ/8 beyond the wall, which the next projection would turn
    /// into a push.
    pub fn with_walls(mut self, wall: Arc<dyn WallGeometry>, clearance: f64) -> Self {
        self.walls = Some((wall, clearance));
        self
    }

    fn grows(w: &RodWorld, i: usize) -> bool {
        let held = w.rod.dof[i].is_fixed() && w.rod.dof[i + 1].is_fixed();
        !held && !matches!(w.rod.dof[i], Dof::Line(_))
    }

    /// Inserts a node into edge `i`, on the curve (module docs), moved
    /// back onto the wall's clearance if the curve leaves it.
    fn split(&self, w: &mut RodWorld, i: usize) {
        let r = &mut w.rod;
        let mut mid = insertion_point(&r.x, i);
        if let Some((wall, clearance)) = &self.walls {
            let q = wall.query(mid);
            if q.distance < *clearance {
                mid += q.normal * (clearance - q.distance);
            }
        }
        let vmid = 0.5 * (r.v[i] + r.v[i + 1]);
        let half = 0.5 * r.rest[i];
        // Twist of the old vertices i and i+1, shared with the new one.
        let before = if i > 0 { r.theta[i] - r.theta[i - 1] } else { 0.0 };
        let after = if i + 1 < r.theta.len() { r.theta[i + 1] - r.theta[i] } else { 0.0 };
        let th = r.theta[i];
        r.x.insert(i + 1, mid);
        r.v.insert(i + 1, vmid);
        r.dof.insert(i + 1, Dof::Free);
        r.rest[i] = half;
        r.rest.insert(i + 1, half);
        r.theta[i] = th - 0.25 * before;
        r.theta.insert(i + 1, th + 0.25 * after);
        r.mass.insert(i + 1, 0.0);
        w.counters.nodes_inserted += 1;
    }
}

/// The discrete curvature vector at interior node k,
/// `2(tᵏ − tᵏ⁻¹)/(|eᵏ⁻¹| + |eᵏ|)` (1/R towards the centre on a circle).
fn vertex_curvature(x: &[DVec3], k: usize) -> Option<DVec3> {
    if k == 0 || k + 1 >= x.len() {
        return None;
    }
    let (a, b) = (x[k] - x[k - 1], x[k + 1] - x[k]);
    let (la, lb) = (a.length(), b.length());
    (la > 0.0 && lb > 0.0).then(|| 2.0 * (b / lb - a / la) / (la + lb))
}

/// Where a node inserted into edge i goes: the edge midpoint plus the
/// sagitta `Δ²|κ|/8` away from the centre of curvature, `−Δ²κ/8` with κ
/// the edge's curvature vector (module docs).
pub fn insertion_point(x: &[DVec3], i: usize) -> DVec3 {
    let (a, b) = (x[i], x[i + 1]);
    let e = b - a;
    let mid = 0.5 * (a + b);
    let (k0, k1) = (vertex_curvature(x, i), vertex_curvature(x, i + 1));
    let kappa = match (k0, k1) {
        (Some(p), Some(q)) => 0.5 * (p + q),
        (Some(p), None) | (None, Some(p)) => p,
        (None, None) => return mid,
    };
    let len2 = e.length_squared();
    if !(len2 > 0.0) {
        return mid;
    }
    let k_perp = kappa - e * (e.dot(kappa) / len2);
    // κ points to the centre of curvature; the arc bulges away from it.
    mid - k_perp * (len2 / 8.0)
}

impl Stage for Growth {
    fn name(&self) -> &'static str {
        "growth"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        let total = w.rod.rest_length();
        let mut dl = self.params.speed_at(w.rod.time) * w.dt;
        if self.params.stop_length > 0.0 {
            dl = dl.min((self.params.stop_length - total).max(0.0));
        }
        let ne = w.rod.edges();
        match self.params.mode {
            _ if dl <= 0.0 => {}
            GrowthMode::Uniform => {
                let growing: f64 = (0..ne).filter(|&i| Self::grows(w, i)).map(|i| w.rod.rest[i]).sum();
                if growing > 0.0 {
                    let factor = 1.0 + dl / growing;
                    for i in 0..ne {
                        if Self::grows(w, i) {
                            w.rod.rest[i] *= factor;
                        }
                    }
                }
            }
            GrowthMode::Tip => {
                if let Some(i) = (0..ne).rev().find(|&i| Self::grows(w, i)) {
                    w.rod.rest[i] += dl;
                }
            }
        }
        // Split the longest over-long edges, at most `max_splits` per step.
        let mut inserted = false;
        for _ in 0..self.params.max_splits {
            let longest = (0..w.rod.edges())
                .filter(|&i| w.rod.rest[i] > self.split_length && Self::grows(w, i))
                .max_by(|&a, &b| w.rod.rest[a].total_cmp(&w.rod.rest[b]));
            let Some(i) = longest else { break };
            if w.rod.nodes() >= self.params.max_nodes {
                return Err(RodError::TooManyNodes { nodes: w.rod.nodes() + 1, limit: self.params.max_nodes });
            }
            self.split(w, i);
            inserted = true;
        }
        w.rod.update_masses();
        if inserted {
            w.resize_buffers();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn schedule_is_piecewise_linear() {
        let g = GrowthParams { schedule: vec![[0.0, 1.0], [10.0, 3.0]], ..Default::default() };
        assert_eq!(g.speed_at(-1.0), 1.0);
        assert!((g.speed_at(5.0) - 2.0).abs() < 1e-12);
        assert_eq!(g.speed_at(20.0), 3.0);
        assert!(GrowthParams { schedule: vec![[1.0, 1.0], [1.0, 2.0]], ..Default::default() }.validate().is_err());
    }

    /// Discrete bending energy `Σ ‖(κb)ᵢ‖²/ℓᵢ` (α = 1) of a polyline at its
    /// own lengths (`bending::energy` with rest = current lengths).
    fn bending(x: &[DVec3]) -> f64 {
        (1..x.len() - 1)
            .map(|i| {
                let (a, b) = (x[i] - x[i - 1], x[i + 1] - x[i]);
                let kb = 2.0 * a.cross(b) / (a.length() * b.length() + a.dot(b));
                kb.length_squared() / (a.length() + b.length())
            })
            .sum()
    }

    /// A helix of radius `r`, pitch per turn `p`, sampled at `n` edges over `turns`.
    fn helix(n: usize, turns: f64, r: f64, p: f64) -> Vec<DVec3> {
        (0..=n)
            .map(|k| {
                let s = turns * k as f64 / n as f64;
                DVec3::new(r * (TAU * s).cos(), r * (TAU * s).sin(), p * s)
            })
            .collect()
    }

    /// Relative change of the bending energy when edge `i` is split at
    /// `at`, in units of one vertex's share `E/(nodes − 2)`.
    fn split_change(x: &[DVec3], i: usize, at: DVec3) -> f64 {
        let mut y = x.to_vec();
        y.insert(i + 1, at);
        let e0 = bending(x);
        (bending(&y) - e0) / (e0 / (x.len() - 2) as f64)
    }

    /// On a chord the split costs two thirds of a vertex's share (exactly,
    /// on a polyline of equal turning angles: the module docs' estimate); on
    /// the curve the change is second order in
    /// the edge length: halving Δ divides it by about four.
    #[test]
    fn a_node_inserted_on_the_curve_keeps_the_bending_energy_to_second_order_in_the_edge() {
        for (name, turns, r, p) in [("circle", 0.75, 1.0, 0.0), ("helix", 2.0, 1.0, 1.5)] {
            let change = |n: usize| {
                let x = helix(n, turns, r, p);
                let i = n / 2;
                (split_change(&x, i, 0.5 * (x[i] + x[i + 1])), split_change(&x, i, insertion_point(&x, i)))
            };
            let (chord, arc) = change(48);
            let (_, arc_fine) = change(96);
            assert!((chord - 2.0 / 3.0).abs() < 1e-9, "{name}: chord split changes the energy by {chord} shares");
            assert!(arc.abs() < 0.02, "{name}: curve split changes the energy by {arc} shares");
            let order = (arc / arc_fine).abs().log2();
            assert!((order - 2.0).abs() < 0.2, "{name}: order {order} ({arc:e} → {arc_fine:e})");
        }
    }

    /// The inserted node lies on the circle through its neighbours to
    /// O(Δ⁴κ³), not on the chord (sagitta Δ²κ/8): halving Δ divides the
    /// distance from the arc midpoint by about sixteen.
    #[test]
    fn the_insertion_point_is_the_arc_midpoint_of_a_circle() {
        let r = 2.0;
        let miss = |n: usize| {
            let x = helix(n, 0.5, r, 0.0);
            let i = n / 3;
            let dtheta = TAU * 0.5 / n as f64;
            let a = dtheta * (i as f64 + 0.5);
            let sagitta = r * (1.0 - (0.5 * dtheta).cos());
            ((insertion_point(&x, i) - r * DVec3::new(a.cos(), a.sin(), 0.0)).length(), sagitta)
        };
        let ((coarse, sagitta), (fine, _)) = (miss(32), miss(64));
        assert!(coarse < 3e-3 * sagitta, "off the arc by {coarse:e}, sagitta {sagitta:e}");
        let order = (coarse / fine).log2();
        assert!((order - 4.0).abs() < 0.3, "order {order} ({coarse:e} → {fine:e})");
    }

    /// A free, bowed rod growing uniformly with a split at every step: each
    /// split keeps the total rest length and mass (ρₗ Σ|ēⁱ|) to rounding,
    /// and the masses stay the Voronoi shares of the rest lengths.
    #[test]
    fn splits_conserve_length_and_mass_to_rounding() {
        use crate::rod::params::{EndKind, EndParams, RodParams};
        use crate::rod::pipeline::{RodEffects, RodPipeline};
        use rand::SeedableRng;
        let p = RodParams {
            n: 20,
            length: 1.0,
            mass_per_length: 2.0,
            start: EndParams { kind: EndKind::Free, ..Default::default() },
            end: EndParams { kind: EndKind::Free, ..Default::default() },
            initial: crate::rod::params::InitialShape { bow: 0.2, ..Default::default() },
            ..Default::default()
        };
        let g = GrowthParams { speed: 1e-6, split_factor: 1.0, ..Default::default() };
        let mut fx = RodEffects::default();
        fx.post.push(Box::new(Growth::new(g, p.edge_length())));
        let mut pipe = RodPipeline::new(p, 1e-4, fx, &mut rand_chacha::ChaCha8Rng::seed_from_u64(1)).unwrap();
        for _ in 0..15 {
            let (l0, n0) = (pipe.world.rod.rest_length(), pipe.world.rod.nodes());
            pipe.step().unwrap();
            let r = &pipe.world.rod;
            assert_eq!(r.nodes(), n0 + 1, "one split per step");
            let grown = 1e-6 * 1e-4;
            assert!((r.rest_length() - l0 - grown).abs() < 1e-14, "length {} → {}", l0, r.rest_length());
            assert!((r.total_mass() - 2.0 * r.rest_length()).abs() < 1e-14, "mass {}", r.total_mass());
            for k in 0..r.nodes() {
                let left = if k > 0 { r.rest[k - 1] } else { 0.0 };
                let right = if k + 1 < r.nodes() { r.rest[k] } else { 0.0 };
                assert!((r.mass[k] - (left + right)).abs() < 1e-15, "node {k}: mass {}", r.mass[k]);
            }
        }
    }
}
