//! The perception-planning-correction-control loop: [`ClosedLoop::run`] runs one episode of
//! any method, a step at a time through [`EpisodeRun`].

use hand_sim::Simulator;

use crate::episode_run::{EpisodeRun, Perception};
use crate::error::Result;
use crate::loop_config::LoopConfig;
use crate::loop_parts::LoopParts;
use crate::methods::{Correction, Method};
use crate::observer::{NoObserver, StepObserver};
use crate::planner::Planner;
use crate::record::EpisodeRecord;
use crate::seeds::Seeds;
use crate::task_world::TaskAssets;

/// Makes a fresh world of some engine for an episode (see [`ClosedLoop::with_engine`]).
pub type WorldFactory<'a> = dyn Fn(&TaskAssets) -> Result<Box<dyn Simulator>> + Sync + 'a;

/// How one episode runs, besides its method and seeds: every field defaults to the plain
/// episode (a fresh world of the loop's engine, no observer, the camera).
#[derive(Default)]
pub struct RunOptions<'r> {
    /// The world to run in (any engine; None: a fresh one from the loop's factory).
    pub world: Option<&'r mut dyn Simulator>,
    /// Shown every control update before its command is executed, and every step's record
    /// (None: nothing; the episode is the same either way).
    pub observer: Option<&'r mut dyn StepObserver>,
    /// Where the pose comes from (default: the camera).
    pub perception: Perception,
}

impl std::fmt::Debug for RunOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunOptions")
            .field("world", &self.world.as_ref().map(|w| w.engine()))
            .field("observer", &self.observer.is_some())
            .field("perception", &self.perception)
            .finish()
    }
}

/// Runs episodes of any method against one planner.
pub struct ClosedLoop<'a> {
    assets: &'a TaskAssets,
    planner: &'a dyn Planner,
    config: LoopConfig,
    engine: Option<&'a WorldFactory<'a>>,
}

impl std::fmt::Debug for ClosedLoop<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ClosedLoop")
            .field("config", &self.config)
            .finish_non_exhaustive()
    }
}

impl<'a> ClosedLoop<'a> {
    /// A loop over `assets` planning with `planner`.
    pub fn new(assets: &'a TaskAssets, planner: &'a dyn Planner, config: LoopConfig) -> Self {
        Self {
            assets,
            planner,
            config,
            engine: None,
        }
    }

    /// The same loop, its episodes (in [`ClosedLoop::run`], and so in campaigns) in worlds
    /// made by `engine` instead of the assets' own ([`TaskAssets::simulator`]).
    pub fn with_engine(self, engine: &'a WorldFactory<'a>) -> Self {
        Self {
            engine: Some(engine),
            ..self
        }
    }

    /// The task's assets (and the engine of their worlds).
    pub fn assets(&self) -> &'a TaskAssets {
        self.assets
    }

    /// The loop's settings.
    pub fn config(&self) -> &LoopConfig {
        &self.config
    }

    /// The loop's planner.
    pub fn planner(&self) -> &'a dyn Planner {
        self.planner
    }

    /// What its episodes share.
    pub fn parts(&self) -> LoopParts<'_> {
        LoopParts {
            assets: self.assets,
            planner: self.planner,
            config: &self.config,
        }
    }

    /// A fresh world of the loop's engine ([`ClosedLoop::with_engine`]'s factory, by default
    /// [`TaskAssets::simulator`]).
    pub fn world(&self) -> Result<Box<dyn Simulator>> {
        match self.engine {
            Some(make) => make(self.assets),
            None => self.assets.simulator(),
        }
    }

    /// One episode of `method` from the random initial state of `seeds.state`, diffusion
    /// noise from `seeds.noise`, run as `options` say. A drop ends the episode early
    /// (recorded, not an error).
    pub fn run(
        &self,
        method: &Method,
        seeds: Seeds,
        options: RunOptions<'_>,
    ) -> Result<EpisodeRecord> {
        let correction = method.correction(self.assets, &self.config)?;
        self.run_correction((method.name(), correction), seeds, options)
    }

    /// The episode of `method` from `seeds` in `world`, ready to run a step at a time
    /// ([`EpisodeRun::control`], [`EpisodeRun::execute`]), its pose from the camera.
    pub fn start<'w>(
        &'w self,
        method: &Method,
        world: &mut dyn Simulator,
        seeds: Seeds,
    ) -> Result<EpisodeRun<'w>> {
        let correction = method.correction(self.assets, &self.config)?;
        EpisodeRun::start(
            self.parts(),
            world,
            (method.name(), correction),
            seeds,
            Perception::Camera,
        )
    }

    /// [`ClosedLoop::run`] with a correction built already, recorded under `name`.
    pub fn run_correction(
        &self,
        (name, correction): (&str, Box<dyn Correction + '_>),
        seeds: Seeds,
        options: RunOptions<'_>,
    ) -> Result<EpisodeRecord> {
        let mut fresh = None;
        let world: &mut dyn Simulator = match options.world {
            Some(world) => world,
            None => fresh.insert(self.world()?).as_mut(),
        };
        let mut none = NoObserver;
        let observer = options.observer.unwrap_or(&mut none);
        let mut run = EpisodeRun::start(
            self.parts(),
            world,
            (name, correction),
            seeds,
            options.perception,
        )?;
        while !run.is_done() {
            let cycle = run.control(&*world)?;
            run.execute(world, cycle, observer)?;
        }
        Ok(run.finish(&*world))
    }
}
