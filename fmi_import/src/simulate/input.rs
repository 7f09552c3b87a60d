//! Inputs from a signal table, applied to the FMU exactly as fmpy's `Input` class does
//! (fmpy 0.3.32, `simulation.py`).
//!
//! - The inputs are the variables with causality `input` or variability `tunable` that have
//!   a column in the table. A Real that is neither discrete nor tunable is continuous and
//!   interpolated linearly; everything else is held (the last row at or before the time).
//! - Time events are the times of repeated rows and the times where the column of a
//!   discrete or tunable variable changes; an FMU that can vary its step stops at them.
//! - At a repeated time, "after the event" takes the last of the rows with that time.
//!   Times are compared with Python's `math.isclose` (relative 1e-9).

use crate::fmu::{Causality, FmuError, Instance, ModelDescription, Variability, VariableType};

use super::signals::SignalTable;
use super::SetupError;

/// `math.isclose(a, b)` with its defaults: `|a - b| <= 1e-9 * max(|a|, |b|)`.
pub fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// Which row(s) of the table hold the value at a time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pick {
    /// The value of one row.
    Row(usize),
    /// `w0 * table[i0] + w1 * table[i0 + 1]`.
    Blend {
        /// The row before the time.
        i0: usize,
        /// Its weight.
        w0: f64,
        /// The next row's weight.
        w1: f64,
    },
}

/// fmpy's `Input.interpolate`, returning which rows rather than the values.
pub fn locate(t: &[f64], time: f64, discrete: bool, after_event: bool) -> Pick {
    // np.searchsorted(t, time): the first index with t[i] >= time.
    locate_from(
        t,
        time,
        discrete,
        after_event,
        t.partition_point(|&ti| ti < time),
    )
}

/// np.searchsorted(t, time) on the non-decreasing `t`, from the answer of the previous call
/// (`cursor`, updated): a simulation asks for times that only grow, so this steps forward a
/// row or two instead of searching; a time before the cursor's searches afresh.
fn searchsorted(t: &[f64], time: f64, cursor: &mut usize) -> usize {
    let mut i = (*cursor).min(t.len());
    if i > 0 && t[i - 1] >= time {
        i = t.partition_point(|&ti| ti < time);
    } else {
        while i < t.len() && t[i] < time {
            i += 1;
        }
    }
    *cursor = i;
    i
}

/// [`locate`] with np.searchsorted(t, time) given as `i0`.
fn locate_from(t: &[f64], time: f64, discrete: bool, after_event: bool, mut i0: usize) -> Pick {
    let n = t.len();
    if n < 2 {
        return Pick::Row(0); // only one sample
    }
    if i0 == 0 {
        return Pick::Row(0); // hold the first value
    }
    if i0 == n {
        return Pick::Row(n - 1); // hold the last value
    }
    if discrete {
        let mut i = i0 - 1;
        if after_event {
            while i + 1 < n && (t[i + 1] < time || isclose(time, t[i + 1])) {
                i += 1;
            }
        }
        return Pick::Row(i);
    }
    // A time event: several rows at this time.
    if isclose(time, t[i0]) && i0 < n - 1 && isclose(t[i0], t[i0 + 1]) {
        if after_event {
            while i0 < n - 1 && isclose(t[i0], t[i0 + 1]) {
                i0 += 1;
            }
        }
        return Pick::Row(i0);
    }
    i0 -= 1;
    let (t0, t1) = (t[i0], t[i0 + 1]);
    let w0 = (t1 - time) / (t1 - t0);
    Pick::Blend {
        i0,
        w0,
        w1: 1.0 - w0,
    }
}

impl Pick {
    /// The value of `column` (a column of the table whose times were located) at the time.
    pub fn value(self, column: &[f64]) -> f64 {
        match self {
            Pick::Row(i) => column[i],
            Pick::Blend { i0, w0, w1 } => w0 * column[i0] + w1 * column[i0 + 1],
        }
    }
}

