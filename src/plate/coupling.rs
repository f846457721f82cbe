//! How the cellular automaton drives the film in the coupled Fig. 9 scene
//! (paper §3.3): the number of plate steps per automaton step and the
//! factor on the automaton's residual strain, and the width of the
//! footprint's edge. The alternation itself lives in `models::plate`.

/// `[coupling]`: how the automaton and the plate alternate.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct CouplingParams {
    /// Plate steps after each automaton step (M of §3.3). Default 20.
    pub plate_steps: u64,
    /// Factor multiplying the automaton's ε⁰ before it enters the plate
    /// (the automaton's one-step strains are O(0.05), docs/results.md). The
    /// `[denoise]` filter's μ, λ, tol and target_error refer to the scaled strain (ROF is
    /// not scale invariant). Default 1.
    pub strain_scale: f64,
    /// Width `w` (length units) of the `tanh` edge of the colony's
    /// footprint: the film's mask and the factor on ε⁰ are `½(1 +
    /// tanh(s/w))`, `s` the signed distance to the footprint's edge
    /// (`plate::film::smooth_footprint`); 0 keeps the sharp `0/1` footprint.
    /// Default 0.
    pub footprint_width: f64,
}

impl Default for CouplingParams {
    fn default() -> Self {
        Self { plate_steps: 20, strain_scale: 1.0, footprint_width: 0.0 }
    }
}

impl CouplingParams {
    /// Range checks.
    pub fn validate(&self) -> Result<(), crate::check::Invalid> {
        if self.plate_steps == 0 {
            return Err(crate::check::Invalid::new("plate_steps", 0, "an integer >= 1"));
        }
        crate::check::finite("strain_scale", self.strain_scale)?;
        crate::check::non_negative("footprint_width", self.footprint_width)
    }
}
