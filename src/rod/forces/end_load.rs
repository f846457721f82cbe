//! A constant (dead) point load on one node: the cantilever tip load and
//! the Euler buckling end load (the `end_load` effect).

use crate::math::DVec3;
use crate::rod::error::RodError;
use crate::rod::stages::Stage;
use crate::rod::world::RodWorld;

/// A dead load `F` on a node, potential `−F·x`.
#[derive(Clone, Copy, Debug)]
pub struct EndLoad {
    /// The force \[force\].
    pub force: DVec3,
    /// Node index; negative counts from the end (−1 is the last node).
    pub node: i64,
}

impl EndLoad {
    fn index(&self, nodes: usize) -> usize {
        if self.node < 0 {
            nodes.saturating_sub(self.node.unsigned_abs() as usize)
        } else {
            (self.node as usize).min(nodes - 1)
        }
    }
}

impl Stage for EndLoad {
    fn name(&self) -> &'static str {
        "end_load"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        let i = self.index(w.nodes());
        w.force[i] += self.force;
        Ok(())
    }

    fn potential(&self, w: &RodWorld) -> f64 {
        -self.force.dot(w.rod.x[self.index(w.nodes())])
    }
}
