//! Self-contact of a rod: non-adjacent edges, as capsules of the filament
//! radius r, never overlap. The `self_contact` effect.
//!
//! What is modelled:
//! - **Geometry.** Edge i is the segment `[xⁱ, xⁱ⁺¹]`; two edges are in
//!   contact when the distance of their segments is below `2r`
//!   ([`segment::closest_points`], in f64).
//! - **Which pairs.** Two edges whose gap along the rod (the rest length of
//!   the edges strictly between them) is below `skip_arc` are never a
//!   contact. The default `skip_arc = π r` is the shortest arc along which
//!   an inextensible tube of radius r can fold back onto itself without its
//!   cross-sections overlapping (a U-turn of centreline radius r brings
//!   points an arc π r apart to a distance 2r): closer pairs only come that
//!   close where the rod is sharper than its own radius, which the rod model
//!   does not describe. Adjacent edges (gap 0) are always skipped.
//! - **Broad phase.** A hashed uniform grid over the edge midpoints
//!   ([`broad_phase`]), O(n) per step, no pair loop.
//! - **Projection treatment** (default, [`projection`]): inside the
//!   inextensibility projection, a linearised contact constraint per
//!   candidate pair, `n·(P(y) − Q(y)) ≥ 2r`, with the normal `n` and the
//!   closest-point parameters taken at the start of the step (so a fast
//!   pair cannot tunnel through and the normal is defined even when the
//!   prediction overlaps); a violated pair is moved apart by the smallest
//!   mass-weighted correction, and its four nodes may then only slide
//!   perpendicular to `n`, as nodes on a wall do. After the step the
//!   contact's push is removed from the velocities and any approaching
//!   relative normal velocity is removed (inelastic contact, no work).
//! - **Penalty treatment** ([`penalty`]): a force `k (2r − d)` along the
//!   normal, shared by the four nodes in proportion to the closest-point
//!   weights, potential `½ k (2r − d)²`; explicit, stable for
//!   `h < 2 √(m / (2k))`.
//! - **Friction**: none unless `friction = μ > 0`; then Coulomb friction on
//!   the relative tangential velocity at the closest points, limited by μ
//!   times the normal impulse of the step (projection treatment), or by μ
//!   times the normal force (penalty treatment).
//!
//! What is not: contact between different rods, contact of the rod's end
//! caps beyond their segments, rolling friction, adhesion, lubrication.

pub mod broad_phase;
pub mod penalty;
pub mod projection;
pub mod segment;

use crate::check::{self, Invalid};
use crate::math::DVec3;
use serde::{Deserialize, Serialize};

/// How self-contact acts (`[self_contact] treatment`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ContactTreatment {
    /// Contact constraints inside the inextensibility projection.
    #[default]
    Projection,
    /// A spring force `k · overlap` between the closest points.
    Penalty,
}

/// `[self_contact]`: rod self-contact (the `self_contact` effect).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SelfContactParams {
    /// `projection` (default) or `penalty`.
    pub treatment: ContactTreatment,
    /// Penalty spring constant k [force / length] (penalty treatment). Default 1e4.
    pub stiffness: f64,
    /// Coulomb friction coefficient μ; 0 is frictionless. Default 0.
    pub friction: f64,
    /// Edges closer than this along the rod (rest length of the edges
    /// between them) are never a contact \[length\]; 0 takes π r, the
    /// shortest arc that can fold back onto itself (module docs). Default 0.
    pub skip_arc: f64,
    /// Largest overlap left after the projection, as a fraction of r. Default 1e-9.
    pub tolerance: f64,
}

impl Default for SelfContactParams {
    fn default() -> Self {
        Self { treatment: ContactTreatment::Projection, stiffness: 1e4, friction: 0.0, skip_arc: 0.0, tolerance: 1e-9 }
    }
}

impl SelfContactParams {
    /// Range checks.
    pub fn validate(&self) -> Result<(), Invalid> {
        check::positive("stiffness", self.stiffness)?;
        check::non_negative("friction", self.friction)?;
        check::non_negative("skip_arc", self.skip_arc)?;
        check::in_range("tolerance", self.tolerance, 1e-15, 1e-2)
    }

