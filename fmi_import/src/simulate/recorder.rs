//! Recording outputs after every step, as fmpy's `Recorder`: one get call per type, columns
//! ordered by type and each type's columns in model order. FMI 2.0: Real, Integer (and
//! Enumeration), Boolean. FMI 3.0: Float32, Float64, Int8, UInt8, Int16, UInt16, Int32,
//! UInt32, Int64 (and Enumeration, which fmpy gets with `fmi3GetInt64`), UInt64, Boolean;
//! String, Binary and Clock variables are left out, as fmpy leaves them out.

use std::io::Write;
use std::os::fd::AsRawFd;

use crate::crash::PendingOutput;
use crate::fmu::{FmuError, Instance, ModelDescription, ScalarVariable, VariableType};

use super::signals::{push_numpy_float32, push_python_repr};
use super::SetupError;

/// The recorded values of one variable.
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// A Real variable's values.
    Real(Vec<f64>),
    /// An Integer or Enumeration variable's values.
    Integer(Vec<i32>),
    /// A Boolean variable's values.
    Boolean(Vec<bool>),
    /// An FMI 3.0 Float32 variable's values.
    Float32(Vec<f32>),
    /// An FMI 3.0 Int8, Int16, Int64 or Enumeration variable's values.
    Int64(Vec<i64>),
    /// An FMI 3.0 UInt8, UInt16, UInt32 or UInt64 variable's values.
    UInt64(Vec<u64>),
}

/// One recorded column.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// The variable's name.
    pub name: String,
    /// One value per sample time.
    pub values: Values,
}

/// The result of a simulation: the time of every sample and one column per variable.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SimulationResult {
    /// The sample times, s.
    pub time: Vec<f64>,
    /// One column per recorded variable, in model order.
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
        let mut line = Vec::with_capacity(1 << 16);
        let mut format = RowFormatter::default();
        for row in 0..self.time.len() {
            self.push_csv_row_with(&mut line, row, &mut format);
            if line.len() >= 1 << 16 {
                out.write_all(&line)?;
                line.clear();
            }
        }
        out.write_all(&line)
    }

    /// The header line of [`Self::write_csv`].
    pub fn write_csv_header(&self, out: &mut impl Write) -> std::io::Result<()> {
        let mut line = Vec::new();
        self.push_csv_header(&mut line);
        out.write_all(&line)
    }

    /// The header line of [`Self::write_csv`], appended to `line`.
    pub fn push_csv_header(&self, line: &mut Vec<u8>) {
        line.extend_from_slice(b"\"time\"");
        for c in &self.columns {
            line.extend_from_slice(b",\"");
            line.extend_from_slice(c.name.as_bytes());
            line.push(b'"');
        }
        line.push(b'\n');
    }

    /// Row `i` (0-based) of [`Self::write_csv`].
    pub fn write_csv_row(&self, out: &mut impl Write, i: usize) -> std::io::Result<()> {
        let mut line = Vec::new();
        self.push_csv_row(&mut line, i);
        out.write_all(&line)
    }

    /// Row `i` (0-based) of [`Self::write_csv`], appended to `line` (formatted in place).
    pub fn push_csv_row(&self, line: &mut Vec<u8>, i: usize) {
        self.push_csv_row_with(line, i, &mut RowFormatter::default());
    }

    /// [`Self::push_csv_row`] with `format` remembering the text of each Real column's last
    /// value, so that a value held from row to row is formatted once (the rows of one
    /// result, in any order, with one formatter).
    pub fn push_csv_row_with(&self, line: &mut Vec<u8>, i: usize, format: &mut RowFormatter) {
        push_python_repr(line, self.time[i]);
        if format.memos.len() < self.columns.len() {
            format.memos.resize(self.columns.len(), ReprMemo::default());
        }
        for (c, memo) in self.columns.iter().zip(&mut format.memos) {
            line.push(b',');
            match &c.values {
                Values::Real(v) => memo.push(line, v[i]),
                Values::Integer(v) => push_i32(line, v[i]),
                Values::Boolean(v) => line.extend_from_slice(if v[i] { b"True" } else { b"False" }),
                Values::Float32(v) => push_numpy_float32(line, v[i]),
                Values::Int64(v) => push_decimal(line, v[i] < 0, v[i].unsigned_abs()),
                Values::UInt64(v) => push_decimal(line, false, v[i]),
            }
        }
        line.push(b'\n');
    }

    /// The same columns without rows.
    pub(crate) fn without_rows(&self) -> SimulationResult {
        let mut empty = SimulationResult {
            time: Vec::new(),
            columns: self.columns.clone(),
        };
        empty.clear_rows();
        empty
    }

    /// Drop every row (keeping the columns and their memory).
    pub(crate) fn clear_rows(&mut self) {
        self.time.clear();
        for c in &mut self.columns {
            c.values.truncate(0);
        }
    }

    /// Row `i`'s values as bits, the time first, then one per column (what
    /// [`Self::push_bits_row`] reads back), appended to `out`.
    #[inline]
    pub(crate) fn push_row_bits(&self, i: usize, out: &mut Vec<u64>) {
        out.push(self.time[i].to_bits());
        for c in &self.columns {
            out.push(match &c.values {
                Values::Real(v) => v[i].to_bits(),
                Values::Integer(v) => i64::from(v[i]) as u64,
                Values::Boolean(v) => u64::from(v[i]),
                Values::Float32(v) => u64::from(v[i].to_bits()),
                Values::Int64(v) => v[i] as u64,
                Values::UInt64(v) => v[i],
            });
        }
    }

    /// Append the row [`Self::push_row_bits`] wrote (of a result with the same columns).
    pub(crate) fn push_bits_row(&mut self, bits: &[u64]) {
        let Some((&time, values)) = bits.split_first() else {
            return;
        };
        self.time.push(f64::from_bits(time));
        for (c, &x) in self.columns.iter_mut().zip(values) {
            match &mut c.values {
                Values::Real(v) => v.push(f64::from_bits(x)),
                Values::Integer(v) => v.push(x as i64 as i32),
                Values::Boolean(v) => v.push(x != 0),
                Values::Float32(v) => v.push(f32::from_bits(x as u32)),
                Values::Int64(v) => v.push(x as i64),
                Values::UInt64(v) => v.push(x),
            }
        }
    }

    /// Make room for `rows` more rows in every column.
    fn reserve(&mut self, rows: usize) {
        self.time.reserve(rows);
        for c in &mut self.columns {
            match &mut c.values {
                Values::Real(v) => v.reserve(rows),
                Values::Integer(v) => v.reserve(rows),
                Values::Boolean(v) => v.reserve(rows),
                Values::Float32(v) => v.reserve(rows),
                Values::Int64(v) => v.reserve(rows),
                Values::UInt64(v) => v.reserve(rows),
            }
        }
    }
}

