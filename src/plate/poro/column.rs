//! Through-thickness (1D) consolidation and swelling of a linear
//! poroelastic layer: the column the in-plane film model averages over
//! (`docs/poroelastic.md`, "The column and the film").
//!
//! ```text
//! ∂ζ/∂t = −∂q/∂z,   q = −(k/μ) ∂ψ/∂z,   ψ = ψ₀ + M ζ
//! ```
//!
//! `ζ` is the change of liquid content per volume (the volumetric strain,
//! constituents incompressible), `ψ` the water potential (the pore pressure
//! under a load, `p − Π` in the film), `M` the oedometric modulus, so that
//! `ψ` diffuses with the consolidation coefficient `c = k M/μ` (Terzaghi
//! 1943; Biot 1941). Each end is sealed, drained to a fixed potential, or
//! joined to a reservoir through a conductance (the agar, `q = L_a (ψ_a −
//! ψ)`).
//!
//! Discretisation: the in-plane film's — cell-centred finite volumes with
//! two-point fluxes (a drained end at half a cell, a conductance in series
//! with that half cell) and forward Euler, stable for `dt ≤ dz²/(2c)`
//! (Gershgorin bound of the discrete operator, drained ends included);
//! second order in `dz` at a fixed `c dt/dz²`.

/// A boundary of the column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum End {
    /// No flux.
    Sealed,
    /// Held at a water potential (a drained boundary).
    Drained {
        /// The boundary's potential.
        potential: f64,
    },
    /// Joined to a reservoir of potential `potential` through `conductance`
    /// (flux per area per potential difference).
    Reservoir {
        /// Reservoir potential.
        potential: f64,
        /// Interface conductance.
        conductance: f64,
    },
}

/// A layer of `nz` cells from `z = 0` (bottom) to `z = H` (top).
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Cell height `H/nz`.
    pub dz: f64,
    /// `k/μ`.
    pub conductivity: f64,
    /// Oedometric modulus `M`.
    pub modulus: f64,
    /// Potential at zero content change.
    pub psi0: f64,
    /// Content change `ζ` per cell, bottom first.
    pub content: Vec<f64>,
    /// Bottom end (`z = 0`).
    pub bottom: End,
    /// Top end (`z = H`).
    pub top: End,
    /// Volume per area that entered through the ends so far.
    pub inflow: f64,
    /// Simulated time.
    pub time: f64,
    /// Face fluxes (upwards), `nz + 1`.
    flux: Vec<f64>,
}

impl Column {
    /// A layer of height `height` in `nz ≥ 1` cells at zero content change.
    pub fn new(nz: usize, height: f64, conductivity: f64, modulus: f64, psi0: f64, bottom: End, top: End) -> Self {
        let nz = nz.max(1);
        Self {
            dz: height / nz as f64,
            conductivity,
            modulus,
            psi0,
            content: vec![0.0; nz],
            bottom,
            top,
            inflow: 0.0,
            time: 0.0,
            flux: vec![0.0; nz + 1],
        }
    }

    /// Consolidation coefficient `c = k M/μ`.
    pub fn consolidation(&self) -> f64 {
        self.conductivity * self.modulus
    }

    /// Largest stable step, `dz²/(2c)`.
    pub fn stable_dt(&self) -> f64 {
        self.dz * self.dz / (2.0 * self.consolidation())
    }

    /// Water potential of cell `i`.
    pub fn potential(&self, i: usize) -> f64 {
        self.psi0 + self.modulus * self.content[i]
    }

    /// Height of the centre of cell `i`.
    pub fn z(&self, i: usize) -> f64 {
        (i as f64 + 0.5) * self.dz
    }

    /// Total content change per area, `∫ ζ dz` (minus the settlement under
    /// a load).
    pub fn total(&self) -> f64 {
        self.content.iter().sum::<f64>() * self.dz
    }

    /// Flux into the column through `end` from the cell next to it at
    /// potential `psi` (half a cell away).
    fn end_inflow(&self, end: End, psi: f64) -> f64 {
        let half = 2.0 * self.conductivity / self.dz;
        match end {
            End::Sealed => 0.0,
            End::Drained { potential } => half * (potential - psi),
            End::Reservoir { potential, conductance } => {
                if conductance <= 0.0 {
                    0.0
                } else {
                    (potential - psi) / (1.0 / conductance + 1.0 / half)
                }
            }
        }
    }

    /// One forward-Euler step of `dt` (the caller keeps `dt ≤ stable_dt`).
    pub fn step(&mut self, dt: f64) {
        let n = self.content.len();
        let g = self.conductivity / self.dz;
        self.flux[0] = self.end_inflow(self.bottom, self.potential(0));
        for i in 1..n {
            self.flux[i] = -g * (self.potential(i) - self.potential(i - 1));
        }
        self.flux[n] = -self.end_inflow(self.top, self.potential(n - 1));
        let r = dt / self.dz;
        for i in 0..n {
            self.content[i] += r * (self.flux[i] - self.flux[i + 1]);
        }
        self.inflow += dt * (self.flux[0] - self.flux[n]);
        self.time += dt;
    }

    /// Runs to time `t` in equal steps no larger than `dt_max`.
    pub fn run_to(&mut self, t: f64, dt_max: f64) {
        let left = t - self.time;
        if left <= 0.0 {
            return;
        }
        let steps = (left / dt_max).ceil().max(1.0) as usize;
        let dt = left / steps as f64;
        for _ in 0..steps {
            self.step(dt);
        }
    }
}

/// Terzaghi's pore pressure `p/p₀` at depth `d` below the drained face of a
/// layer of drainage length `H` (the other face sealed) at time factor
/// `T = c t/H²`, after a step load `p₀`:
/// `Σ_m 4/((2m+1)π) sin((2m+1)π d/(2H)) exp(−(2m+1)²π² T/4)`.
pub fn terzaghi_pressure(d_over_h: f64, tf: f64) -> f64 {
    let mut sum = 0.0;
    for m in 0..2000 {
        let l = (2 * m + 1) as f64 * std::f64::consts::FRAC_PI_2;
        let term = 2.0 / l * (l * d_over_h).sin() * (-l * l * tf).exp();
        sum += term;
        if (-l * l * tf).exp() < 1e-18 && m > 10 {
            break;
        }
    }
    sum
}

/// Terzaghi's degree of consolidation `U(T) = S(t)/S_∞ =
/// 1 − Σ_m 8/((2m+1)²π²) exp(−(2m+1)²π² T/4)`.
pub fn terzaghi_degree(tf: f64) -> f64 {
    let mut sum = 0.0;
    for m in 0..2000 {
        let l = (2 * m + 1) as f64 * std::f64::consts::FRAC_PI_2;
        sum += 2.0 / (l * l) * (-l * l * tf).exp();
    }
    1.0 - sum
}

/// First root `β₁ ∈ (0, π/2)` of `β tan β = Bi`: the slowest mode of a layer
/// sealed at one face and joined to a reservoir at the other through a
/// conductance (`Bi = L_a μ H/k`) decays at the rate `c β₁²/H²`.
pub fn reservoir_root(biot: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, std::f64::consts::FRAC_PI_2);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid * mid.tan() < biot {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}
