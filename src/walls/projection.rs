//! Projection walls (paper §2.2.4, "set the position equal to the effective
//! maximum radius"): inside the inextensibility projection, a node closer
//! than `r_f` to the wall is moved along the inward normal to distance
//! `r_f`, and may then only slide along the wall; after the step its push
//! and any velocity into the wall are removed (`rod::stages::VelocityUpdate`).
//! The wall does no work.
//!
//! Next to a clamp attached on the wall (a thread issued from a wall, seed
//! Fig. 6b) the clearance is filleted ([`RootFillet`]): a node at arc `s`
//! past the attachment is kept `min(r_f, s sin φ)` inside, φ the angle of
//! the clamp's tangent to the wall. The filament's root lies in the wall's
//! contact zone by construction, so its first nodes cannot all be `r_f`
//! away: with edges shorter than `r_f / (1.5 sin φ)` the full clearance
//! would ask the first free node to be farther from the wall than the
//! inextensible edge from the held node allows.

use super::WallGeometry;
use crate::math::DVec3;
use crate::rod::dof::Dof;
use crate::rod::projection::{ActiveContact, PositionConstraint, Violation};
use crate::rod::stages::WallProjection;
use crate::rod::world::Contact;
use std::sync::Arc;

/// The clearance next to a clamp attached on the wall: the straight
/// clamp tangent's own distance from the wall, capped at `r_f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootFillet {
    /// sin φ: the inward wall normal's component along the clamp tangent at
    /// the attachment, in (0, 1].
    pub sin_angle: f64,
}

impl RootFillet {
    /// Clearance at arc `s` past the attachment: `min(r_f, s sin φ)`, 0 behind it.
    #[inline]
    pub fn clearance(&self, radius: f64, s: f64) -> f64 {
        radius.min((s * self.sin_angle).max(0.0))
    }

    /// Arc past the attachment beyond which the full clearance applies, `r_f / sin φ`.
    pub fn length(&self, radius: f64) -> f64 {
        radius / self.sin_angle
    }

    /// Clearances of the leading nodes within the fillet, node `i` at arc
    /// `Σ_{k<i} rest_k − rest_0/2` (node 0 half an edge behind the clamp
    /// point, [`crate::rod::build::build_rod`]); `out` is cleared first and
    /// holds one entry per node up to the first at full clearance.
    pub fn leading_clearances(&self, radius: f64, rest: &[f64], out: &mut Vec<f64>) {
        out.clear();
        let Some(&first) = rest.first() else { return };
        let mut s = -0.5 * first;
        for &l in rest {
            let c = self.clearance(radius, s);
            if c >= radius {
                return;
            }
            out.push(c);
            s += l;
        }
    }
}

/// The projection-wall constraint.
pub struct WallProjector {
    wall: Arc<dyn WallGeometry>,
    clearance: f64,
    root: Option<RootFillet>,
    /// Clearances of the nodes within the root fillet, this step.
    root_clearance: Vec<f64>,
    /// Per node: inward normal and total push this step, if touched.
    touched: Vec<Option<(DVec3, f64)>>,
    queries: u64,
}

impl WallProjector {
    /// A projector keeping nodes `clearance` (the filament radius) inside `wall`.
    pub fn new(wall: Arc<dyn WallGeometry>, clearance: f64) -> Self {
        Self { wall, clearance, root: None, root_clearance: Vec::new(), touched: Vec::new(), queries: 0 }
    }

    /// Fillets the clearance next to the start clamp, attached on the wall.
    pub fn with_root(mut self, root: RootFillet) -> Self {
        self.root = Some(root);
        self
    }

    /// Clearance of node `i` this step.
    #[inline]
    fn clearance_of(&self, i: usize) -> f64 {
        self.root_clearance.get(i).copied().unwrap_or(self.clearance)
    }
}

impl PositionConstraint for WallProjector {
    fn begin(&mut self, _x_start: &[DVec3], y: &[DVec3], rest: &[f64]) {
        self.touched.clear();
        self.touched.resize(y.len(), None);
        if let Some(root) = self.root {
            root.leading_clearances(self.clearance, rest, &mut self.root_clearance);
        }
    }

    fn enforce(
        &mut self,
        y: &mut [DVec3],
        dof: &mut [Dof],
        base: &[Dof],
        _inv_mass: &[f64],
        push: &mut [DVec3],
    ) -> Violation {
        for (i, p) in y.iter_mut().enumerate() {
            self.queries += 1;
            let clearance = self.clearance_of(i);
            if dof[i].is_fixed() || self.wall.surely_clear(*p, clearance) {
                continue;
            }
            self.queries += 1;
            let q = self.wall.query(*p);
            let depth = clearance - q.distance;
            if depth > 0.0 {
                let d = base[i].project(depth * q.normal);
                *p += d;
                push[i] += d;
                dof[i] = dof[i].with_contact(q.normal);
                let total = self.touched[i].map_or(0.0, |t| t.1) + depth;
                self.touched[i] = Some((q.normal, total));
            }
        }
        Violation::NONE
    }

    fn active(&self, out: &mut Vec<ActiveContact>) {
        for (i, t) in self.touched.iter().enumerate() {
            if let Some((n, _)) = *t {
                out.push(ActiveContact {
                    nodes: [i, 0, 0, 0],
                    weights: [1.0, 0.0, 0.0, 0.0],
                    count: 1,
                    normal: n,
                    friction: 0.0,
                });
            }
        }
    }
}

impl WallProjection for WallProjector {
    fn label(&self) -> &'static str {
        "wall_projection"
    }

    fn contacts(&self, y: &[DVec3], out: &mut Vec<Contact>) {
        for (i, t) in self.touched.iter().enumerate() {
            if let Some((n, depth)) = *t {
                out.push(Contact {
                    node: i,
                    point: y[i] - self.clearance_of(i) * n,
                    normal: n,
                    depth,
                    force: DVec3::ZERO,
                });
            }
        }
    }

    fn queries(&self) -> u64 {
        self.queries
    }
}
