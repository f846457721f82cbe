//! Cox's slender-body force (Cox 1970, "The motion of long slender bodies
//! in a viscous fluid. Part 1", eq. 6.8; paper eq. force), the
//! `fluid_drag` effect.
//!
//! With the relative velocity `V = U − U*` (fluid minus thread) and
//! `ε = 1/ln(1/κ)`, κ = r/L, the paper's eq. force gives per unit length,
//! in units of `2π μ_f`:
//! `f = [ (−ε + ln2 ε²) (t tᵀ − 2I) + ½ ε² (3 t tᵀ − 2I) ] V`,
//! that is a perpendicular drag `f⊥ = 2ε − (2 ln 2 + 1) ε²` and a parallel
//! drag `f∥ = ε + (½ − ln 2) ε²`. To leading order f⊥/f∥ = 2.
//!
//! The two-term form is an expansion in ε, which is not small: at the
//! paper's κ = 0.05, ε = 0.334. f⊥ falls below f∥ above κ = 0.112 and turns
//! negative above κ = 0.30, so it is accepted only up to
//! [`TWO_TERM_MAX_KAPPA`]. The resummed form ([`CoxForm::Resummed`])
//! `f⊥ = 2/(ln(2/κ) + ½)`, `f∥ = 1/(ln(2/κ) − ½)` has the same expansion to
//! O(ε²) (slender-body theory of a cylinder, Batchelor 1970; Lighthill
//! 1976), stays positive with f⊥ > f∥ for κ < 2e^{−3/2} = 0.446, and at
//! κ = 0.05 is 19% (f⊥) and 3% (f∥) above the two-term values.
//!
//! In the dimensionless equation (paper eq. newtondiscretedimensionless2)
//! `ẍ = −∂E'/∂x + η F'`, node i receives `F'ᵢ = 2π (f⊥ V⊥ + f∥ V∥) wᵢ`,
//! where the quadrature weight `wᵢ` is the node's share of the arc length
//! (half the adjacent edges) measured either in units of the thread length
//! (the paper's `∫₀¹ ds`, [`DragWeights::Thread`]) or of the length scale λ
//! ([`DragWeights::Lambda`]); see the preset docs for which the scenes use.
//! The force is linear in the node velocity and is integrated implicitly.

use crate::flow::VelocityField;
use crate::rod::error::RodError;
use crate::rod::stages::Stage;
use crate::rod::world::RodWorld;
use serde::{Deserialize, Serialize};
use std::f64::consts::{LN_2, TAU};
use std::sync::Arc;

/// Largest κ at which the two-term coefficients are accepted: f⊥ > f∥ > 0
/// needs κ < 0.112.
pub const TWO_TERM_MAX_KAPPA: f64 = 0.1;

/// Largest κ at which the resummed and leading coefficients are accepted
/// (the resummed f⊥ > f∥ needs κ < 0.446; slender-body theory needs κ ≪ 1).
pub const SLENDER_MAX_KAPPA: f64 = 0.4;

/// Which form of Cox's coefficients the drag uses (`flow.cox`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CoxForm {
    /// Both terms of the paper's eq. force, `f⊥ = 2ε − (2 ln 2 + 1)ε²`,
    /// `f∥ = ε + (½ − ln 2)ε²` (κ ≤ 0.1).
    #[default]
    TwoTerm,
    /// Only the 1/ln κ term: `f⊥ = 2ε`, `f∥ = ε`.
    Leading,
    /// `f⊥ = 2/(ln(2/κ) + ½)`, `f∥ = 1/(ln(2/κ) − ½)`: equal to the two-term
    /// form to O(ε²), positive and ordered wherever slender-body theory applies.
    Resummed,
}

impl CoxForm {
    /// Largest κ this form is accepted at.
    pub fn max_kappa(self) -> f64 {
        match self {
            Self::TwoTerm => TWO_TERM_MAX_KAPPA,
            Self::Leading | Self::Resummed => SLENDER_MAX_KAPPA,
        }
    }

    /// The coefficients of this form at aspect ratio κ.
    pub fn coefficients(self, kappa: f64) -> CoxCoefficients {
        match self {
            Self::TwoTerm => CoxCoefficients::new(kappa),
            Self::Leading => CoxCoefficients::leading(kappa),
            Self::Resummed => CoxCoefficients::resummed(kappa),
        }
    }
}

/// Cox's drag coefficients per unit length, in units of 2π μ_f.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoxCoefficients {
    /// Perpendicular coefficient f⊥.
    pub perp: f64,
    /// Parallel coefficient f∥.
    pub par: f64,
}

