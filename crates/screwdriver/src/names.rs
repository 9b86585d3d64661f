//! Names of the settings enums ([`crate::Task`], [`crate::Execution`], [`crate::Replan`],
//! [`crate::Engine`], [`crate::TurnGoal`]): each enum's one table (strum's derives) parses, displays and lists
//! them; [`parse_name`] turns a failed parse into an error that names the setting and the
//! choices.

use std::str::FromStr;

use strum::VariantNames;

use crate::error::{Result, TaskError};

/// `text` as a `T`, or an `Err` naming `what` (the setting), the text and every choice.
pub fn parse_name<T: FromStr + VariantNames>(what: &'static str, text: &str) -> Result<T> {
    text.parse().map_err(|_| TaskError::Invalid {
        name: what,
        reason: format!("`{text}` is not one of {}", T::VARIANTS.join(", ")),
    })
}