/// The variables of one type in fmpy's grouping (continuous or discrete), and their columns.
struct Group {
    ty: VariableType,
    vrs: Vec<u32>,
    /// Names, for messages.
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

/// The variables of one type set with one call: the continuous group's (Reals only) then
/// the discrete group's of that type, each column marked discrete or not.
struct SetCall {
    ty: VariableType,
    vrs: Vec<u32>,
    columns: Vec<(bool, Vec<f64>)>,
}

/// The input of one simulation: fmpy's `Input`.
pub struct Input {
    time: Vec<f64>,
    events: Vec<f64>,
    /// One call per type, in the order the types first appear (continuous first).
    calls: Vec<SetCall>,
    /// The names of the variables set, continuous ones first (fmpy's order).
    names: Vec<String>,
    /// np.searchsorted's answer at the last applied time.
    cursor: usize,
    /// Reused by [`Input::apply`]: nothing is allocated per step. The values interpolated,
    /// then converted to the call's type.
    reals: Vec<f64>,
    typed: TypedBuffers,
}

impl Input {
    /// Match the table's columns to the model's variables. Inputs without a column are
    /// reported on stderr, as fmpy does; so are columns that set nothing.
    pub fn new(md: &ModelDescription, table: &SignalTable) -> Result<Input, SetupError> {
        let mut continuous: Vec<Group> = Vec::new();
        let mut discrete: Vec<Group> = Vec::new();
        let mut used = vec![false; table.names.len()];
        for v in &md.variables {
            if v.causality != Causality::Input && v.variability != Variability::Tunable {
                continue;
            }
            let Some(j) = table.names.iter().position(|n| *n == v.name) else {
                if v.causality == Causality::Input {
                    eprintln!("Warning: missing input for variable \"{}\"", v.name);
                }
                continue;
            };
            used[j] = true;
            let is_continuous = matches!(v.ty, VariableType::Real | VariableType::Float32)
                && !matches!(v.variability, Variability::Discrete | Variability::Tunable);
            if v.ty == VariableType::Unsupported {
                return Err(SetupError::InputUnsupported {
                    column: v.name.clone(),
                    error: v.unsupported(),
                });
            }
            let column = convert(&table.columns[j], v.ty, &v.name, &table.time)?;
            let groups = if is_continuous {
                &mut continuous
            } else {
                &mut discrete
            };
            // One group per type, in the order the types first appear (a Python dict).
            let ty = if v.ty == VariableType::Enumeration {
                VariableType::Integer
            } else {
                v.ty
            };
            let group = match groups.iter().position(|g| g.ty == ty) {
                Some(i) => &mut groups[i],
                None => {
                    groups.push(Group {
                        ty,
                        vrs: Vec::new(),
                        names: Vec::new(),
                        columns: Vec::new(),
                    });
                    let last = groups.len() - 1;
                    &mut groups[last]
                }
            };
            group.vrs.push(v.value_reference);
            group.names.push(v.name.clone());
            group.columns.push(column);
        }
        for (name, used) in table.names.iter().zip(used) {
            if !used {
                eprintln!("Warning: the input column \"{name}\" is not an input or tunable variable of the model; it sets nothing");
            }
        }
        let names = continuous
            .iter()
            .chain(&discrete)
            .flat_map(|g| g.names.iter().cloned())
            .collect();
        let mut calls: Vec<SetCall> = Vec::new();
        let marked = continuous
            .into_iter()
            .map(|g| (false, g))
            .chain(discrete.into_iter().map(|g| (true, g)));
        for (is_discrete, g) in marked {
            let call = match calls.iter().position(|c| c.ty == g.ty) {
                Some(i) => &mut calls[i],
                None => {
                    calls.push(SetCall {
                        ty: g.ty,
                        vrs: Vec::new(),
                        columns: Vec::new(),
                    });
                    let last = calls.len() - 1;
                    &mut calls[last]
                }
            };
            call.vrs.extend(g.vrs);
            call.columns
                .extend(g.columns.into_iter().map(|c| (is_discrete, c)));
        }
        let most = calls.iter().map(|c| c.vrs.len()).max().unwrap_or(0);
        Ok(Input {
            time: table.time.clone(),
            events: find_events(md, table),
            calls,
            names,
            cursor: 0,
            reals: Vec::with_capacity(most),
            typed: TypedBuffers::with_capacity(most),
        })
    }

    /// The sorted time events (always ending in +infinity).
    pub fn events(&self) -> &[f64] {
        &self.events
    }

    /// fmpy's `Input.nextEvent`: the first event after `time` that is not close to it.
    /// fmpy scans the events from the start at every step; the events are sorted, so a
    /// binary search finds the first one after `time` and only the close ones are skipped.
    pub fn next_event(&self, time: f64) -> f64 {
        next_event(&self.events, time)
    }

