//! The automaton rules (paper §3.2, after Hermanowicz 2001): reabsorption of
//! dead cells, death with `P_w = c_w/(c_w + a_w)` (eq. `pdead`), division
//! with `P_d = c_n/(c_n + a_n)` (eq. `pdiv`) and the push of the newborn
//! "in the direction of minimum mechanical resistance, that is, the shortest
//! distance to the biofilm–air interface".
//!
//! # Push
//! The interface is the set of *supported* empty tiles (on the agar, or
//! above an occupied tile): the colony never overhangs, so these are the
//! empty tiles a cell can move into. Paths run through occupied tiles (any
//! state) by lattice moves ([`PushPaths`]): the six face moves, and by
//! default also the four in-plane diagonals, with chamfer lengths [`UNIT`]
//! and [`DIAGONAL`] (1 and 7/5 tile lengths), so that the "shortest
//! distance to the interface" is close to Euclidean in the plane (within
//! −1.0/+7.7%) instead of the L1 distance of face moves, which grows a disc
//! colony into a diamond. The newborn displaces the cells along a shortest
//! such path from its mother to the interface: the chain is shifted one
//! tile towards the free tile, and the newborn takes the tile next to its
//! mother. Every shift of a tile from `p` to a neighbour adds the lattice
//! step (±1 per coordinate) to the raw growth vector `w` at `p` ("adding ±1
//! cumulatively for each tile shifted"). A division whose shortest path is
//! longer than `max_push` tile lengths is blocked.
//!
//! With [`PushPaths::Euclidean`] the distance is the straight-line
//! distance to the nearest interface tile and the path a digital straight
//! line to it, from a field kept in [`super::euclid`]; the chamfer field
//! below is then not built. The chain shift and the growth vector are the
//! same.
//!
//! ## Distance field
//! Instead of a search per division (which floods the whole capped interior
//! once columns reach `nz`, O(R²·nz) per division), the automaton keeps the
//! exact distance `d(b)` of every occupied tile to the interface: `d = 0` on
//! supported empty tiles, `d(b) = min (d(z) + |move|)` over the occupied or
//! interface neighbours `z`, ∞ for other empty tiles (not part of the
//! graph). It is built once per division stage by a multi-source Dijkstra on
//! a bucket queue (small integer lengths: O(tiles); [`super::bucket_queue`]).
//! A push from a mother at distance `L` walks down the field: from a tile at
//! distance `d` to a neighbour `z` with `d(z) + |move| = d`, chosen uniformly
//! among those (ties broken randomly, drawn only when there is a choice),
//! reaching the interface with length exactly `L`: a shortest path by
//! construction.
//!
//! The field stays exact because a push changes the graph in two known
//! places only: the free tile `t` it ends on becomes occupied (it stops
//! being a source), and the tile above `t` (if inside the grid) becomes a
//! new supported empty tile; the chain shift leaves the occupied set
//! otherwise unchanged, and deaths or reabsorption never change it. After
//! each push:
//! 1. *Increase* (`t` is no longer a source): the tiles whose every shortest
//!    path runs through `t` are found from `t` in order of distance (a tile
//!    is affected when none of its parents, the neighbours `z` with
//!    `d(z) + |move| = d`, is left unaffected; parents are nearer, so the
//!    test is final when the tile is popped). The other tiles keep an
//!    unaffected chain to a source, so their distance cannot change. The
//!    affected tiles are re-solved by a Dijkstra seeded from their
//!    unaffected neighbours (the sorted seeds merged with the bucket queue).
//! 2. *Decrease* (the tile above `t` becomes a source): a Dijkstra from it
//!    lowers every distance it improves, and stops where it does not.
//!
//! Both repairs touch only the tiles whose distance changes (and their
//! neighbours), so a push costs O(its path + the changed region) instead of
//! O(area flooded). Tests compare the field with a rebuild and the path
//! lengths with a plain per-division Dijkstra after many pushes in a row.
//!
//! The field is kept only up to a *horizon* of `max_push` tile lengths:
//! tiles farther from the interface get [`FAR`], like tiles cut off from it,
//! and every Dijkstra stops there. Nothing a push reads changes: a mother
//! beyond the horizon is blocked either way, and a walk from within it only
//! visits nearer tiles, whose distances a path through farther tiles can
//! never shorten. So the colony is the same, draw for draw, while the
//! repairs no longer chase changes through a deep capped interior, and the
//! distances fit in 16 bits ([`Distance`]; `max_push` ≤ [`MAX_HORIZON`]).
//! During the increase repair the affected tiles are marked by the top bit
//! of their stored distance rather than in a separate array.
//!
//! The field belongs to the colony it was built for; [`Automaton::push`]
//! rebuilds it when the tile or cell count does not match (other changes to
//! the occupied set must be followed by [`Automaton::rebuild_field`]).
//!
//! # Order within a step
//! Reabsorption (cells that died in the previous step: with at least `m` live
//! face neighbours the tile becomes a newborn, else necrotic), then death
//! (every live cell independently, with `c_w` at its tile), then division
//! (the cells alive at the start of the stage, in a random order, each with
//! `c_n` at its current tile, which may have changed by earlier pushes;
//! newborns of this step do not divide again). Concentrations are those of
//! the quasi-steady solve at the start of the step; tiles that were empty
//! then carry the value extrapolated from below (see [`super::diffusion`]).
//!
//! Not modelled: cell differentiation, matrix production, dynamic energy
//! budgets, mechanical resistance beyond path length.

