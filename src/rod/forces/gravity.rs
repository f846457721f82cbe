//! Uniform body force `m g` on every node (the `gravity` effect).

use crate::math::DVec3;
use crate::rod::error::RodError;
use crate::rod::stages::Stage;
use crate::rod::world::RodWorld;

/// Gravity: force `m g` per node, potential `−m g·x`.
#[derive(Clone, Copy, Debug)]
pub struct Gravity {
    /// Acceleration g [length / time²].
    pub g: DVec3,
}

impl Stage for Gravity {
    fn name(&self) -> &'static str {
        "gravity"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        for (fi, m) in w.force.iter_mut().zip(&w.rod.mass) {
            *fi += *m * self.g;
        }
        Ok(())
    }

    fn potential(&self, w: &RodWorld) -> f64 {
        -w.rod.mass.iter().zip(&w.rod.x).map(|(m, x)| m * self.g.dot(*x)).sum::<f64>()
    }
}
