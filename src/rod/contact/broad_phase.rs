//! Broad phase of self-contact: the edge pairs that may be within a given
//! distance, in O(n) per query, from a uniform grid over the edge midpoints
//! hashed into a table (Teschner, Heidelberger, Müller, Pomeranets & Gross
//! 2003, "Optimized spatial hashing for collision detection of deformable
//! objects").
//!
//! Two segments of length at most `L` whose distance is below `D` have
//! midpoints closer than `D + L` (each midpoint is within `L/2` of every
//! point of its segment), so with cells of side `D + L` they sit in the
//! same or neighbouring cells: each edge looks at the 27 cells around its
//! own. A pair is reported once, `(i, j)` with `i < j`, unless `skip` says
//! the two edges are too close along the rod to be a contact.

use crate::math::DVec3;

const NONE: u32 = u32::MAX;

/// Reusable buffers of the hashed grid (no allocation once sized).
#[derive(Clone, Debug, Default)]
pub struct SpatialHash {
    head: Vec<u32>,
    next: Vec<u32>,
    cells: Vec<[i64; 3]>,
}

/// Bucket of a cell: the three large primes of Teschner et al. 2003.
#[inline]
fn bucket(c: [i64; 3], mask: usize) -> usize {
    let h = (c[0].wrapping_mul(73_856_093)) ^ (c[1].wrapping_mul(19_349_663)) ^ (c[2].wrapping_mul(83_492_791));
    (h as usize) & mask
}

impl SpatialHash {
    /// Every pair of edges whose midpoints lie in neighbouring cells of side
    /// `cell` (the candidates for a distance below `cell − L_max`), except
    /// those `skip(i, j)` rejects, appended to `out` as `(i, j)`, `i < j`.
    /// `mid` holds the edge midpoints.
    pub fn pairs(
        &mut self,
        mid: &[DVec3],
        cell: f64,
        skip: impl Fn(usize, usize) -> bool,
        out: &mut Vec<(usize, usize)>,
    ) {
        let n = mid.len();
        if n < 2 || !(cell > 0.0) {
            return;
        }
        let size = (2 * n).next_power_of_two();
        let mask = size - 1;
        self.head.clear();
        self.head.resize(size, NONE);
        self.next.clear();
        self.next.resize(n, NONE);
        self.cells.clear();
        let inv = 1.0 / cell;
        for (i, m) in mid.iter().enumerate() {
            let c = [(m.x * inv).floor() as i64, (m.y * inv).floor() as i64, (m.z * inv).floor() as i64];
            self.cells.push(c);
            let b = bucket(c, mask);
            self.next[i] = self.head[b];
            self.head[b] = i as u32;
        }
        for i in 0..n {
            let c = self.cells[i];
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let nc = [c[0] + dx, c[1] + dy, c[2] + dz];
                        let mut j = self.head[bucket(nc, mask)];
                        while j != NONE {
                            let ju = j as usize;
                            // The cell test keeps a pair from being found
                            // twice through two cells sharing a bucket.
                            if ju > i && self.cells[ju] == nc && !skip(i, ju) {
                                out.push((i, ju));
                            }
                            j = self.next[ju];
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn finds_every_pair_within_the_cell_distance_and_each_once() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mid: Vec<DVec3> = (0..400)
            .map(|_| DVec3::new(rng.random_range(0.0..5.0), rng.random_range(-5.0..0.0), rng.random_range(0.0..2.0)))
            .collect();
        let cell = 0.6;
        let mut h = SpatialHash::default();
        let mut got = Vec::new();
        h.pairs(&mid, cell, |i, j| j == i + 1, &mut got);
        let mut sorted = got.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), got.len(), "a pair was reported twice");
        for i in 0..mid.len() {
            for j in i + 2..mid.len() {
                if (mid[i] - mid[j]).length() < cell {
                    assert!(sorted.binary_search(&(i, j)).is_ok(), "missed ({i}, {j})");
                }
            }
        }
        assert!(got.iter().all(|&(i, j)| i < j && j != i + 1), "order or skip rule broken");
    }
}
