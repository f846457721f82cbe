//! Film extent (colony mask) and spatially varying Young's modulus.
//!
//! The film exists only where the colony is: outside the mask the modulus
//! drops to `outside_ratio · E` (a small stated stiffness that keeps the
//! plate operator well posed) and no residual strain is imposed by the
//! generators. A soft swollen corona around a harder core (paper §3.3,
//! after Dervaux & Ben Amar's corona instabilities) is a two-step modulus
//! profile. Steps are smoothed with `tanh` so the explicit remainder of the
//! stabilised split stays resolved on the grid.

use super::params::{FilmLayout, PlateParams};
use super::residual::smooth_disc;
use crate::field::Field2;

/// Mask (1 in the colony, 0 outside) and modulus `E(x)` for a layout.
pub fn build_film(p: &PlateParams) -> (Field2, Field2) {
    let (n, dx, e) = (p.n, p.dx, p.young);
    let out = p.outside_ratio;
    match p.layout {
        FilmLayout::Uniform => (Field2::from_fn(n, n, dx, |_, _| 1.0), Field2::from_fn(n, n, dx, |_, _| e)),
        FilmLayout::Disc { radius, edge } => {
            let mask = Field2::from_fn(n, n, dx, |i, j| smooth_disc(n, dx, i, j, radius, edge));
            let young = modulus_from_mask(&mask, e, out);
            (mask, young)
        }
        FilmLayout::Corona { core_radius, radius, edge, corona_ratio } => {
            let mask = Field2::from_fn(n, n, dx, |i, j| smooth_disc(n, dx, i, j, radius, edge));
            let young = Field2::from_fn(n, n, dx, |i, j| {
                let m = mask.get(i, j);
                let core = smooth_disc(n, dx, i, j, core_radius, edge);
                // Inside the colony: corona modulus rising to E in the core.
                let inside = corona_ratio + (1.0 - corona_ratio) * core;
                e * (out + (inside - out) * m)
            });
            (mask, young)
        }
    }
}

/// `E(x) = E (r + (1 − r) m(x))` for mask `m` and outside ratio `r`.
pub fn modulus_from_mask(mask: &Field2, young: f64, outside_ratio: f64) -> Field2 {
    let mut f = mask.clone();
    for v in f.data.iter_mut() {
        *v = young * (outside_ratio + (1.0 - outside_ratio) * v.clamp(0.0, 1.0));
    }
    f
}

/// A footprint with a smooth edge: `½(1 + tanh(s/w))` with `s` the signed
/// Euclidean distance (length units, positive inside) from the cell centre
/// to the footprint's edge, taken half a spacing beyond the last inside
/// centre (so a sharp footprint's `0/1` step is where `s = 0`): for an
/// inside cell `s = d_out − dx/2`, `d_out` the distance to the nearest
/// outside cell centre, and for an outside cell `s = −(d_in − dx/2)`. The
/// profile is the `tanh` of [`FilmLayout::Disc`] (`edge = w`) for a
/// footprint of any shape. `w = 0` gives the sharp `0/1` footprint. The
/// distances are the exact Euclidean distance transform (Felzenszwalb &
/// Huttenlocher 2012; two separable passes of the 1D lower envelope of
/// parabolas), `O(n²)`, not periodic (keep the colony off the edges, as the
/// plate requires). Allocates its result and scratch: call per coupling
/// step, not per plate step.
pub fn smooth_footprint(inside: &[bool], n: usize, dx: f64, w: f64) -> Field2 {
    let mut out = Field2::zeros(n, n, dx);
    if w <= 0.0 {
        for (o, &b) in out.data.iter_mut().zip(inside) {
            *o = if b { 1.0 } else { 0.0 };
        }
        return out;
    }
    let to_out = squared_distance(n, |k| !inside[k]);
    let to_in = squared_distance(n, |k| inside[k]);
    for k in 0..n * n {
        let s = if inside[k] { to_out[k].sqrt() - 0.5 } else { 0.5 - to_in[k].sqrt() };
        out.data[k] = 0.5 * (1.0 + (s * dx / w).tanh());
    }
    out
}

