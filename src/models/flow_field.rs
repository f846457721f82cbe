//! Building the unperturbed flow a rod scene asks for: Poiseuille in the
//! tube, the corner-channel Stokes solve (cached on disk), or an imported
//! grid.

use super::{BuildError, BuildMode};
use crate::flow::{CornerFlow, GridField, Poiseuille, Uniform, VelocityField};
use crate::preset::{FlowKind, FlowParams, Preset};
use glam::DVec3;
use std::path::PathBuf;
use std::sync::Arc;

/// A field that is zero everywhere: the stand-in for an expensive field
/// when only the stage plan is wanted.
pub struct ZeroField;

impl VelocityField for ZeroField {
    fn velocity(&self, _p: DVec3) -> DVec3 {
        DVec3::ZERO
    }
    fn bounds(&self) -> (DVec3, DVec3) {
        (DVec3::ZERO, DVec3::ZERO)
    }
    fn inside(&self, _p: DVec3) -> bool {
        false
    }
    fn name(&self) -> &str {
        "placeholder"
    }
}

/// Where the corner-flow cache lives: `[flow] cache_dir`, else
/// `$XDG_CACHE_HOME/biofilm/flow`, else `~/.cache/biofilm/flow`, else
/// `./cache/flow`.
pub fn cache_dir(f: &FlowParams) -> PathBuf {
    if !f.cache_dir.is_empty() {
        return PathBuf::from(&f.cache_dir);
    }
    if let Some(x) = std::env::var_os("XDG_CACHE_HOME").filter(|x| !x.is_empty()) {
        return PathBuf::from(x).join("biofilm").join("flow");
    }
    if let Some(h) = std::env::var_os("HOME").filter(|x| !x.is_empty()) {
        return PathBuf::from(h).join(".cache").join("biofilm").join("flow");
    }
    PathBuf::from("cache").join("flow")
}

/// Builds the flow of the preset's `[flow]` table, and a one-line note on
/// how it was obtained.
pub fn build(p: &Preset, mode: BuildMode) -> Result<(Arc<dyn VelocityField>, String), BuildError> {
    let f = p.flow.as_ref().ok_or_else(|| BuildError::Setup("no [flow] table".into()))?;
    match f.kind {
        FlowKind::Poiseuille => {
            let t = p.tube.ok_or_else(|| BuildError::Setup("Poiseuille flow needs a [tube]".into()))?;
            let field = Poiseuille { radius: t.radius, max_speed: f.max_speed, length: t.length };
            Ok((Arc::new(field), format!("Poiseuille, u_max = {}", f.max_speed)))
        }
        FlowKind::Corner if mode == BuildMode::Plan => {
            Ok((Arc::new(ZeroField), "corner Stokes flow (not solved by `check`)".into()))
        }
        FlowKind::Corner => {
            let c = p.channel.ok_or_else(|| BuildError::Setup("the corner flow needs a [channel]".into()))?;
            let dir = cache_dir(f);
            let (mut flow, status) = CornerFlow::load_or_solve(&c, &f.solver, &dir)
                .map_err(|e| BuildError::Setup(format!("corner-flow solve failed: {e}")))?;
            let note = match status {
                crate::flow::corner::CacheStatus::Loaded { path } => {
                    format!("corner Stokes flow loaded from {}", path.display())
                }
                crate::flow::corner::CacheStatus::Solved { path, save_error, .. } => match save_error {
                    None => format!("corner Stokes flow solved and cached in {}", path.display()),
                    Some(e) => format!("corner Stokes flow solved (cache not written: {e})"),
                },
            };
            flow.scale_velocity(f.max_speed);
            Ok((Arc::new(flow), format!("{note}, max inlet speed {}", f.max_speed)))
        }
        FlowKind::Uniform => {
            let u = DVec3::from_array(f.direction).normalize() * f.max_speed;
            // Drawn around the rod: its length in every direction.
            let (o, l) = p.rod.as_ref().map_or((DVec3::ZERO, 1.0), |r| (DVec3::from_array(r.initial.origin), r.length));
            let extent = (o - DVec3::splat(l), o + DVec3::splat(l));
            Ok((Arc::new(Uniform { velocity: u, extent }), format!("uniform, U = {u:?}")))
        }
        FlowKind::Import => {
            let mut g: GridField = crate::flow::import::read_grid_file(std::path::Path::new(&f.file))
                .map_err(|e| BuildError::Input(format!("flow.file = {:?}: {e}", f.file)))?;
            g.scale_lengths(f.length_scale);
            g.scale_velocity(f.velocity_scale);
            Ok((Arc::new(g), format!("imported from {}", f.file)))
        }
    }
}
