//! A channel whose fluid domain is a union of axis-aligned boxes (the
//! arms of the corner microchannel), built from parry3d cuboids.
//!
//! For a point inside the union the wall is taken from the box in which the
//! point lies deepest; faces shared between overlapping boxes are then
//! never mistaken for walls. Near a re-entrant (inner) corner edge this
//! measures the distance to the nearer of the two walls meeting there, a
//! lower bound on the distance to the edge itself (at most √2 smaller), so
//! contact is detected slightly early there and never late.

use super::{WallGeometry, WallOutline, WallQuery, from_parry, to_parry};
use glam::DVec3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Cuboid;

struct Part {
    min: DVec3,
    max: DVec3,
    center: DVec3,
    cuboid: Cuboid,
}

impl Part {
    /// Distance from an inside point to the nearest face (negative outside).
    #[inline]
    fn depth(&self, p: DVec3) -> f64 {
        let a = p - self.min;
        let b = self.max - p;
        a.min(b).min_element()
    }
}

/// A union of boxes.
pub struct BoxUnionWall {
    parts: Vec<Part>,
    name: String,
}

impl BoxUnionWall {
    /// Builds the wall from `(min, max)` corners of the boxes whose union is the fluid.
    pub fn new(boxes: &[(DVec3, DVec3)], name: impl Into<String>) -> Self {
        let parts = boxes
            .iter()
            .map(|&(min, max)| {
                let half = 0.5 * (max - min);
                Part { min, max, center: 0.5 * (min + max), cuboid: Cuboid::new(to_parry(half)) }
            })
            .collect();
        Self { parts, name: name.into() }
    }
}

impl WallGeometry for BoxUnionWall {
    fn query(&self, p: DVec3) -> WallQuery {
        let deepest = self.parts.iter().map(|b| (b.depth(p), b)).max_by(|a, b| a.0.total_cmp(&b.0));
        let Some((depth, part)) = deepest else {
            return WallQuery { distance: f64::NEG_INFINITY, point: p, normal: DVec3::Z };
        };
        if depth >= 0.0 {
            let proj =
                from_parry(part.cuboid.project_local_point(to_parry(p - part.center), false).point) + part.center;
            let n = (p - proj).normalize_or(DVec3::Z);
            return WallQuery { distance: depth, point: proj, normal: n };
        }
        // Outside every box: the nearest box surface.
        let mut best = WallQuery { distance: f64::NEG_INFINITY, point: p, normal: DVec3::Z };
        for b in &self.parts {
            let proj = from_parry(b.cuboid.project_local_point(to_parry(p - b.center), true).point) + b.center;
            let d = (proj - p).length();
            if -d > best.distance {
                best = WallQuery { distance: -d, point: proj, normal: (proj - p).normalize_or(DVec3::Z) };
            }
        }
        best
    }

    #[inline]
    fn surely_clear(&self, p: DVec3, margin: f64) -> bool {
        self.parts.iter().any(|b| b.depth(p) > margin)
    }

    fn outline(&self) -> WallOutline {
        WallOutline::Boxes(self.parts.iter().map(|b| (b.min, b.max)).collect())
    }

    fn name(&self) -> &str {
        &self.name
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn l_channel() -> BoxUnionWall {
        // Inlet arm along +x (y in [0, 1]), outlet arm along +y (x in [4, 5]).
        BoxUnionWall::new(
            &[
                (DVec3::new(0.0, 0.0, 0.0), DVec3::new(5.0, 1.0, 1.0)),
                (DVec3::new(4.0, 0.0, 0.0), DVec3::new(5.0, 6.0, 1.0)),
            ],
            "L",
        )
    }

    #[test]
    fn shared_faces_are_not_walls() {
        let w = l_channel();
        // In the corner square, near the inlet arm's top face y = 1 (not a wall
        // there: the outlet arm continues), but 0.3 from the outer wall x = 5.
        let q = w.query(DVec3::new(4.7, 0.95, 0.5));
        assert!((q.distance - 0.3).abs() < 1e-6, "{q:?}");
        assert!((q.normal - DVec3::new(-1.0, 0.0, 0.0)).length() < 1e-6);
    }

    #[test]
    fn outside_points_report_penetration_and_inward_normal() {
        let w = l_channel();
        let q = w.query(DVec3::new(2.0, 1.2, 0.5)); // above the inlet arm
        assert!((q.distance + 0.2).abs() < 1e-6, "{q:?}");
        assert!((q.normal - DVec3::new(0.0, -1.0, 0.0)).length() < 1e-6);
        assert!(w.surely_clear(DVec3::new(2.0, 0.5, 0.5), 0.3));
        assert!(!w.surely_clear(DVec3::new(2.0, 0.9, 0.5), 0.3));
    }
}

#[cfg(test)]
mod corner_channel_tests {
    use super::*;
    use crate::flow::CornerChannel;

    /// The corner microchannel's walls: in the corner square the seam with
    /// the outlet arm is not a wall; the distances are those to the real walls.
    #[test]
    fn corner_channel_walls_are_the_real_walls() {
        let c = CornerChannel { width: 10.0, depth: 5.0, inlet_length: 30.0, outlet_length: 30.0 };
        let w = BoxUnionWall::new(&c.fluid_boxes(), "corner");
        // Corner square, 0.7 below the seam y = 10 (not a wall): the nearest
        // wall is the re-entrant edge x = 30, y = 10 at √(2² + 0.7²) = 2.12;
        // the deepest-box rule reports the lower bound 2.0 (module docs), not 0.7.
        let q = w.query(DVec3::new(32.0, 9.3, 2.5));
        assert!((q.distance - 2.0).abs() < 1e-6, "{q:?}");
        // Just above the seam, in the outlet arm, 2 from the inner wall x = 30.
        let q = w.query(DVec3::new(32.0, 10.3, 2.5));
        assert!((q.distance - 2.0).abs() < 1e-6, "{q:?}");
        assert!((q.normal - DVec3::X).length() < 1e-6);
        // Inlet arm near its inner wall y = 10.
        let q = w.query(DVec3::new(20.0, 9.6, 2.5));
        assert!((q.distance - 0.4).abs() < 1e-6 && (q.normal + DVec3::Y).length() < 1e-6, "{q:?}");
        // Outside, beyond the outer wall x = 40.
        let q = w.query(DVec3::new(40.3, 5.0, 2.5));
        assert!((q.distance + 0.3).abs() < 1e-6 && (q.normal + DVec3::X).length() < 1e-6, "{q:?}");
    }
}
