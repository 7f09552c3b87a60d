//! What a sweep may vary, and how one setting is written into a scenario's TOML document
//! before it is checked: the names `--set` accepts.
//!
//! - a controller parameter by its FMU variable name (`K`, `K2`, `observer_kind`,
//!   `ekf_position_noise`, ...: [`crate::scenario::params::PARAMETERS`]): it goes to
//!   `[controller.parameters]`, for every vehicle (per-vehicle overrides still apply after it);
//! - `box_size`: the side of the square start box, m, centred on the origin; it replaces
//!   `vehicles.random.x` and `vehicles.random.y` with `[-box_size / 2, box_size / 2]` (the
//!   initial separation of the group; needs `[vehicles.random]`);
//! - `duration`, s;
//! - any scenario key by its dotted path, e.g. `mocap.position_noise_std`,
//!   `vehicles.random.min_separation`, `controller.latency`, `particle.speed`,
//!   `rates.control_hz`; missing tables are created (`mocap.position_noise_std` on a scenario
//!   without `[mocap]` adds one), and the scenario's own checks judge the result.
//!
//! The seed is not a setting: `--seeds` sets the top-level `seed`, which draws the random
//! initial conditions and the sensor noise (unless the scenario pins `vehicles.random.seed`).
//!
//! A value is a TOML value (`-1`, `0.5`, `true`, `[-4.0, 4.0]`, `"fmu"`); a word that is not
//! TOML is taken as a string.

use toml::{Table, Value};

use super::SweepError;
use crate::scenario::params;

/// The pseudo-key for the start box's side.
pub const BOX_SIZE: &str = "box_size";

/// One value of a setting: the text shown in the CSV, and the TOML value written.
#[derive(Clone, Debug, PartialEq)]
pub struct SetValue {
    /// The value as given.
    pub text: String,
    /// The value as TOML.
    pub value: Value,
}

impl SetValue {
    /// A value as typed on the command line.
    pub fn parse(text: &str) -> Self {
        let text = text.trim();
        let value = toml::from_str::<Table>(&format!("v = {text}"))
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| Value::String(text.to_owned()));
        Self {
            text: text.to_owned(),
            value,
        }
    }

    /// A value from a sweep definition file (shown as TOML writes it).
    pub fn from_value(value: Value) -> Self {
        Self {
            text: value.to_string(),
            value,
        }
    }
}

/// Where a setting goes in the scenario document.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// `controller.parameters.<name>`.
    Parameter(String),
    /// `vehicles.random.x` and `.y`.
    BoxSize,
    /// A dotted key path.
    Key(Vec<String>),
}