use super::bucket_queue::BucketQueue;
use super::colony::{CellState, Colony};
use super::euclid::EuclidField;
use super::params::PushPaths;
use rand::Rng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepCounts {
    /// Successful divisions (each adds one occupied tile).
    pub divisions: usize,
    /// Divisions with no free tile within `max_push`.
    pub blocked: usize,
    /// Live cells that died.
    pub deaths: usize,
    /// Dead cells replaced by a newborn.
    pub reabsorbed: usize,
    /// Dead cells that became necrotic.
    pub necrotized: usize,
    /// Tiles shifted in all pushes (including the newborn's placement).
    pub shifts: usize,
    /// Total length of all push paths, in chamfer units ([`UNIT`] per tile
    /// length).
    pub path_length: u64,
}

/// A concentration field on the diffusion grid, read at biofilm tiles.
#[derive(Clone, Copy, Debug)]
pub struct TileField<'a> {
    /// Values, layout of [`super::diffusion::Chemistry`].
    pub data: &'a [f64],
    /// Agar layers.
    pub nz_agar: usize,
    /// Biofilm layers.
    pub nz: usize,
}

impl TileField<'_> {
    /// Value at biofilm tile `b`.
    #[inline]
    pub fn at(&self, b: usize) -> f64 {
        self.data[(b / self.nz) * (self.nz_agar + self.nz) + self.nz_agar + b % self.nz]
    }
}

/// Rule constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rules {
    /// `a_n` of eq. `pdiv`.
    pub a_n: f64,
    /// `a_w` of eq. `pdead`.
    pub a_w: f64,
    /// Live neighbours needed for reabsorption.
    pub m: usize,
    /// Longest push searched (tile lengths).
    pub max_push: usize,
    /// Lattice moves of the push.
    pub paths: PushPaths,
}

/// A distance in the field, in chamfer units.
pub type Distance = u16;

/// Distance of a tile outside the graph (unsupported empty), not connected
/// to the interface, or beyond the field's horizon.
pub const FAR: Distance = Distance::MAX;

/// Set on a stored distance while a repair holds the tile in its affected
/// set; distances inside the horizon stay below it.
const AFFECTED: Distance = 1 << (Distance::BITS - 1);

