//! Closest points of two segments in f64 (Ericson, *Real-Time Collision
//! Detection*, 2005, §5.1.9): the narrow phase of self-contact.
//!
//! Segments `P(s) = p0 + s (p1 − p0)` and `Q(t) = q0 + t (q1 − q0)`, `s, t ∈
//! [0, 1]`. The unconstrained minimiser of `|P(s) − Q(t)|²` is clamped to the
//! square, and the other parameter recomputed from the clamped one, which
//! gives the exact closest pair of the segments (unique unless they are
//! parallel; then one of the closest pairs). Everything is in double
//! precision: contact gaps of 1e-9 of the edge length are resolved.

use crate::math::DVec3;

/// The closest points of two segments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoints {
    /// Parameter on the first segment, in [0, 1].
    pub s: f64,
    /// Parameter on the second segment, in [0, 1].
    pub t: f64,
    /// `P(s) − Q(t)`: from the second segment's point to the first's.
    pub delta: DVec3,
}

impl ClosestPoints {
    /// The distance between the segments.
    #[inline]
    pub fn distance(&self) -> f64 {
        self.delta.length()
    }
}

/// Closest points of the segments `[p0, p1]` and `[q0, q1]`.
#[inline]
pub fn closest_points(p0: DVec3, p1: DVec3, q0: DVec3, q1: DVec3) -> ClosestPoints {
    const EPS: f64 = 1e-300;
    let d1 = p1 - p0;
    let d2 = q1 - q0;
    let r = p0 - q0;
    let a = d1.length_squared();
    let e = d2.length_squared();
    let f = d2.dot(r);
    let (s, t) = if a <= EPS && e <= EPS {
        (0.0, 0.0)
    } else if a <= EPS {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= EPS {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            // Parallel segments (denom = 0): any s is a minimiser; take 0.
            let s = if denom > 0.0 { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let t = (b * s + f) / e;
            if t < 0.0 {
                ((-c / a).clamp(0.0, 1.0), 0.0)
            } else if t > 1.0 {
                (((b - c) / a).clamp(0.0, 1.0), 1.0)
            } else {
                (s, t)
            }
        }
    };
    ClosestPoints { s, t, delta: (p0 + d1 * s) - (q0 + d2 * t) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Independent distance: the distance from `P(s)` to the segment Q is
    /// convex in s, so a golden-section search on s finds its minimum.
    fn brute(p0: DVec3, p1: DVec3, q0: DVec3, q1: DVec3) -> f64 {
        let point_seg = |x: DVec3| {
            let d = q1 - q0;
            let t = if d.length_squared() > 0.0 { ((x - q0).dot(d) / d.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
            (q0 + d * t - x).length()
        };
        let f = |s: f64| point_seg(p0 + (p1 - p0) * s);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (0.0, 1.0);
        for _ in 0..200 {
            let (c, d) = (b - g * (b - a), a + g * (b - a));
            if f(c) < f(d) { b = d } else { a = c }
        }
        f(0.5 * (a + b)).min(f(0.0)).min(f(1.0))
    }

    #[test]
    fn crossing_segments_at_a_known_distance() {
        // x axis at z = 0 and y axis at z = 0.3: closest at the origin points.
        let c = closest_points(
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, -2.0, 0.3),
            DVec3::new(0.0, 2.0, 0.3),
        );
        assert!((c.s - 0.5).abs() < 1e-15 && (c.t - 0.5).abs() < 1e-15, "{c:?}");
        assert!((c.delta - DVec3::new(0.0, 0.0, -0.3)).length() < 1e-15);
    }

    #[test]
    fn parallel_endpoint_and_degenerate_cases() {
        // Parallel, overlapping in x, 0.2 apart.
        let c = closest_points(DVec3::ZERO, DVec3::X, DVec3::new(0.5, 0.2, 0.0), DVec3::new(1.5, 0.2, 0.0));
        assert!((c.distance() - 0.2).abs() < 1e-15, "{c:?}");
        // Collinear, end to end with a gap of 0.25.
        let c = closest_points(DVec3::ZERO, DVec3::X, DVec3::new(1.25, 0.0, 0.0), DVec3::new(3.0, 0.0, 0.0));
        assert!((c.distance() - 0.25).abs() < 1e-15 && c.s == 1.0 && c.t == 0.0, "{c:?}");
        // A point against a segment.
        let p = DVec3::new(0.3, 0.4, 0.0);
        let c = closest_points(p, p, DVec3::ZERO, DVec3::X);
        assert!((c.distance() - 0.4).abs() < 1e-15 && (c.t - 0.3).abs() < 1e-15, "{c:?}");
    }

    #[test]
    fn agrees_with_brute_force_on_random_segments_to_double_precision() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut v =
            || DVec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        for _ in 0..300 {
            let (p0, p1, q0, q1) = (v(), v(), v(), v());
            let c = closest_points(p0, p1, q0, q1);
            let b = brute(p0, p1, q0, q1);
            assert!((c.distance() - b).abs() < 1e-12, "{} vs {b}", c.distance());
            // The reported points are on the segments and at that distance.
            assert!((0.0..=1.0).contains(&c.s) && (0.0..=1.0).contains(&c.t));
            let delta = (p0 + (p1 - p0) * c.s) - (q0 + (q1 - q0) * c.t);
            assert!((delta - c.delta).length() < 1e-15);
        }
    }

    #[test]
    fn nearly_touching_capsules_resolve_gaps_far_below_f32_precision() {
        // Two edges 20 length units from the origin, 2 r_f + 1e-9 apart.
        let r = 0.05;
        let gap = 2.0 * r + 1e-9;
        let c = closest_points(
            DVec3::new(20.0, 0.0, 0.0),
            DVec3::new(20.0, 0.0, 0.2),
            DVec3::new(20.0 + gap, -0.1, 0.1),
            DVec3::new(20.0 + gap, 0.1, 0.1),
        );
        assert!((c.distance() - gap).abs() < 1e-14, "{:e}", c.distance() - gap);
    }
}
