//! Euclidean distance to the biofilm–air interface for the pushes
//! (`cells.push_paths = "euclidean"`, paper §3.2: the newborn pushes "in the
//! direction of minimum mechanical resistance, that is, the shortest
//! distance to the biofilm–air interface").
//!
//! # Method
//! A *vector-propagation* (feature) transform kept incrementally, after
//! Danielsson (1980) and the dynamic brushfire of Lau, Sprunk & Burgard
//! (2013): every tile of the graph (occupied tiles and the supported empty
//! tiles, the interface; see [`super::automaton`]) stores the offset
//! `s(b) − b` to its nearest interface tile `s(b)` (three 16-bit integers,
//! so no index arithmetic is needed to compare or extend it), whose square
//! is the exact squared Euclidean distance `d²(b) = |b − s(b)|²` in tile
//! units. The field is propagated through the
//! occupied tiles by the ten lattice moves of the chamfer mode (faces and
//! in-plane diagonals): a tile `y` next to a tile `b` takes `s(b)` when
//! `|y − s(b)|²` is smaller than its own and larger than `d²(b)` (the *chain
//! rule*). The propagation runs in order of `d²` (a queue popping
//! `(d², tile)` in increasing order, so ties resolve by tile index and the
//! field is the same for the same colony: `SquareQueue`). Because of the chain rule every tile off the
//! interface has a *parent*, a neighbour with the same `s` and a smaller
//! `d²`, so descending parents reaches `s(b)`: this is the push path.
//!
//! The distances are those of Euclidean straight lines to the nearest
//! interface tile reached through the colony; vector propagation over a
//! finite neighbourhood misses the true nearest tile in rare configurations
//! (Danielsson's errors, a fraction of a tile at worst; the tests measure
//! how often against a brute-force nearest tile) and a path through the
//! colony is longer than the straight line where the colony is not convex.
//!
//! # Push path
//! From the mother `m` with nearest interface tile `s = s(m)` the path steps
//! to a parent each time, the parent nearest the straight segment from `m`
//! to `s` (a digital straight line; exact ties drawn uniformly). It ends on
//! `s` at Euclidean distance `|m − s|`; a mother farther than `max_push`
//! tile lengths is blocked.
//!
//! # Repair after a push
//! A push fills the interface tile `t` and makes the tile above it (when
//! inside the grid) a new interface tile `u`. First `u` is propagated: it
//! takes every tile it is nearer to, those of `t`'s region above `t` among
//! them (for a tile `b` of that region, `|b − u|²` is `|b − t|² + 1 −
//! 2(k_b − k_t)`), so these are written once instead of cleared, re-seeded
//! and then moved to `u`. Then the tiles still with `s = t` are cleared (a flood
//! from `t` over neighbours with `s = t`, which finds all of them because
//! each has a parent chain to `t`); the same pass over each cleared tile's
//! neighbours seeds it from those with another interface tile, which the
//! flood never clears, and the seeds are propagated. Whenever a
//! propagation moves a tile to a nearer interface tile, its old children
//! may lose their only parent: those *orphans* and the tiles that descend
//! from them are cleared, re-seeded and propagated again, until none is
//! left. The field stays up to a horizon of `max_push` tile lengths
//! (beyond it, and for tiles cut off from the interface, no value), like
//! the chamfer field.

use super::colony::Colony;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Largest `horizon²` for which [`SquareQueue`] keeps one bucket per `d²`
/// (a horizon of 256 tiles; beyond it the queue is a binary heap).
const BUCKET_LIMIT: u32 = 1 << 16;

/// Priority queue of `(d², tile)` popping the smallest pair first, as a
/// binary heap of the pairs would (ties by tile index), but with one bucket
/// per integer `d²` up to the horizon (Dial 1969) and a bitmap of the
/// non-empty ones: a push is O(1), a pop finds the next bucket by a
/// bit scan and sorts each bucket once when its turn comes. The
/// propagation pushes only keys above the one popped, so a bucket being
/// popped rarely gains entries (kept sorted when it does). Falls back to
/// the heap for horizons beyond [`BUCKET_LIMIT`], where the buckets would
/// not pay for their memory.
#[derive(Clone, Debug, Default)]
struct SquareQueue {
    /// One bucket per `d²` (empty: heap mode).
    buckets: Vec<Vec<u32>>,
    /// Bit `k` set when bucket `k` is not empty.
    bits: Vec<u64>,
    /// No non-empty bucket below it.
    cur: usize,
    /// The bucket sorted for popping (descending, popped from the end), or `usize::MAX`.
    sorted: usize,
    len: usize,
    heap: BinaryHeap<Reverse<(u32, u32)>>,
}