/// Longest horizon in tile lengths (distances stay below the affected-mark bit).
pub const MAX_HORIZON: usize = (AFFECTED as usize - 1 - DIAGONAL as usize) / UNIT as usize;

/// Chamfer length of one tile step along an axis; an in-plane diagonal step
/// is [`DIAGONAL`]. Distances in the field are in these units.
pub const UNIT: u32 = 5;

/// Chamfer length of an in-plane diagonal step (√2 ≈ 7/5).
pub const DIAGONAL: u32 = 7;

/// A lattice move `(di, dj, dk, length)`.
type Move = (i32, i32, i32, u32);

const FACE_MOVES: [Move; 6] =
    [(1, 0, 0, UNIT), (-1, 0, 0, UNIT), (0, 1, 0, UNIT), (0, -1, 0, UNIT), (0, 0, 1, UNIT), (0, 0, -1, UNIT)];

const ISOTROPIC_MOVES: [Move; 10] = [
    (1, 0, 0, UNIT),
    (-1, 0, 0, UNIT),
    (0, 1, 0, UNIT),
    (0, -1, 0, UNIT),
    (0, 0, 1, UNIT),
    (0, 0, -1, UNIT),
    (1, 1, 0, DIAGONAL),
    (1, -1, 0, DIAGONAL),
    (-1, 1, 0, DIAGONAL),
    (-1, -1, 0, DIAGONAL),
];

/// The moves of `paths`.
pub fn moves(paths: PushPaths) -> &'static [Move] {
    match paths {
        PushPaths::Isotropic | PushPaths::Euclidean => &ISOTROPIC_MOVES,
        PushPaths::Faces => &FACE_MOVES,
    }
}

/// Calls `f(z, |move|)` for the neighbours `z` of tile `b` inside the grid,
/// in the order of [`ISOTROPIC_MOVES`] (its first six, the face moves, when
/// `diagonals` is false), until `f` returns true; returns whether it did.
/// The order matters: a push draws among its candidate moves in it.
#[inline(always)]
fn any_neighbour(c: &Colony, b: usize, diagonals: bool, mut f: impl FnMut(usize, u32) -> bool) -> bool {
    // Tile indices fit in u32 (validated), and 32-bit division is the cheaper one.
    let (nz, nx) = (c.nz as u32, c.nx as u32);
    let col = b as u32 / nz;
    let (i, j, k) = (col % nx, col / nx, b as u32 % nz);
    let (sx, sy) = (c.nz, c.nx * c.nz);
    let (xl, xh, yl, yh) = (i > 0, i + 1 < nx, j > 0, j + 1 < c.ny as u32);
    if (xh && f(b + sx, UNIT))
        || (xl && f(b - sx, UNIT))
        || (yh && f(b + sy, UNIT))
        || (yl && f(b - sy, UNIT))
        || (k + 1 < nz && f(b + 1, UNIT))
        || (k > 0 && f(b - 1, UNIT))
    {
        return true;
    }
    diagonals
        && ((xh && yh && f(b + sx + sy, DIAGONAL))
            || (xh && yl && f(b + sx - sy, DIAGONAL))
            || (xl && yh && f(b - sx + sy, DIAGONAL))
            || (xl && yl && f(b - sx - sy, DIAGONAL)))
}

/// Calls `f(z, |move|)` for every neighbour of `b` ([`any_neighbour`]'s order).
#[inline(always)]
pub(super) fn for_neighbours(c: &Colony, b: usize, diagonals: bool, mut f: impl FnMut(usize, u32)) {
    any_neighbour(c, b, diagonals, |z, w| {
        f(z, w);
        false
    });
}

