//! The rod step as a list of named stages, built once from the scene's
//! effects (see [`super::stages`] for the order and the equations).

use super::build::build_rod;
use super::contact::projection::SelfContactProjector;
use super::dof::Dof;
use super::ends::PrescribeEnds;
use super::error::RodError;
use super::geometry::Geometry;
use super::params::RodParams;
use super::projection::Projector;
use super::stages::{
    ElasticForces, FiniteGuard, Project, Stage, TwistSolve, UpdateFrames, VelocityUpdate, VerletPredict, WallProjection,
};
use super::twist::{self, TwistSolver};
use super::world::{Counters, DragField, Energies, RodWorld};
use super::{bending, frames};
use crate::math::DVec3;
use std::time::{Duration, Instant};

/// A failed step: which stage, and why.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("stage `{stage}`: {error}")]
pub struct StageError {
    /// The stage that failed.
    pub stage: &'static str,
    /// What went wrong.
    pub error: RodError,
}

/// The effects a rod pipeline is assembled from.
#[derive(Default)]
pub struct RodEffects {
    /// Simulate twist (quasistatic θ, twist energy and holonomy force).
    pub twist: bool,
    /// Explicit force stages (gravity, loads, wall penalty), in order.
    pub forces: Vec<Box<dyn Stage>>,
    /// Stages adding to the implicit drag field (fluid drag, damping).
    pub implicit: Vec<Box<dyn Stage>>,
    /// Walls enforced inside the projection.
    pub wall_projection: Option<Box<dyn WallProjection>>,
    /// Self-contact enforced inside the projection.
    pub self_contact: Option<Box<SelfContactProjector>>,
    /// Stages run after the positions are final and before the frames are
    /// updated (growth).
    pub post: Vec<Box<dyn Stage>>,
}

/// A rod and the ordered stages that step it.
pub struct RodPipeline {
    /// The rod world.
    pub world: RodWorld,
    stages: Vec<Box<dyn Stage>>,
    /// Index of the projection stage (run once more by
    /// [`Self::settle_on_walls`]).
    project: usize,
    /// Whether the scene has projection walls.
    walls: bool,
    timings: Vec<Duration>,
    timing: bool,
}

impl RodPipeline {
    /// Builds the rod from its parameters and assembles the stages.
    pub fn new(params: RodParams, dt: f64, effects: RodEffects, rng: &mut impl rand::Rng) -> Result<Self, StageError> {
        let rod = build_rod(&params, rng);
        Self::from_rod(rod, params, dt, effects)
    }

    /// Assembles the stages around an existing rod state.
    pub fn from_rod(
        rod: super::state::Rod,
        params: RodParams,
        dt: f64,
        effects: RodEffects,
    ) -> Result<Self, StageError> {
        let n = rod.nodes();
        let has_drag = !effects.implicit.is_empty();
        let mut world = RodWorld {
            rod,
            params,
            dt,
            geo: Geometry::default(),
            force: vec![DVec3::ZERO; n],
            drag: has_drag.then(DragField::default),
            x_prev: vec![DVec3::ZERO; n],
            projector: Projector::default(),
            twist_solver: TwistSolver::default(),
            projection: Default::default(),
            twist: Default::default(),
            contacts: Vec::new(),
            self_contacts: Vec::new(),
            self_gap: f64::INFINITY,
            active: Vec::new(),
            push: vec![DVec3::ZERO; n],
            inv_mass: vec![0.0; n],
            counters: Counters::default(),
            twist_on: effects.twist,
            dof_scratch: Vec::new(),
            clamp_torques: [0.0; 2],
        };
        if let Some(d) = &mut world.drag {
            d.resize(n);
        }
        // A held end has a reaction, read from every step's multipliers.
        if world.rod.dof.first().is_some_and(|d| *d != Dof::Free)
            || world.rod.dof.last().is_some_and(|d| *d != Dof::Free)
        {
            world.projector.min_iterations = 1;
        }
        let walls = effects.wall_projection.is_some();
        let contacts = walls || effects.self_contact.is_some();
        let overdamped = world.params.inertia == super::params::Inertia::Overdamped;
        let mut stages: Vec<Box<dyn Stage>> = vec![Box::new(ElasticForces)];
        stages.extend(effects.forces);
        stages.extend(effects.implicit);
        if overdamped {
            stages.push(Box::new(super::overdamped::OverdampedPredict::default()));
        } else {
            stages.push(Box::new(VerletPredict::default()));
        }
        if world.rod.drive_start.is_some() || world.rod.drive_end.is_some() {
            stages.push(Box::new(PrescribeEnds));
        }
        let project = stages.len();
        stages.push(Box::new(Project { walls: effects.wall_projection, self_contact: effects.self_contact }));
        stages.push(Box::new(VelocityUpdate { contacts }));
        stages.extend(effects.post);
        stages.push(Box::new(UpdateFrames));
        if effects.twist {
            stages.push(Box::new(TwistSolve));
        }
        stages.push(Box::new(FiniteGuard));
        let timings = vec![Duration::ZERO; stages.len()];
        let mut p = Self { world, stages, project, walls, timings, timing: false };
        p.initialize().map_err(|error| StageError { stage: "initialize", error })?;
        Ok(p)
    }

