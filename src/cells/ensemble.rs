//! Ensemble-averaged residual strain (paper §3.3): the division/death step
//! is repeated `N` times from the same configuration with independent random
//! streams, and the residual strains are averaged,
//! `ε⁰,av = (1/N) Σ_j ε⁰,j`.
//!
//! Member `j` of round `r` draws from `ChaCha8Rng::seed_from_u64(mix(seed, r))`
//! on stream `j`, so members are independent, reproducible and the same
//! whatever the thread count. Members run in parallel (rayon) in chunks; the
//! sum is accumulated in member order, so the average is bit-identical for any
//! number of threads. Each member starts from `w = 0`: `ε⁰,j` is the strain of
//! that one step.

use super::automaton::{Automaton, Rules, StepCounts, TileField};
use super::colony::Colony;
use super::growth::{GrowthFields, growth_tensor, normalise_w};
use crate::field::Field2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// Which rule stages a step runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RuleStages {
    /// Reabsorption of cells that died in the previous step.
    pub reabsorb: bool,
    /// Death.
    pub death: bool,
    /// Division.
    pub division: bool,
}

/// Runs the enabled rule stages once.
pub fn run_rules(
    colony: &mut Colony,
    automaton: &mut Automaton,
    c_n: TileField,
    c_w: TileField,
    rules: &Rules,
    stages: RuleStages,
    rng: &mut ChaCha8Rng,
) -> StepCounts {
    let mut counts = StepCounts::default();
    if stages.reabsorb {
        automaton.reabsorb(colony, rules, &mut counts);
    }
    if stages.death {
        automaton.death(colony, c_w, rules, rng, &mut counts);
    }
    if stages.division {
        automaton.division(colony, c_n, rules, rng, &mut counts);
    }
    counts
}

/// The random stream of ensemble member `j` in round `round`.
pub fn member_rng(seed: u64, round: u64, j: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed ^ (round.wrapping_add(1)).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    r.set_stream(j);
    r
}

/// Averaged residual strain of an ensemble.
#[derive(Clone, Debug, PartialEq)]
pub struct EnsembleStrain {
    /// `⟨ε⁰_xx⟩`.
    pub eps_xx: Field2,
    /// `⟨ε⁰_xy⟩`.
    pub eps_xy: Field2,
    /// `⟨ε⁰_yy⟩`.
    pub eps_yy: Field2,
    /// Members averaged.
    pub members: usize,
}

/// The configuration an ensemble starts from.
#[derive(Clone, Copy, Debug)]
pub struct Start<'a> {
    /// Tiles.
    pub colony: &'a Colony,
    /// Nutrient from the quasi-steady solve.
    pub c_n: TileField<'a>,
    /// Waste from the quasi-steady solve.
    pub c_w: TileField<'a>,
    /// Rule constants.
    pub rules: Rules,
    /// Rule stages to run.
    pub stages: RuleStages,
    /// Differencing of `∇w` at the interface.
    pub edge: super::growth::EdgeGradient,
    /// Where `w` is counted.
    pub frame: super::params::GrowthVector,
}

/// `ε⁰` of one member: one rule step from the start with `w = 0`.
pub fn member_strain(start: &Start, mut rng: ChaCha8Rng) -> GrowthFields {
    let mut c = start.colony.clone();
    c.reset_w();
    let mut aut = Automaton::new(&c, start.rules.paths);
    run_rules(&mut c, &mut aut, start.c_n, start.c_w, &start.rules, start.stages, &mut rng);
    let mut w = vec![[0.0; 3]; c.w.len()];
    match start.frame {
        super::params::GrowthVector::PerTile => normalise_w(&c.w, c.a, &mut w),
        super::params::GrowthVector::PerCell => {
            let mut by_tile = vec![[0; 3]; c.w.len()];
            c.cell_w_by_tile(&mut by_tile);
            normalise_w(&by_tile, c.a, &mut w);
        }
    }
    let mut g = GrowthFields::zeros(c.nx, c.ny, c.a);
    growth_tensor(&c, &w, start.edge, &mut g);
    g
}

/// Ensemble average over members `0..n` of round `round`.
pub fn ensemble_strain(start: &Start, n: usize, seed: u64, round: u64) -> EnsembleStrain {
    let colony = start.colony;
    let z = Field2::zeros(colony.nx, colony.ny, colony.a);
    let mut out = EnsembleStrain { eps_xx: z.clone(), eps_xy: z.clone(), eps_yy: z, members: n };
    // Chunks bound the memory held by finished members.
    let chunk = 4 * rayon::current_num_threads().max(1);
    let mut first = 0;
    while first < n {
        let end = (first + chunk).min(n);
        let parts: Vec<GrowthFields> =
            (first..end).into_par_iter().map(|j| member_strain(start, member_rng(seed, round, j as u64))).collect();
        for g in &parts {
            for (o, v) in [(&mut out.eps_xx, &g.eps_xx), (&mut out.eps_xy, &g.eps_xy), (&mut out.eps_yy, &g.eps_yy)] {
                o.data.iter_mut().zip(&v.data).for_each(|(a, b)| *a += b);
            }
        }
        first = end;
    }
    if n > 0 {
        let inv = 1.0 / n as f64;
        for f in [&mut out.eps_xx, &mut out.eps_xy, &mut out.eps_yy] {
            f.data.iter_mut().for_each(|v| *v *= inv);
        }
    }
    out
}
