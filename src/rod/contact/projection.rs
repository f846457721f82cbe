//! Self-contact as constraints inside the inextensibility projection (the
//! default treatment; module docs of [`super`]).
//!
//! At the start of the projection the candidate pairs are found at the
//! step's start positions `xₖ`, within `2r + 2δ` where δ is the largest
//! predicted node displacement of the step: a pair that can meet during
//! the step is a candidate, with its closest-point parameters `(s, t)` and
//! normal `n` at `xₖ`. Each iteration of the projection moves `(s, t, n)`
//! to the closest points of the current iterate (unless the pair has
//! passed through itself there, its normal flipped: then the start's are
//! kept, which is what stops a fast pair from tunnelling) and enforces the
//! linearised constraints
//!
//! `C(y) = n · (P(y) − Q(y)) − 2r ≥ 0`, `P = (1−s) yⁱ + s yⁱ⁺¹`, `Q = (1−t) yʲ + t yʲ⁺¹`,
//!
//! The candidates come from a neighbour list with a skin (a Verlet list):
//! the pairs within `2r + skin` (skin = r) at the positions of the last
//! rebuild, under the pair rule with 0.8 of the skipped arc. Segment
//! distances change by at most twice the largest node displacement, so the
//! list holds every pair within the step's reach as long as the nodes have
//! moved less than `(skin − 0.1r)/2` in all since the rebuild (including
//! this step's predicted motion), the node count is the same and no arc
//! between edges has changed by more than 0.1 of the skipped arc (growth);
//! otherwise it is rebuilt by the O(n) grid. Each step then tests only the
//! listed pairs exactly: the grid's cost is paid once per rebuild.
//!
//! The constraints are enforced by Gauss–Seidel sweeps of the smallest mass-weighted correction
//! `Δyₖ = −λ wₖ Πₖ ∇ₖC`, `λ = C / Σₖ wₖ ∇ₖC·Πₖ∇ₖC` (wₖ = 1/mₖ, Πₖ the
//! node's boundary condition), and restricts the four nodes of a pair that
//! was corrected to move perpendicular to `n`, so that the inextensibility
//! iterations that follow keep the pair apart to first order. The
//! projection ends when both the edge lengths and every contact are
//! satisfied.

use super::broad_phase::SpatialHash;
use super::{Pair, Scratch, SelfContactParams, contact_normal, pairs_within, rest_prefix, skipped};
use crate::math::DVec3;
use crate::rod::dof::Dof;
use crate::rod::projection::{ActiveContact, PositionConstraint, Violation};

/// Gauss–Seidel sweeps over the contacts per enforcement.
const SWEEPS: usize = 16;

/// The self-contact constraint of the projection.
pub struct SelfContactProjector {
    radius: f64,
    skip: f64,
    tolerance: f64,
    friction: f64,
    prefix: Vec<f64>,
    hash: SpatialHash,
    scratch: Scratch,
    /// Candidate pairs of the current step, at xₖ.
    pairs: Vec<Pair>,
    /// Neighbour list: edge pairs within `2r + skin` at the last rebuild.
    list: Vec<(usize, usize)>,
    /// Positions and rest-length prefix sums at the last rebuild.
    x_list: Vec<DVec3>,
    prefix_list: Vec<f64>,
    /// Neighbour-list rebuilds over the run.
    rebuilds: u64,
    /// Per candidate: corrected at least once this step.
    active: Vec<bool>,
    /// Narrow-phase queries made (segment pairs tested), over the run.
    queries: u64,
}

impl SelfContactProjector {
    /// A projector keeping edges of a rod of filament radius `radius` apart.
    pub fn new(params: &SelfContactParams, radius: f64) -> Self {
        Self {
            radius,
            skip: params.skip_arc_for(radius),
            tolerance: params.tolerance * radius,
            friction: params.friction,
            prefix: Vec::new(),
            hash: SpatialHash::default(),
            scratch: Scratch::default(),
            pairs: Vec::new(),
            list: Vec::new(),
            x_list: Vec::new(),
            prefix_list: Vec::new(),
            rebuilds: 0,
            active: Vec::new(),
            queries: 0,
        }
    }

    /// Skin of the neighbour list, in units of the filament radius.
    const SKIN: f64 = 1.0;

    /// Neighbour-list rebuilds so far.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Whether the neighbour list still holds every pair within `reach_now`
    /// of each other at `x` (module docs).
    fn list_holds(&self, x: &[DVec3], motion: f64) -> bool {
        if self.x_list.len() != x.len() || self.prefix_list.len() != self.prefix.len() {
            return false;
        }
        let moved = self.x_list.iter().zip(x).map(|(a, b)| (*b - *a).length_squared()).fold(0.0, f64::max).sqrt();
        let slack = 0.5 * (Self::SKIN - 0.1) * self.radius;
        let arcs = self.prefix_list.iter().zip(&self.prefix).map(|(a, b)| (b - a).abs()).fold(0.0, f64::max);
        moved + motion < slack && arcs < 0.1 * self.skip
    }

    /// Rebuilds the neighbour list at `x` with the O(n) grid, within
    /// `2r + skin` or the step's `reach` if larger (a fast step).
    fn rebuild(&mut self, x: &[DVec3], reach: f64) {
        let reach = reach.max((2.0 + Self::SKIN) * self.radius);
        self.pairs.clear();
        pairs_within(x, &self.prefix, 0.8 * self.skip, reach, &mut self.hash, &mut self.scratch, &mut self.pairs);
        self.queries += self.scratch.tested() + 1;
        self.list.clear();
        self.list.extend(self.pairs.iter().map(|p| (p.i, p.j)));
        self.x_list.clear();
        self.x_list.extend_from_slice(x);
        self.prefix_list.clear();
        self.prefix_list.extend_from_slice(&self.prefix);
        self.rebuilds += 1;
    }