/// Scratch for the rules (no allocation per division).
#[derive(Clone, Debug, Default)]
pub struct Automaton {
    /// Pushes may use the in-plane diagonal moves ([`PushPaths::Isotropic`]).
    diagonals: bool,
    /// The Euclidean field that replaces `dist` with [`PushPaths::Euclidean`].
    euclid: Option<EuclidField>,
    /// Distance to the interface per tile, in chamfer units, up to
    /// `horizon` ([`FAR`] beyond; module docs). During a repair the tiles of
    /// the affected set carry the [`AFFECTED`] bit.
    dist: Vec<Distance>,
    /// Longest distance kept in `dist` (chamfer units).
    horizon: u32,
    /// `(tiles, cells)` of the colony `dist` was built for.
    built_for: Option<(usize, usize)>,
    affected: Vec<u32>,
    queue: BucketQueue,
    seeds: Vec<(u32, u32)>,
    path: Vec<u32>,
    order: Vec<u32>,
    list: Vec<u32>,
}

/// `horizon` tile lengths in chamfer units (at most [`MAX_HORIZON`]).
fn horizon_units(horizon: usize) -> u32 {
    (horizon.min(MAX_HORIZON) as u32) * UNIT
}

/// True when `b` is empty and on the agar or above an occupied tile.
#[inline]
fn supported_empty(c: &Colony, b: usize) -> bool {
    !c.state[b].occupied() && (b.is_multiple_of(c.nz) || c.state[b - 1].occupied())
}

impl Automaton {
    /// Scratch sized for `colony`, pushing along `paths`.
    pub fn new(colony: &Colony, paths: PushPaths) -> Self {
        let n = colony.state.len();
        match paths {
            PushPaths::Euclidean => Self { diagonals: true, euclid: Some(EuclidField::default()), ..Self::default() },
            _ => Self { diagonals: paths == PushPaths::Isotropic, dist: vec![FAR; n], ..Self::default() },
        }
    }

    /// Reabsorption: each dead cell with ≥ `m` live face neighbours becomes a
    /// newborn (alive, same tile, no shift), the others become necrotic.
    /// Decided on the states at the start of the stage.
    pub fn reabsorb(&mut self, c: &mut Colony, rules: &Rules, counts: &mut StepCounts) {
        self.list.clear();
        for b in 0..c.state.len() {
            if c.state[b] == CellState::Dead {
                self.list.push(b as u32);
            }
        }
        // Decide first, then apply, so the order of tiles does not matter.
        let mut keep = 0;
        for q in 0..self.list.len() {
            let b = self.list[q] as usize;
            if live_neighbours(c, b) >= rules.m {
                self.list[keep] = b as u32;
                keep += 1;
            } else {
                c.state[b] = CellState::Necrotic;
                counts.necrotized += 1;
            }
        }
        for &b in &self.list[..keep] {
            c.state[b as usize] = CellState::Alive;
        }
        counts.reabsorbed += keep;
    }

    /// Death: every live cell dies with `P_w = c_w/(c_w + a_w)` (eq. `pdead`).
    pub fn death(
        &mut self,
        c: &mut Colony,
        c_w: TileField,
        rules: &Rules,
        rng: &mut ChaCha8Rng,
        counts: &mut StepCounts,
    ) {
        for b in 0..c.state.len() {
            if c.state[b] == CellState::Alive {
                let cw = c_w.at(b).max(0.0);
                let p = cw / (cw + rules.a_w);
                if rng.random::<f64>() < p {
                    c.state[b] = CellState::Dead;
                    counts.deaths += 1;
                }
            }
        }
    }

