//! Recording outputs after every step, as fmpy's `Recorder`: one get call per type, columns
//! ordered Real, Integer (and Enumeration), Boolean, each in model order.

use std::io::Write;

use crate::fmu::{FmuError, Instance, ModelDescription, ScalarVariable, VariableType};

use super::csv::python_repr;

/// The recorded values of one variable.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    Real(Vec<f64>),
    Integer(Vec<i32>),
    Boolean(Vec<bool>),
}

/// One recorded column.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    pub name: String,
    pub values: Values,
}

/// The result of a simulation: the time of every sample and one column per variable.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SimulationResult {
    pub time: Vec<f64>,
    pub columns: Vec<Column>,
}

impl SimulationResult {
    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&Values> {
        self.columns
            .iter()
            .find(|c| c.name == name)
            .map(|c| &c.values)
    }

    /// Write as fmpy's `write_csv` does: quoted names, `repr` numbers, `True`/`False`.
    pub fn write_csv(&self, out: &mut impl Write) -> std::io::Result<()> {
        let mut header = vec!["\"time\"".to_owned()];
        header.extend(self.columns.iter().map(|c| format!("\"{}\"", c.name)));
        writeln!(out, "{}", header.join(","))?;
        for (i, t) in self.time.iter().enumerate() {
            let mut line = python_repr(*t);
            for c in &self.columns {
                line.push(',');
                match &c.values {
                    Values::Real(v) => line.push_str(&python_repr(v[i])),
                    Values::Integer(v) => line.push_str(&v[i].to_string()),
                    Values::Boolean(v) => line.push_str(if v[i] { "True" } else { "False" }),
                }
            }
            writeln!(out, "{line}")?;
        }
        Ok(())
    }
}

/// fmpy's `_get_output_variables`: the outputs; without outputs, the continuous states
/// (at most 5); without those, the first 5 variables.
pub fn default_output_variables(md: &ModelDescription) -> Vec<&ScalarVariable> {
    let outputs: Vec<&ScalarVariable> = md.output_variables().collect();
    if !outputs.is_empty() {
        return outputs;
    }
    let states: Vec<&ScalarVariable> = md
        .derivatives
        .iter()
        .filter_map(|&d| md.variables[d].derivative.map(|s| &md.variables[s]))
        .take(5)
        .collect();
    if !states.is_empty() {
        return states;
    }
    md.variables.iter().take(5).collect()
}

/// Samples the chosen variables.
pub struct Recorder {
    reals: (Vec<String>, Vec<u32>),
    integers: (Vec<String>, Vec<u32>),
    booleans: (Vec<String>, Vec<u32>),
    result: SimulationResult,
    buffer_real: Vec<f64>,
    buffer_integer: Vec<i32>,
    buffer_boolean: Vec<bool>,
}

impl Recorder {
    /// Record `names` (`None`: [`default_output_variables`]). A name the model does not have
    /// or a String variable is an error; `time` is skipped as fmpy skips it.
    pub fn new(md: &ModelDescription, names: Option<&[String]>) -> Result<Recorder, String> {
        let wanted: Vec<String> = match names {
            Some(names) => {
                for n in names {
                    if n != "time" && md.variable(n).is_none() {
                        return Err(format!(
                            "the model {:?} has no variable {n:?} to record",
                            md.model_name
                        ));
                    }
                }
                names.to_vec()
            }
            None => default_output_variables(md)
                .into_iter()
                .map(|v| v.name.clone())
                .collect(),
        };
        let mut recorder = Recorder {
            reals: Default::default(),
            integers: Default::default(),
            booleans: Default::default(),
            result: SimulationResult::default(),
            buffer_real: Vec::new(),
            buffer_integer: Vec::new(),
            buffer_boolean: Vec::new(),
        };
        // Model order, as fmpy walks the model variables.
        for v in md
            .variables
            .iter()
            .filter(|v| v.name != "time" && wanted.contains(&v.name))
        {
            let list = match v.ty {
                VariableType::Real => &mut recorder.reals,
                VariableType::Integer | VariableType::Enumeration => &mut recorder.integers,
                VariableType::Boolean => &mut recorder.booleans,
                VariableType::String => {
                    return Err(format!(
                        "the String variable {:?} cannot be recorded",
                        v.name
                    ))
                }
            };
            list.0.push(v.name.clone());
            list.1.push(v.value_reference);
        }
        let column = |name: &String, values: Values| Column {
            name: name.clone(),
            values,
        };
        let mut columns = Vec::new();
        columns.extend(
            recorder
                .reals
                .0
                .iter()
                .map(|n| column(n, Values::Real(Vec::new()))),
        );
        columns.extend(
            recorder
                .integers
                .0
                .iter()
                .map(|n| column(n, Values::Integer(Vec::new()))),
        );
        columns.extend(
            recorder
                .booleans
                .0
                .iter()
                .map(|n| column(n, Values::Boolean(Vec::new()))),
        );
        recorder.result.columns = columns;
        recorder.buffer_real = vec![0.0; recorder.reals.1.len()];
        recorder.buffer_integer = vec![0; recorder.integers.1.len()];
        recorder.buffer_boolean = vec![false; recorder.booleans.1.len()];
        Ok(recorder)
    }

    /// Get the values at `time` and append a row.
    pub fn sample(&mut self, instance: &mut Instance, time: f64) -> Result<(), FmuError> {
        if !self.reals.1.is_empty() {
            instance.get_real(&self.reals.1, &mut self.buffer_real)?;
        }
        if !self.integers.1.is_empty() {
            instance.get_integer(&self.integers.1, &mut self.buffer_integer)?;
        }
        if !self.booleans.1.is_empty() {
            instance.get_boolean(&self.booleans.1, &mut self.buffer_boolean)?;
        }
        self.result.time.push(time);
        let (mut r, mut i, mut b) = (
            self.buffer_real.iter(),
            self.buffer_integer.iter(),
            self.buffer_boolean.iter(),
        );
        for c in &mut self.result.columns {
            match &mut c.values {
                Values::Real(v) => v.push(*r.next().expect("one per Real column")),
                Values::Integer(v) => v.push(*i.next().expect("one per Integer column")),
                Values::Boolean(v) => v.push(*b.next().expect("one per Boolean column")),
            }
        }
        Ok(())
    }

    /// What was recorded so far.
    pub fn result(&self) -> &SimulationResult {
        &self.result
    }

    pub fn into_result(self) -> SimulationResult {
        self.result
    }
}
