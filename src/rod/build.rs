//! Building the initial rod from its parameters (paper §2.2.7,
//! "Initialization"): node positions, reference lengths, boundary
//! conditions, the Bishop frame at edge 0, the clamps and the end drives.

use super::dof::Dof;
use super::ends::{EndDrive, held_node};
use super::params::{EndKind, EndParams, RodParams};
use super::state::{Clamp, Rod};
use crate::math::{DVec3, any_perpendicular};
use rand::Rng;

/// Builds the initial rod. `rng` drives the random perturbation only.
///
/// Nodes are placed along the straight axis with spacing Δ (see
/// [`RodParams::edge_length`]); free nodes are then displaced transversally
/// by the sine bow and a uniform random offset in the disc of radius
/// `perturbation`; the reference lengths are those of the resulting edges,
/// so the rod starts unstressed in stretching and the perturbation adds a
/// slight excess length (paper §2.2.7, Fig. 4 set-up).
pub fn build_rod(p: &RodParams, rng: &mut impl Rng) -> Rod {
    let dir = DVec3::from_array(p.initial.direction).normalize();
    let origin = DVec3::from_array(p.initial.origin);
    let bow_dir = {
        let b = DVec3::from_array(p.initial.bow_direction);
        let b = b - dir * dir.dot(b);
        if b.length() > 1e-12 { b.normalize() } else { any_perpendicular(dir) }
    };
    let (e1, e2) = (bow_dir, dir.cross(bow_dir));
    let nodes = p.n + 2;
    let dx = p.edge_length();
    let s0 = if p.start.kind.is_clamp() { -0.5 * dx } else { 0.0 };

    let mut dof = vec![Dof::Free; nodes];
    let axis = Dof::Line(dir);
    match p.start.kind {
        EndKind::Free => {}
        EndKind::Pinned => dof[0] = Dof::Fixed,
        EndKind::Roller => dof[0] = axis,
        EndKind::Clamped => (dof[0], dof[1]) = (Dof::Fixed, Dof::Fixed),
        EndKind::SlidingClamp => (dof[0], dof[1]) = (axis, axis),
    }
    match p.end.kind {
        EndKind::Free => {}
        EndKind::Pinned => dof[nodes - 1] = Dof::Fixed,
        EndKind::Roller => dof[nodes - 1] = axis,
        EndKind::Clamped => (dof[nodes - 2], dof[nodes - 1]) = (Dof::Fixed, Dof::Fixed),
        EndKind::SlidingClamp => (dof[nodes - 2], dof[nodes - 1]) = (axis, axis),
    }

    let x: Vec<DVec3> = (0..nodes)
        .map(|i| {
            let s = s0 + i as f64 * dx;
            let mut pt = origin + dir * s;
            if dof[i] == Dof::Free {
                let bow = p.initial.bow * (std::f64::consts::PI * (s / p.length).clamp(0.0, 1.0)).sin();
                pt += e1 * bow;
                if p.initial.perturbation > 0.0 {
                    // Uniform in the disc of radius `perturbation`.
                    let r = p.initial.perturbation * rng.random::<f64>().sqrt();
                    let phi = std::f64::consts::TAU * rng.random::<f64>();
                    pt += r * (phi.cos() * e1 + phi.sin() * e2);
                }
            }
            pt
        })
        .collect();
    let rest: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]).length()).collect();
    let t0 = (x[1] - x[0]).normalize();
    let u0 = any_perpendicular(t0);
    let tn = (x[nodes - 1] - x[nodes - 2]).normalize();

    let clamp = |e: &EndParams, t: DVec3, d: DVec3| {
        e.kind.is_clamp().then(|| Clamp {
            d1: (d - t * t.dot(d)).normalize(),
            angle0: e.twist_angle,
            rate: e.twist_rate,
            turn: std::f64::consts::TAU * e.twist_turns,
            ramp: e.ramp(),
        })
    };
    let drive = |e: &EndParams, start: bool| {
        let held = e.fixed_nodes();
        (e.is_displaced() && held > 0).then(|| {
            let mut x0 = [DVec3::ZERO; 2];
            for (k, xk) in x0.iter_mut().enumerate().take(held) {
                *xk = x[held_node(start, k, nodes)];
            }
            EndDrive { held, x0, displacement: DVec3::from_array(e.displacement), ramp: e.ramp() }
        })
    };
    let clamp_start = clamp(&p.start, t0, u0);
    // The far clamp's reference direction is the Bishop vector there in the
    // initial shape, so that the rod starts with only the imposed twist.
    let un = bishop_end(&x, u0);
    let clamp_end = clamp(&p.end, tn, un);
    let (drive_start, drive_end) = (drive(&p.start, true), drive(&p.end, false));

    let mut rod = Rod {
        v: vec![DVec3::ZERO; nodes],
        theta: vec![0.0; nodes - 1],
        x,
        rest,
        dof,
        u0,
        t0,
        clamp_start,
        clamp_end,
        drive_start,
        drive_end,
        end_holonomy: 0.0,
        line_density: p.line_density(),
        mass: Vec::new(),
        time: 0.0,
    };
    rod.update_masses();
    rod
}

/// u at the last edge, by space-parallel transport of `u0` along `x`.
fn bishop_end(x: &[DVec3], u0: DVec3) -> DVec3 {
    let mut u = u0;
    let mut t_prev = (x[1] - x[0]).normalize();
    for w in x.windows(2).skip(1) {
        let t = (w[1] - w[0]).normalize();
        u = crate::math::parallel_transport(u, t_prev, t).unwrap_or(u);
        t_prev = t;
    }
    u
}
