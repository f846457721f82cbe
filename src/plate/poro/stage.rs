//! The poroelastic stage of the plate step: the film's water (transport,
//! intake) advanced by `dt`, then its swelling strain and softened modulus
//! handed to the FvK film (`docs/poroelastic.md`, eqs. P11–P12):
//!
//! ```text
//! ε⁰ = ε⁰_base − β (φ − φ₀) χ I                       (P11)
//! E  = E_base (1 + χ (((1−φ)/(1−φ₀))^m − 1))          (P12)
//! ```
//!
//! with `χ` the film's footprint (the plate's mask) and `ε⁰_base`, `E_base`
//! what the generator, the layout or the automaton set. The film reads the
//! new `ε⁰` and `E` in the row pass of the same step; its column pass uses
//! the stress of the state it starts from (one step of lag, as for every
//! explicit term of the plate step).

use super::PoroError;
use super::film::PoroFilm;
use super::law::Law;
use super::params::{MatrixProfile, PoroParams};
use crate::field::Field2;
use crate::plate::residual::{ResidualStrain, smooth_disc};
use crate::plate::spectral_step::Material;
use crate::plate::{PlateError, PlateParams, PlatePipeline};

/// Named parts of the poroelastic stage, in run order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PoroStep {
    /// Per cell: pore pressure, osmotic pressure, water potential,
    /// mobilities and the linearised-implicit intake (eqs. P1–P5, P10).
    Potentials,
    /// Per face: lubrication and Darcy fluxes (upwind); per cell: the
    /// contents' update and the admissibility check (eqs. P7–P10).
    Transport,
    /// Swelling strain into `ε⁰` and softened modulus into `E` (P11–P12).
    Swelling,
}

impl PoroStep {
    /// The stage's name (as the film's stages are named).
    pub fn name(self) -> &'static str {
        match self {
            PoroStep::Potentials => "poro_potentials",
            PoroStep::Transport => "poro_transport",
            PoroStep::Swelling => "poro_swelling",
        }
    }
}

/// The poroelastic state of a plate scene and what it hands the film.
#[derive(Clone, Debug)]
pub struct PoroStage {
    /// Parameters.
    pub params: PoroParams,
    /// The film's water and solid.
    pub film: PoroFilm,
    /// `ε⁰` before swelling.
    base_residual: ResidualStrain,
    /// `E` before softening.
    base_young: Field2,
    /// The film's footprint `χ` (the plate's mask).
    footprint: Vec<f64>,
    /// Matrix factor `π̂(x)` of new colony material.
    matrix: Vec<f64>,
    /// Thickness of as-prepared colony material.
    h0: f64,
    /// Precursor thickness.
    hp: f64,
    /// Transport sub-steps taken.
    pub substeps_taken: u64,
}

impl PoroStage {
    /// The parts of the stage, in run order.
    pub fn steps(&self) -> &'static [PoroStep] {
        &[PoroStep::Potentials, PoroStep::Transport, PoroStep::Swelling]
    }

    /// The swelling strain's weight: the film's footprint.
    pub fn footprint(&self) -> &[f64] {
        &self.footprint
    }

    /// Precursor thickness.
    pub fn precursor_thickness(&self) -> f64 {
        self.hp
    }

    /// As-prepared colony thickness.
    pub fn colony_thickness(&self) -> f64 {
        self.h0
    }

    /// Writes `ε⁰` (P11) and `E` (P12) of the current water into
    /// `material`; returns the largest modulus.
    pub(super) fn swell(&self, material: &mut Material) -> f64 {
        let n = self.film.n;
        let mut e_max = 0.0f64;
        for j in 0..n {
            let row = j * n..(j + 1) * n;
            let (s, w) = (&self.film.s[row.clone()], &self.film.w[row]);
            let e =
                swell_row(&self.film.law, n, j, s, w, &self.base_residual, &self.base_young, &self.footprint, material);
            e_max = e_max.max(e);
        }
        e_max
    }

    /// New `ε⁰_base` (the automaton's or a user's): keeps it and reapplies
    /// the swelling.
    pub(crate) fn rebase_residual(&mut self, material: &mut Material) {
        self.base_residual = material.residual.clone();
        self.swell(material);
    }

    /// New `E_base`: keeps it and reapplies the softening.
    pub(crate) fn rebase_young(&mut self, material: &mut Material) {
        self.base_young = material.young.clone();
        self.swell(material);
    }

    /// The film's footprint moved (the automaton's colony): the swelling
    /// strain follows it, and where it newly covers the agar, as-prepared
    /// colony material is laid down (the colony's growth; its volume is
    /// counted in [`PoroFilm::grown_volume`]).
    pub(crate) fn follow_mask(&mut self, mask: &Field2) {
        let f = &mut self.film;
        let law = f.law;
        let a = f.dx * f.dx;
        for k in 0..self.footprint.len() {
            let m = mask.data[k].clamp(0.0, 1.0);
            let old = self.footprint[k];
            if m > old {
                // Colony material over the grown part of the footprint.
                let add = (m - old) * (self.h0 - self.hp);
                f.s[k] += (1.0 - law.phi0) * add;
                f.w[k] += law.phi0 * add;
                f.b[k] += self.matrix[k] * (1.0 - law.phi0) * add;
                f.grown_volume += add * a;
            }
            self.footprint[k] = m;
        }
    }
}

