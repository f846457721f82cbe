//! Geometry of the microchannel with a 90° bend (seed §2.3, Fig. 6): a
//! rectangular section `width × depth`, an inlet arm along +x and an outlet
//! arm along +y.
//!
//! Coordinates (all lengths in the scene's length unit; the seed uses
//! λ = 1 μm), seen from +z:
//!
//! ```text
//!   y
//!   ^            outlet face  y = W + L_out, flow leaves along +y
//!   |          +-------------+
//!   |          |             |
//!   |          | outlet arm  |   L_in ≤ x ≤ L_in + W,  W ≤ y ≤ W + L_out
//!   |  inner   |             |
//!   |  corner  +             |   inner corner: the re-entrant edge x = L_in, y = W
//!   | (L_in, W)|             |
//!   +----------+   corner    |   corner square: L_in ≤ x ≤ L_in + W, 0 ≤ y ≤ W
//!   | inlet arm    square    |   inlet arm:     0 ≤ x ≤ L_in,        0 ≤ y ≤ W
//!   +------------------------+ outer ("opposite") corner: x = L_in + W, y = 0
//!   0 = inlet face x = 0, flow enters along +x                       --> x
//! ```
//!
//! The depth runs along z, `0 ≤ z ≤ H`, with no-slip walls at z = 0 and
//! z = H; the mid-plane of seed Fig. 6a is z = H/2. The flow turns left
//! (counter-clockwise about +z). Walls: y = 0 (outer wall of the inlet arm
//! and corner), x = L_in + W (outer wall of the corner and outlet arm),
//! y = W for x ≤ L_in (inner wall of the inlet arm), x = L_in for y ≥ W
//! (inner wall of the outlet arm), z = 0 and z = H. The inlet face x = 0 and
//! the outlet face y = W + L_out are open.

use crate::check::{Invalid, positive};
use glam::DVec3;

/// Channel with a 90° bend; see the module docs for the coordinate layout.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct CornerChannel {
    /// Channel width W (extent of the section in the plane of the bend), scene length units. Default 100.
    pub width: f64,
    /// Channel depth H (extent along z), scene length units. Default 50.
    pub depth: f64,
    /// Inlet arm length L_in, from the inlet face x = 0 to the inner corner x = L_in;
    /// at least `width`. Default 300.
    pub inlet_length: f64,
    /// Outlet arm length L_out, from the inner corner y = W to the outlet face;
    /// at least `width`. Default 300.
    pub outlet_length: f64,
}

impl Default for CornerChannel {
    fn default() -> Self {
        Self { width: 100.0, depth: 50.0, inlet_length: 300.0, outlet_length: 300.0 }
    }
}

impl CornerChannel {
    /// Checks every length: positive, and arms at least one width long so the
    /// flow at the open faces is fully developed (the solver's outflow and
    /// inflow conditions assume it).
    pub fn validate(&self) -> Result<(), Invalid> {
        positive("width", self.width)?;
        positive("depth", self.depth)?;
        positive("inlet_length", self.inlet_length)?;
        positive("outlet_length", self.outlet_length)?;
        if self.inlet_length < self.width {
            return Err(Invalid::new("inlet_length", self.inlet_length, format!("a length >= width = {}", self.width)));
        }
        if self.outlet_length < self.width {
            return Err(Invalid::new(
                "outlet_length",
                self.outlet_length,
                format!("a length >= width = {}", self.width),
            ));
        }
        Ok(())
    }

    /// The two axis-aligned boxes `(min, max)` whose union is the
    /// fluid: the inlet arm together with the corner square
    /// `[0, L_in + W] × [0, W] × [0, H]`, and the outlet arm
    /// with the corner square, `[L_in, L_in + W] × [0, W + L_out] × [0, H]`.
    /// The two overlap in the corner square so that a point there lies inside
    /// both, and the walls' deepest-box rule never mistakes the seam y = W
    /// for a wall.
    pub fn fluid_boxes(&self) -> [(DVec3, DVec3); 2] {
        let (w, h, li, lo) = (self.width, self.depth, self.inlet_length, self.outlet_length);
        [(DVec3::ZERO, DVec3::new(li + w, w, h)), (DVec3::new(li, 0.0, 0.0), DVec3::new(li + w, w + lo, h))]
    }

