//! `biofilm denoise`: TV-filters a 2D field stored in a file.

use super::input;
use crate::cli::DenoiseArgs;
use crate::denoise::{TvMethod, TvParams, TvSolver};
use crate::field_io;
use anyhow::Result;
use std::path::Path;

/// Reads a field, filters it, writes it, prints the report.
pub(super) fn denoise_file(a: &DenoiseArgs) -> Result<()> {
    let method = match a.method.as_str() {
        "isotropic" => TvMethod::Isotropic,
        "anisotropic" => TvMethod::Anisotropic,
        "paper_1d" => TvMethod::Paper1d,
        m => return Err(input(format!("--method {m}: expected isotropic, anisotropic or paper_1d"))),
    };
    let solver = match a.solver.as_str() {
        "auto" => TvSolver::Auto,
        "split_bregman" => TvSolver::SplitBregman,
        "chambolle_pock" => TvSolver::ChambollePock,
        m => return Err(input(format!("--solver {m}: expected auto, split_bregman or chambolle_pock"))),
    };
    let p = TvParams {
        method,
        mu: a.mu,
        lambda: a.lambda,
        tol: a.tol,
        max_iter: a.max_iter,
        solver,
        target_error: a.target_error,
        ..TvParams::default()
    };
    p.validate().map_err(|e| input(format!("--{e}")))?;
    if a.output.exists() && !a.force {
        return Err(input(format!("{} exists: pass --force to overwrite it", a.output.display())));
    }
    let f = read_field(a)?;
    let start = std::time::Instant::now();
    let (g, r) = crate::denoise::denoise(&f, &p).map_err(|e| input(e.to_string()))?;
    let secs = start.elapsed().as_secs_f64();
    let written =
        if is_npy(&a.output) { field_io::write_npy(&a.output, &g) } else { field_io::write_raw_f64(&a.output, &g) };
    written.map_err(|e| input(e.to_string()))?;
    println!(
        "{}x{} field: {} iterations of {} ({}), final RMS change {:.3e}{}, {:.3} s; wrote {}",
        f.nx,
        f.ny,
        r.iterations,
        match p.resolved_solver() {
            TvSolver::ChambollePock => "Chambolle–Pock",
            _ => "split Bregman",
        },
        if r.converged { "converged" } else { "iteration cap reached" },
        r.final_change,
        r.error_bound.map_or(String::new(), |b| format!(", certified RMS distance to the ROF minimiser ≤ {b:.2e}")),
        secs,
        a.output.display()
    );
    Ok(())
}

fn is_npy(p: &Path) -> bool {
    p.extension().is_some_and(|e| e == "npy")
}

/// The input field: `.npy`, or raw little-endian f64 of `--shape NXxNY`.
fn read_field(a: &DenoiseArgs) -> Result<crate::field::Field2> {
    if is_npy(&a.input) {
        return field_io::read_npy(&a.input).map_err(|e| input(e.to_string()));
    }
    let shape = a.shape.as_deref().ok_or_else(|| input("a raw input needs --shape NXxNY"))?;
    let (nx, ny) = shape
        .split_once('x')
        .and_then(|(x, y)| Some((x.trim().parse::<usize>().ok()?, y.trim().parse::<usize>().ok()?)))
        .ok_or_else(|| input(format!("--shape {shape}: expected NXxNY, e.g. 512x512")))?;
    field_io::read_raw_f64(&a.input, nx, ny).map_err(|e| input(e.to_string()))
}