impl CoxCoefficients {
    /// Two-term coefficients of eq. force for aspect ratio κ = r/L (0 < κ < 1).
    pub fn new(kappa: f64) -> Self {
        let eps = 1.0 / (1.0 / kappa).ln();
        Self { perp: 2.0 * eps - (2.0 * LN_2 + 1.0) * eps * eps, par: eps + (0.5 - LN_2) * eps * eps }
    }

    /// Leading-order coefficients (only the 1/ln κ term): f⊥ = 2ε, f∥ = ε.
    pub fn leading(kappa: f64) -> Self {
        let eps = 1.0 / (1.0 / kappa).ln();
        Self { perp: 2.0 * eps, par: eps }
    }

    /// Resummed coefficients `f⊥ = 2/(ln(2/κ) + ½)`, `f∥ = 1/(ln(2/κ) − ½)`.
    pub fn resummed(kappa: f64) -> Self {
        let l = (2.0 / kappa).ln();
        Self { perp: 2.0 / (l + 0.5), par: 1.0 / (l - 0.5) }
    }
}

/// What the drag quadrature weights are measured in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum DragWeights {
    /// Arc length as a fraction of the initial thread length `rod.length`
    /// (weights sum to 1 at the start), the literal reading of eq. force's
    /// `∫₀¹ ds`. The unit stays the initial length as a thread grows, so
    /// the drag per unit length does not depend on the current length.
    #[default]
    Thread,
    /// Arc length in units of the length scale λ (physical slender-body theory).
    Lambda,
}

/// The fluid-drag stage.
pub struct CoxDrag {
    /// The unperturbed flow.
    pub field: Arc<dyn VelocityField>,
    /// Drag coefficients for the thread's κ.
    pub coef: CoxCoefficients,
    /// Prefactor: η in the dimensionless form.
    pub eta: f64,
    /// Quadrature weights convention.
    pub weights: DragWeights,
    /// The thread's initial length `rod.length`, the unit of
    /// [`DragWeights::Thread`].
    pub initial_length: f64,
}

impl Stage for CoxDrag {
    fn name(&self) -> &'static str {
        "fluid_drag"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        let Some(d) = &mut w.drag else { return Ok(()) };
        let geo = &w.geo;
        let n = w.rod.x.len();
        let norm = match self.weights {
            DragWeights::Thread => 1.0 / self.initial_length,
            DragWeights::Lambda => 1.0,
        };
        let k = self.eta * TAU * norm;
        for i in 0..n {
            let half_left = if i > 0 { 0.5 * geo.len[i - 1] } else { 0.0 };
            let half_right = if i + 1 < n { 0.5 * geo.len[i] } else { 0.0 };
            let wi = k * (half_left + half_right);
            let (cp, cl) = (wi * self.coef.perp, wi * self.coef.par);
            let u = self.field.velocity(w.rod.x[i]);
            let t = d.t[i];
            let upar = t * t.dot(u);
            d.c_perp[i] += cp;
            d.c_par[i] += cl;
            d.f0[i] += cp * (u - upar) + cl * upar;
        }
        w.counters.velocity_evals += n as u64;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The resummed and two-term forms agree to O(ε²): their difference
    /// falls as ε³ (ratio 8 per halving of ε).
    #[test]
    fn resummed_coefficients_match_the_two_term_expansion_to_second_order() {
        let diff = |eps: f64| {
            let kappa = (-1.0 / eps).exp();
            let (a, b) = (CoxCoefficients::new(kappa), CoxCoefficients::resummed(kappa));
            ((a.perp - b.perp).abs(), (a.par - b.par).abs())
        };
        for eps in [0.05, 0.025] {
            let (big, small) = (diff(eps), diff(0.5 * eps));
            let (rp, rl) = (big.0 / small.0, big.1 / small.1);
            assert!((rp - 8.0).abs() < 0.8 && (rl - 8.0).abs() < 0.8, "ε = {eps}: ratios {rp} {rl}");
        }
    }

    /// Where each form is accepted, f⊥ > f∥ > 0.
    #[test]
    fn every_form_is_positive_and_ordered_up_to_its_largest_kappa() {
        for form in [CoxForm::TwoTerm, CoxForm::Leading, CoxForm::Resummed] {
            for k in 1..=1000 {
                let kappa = form.max_kappa() * f64::from(k) / 1000.0;
                let c = form.coefficients(kappa);
                assert!(c.par > 0.0 && c.perp > c.par, "{form:?} at κ = {kappa}: {c:?}");
            }
        }
        // Just past its bound the two-term form is no longer ordered.
        let c = CoxCoefficients::new(0.12);
        assert!(c.perp < c.par, "{c:?}");
    }
}
