//! Rod step cost versus node count (`docs/performance.md`):
//! ns per node-step, headless, for the helix-in-a-tube scene with every
//! effect a flow scene uses switched on — twist, projection walls, Cox drag
//! in Poiseuille flow, damping — at n = 100, 1000 and 10000. Each size runs
//! at half its stable step (bending limit ∝ Δ^{3/2}). Criterion reports time
//! per step; divide by the node count (printed) for ns per node-step.
//!
//! `rod_step_self_contact`: the `helix_tube_3x` scene (twist, projection
//! walls, growth, damping) at n = 1000, with and without the
//! `self_contact` effect, after the initial noise has relaxed: the cost of
//! the contact stage's neighbour list and narrow phase on top of the step.

use biofilm::models::{BuildMode, rod::RodModel, rod::stable_step};
use biofilm::preset;
use biofilm::sim::Model;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

fn scene(n: usize) -> RodModel {
    // Node noise at 2.5% of the edge length for every n (the preset's 0.005 at n = 100).
    let sets = [
        format!("rod.n={n}"),
        r#"effects=["twist","walls","damping","fluid_drag"]"#.to_string(),
        format!("rod.initial.perturbation={:e}", 0.5 / n as f64),
    ];
    let s = preset::load("helix_tube_flow", &sets).expect("bundled preset");
    let (h, _) = stable_step(&s).expect("a rod scene");
    let sets = [sets[0].clone(), sets[1].clone(), sets[2].clone(), format!("dt={:e}", 0.5 * h)];
    let s = preset::load("helix_tube_flow", &sets).expect("bundled preset");
    let mut m = RodModel::build(&s, BuildMode::Run).expect("building");
    // Let the initial noise relax so that the projection does its usual work.
    for _ in 0..200 {
        m.step().expect("warm-up step");
    }
    m
}

fn rod_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("rod_step_all_effects");
    for n in [100usize, 1000, 10000] {
        let mut m = scene(n);
        let nodes = m.pipe.world.rod.nodes() as u64;
        eprintln!("n = {n}: {nodes} nodes, stages {:?}", m.stages());
        g.throughput(Throughput::Elements(nodes));
        g.bench_function(BenchmarkId::from_parameter(n), |b| b.iter(|| m.step().expect("step")));
    }
    g.finish();
}

fn contact_scene(n: usize, contact: bool) -> RodModel {
    let effects = if contact {
        r#"effects=["twist","walls","self_contact","growth","damping"]"#
    } else {
        r#"effects=["twist","walls","growth","damping"]"#
    };
    let mut sets =
        vec![format!("rod.n={n}"), effects.to_string(), format!("rod.initial.perturbation={:e}", 0.5 / n as f64)];
    let s = preset::load("helix_tube_3x", &sets).expect("bundled preset");
    let (h, _) = stable_step(&s).expect("a rod scene");
    sets.push(format!("dt={:e}", 0.5 * h));
    let s = preset::load("helix_tube_3x", &sets).expect("bundled preset");
    let mut m = RodModel::build(&s, BuildMode::Run).expect("building");
    for _ in 0..2000 {
        m.step().expect("warm-up step");
    }
    m
}

fn rod_step_self_contact(c: &mut Criterion) {
    let mut g = c.benchmark_group("rod_step_self_contact");
    for contact in [false, true] {
        let mut m = contact_scene(1000, contact);
        g.throughput(Throughput::Elements(m.pipe.world.rod.nodes() as u64));
        let name = if contact { "on" } else { "off" };
        g.bench_function(BenchmarkId::new("n1000", name), |b| b.iter(|| m.step().expect("step")));
    }
    g.finish();
}

criterion_group!(benches, rod_step, rod_step_self_contact);
criterion_main!(benches);
