//! The built-in methods, one line each: name and colour, constructor, role, the paper's
//! result. Adding a method to the crate is its file in `methods/` and one line here; a method
//! of a user's own needs neither ([`crate::Method::new`]).

use crate::error::{Result, TaskError};
use crate::methods::method::{BuildFn, Method, PaperResult, Role};
use crate::methods::{baseline, expert, lp_ds, projection, tracking};

/// One built-in method.
type Entry = ((&'static str, [u8; 3]), BuildFn, Role, Option<PaperResult>);

/// The paper's projection result (Fig. 9-10).
const PROJECTION_PAPER: Option<PaperResult> = Some(PaperResult {
    summary: "+18.6% rotation, wins 84.17% (120 trials), 166 ms/step",
    figure: "fig9_10_projection.png",
});

/// The paper's LP + DS result (Fig. 11-12).
const LP_DS_PAPER: Option<PaperResult> = Some(PaperResult {
    summary: "+0.284 rad (30 trials), 59.8 ms per 12-step trajectory",
    figure: "fig11_12_lp_ds.png",
});

/// The built-in methods, in report order (colours: Okabe and Ito's colour-blind-safe palette:
/// black, orange, bluish green, blue, sky blue, vermillion, reddish purple).
const BUILT_IN: [Entry; 7] = [
    (
        ("baseline", [0, 0, 0]),
        baseline::build,
        Role::Reference,
        None,
    ),
    (
        ("projection", [230, 159, 0]),
        projection::build,
        Role::Method,
        PROJECTION_PAPER,
    ),
    (
        ("lp-ds", [0, 158, 115]),
        lp_ds::build,
        Role::Method,
        LP_DS_PAPER,
    ),
    (
        ("both", [0, 114, 178]),
        lp_ds::build_both,
        Role::Method,
        None,
    ),
    (
        ("upright", [86, 180, 233]),
        projection::build_upright,
        Role::Method,
        None,
    ),
    (
        ("tracking", [213, 94, 0]),
        tracking::build,
        Role::Method,
        None,
    ),
    (
        ("expert", [204, 121, 167]),
        expert::build,
        Role::GroundTruth,
        None,
    ),
];

/// The built-in methods, in report order: baseline, projection, lp-ds, both (the paper's
/// three and the two corrections together), upright and tracking (beyond the paper), and the
/// expert (ground truth, the upper reference).
pub fn built_in() -> Vec<Method> {
    BUILT_IN.iter().map(method).collect()
}

/// Their names, in report order.
pub fn built_in_names() -> Vec<&'static str> {
    BUILT_IN.iter().map(|e| e.0 .0).collect()
}

/// The built-in method named `name`; `Err` naming it and every built-in name otherwise.
pub fn built_in_named(name: &str) -> Result<Method> {
    BUILT_IN
        .iter()
        .find(|e| e.0 .0 == name)
        .map(method)
        .ok_or_else(|| TaskError::Invalid {
            name: "method",
            reason: format!("`{name}` is not one of {}", built_in_names().join(", ")),
        })
}

fn method(&(name, build, role, paper): &Entry) -> Method {
    Method::built_in(name, build, role, paper)
}