/// The text of the last value written in each Real column of a result (see
/// [`SimulationResult::push_csv_row_with`]).
#[derive(Clone, Debug, Default)]
pub struct RowFormatter {
    memos: Vec<ReprMemo>,
}

/// A float and its Python repr.
#[derive(Clone, Copy, Debug, Default)]
struct ReprMemo {
    /// The bits of the value `text` shows, if any.
    bits: Option<u64>,
    len: usize,
    /// Python's longest repr of a float (`-2.2250738585072014e-308`) has 24 characters.
    text: [u8; 32],
}

impl ReprMemo {
    /// `push_python_repr(line, x)`, from the memo when `x` is the value it holds.
    #[inline]
    fn push(&mut self, line: &mut Vec<u8>, x: f64) {
        if self.bits == Some(x.to_bits()) {
            line.extend_from_slice(&self.text[..self.len]);
            return;
        }
        let start = line.len();
        push_python_repr(line, x);
        let text = &line[start..];
        if let Some(slot) = self.text.get_mut(..text.len()) {
            slot.copy_from_slice(text);
            self.len = text.len();
            self.bits = Some(x.to_bits());
        } else {
            self.bits = None;
        }
    }
}

/// The decimal digits of `n`, as Python's `str(int)`.
fn push_i32(line: &mut Vec<u8>, n: i32) {
    push_decimal(line, n < 0, n.unsigned_abs().into());
}

impl Values {
    /// Keep the first `rows` values.
    fn truncate(&mut self, rows: usize) {
        match self {
            Values::Real(v) => v.truncate(rows),
            Values::Integer(v) => v.truncate(rows),
            Values::Boolean(v) => v.truncate(rows),
            Values::Float32(v) => v.truncate(rows),
            Values::Int64(v) => v.truncate(rows),
            Values::UInt64(v) => v.truncate(rows),
        }
    }
}