    /// With projection walls, projects the rod onto the walls' clearance and
    /// its edge lengths, positions only (velocities kept), then redoes the
    /// initial frames and twist. For the initial rod, after the scene has
    /// checked that no node lies outside the walls: a node that starts
    /// closer than `r_f` to a wall (a clamp on the wall at a grazing angle)
    /// would otherwise be pushed out by the first step's projection, and the
    /// velocity update would turn that push and the edge corrections it
    /// causes into velocity (0.026 of overlap at h = 1e-3 gave a kinetic
    /// energy of 4e3 and the run diverged, `tests/hard.rs`). No-op without
    /// walls.
    pub fn settle_on_walls(&mut self) -> Result<(), StageError> {
        if !self.walls {
            return Ok(());
        }
        let w = &mut self.world;
        w.x_prev.clone_from(&w.rod.x);
        let s = &mut self.stages[self.project];
        s.run(w).map_err(|error| StageError { stage: s.name(), error })?;
        w.counters = Counters::default();
        self.initialize().map_err(|error| StageError { stage: "initialize", error })
    }

    /// Initial frames and twist (paper §2.2.7, "Initialization").
    fn initialize(&mut self) -> Result<(), RodError> {
        let w = &mut self.world;
        frames::transport_u0(&mut w.rod)?;
        w.geo.update(&w.rod)?;
        twist::update_end_holonomy(&mut w.rod, &w.geo);
        if w.twist_on {
            let p = &w.params;
            w.twist = w.twist_solver.solve(&mut w.rod, p.beta, p.twist_tol, p.twist_max_iter)?;
        }
        Ok(())
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<(), StageError> {
        if self.timing {
            for (s, t) in self.stages.iter_mut().zip(&mut self.timings) {
                let start = Instant::now();
                s.run(&mut self.world).map_err(|error| StageError { stage: s.name(), error })?;
                *t += start.elapsed();
            }
        } else {
            for s in &mut self.stages {
                s.run(&mut self.world).map_err(|error| StageError { stage: s.name(), error })?;
            }
        }
        Ok(())
    }

    /// Names of the stages in the order they run.
    pub fn stage_names(&self) -> Vec<&'static str> {
        self.stages.iter().map(|s| s.name()).collect()
    }

    /// Turns per-stage wall-clock timing on or off (off by default: it costs
    /// two clock reads per stage per step).
    pub fn set_timing(&mut self, on: bool) {
        self.timing = on;
    }

    /// Accumulated wall time per stage (zero unless timing is on).
    pub fn stage_times(&self) -> Vec<(&'static str, Duration)> {
        self.stages.iter().map(|s| s.name()).zip(self.timings.iter().copied()).collect()
    }

    /// Energies at the current state.
    pub fn energies(&self) -> Energies {
        let w = &self.world;
        Energies {
            bend: bending::energy(&w.geo, &w.rod.rest, w.params.alpha),
            twist: if w.twist_on { twist::energy(&w.rod.theta, &w.rod.rest, w.params.beta) } else { 0.0 },
            kinetic: w.rod.kinetic_energy(),
            potential: self.stages.iter().map(|s| s.potential(w)).sum(),
        }
    }
}