impl SquareQueue {
    /// Empty, for keys up to `max_key`.
    fn reset(&mut self, max_key: u32) {
        self.heap.clear();
        self.buckets.clear();
        self.bits.clear();
        if max_key <= BUCKET_LIMIT {
            let n = max_key as usize + 1;
            self.buckets.resize_with(n, Vec::new);
            self.bits.resize(n.div_ceil(64), 0);
        }
        (self.cur, self.sorted, self.len) = (0, usize::MAX, 0);
    }

    /// Empties the queue (keeps the buffers).
    fn clear(&mut self) {
        self.heap.clear();
        while self.len > 0 {
            let k = self.next_bucket();
            self.len -= self.buckets[k].len();
            self.buckets[k].clear();
            self.bits[k / 64] &= !(1 << (k % 64));
        }
        (self.cur, self.sorted) = (0, usize::MAX);
    }

    #[inline]
    fn push(&mut self, key: u32, item: u32) {
        if self.buckets.is_empty() {
            self.heap.push(Reverse((key, item)));
            return;
        }
        let k = key as usize;
        let b = &mut self.buckets[k];
        if k == self.sorted {
            // Keep the bucket being popped in descending order.
            let at = b.partition_point(|&x| x > item);
            b.insert(at, item);
        } else {
            b.push(item);
        }
        self.bits[k / 64] |= 1 << (k % 64);
        self.cur = self.cur.min(k);
        self.len += 1;
    }

    /// The lowest non-empty bucket (the queue must not be empty).
    #[inline]
    fn next_bucket(&mut self) -> usize {
        let mut w = self.cur / 64;
        let mut word = self.bits[w] & (!0u64 << (self.cur % 64));
        while word == 0 {
            w += 1;
            word = self.bits[w];
        }
        self.cur = w * 64 + word.trailing_zeros() as usize;
        self.cur
    }

    #[inline]
    fn pop(&mut self) -> Option<(u32, u32)> {
        if self.buckets.is_empty() {
            return self.heap.pop().map(|Reverse(e)| e);
        }
        if self.len == 0 {
            return None;
        }
        let k = self.next_bucket();
        let b = &mut self.buckets[k];
        if self.sorted != k {
            b.sort_unstable_by(|x, y| y.cmp(x));
            self.sorted = k;
        }
        let item = b.pop().expect("a set bit marks a non-empty bucket");
        if b.is_empty() {
            self.bits[k / 64] &= !(1 << (k % 64));
            self.sorted = usize::MAX;
        }
        self.len -= 1;
        Some((k as u32, item))
    }
}

/// No interface tile (outside the graph, cut off, or beyond the horizon).
pub const NONE: u32 = u32::MAX;

/// Offset `s(b) − b` from a tile to its interface tile, in tiles.
type Off = [i16; 3];

/// The offset of a tile without an interface tile.
const NO: Off = [i16::MIN; 3];

/// The ten moves `(di, dj, dk)`, in the order of the chamfer mode.
const MOVES: [[i32; 3]; 10] = [
    [1, 0, 0],
    [-1, 0, 0],
    [0, 1, 0],
    [0, -1, 0],
    [0, 0, 1],
    [0, 0, -1],
    [1, 1, 0],
    [1, -1, 0],
    [-1, 1, 0],
    [-1, -1, 0],
];

/// `|o|²`, `u32::MAX` for [`NO`].
#[inline(always)]
fn norm2(o: Off) -> u32 {
    if o[0] == i16::MIN {
        return u32::MAX;
    }
    let (x, y, z) = (i32::from(o[0]), i32::from(o[1]), i32::from(o[2]));
    (x * x + y * y + z * z) as u32
}

/// `o − m` (the offset a neighbour `b + m` has to the same interface tile).
#[inline(always)]
fn minus(o: Off, m: [i32; 3]) -> Off {
    [(i32::from(o[0]) - m[0]) as i16, (i32::from(o[1]) - m[1]) as i16, (i32::from(o[2]) - m[2]) as i16]
}

/// Nearest interface tile offset per tile, with the scratch of the repairs
/// (no allocation per push once warm).
#[derive(Clone, Debug, Default)]
pub struct EuclidField {
    /// `s(b) − b` per tile ([`NO`] when there is none).
    off: Vec<Off>,
    /// Largest `d²` kept (`max_push²`).
    horizon2: u32,
    heap: SquareQueue,
    /// Cleared tiles of the current repair round.
    affected: Vec<u32>,
    /// Flood stack: `(tile, its offset before clearing)`.
    stack: Vec<(u32, Off)>,
    /// Tiles moved to a nearer interface tile: `(tile, old offset)`.
    switched: Vec<(u32, Off)>,
    orphans: Vec<(u32, Off)>,
    /// Orphan rounds over all repairs (diagnostics for tests).
    pub orphan_rounds: u64,
}

