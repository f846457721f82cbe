//! Which directions each node may move in: the boundary conditions of the
//! rod as a per-node filter on the inverse mass matrix.
//!
//! Clamped and pinned nodes have zero inverse mass (Goldenthal et al. 2007,
//! §4: "clamped nodes have infinite mass"); a sliding clamp lets its nodes
//! move along one line; a node in contact with a wall during the projection
//! may not move along the wall normal. Because the projection matrix
//! `∇C M⁻¹ ∇Cᵀ` only ever sees `M⁻¹` through these filters, it stays
//! tridiagonal whatever the boundary conditions.

use crate::math::DVec3;

/// The directions a node may move in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dof {
    /// Moves freely.
    Free,
    /// Never moves (clamped or pinned).
    Fixed,
    /// Moves only along the unit direction given (a sliding clamp or roller).
    Line(DVec3),
    /// Moves only in the plane with the unit normal given (wall contact).
    Plane(DVec3),
}

impl Dof {
    /// The filter applied to a vector: `P v`, with `P` the orthogonal
    /// projector onto the allowed directions.
    #[inline]
    pub fn project(self, v: DVec3) -> DVec3 {
        match self {
            Dof::Free => v,
            Dof::Fixed => DVec3::ZERO,
            Dof::Line(a) => a * a.dot(v),
            Dof::Plane(n) => v - n * n.dot(v),
        }
    }

    /// True for a node that cannot move at all.
    #[inline]
    pub fn is_fixed(self) -> bool {
        matches!(self, Dof::Fixed)
    }

    /// This filter combined with a contact of unit normal `n` (a wall, or
    /// another part of the rod): motion along `n` is removed. A free node
    /// may then move in the plane ⟂ n; a node already on a plane ⟂ m moves
    /// along their intersection `m × n` when the two normals differ by more
    /// than [`Dof::DISTINCT_NORMALS`] (a node on a tube wall touching the
    /// next turn of a helix slides along the helix), and stays on its plane
    /// otherwise: the line of two nearly parallel planes is ill-defined and
    /// would make the projection's system singular, and the next correction
    /// of the projection takes up the small second-order violation. A line
    /// filter is kept as it is (a sliding clamp does not touch).
    #[inline]
    pub fn with_contact(self, n: DVec3) -> Dof {
        match self {
            Dof::Free => Dof::Plane(n),
            Dof::Plane(m) => {
                let line = m.cross(n);
                if line.length() > Self::DISTINCT_NORMALS.sin() { Dof::Line(line.normalize()) } else { Dof::Plane(m) }
            }
            other => other,
        }
    }

    /// Angle \[rad\] beyond which two contact normals of a node restrict it
    /// to a line (30°).
    pub const DISTINCT_NORMALS: f64 = std::f64::consts::FRAC_PI_6;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projectors_are_idempotent_and_orthogonal() {
        let v = DVec3::new(0.3, -1.2, 2.0);
        let a = DVec3::new(1.0, 1.0, 0.0).normalize();
        for d in [Dof::Free, Dof::Fixed, Dof::Line(a), Dof::Plane(a)] {
            let p = d.project(v);
            assert!((d.project(p) - p).length() < 1e-15, "{d:?} not idempotent");
            assert!((v - p).dot(p).abs() < 1e-14, "{d:?} not orthogonal");
        }
        assert!(Dof::Line(a).project(v).cross(a).length() < 1e-15);
        assert!(Dof::Plane(a).project(v).dot(a).abs() < 1e-15);
    }

    #[test]
    fn two_contacts_leave_the_line_where_both_planes_meet() {
        let v = DVec3::new(0.3, -1.2, 2.0);
        let d = Dof::Free.with_contact(DVec3::X).with_contact(DVec3::Y);
        let p = d.project(v);
        assert!(p.dot(DVec3::X).abs() < 1e-15 && p.dot(DVec3::Y).abs() < 1e-15 && (p.z - 2.0).abs() < 1e-15, "{d:?}");
        // A second contact along the same normal changes nothing.
        assert_eq!(Dof::Free.with_contact(DVec3::Z).with_contact(-DVec3::Z), Dof::Plane(DVec3::Z));
        assert_eq!(Dof::Fixed.with_contact(DVec3::Z), Dof::Fixed);
    }
}
