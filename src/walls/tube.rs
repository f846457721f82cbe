//! An axisymmetric tube along +z, `0 ≤ z ≤ length`, whose radius may vary
//! along it (a smooth stenosis, or the step of a junction/connector, as in
//! the paper's flow circuits, §2.1).
//!
//! The wall is the radius profile `R(z)`, a parry3d `Polyline` in the
//! meridian half-plane `(r, z)`; a 3D point is queried through its
//! meridian coordinates, so the distance is exact (to double precision) for
//! any profile made of straight pieces. Beyond the tube's ends the profile
//! is continued at the end radius, so clamped ends just outside stay
//! confined.

use super::{WallGeometry, WallOutline, WallQuery, from_parry};
use glam::DVec3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Polyline;
use serde::{Deserialize, Serialize};

/// A narrowed section of the tube (`[tube.stenosis]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Stenosis {
    /// Axial position of the narrowest point \[length\].
    pub center: f64,
    /// Half-length of the narrowed section \[length\].
    pub half_length: f64,
    /// Fraction of the radius removed at the narrowest point, in (0, 1).
    pub depth: f64,
    /// Shape: `smooth` (a cos² bump) or `step` (a connector: constant
    /// narrower radius with sharp steps).
    pub shape: StenosisShape,
}

impl Default for Stenosis {
    fn default() -> Self {
        Self { center: 0.5, half_length: 0.1, depth: 0.3, shape: StenosisShape::Smooth }
    }
}

/// Shape of a stenosis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum StenosisShape {
    /// `R(z) = R (1 − depth cos²(π (z − c) / (2 w)))` for |z − c| < w.
    #[default]
    Smooth,
    /// `R(z) = R (1 − depth)` for |z − c| < w, with vertical steps.
    Step,
}

/// Radius profile of a tube.
#[derive(Clone, Debug, PartialEq)]
pub struct TubeProfile {
    /// `(z, R)` points, z increasing.
    pub points: Vec<(f64, f64)>,
}

impl TubeProfile {
    /// A straight tube of radius `r` and length `length`, optionally narrowed.
    pub fn new(radius: f64, length: f64, stenosis: Option<Stenosis>) -> Self {
        let ext = radius.max(0.05 * length);
        let mut points = vec![(-ext, radius)];
        match stenosis {
            None => {}
            Some(s) if s.shape == StenosisShape::Step => {
                let rs = radius * (1.0 - s.depth);
                points.extend([
                    (s.center - s.half_length, radius),
                    (s.center - s.half_length, rs),
                    (s.center + s.half_length, rs),
                    (s.center + s.half_length, radius),
                ]);
            }
            Some(s) => {
                let k = 48;
                for j in 0..=k {
                    let z = s.center - s.half_length + 2.0 * s.half_length * j as f64 / k as f64;
                    let c = (std::f64::consts::FRAC_PI_2 * (z - s.center) / s.half_length).cos();
                    points.push((z, radius * (1.0 - s.depth * c * c)));
                }
            }
        }
        points.push((length + ext, radius));
        Self { points }
    }

    /// Radius at axial position `z` (interpolated; the end radius beyond the ends).
    pub fn radius_at(&self, z: f64) -> f64 {
        let p = &self.points;
        if z <= p[0].0 {
            return p[0].1;
        }
        for w in p.windows(2) {
            let ((z0, r0), (z1, r1)) = (w[0], w[1]);
            if z <= z1 {
                if z1 - z0 <= 0.0 {
                    return r0.min(r1);
                }
                return r0 + (r1 - r0) * (z - z0) / (z1 - z0);
            }
        }
        p[p.len() - 1].1
    }

    /// Smallest radius.
    pub fn min_radius(&self) -> f64 {
        self.points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min)
    }
}

/// A tube wall.
pub struct TubeWall {
    profile: TubeProfile,
    meridian: Polyline,
    min_radius: f64,
    /// Tube length (the fluid spans 0 ≤ z ≤ length).
    pub length: f64,
}

impl TubeWall {
    /// Builds the wall from a radius profile.
    pub fn new(profile: TubeProfile, length: f64) -> Self {
        let verts = profile.points.iter().map(|&(z, r)| parry3d_f64::math::Vector::new(r, z, 0.0)).collect();
        let meridian = Polyline::new(verts, None);
        let min_radius = profile.min_radius();
        Self { profile, meridian, min_radius, length }
    }

    /// The radius profile.
    pub fn profile(&self) -> &TubeProfile {
        &self.profile
    }
}