/// `(i, j, k)` of tile `b`.
#[inline(always)]
fn coords(c: &Colony, b: u32) -> [i32; 3] {
    let (nz, nx) = (c.nz as u32, c.nx as u32);
    let col = b / nz;
    [(col % nx) as i32, (col / nx) as i32, (b % nz) as i32]
}

/// Calls `f(z, m)` for the neighbours `z = b + m` of `b` (at `bc`) inside
/// the grid, in [`MOVES`] order.
#[inline(always)]
fn for_moves(c: &Colony, b: u32, bc: [i32; 3], mut f: impl FnMut(u32, [i32; 3])) {
    let (nx, ny, nz) = (c.nx as i32, c.ny as i32, c.nz as i32);
    let (sx, sy) = (nz, nx * nz);
    for m in MOVES {
        let (zi, zj, zk) = (bc[0] + m[0], bc[1] + m[1], bc[2] + m[2]);
        if zi >= 0 && zi < nx && zj >= 0 && zj < ny && zk >= 0 && zk < nz {
            f((b as i32 + m[0] * sx + m[1] * sy + m[2]) as u32, m);
        }
    }
}

/// True when `b` is empty and on the agar or above an occupied tile.
#[inline]
fn supported_empty(c: &Colony, b: usize) -> bool {
    !c.state[b].occupied() && (b.is_multiple_of(c.nz) || c.state[b - 1].occupied())
}

impl EuclidField {
    /// Squared distance from tile `b` to its interface tile (`u32::MAX` without one).
    pub fn squared_distance(&self, b: usize) -> u32 {
        norm2(self.off[b])
    }

    /// The interface tile of tile `b` ([`NONE`] without one).
    pub fn nearest(&self, c: &Colony, b: usize) -> u32 {
        let o = self.off[b];
        if o == NO {
            return NONE;
        }
        let (sx, sy) = (c.nz as i64, (c.nx * c.nz) as i64);
        (b as i64 + i64::from(o[0]) * sx + i64::from(o[1]) * sy + i64::from(o[2])) as u32
    }

    /// Rebuilds the field of `c` up to `horizon` tile lengths (at most 2¹⁵ − 1).
    pub fn rebuild(&mut self, c: &Colony, horizon: usize) {
        let h = horizon.min(i16::MAX as usize) as u32;
        self.horizon2 = h * h;
        let n = c.state.len();
        self.off.clear();
        self.off.resize(n, NO);
        self.heap.reset(self.horizon2);
        for b in 0..n {
            if supported_empty(c, b) {
                self.off[b] = [0; 3];
                let mut next = false;
                for_moves(c, b as u32, coords(c, b as u32), |z, _| next |= c.state[z as usize].occupied());
                if next {
                    self.heap.push(0, b as u32);
                }
            }
        }
        self.propagate(c, false);
    }

    /// Propagates the queued tiles (module docs), recording the tiles that
    /// move to a nearer interface tile when `record`.
    fn propagate(&mut self, c: &Colony, record: bool) {
        while let Some((k, b)) = self.heap.pop() {
            let o = self.off[b as usize];
            if norm2(o) != k {
                continue;
            }
            let (off, switched, h2, heap) = (&mut self.off, &mut self.switched, self.horizon2, &mut self.heap);
            for_moves(c, b, coords(c, b), |y, m| {
                let oy = minus(o, m);
                let cand = norm2(oy);
                let yu = y as usize;
                let old = off[yu];
                if cand > k && cand <= h2 && cand < norm2(old) && c.state[yu].occupied() {
                    if record && old != NO {
                        switched.push((y, old));
                    }
                    off[yu] = oy;
                    heap.push(cand, y);
                }
            });
        }
    }

    /// True when `b` has a parent: a neighbour with its interface tile and
    /// a smaller squared distance.
    fn has_parent(&self, c: &Colony, b: u32) -> bool {
        let o = self.off[b as usize];
        let d = norm2(o);
        let mut found = false;
        for_moves(c, b, coords(c, b), |z, m| {
            let oz = self.off[z as usize];
            found |= oz == minus(o, m) && norm2(oz) < d;
        });
        found
    }