    /// Division: the cells alive now, in random order, divide with
    /// `P_d = c_n/(c_n + a_n)` (eq. `pdiv`) and push (module docs).
    pub fn division(
        &mut self,
        c: &mut Colony,
        c_n: TileField,
        rules: &Rules,
        rng: &mut ChaCha8Rng,
        counts: &mut StepCounts,
    ) {
        // Earlier stages (or the caller) may have changed the tiles.
        self.rebuild_field(c, rules.max_push);
        self.order.clear();
        for (id, &b) in c.pos.iter().enumerate() {
            if c.state[b as usize] == CellState::Alive {
                self.order.push(id as u32);
            }
        }
        self.order.shuffle(rng);
        for q in 0..self.order.len() {
            let b = c.pos[self.order[q] as usize] as usize;
            let cn = c_n.at(b).max(0.0);
            let p = cn / (cn + rules.a_n);
            if rng.random::<f64>() < p {
                if self.push(c, b, rules.max_push, rng, counts) {
                    counts.divisions += 1;
                } else {
                    counts.blocked += 1;
                }
            }
        }
    }

    /// Distance of every tile to the interface in chamfer units ([`UNIT`]
    /// per tile length; [`FAR`] for tiles outside the graph, cut off from
    /// the interface or farther than [`Automaton::horizon`]), as kept for
    /// the colony last pushed or rebuilt. Empty with [`PushPaths::Euclidean`]
    /// (see [`Automaton::euclidean_field`]).
    pub fn interface_distance(&self) -> &[Distance] {
        &self.dist
    }

    /// The Euclidean field ([`PushPaths::Euclidean`] only).
    pub fn euclidean_field(&self) -> Option<&EuclidField> {
        self.euclid.as_ref()
    }

    /// Longest distance the field keeps, in tile lengths.
    pub fn horizon(&self) -> usize {
        (self.horizon / UNIT) as usize
    }

    /// Rebuilds the distance field of `c` up to `horizon` tile lengths by a
    /// multi-source Dijkstra (bucket queue, O(tiles within the horizon))
    /// from all supported empty tiles through occupied tiles.
    pub fn rebuild_field(&mut self, c: &Colony, horizon: usize) {
        self.horizon = horizon_units(horizon);
        let n = c.state.len();
        if let Some(e) = &mut self.euclid {
            e.rebuild(c, horizon.min(MAX_HORIZON));
            self.built_for = Some((n, c.pos.len()));
            return;
        }
        self.dist.clear();
        self.dist.resize(n, FAR);
        self.queue.clear();
        for b in 0..n {
            if supported_empty(c, b) {
                self.dist[b] = 0;
                self.queue.push(0, b as u32);
            }
        }
        self.relax_queue(c);
        self.built_for = Some((n, c.pos.len()));
    }

    /// Dijkstra through occupied tiles from the queued entries, lowering
    /// distances that improve (entries are `(distance when queued, tile)`).
    fn relax_queue(&mut self, c: &Colony) {
        while let Some((d, b)) = self.queue.pop() {
            if u32::from(self.dist[b as usize]) != d {
                continue; // lowered again after it was queued
            }
            self.relax_from(c, b as usize, d);
        }
    }

    /// Lowers the occupied neighbours of `b` (at distance `d`) that improve
    /// through it, up to the horizon, and queues them.
    #[inline]
    fn relax_from(&mut self, c: &Colony, b: usize, d: u32) {
        let (dist, queue, horizon) = (&mut self.dist, &mut self.queue, self.horizon);
        for_neighbours(c, b, self.diagonals, |y, w| {
            let dy = d + w;
            if c.state[y].occupied() && dy <= horizon && u32::from(dist[y]) > dy {
                dist[y] = dy as Distance;
                queue.push(dy, y as u32);
            }
        });
    }

