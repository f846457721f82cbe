//! Vector types and the small numerical kernels shared by the models.
//!
//! 3-vectors are `glam::DVec3` (f64) everywhere in the physics; rendering
//! converts to f32 only in the logger. Banded systems are solved in O(n)
//! with the Thomas algorithm, never densely.

pub use glam::DVec3;

/// A tridiagonal system `A x = d` with diagonal `diag[i] = A[i][i]`,
/// super-diagonal `upper[i] = A[i][i+1]` and sub-diagonal
/// `lower[i] = A[i+1][i]`, solved in place.
///
/// Scratch storage lives in the struct so that repeated solves inside a time
/// step do not allocate.
#[derive(Clone, Debug, Default)]
pub struct Tridiagonal {
    /// Main diagonal, length m.
    pub diag: Vec<f64>,
    /// Super-diagonal, length m (the last entry is unused).
    pub upper: Vec<f64>,
    /// Sub-diagonal, length m (the last entry is unused).
    pub lower: Vec<f64>,
    /// Right-hand side on input, solution on output, length m.
    pub rhs: Vec<f64>,
    scratch: Vec<f64>,
}

/// The Thomas algorithm met a zero (or non-finite) pivot: the matrix is
/// singular or not diagonally dominant enough for elimination without pivoting.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("tridiagonal solve: pivot {pivot:e} at row {row}")]
pub struct SingularPivot {
    /// Row at which elimination failed.
    pub row: usize,
    /// The offending pivot.
    pub pivot: f64,
}

impl Tridiagonal {
    /// Resizes the system to `m` unknowns (reusing capacity) and zeroes it.
    pub fn reset(&mut self, m: usize) {
        for v in [&mut self.diag, &mut self.upper, &mut self.lower, &mut self.rhs, &mut self.scratch] {
            v.clear();
            v.resize(m, 0.0);
        }
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.diag.len()
    }

    /// True for an empty system.
    pub fn is_empty(&self) -> bool {
        self.diag.is_empty()
    }

    /// Sets the off-diagonal pair `A[i][i+1] = A[i+1][i] = v` (symmetric systems).
    #[inline]
    pub fn set_symmetric_off(&mut self, i: usize, v: f64) {
        self.upper[i] = v;
        self.lower[i] = v;
    }

    /// Solves the system; the solution replaces `rhs`. O(m), no allocation.
    ///
    /// Gaussian elimination without pivoting from both ends at once (a
    /// *twisted* factorisation, "burn at both ends": Golub & Van Loan,
    /// *Matrix Computations*, §4.3.6 for the one-ended Thomas algorithm).
    /// Rows `0..k` are eliminated downwards to `x_i + c_i x_{i+1} = d_i`, rows
    /// `k+1..m` upwards to `x_i + c_i x_{i−1} = d_i`, with `k = m/2`; row `k`
    /// then gives `x_k`, and the back substitution runs outwards. The two
    /// halves are independent chains of one division per row, interleaved
    /// in one loop, so each waits on the other's latency only half as long
    /// as a single sweep down the whole system. As safe as the one-ended
    /// algorithm for the symmetric positive definite and diagonally
    /// dominant systems it is used on; a vanishing pivot is reported, never
    /// divided by.
    pub fn solve(&mut self) -> Result<(), SingularPivot> {
        let m = self.diag.len();
        if m == 0 {
            return Ok(());
        }
        let (u, l, b, d, c) = (&self.upper, &self.lower, &self.diag, &mut self.rhs, &mut self.scratch);
        let check = |row: usize, pivot: f64| {
            if pivot.abs() > f64::MIN_POSITIVE && pivot.is_finite() {
                Ok(())
            } else {
                Err(SingularPivot { row, pivot })
            }
        };
        let k = m / 2;
        let (n_top, n_bottom) = (k, m - 1 - k);
        // (c, d) of the row last eliminated from the top and from the bottom.
        let (mut ct, mut dt, mut cb, mut db) = (0.0, 0.0, 0.0, 0.0);
        for t in 0..n_top {
            let i = t;
            let lo = if i > 0 { l[i - 1] } else { 0.0 };
            let p = b[i] - lo * ct;
            check(i, p)?;
            ct = u[i] / p;
            dt = (d[i] - lo * dt) / p;
            (c[i], d[i]) = (ct, dt);
            if t < n_bottom {
                let j = m - 1 - t;
                let up = if j + 1 < m { u[j] } else { 0.0 };
                let q = b[j] - up * cb;
                check(j, q)?;
                cb = l[j - 1] / q;
                db = (d[j] - up * db) / q;
                (c[j], d[j]) = (cb, db);
            }
        }
        let lo = if k > 0 { l[k - 1] } else { 0.0 };
        let up = if k + 1 < m { u[k] } else { 0.0 };
        let p = b[k] - lo * ct - up * cb;
        check(k, p)?;
        d[k] = (d[k] - lo * dt - up * db) / p;
        let (mut xt, mut xb) = (d[k], d[k]);
        for t in 1..=n_top {
            let i = k - t;
            xt = d[i] - c[i] * xt;
            d[i] = xt;
            if t <= n_bottom {
                let j = k + t;
                xb = d[j] - c[j] * xb;
                d[j] = xb;
            }
        }
        Ok(())
    }
}