/// Squared Euclidean distance (grid units) from every cell of an `n × n`
/// grid to the nearest cell where `source` holds; `4n²` (beyond any real
/// distance) when there is none.
fn squared_distance(n: usize, source: impl Fn(usize) -> bool) -> Vec<f64> {
    let far = 4.0 * (n * n) as f64;
    let mut d: Vec<f64> = (0..n * n).map(|k| if source(k) { 0.0 } else { far }).collect();
    let (mut f, mut g) = (vec![0.0; n], vec![0.0; n]);
    let (mut v, mut z) = (vec![0usize; n], vec![0.0; n + 1]);
    // Columns (along y), then rows (along x).
    for i in 0..n {
        for j in 0..n {
            f[j] = d[j * n + i];
        }
        lower_envelope(&f, &mut g, &mut v, &mut z);
        for j in 0..n {
            d[j * n + i] = g[j];
        }
    }
    for j in 0..n {
        f.copy_from_slice(&d[j * n..(j + 1) * n]);
        lower_envelope(&f, &mut g, &mut v, &mut z);
        d[j * n..(j + 1) * n].copy_from_slice(&g);
    }
    d.iter_mut().for_each(|x| *x = x.min(far));
    d
}

/// 1D distance transform `g(q) = min_p (q − p)² + f(p)` by the lower
/// envelope of the parabolas rooted at `(p, f(p))` (Felzenszwalb &
/// Huttenlocher); `v`, `z` are scratch of lengths `n` and `n + 1`.
fn lower_envelope(f: &[f64], g: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let sq = |q: usize| (q * q) as f64;
    let cross = |q: usize, p: usize| ((f[q] + sq(q)) - (f[p] + sq(p))) / (2.0 * (q as f64 - p as f64));
    let mut k = 0;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        let mut s = cross(q, v[k]);
        while s <= z[k] {
            k -= 1;
            s = cross(q, v[k]);
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    for (q, gq) in g.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        *gq = (q as f64 - p as f64).powi(2) + f[p];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The distance transform is exact: equal to brute force on random
    /// footprints (and a footprint's tanh profile is ½(1 ± tanh(½dx/w)) on
    /// the cells either side of its edge, 0/1 for w = 0).
    #[test]
    fn footprint_distances_are_exact_and_the_profile_is_the_tanh_of_them() {
        let n = 24;
        for seed in 0..4 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let p = [0.05, 0.3, 0.7, 0.95][seed as usize];
            let inside: Vec<bool> = (0..n * n).map(|_| rng.random_bool(p)).collect();
            let d = squared_distance(n, |k| inside[k]);
            for (k, &dk) in d.iter().enumerate() {
                let (i, j) = ((k % n) as f64, (k / n) as f64);
                let brute = (0..n * n)
                    .filter(|&m| inside[m])
                    .map(|m| ((m % n) as f64 - i).powi(2) + ((m / n) as f64 - j).powi(2))
                    .fold(4.0 * (n * n) as f64, f64::min);
                assert_eq!(dk, brute, "seed {seed}, cell {k}");
            }
        }
        // A square footprint: cells next to its edge, and w = 0.
        let inside: Vec<bool> = (0..n * n).map(|k| (6..18).contains(&(k % n)) && (6..18).contains(&(k / n))).collect();
        let (dx, w) = (0.5, 1.5);
        let m = smooth_footprint(&inside, n, dx, w);
        let edge = 0.5 * (1.0 + (0.5 * dx / w).tanh());
        assert!((m.get(6, 10) - edge).abs() < 1e-15 && (m.get(5, 10) - (1.0 - edge)).abs() < 1e-15);
        assert!((m.get(12, 12) - 0.5 * (1.0 + (5.5 * dx / w).tanh())).abs() < 1e-15);
        let sharp = smooth_footprint(&inside, n, dx, 0.0);
        assert!(sharp.data.iter().zip(&inside).all(|(v, &b)| *v == if b { 1.0 } else { 0.0 }));
    }
}