    /// Places a newborn next to the cell at `b0` by shifting a shortest
    /// chain to the interface (module docs). False when the shortest is
    /// longer than `max_push` tile lengths (or there is none).
    pub fn push(
        &mut self,
        c: &mut Colony,
        b0: usize,
        max_push: usize,
        rng: &mut ChaCha8Rng,
        counts: &mut StepCounts,
    ) -> bool {
        if self.built_for != Some((c.state.len(), c.pos.len())) || horizon_units(max_push) > self.horizon {
            self.rebuild_field(c, max_push.max(self.horizon()));
        }
        let l0 = if let Some(e) = &self.euclid {
            // Euclidean: a digital straight line to the nearest interface tile.
            let limit = horizon_units(max_push) / UNIT;
            match e.path(c, b0, rng, &mut self.path) {
                Some(d2) if d2 <= limit * limit => (UNIT as f64 * f64::from(d2).sqrt()).round() as u32,
                _ => return false,
            }
        } else {
            let l0 = u32::from(self.dist[b0]);
            if l0 > horizon_units(max_push) {
                return false;
            }
            self.walk_down(c, b0, l0, rng);
            l0
        };
        let l = self.path.len() - 1;
        let target = self.path[l] as usize;
        for m in (2..=l).rev() {
            let (from, to) = (self.path[m - 1] as usize, self.path[m] as usize);
            c.state[to] = c.state[from];
            let id = c.id[from];
            c.id[to] = id;
            c.pos[id as usize] = to as u32;
        }
        let p1 = self.path[1] as usize;
        c.state[p1] = CellState::Empty;
        c.id[p1] = super::colony::NO_CELL;
        c.place(p1, CellState::Alive);
        // Per cell: the newborn starts from its mother's vector plus its step
        // from her tile; each shifted cell adds its own step.
        let step = |c: &Colony, from: usize, to: usize| {
            let ((fi, fj, fk), (ti, tj, tk)) = (c.coords(from), c.coords(to));
            [ti as i32 - fi as i32, tj as i32 - fj as i32, tk as i32 - fk as i32]
        };
        let (p0, newborn) = (self.path[0] as usize, c.id[p1] as usize);
        let (mw, s0) = (c.cell_w[c.id[p0] as usize], step(c, p0, p1));
        c.cell_w[newborn] = [mw[0] + s0[0], mw[1] + s0[1], mw[2] + s0[2]];
        for m in 1..l {
            let (from, to) = (self.path[m] as usize, self.path[m + 1] as usize);
            let (s, id) = (step(c, from, to), c.id[to] as usize);
            let cw = &mut c.cell_w[id];
            cw.iter_mut().zip(s).for_each(|(w, d)| *w += d);
        }
        for m in 0..l {
            let (from, to) = (self.path[m] as usize, self.path[m + 1] as usize);
            let s = step(c, from, to);
            let w = &mut c.w[from];
            w.iter_mut().zip(s).for_each(|(w, d)| *w += d);
        }
        counts.shifts += l;
        counts.path_length += u64::from(l0);
        match &mut self.euclid {
            Some(e) => e.repair_after_fill(c, target),
            None => self.repair_after_fill(c, target),
        }
        self.built_for = Some((c.state.len(), c.pos.len()));
        true
    }

    /// The chamfer push path from `b0` at distance `l0` into `path`: down
    /// the distance field, ties drawn uniformly (module docs).
    fn walk_down(&mut self, c: &Colony, b0: usize, l0: u32, rng: &mut ChaCha8Rng) {
        // Walk down the field: p_0 = mother, …, p_L = the free tile, each
        // step to a neighbour whose distance plus the move's length is ours.
        self.path.clear();
        self.path.push(b0 as u32);
        let (mut b, mut d) = (b0, l0);
        while d > 0 {
            let mut cand = [(0u32, 0u32); 10];
            let mut nc = 0;
            for_neighbours(c, b, self.diagonals, |y, w| {
                // Finite distances only on occupied tiles and the interface (0).
                let dy = u32::from(self.dist[y]);
                if dy + w == d {
                    cand[nc] = (y as u32, dy);
                    nc += 1;
                }
            });
            debug_assert!(nc > 0, "distance field out of date at tile {b}");
            let pick = if nc > 1 { rng.random_range(0..nc as u32) as usize } else { 0 };
            (b, d) = (cand[pick].0 as usize, cand[pick].1);
            self.path.push(b as u32);
        }
    }