    /// Segment pairs tested so far (for "free when off" and cost reports).
    pub fn queries(&self) -> u64 {
        self.queries
    }

    /// The candidate pairs corrected in the last projection.
    pub fn contacts(&self) -> impl Iterator<Item = &Pair> {
        self.pairs.iter().zip(&self.active).filter(|(_, a)| **a).map(|(p, _)| p)
    }

    /// The smallest true gap `d − 2r` (segment distance, not the linearised
    /// constraint) over this step's candidates at positions `y`; +∞ without
    /// candidates. Pairs that were not candidates were at least `2r` apart
    /// by the end of the step.
    pub fn min_gap(&self, y: &[DVec3]) -> f64 {
        self.pairs
            .iter()
            .map(|p| {
                super::segment::closest_points(y[p.i], y[p.i + 1], y[p.j], y[p.j + 1]).distance() - 2.0 * self.radius
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Moves each candidate's linearisation to the closest points at `y`,
    /// unless the pair has passed through itself there (its normal would
    /// flip): the constraint then holds for the true segment distance, not
    /// only for the points and normal of the step's start, once the
    /// projection has converged.
    fn relinearise(&mut self, y: &[DVec3]) {
        for p in &mut self.pairs {
            let c = super::segment::closest_points(y[p.i], y[p.i + 1], y[p.j], y[p.j + 1]);
            let d = c.distance();
            if d > 1e-9 * self.radius {
                let n = c.delta / d;
                if n.dot(p.normal) > 0.0 {
                    (p.s, p.t, p.normal, p.distance) = (c.s, c.t, n, d);
                }
            }
        }
    }

    /// `C(y)` of a candidate.
    #[inline]
    fn gap(&self, p: &Pair, y: &[DVec3]) -> f64 {
        let a = (1.0 - p.s) * y[p.i] + p.s * y[p.i + 1];
        let b = (1.0 - p.t) * y[p.j] + p.t * y[p.j + 1];
        p.normal.dot(a - b) - 2.0 * self.radius
    }
}

impl PositionConstraint for SelfContactProjector {
    fn begin(&mut self, x_start: &[DVec3], y: &[DVec3], rest: &[f64]) {
        rest_prefix(rest, &mut self.prefix);
        let motion = x_start.iter().zip(y).map(|(a, b)| (*b - *a).length_squared()).fold(0.0, f64::max).sqrt();
        let reach = 2.0 * self.radius + 2.0 * motion + 0.1 * self.radius;
        if !self.list_holds(x_start, motion) {
            self.rebuild(x_start, reach);
        }
        self.pairs.clear();
        for &(i, j) in &self.list {
            if skipped(&self.prefix, i, j, self.skip) {
                continue;
            }
            let x = x_start;
            let c = super::segment::closest_points(x[i], x[i + 1], x[j], x[j + 1]);
            let d = c.distance();
            if d < reach {
                let normal = contact_normal(c.delta, x[i + 1] - x[i], x[j + 1] - x[j]);
                self.pairs.push(Pair { i, j, s: c.s, t: c.t, normal, distance: d });
            }
        }
        self.queries += self.list.len() as u64;
        self.active.clear();
        self.active.resize(self.pairs.len(), false);
    }

    fn enforce(
        &mut self,
        y: &mut [DVec3],
        dof: &mut [Dof],
        base: &[Dof],
        inv_mass: &[f64],
        push: &mut [DVec3],
    ) -> Violation {
        self.relinearise(y);
        for _ in 0..SWEEPS {
            let mut worst = Violation::NONE;
            for (k, p) in self.pairs.iter().enumerate() {
                let c = self.gap(p, y);
                if c >= 0.0 {
                    continue;
                }
                let (nodes, b) = p.nodes_weights();
                let n = p.normal;
                let denom: f64 =
                    (0..4).map(|q| inv_mass[nodes[q]] * b[q] * b[q] * n.dot(base[nodes[q]].project(n))).sum();
                if !(denom > 0.0) {
                    worst = worst.max(Violation { overlap: -c, edges: (p.i, p.j) });
                    continue;
                }
                let lambda = c / denom;
                for q in 0..4 {
                    let d = -lambda * inv_mass[nodes[q]] * b[q] * base[nodes[q]].project(n);
                    y[nodes[q]] += d;
                    push[nodes[q]] += d;
                }
                self.active[k] = true;
                worst = worst.max(Violation { overlap: -c, edges: (p.i, p.j) });
            }
            if worst.overlap <= self.tolerance {
                break;
            }
        }
        for (p, _) in self.pairs.iter().zip(&self.active).filter(|(_, a)| **a) {
            for node in [p.i, p.i + 1, p.j, p.j + 1] {
                dof[node] = dof[node].with_contact(p.normal);
            }
        }
        // What is left after the sweeps, measured again.
        let mut left = Violation::NONE;
        for p in &self.pairs {
            let c = self.gap(p, y);
            if -c > self.tolerance {
                left = left.max(Violation { overlap: -c, edges: (p.i, p.j) });
            }
        }
        left
    }

    fn active(&self, out: &mut Vec<ActiveContact>) {
        for p in self.contacts() {
            let (nodes, weights) = p.nodes_weights();
            out.push(ActiveContact { nodes, weights, count: 4, normal: p.normal, friction: self.friction });
        }
    }
}