    /// fmpy's `Input.apply(time, after_event=...)`: the values fmpy sets, one call per type
    /// (fmpy makes one per type for the continuous variables and another for the discrete
    /// ones; the values are the same). Allocates nothing for the FMI 2.0 types.
    pub fn apply(
        &mut self,
        instance: &mut Instance,
        time: f64,
        after_event: bool,
    ) -> Result<(), FmuError> {
        let i0 = searchsorted(&self.time, time, &mut self.cursor);
        let continuous = locate_from(&self.time, time, false, after_event, i0);
        let discrete = locate_from(&self.time, time, true, after_event, i0);
        for call in &self.calls {
            let values = &mut self.reals;
            values.clear();
            values.extend(
                call.columns.iter().map(|(is_discrete, c)| {
                    if *is_discrete { discrete } else { continuous }.value(c)
                }),
            );
            match call.ty {
                VariableType::Real => instance.set_real(&call.vrs, values)?,
                // The columns were checked to hold integers (see `convert`).
                VariableType::Integer => {
                    instance.set_integer(&call.vrs, cast(&mut self.typed.i32s, values))?
                }
                VariableType::Boolean => {
                    let v = &mut self.typed.bools;
                    v.clear();
                    v.extend(values.iter().map(|&x| x != 0.0));
                    instance.set_boolean(&call.vrs, v)?
                }
                // FMI 3.0: the table as fmpy converts it (see `convert`), the blend of a
                // continuous Float32 computed in double and rounded, as numpy and ctypes do.
                VariableType::Float32 => {
                    let v = &mut self.typed.f32s;
                    v.clear();
                    v.extend(values.iter().map(|&x| x as f32));
                    instance.set_float32(&call.vrs, v)?
                }
                VariableType::Int8 => {
                    instance.set_int8(&call.vrs, cast(&mut self.typed.i8s, values))?
                }
                VariableType::UInt8 => {
                    instance.set_uint8(&call.vrs, cast(&mut self.typed.u8s, values))?
                }
                VariableType::Int16 => {
                    instance.set_int16(&call.vrs, cast(&mut self.typed.i16s, values))?
                }
                VariableType::UInt16 => {
                    instance.set_uint16(&call.vrs, cast(&mut self.typed.u16s, values))?
                }
                VariableType::UInt32 => {
                    instance.set_uint32(&call.vrs, cast(&mut self.typed.u32s, values))?
                }
                VariableType::Int64 | VariableType::Enumeration64 => {
                    instance.set_int64(&call.vrs, cast(&mut self.typed.i64s, values))?
                }
                VariableType::UInt64 => {
                    instance.set_uint64(&call.vrs, cast(&mut self.typed.u64s, values))?
                }
                VariableType::String
                | VariableType::Enumeration
                | VariableType::Binary
                | VariableType::Clock
                | VariableType::Unsupported => {
                    unreachable!(
                        "no String, Binary, Clock or Unsupported groups (refused in new), Enumeration grouped as Integer"
                    )
                }
            }
        }
        Ok(())
    }

    /// Names of the variables the input sets, continuous ones first.
    pub fn variable_names(&self) -> Vec<&str> {
        self.names.iter().map(String::as_str).collect()
    }
}

/// Held values of an integer type, checked by `convert` to be integers in its range, written
/// into `buffer` (kept from step to step: no allocation per step).
fn cast<'b, T: FromF64>(buffer: &'b mut Vec<T>, values: &[f64]) -> &'b [T] {
    buffer.clear();
    buffer.extend(values.iter().map(|&x| T::from_f64(x)));
    buffer
}

/// The per-step buffers of the types beyond Float64, one per type.
#[derive(Debug, Default)]
struct TypedBuffers {
    i32s: Vec<i32>,
    bools: Vec<bool>,
    f32s: Vec<f32>,
    i8s: Vec<i8>,
    u8s: Vec<u8>,
    i16s: Vec<i16>,
    u16s: Vec<u16>,
    u32s: Vec<u32>,
    i64s: Vec<i64>,
    u64s: Vec<u64>,
}

impl TypedBuffers {
    /// Room for `most` values in the FMI 2.0 ones (the FMI 3.0 ones grow at their first use).
    fn with_capacity(most: usize) -> TypedBuffers {
        TypedBuffers {
            i32s: Vec::with_capacity(most),
            bools: Vec::with_capacity(most),
            ..TypedBuffers::default()
        }
    }
}

