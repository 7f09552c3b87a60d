//! CSV files as fmpy reads and writes them (`fmpy.util.read_csv`, `write_csv`).
//!
//! Input: a header of column names (quotes stripped), the first column the time, every
//! other cell a number as Python's `float()` reads it (also `true`/`false`, which fmpy itself
//! does not accept). Output: quoted names, numbers as Python's `repr(float)` (the shortest text
//! that reads back to the same double), Integers as integers, Booleans as `True`/`False`.

use std::fmt::Write as _;
use std::path::Path;

use crate::fmu::model_description::parse_real;

/// A table of signals: the time column and the other columns, all as doubles.
#[derive(Clone, Debug, PartialEq)]
pub struct SignalTable {
    /// Names of the columns after the time column.
    pub names: Vec<String>,
    /// The first column.
    pub time: Vec<f64>,
    /// `columns[j][i]`: column `names[j]` at `time[i]`.
    pub columns: Vec<Vec<f64>>,
}

impl SignalTable {
    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|j| self.columns[j].as_slice())
    }
}

/// Read a CSV file of signals; errors name the file, line and column.
pub fn read_signals(path: &Path) -> Result<SignalTable, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    parse_signals(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Parse the text of a CSV file of signals. Time must not decrease (fmpy's interpolation
/// assumes it), and cannot be NaN.
pub fn parse_signals(text: &str) -> Result<SignalTable, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or("the file is empty")?;
    let all_names: Vec<String> = header
        .trim_end()
        .split(',')
        .map(|n| n.trim().trim_matches('"').to_owned())
        .collect();
    if all_names.iter().any(String::is_empty) {
        return Err(format!("line 1: an empty column name in {header:?}"));
    }
    for (i, name) in all_names.iter().enumerate() {
        if all_names[..i].contains(name) {
            return Err(format!("line 1: the column {name:?} appears twice"));
        }
    }
    let mut time = Vec::new();
    let mut columns = vec![Vec::new(); all_names.len() - 1];
    for (number, line) in lines {
        let cells: Vec<&str> = line.trim_end().split(',').collect();
        if cells.len() != all_names.len() {
            return Err(format!(
                "line {}: {} values for {} columns",
                number + 1,
                cells.len(),
                all_names.len()
            ));
        }
        for (j, cell) in cells.iter().enumerate() {
            let value = parse_cell(cell).ok_or_else(|| {
                format!(
                    "line {}, column {:?}: {cell:?} is not a number",
                    number + 1,
                    all_names[j]
                )
            })?;
            if j == 0 {
                if value.is_nan() {
                    return Err(format!("line {}: the time is NaN", number + 1));
                }
                if time.last().is_some_and(|&last| value < last) {
                    return Err(format!(
                        "line {}: the time {cell} is before the previous row's",
                        number + 1
                    ));
                }
                time.push(value);
            } else {
                columns[j - 1].push(value);
            }
        }
    }
    if time.is_empty() {
        return Err("the file has a header but no rows".into());
    }
    Ok(SignalTable {
        names: all_names[1..].to_vec(),
        time,
        columns,
    })
}

fn parse_cell(cell: &str) -> Option<f64> {
    let cell = cell.trim();
    match cell.to_ascii_lowercase().as_str() {
        "true" => Some(1.0),
        "false" => Some(0.0),
        _ => parse_real(cell),
    }
}

/// A double as Python's `repr` (and numpy's `str`) writes it: the shortest digits that read
/// back to the same value; fixed notation for decimal exponents from -4 to 15, else
/// scientific with a signed exponent of at least two digits (`1e-05`, `1.5e+16`); `nan`,
/// `inf`, `-inf`; integral values end in `.0`.
pub fn python_repr(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    let sign = if x.is_sign_negative() { "-" } else { "" };
    // Rust's `{:e}` prints the shortest round-trip digits: "1.2345e-5", "1e16", "0e0".
    let shortest = format!("{:e}", x.abs());
    let (mantissa, exponent) = shortest.split_once('e').expect("`{:e}` has an exponent");
    let exponent: i32 = exponent.parse().expect("an integer exponent");
    let digits: String = mantissa.chars().filter(|c| *c != '.').collect();
    let n = digits.len() as i32;
    let mut out = String::from(sign);
    if (-4..16).contains(&exponent) {
        // The decimal point goes after `exponent + 1` digits.
        let point = exponent + 1;
        if point <= 0 {
            out.push_str("0.");
            out.push_str(&"0".repeat((-point) as usize));
            out.push_str(&digits);
        } else if point < n {
            out.push_str(&digits[..point as usize]);
            out.push('.');
            out.push_str(&digits[point as usize..]);
        } else {
            out.push_str(&digits);
            out.push_str(&"0".repeat((point - n) as usize));
            out.push_str(".0");
        }
    } else {
        out.push_str(&digits[..1]);
        if n > 1 {
            out.push('.');
            out.push_str(&digits[1..]);
        }
        let _ = write!(
            out,
            "e{}{:02}",
            if exponent < 0 { '-' } else { '+' },
            exponent.abs()
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn python_repr_matches_python() {
        // Pairs printed by Python 3.11 `repr(float)` (and numpy's `str(np.float64)`).
        let cases = [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (1.0, "1.0"),
            (0.1, "0.1"),
            (0.30000000000000004, "0.30000000000000004"),
            (1e16, "1e+16"),
            (1e15, "1000000000000000.0"),
            (123456789012345680.0, "1.2345678901234568e+17"),
            (0.0001, "0.0001"),
            (0.00001, "1e-05"),
            (1.5e-7, "1.5e-07"),
            (5e-324, "5e-324"),
            (1.5e300, "1.5e+300"),
            (-2.5, "-2.5"),
            (1.7999999999999998, "1.7999999999999998"),
            (f64::NAN, "nan"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (f64::MAX, "1.7976931348623157e+308"),
            (12345.678, "12345.678"),
        ];
        for (x, text) in cases {
            assert_eq!(python_repr(x), text, "{x:e}");
        }
    }

    #[test]
    fn python_repr_round_trips() {
        let mut x = 1.234567890123e-310_f64;
        while x < 1e300 {
            for v in [x, -x, x * std::f64::consts::PI] {
                assert_eq!(
                    python_repr(v).parse::<f64>().unwrap().to_bits(),
                    v.to_bits()
                );
            }
            x *= 7.31;
        }
    }

    #[test]
    fn signals_are_read_like_fmpy_reads_them() {
        let t =
            parse_signals("\"time\",\"u\",b\n0,1.5,0\n0.5,-2e-3,True\n0.5,inf,false\n").unwrap();
        assert_eq!(t.names, ["u", "b"]);
        assert_eq!(t.time, [0.0, 0.5, 0.5]);
        assert_eq!(t.column("u").unwrap(), [1.5, -0.002, f64::INFINITY]);
        assert_eq!(t.column("b").unwrap(), [0.0, 1.0, 0.0]);
        assert!(t.column("time").is_none());
    }

    #[test]
    fn bad_signal_files_name_the_line() {
        let e = parse_signals("time,u\n0,1\n1,x\n").unwrap_err();
        assert!(
            e.contains("line 3") && e.contains("\"u\"") && e.contains("\"x\""),
            "{e}"
        );
        assert!(parse_signals("time,u\n0,1,2\n")
            .unwrap_err()
            .contains("3 values for 2 columns"));
        assert!(parse_signals("time,u\n1,1\n0,2\n")
            .unwrap_err()
            .contains("before the previous"));
        assert!(parse_signals("time,u\n").unwrap_err().contains("no rows"));
        assert!(parse_signals("").unwrap_err().contains("empty"));
        assert!(parse_signals("time,u,u\n0,1,2\n")
            .unwrap_err()
            .contains("twice"));
        assert!(parse_signals("time,u\nnan,1\n")
            .unwrap_err()
            .contains("NaN"));
    }
}