/// Parallel transport of `u` from unit vector `a` to unit vector `b`: the
/// rotation about `a × b` that takes `a` to `b` (Bergou et al. 2008, §4.2,
/// the map P_i of the paper's eq. bishopdiscrete).
///
/// Written without trigonometry: with `c = a·b` and `w = a × b`,
/// `P u = c u + w × u + (w·u) w / (1 + c)` (Rodrigues' formula with
/// `sin φ k = w`, `(1 − cos φ) k kᵀ = w wᵀ / (1 + c)`). Returns `None` when
/// `a` and `b` are (nearly) antiparallel, where the rotation axis is
/// undefined: the rod has folded back onto itself.
#[inline]
pub fn parallel_transport(u: DVec3, a: DVec3, b: DVec3) -> Option<DVec3> {
    let c = a.dot(b);
    if c <= -1.0 + 1e-12 {
        return None;
    }
    let w = a.cross(b);
    Some(c * u + w.cross(u) + w * (w.dot(u) / (1.0 + c)))
}

/// Signed angle from `a` to `b` about the axis `t` (all three unit, `a` and
/// `b` perpendicular to `t`), in (−π, π].
#[inline]
pub fn signed_angle(a: DVec3, b: DVec3, t: DVec3) -> f64 {
    t.dot(a.cross(b)).atan2(a.dot(b))
}

/// Wraps an angle difference into (−π, π].
#[inline]
pub fn wrap_angle(mut d: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    d %= TAU;
    if d > PI {
        d -= TAU;
    } else if d <= -PI {
        d += TAU;
    }
    d
}

/// Some unit vector perpendicular to the unit vector `t`.
pub fn any_perpendicular(t: DVec3) -> DVec3 {
    let helper = if t.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    (helper - t * t.dot(helper)).normalize()
}

/// Least-squares slope of `log y` against `log x`: the observed convergence
/// order of an error `y` in a resolution `x`. Points with non-positive
/// values are skipped; `None` if fewer than two remain.
pub fn log_log_slope(x: &[f64], y: &[f64]) -> Option<f64> {
    let pts: Vec<(f64, f64)> =
        x.iter().zip(y).filter(|(a, b)| **a > 0.0 && **b > 0.0).map(|(a, b)| (a.ln(), b.ln())).collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(sx, sy), (a, b)| (sx + a, sy + b));
    let (mx, my) = (sx / n, sy / n);
    let (num, den) =
        pts.iter().fold((0.0, 0.0), |(num, den), (a, b)| (num + (a - mx) * (b - my), den + (a - mx).powi(2)));
    (den > 0.0).then(|| num / den)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thomas_matches_dense_solve() {
        // Diagonally dominant non-symmetric tridiagonal systems against
        // nalgebra's LU, at sizes that put the two-ended elimination's
        // meeting row at both parities and at the ends.
        for m in [1, 2, 3, 4, 7, 8, 33] {
            thomas_matches_dense_solve_at(m);
        }
    }

    fn thomas_matches_dense_solve_at(m: usize) {
        let mut t = Tridiagonal::default();
        t.reset(m);
        let mut dense = nalgebra::DMatrix::<f64>::zeros(m, m);
        for i in 0..m {
            t.diag[i] = 4.0 + i as f64 * 0.3;
            dense[(i, i)] = t.diag[i];
            if i + 1 < m {
                t.upper[i] = -1.0 + 0.1 * i as f64;
                t.lower[i] = 0.5 - 0.2 * i as f64;
                dense[(i, i + 1)] = t.upper[i];
                dense[(i + 1, i)] = t.lower[i];
            }
            t.rhs[i] = (i as f64).sin() + 0.5;
        }
        let (diag, upper, lower) = (t.diag.clone(), t.upper.clone(), t.lower.clone());
        let b = nalgebra::DVector::from_vec(t.rhs.clone());
        let x = dense.lu().solve(&b).expect("dense solve");
        t.solve().expect("thomas");
        for i in 0..m {
            assert!((t.rhs[i] - x[i]).abs() < 1e-14, "m = {m}, row {i}: {} vs {}", t.rhs[i], x[i]);
        }
        assert!(t.diag == diag && t.upper == upper && t.lower == lower, "m = {m}: the matrix changed");
    }

    #[test]
    fn thomas_reports_singular_pivot() {
        let mut t = Tridiagonal::default();
        t.reset(2);
        t.diag.copy_from_slice(&[1.0, 1.0]);
        t.set_symmetric_off(0, 1.0); // [[1,1],[1,1]] is singular
        let err = t.solve().unwrap_err();
        assert_eq!(err.row, 1);
    }

    #[test]
    fn parallel_transport_rotates_a_to_b_and_preserves_angles() {
        let a = DVec3::new(1.0, 2.0, 0.5).normalize();
        let b = DVec3::new(-0.3, 1.0, 2.0).normalize();
        assert!((parallel_transport(a, a, b).unwrap() - b).length() < 1e-14);
        let axis = a.cross(b).normalize();
        assert!((parallel_transport(axis, a, b).unwrap() - axis).length() < 1e-14);
        let u = any_perpendicular(a);
        let pu = parallel_transport(u, a, b).unwrap();
        assert!(pu.dot(b).abs() < 1e-14 && (pu.length() - 1.0).abs() < 1e-14);
        assert!(parallel_transport(u, a, -a).is_none());
    }

    #[test]
    fn signed_angle_and_wrap() {
        let t = DVec3::Z;
        let a = DVec3::X;
        let b = DVec3::new(0.0, 1.0, 0.0);
        assert!((signed_angle(a, b, t) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((signed_angle(b, a, t) + std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((wrap_angle(3.0 * std::f64::consts::PI) - std::f64::consts::PI).abs() < 1e-12);
        assert!((wrap_angle(-0.25) + 0.25).abs() < 1e-15);
    }

    #[test]
    fn slope_of_a_power_law() {
        let x = [10.0, 20.0, 40.0, 80.0];
        let y: Vec<f64> = x.iter().map(|v: &f64| 3.0 * v.powf(-2.0)).collect();
        assert!((log_log_slope(&x, &y).unwrap() + 2.0).abs() < 1e-12);
    }
}