    /// The arc gap below which pairs are skipped, for filament radius `r`.
    pub fn skip_arc_for(&self, r: f64) -> f64 {
        if self.skip_arc > 0.0 { self.skip_arc } else { std::f64::consts::PI * r }
    }
}

/// The pair rule: edges `i < j` are contact candidates when the rest
/// length of the edges strictly between them is at least `skip`.
/// `prefix[k]` is the rest length of edges `0 … k−1`.
#[inline]
pub fn skipped(prefix: &[f64], i: usize, j: usize, skip: f64) -> bool {
    j <= i + 1 || prefix[j] - prefix[i + 1] < skip
}

/// Prefix sums of the rest lengths, `prefix[k] = Σ_{m<k} rest[m]`, into `out`.
pub fn rest_prefix(rest: &[f64], out: &mut Vec<f64>) {
    out.clear();
    out.push(0.0);
    let mut s = 0.0;
    for r in rest {
        s += r;
        out.push(s);
    }
}

/// A contact pair found at some positions: edges `i < j`, the closest-point
/// parameters and the unit normal from edge j's point to edge i's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// First edge.
    pub i: usize,
    /// Second edge (`j > i + 1`).
    pub j: usize,
    /// Parameter on edge i.
    pub s: f64,
    /// Parameter on edge j.
    pub t: f64,
    /// Unit normal, from edge j towards edge i.
    pub normal: DVec3,
    /// Distance of the segments.
    pub distance: f64,
}

impl Pair {
    /// The four nodes and their weights in `P − Q`: `(1−s, s, −(1−t), −t)`.
    #[inline]
    pub fn nodes_weights(&self) -> ([usize; 4], [f64; 4]) {
        ([self.i, self.i + 1, self.j, self.j + 1], [1.0 - self.s, self.s, self.t - 1.0, -self.t])
    }
}

/// A unit normal for segments at `delta` (from Q to P) apart: `delta`'s
/// direction, or, for touching segments, the common perpendicular of the
/// two directions (or any perpendicular of the first).
pub fn contact_normal(delta: DVec3, d1: DVec3, d2: DVec3) -> DVec3 {
    let len = delta.length();
    if len > 1e-12 * (d1.length() + d2.length()) {
        return delta / len;
    }
    let c = d1.cross(d2);
    if c.length_squared() > 0.0 { c.normalize() } else { crate::math::any_perpendicular(d1.normalize_or(DVec3::X)) }
}

/// Every contact candidate within `reach` of each other at positions `x`:
/// broad phase, pair rule, then exact segment distances. Appends to `out`.
pub fn pairs_within(
    x: &[DVec3],
    prefix: &[f64],
    skip: f64,
    reach: f64,
    hash: &mut broad_phase::SpatialHash,
    scratch: &mut Scratch,
    out: &mut Vec<Pair>,
) {
    let ne = x.len().saturating_sub(1);
    scratch.mid.clear();
    let mut l_max = 0.0_f64;
    for w in x.windows(2) {
        scratch.mid.push(0.5 * (w[0] + w[1]));
        l_max = l_max.max((w[1] - w[0]).length());
    }
    scratch.candidates.clear();
    if ne < 3 {
        return;
    }
    hash.pairs(&scratch.mid, reach + l_max, |i, j| skipped(prefix, i, j, skip), &mut scratch.candidates);
    for &(i, j) in &scratch.candidates {
        let c = segment::closest_points(x[i], x[i + 1], x[j], x[j + 1]);
        let d = c.distance();
        if d < reach {
            let normal = contact_normal(c.delta, x[i + 1] - x[i], x[j + 1] - x[j]);
            out.push(Pair { i, j, s: c.s, t: c.t, normal, distance: d });
        }
    }
}

/// Reusable buffers of [`pairs_within`].
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    mid: Vec<DVec3>,
    candidates: Vec<(usize, usize)>,
}

impl Scratch {
    /// Segment pairs the last [`pairs_within`] tested exactly.
    pub fn tested(&self) -> u64 {
        self.candidates.len() as u64
    }
}

#[cfg(test)]
mod tests;
