//! A method as a value: its registered name, its colour in figures, and what builds its
//! [`Correction`] for an episode. The built-in seven are in [`super::registry`]; a user makes
//! another with [`Method::new`] outside the crate.

use std::sync::Arc;

use crate::error::{Result, TaskError};
use crate::loop_config::LoopConfig;
use crate::methods::correction::Correction;
use crate::task_world::TaskAssets;

/// Builds a method's [`Correction`] for one episode over `assets` with the loop's `config`.
/// A `fn` of that signature is one; a struct holding the method's own settings can be
/// another.
pub trait BuildCorrection: Send + Sync {
    /// A fresh correction for one episode.
    fn build<'a>(
        &self,
        assets: &'a TaskAssets,
        config: &LoopConfig,
    ) -> Result<Box<dyn Correction + 'a>>;
}

/// The signature of a built-in method's constructor.
pub type BuildFn = for<'a> fn(&'a TaskAssets, &LoopConfig) -> Result<Box<dyn Correction + 'a>>;

impl BuildCorrection for BuildFn {
    fn build<'a>(
        &self,
        assets: &'a TaskAssets,
        config: &LoopConfig,
    ) -> Result<Box<dyn Correction + 'a>> {
        self(assets, config)
    }
}

/// What a method is to the reports besides its own results.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Role {
    /// A method like any other (the default).
    #[default]
    Method,
    /// The reference the others are compared with (the paper's baseline); reports put it
    /// first.
    Reference,
    /// Reads ground truth (the expert): the upper reference, kept out of perception's
    /// figures.
    GroundTruth,
}

/// What the paper reports of a method: its result in one line, and the file of the
/// reproduced figure pair (per-trial difference and per-step turn against the reference).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PaperResult {
    /// The paper's figures, in one line.
    pub summary: &'static str,
    /// The reproduced figure's file name.
    pub figure: &'static str,
}

/// A closed-loop method: a name (what records, campaign files and the command line call it),
/// a colour (figures), and its correction's constructor.
#[derive(Clone)]
pub struct Method {
    name: String,
    colour: [u8; 3],
    build: Arc<dyn BuildCorrection>,
    role: Role,
    paper: Option<PaperResult>,
    settings: serde_json::Value,
}

impl std::fmt::Debug for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Method")
            .field("name", &self.name)
            .field("colour", &self.colour)
            .field("role", &self.role)
            .field("settings", &self.settings)
            .finish_non_exhaustive()
    }
}

impl Method {
    /// A method named `name` (non-empty; letters, digits, `-` and `_`), drawn in `colour`
    /// (RGB), built by `build`. `Err` naming the name if it is not of that form.
    pub fn new(
        name: impl Into<String>,
        colour: [u8; 3],
        build: impl BuildCorrection + 'static,
    ) -> Result<Self> {
        let name = name.into();
        let fits = |c: char| c.is_ascii_alphanumeric() || c == '-' || c == '_';
        if name.is_empty() || !name.chars().all(fits) {
            return Err(TaskError::Invalid {
                name: "method name",
                reason: format!("{name:?}: use letters, digits, `-` and `_`"),
            });
        }
        Ok(Self {
            name,
            colour,
            build: Arc::new(build),
            role: Role::Method,
            paper: None,
            settings: serde_json::Value::Null,
        })
    }

    /// A built-in method (its name known to be of the right form).
    pub(crate) fn built_in(
        (name, colour): (&'static str, [u8; 3]),
        build: BuildFn,
        role: Role,
        paper: Option<PaperResult>,
    ) -> Self {
        Self {
            name: name.to_string(),
            colour,
            build: Arc::new(build),
            role,
            paper,
            settings: serde_json::Value::Null,
        }
    }

    /// The same method in another role (a reference, or one that reads ground truth).
    pub fn with_role(self, role: Role) -> Self {
        Self { role, ..self }
    }

    /// The same method with its own settings recorded (a campaign file holds them, and a
    /// resume compares them); the built-in methods' settings are in [`LoopConfig`].
    pub fn with_settings(self, settings: serde_json::Value) -> Self {
        Self { settings, ..self }
    }

    /// Its registered name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its colour in figures (RGB).
    pub fn colour(&self) -> [u8; 3] {
        self.colour
    }

    /// What it is to the reports.
    pub fn role(&self) -> Role {
        self.role
    }

    /// Whether it reads ground truth (the expert).
    pub fn reads_ground_truth(&self) -> bool {
        self.role == Role::GroundTruth
    }

    /// What the paper reports of it, where it does.
    pub fn paper(&self) -> Option<PaperResult> {
        self.paper
    }

    /// Its own settings (null for the built-in methods).
    pub fn settings(&self) -> &serde_json::Value {
        &self.settings
    }

    /// A fresh correction for one episode over `assets` with the loop's `config`.
    pub fn correction<'a>(
        &self,
        assets: &'a TaskAssets,
        config: &LoopConfig,
    ) -> Result<Box<dyn Correction + 'a>> {
        self.build.build(assets, config)
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name)
    }
}
