//! The vehicle file as FMU parameters: every number of the file (a key's value or an array
//! element) is one parameter `vehicle.<dotted path>`, arrays indexed from 1. The parameters'
//! values go back into the file's text, which [`VehicleParams::from_toml_str`] reads and
//! checks exactly as `harness run` reads the file itself, so the two build the same boat.
use crate::error::FleetFmuError;
use plant::vehicle::VehicleParams;

/// The text of `models/albacore.toml`, the default start values.
pub const ALBACORE_TOML: &str = include_str!("../../models/albacore.toml");

/// One number of the vehicle file.
#[derive(Clone, Debug, PartialEq)]
pub struct Number {
    /// `table_4_1.mass`, `table_4_1.inertia[1]`, ...
    pub path: String,
    /// Its value in the file.
    pub value: f64,
    /// Its unit, when the vehicle file's schema gives one.
    pub unit: Option<&'static str>,
}

/// A parsed vehicle file and its numbers in file-table order.
#[derive(Clone, Debug)]
pub struct VehicleFile {
    origin: String,
    document: toml::Table,
    numbers: Vec<Number>,
}

/// The unit of a number, from its key (the vehicle file's conventions, see its comments).
fn unit_of(path: &str) -> Option<&'static str> {
    let key = path.rsplit('.').next().unwrap_or(path);
    let key = key.split('[').next().unwrap_or(key);
    Some(match (path.split('.').next().unwrap_or(""), key) {
        (_, "mass") => "kg",
        (_, "length" | "width" | "height") => "m",
        (_, "inertia") => "kg.m2",
        (_, "s1" | "s2" | "s3" | "se" | "sr") => "m2",
        (_, "water_density") => "kg/m3",
        (_, "displaced_volume") => "m3",
        (_, "gravity") => "m/s2",
        (_, "max_thrust") => "N",
        (_, "centre_of_buoyancy" | "fin_position") => "m",
        ("rotational_damping", "linear") => "N.m.s",
        ("rotational_damping", "speed") => "N.s",
        ("rotational_damping", "quadratic") => "N.m.s2",
        (_, "fin_deflection_limit_deg") => "deg",
        (_, "rate_limit") => "1/s",
        (_, "time_constant") => "s",
        _ => return None,
    })
}

fn collect(prefix: &str, value: &toml::Value, out: &mut Vec<Number>) {
    let number = |path: String, x: f64| Number {
        unit: unit_of(&path),
        path,
        value: x,
    };
    match value {
        toml::Value::Float(x) => out.push(number(prefix.to_string(), *x)),
        toml::Value::Integer(i) => out.push(number(prefix.to_string(), *i as f64)),
        toml::Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                collect(&format!("{prefix}[{}]", i + 1), item, out);
            }
        }
        toml::Value::Table(table) => {
            for (key, item) in table {
                let path = if prefix.is_empty() {
                    key.clone()
                } else {
                    format!("{prefix}.{key}")
                };
                collect(&path, item, out);
            }
        }
        // The name and any other text stay as they are.
        _ => {}
    }
}

/// The value at `path` (as [`collect`] names it) inside `value`, to overwrite.
fn slot<'a>(value: &'a mut toml::Value, path: &str) -> Option<&'a mut toml::Value> {
    let mut at = value;
    for part in path.split('.') {
        let (key, indices) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        at = at.as_table_mut()?.get_mut(key)?;
        for index in indices.split(']').filter(|s| !s.is_empty()) {
            let i: usize = index.trim_start_matches('[').parse().ok()?;
            at = at.as_array_mut()?.get_mut(i.checked_sub(1)?)?;
        }
    }
    Some(at)
}

impl VehicleFile {
    /// The vehicle file `text`, named `origin` in messages; it must be a valid vehicle file.
    pub fn parse(text: &str, origin: &str) -> Result<Self, FleetFmuError> {
        VehicleParams::from_toml_str(text, origin)?;
        let document: toml::Table = text.parse().map_err(|error| FleetFmuError::Toml {
            origin: origin.to_owned(),
            error,
        })?;
        let mut numbers = Vec::new();
        collect("", &toml::Value::Table(document.clone()), &mut numbers);
        Ok(Self {
            origin: origin.to_string(),
            document,
            numbers,
        })
    }

    /// `models/albacore.toml`.
    #[expect(
        clippy::expect_used,
        reason = "the file is compiled in and parsed by the tests: it cannot fail at run time"
    )]
    pub fn albacore() -> Self {
        Self::parse(ALBACORE_TOML, "models/albacore.toml")
            .expect("the compiled-in models/albacore.toml is valid (tested)")
    }

    /// The name messages give the file (`vehicle.toml` inside an FMU).
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// Every number of the file, in file-table order: one parameter each.
    pub fn numbers(&self) -> &[Number] {
        &self.numbers
    }

    /// The boat with the numbers replaced by `values` (one per [`VehicleFile::numbers`]);
    /// an impossible combination is refused with the message of the vehicle-file check,
    /// naming the key.
    pub fn params(&self, values: &[f64]) -> Result<VehicleParams, FleetFmuError> {
        let mut document = toml::Value::Table(self.document.clone());
        for (n, &x) in self.numbers.iter().zip(values) {
            if let Some(v) = slot(&mut document, &n.path) {
                *v = toml::Value::Float(x);
            }
        }
        let text = toml::to_string(&document).map_err(FleetFmuError::Serialize)?;
        Ok(VehicleParams::from_toml_str(
            &text,
            "the vehicle.* parameters",
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_start_values_build_the_boat_of_the_file() {
        let file = VehicleFile::albacore();
        let values: Vec<f64> = file.numbers().iter().map(|n| n.value).collect();
        assert_eq!(file.params(&values).unwrap(), VehicleParams::albacore());
        let inertia = file
            .numbers()
            .iter()
            .position(|n| n.path == "table_4_1.inertia[1]")
            .unwrap();
        let mut changed = values.clone();
        changed[inertia] = 0.0212;
        assert_eq!(file.params(&changed).unwrap().inertia[0], 0.0212);
        let mass = file
            .numbers()
            .iter()
            .position(|n| n.path == "table_4_1.mass")
            .unwrap();
        changed[mass] = -1.0;
        let e = file.params(&changed).unwrap_err().to_string();
        assert!(e.contains("table_4_1.mass"), "{e}");
    }
}