    /// Keeps the field exact after the interface tile `t` became occupied
    /// (module docs: increase from `t`, then decrease from the tile above).
    fn repair_after_fill(&mut self, c: &Colony, t: usize) {
        self.find_affected(c, t);
        self.resolve_affected(c, t);
    }

    /// Increase repair, first half: marks the tiles whose every shortest
    /// path ran through `t` (listed in `affected`).
    fn find_affected(&mut self, c: &Colony, t: usize) {
        // 1. Affected set, decided in order of old distance (t had 0): a tile
        //    is affected when none of its parents (neighbours z with
        //    d(z) + w = d) is unaffected. Parents are nearer, so they are all
        //    decided when a tile is popped. Affected tiles carry the AFFECTED
        //    bit, which keeps them from matching `d(z) + w = d` (distances
        //    are below it, FAR is above any sum) and from being queued again;
        //    a positive match is always an occupied tile.
        self.affected.clear();
        self.queue.clear();
        self.queue.push(0, t as u32);
        while let Some((dy, y)) = self.queue.pop() {
            let y = y as usize;
            if self.dist[y] & AFFECTED != 0 {
                continue;
            }
            if y != t {
                let dist = &self.dist;
                if any_neighbour(c, y, self.diagonals, |z, w| u32::from(dist[z]) + w == dy) {
                    continue;
                }
            }
            self.dist[y] |= AFFECTED;
            self.affected.push(y as u32);
            let (dist, queue) = (&self.dist, &mut self.queue);
            for_neighbours(c, y, self.diagonals, |z, w| {
                if u32::from(dist[z]) == dy + w {
                    queue.push(dy + w, z as u32);
                }
            });
        }
    }
    /// Increase repair, second half, then the decrease repair from the
    /// tile above `t`.
    fn resolve_affected(&mut self, c: &Colony, t: usize) {
        // Re-solve the affected tiles from their unaffected neighbours.
        for &a in &self.affected {
            self.dist[a as usize] = FAR;
        }
        self.seeds.clear();
        for &a in &self.affected {
            let mut best = u32::MAX;
            for_neighbours(c, a as usize, self.diagonals, |z, w| best = best.min(u32::from(self.dist[z]) + w));
            if best <= self.horizon {
                self.seeds.push((best, a));
            }
        }
        // Dijkstra over the affected tiles: the sorted seeds merged with the
        // bucket queue, popping whichever key is smaller. Only affected tiles
        // can improve (every other distance is already exact and new paths
        // are no shorter), so the relaxation needs no mark.
        self.seeds.sort_unstable();
        self.queue.clear();
        let mut si = 0;
        loop {
            let take_seed = match (self.seeds.get(si), self.queue.peek_key()) {
                (None, None) => break,
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (Some(s), Some(q)) => s.0 <= q,
            };
            let (d, a) = if take_seed {
                let (d, a) = self.seeds[si];
                si += 1;
                if u32::from(self.dist[a as usize]) <= d {
                    continue;
                }
                self.dist[a as usize] = d as Distance;
                self.queue.advance_to(d);
                (d, a as usize)
            } else {
                let Some((d, a)) = self.queue.pop() else { break };
                if u32::from(self.dist[a as usize]) != d {
                    continue;
                }
                (d, a as usize)
            };
            self.relax_from(c, a, d);
        }
        // 2. The tile above t is a new interface tile.
        if (t % c.nz) + 1 < c.nz {
            let u = t + 1;
            debug_assert!(supported_empty(c, u));
            self.dist[u] = 0;
            self.queue.clear();
            self.queue.push(0, u as u32);
            self.relax_queue(c);
        }
    }
}

/// Live cells among the six face neighbours of biofilm tile `b`.
pub fn live_neighbours(c: &Colony, b: usize) -> usize {
    let mut n = 0;
    for_neighbours(c, b, false, |y, _| n += usize::from(c.state[y] == CellState::Alive));
    n
}