/// `x as T` for the integer types.
trait FromF64 {
    fn from_f64(x: f64) -> Self;
}

macro_rules! from_f64 {
    ($($t:ty),*) => {
        $(impl FromF64 for $t {
            fn from_f64(x: f64) -> Self {
                x as $t
            }
        })*
    };
}
from_f64!(i8, u8, i16, u16, i32, u32, i64, u64);

/// The range of a C integer type as doubles: the truncated value must be at least the first
/// and below the second.
fn integer_range(ty: VariableType) -> Option<(f64, f64)> {
    let two = |bits: i32| 2f64.powi(bits);
    Some(match ty {
        VariableType::Integer | VariableType::Enumeration | VariableType::Boolean => {
            (i32::MIN as f64, two(31))
        }
        VariableType::Int8 => (-two(7), two(7)),
        VariableType::UInt8 => (0.0, two(8)),
        VariableType::Int16 => (-two(15), two(15)),
        VariableType::UInt16 => (0.0, two(16)),
        VariableType::UInt32 => (0.0, two(32)),
        VariableType::Int64 | VariableType::Enumeration64 => (-two(63), two(63)),
        VariableType::UInt64 => (0.0, two(64)),
        _ => return None,
    })
}

/// A column as fmpy hands it to the FMU: doubles for Reals, rounded to float for Float32s;
/// for the integer types and Booleans the double truncated toward zero (numpy's cast to the
/// C type), Boolean true when that is not 0. A value that the C type cannot hold (NaN,
/// infinite, out of range) is an error here.
fn convert(
    column: &[f64],
    ty: VariableType,
    name: &str,
    time: &[f64],
) -> Result<Vec<f64>, SetupError> {
    let refuse = |why| SetupError::InputType {
        column: name.to_owned(),
        why,
    };
    match ty {
        VariableType::Real => Ok(column.to_vec()),
        VariableType::Float32 => Ok(column.iter().map(|&x| f64::from(x as f32)).collect()),
        VariableType::Unsupported => Err(refuse("has a type this importer does not write")),
        VariableType::String => Err(refuse("is a String variable; a CSV input cannot set it")),
        // fmpy has no setter for them: a column for one is a KeyError there.
        VariableType::Binary => Err(refuse("is a Binary variable; a CSV input cannot set it")),
        VariableType::Clock => Err(refuse("is a Clock variable; a CSV input cannot set it")),
        _ => {
            let (lo, hi) = integer_range(ty).unwrap_or((0.0, 0.0));
            column
                .iter()
                .zip(time)
                .map(|(&x, &t)| {
                    if x.is_finite() && x.trunc() >= lo && x.trunc() < hi {
                        Ok(x.trunc())
                    } else {
                        Err(SetupError::InputNotInteger {
                            column: name.to_owned(),
                            time: t,
                            value: x,
                            ty,
                        })
                    }
                })
                .collect()
        }
    }
}

/// fmpy's `Input.nextEvent` on sorted `events`: the first after `time` and not close to it
/// (infinity if none).
pub fn next_event(events: &[f64], time: f64) -> f64 {
    let after = events.partition_point(|&t| t <= time);
    events[after..]
        .iter()
        .copied()
        .find(|&t| !isclose(t, time))
        .unwrap_or(f64::INFINITY)
}

/// fmpy's `Input.findEvents` for the model's discrete and tunable variables.
fn find_events(md: &ModelDescription, table: &SignalTable) -> Vec<f64> {
    let held = md
        .variables
        .iter()
        .filter(|v| matches!(v.variability, Variability::Discrete | Variability::Tunable))
        .filter_map(|v| table.column(&v.name));
    time_events(&table.time, held)
}