    /// Bounding box `(min, max)` of the fluid.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        (DVec3::ZERO, DVec3::new(self.inlet_length + self.width, self.width + self.outlet_length, self.depth))
    }

    /// True when `p` is in the closed fluid region (walls included).
    #[inline]
    pub fn inside(&self, p: DVec3) -> bool {
        let (w, li) = (self.width, self.inlet_length);
        if !(p.z >= 0.0 && p.z <= self.depth && p.x >= 0.0 && p.x <= li + w && p.y >= 0.0) {
            return false;
        }
        p.y <= w || (p.x >= li && p.y <= w + self.outlet_length)
    }

    /// The inner (re-entrant) corner on the mid-plane: `(L_in, W, H/2)`.
    pub fn inner_corner(&self) -> DVec3 {
        DVec3::new(self.inlet_length, self.width, 0.5 * self.depth)
    }

    /// The outer ("opposite") corner on the mid-plane: `(L_in + W, 0, H/2)`.
    pub fn outer_corner(&self) -> DVec3 {
        DVec3::new(self.inlet_length + self.width, 0.0, 0.5 * self.depth)
    }

    /// The corner of the bend opposite `attachment`, on the mid-plane: the
    /// outer corner for a thread attached nearer the inner corner, the inner
    /// corner for one attached nearer the outer corner (seed §2.3: threads
    /// issued past one corner cross the stream to "the opposite corner").
    pub fn opposite_corner(&self, attachment: DVec3) -> DVec3 {
        let (ic, oc) = (self.inner_corner(), self.outer_corner());
        let planar = |c: DVec3| (attachment.x - c.x).hypot(attachment.y - c.y);
        if planar(ic) <= planar(oc) { oc } else { ic }
    }

    /// Closest approach of a filament of radius `radius` to the vertical
    /// corner edge through `corner` (the centreline's planar distance when
    /// it touches): `radius` from the re-entrant inner edge, which the
    /// thread can wrap, `√2 radius` from the outer edge, where it touches
    /// both walls at once.
    pub fn corner_contact_distance(&self, corner: DVec3, radius: f64) -> f64 {
        let ic = self.inner_corner();
        if (corner.x - ic.x).hypot(corner.y - ic.y) < 1e-12 * self.width {
            radius
        } else {
            std::f64::consts::SQRT_2 * radius
        }
    }

    /// The point on the outlet arm's inner wall x = L_in, a distance
    /// `distance` downstream of the inner corner, on the mid-plane:
    /// `(L_in, W + distance, H/2)` (the thread's attachment point).
    pub fn inner_wall_point(&self, distance: f64) -> DVec3 {
        DVec3::new(self.inlet_length, self.width + distance, 0.5 * self.depth)
    }

    /// Centre of the inlet face, `(0, W/2, H/2)`.
    pub fn inlet_center(&self) -> DVec3 {
        DVec3::new(0.0, 0.5 * self.width, 0.5 * self.depth)
    }

    /// Centre of the outlet face, `(L_in + W/2, W + L_out, H/2)`.
    pub fn outlet_center(&self) -> DVec3 {
        DVec3::new(self.inlet_length + 0.5 * self.width, self.width + self.outlet_length, 0.5 * self.depth)
    }

    /// The mid-plane height z = H/2 (seed Fig. 6a).
    pub fn mid_plane_z(&self) -> f64 {
        0.5 * self.depth
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inside_matches_the_union_of_boxes() {
        let c = CornerChannel { width: 1.0, depth: 0.5, inlet_length: 2.0, outlet_length: 1.5 };
        let in_boxes = |p: DVec3| c.fluid_boxes().iter().any(|(lo, hi)| p.cmpge(*lo).all() && p.cmple(*hi).all());
        let mut n_in = 0;
        for i in -2..34 {
            for j in -2..30 {
                for k in -1..7 {
                    let p = DVec3::new(i as f64 * 0.1, j as f64 * 0.1, k as f64 * 0.1) + 1e-3;
                    assert_eq!(c.inside(p), in_boxes(p), "{p}");
                    n_in += c.inside(p) as usize;
                }
            }
        }
        assert!(n_in > 1000);
        assert!(c.inside(c.inner_corner()) && c.inside(c.outer_corner()));
        assert_eq!(c.opposite_corner(c.inner_wall_point(0.5)), c.outer_corner());
        assert_eq!(c.opposite_corner(c.outer_corner() + DVec3::new(0.0, 0.5, 0.0)), c.inner_corner());
        assert!(!c.inside(c.inner_corner() + DVec3::new(-0.01, 0.01, 0.0)));
        assert!(c.inside(c.inner_wall_point(0.1)) && !c.inside(c.inner_wall_point(0.1) - DVec3::X * 0.01));
        assert!(c.inside(c.inlet_center()) && c.inside(c.outlet_center()));
        assert!(!c.inside(c.outlet_center() + DVec3::Y * 1e-9));
        assert_eq!(c.bounds(), (DVec3::ZERO, DVec3::new(3.0, 2.5, 0.5)));
    }

    #[test]
    fn validation() {
        assert!(CornerChannel::default().validate().is_ok());
        let c = CornerChannel { inlet_length: 50.0, ..Default::default() };
        assert_eq!(c.validate().unwrap_err().key, "inlet_length");
        let c = CornerChannel { depth: 0.0, ..Default::default() };
        assert_eq!(c.validate().unwrap_err().key, "depth");
        let t: CornerChannel = serde_json::from_str(r#"{"width": 2.0, "inlet_length": 4.0}"#).unwrap();
        assert_eq!(t.depth, 50.0);
        assert!(serde_json::from_str::<CornerChannel>(r#"{"widht": 2.0}"#).is_err());
    }
}