impl PlatePipeline {
    /// Switches the `poroelastic` effect on: as-prepared colony material
    /// (liquid fraction `φ₀`, thickness `h`) on the film's footprint, a
    /// precursor film elsewhere, and the poroelastic stage in every step.
    pub fn enable_poro(&mut self, params: &PoroParams) -> Result<(), PlateError> {
        params.validate().map_err(|e| PlateError::Invalid(e.within("poro")))?;
        let p: &PlateParams = &self.params;
        let (n, dx) = (p.n, p.dx);
        let law = Law::new(params, p);
        let h0 = p.thickness;
        let hp = params.precursor * h0;
        let footprint: Vec<f64> = self.material.mask.data.iter().map(|m| m.clamp(0.0, 1.0)).collect();
        let matrix: Vec<f64> = (0..n * n)
            .map(|k| match &params.matrix {
                MatrixProfile::Uniform => 1.0,
                MatrixProfile::Ring { r_in, r_out, edge, inside } => {
                    let (i, j) = (k % n, k / n);
                    let ring = (smooth_disc(n, dx, i, j, *r_out, *edge) - smooth_disc(n, dx, i, j, *r_in, *edge))
                        .clamp(0.0, 1.0);
                    inside + (1.0 - inside) * ring
                }
            })
            .collect();
        let h: Vec<f64> = footprint.iter().map(|m| hp + (h0 - hp) * m).collect();
        let s = h.iter().map(|h| (1.0 - law.phi0) * h).collect();
        let w = h.iter().map(|h| law.phi0 * h).collect();
        let b = footprint.iter().zip(&matrix).map(|(m, pi)| pi * (1.0 - law.phi0) * (h0 - hp) * m).collect();
        let film = PoroFilm::new(n, dx, law, s, w, b);
        let stage = PoroStage {
            params: params.clone(),
            film,
            base_residual: self.material.residual.clone(),
            base_young: self.material.young.clone(),
            footprint,
            matrix,
            h0,
            hp,
            substeps_taken: 0,
        };
        stage.swell(&mut self.material);
        self.poro = Some(Box::new(stage));
        // The modulus will vary: the bending remainder runs from now on.
        self.solver.mark_variable_modulus();
        self.solver.set_material(&self.params, &self.material);
        self.solver.refresh(&self.params, &mut self.state, &self.material);
        Ok(())
    }

    /// The poroelastic stage, when the effect is on.
    pub fn poro(&self) -> Option<&PoroStage> {
        self.poro.as_deref()
    }

    /// Mutable access to the poroelastic stage (tests, studies).
    pub fn poro_mut(&mut self) -> Option<&mut PoroStage> {
        self.poro.as_deref_mut()
    }

    /// Runs the poroelastic stage of one plate step (nothing without the
    /// effect).
    pub(crate) fn poro_stage(&mut self) -> Result<(), PlateError> {
        let Some(stage) = self.poro.as_deref_mut() else { return Ok(()) };
        let m = stage.params.substeps;
        let dt = self.params.dt / m as f64;
        let PoroStage { film, base_residual, base_young, footprint, substeps_taken, .. } = stage;
        let material = &mut self.material;
        let mut e_max = 0.0f64;
        for k in 0..m {
            let r = if k + 1 < m {
                film.step(dt)
            } else {
                // The last sub-step hands each row to the FvK film (P11–P12)
                // as soon as it is updated.
                let (law, n) = (film.law, film.n);
                film.step_with(dt, |j, s, w| {
                    let e = swell_row(&law, n, j, s, w, base_residual, base_young, footprint, material);
                    e_max = e_max.max(e);
                })
            };
            r.map_err(|c| {
                PlateError::Poro(PoroError::Diverged {
                    step: self.state.step + 1,
                    quantity: c.quantity,
                    i: c.i,
                    j: c.j,
                    value: c.value,
                    explicit: film.explicit_number,
                })
            })?;
            *substeps_taken += 1;
        }
        // The stabilised split needs E_ref ≥ E/2; a drying, stiffening
        // film re-derives it.
        if e_max > 2.0 * self.solver.e_ref() {
            self.solver.set_material(&self.params, &self.material);
        }
        Ok(())
    }
}

/// P11–P12 on grid row `j` of `n`, from the row's new contents `s`, `w`:
/// `ε⁰ = ε⁰_base − β (φ − φ₀) χ I`, `E = E_base (1 + χ (E(φ)/E − 1))`.
/// Returns the row's largest modulus.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn swell_row(
    law: &Law,
    n: usize,
    j: usize,
    s: &[f64],
    w: &[f64],
    base_residual: &ResidualStrain,
    base_young: &Field2,
    footprint: &[f64],
    material: &mut Material,
) -> f64 {
    let row = j * n..(j + 1) * n;
    let (s, w, chi) = (&s[..n], &w[..n], &footprint[row.clone()][..n]);
    let (bxx, byy) = (&base_residual.xx.data[row.clone()][..n], &base_residual.yy.data[row.clone()][..n]);
    let ey = &base_young.data[row.clone()][..n];
    let r = &mut material.residual;
    let (xx, yy) = (&mut r.xx.data[row.clone()][..n], &mut r.yy.data[row.clone()][..n]);
    let young = &mut material.young.data[row][..n];
    let mut e_max = 0.0f64;
    for k in 0..n {
        let phi = w[k] / (s[k] + w[k]);
        let sw = law.beta * (phi - law.phi0) * chi[k];
        xx[k] = bxx[k] - sw;
        yy[k] = byy[k] - sw;
        let e = ey[k] * (1.0 + chi[k] * (law.modulus_factor(phi) - 1.0));
        young[k] = e;
        e_max = e_max.max(e);
    }
    e_max
}
