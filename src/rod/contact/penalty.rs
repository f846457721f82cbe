//! Self-contact as a penalty force (`treatment = "penalty"`; module docs of
//! [`super`]): for every pair closer than `2r`, the force `k (2r − d) n`
//! on edge i's closest point and its opposite on edge j's, shared by each
//! edge's two nodes in the closest-point weights `(1−s, s)` and `(1−t, t)`;
//! potential `½ k (2r − d)²`. With friction μ > 0, a Coulomb force opposes
//! the relative tangential velocity of the closest points, capped at μ
//! times the normal force and at what would stop the sliding in one step.

use super::broad_phase::SpatialHash;
use super::{Pair, Scratch, SelfContactParams, pairs_within, rest_prefix};
use crate::math::DVec3;
use crate::rod::error::RodError;
use crate::rod::stages::Stage;
use crate::rod::world::RodWorld;

/// The penalty self-contact stage.
pub struct SelfContactPenalty {
    radius: f64,
    skip: f64,
    stiffness: f64,
    friction: f64,
    prefix: Vec<f64>,
    hash: SpatialHash,
    scratch: Scratch,
    /// Pairs in contact at the last force evaluation.
    pub pairs: Vec<Pair>,
}

impl SelfContactPenalty {
    /// The stage for a rod of filament radius `radius`.
    pub fn new(params: &SelfContactParams, radius: f64) -> Self {
        Self {
            radius,
            skip: params.skip_arc_for(radius),
            stiffness: params.stiffness,
            friction: params.friction,
            prefix: Vec::new(),
            hash: SpatialHash::default(),
            scratch: Scratch::default(),
            pairs: Vec::new(),
        }
    }
}

impl Stage for SelfContactPenalty {
    fn name(&self) -> &'static str {
        "self_contact_penalty"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        rest_prefix(&w.rod.rest, &mut self.prefix);
        self.pairs.clear();
        let reach = 2.0 * self.radius;
        pairs_within(&w.rod.x, &self.prefix, self.skip, reach, &mut self.hash, &mut self.scratch, &mut self.pairs);
        w.counters.self_contact_queries += self.scratch.tested() + 1;
        w.self_gap = self.pairs.iter().map(|p| p.distance - 2.0 * self.radius).fold(f64::INFINITY, f64::min);
        w.self_contacts.clear();
        w.self_contacts.extend(self.pairs.iter().copied());
        for p in &self.pairs {
            let (nodes, b) = p.nodes_weights();
            let fn_mag = self.stiffness * (2.0 * self.radius - p.distance);
            let mut f = fn_mag * p.normal;
            if self.friction > 0.0 {
                let v_rel: DVec3 = (0..4).map(|q| b[q] * w.rod.v[nodes[q]]).sum();
                let vt = v_rel - p.normal * p.normal.dot(v_rel);
                let speed = vt.length();
                if speed > 0.0 {
                    // The reduced mass of the pair's relative motion bounds the
                    // force that stops it in one step.
                    let m_eff: f64 = 1.0 / (0..4).map(|q| b[q] * b[q] / w.rod.mass[nodes[q]]).sum::<f64>();
                    let stop = m_eff * speed / w.dt;
                    f -= vt / speed * (self.friction * fn_mag).min(stop);
                }
            }
            for q in 0..4 {
                w.force[nodes[q]] += b[q] * f;
            }
        }
        Ok(())
    }

    /// Evaluated per logged frame, with buffers of its own (`&self`).
    fn potential(&self, w: &RodWorld) -> f64 {
        let mut prefix = Vec::new();
        rest_prefix(&w.rod.rest, &mut prefix);
        let mut pairs = Vec::new();
        let (mut hash, mut scratch) = (SpatialHash::default(), Scratch::default());
        pairs_within(&w.rod.x, &prefix, self.skip, 2.0 * self.radius, &mut hash, &mut scratch, &mut pairs);
        pairs.iter().map(|p| 0.5 * self.stiffness * (2.0 * self.radius - p.distance).powi(2)).sum()
    }
}
