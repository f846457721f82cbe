//! Synthetic test images shared by the tests of this module and the TV study.

use crate::field::Field2;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// A clean piecewise-constant image and a noisy copy.
pub struct Synthetic {
    /// The image without noise.
    pub clean: Field2,
    /// The image with noise.
    pub noisy: Field2,
    /// First column and row of the square.
    pub lo: usize,
    /// One past the last column and row of the square (`lo..hi`).
    pub hi: usize,
}

impl Synthetic {
    /// `n × n` image: 1 on a centred `side × side` square, 0 elsewhere, plus
    /// Gaussian noise of standard deviation `sigma` (ChaCha8, `seed`).
    pub fn square(n: usize, side: usize, sigma: f64, seed: u64) -> Self {
        let lo = (n - side) / 2;
        let hi = lo + side;
        let inside = |k: usize| (lo..hi).contains(&k);
        let clean = Field2::from_fn(n, n, 1.0, |i, j| if inside(i) && inside(j) { 1.0 } else { 0.0 });
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let normal = Normal::new(0.0, sigma).unwrap();
        let mut noisy = clean.clone();
        for v in &mut noisy.data {
            *v += normal.sample(&mut rng);
        }
        Self { clean, noisy, lo, hi }
    }

    /// Mean one-pixel jump `u(inside) − u(outside)` across the four edges of
    /// the square, over the middle half of each edge (away from corners,
    /// which TV rounds). It is 1 for the clean image.
    pub fn edge_jump(&self, u: &Field2) -> f64 {
        let (lo, hi) = (self.lo, self.hi);
        let q = (hi - lo) / 4;
        let mut sum = 0.0;
        let mut count = 0;
        for k in lo + q..hi - q {
            sum += u.get(lo, k) - u.get(lo - 1, k); // left edge
            sum += u.get(hi - 1, k) - u.get(hi, k); // right edge
            sum += u.get(k, lo) - u.get(k, lo - 1); // top edge
            sum += u.get(k, hi - 1) - u.get(k, hi); // bottom edge
            count += 4;
        }
        sum / count as f64
    }
}

/// RMS difference of two fields of the same shape.
pub fn rms(a: &Field2, b: &Field2) -> f64 {
    a.rms_diff(b)
}
