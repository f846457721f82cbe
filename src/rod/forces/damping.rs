//! Viscous damping `−γ m v` on every node (the `damping` effect), taken
//! implicitly through the world's drag field so that any γ is stable.

use crate::rod::error::RodError;
use crate::rod::stages::Stage;
use crate::rod::world::RodWorld;

/// Isotropic damping with rate γ [1/time]: force `−γ m v`.
#[derive(Clone, Copy, Debug)]
pub struct Damping {
    /// Damping rate γ [1 / time].
    pub rate: f64,
}

impl Stage for Damping {
    fn name(&self) -> &'static str {
        "damping"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        if let Some(d) = &mut w.drag {
            for ((cp, cl), m) in d.c_perp.iter_mut().zip(d.c_par.iter_mut()).zip(&w.rod.mass) {
                *cp += self.rate * m;
                *cl += self.rate * m;
            }
        }
        Ok(())
    }
}