/// What `name` sets, or an error naming it and saying what is accepted.
pub fn target(name: &str) -> Result<Target, SweepError> {
    let name = name.trim();
    if name == "seed" {
        return Err(SweepError::SeedSetting(name.to_owned()));
    }
    if name == BOX_SIZE {
        return Ok(Target::BoxSize);
    }
    if params::param_type(name).is_some() {
        return Ok(Target::Parameter(name.to_owned()));
    }
    if name == "duration" {
        return Ok(Target::Key(vec![name.to_owned()]));
    }
    let parts: Vec<&str> = name.split('.').collect();
    let dotted = parts.len() > 1
        && parts
            .iter()
            .all(|p| !p.is_empty() && p.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
    if dotted {
        if parts[0] == "seed"
            || (parts[0] == "vehicles"
                && parts.get(1) == Some(&"random")
                && parts.get(2) == Some(&"seed"))
        {
            return Err(SweepError::SeedSetting(name.to_owned()));
        }
        return Ok(Target::Key(parts.into_iter().map(str::to_owned).collect()));
    }
    Err(SweepError::UnknownSetting(name.to_owned()))
}

/// Write `value` for `target` into the scenario document `doc`.
pub fn apply(doc: &mut Table, target: &Target, value: &Value) -> Result<(), SweepError> {
    match target {
        Target::Parameter(name) => insert(doc, &["controller", "parameters", name], value.clone()),
        Target::BoxSize => {
            let side = match value {
                Value::Float(v) => *v,
                Value::Integer(v) => *v as f64,
                other => return Err(SweepError::BoxSizeType(other.type_str())),
            };
            if !(side.is_finite() && side > 0.0) {
                return Err(SweepError::BoxSizeValue(side));
            }
            let has_random = doc
                .get("vehicles")
                .and_then(Value::as_table)
                .is_some_and(|v| v.contains_key("random"));
            if !has_random {
                return Err(SweepError::BoxSizeNeedsRandom);
            }
            let half = side / 2.0;
            let range = Value::Array(vec![Value::Float(-half), Value::Float(half)]);
            insert(doc, &["vehicles", "random", "x"], range.clone())?;
            insert(doc, &["vehicles", "random", "y"], range)
        }
        Target::Key(path) => {
            let parts: Vec<&str> = path.iter().map(String::as_str).collect();
            insert(doc, &parts, value.clone())
        }
    }
}

/// Set `doc.path = value`, creating missing tables.
#[expect(clippy::expect_used, reason = "every key path has at least one key")]
fn insert(doc: &mut Table, path: &[&str], value: Value) -> Result<(), SweepError> {
    let (last, parents) = path.split_last().expect("a key path has a key");
    let mut table = doc;
    for (i, part) in parents.iter().enumerate() {
        let entry = table
            .entry((*part).to_owned())
            .or_insert_with(|| Value::Table(Table::new()));
        table = match entry {
            Value::Table(t) => t,
            other => {
                return Err(SweepError::NotATable {
                    key: path[..=i].join("."),
                    ty: other.type_str(),
                })
            }
        };
    }
    table.insert((*last).to_owned(), value);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_parse_as_toml_or_else_as_words() {
        assert_eq!(SetValue::parse(" -1 ").value, Value::Integer(-1));
        assert_eq!(SetValue::parse("0.25").value, Value::Float(0.25));
        assert_eq!(SetValue::parse("true").value, Value::Boolean(true));
        assert_eq!(
            SetValue::parse("native").value,
            Value::String("native".into())
        );
        assert_eq!(SetValue::parse("-1").text, "-1");
    }

    #[test]
    fn names_resolve_to_targets() {
        assert_eq!(target("K2").unwrap(), Target::Parameter("K2".into()));
        assert_eq!(target("box_size").unwrap(), Target::BoxSize);
        assert_eq!(
            target("mocap.position_noise_std").unwrap(),
            Target::Key(vec!["mocap".into(), "position_noise_std".into()])
        );
        assert!(target("k2")
            .unwrap_err()
            .to_string()
            .contains("unknown setting `k2`"));
        assert!(target("seed").unwrap_err().to_string().contains("--seeds"));
        assert!(target("vehicles.random.seed")
            .unwrap_err()
            .to_string()
            .contains("--seeds"));
        assert!(target("mocap..x").is_err());
    }

    #[test]
    fn box_size_replaces_the_box_and_keys_create_tables() {
        let mut doc: Table = toml::from_str(
            "[vehicles]\ncount = 2\n[vehicles.random]\nx = [0.0, 1.0]\ny = [0.0, 1.0]\n",
        )
        .unwrap();
        apply(&mut doc, &Target::BoxSize, &Value::Integer(8)).unwrap();
        let random = doc["vehicles"]["random"].as_table().unwrap();
        assert_eq!(
            random["x"],
            Value::Array(vec![Value::Float(-4.0), Value::Float(4.0)])
        );
        assert_eq!(random["y"], random["x"]);
        apply(
            &mut doc,
            &target("mocap.position_noise_std").unwrap(),
            &Value::Float(0.01),
        )
        .unwrap();
        assert_eq!(doc["mocap"]["position_noise_std"], Value::Float(0.01));
        let err = apply(&mut doc, &Target::BoxSize, &Value::Float(-1.0))
            .unwrap_err()
            .to_string();
        assert!(err.contains("positive"), "{err}");
        let err = apply(
            &mut doc,
            &target("vehicles.count.x").unwrap(),
            &Value::Float(1.0),
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("`vehicles.count` is not a table"), "{err}");
    }
}
