//! Constitutive laws of the depth-averaged poroelastic film
//! (`docs/poroelastic.md`, eqs. P1–P6).
//!
//! A column of film holds solid (network) `s`, liquid `w` and osmotically
//! active matrix `b ≤ s`, volumes per area; its thickness is `h = s + w`
//! (incompressible constituents), its liquid fraction `φ = w/h` and its
//! matrix concentration `c = b/h`. Bonded to the agar and to its neighbours,
//! the network swells vertically (oedometric); its free top carries no load,
//! so the pore pressure equals the vertical effective stress:
//!
//! ```text
//! p(φ) = M (φ − φ₀)/(1 − φ)                  (P1, M = E(1−ν)/((1+ν)(1−2ν)))
//! Π(c) = Π₀ (c/c₀)^a,  c₀ = 1 − φ₀            (P2)
//! ψ    = p − Π                               (P3, water potential)
//! k(φ) = k₀ · {φ/φ₀ | KC | 1}                (P4)
//! M_s  = (1−φ) ∂ψ/∂φ|_{s,b} = M (1−φ₀)/(1−φ) + a Π     (P5)
//! E(φ) = E ((1−φ)/(1−φ₀))^m                  (P6)
//! ```
//!
//! `(1−φ₀)/(1−φ) − 1` is the network's volumetric strain at fixed solid
//! content, so `p` is linear elasticity in it.

use super::params::{PermeabilityLaw, PoroParams};
use crate::plate::PlateParams;

/// `x^e`, with integer exponents by repeated multiplication.
#[inline(always)]
pub(crate) fn pow_of(x: f64, e: f64, e_int: Option<i32>) -> f64 {
    match e_int {
        Some(0) => 1.0,
        Some(1) => x,
        Some(2) => x * x,
        Some(k) => x.powi(k),
        None => x.powf(e),
    }
}

pub(crate) fn as_int(e: f64) -> Option<i32> {
    (e.fract() == 0.0 && e.abs() < 64.0).then_some(e as i32)
}

/// The laws with their constants (built from validated parameters).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Law {
    /// As-prepared liquid fraction `φ₀`.
    pub phi0: f64,
    /// Oedometric modulus `M` of the network.
    pub m_oed: f64,
    /// Osmotic pressure `Π₀` of the as-prepared matrix.
    pub pi0: f64,
    /// Osmotic exponent `a`.
    pub a: f64,
    a_int: Option<i32>,
    /// `k₀/μ`.
    pub k_mu: f64,
    /// Permeability law.
    pub perm: PermeabilityLaw,
    /// Agar water potential `ψ_a`.
    pub psi_agar: f64,
    /// Agar conductance `L_a`.
    pub l_agar: f64,
    /// Lubrication prefactor `1/(3 η_b)`.
    pub lub: f64,
    /// Swelling coefficient `β`.
    pub beta: f64,
    /// Modulus exponent `m`.
    pub m_e: f64,
    m_int: Option<i32>,
}

impl Law {
    /// The laws of `p` on `plate`'s film (its `E` and `ν` give `M`).
    pub fn new(p: &PoroParams, plate: &PlateParams) -> Self {
        let nu = plate.poisson;
        Self {
            phi0: p.phi0,
            m_oed: plate.young * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu)),
            pi0: p.osmotic_pressure,
            a: p.osmotic_exponent,
            a_int: as_int(p.osmotic_exponent),
            k_mu: p.permeability / p.liquid_viscosity,
            perm: p.permeability_law,
            psi_agar: p.agar_potential,
            l_agar: p.agar_conductance,
            lub: 1.0 / (3.0 * p.film_viscosity),
            beta: p.beta(),
            m_e: p.modulus_exponent,
            m_int: as_int(p.modulus_exponent),
        }
    }

    /// Pore pressure `p(φ)` (P1).
    #[inline(always)]
    pub fn pore_pressure(&self, phi: f64) -> f64 {
        self.m_oed * (phi - self.phi0) / (1.0 - phi)
    }

    /// Osmotic pressure `Π(c)` of matrix concentration `c` (P2).
    #[inline(always)]
    pub fn osmotic(&self, conc: f64) -> f64 {
        self.pi0 * pow_of(conc / (1.0 - self.phi0), self.a, self.a_int)
    }

    /// Water potential `ψ = p − Π` (P3) of a column with liquid fraction
    /// `phi` and matrix share `theta = b/s` of its solid.
    pub fn potential(&self, phi: f64, theta: f64) -> f64 {
        self.pore_pressure(phi) - self.osmotic(theta * (1.0 - phi))
    }

    /// `k(φ)/μ` (P4).
    #[inline(always)]
    pub fn conductivity(&self, phi: f64) -> f64 {
        match self.perm {
            PermeabilityLaw::Linear => self.k_mu * phi / self.phi0,
            PermeabilityLaw::KozenyCarman => {
                let r = phi / self.phi0;
                let q = (1.0 - self.phi0) / (1.0 - phi);
                self.k_mu * r * r * r * q * q
            }
            PermeabilityLaw::Constant => self.k_mu,
        }
    }

    /// Swelling modulus `M_s` (P5) from `φ` and the osmotic pressure `Π`
    /// of the column.
    #[inline(always)]
    pub fn swelling_modulus_with(&self, phi: f64, pi: f64) -> f64 {
        self.m_oed * (1.0 - self.phi0) / (1.0 - phi) + self.a * pi
    }

    /// `M_s` (P5) at liquid fraction `phi`, matrix share `theta`.
    pub fn swelling_modulus(&self, phi: f64, theta: f64) -> f64 {
        self.swelling_modulus_with(phi, self.osmotic(theta * (1.0 - phi)))
    }

    /// Consolidation coefficient `c = k(φ) M_s/μ`.
    pub fn consolidation(&self, phi: f64, theta: f64) -> f64 {
        self.conductivity(phi) * self.swelling_modulus(phi, theta)
    }

    /// Modulus factor `E(φ)/E` (P6).
    #[inline(always)]
    pub fn modulus_factor(&self, phi: f64) -> f64 {
        pow_of((1.0 - phi) / (1.0 - self.phi0), self.m_e, self.m_int)
    }

    /// The liquid fraction at which material of matrix share `theta` is in
    /// equilibrium with the agar, `ψ(φ) = ψ_a` (ψ increases with φ, from
    /// `−M φ₀ − Π(θ)` at φ = 0 to +∞; bisection to 1e-14). 0 when the agar
    /// drains it dry.
    pub fn equilibrium_phi(&self, theta: f64) -> f64 {
        let f = |phi: f64| self.potential(phi, theta) - self.psi_agar;
        let (mut lo, mut hi) = (0.0, 1.0 - 1e-15);
        if f(lo) >= 0.0 {
            return 0.0;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo < 1e-14 {
                break;
            }
        }
        0.5 * (lo + hi)
    }
}