    /// Clears `b` and every tile descending from it: neighbours with the
    /// same interface tile and a larger squared distance, recursively.
    fn clear_from(&mut self, c: &Colony, b: u32) {
        self.stack.push((b, self.off[b as usize]));
        self.off[b as usize] = NO;
        self.affected.push(b);
        while let Some((y, oy)) = self.stack.pop() {
            let dy = norm2(oy);
            let (off, stack, affected) = (&mut self.off, &mut self.stack, &mut self.affected);
            for_moves(c, y, coords(c, y), |z, m| {
                let oz = off[z as usize];
                if oz == minus(oy, m) && norm2(oz) > dy {
                    stack.push((z, oz));
                    off[z as usize] = NO;
                    affected.push(z);
                }
            });
        }
    }

    /// Clears the region of the filled interface tile `t` (every tile whose
    /// interface tile is `t`: a flood from `t` over the neighbours with the
    /// same interface tile, [`Self::clear_from`]) and seeds each cleared
    /// tile from its neighbours with another interface tile, in the same
    /// pass over the neighbours: this flood never clears those, so they are
    /// final seeds, as [`Self::seed_affected`] would take them after the
    /// flood (tiles seeded earlier in the flood count too, as there).
    fn clear_and_seed_region(&mut self, c: &Colony, t: u32) {
        let (off, stack, heap, h2) = (&mut self.off, &mut self.stack, &mut self.heap, self.horizon2);
        stack.push((t, off[t as usize]));
        off[t as usize] = NO;
        while let Some((y, oy)) = stack.pop() {
            let dy = norm2(oy);
            let (mut best, mut bo) = (u32::MAX, NO);
            for_moves(c, y, coords(c, y), |z, m| {
                let oz = off[z as usize];
                if oz == NO {
                    return;
                }
                if oz == minus(oy, m) {
                    // Interface tile t: cleared from here when a child,
                    // else from its own parent.
                    if norm2(oz) > dy {
                        stack.push((z, oz));
                        off[z as usize] = NO;
                    }
                } else {
                    // s − y = (s − z) + (z − y).
                    let oa = minus(oz, [-m[0], -m[1], -m[2]]);
                    let cand = norm2(oa);
                    if cand > norm2(oz) && cand < best {
                        (best, bo) = (cand, oa);
                    }
                }
            });
            if best <= h2 {
                off[y as usize] = bo;
                heap.push(best, y);
            }
        }
    }

    /// Seeds every cleared tile from its best uncleared neighbour.
    fn seed_affected(&mut self, c: &Colony) {
        for q in 0..self.affected.len() {
            let a = self.affected[q];
            let (mut best, mut bo) = (u32::MAX, NO);
            for_moves(c, a, coords(c, a), |z, m| {
                let oz = self.off[z as usize];
                if oz != NO {
                    // s − a = (s − z) + (z − a).
                    let oa = minus(oz, [-m[0], -m[1], -m[2]]);
                    let cand = norm2(oa);
                    if cand > norm2(oz) && cand < best {
                        (best, bo) = (cand, oa);
                    }
                }
            });
            if best <= self.horizon2 && best < norm2(self.off[a as usize]) {
                self.off[a as usize] = bo;
                self.heap.push(best, a);
            }
        }
        self.affected.clear();
    }

    /// Keeps the field after the interface tile `t` became occupied (module docs).
    pub fn repair_after_fill(&mut self, c: &Colony, t: usize) {
        self.heap.clear();
        self.affected.clear();
        self.switched.clear();
        // Decrease first: the tile above t takes every tile it is nearer to,
        // the part of t's region above t among them, so those are written
        // once (module docs).
        if (t % c.nz) + 1 < c.nz {
            let u = t + 1;
            debug_assert!(supported_empty(c, u));
            self.off[u] = [0; 3];
            self.heap.push(0, u as u32);
            self.settle(c);
        }
        // Then the increase: what is left of t's region.
        self.clear_and_seed_region(c, t as u32);
        self.settle(c);
    }

    /// Propagates the queue, then clears and re-solves the orphans of the
    /// tiles that moved to a nearer interface tile, until none is left.
    fn settle(&mut self, c: &Colony) {
        loop {
            self.propagate(c, true);
            // Tiles that moved to a nearer interface tile: their neighbours
            // that descended from them may be left without a parent.
            self.orphans.clear();
            for q in 0..self.switched.len() {
                let (y, oy) = self.switched[q];
                let dy = norm2(oy);
                for_moves(c, y, coords(c, y), |z, m| {
                    let oz = self.off[z as usize];
                    if oz == minus(oy, m) && norm2(oz) > dy {
                        self.orphans.push((z, oz));
                    }
                });
            }
            self.switched.clear();
            let mut any = false;
            for q in 0..self.orphans.len() {
                let (z, oz) = self.orphans[q];
                // Unchanged (not cleared by an earlier orphan) and without a parent.
                if self.off[z as usize] == oz && !self.has_parent(c, z) {
                    self.clear_from(c, z);
                    any = true;
                }
            }
            if !any {
                break;
            }
            self.orphan_rounds += 1;
            self.seed_affected(c);
        }
    }

