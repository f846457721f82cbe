//! Cholesky factorisation and solve of a symmetric positive definite
//! banded matrix, O(N p²) for N unknowns and half-bandwidth p: the linear
//! system of the overdamped step ([`super::overdamped`]), N = 3 × nodes,
//! p = 8.

/// A symmetric banded matrix, its lower band stored row by row:
/// `band[i (p + 1) + d] = A[i][i − d]`, `d = 0..=p`. Reused across steps
/// (no allocation once sized).
#[derive(Clone, Debug, Default)]
pub struct BandedSpd {
    n: usize,
    p: usize,
    band: Vec<f64>,
}

/// The matrix is not numerically positive definite: pivot `row` was `pivot`.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("banded Cholesky: pivot {pivot:e} at row {row} is not positive")]
pub struct NotPositiveDefinite {
    /// Row of the failing pivot.
    pub row: usize,
    /// Its value.
    pub pivot: f64,
}

impl BandedSpd {
    /// Zeroes the matrix and sizes it for `n` unknowns, half-bandwidth `p`.
    pub fn reset(&mut self, n: usize, p: usize) {
        self.n = n;
        self.p = p;
        self.band.clear();
        self.band.resize(n * (p + 1), 0.0);
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the matrix has no unknowns.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Adds `v` to `A[i][j]` and (implicitly) `A[j][i]`; `|i − j| ≤ p`.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (r, c) = if i >= j { (i, j) } else { (j, i) };
        debug_assert!(r - c <= self.p, "entry ({i}, {j}) outside the band {}", self.p);
        self.band[r * (self.p + 1) + (r - c)] += v;
    }

    /// Replaces row and column `i` by those of the identity (a held unknown).
    pub fn pin(&mut self, i: usize) {
        let p = self.p;
        for d in 0..=p.min(i) {
            self.band[i * (p + 1) + d] = 0.0;
        }
        for r in i + 1..(i + p + 1).min(self.n) {
            self.band[r * (p + 1) + (r - i)] = 0.0;
        }
        self.band[i * (p + 1)] = 1.0;
    }

    #[inline]
    fn at(&self, r: usize, c: usize) -> f64 {
        self.band[r * (self.p + 1) + (r - c)]
    }

    /// Factorises in place, `A = L Lᵀ` (L stored in the band).
    pub fn factor(&mut self) -> Result<(), NotPositiveDefinite> {
        let p = self.p;
        for i in 0..self.n {
            let lo = i.saturating_sub(p);
            for k in lo..=i {
                let mut s = self.at(i, k);
                for j in lo.max(k.saturating_sub(p))..k {
                    s -= self.at(i, j) * self.at(k, j);
                }
                let v = if k == i {
                    if !(s > 0.0) {
                        return Err(NotPositiveDefinite { row: i, pivot: s });
                    }
                    s.sqrt()
                } else {
                    s / self.at(k, k)
                };
                self.band[i * (p + 1) + (i - k)] = v;
            }
        }
        Ok(())
    }

    /// Solves `L Lᵀ x = b` in place after [`Self::factor`].
    pub fn solve(&self, b: &mut [f64]) {
        let p = self.p;
        for i in 0..self.n {
            let lo = i.saturating_sub(p);
            let s: f64 = (lo..i).zip(&b[lo..i]).map(|(j, bj)| self.at(i, j) * bj).sum();
            b[i] = (b[i] - s) / self.at(i, i);
        }
        for i in (0..self.n).rev() {
            let hi = (i + p + 1).min(self.n);
            let s: f64 = (i + 1..hi).zip(&b[i + 1..hi]).map(|(r, br)| self.at(r, i) * br).sum();
            b[i] = (b[i] - s) / self.at(i, i);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A random SPD banded matrix solved against its dense product.
    #[test]
    #[allow(clippy::needless_range_loop)] // a dense matrix indexed as in the formula
    fn solves_a_random_spd_banded_system_to_round_off() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (n, p) = (40, 8);
        let mut dense = vec![vec![0.0; n]; n];
        let mut m = BandedSpd::default();
        m.reset(n, p);
        for i in 0..n {
            for j in i.saturating_sub(p)..i {
                let v: f64 = rng.random_range(-1.0..1.0);
                dense[i][j] = v;
                dense[j][i] = v;
                m.add(i, j, v);
            }
            // Diagonally dominant: positive definite.
            let d = 2.0 * p as f64 + rng.random::<f64>();
            dense[i][i] = d;
            m.add(i, i, d);
        }
        let x: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut b: Vec<f64> = (0..n).map(|i| (0..n).map(|j| dense[i][j] * x[j]).sum()).collect();
        m.factor().unwrap();
        m.solve(&mut b);
        let err = b.iter().zip(&x).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(err < 1e-13, "max error {err:e}");
    }

    #[test]
    fn a_pinned_unknown_solves_to_its_right_hand_side_and_decouples() {
        let mut m = BandedSpd::default();
        m.reset(3, 1);
        for i in 0..3 {
            m.add(i, i, 2.0);
        }
        m.add(1, 0, -1.0);
        m.add(2, 1, -1.0);
        m.pin(1);
        m.factor().unwrap();
        let mut b = [2.0, 0.0, 4.0];
        m.solve(&mut b);
        for (x, e) in b.iter().zip([1.0, 0.0, 2.0]) {
            assert!((x - e).abs() < 1e-15, "{b:?}");
        }
    }

    #[test]
    fn an_indefinite_matrix_is_reported() {
        let mut m = BandedSpd::default();
        m.reset(2, 1);
        m.add(0, 0, 1.0);
        m.add(1, 1, 1.0);
        m.add(1, 0, 2.0);
        assert!(matches!(m.factor(), Err(NotPositiveDefinite { row: 1, .. })));
    }
}
