//! The URDF's numbers read strictly, before urdf-rs parses the file: urdf-rs drops a word of a
//! vector that is not a number (`xyz="0 zero 0.02 1"` becomes three values), accepts `nan`,
//! and gives a revolute joint without `<limit>`, or a `<limit>` without `lower` or `upper`,
//! the bound 0 (limits [0, 0] freeze the joint). This pass refuses those.

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::error::{HandSimError, Result};

/// What a numeric attribute must hold.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Rule {
    /// Three finite numbers.
    Vector3,
    /// One finite number.
    Finite,
    /// One finite number >= 0.
    NonNegative,
}

/// The rule for attribute `attr` of element `element`, if it is numeric.
fn rule(element: &str, attr: &str) -> Option<Rule> {
    Some(match (element, attr) {
        (_, "xyz" | "rpy") | ("box", "size") => Rule::Vector3,
        ("limit", "lower" | "upper") => Rule::Finite,
        ("limit", "effort" | "velocity") | ("mass", "value") => Rule::NonNegative,
        ("dynamics", "damping" | "friction") => Rule::NonNegative,
        ("inertia", "ixx" | "ixy" | "ixz" | "iyy" | "iyz" | "izz") => Rule::Finite,
        ("sphere" | "cylinder" | "capsule", "radius" | "length") => Rule::Finite,
        _ => return None,
    })
}

/// `Err` (a message) unless `value` holds what `rule` asks.
fn check_value(rule: Rule, value: &str) -> std::result::Result<(), String> {
    let words: Vec<&str> = value.split_whitespace().collect();
    let want = if rule == Rule::Vector3 { 3 } else { 1 };
    if words.len() != want {
        return Err(format!(
            "{value:?} has {} values, expected {want}",
            words.len()
        ));
    }
    for w in words {
        let v: f64 = w
            .parse()
            .map_err(|_| format!("{value:?}: {w:?} is not a number"))?;
        if !v.is_finite() {
            return Err(format!("{value:?}: {w} is not finite"));
        }
        if rule == Rule::NonNegative && v < 0.0 {
            return Err(format!("{value:?} must be >= 0"));
        }
    }
    Ok(())
}

/// The joint being read: its name, whether it needs a `<limit>`, whether it had one.
#[derive(Debug, Default)]
struct OpenJoint {
    name: String,
    needs_limit: bool,
    has_limit: bool,
}

/// Checks every numeric attribute of `text` and that every revolute or prismatic joint has a
/// `<limit>`; errors name `source_name`, the joint or link, and the attribute.
pub(super) fn check_urdf_numbers(source_name: &str, text: &str) -> Result<()> {
    let fail = |element: String, message: String| HandSimError::UrdfElement {
        source_name: source_name.to_owned(),
        element,
        message,
    };
    let mut reader = Reader::from_str(text);
    let (mut owner, mut joint) = (String::from("robot"), None::<OpenJoint>);
    loop {
        let event = reader.read_event().map_err(|e| HandSimError::Urdf {
            source_name: source_name.to_owned(),
            message: format!("malformed: {e}"),
        })?;
        let (start, empty) = match &event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) if e.name().as_ref() == b"joint" => {
                if let Some(j) = joint.take().filter(|j| j.needs_limit && !j.has_limit) {
                    return Err(fail(
                        format!("joint \"{}\"", j.name),
                        "a revolute or prismatic joint needs a <limit> element".into(),
                    ));
                }
                continue;
            }
            Event::Eof => return Ok(()),
            _ => continue,
        };
        let name = String::from_utf8_lossy(start.name().as_ref()).into_owned();
        let attrs = attributes(start).map_err(|m| fail(owner.clone(), m))?;
        let named = attrs
            .iter()
            .find(|(k, _)| k == "name")
            .map(|(_, v)| v.clone());
        match (name.as_str(), named) {
            ("link", Some(n)) => owner = format!("link \"{n}\""),
            ("joint", Some(n)) if joint.is_none() => {
                owner = format!("joint \"{n}\"");
                let kind = attrs.iter().find(|(k, _)| k == "type");
                joint = Some(OpenJoint {
                    name: n,
                    needs_limit: kind.is_some_and(|(_, t)| t == "revolute" || t == "prismatic"),
                    has_limit: false,
                });
            }
            ("limit", _) => {
                if let Some(j) = joint.as_mut() {
                    j.has_limit = true;
                    let lacks = |b: &str| !attrs.iter().any(|(k, _)| k == b);
                    if let Some(b) = ["lower", "upper"]
                        .into_iter()
                        .find(|b| j.needs_limit && lacks(b))
                    {
                        return Err(fail(
                            format!("joint \"{}\"", j.name),
                            format!("the <limit> of a revolute or prismatic joint needs both bounds; it has no {b}"),
                        ));
                    }
                }
            }
            _ => {}
        }
        for (attr, value) in &attrs {
            if let Some(r) = rule(&name, attr) {
                check_value(r, value)
                    .map_err(|m| fail(owner.clone(), format!("<{name} {attr}>: {m}")))?;
            }
        }
        if empty && name == "joint" {
            if let Some(j) = joint.take().filter(|j| j.needs_limit) {
                return Err(fail(
                    format!("joint \"{}\"", j.name),
                    "a revolute or prismatic joint needs a <limit> element".into(),
                ));
            }
        }
    }
}

/// The element's attributes as (name, raw value) text.
fn attributes(e: &BytesStart<'_>) -> std::result::Result<Vec<(String, String)>, String> {
    e.attributes()
        .map(|a| {
            let a = a.map_err(|err| format!("bad attribute: {err}"))?;
            Ok((
                String::from_utf8_lossy(a.key.as_ref()).into_owned(),
                String::from_utf8_lossy(&a.value).into_owned(),
            ))
        })
        .collect()
}
