//! Prescribed end motion: a held end (clamped or pinned) translated, and a
//! clamped end turned about its tangent, along a ramp in time.
//!
//! The motion is exact through the constraints, not imposed by penalty
//! springs: the held nodes have zero inverse mass in the projection
//! ([`super::dof::Dof::Fixed`]), so after the Verlet prediction
//! [`PrescribeEnds`] puts them at their prescribed positions at t_{k+1},
//! and the projection, which never moves a fixed node, then finds the
//! inextensible rod with its end exactly there. The velocity update gives
//! the held nodes the secant velocity `(X(t_{k+1}) − X(t_k))/h` of the
//! prescription, the staggered Verlet velocity v_{k+½}.
//!
//! A translation moves both nodes of a clamped end edge by the same
//! vector, so the clamp keeps its tangent; the rotation about that tangent
//! is the clamp angle [`super::state::Clamp::angle`], which the quasistatic
//! twist solve reads at every step.
//!
//! Ramp: `r(u)` for `u = t/T` clamped to [0, 1], either `smooth`
//! (`3u² − 2u³`, zero velocity at both ends of the ramp, so the motion
//! starts and stops without a jerk of the held nodes) or `linear` (`u`, a
//! constant speed, as in PyElastica's helical buckling example).

use super::error::RodError;
use super::stages::Stage;
use super::world::RodWorld;
use crate::math::DVec3;
use serde::{Deserialize, Serialize};

/// Shape of a ramp from 0 to 1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RampShape {
    /// `3u² − 2u³`: starts and ends at rest.
    #[default]
    Smooth,
    /// `u`: constant speed, with a jump of velocity at both ends.
    Linear,
}

/// A ramp `r(t/T)` from 0 at t = 0 to 1 at t = T, held at 1 afterwards.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ramp {
    /// Duration T > 0 \[time\].
    pub time: f64,
    /// Shape.
    pub shape: RampShape,
}

impl Default for Ramp {
    fn default() -> Self {
        Self { time: 1.0, shape: RampShape::Smooth }
    }
}

impl Ramp {
    /// `r(t/T)` ∈ [0, 1].
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        let u = (t / self.time).clamp(0.0, 1.0);
        match self.shape {
            RampShape::Smooth => u * u * (3.0 - 2.0 * u),
            RampShape::Linear => u,
        }
    }
}

/// A held end driven along a straight line: its held nodes at
/// `X(t) = X(0) + r(t) d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndDrive {
    /// Number of held nodes (2 for a clamped end edge, 1 for a pinned node).
    pub held: usize,
    /// Their positions at t = 0, counted from the end of the rod inwards
    /// (node 0, 1 at the start; node n+1, n at the far end).
    pub x0: [DVec3; 2],
    /// Translation reached at the end of the ramp \[length\].
    pub displacement: DVec3,
    /// The ramp.
    pub ramp: Ramp,
}

impl EndDrive {
    /// Position of held node `k` (0: the end node, 1: its neighbour) at time `t`.
    #[inline]
    pub fn position(&self, k: usize, t: f64) -> DVec3 {
        self.x0[k] + self.ramp.value(t) * self.displacement
    }

    /// The second difference `(X(t+h) − 2X(t) + X(t−h))/h²` of the
    /// prescription: the held nodes' acceleration as Verlet sees it.
    #[inline]
    pub fn acceleration(&self, t: f64, h: f64) -> DVec3 {
        let r = |s: f64| self.ramp.value(s);
        (r(t + h) - 2.0 * r(t) + r(t - h)) / (h * h) * self.displacement
    }
}

/// Node index of held node `k` (0: the end node) of the start or far end
/// of a rod with `nodes` nodes.
#[inline]
pub fn held_node(start: bool, k: usize, nodes: usize) -> usize {
    if start { k } else { nodes - 1 - k }
}

/// Moves the driven ends' held nodes to their prescribed positions at
/// `t_{k+1}` after the Verlet prediction. Built only when an end is driven.
#[derive(Debug, Default)]
pub struct PrescribeEnds;

impl Stage for PrescribeEnds {
    fn name(&self) -> &'static str {
        "end_motion"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        let t = w.rod.time + w.dt;
        let nodes = w.rod.nodes();
        for (start, drive) in [(true, w.rod.drive_start), (false, w.rod.drive_end)] {
            let Some(d) = drive else { continue };
            for k in 0..d.held {
                w.rod.x[held_node(start, k, nodes)] = d.position(k, t);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramps_go_from_zero_to_one_and_the_smooth_one_starts_and_ends_at_rest() {
        for shape in [RampShape::Smooth, RampShape::Linear] {
            let r = Ramp { time: 4.0, shape };
            assert_eq!((r.value(-1.0), r.value(0.0), r.value(4.0), r.value(9.0)), (0.0, 0.0, 1.0, 1.0));
            assert!((r.value(2.0) - 0.5).abs() < 1e-15, "{shape:?} is symmetric about T/2");
        }
        let s = Ramp { time: 4.0, shape: RampShape::Smooth };
        let h = 1e-6;
        assert!(s.value(h) / h < 1e-5 && (1.0 - s.value(4.0 - h)) / h < 1e-5, "smooth ramp has zero end slopes");
        // Peak slope 3/(2T) at mid-ramp.
        assert!(((s.value(2.0 + h) - s.value(2.0 - h)) / (2.0 * h) - 1.5 / 4.0).abs() < 1e-8);
    }

    #[test]
    fn drive_acceleration_is_the_second_difference() {
        let d = EndDrive {
            held: 2,
            x0: [DVec3::ZERO, DVec3::X],
            displacement: DVec3::new(0.0, 0.0, -2.0),
            ramp: Ramp { time: 10.0, shape: RampShape::Smooth },
        };
        // r'' = (6 − 12u)/T², u = 0.3: 2.4/100, times d_z = −2.
        let a = d.acceleration(3.0, 1e-3);
        assert!((a.z + 2.0 * 0.024).abs() < 1e-6 && a.x == 0.0, "{a}");
        assert_eq!(d.position(1, 10.0), DVec3::new(1.0, 0.0, -2.0));
    }
}