    /// The push path from `b0` (module docs) into `path` (mother first,
    /// interface tile last); returns `|b0 − s|²`, or `None` when `b0` has no
    /// interface tile within the horizon.
    pub fn path(&self, c: &Colony, b0: usize, rng: &mut ChaCha8Rng, path: &mut Vec<u32>) -> Option<u32> {
        let o0 = self.off[b0];
        if o0 == NO {
            return None;
        }
        let dir = [i64::from(o0[0]), i64::from(o0[1]), i64::from(o0[2])];
        path.clear();
        path.push(b0 as u32);
        let (mut b, mut bc, mut r) = (b0 as u32, coords(c, b0 as u32), [0i64; 3]);
        let mut o = o0;
        while o != [0; 3] {
            let d = norm2(o);
            // Candidates: parents, keyed by |(z − b0) × (s − b0)|² (the
            // squared distance to the segment, times |s − b0|²).
            let mut cand = [(0u32, [0i32; 3]); 10];
            let (mut nc, mut best) = (0usize, i64::MAX);
            for_moves(c, b, bc, |z, m| {
                let oz = self.off[z as usize];
                if oz == minus(o, m) && norm2(oz) < d {
                    let rz = [r[0] + i64::from(m[0]), r[1] + i64::from(m[1]), r[2] + i64::from(m[2])];
                    let x = rz[1] * dir[2] - rz[2] * dir[1];
                    let y = rz[2] * dir[0] - rz[0] * dir[2];
                    let w = rz[0] * dir[1] - rz[1] * dir[0];
                    let offline = x * x + y * y + w * w;
                    if offline < best {
                        (best, nc) = (offline, 0);
                    }
                    if offline == best {
                        cand[nc] = (z, m);
                        nc += 1;
                    }
                }
            });
            debug_assert!(nc > 0, "Euclidean field without a parent at tile {b}");
            if nc == 0 {
                return None;
            }
            let (z, m) = if nc > 1 { cand[rng.random_range(0..nc as u32) as usize] } else { cand[0] };
            (b, o) = (z, minus(o, m));
            bc = [bc[0] + m[0], bc[1] + m[1], bc[2] + m[2]];
            r = [r[0] + i64::from(m[0]), r[1] + i64::from(m[1]), r[2] + i64::from(m[2])];
            path.push(b);
        }
        Some(norm2(o0))
    }
}

#[cfg(test)]
mod tests {
    use super::SquareQueue;
    use rand::{Rng, SeedableRng};
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;

    #[test]
    fn square_queue_pops_like_the_binary_heap_of_the_pairs() {
        // Bucket mode (keys up to 400) and heap mode (keys up to 2¹⁷), with
        // pushes above the popped key (the propagation), occasional pushes
        // at it, batches of arbitrary keys into an empty queue (the seeds)
        // and clears.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for max_key in [400u32, 1 << 17] {
            let mut q = SquareQueue::default();
            q.reset(max_key);
            let mut heap = BinaryHeap::new();
            let mut popped = 0;
            for round in 0..200 {
                if round % 50 == 49 {
                    q.clear();
                    heap.clear();
                }
                for _ in 0..rng.random_range(1..20) {
                    let e = (rng.random_range(0..=max_key), rng.random_range(0..50u32));
                    q.push(e.0, e.1);
                    heap.push(Reverse(e));
                }
                while let Some(e) = q.pop() {
                    assert_eq!(Some(Reverse(e)), heap.pop(), "round {round}");
                    popped += 1;
                    for _ in 0..rng.random_range(0..3) {
                        let k = (e.0 + rng.random_range(0..30)).min(max_key);
                        let f = (k, rng.random_range(0..50u32));
                        q.push(f.0, f.1);
                        heap.push(Reverse(f));
                    }
                    if heap.len() > 300 {
                        break;
                    }
                }
            }
            while let Some(e) = q.pop() {
                assert_eq!(Some(Reverse(e)), heap.pop());
            }
            assert!(heap.is_empty() && popped > 2000, "{popped}");
        }
    }
}
