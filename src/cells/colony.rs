//! The tile grid of the biofilm (paper §3.2: "the biofilm is divided in cubic
//! tiles ... we may identify each tile with one cell") and the inoculum shapes.
//!
//! The biofilm region is `nx × ny × nz` tiles above the agar; tile `k = 0`
//! rests on the agar surface. Storage is column-major, z fastest:
//! `b = (j·nx + i)·nz + k`. Each occupied tile holds one cell with a
//! persistent id, so a cell can be followed while pushes shift it.

use super::params::{InoculumParams, InoculumShape};

/// State of a tile.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum CellState {
    /// No cell: air (not part of the diffusion domain).
    #[default]
    Empty = 0,
    /// A live cell: takes up nutrient, produces waste, may divide or die.
    Alive = 1,
    /// Died this step; next step it is reabsorbed or becomes necrotic.
    Dead = 2,
    /// Permanently inert biomass.
    Necrotic = 3,
}

impl CellState {
    /// True for any cell (alive, dead or necrotic).
    #[inline]
    pub fn occupied(self) -> bool {
        self != CellState::Empty
    }

    /// Numeric code for images: empty 0, alive 1, dead 2, necrotic 3.
    pub fn code(self) -> f64 {
        self as u8 as f64
    }
}

/// Directions of [`Colony::footprint_radii`].
pub const ANISOTROPY_RAYS: usize = 32;

/// No cell in a tile.
pub const NO_CELL: u32 = u32::MAX;

/// Tiles, cells and the growth vector.
#[derive(Clone, Debug, PartialEq)]
pub struct Colony {
    /// Columns in x.
    pub nx: usize,
    /// Columns in y.
    pub ny: usize,
    /// Biofilm layers.
    pub nz: usize,
    /// Tile size.
    pub a: f64,
    /// State per tile.
    pub state: Vec<CellState>,
    /// Cell id per tile ([`NO_CELL`] when empty).
    pub id: Vec<u32>,
    /// Tile of each cell id.
    pub pos: Vec<u32>,
    /// Raw growth vector per tile: cumulative ±1 per shift direction (§3.2).
    pub w: Vec<[i32; 3]>,
    /// Growth vector per cell id: the unit steps the cell has been shifted
    /// by, plus, for a newborn, its mother's at birth and the step to its
    /// tile (the material-frame reading of §3.2, `cells.growth_vector`).
    pub cell_w: Vec<[i32; 3]>,
}

impl Colony {
    /// An empty colony.
    pub fn empty(nx: usize, ny: usize, nz: usize, a: f64) -> Self {
        let n = nx * ny * nz;
        Self {
            nx,
            ny,
            nz,
            a,
            state: vec![CellState::Empty; n],
            id: vec![NO_CELL; n],
            pos: Vec::new(),
            w: vec![[0; 3]; n],
            cell_w: Vec::new(),
        }
    }

    /// The initial colony for an inoculum (all cells alive). Columns are
    /// filled from the agar up, so the colony has no overhangs.
    pub fn inoculate(nx: usize, ny: usize, nz: usize, a: f64, ino: &InoculumParams) -> Self {
        let mut c = Self::empty(nx, ny, nz, a);
        let (cx, cy) = ((nx as f64 - 1.0) / 2.0, (ny as f64 - 1.0) / 2.0);
        let base = (ino.thickness / a).round().max(1.0) as usize;
        for j in 0..ny {
            for i in 0..nx {
                // Tile centre relative to the grid centre, in length units.
                let (x, y) = ((i as f64 - cx) * a, (j as f64 - cy) * a);
                let mut h = 0usize;
                if x * x + y * y <= ino.radius * ino.radius {
                    h = base;
                }
                if ino.shape == InoculumShape::Mounds {
                    for m in &ino.mounds {
                        let (dx, dy) = (x - m.x, y - m.y);
                        if dx * dx + dy * dy <= m.radius * m.radius {
                            h = h.max((m.height / a).round() as usize);
                        }
                    }
                }
                for k in 0..h.min(nz) {
                    c.place(c.idx(i, j, k), CellState::Alive);
                }
            }
        }
        c
    }

    /// Linear index of tile `(i, j, k)`.
    #[inline]
    pub fn idx(&self, i: usize, j: usize, k: usize) -> usize {
        (j * self.nx + i) * self.nz + k
    }

    /// `(i, j, k)` of a linear index.
    #[inline]
    pub fn coords(&self, b: usize) -> (usize, usize, usize) {
        let k = b % self.nz;
        let col = b / self.nz;
        (col % self.nx, col / self.nx, k)
    }

    /// Puts a new cell into the empty tile `b`.
    pub fn place(&mut self, b: usize, s: CellState) {
        debug_assert!(!self.state[b].occupied());
        self.state[b] = s;
        self.id[b] = self.pos.len() as u32;
        self.pos.push(b as u32);
        self.cell_w.push([0; 3]);
    }

    /// Number of tiles in each state: `[empty, alive, dead, necrotic]`.
    pub fn counts(&self) -> [usize; 4] {
        let mut n = [0usize; 4];
        for s in &self.state {
            n[*s as usize] += 1;
        }
        n
    }

    /// Occupied tiles in column `(i, j)`.
    pub fn column_height(&self, i: usize, j: usize) -> usize {
        let b = self.idx(i, j, 0);
        self.state[b..b + self.nz].iter().filter(|s| s.occupied()).count()
    }

