//! Projection walls (paper §2.2.4, "set the position equal to the effective
//! maximum radius"): inside the inextensibility projection, a node closer
//! than `r_f` to the wall is moved along the inward normal to distance
//! `r_f`, and may then only slide along the wall; after the step its push
//! and any velocity into the wall are removed (`rod::stages::VelocityUpdate`).
//! The wall does no work.

use super::WallGeometry;
use crate::math::DVec3;
use crate::rod::dof::Dof;
use crate::rod::projection::{ActiveContact, PositionConstraint, Violation};
use crate::rod::stages::WallProjection;
use crate::rod::world::Contact;
use std::sync::Arc;

/// The projection-wall constraint.
pub struct WallProjector {
    wall: Arc<dyn WallGeometry>,
    clearance: f64,
    /// Per node: inward normal and total push this step, if touched.
    touched: Vec<Option<(DVec3, f64)>>,
    queries: u64,
}

impl WallProjector {
    /// A projector keeping nodes `clearance` (the filament radius) inside `wall`.
    pub fn new(wall: Arc<dyn WallGeometry>, clearance: f64) -> Self {
        Self { wall, clearance, touched: Vec::new(), queries: 0 }
    }
}

impl PositionConstraint for WallProjector {
    fn begin(&mut self, _x_start: &[DVec3], y: &[DVec3], _rest: &[f64]) {
        self.touched.clear();
        self.touched.resize(y.len(), None);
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
            if dof[i].is_fixed() || self.wall.surely_clear(*p, self.clearance) {
                continue;
            }
            self.queries += 1;
            let q = self.wall.query(*p);
            let depth = self.clearance - q.distance;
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
                out.push(Contact { node: i, point: y[i] - self.clearance * n, normal: n, depth, force: DVec3::ZERO });
            }
        }
    }

    fn queries(&self) -> u64 {
        self.queries
    }
}
