//! The methods the loop runs. Each is a [`Correction`] (the seam, in `correction.rs`), built
//! per episode by a [`Method`] value (name, colour, constructor); the seven built-in ones,
//! each in its own file, are listed in `registry.rs`. A user adds one outside the crate with
//! [`Method::new`] (the top-level example `a_correction_of_your_own`).

mod baseline;
mod correction;
mod expert;
mod lp_ds;
mod method;
mod projection;
mod registry;
mod tracking;

pub use baseline::Baseline;
pub use correction::{add, Command, Corrected, Correction, StepContext};
pub use expert::Expert;
pub use lp_ds::LpDs;
pub use method::{BuildCorrection, BuildFn, Method, PaperResult, Role};
pub use projection::Projection;
pub use registry::{built_in, built_in_named, built_in_names};
pub use tracking::Tracking;
