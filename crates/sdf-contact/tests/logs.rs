//! The library logs a projection that does not converge (through `log`; silent unless the
//! program installs a logger, as this test does).
#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use std::sync::Mutex;

use common::ThreeFingers;
use sdf_contact::{ContactProjector, ProjectionStatus, ProjectorConfig};

static MESSAGES: Mutex<Vec<String>> = Mutex::new(Vec::new());

struct Collect;

impl log::Log for Collect {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }
    fn log(&self, record: &log::Record<'_>) {
        MESSAGES
            .lock()
            .unwrap()
            .push(format!("{}: {}", record.target(), record.args()));
    }
    fn flush(&self) {}
}

#[test]
fn a_projection_that_stops_at_its_cap_is_logged_at_debug() {
    log::set_logger(&Collect).unwrap();
    log::set_max_level(log::LevelFilter::Debug);
    let model = ThreeFingers::new();
    let capped = ContactProjector::new(ProjectorConfig {
        max_iterations: 1,
        ..ProjectorConfig::default()
    })
    .unwrap();
    let q = model.random_starts(1, 3).remove(0);
    let projection = capped.project(&model, &q, None).unwrap();
    assert_eq!(projection.status, ProjectionStatus::MaxIterations);
    let messages = MESSAGES.lock().unwrap();
    assert!(
        messages
            .iter()
            .any(|m| m.starts_with("sdf_contact") && m.contains("stopped at the iteration cap")),
        "{messages:?}"
    );
}