impl WallGeometry for TubeWall {
    fn query(&self, p: DVec3) -> WallQuery {
        let r = (p.x * p.x + p.y * p.y).sqrt();
        let radial = if r > 1e-300 { DVec3::new(p.x / r, p.y / r, 0.0) } else { DVec3::X };
        let (first, last) = (self.profile.points[0], self.profile.points[self.profile.points.len() - 1]);
        if p.z <= first.0 || p.z >= last.0 {
            // Beyond the meridian polyline the wall is its straight
            // continuation (module docs); the polyline's end vertex is not.
            let rw = if p.z <= first.0 { first.1 } else { last.1 };
            return WallQuery { distance: rw - r, point: radial * rw + DVec3::Z * p.z, normal: -radial };
        }
        let q = parry3d_f64::math::Vector::new(r, p.z, 0.0);
        let proj = from_parry(self.meridian.project_local_point(q, false).point);
        let (rw, zw) = (proj.x, proj.y);
        let inside = r < self.profile.radius_at(p.z);
        let (dr, dz) = (rw - r, zw - p.z);
        let d = (dr * dr + dz * dz).sqrt();
        // Inward normal: from the wall towards the axis side.
        let (nr, nz) = if d > 1e-9 * self.min_radius {
            let s = if inside { -1.0 } else { 1.0 };
            (s * dr / d, s * dz / d)
        } else {
            (-1.0, 0.0)
        };
        WallQuery {
            distance: if inside { d } else { -d },
            point: radial * rw + DVec3::Z * zw,
            normal: (radial * nr + DVec3::Z * nz).normalize_or(-radial),
        }
    }

    #[inline]
    fn surely_clear(&self, p: DVec3, margin: f64) -> bool {
        let lim = self.min_radius - margin;
        lim > 0.0 && p.x * p.x + p.y * p.y < lim * lim
    }

    fn outline(&self) -> WallOutline {
        WallOutline::Tube(self.profile.points.clone())
    }

    fn name(&self) -> &str {
        "tube"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_tube_distance_and_normal() {
        let w = TubeWall::new(TubeProfile::new(2.0, 10.0, None), 10.0);
        let q = w.query(DVec3::new(1.2, 0.9, 3.0)); // r = 1.5
        assert!((q.distance - 0.5).abs() < 1e-6, "{q:?}");
        assert!((q.normal - DVec3::new(-0.8, -0.6, 0.0)).length() < 1e-6);
        assert!((q.point - DVec3::new(1.6, 1.2, 3.0)).length() < 1e-5);
        let out = w.query(DVec3::new(0.0, 2.5, 3.0));
        assert!((out.distance + 0.5).abs() < 1e-6 && (out.normal - DVec3::new(0.0, -1.0, 0.0)).length() < 1e-6);
        assert!(w.surely_clear(DVec3::new(0.5, 0.5, 1.0), 0.2));
        assert!(!w.surely_clear(DVec3::new(1.9, 0.0, 1.0), 0.2));
    }

    /// Far beyond the ends (past the meridian polyline) the wall is still
    /// the cylinder of the end radius.
    #[test]
    fn the_wall_continues_beyond_the_ends() {
        let w = TubeWall::new(TubeProfile::new(1.0, 20.0, None), 20.0);
        for z in [-30.0, -1.5, 21.5, 45.0] {
            let q = w.query(DVec3::new(0.0, 0.9, z));
            assert!((q.distance - 0.1).abs() < 1e-12, "z = {z}: {q:?}");
            assert!(
                (q.normal + DVec3::Y).length() < 1e-12 && (q.point - DVec3::new(0.0, 1.0, z)).length() < 1e-12,
                "{q:?}"
            );
        }
    }

    #[test]
    fn step_junction_has_an_annular_wall() {
        let s = Stenosis { center: 5.0, half_length: 1.0, depth: 0.5, shape: StenosisShape::Step };
        let w = TubeWall::new(TubeProfile::new(2.0, 10.0, Some(s)), 10.0);
        // In the wide part just before the step, at r = 1.5 > 1 (narrow radius):
        // the nearest wall is the annular face at z = 4, 0.1 away, normal −z.
        let q = w.query(DVec3::new(1.5, 0.0, 3.9));
        assert!((q.distance - 0.1).abs() < 1e-5, "{q:?}");
        assert!((q.normal - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-5, "{q:?}");
        // Inside the narrow section the radius is 1.
        let q = w.query(DVec3::new(0.0, 0.7, 5.0));
        assert!((q.distance - 0.3).abs() < 1e-5, "{q:?}");
        assert!((w.profile().radius_at(5.0) - 1.0).abs() < 1e-12);
    }
}
