//! Cellular automaton of a biofilm spreading on agar (paper §3.2 "Bacterial
//! activity", §3.3 "Residual strains"; after Hermanowicz 2001).
//!
//! # What is modelled
//! - A 3D grid of cubic tiles (size `a`, one tile = one cell) above `nz_agar`
//!   layers of agar. Tiles are empty (air), alive, dead (for one step) or
//!   necrotic ([`colony`]). Inocula: a disc, or a thin disc with mounds (Fig. 8a).
//! - Nutrient `c_n` (Monod uptake at live cells) and waste `c_w` (production
//!   at live cells), quasi-steady reaction–diffusion in biofilm + agar, no
//!   flux to air, a reservoir under the agar (fixed or depleting), different
//!   `D` in biofilm and agar (eq. `cnb`; [`diffusion`]), solved by a
//!   warm-started geometric multigrid ([`multigrid`]) to a stated tolerance.
//! - Division `P_d = c_n/(c_n+a_n)` (eq. `pdiv`) with the newborn pushing the
//!   shortest chain of cells to the biofilm–air interface; death
//!   `P_w = c_w/(c_w+a_w)` (eq. `pdead`); dead cells with enough live
//!   neighbours reabsorbed, else necrotic ([`automaton`]).
//! - The growth vector `w`, its gradient averaged over z, the growth tensor
//!   `G` and residual strain `ε⁰ = −½(G + Gᵀ + G_z G_zᵀ)` (eq.
//!   `residualstress`; [`growth`]); the ensemble average of §3.3 ([`ensemble`]).
//!
//! # What is not modelled
//! Transient diffusion, oxygen, autoinducers and cell differentiation,
//! mechanics of the colony (pushes follow path length only; the FvK plate is
//! a separate module that consumes `ε⁰`), agar drying and swelling.
//!
//! # Determinism
//! One `ChaCha8Rng` drives a run; the same seed gives the same colony bit for
//! bit, whatever the number of threads. The rules run on one thread. The
//! diffusion geometry and solves run on the rayon pool in blocks of grid
//! rows, each row computed by the same code on any thread, sums added in
//! row order ([`smoother`] explains the red–black sweep's blocks). The
//! ensemble runs members in parallel on per-member streams and sums them
//! in member order.
//!
//! # Driver
//! [`CellsPipeline::new`], [`CellsPipeline::step`], [`CellsPipeline::metrics`],
//! [`CellsPipeline::fields`]; [`bench::benchmark_step`] for the criterion bench.

pub mod automaton;
pub mod bench;
pub mod bucket_queue;
pub mod colony;
pub mod diffusion;
pub mod ensemble;
pub mod euclid;
pub mod growth;
pub mod multigrid;
pub mod params;
mod pipeline;
mod rows;
pub mod smoother;

#[cfg(test)]
mod roundness_tests;
#[cfg(test)]
mod tests;

pub use automaton::{Automaton, Rules, StepCounts, TileField};
pub use colony::{CellState, Colony};
pub use diffusion::{Balance, Chemistry, SolveReport};
pub use ensemble::{EnsembleStrain, RuleStages};
pub use growth::GrowthFields;
pub use params::{CellsParams, InoculumParams, InoculumShape, Mound, PushPaths};
pub use pipeline::{CellsPipeline, Stage};

use crate::check::Invalid;

/// Errors of the cells module.
#[derive(Debug, thiserror::Error)]
pub enum CellsError {
    /// A parameter is out of range.
    #[error("invalid cells parameter: {0}")]
    Invalid(#[from] Invalid),
    /// A non-finite value appeared.
    #[error("non-finite {quantity} at step {step}, tile ({i}, {j}, {k}) (k counted from the agar bottom)")]
    NonFinite {
        /// Step (1-based) in which it was detected.
        step: u64,
        /// Which field.
        quantity: &'static str,
        /// Column x index.
        i: usize,
        /// Column y index.
        j: usize,
        /// Layer index from the agar bottom.
        k: usize,
    },
    /// A quasi-steady solve missed its tolerance.
    #[error(
        "{quantity} solve did not converge at step {step}: residual {residual:e} > {tol:e} after {cycles} V-cycles \
         (raise cells.max_cycles or cells.tol)"
    )]
    NotConverged {
        /// Step (1-based).
        step: u64,
        /// Which field.
        quantity: &'static str,
        /// Final residual (RMS, concentration/time).
        residual: f64,
        /// Absolute tolerance it had to meet.
        tol: f64,
        /// V-cycles used.
        cycles: usize,
    },
}
