//! A correction of your own, written outside the task crate and run in a campaign beside the
//! paper's baseline on validation seeds: the plan's targets with each finger's last joint
//! pressed a little further in. `cargo run --release --example a_correction_of_your_own --
//! [TRIALS] [OUT_DIR]` (default 2 trials into a fresh temporary directory).

use dexterous::lab::{run_campaign, summarise, CampaignConfig};
use dexterous::task::methods::{add, built_in_named, BuildCorrection};
use dexterous::task::{
    task_model_dir, ClosedLoop, Command, Corrected, Correction, DiffusionPlanner,
};
use dexterous::task::{LoopConfig, Method, PlannerConfig, Result, StepContext, Task, TaskAssets};

/// The correction of one episode: q_t + a_t, each finger's distal joint `extra_rad` further.
struct PressHarder {
    extra_rad: f64,
}

impl Correction for PressHarder {
    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected> {
        let mut targets = add(&ctx.origin, &ctx.action);
        for finger in 0..3 {
            targets[4 * finger + 3] += self.extra_rad; // joints 3, 7, 11: index, middle, thumb tips
        }
        Ok(Corrected::plain(Command::Hold(targets)))
    }
}

/// The method: its own setting, and a fresh correction for each episode.
struct PressHarderMethod {
    extra_rad: f64,
}

impl BuildCorrection for PressHarderMethod {
    fn build<'a>(&self, _: &'a TaskAssets, _: &LoopConfig) -> Result<Box<dyn Correction + 'a>> {
        Ok(Box::new(PressHarder {
            extra_rad: self.extra_rad,
        }))
    }
}

fn main() -> anyhow::Result<()> {
    let arg = |i: usize| std::env::args().nth(i);
    let trials: usize = arg(1).map_or(Ok(2), |s| s.parse())?;
    let out = arg(2).map_or_else(
        || std::env::temp_dir().join(format!("own-{}", std::process::id())),
        Into::into,
    );
    let mine = Method::new(
        "press-harder",
        [0, 158, 115],
        PressHarderMethod { extra_rad: 0.05 },
    )?
    .with_settings(serde_json::json!({ "extra_rad": 0.05 }));
    let methods = vec![built_in_named("baseline")?, mine];
    let assets = TaskAssets::load(&TaskAssets::default_dir())?;
    let planner = DiffusionPlanner::load(&task_model_dir(Task::Turn), PlannerConfig::default())?;
    let closed_loop = ClosedLoop::new(&assets, &planner, LoopConfig::default());
    let names: Vec<String> = methods.iter().map(|m| m.name().to_string()).collect();
    let config = CampaignConfig {
        methods,
        trials,
        seed: 5000,
        jobs: 2,
        out: out.clone(),
        resume: false,
        shard: None,
    };
    let done = run_campaign(&closed_loop, &config, &|done, total, _| {
        eprintln!("trial {done}/{total}")
    })?;
    print!("{}", summarise(&done, &names)?.markdown());
    println!("the trials are in {}", out.display());
    Ok(())
}