/// fmpy's `Input.findEvents`: the times of repeated rows of `time`, and the times where one
/// of the `held` columns (those of discrete or tunable variables) changes (a NaN counts as a
/// change, as in numpy); sorted, without repeats, ending in +infinity.
pub fn time_events<'a>(time: &[f64], held: impl IntoIterator<Item = &'a [f64]>) -> Vec<f64> {
    let t = time;
    let mut events = vec![f64::INFINITY];
    if t.len() >= 2 {
        for i in 0..t.len() - 1 {
            if t[i + 1] - t[i] == 0.0 {
                events.push(t[i]);
            }
        }
        for y in held {
            for i in 0..y.len() - 1 {
                if y[i + 1] - y[i] != 0.0 || (y[i + 1] - y[i]).is_nan() {
                    events.push(t[i + 1]);
                }
            }
        }
    }
    events.sort_by(f64::total_cmp);
    events.dedup();
    events
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: [f64; 5] = [0.0, 0.5, 1.0, 1.0, 2.0];

    #[test]
    fn continuous_values_interpolate_and_jump_after_the_event() {
        assert_eq!(locate(&T, -1.0, false, true), Pick::Row(0));
        assert_eq!(locate(&T, 3.0, false, true), Pick::Row(4));
        assert_eq!(
            locate(&T, 0.25, false, true),
            Pick::Blend {
                i0: 0,
                w0: 0.5,
                w1: 0.5
            }
        );
        // At the repeated time 1.0: the first row before the event, the last one after it.
        assert_eq!(locate(&T, 1.0, false, false), Pick::Row(2));
        assert_eq!(locate(&T, 1.0, false, true), Pick::Row(3));
        // Just past it: interpolate from the last row at 1.0.
        assert_eq!(
            locate(&T, 1.5, false, true),
            Pick::Blend {
                i0: 3,
                w0: 0.5,
                w1: 0.5
            }
        );
        // At a plain row: w0 = 0, i.e. that row's value.
        assert_eq!(
            locate(&T, 0.5, false, true),
            Pick::Blend {
                i0: 0,
                w0: 0.0,
                w1: 1.0
            }
        );
    }

    #[test]
    fn discrete_values_hold_the_last_row_at_or_before_the_time() {
        assert_eq!(locate(&T, 0.25, true, true), Pick::Row(0));
        assert_eq!(locate(&T, 0.5, true, true), Pick::Row(1));
        // fmpy without after_event takes the row before an exact hit.
        assert_eq!(locate(&T, 0.5, true, false), Pick::Row(0));
        assert_eq!(locate(&T, 1.0, true, true), Pick::Row(3));
        assert_eq!(
            locate(&T, 0.5 - 1e-12, true, true),
            Pick::Row(1),
            "isclose counts as reached"
        );
        assert_eq!(locate(&T, 0.0, true, true), Pick::Row(0));
        assert_eq!(locate(&[3.0], 7.0, true, true), Pick::Row(0));
    }

    #[test]
    fn next_event_is_fmpys_scan() {
        // fmpy: for t in t_events: if t > time and not isclose(t, time): return t
        let scan = |events: &[f64], time: f64| {
            events
                .iter()
                .copied()
                .find(|&t| t > time && !isclose(t, time))
                .unwrap_or(f64::INFINITY)
        };
        let events = [
            0.0,
            0.5,
            1.0,
            1.0 + 1e-10,
            1.0 + 2e-9,
            2.0,
            1e6,
            f64::INFINITY,
        ];
        for time in [
            -1.0,
            0.0,
            0.25,
            0.5,
            0.5 - 1e-12,
            1.0,
            1.0 + 1e-10,
            1.0 + 3e-9,
            1.5,
            2.0,
            3.0,
            1e6,
            2e6,
        ] {
            assert_eq!(next_event(&events, time), scan(&events, time), "{time}");
        }
        assert_eq!(next_event(&[f64::INFINITY], 5.0), f64::INFINITY);
    }

    #[test]
    fn the_cursor_finds_what_a_search_finds() {
        let t = [0.0, 0.5, 1.0, 1.0, 1.0, 2.0, 2.5, 7.0];
        let times = [
            -1.0, 0.0, 0.0, 0.25, 0.5, 1.0, 1.0, 0.75, 1.5, 2.0, 7.0, 8.0, 0.0, 3.0, 1.0,
        ];
        let mut cursor = 0;
        for time in times {
            let search = t.partition_point(|&ti| ti < time);
            assert_eq!(searchsorted(&t, time, &mut cursor), search, "{time}");
        }
    }

    #[test]
    fn isclose_is_pythons() {
        assert!(isclose(1.0, 1.0 + 1e-10));
        assert!(!isclose(1.0, 1.0 + 1e-8));
        assert!(!isclose(0.0, 1e-300));
        assert!(isclose(f64::INFINITY, f64::INFINITY));
    }
}