/// The decimal digits of an integer of any width (`-` first when `negative`), as numpy's
/// `str` of an integer scalar.
fn push_decimal(line: &mut Vec<u8>, negative: bool, mut m: u64) {
    if negative {
        line.push(b'-');
    }
    let mut digits = [0u8; 20];
    let mut i = digits.len();
    loop {
        i -= 1;
        digits[i] = b'0' + (m % 10) as u8;
        m /= 10;
        if m == 0 {
            break;
        }
    }
    line.extend_from_slice(&digits[i..]);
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

/// Writes the CSV of [`SimulationResult::write_csv`] as rows are recorded: the header with
/// the first row, so that nothing is written (no file created, with
/// [`CsvRows::create_on_first_row`]) when the simulation fails before recording anything.
/// Rows are formatted in place into a buffer that the crash handler writes out if an FMU
/// crashes the process (`PendingOutput`), and handed to `out` when it is full and at the
/// end: what was recorded survives a crash without a system call per row. `out` should not
/// buffer on its own (a `File`, or stdout, which flushes at each newline).
/// A write error is kept for [`CsvRows::finish`] and stops further writes.
pub struct CsvRows<W: Write + AsRawFd> {
    out: Option<W>,
    open: Option<Box<dyn FnOnce() -> std::io::Result<W>>>,
    pending: Option<PendingOutput>,
    line: Vec<u8>,
    format: RowFormatter,
    header_written: bool,
    rows_written: usize,
    error: Option<std::io::Error>,
}

/// Bytes of rows kept before they are handed to the output.
const PENDING_BYTES: usize = 1 << 16;

impl<W: Write + AsRawFd> CsvRows<W> {
    /// Write to `out`.
    pub fn new(out: W) -> Self {
        CsvRows {
            out: Some(out),
            open: None,
            pending: None,
            line: Vec::new(),
            format: RowFormatter::default(),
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
            pending: None,
            line: Vec::new(),
            format: RowFormatter::default(),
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
        self.close()
    }

    /// Hand on what is buffered, flush, and give the first error.
    pub(crate) fn close(mut self) -> std::io::Result<()> {
        self.hand_on();
        match self.error {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// Give the buffered rows to the output.
    fn hand_on(&mut self) {
        let (Some(out), Some(pending)) = (&mut self.out, &mut self.pending) else {
            return;
        };
        if self.error.is_some() {
            return;
        }
        let outcome = out.write_all(pending.contents()).and_then(|()| out.flush());
        pending.clear();
        if let Err(e) = outcome {
            self.error = Some(e);
        }
    }

    /// Append `self.line` to the buffer (handing the buffer on first when it is full).
    fn keep_line(&mut self) {
        let fits = self
            .pending
            .as_ref()
            .is_some_and(|p| p.fits(self.line.len()));
        if !fits {
            self.hand_on();
        }
        // `write_pending` opened the buffer before any row is kept.
        let Some(pending) = self.pending.as_mut() else {
            self.line.clear();
            return;
        };
        if pending.fits(self.line.len()) {
            pending.push(&self.line);
        } else if let (Some(out), None) = (&mut self.out, &self.error) {
            // Longer than the whole buffer: straight out.
            if let Err(e) = out.write_all(&self.line).and_then(|()| out.flush()) {
                self.error = Some(e);
            }
        }
        self.line.clear();
    }

    fn write_pending(&mut self, result: &SimulationResult) {
        if !self.ready() {
            return;
        }
        let from = self.rows_written;
        self.push_rows(result, from);
        self.rows_written = result.time.len();
    }

    /// Every row of `batch`: the rows after those written so far (the header before the
    /// first). A writer on its own thread is handed the rows a batch at a time.
    pub(crate) fn write_batch(&mut self, batch: &SimulationResult) {
        if !self.ready() {
            return;
        }
        self.push_rows(batch, 0);
        self.rows_written += batch.time.len();
    }

    /// The output open and the buffer made (false after an error).
    fn ready(&mut self) -> bool {
        if self.error.is_some() {
            return false;
        }
        if self.out.is_none() {
            match self.open.take().map(|open| open()) {
                Some(Ok(out)) => self.out = Some(out),
                Some(Err(e)) => {
                    self.error = Some(e);
                    return false;
                }
                None => return false,
            }
        }
        if self.pending.is_none() {
            let Some(out) = self.out.as_ref() else {
                return false;
            };
            self.pending = Some(PendingOutput::new(out.as_raw_fd(), PENDING_BYTES));
        }
        true
    }

    /// The header if not written yet, then the rows of `result` from `from` on; publish
    /// them for the crash handler (or hand them on when it would not see them).
    fn push_rows(&mut self, result: &SimulationResult, from: usize) {
        if !self.header_written {
            result.push_csv_header(&mut self.line);
            self.keep_line();
            self.header_written = true;
        }
        for row in from..result.time.len() {
            result.push_csv_row_with(&mut self.line, row, &mut self.format);
            self.keep_line();
        }
        let registered = self.pending.as_ref().is_some_and(|pending| {
            pending.publish();
            pending.registered()
        });
        if !registered {
            // The crash handler would not see the buffer: every row to the output at once.
            self.hand_on();
        }
    }
}

impl<W: Write + AsRawFd> RowSink for CsvRows<W> {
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

/// The types fmpy records, in the order of its `Recorder`'s columns (FMI 2.0 variables are
/// only of the Real, Integer and Boolean kinds, in that order here too), with the types
/// recorded in each (an Enumeration with the integer type fmpy gets it as).
const KINDS: [&[VariableType]; 11] = [
    &[VariableType::Float32],
    &[VariableType::Real],
    &[VariableType::Int8],
    &[VariableType::UInt8],
    &[VariableType::Int16],
    &[VariableType::UInt16],
    &[VariableType::Integer, VariableType::Enumeration],
    &[VariableType::UInt32],
    &[VariableType::Int64, VariableType::Enumeration64],
    &[VariableType::UInt64],
    &[VariableType::Boolean],
];

/// The values of one get call, reused at every sample.
enum Buffer {
    F64(Vec<f64>),
    F32(Vec<f32>),
    I8(Vec<i8>),
    U8(Vec<u8>),
    I16(Vec<i16>),
    U16(Vec<u16>),
    I32(Vec<i32>),
    U32(Vec<u32>),
    I64(Vec<i64>),
    U64(Vec<u64>),
    Bool(Vec<bool>),
}

/// The variables of one type, got with one call; their columns follow each other from
/// `first`.
struct Group {
    vrs: Vec<u32>,
    first: usize,
    buffer: Buffer,
}

impl Group {
    /// Get the values and append them to their columns.
    fn sample(&mut self, instance: &mut Instance, columns: &mut [Column]) -> Result<(), FmuError> {
        let vrs = &self.vrs;
        let columns = &mut columns[self.first..self.first + vrs.len()];
        macro_rules! take {
            ($b:expr, $get:ident, $variant:ident) => {{
                instance.$get(vrs, $b)?;
                for (c, &x) in columns.iter_mut().zip($b.iter()) {
                    if let Values::$variant(v) = &mut c.values {
                        v.push(x.into());
                    }
                }
            }};
        }
        match &mut self.buffer {
            Buffer::F64(b) => take!(b, get_real, Real),
            Buffer::F32(b) => take!(b, get_float32, Float32),
            Buffer::I8(b) => take!(b, get_int8, Int64),
            Buffer::U8(b) => take!(b, get_uint8, UInt64),
            Buffer::I16(b) => take!(b, get_int16, Int64),
            Buffer::U16(b) => take!(b, get_uint16, UInt64),
            Buffer::I32(b) => take!(b, get_integer, Integer),
            Buffer::U32(b) => take!(b, get_uint32, UInt64),
            Buffer::I64(b) => take!(b, get_int64, Int64),
            Buffer::U64(b) => take!(b, get_uint64, UInt64),
            Buffer::Bool(b) => take!(b, get_boolean, Boolean),
        }
        Ok(())
    }
}

/// Samples the chosen variables.
pub struct Recorder {
    groups: Vec<Group>,
    result: SimulationResult,
    /// String, Binary and Clock variables asked for (or outputs by default), left out of the
    /// result.
    skipped: Vec<String>,
}

impl Recorder {
    /// Record `names` (`None`: [`default_output_variables`]). A name the model does not have
    /// is an error; `time` is skipped as fmpy skips it, and so are String, Binary and Clock
    /// variables (fmpy's `Recorder` has no column for them: see [`Recorder::skipped_strings`]).
    pub fn new(md: &ModelDescription, names: Option<&[String]>) -> Result<Recorder, SetupError> {
        let wanted: Vec<String> = match names {
            Some(names) => {
                for n in names {
                    if n != "time" && md.variable(n).is_none() {
                        return Err(SetupError::NoOutputVariable {
                            name: n.clone(),
                            model: md.model_name.clone(),
                        });
                    }
                }
                names.to_vec()
            }
            None => default_output_variables(md)
                .into_iter()
                .map(|v| v.name.clone())
                .collect(),
        };
        // Model order, as fmpy walks the model variables.
        let recorded: Vec<&ScalarVariable> = md
            .variables
            .iter()
            .filter(|v| v.name != "time" && wanted.contains(&v.name))
            .collect();
        let mut skipped = Vec::new();
        for v in &recorded {
            match v.ty {
                VariableType::String | VariableType::Binary | VariableType::Clock => {
                    skipped.push(v.name.clone())
                }
                VariableType::Unsupported => {
                    return Err(SetupError::OutputUnsupported(v.unsupported()))
                }
                _ => {}
            }
        }
        let mut groups = Vec::new();
        let mut columns = Vec::new();
        for (kind, types) in KINDS.iter().enumerate() {
            let of_kind: Vec<&&ScalarVariable> =
                recorded.iter().filter(|v| types.contains(&v.ty)).collect();
            if of_kind.is_empty() {
                continue;
            }
            let n = of_kind.len();
            let (buffer, empty): (Buffer, fn() -> Values) = match kind {
                0 => (Buffer::F32(vec![0.0; n]), || Values::Float32(Vec::new())),
                1 => (Buffer::F64(vec![0.0; n]), || Values::Real(Vec::new())),
                2 => (Buffer::I8(vec![0; n]), || Values::Int64(Vec::new())),
                3 => (Buffer::U8(vec![0; n]), || Values::UInt64(Vec::new())),
                4 => (Buffer::I16(vec![0; n]), || Values::Int64(Vec::new())),
                5 => (Buffer::U16(vec![0; n]), || Values::UInt64(Vec::new())),
                6 => (Buffer::I32(vec![0; n]), || Values::Integer(Vec::new())),
                7 => (Buffer::U32(vec![0; n]), || Values::UInt64(Vec::new())),
                8 => (Buffer::I64(vec![0; n]), || Values::Int64(Vec::new())),
                9 => (Buffer::U64(vec![0; n]), || Values::UInt64(Vec::new())),
                _ => (Buffer::Bool(vec![false; n]), || Values::Boolean(Vec::new())),
            };
            groups.push(Group {
                vrs: of_kind.iter().map(|v| v.value_reference).collect(),
                first: columns.len(),
                buffer,
            });
            columns.extend(of_kind.iter().map(|v| Column {
                name: v.name.clone(),
                values: empty(),
            }));
        }
        Ok(Recorder {
            groups,
            result: SimulationResult {
                time: Vec::new(),
                columns,
            },
            skipped,
        })
    }

    /// Make room for `rows` more samples (so that recording allocates nothing per step).
    pub fn reserve(&mut self, rows: usize) {
        self.result.reserve(rows);
    }

    /// Get the values at `time` and append a row.
    pub fn sample(&mut self, instance: &mut Instance, time: f64) -> Result<(), FmuError> {
        for g in &mut self.groups {
            if let Err(e) = g.sample(instance, &mut self.result.columns) {
                // Drop the part of the row already taken: every column as long as `time`.
                let rows = self.result.time.len();
                for c in &mut self.result.columns {
                    c.values.truncate(rows);
                }
                return Err(e);
            }
        }
        self.result.time.push(time);
        Ok(())
    }

    /// The String, Binary and Clock variables that would have been recorded and are left
    /// out, in model order.
    pub fn skipped_strings(&self) -> &[String] {
        &self.skipped
    }

    /// What was recorded so far.
    pub fn result(&self) -> &SimulationResult {
        &self.result
    }

    /// Everything recorded, taken out of the recorder.
    pub fn into_result(self) -> SimulationResult {
        self.result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn remembered_texts_are_the_texts() {
        let reals = vec![
            0.0,
            0.0,
            -0.0,
            0.1,
            0.1,
            1e-5,
            1e-5,
            0.1,
            f64::NAN,
            f64::NAN,
            0.0,
        ];
        let result = SimulationResult {
            time: (0..reals.len()).map(|i| i as f64 * 0.01).collect(),
            columns: vec![Column {
                name: "x".into(),
                values: Values::Real(reals.clone()),
            }],
        };
        let mut format = RowFormatter::default();
        let mut with = Vec::new();
        let mut without = Vec::new();
        for (i, &x) in reals.iter().enumerate() {
            result.push_csv_row_with(&mut with, i, &mut format);
            push_python_repr(&mut without, result.time[i]);
            without.push(b',');
            push_python_repr(&mut without, x);
            without.push(b'\n');
        }
        assert_eq!(String::from_utf8(with), String::from_utf8(without));
    }
}
