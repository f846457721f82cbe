//! A uniform stream `U(x) = U₀` everywhere: the far field of a thread in
//! a wide channel, and the flow of the slender-body closed forms (a thread
//! translating through still fluid is the same problem seen from the thread).

use super::VelocityField;
use glam::DVec3;

/// The same velocity everywhere; `bounds` only sets what is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uniform {
    /// The velocity U₀.
    pub velocity: DVec3,
    /// Box drawn as the fluid `(min, max)`.
    pub extent: (DVec3, DVec3),
}

impl VelocityField for Uniform {
    fn velocity(&self, _p: DVec3) -> DVec3 {
        self.velocity
    }

    fn bounds(&self) -> (DVec3, DVec3) {
        self.extent
    }

    fn inside(&self, _p: DVec3) -> bool {
        true
    }

    fn name(&self) -> &str {
        "uniform"
    }
}