    /// Radii of the footprint (the columns holding at least one cell) along
    /// [`ANISOTROPY_RAYS`] directions `θ_q = 2πq/32` from the footprint's
    /// centre of mass (length units): the occupancy (1 for a column with a
    /// cell, 0 else) is interpolated bilinearly between column centres and
    /// sampled every quarter tile along each ray; the radius is the
    /// outermost crossing of ½, placed linearly between the two samples.
    /// `None` for an empty footprint.
    pub fn footprint_radii(&self) -> Option<[f64; ANISOTROPY_RAYS]> {
        let (mut n, mut sx, mut sy) = (0usize, 0.0, 0.0);
        for j in 0..self.ny {
            for i in 0..self.nx {
                if self.state[self.idx(i, j, 0)].occupied() {
                    n += 1;
                    sx += i as f64;
                    sy += j as f64;
                }
            }
        }
        if n == 0 {
            return None;
        }
        let (cx, cy) = (sx / n as f64, sy / n as f64);
        // Occupancy of column (i, j), 0 outside the grid.
        let occ = |i: i64, j: i64| {
            let inside = i >= 0 && j >= 0 && (i as usize) < self.nx && (j as usize) < self.ny;
            if inside && self.state[self.idx(i as usize, j as usize, 0)].occupied() { 1.0 } else { 0.0 }
        };
        let bilinear = |x: f64, y: f64| {
            let (i, j) = (x.floor(), y.floor());
            let (tx, ty) = (x - i, y - j);
            let (i, j) = (i as i64, j as i64);
            let a = occ(i, j) * (1.0 - tx) + occ(i + 1, j) * tx;
            let b = occ(i, j + 1) * (1.0 - tx) + occ(i + 1, j + 1) * tx;
            a * (1.0 - ty) + b * ty
        };
        let reach = ((self.nx * self.nx + self.ny * self.ny) as f64).sqrt() + 2.0;
        let samples = (4.0 * reach).ceil() as usize;
        let mut radii = [0.0; ANISOTROPY_RAYS];
        for (q, r) in radii.iter_mut().enumerate() {
            let th = std::f64::consts::TAU * q as f64 / ANISOTROPY_RAYS as f64;
            let (ex, ey) = (th.cos(), th.sin());
            let (mut prev, mut last) = (bilinear(cx, cy), 0.0);
            for s in 1..=samples {
                let d = 0.25 * s as f64;
                let v = bilinear(cx + d * ex, cy + d * ey);
                if prev >= 0.5 && v < 0.5 {
                    last = d - 0.25 + 0.25 * (prev - 0.5) / (prev - v);
                }
                prev = v;
            }
            *r = last * self.a;
        }
        Some(radii)
    }

    /// `colony_anisotropy`: the RMS deviation of [`Colony::footprint_radii`]
    /// from their mean, divided by the mean (0 for a disc; about 0.02 for a
    /// regular octagon and 0.1 for a square, depending a little on how the
    /// rays fall on the corners).
    /// 0 for an empty footprint.
    pub fn anisotropy(&self) -> f64 {
        let Some(r) = self.footprint_radii() else { return 0.0 };
        let n = r.len() as f64;
        let mean = r.iter().sum::<f64>() / n;
        if mean <= 0.0 {
            return 0.0;
        }
        (r.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt() / mean
    }

    /// Sets the growth vector to zero (per tile and per cell).
    pub fn reset_w(&mut self) {
        self.w.iter_mut().for_each(|w| *w = [0; 3]);
        self.cell_w.iter_mut().for_each(|w| *w = [0; 3]);
    }

    /// The per-cell growth vector laid out per tile (0 in empty tiles).
    pub fn cell_w_by_tile(&self, out: &mut [[i32; 3]]) {
        for (o, &id) in out.iter_mut().zip(&self.id) {
            *o = if id == NO_CELL { [0; 3] } else { self.cell_w[id as usize] };
        }
    }

    /// Checks the invariants the automaton maintains; returns the first
    /// violation. Used by tests and debug runs.
    pub fn check_invariants(&self) -> Result<(), String> {
        let mut seen = vec![false; self.pos.len()];
        for (b, (&s, &id)) in self.state.iter().zip(&self.id).enumerate() {
            match (s.occupied(), id) {
                (false, NO_CELL) => {}
                (false, _) => return Err(format!("empty tile {b} holds cell {id}")),
                (true, NO_CELL) => return Err(format!("occupied tile {b} has no cell")),
                (true, id) => {
                    let id = id as usize;
                    if id >= self.pos.len() || self.pos[id] as usize != b {
                        return Err(format!("cell {id} in tile {b} but pos says otherwise"));
                    }
                    if std::mem::replace(&mut seen[id], true) {
                        return Err(format!("cell {id} in two tiles"));
                    }
                }
            }
            let (_, _, k) = self.coords(b);
            if s.occupied() && k > 0 && !self.state[b - 1].occupied() {
                return Err(format!("tile {b} overhangs an empty tile"));
            }
        }
        if let Some(id) = seen.iter().position(|v| !v) {
            return Err(format!("cell {id} is in no tile"));
        }
        if self.cell_w.len() != self.pos.len() {
            return Err(format!("{} per-cell growth vectors for {} cells", self.cell_w.len(), self.pos.len()));
        }
        Ok(())
    }
}
