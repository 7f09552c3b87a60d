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
        self.write_csv_header(out)?;
        for row in 0..self.time.len() {
            self.write_csv_row(out, row)?;
        }
        Ok(())
    }

    /// The header line of [`Self::write_csv`].
    pub fn write_csv_header(&self, out: &mut impl Write) -> std::io::Result<()> {
        let mut header = vec!["\"time\"".to_owned()];
        header.extend(self.columns.iter().map(|c| format!("\"{}\"", c.name)));
        writeln!(out, "{}", header.join(","))
    }

    /// Row `i` (0-based) of [`Self::write_csv`].
    pub fn write_csv_row(&self, out: &mut impl Write, i: usize) -> std::io::Result<()> {
        let mut line = python_repr(self.time[i]);
        for c in &self.columns {
            line.push(',');
            match &c.values {
                Values::Real(v) => line.push_str(&python_repr(v[i])),
                Values::Integer(v) => line.push_str(&v[i].to_string()),
                Values::Boolean(v) => line.push_str(if v[i] { "True" } else { "False" }),
            }
        }
        writeln!(out, "{line}")
    }
}

/// Receives the result after each recorded row, to put the row on disk at once: what was
/// written survives an FMU that crashes the process (see [`crate::crash`]).
pub trait RowSink {
    /// `result` has just got its last row.
    fn row_recorded(&mut self, result: &SimulationResult);
}

/// Keeps rows in memory only.
impl RowSink for () {
    fn row_recorded(&mut self, _: &SimulationResult) {}
}

/// Writes the CSV of [`SimulationResult::write_csv`] row by row, flushing each: the header
/// with the first row, so that nothing is written (no file created, with
/// [`CsvRows::create_on_first_row`]) when the simulation fails before recording anything.
/// A write error is kept for [`CsvRows::finish`] and stops further writes.
pub struct CsvRows<W: Write> {
    out: Option<W>,
    open: Option<Box<dyn FnOnce() -> std::io::Result<W>>>,
    header_written: bool,
    rows_written: usize,
    error: Option<std::io::Error>,
}

impl<W: Write> CsvRows<W> {
    /// Write to `out`.
    pub fn new(out: W) -> Self {
        CsvRows {
            out: Some(out),
            open: None,
            header_written: false,
            rows_written: 0,
            error: None,
        }
    }

    /// Open the output with `open` when the first row arrives.
    pub fn create_on_first_row(open: impl FnOnce() -> std::io::Result<W> + 'static) -> Self {
        CsvRows {
            out: None,
            open: Some(Box::new(open)),
            header_written: false,
            rows_written: 0,
            error: None,
        }
    }

    /// The rows written so far.
    pub fn rows_written(&self) -> usize {
        self.rows_written
    }

    /// Write what of `result` is not written yet (the header too, for a result without
    /// rows), flush, and give the first error.
    pub fn finish(mut self, result: &SimulationResult) -> std::io::Result<()> {
        self.write_pending(result);
        match self.error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    fn write_pending(&mut self, result: &SimulationResult) {
        if self.error.is_some() {
            return;
        }
        if self.out.is_none() {
            match self.open.take().map(|open| open()) {
                Some(Ok(out)) => self.out = Some(out),
                Some(Err(e)) => {
                    self.error = Some(e);
                    return;
                }
                None => return,
            }
        }
        let Some(out) = &mut self.out else { return };
        let mut outcome = Ok(());
        if !self.header_written {
            outcome = result.write_csv_header(out);
            self.header_written = outcome.is_ok();
        }
        let outcome = outcome
            .and_then(|()| {
                (self.rows_written..result.time.len())
                    .try_for_each(|row| result.write_csv_row(out, row))
            })
            .and_then(|()| out.flush());
        match outcome {
            Ok(()) => self.rows_written = result.time.len(),
            Err(e) => self.error = Some(e),
        }
    }
}

impl<W: Write> RowSink for CsvRows<W> {
    fn row_recorded(&mut self, result: &SimulationResult) {
        self.write_pending(result);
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
                VariableType::Unsupported => {
                    return Err(format!("{} (it cannot be recorded)", v.unsupported()))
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
