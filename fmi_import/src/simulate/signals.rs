//! CSV files as fmpy reads and writes them (`fmpy.util.read_csv`, `write_csv`).
//!
//! Input: a header of column names (quotes stripped), the first column the time, every
//! other cell a number as Python's `float()` reads it (also `true`/`false`, which fmpy itself
//! does not accept). Output: quoted names, numbers as Python's `repr(float)` (the shortest text
//! that reads back to the same double), Integers as integers, Booleans as `True`/`False`.

use std::path::Path;

use super::SignalsError;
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
pub fn read_signals(path: &Path) -> Result<SignalTable, SignalsError> {
    let text = std::fs::read_to_string(path).map_err(|error| SignalsError::Read {
        path: path.to_owned(),
        error,
    })?;
    parse_signals(&text).map_err(|error| SignalsError::InFile {
        path: path.to_owned(),
        error: Box::new(error),
    })
}

/// Parse the text of a CSV file of signals. Time must not decrease (fmpy's interpolation
/// assumes it), and cannot be NaN.
pub fn parse_signals(text: &str) -> Result<SignalTable, SignalsError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or(SignalsError::Empty)?;
    let all_names: Vec<String> = header
        .trim_end()
        .split(',')
        .map(|n| n.trim().trim_matches('"').to_owned())
        .collect();
    if all_names.iter().any(String::is_empty) {
        return Err(SignalsError::EmptyName {
            header: header.to_owned(),
        });
    }
    for (i, name) in all_names.iter().enumerate() {
        if all_names[..i].contains(name) {
            return Err(SignalsError::DuplicateColumn(name.clone()));
        }
    }
    let mut time = Vec::new();
    let mut columns = vec![Vec::new(); all_names.len() - 1];
    // One pass over each line's cells, straight into the columns (nothing allocated per row).
    for (number, line) in lines {
        let mut count = 0;
        for (j, cell) in line.trim_end().split(',').enumerate() {
            count = j + 1;
            if j >= all_names.len() {
                break;
            }
            let value = parse_cell(cell).ok_or_else(|| SignalsError::NotANumber {
                line: number + 1,
                column: all_names[j].clone(),
                cell: cell.to_owned(),
            })?;
            if j == 0 {
                if value.is_nan() {
                    return Err(SignalsError::NanTime(number + 1));
                }
                if time.last().is_some_and(|&last| value < last) {
                    return Err(SignalsError::TimeDecreases {
                        line: number + 1,
                        cell: cell.to_owned(),
                    });
                }
                time.push(value);
            } else {
                columns[j - 1].push(value);
            }
        }
        if count != all_names.len() {
            return Err(SignalsError::RowLength {
                line: number + 1,
                values: line.trim_end().split(',').count(),
                columns: all_names.len(),
            });
        }
    }
    if time.is_empty() {
        return Err(SignalsError::NoRows);
    }
    Ok(SignalTable {
        names: all_names[1..].to_vec(),
        time,
        columns,
    })
}

fn parse_cell(cell: &str) -> Option<f64> {
    let cell = cell.trim();
    if let Ok(v) = cell.parse::<f64>() {
        return Some(v); // the common case, without lowercasing a copy
    }
    if cell.eq_ignore_ascii_case("true") {
        Some(1.0)
    } else if cell.eq_ignore_ascii_case("false") {
        Some(0.0)
    } else {
        parse_real(cell)
    }
}

/// A double as Python's `repr` (and numpy's `str`) writes it: the shortest digits that read
/// back to the same value; fixed notation for decimal exponents from -4 to 15, else
/// scientific with a signed exponent of at least two digits (`1e-05`, `1.5e+16`); `nan`,
/// `inf`, `-inf`; integral values end in `.0`.
pub fn python_repr(x: f64) -> String {
    let mut out = Vec::with_capacity(24);
    push_python_repr(&mut out, x);
    // ASCII only: each byte is its char.
    out.into_iter().map(char::from).collect()
}

/// `nan`, `inf` or `-inf` for a value that is not finite (Python's and numpy's texts): true
/// when written.
fn push_non_finite(out: &mut Vec<u8>, x: f64) -> bool {
    if x.is_finite() {
        return false;
    }
    out.extend_from_slice(if x.is_nan() {
        b"nan"
    } else if x > 0.0 {
        b"inf"
    } else {
        b"-inf"
    });
    true
}

/// [`python_repr`] appended to `out`, without allocating: the shortest digits from `zmij`
/// (ryu's digits and notation in about half its instructions; zmij signs a positive
/// exponent, `1e+16`, as Python does), whose notation differs from Python's only in a
/// negative exponent of one digit (`1e-7`, Python `1e-07`) and for exponent -5, which zmij
/// writes fixed (`0.00001`) and Python as `1e-05`.
pub fn push_python_repr(out: &mut Vec<u8>, x: f64) {
    if push_non_finite(out, x) {
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let text = buffer.format_finite(x).as_bytes();
    let (sign, body) = match text.split_first() {
        Some((b'-', rest)) => (&b"-"[..], rest),
        _ => (&b""[..], text),
    };
    out.extend_from_slice(sign);
    if let Some(e) = body.iter().position(|&c| c == b'e') {
        // "d.ddde-7" / "de+30": Python signs the exponent and gives it two digits at least.
        out.extend_from_slice(&body[..e]);
        out.push(b'e');
        let exponent = &body[e + 1..];
        let (negative, digits) = match exponent.split_first() {
            Some((b'-', rest)) => (true, rest),
            Some((b'+', rest)) => (false, rest),
            _ => (false, exponent),
        };
        out.push(if negative { b'-' } else { b'+' });
        if digits.len() < 2 {
            out.push(b'0');
        }
        out.extend_from_slice(digits);
    } else if body.starts_with(b"0.0000") {
        // Decimal exponent -5 ("0.0000ddd"): Python's scientific "d.dde-05".
        let digits = &body[6..];
        out.push(digits[0]);
        if digits.len() > 1 {
            out.push(b'.');
            out.extend_from_slice(&digits[1..]);
        }
        out.extend_from_slice(b"e-05");
    } else {
        out.extend_from_slice(body);
    }
}

/// A float32 as numpy's `str(np.float32)` writes it (what `write_csv` prints for a Float32
/// column): the shortest digits that read back to the same float32; fixed notation for
/// `1e-4 <= |x| < 1e6` (and zero), integral values ending in `.0`; else scientific with the
/// trailing zeros and a lone point dropped and a signed exponent of two digits at least
/// (`1e+06`, `1.2345679e+08`, `1e-05`); `nan`, `inf`, `-inf`.
pub fn push_numpy_float32(out: &mut Vec<u8>, x: f32) {
    if push_non_finite(out, f64::from(x)) {
        return;
    }
    if x.is_sign_negative() {
        out.push(b'-');
    }
    let a = x.abs();
    let mut buffer = ryu::Buffer::new();
    let text = buffer.format_finite(a).as_bytes();
    // ryu's text as digits without leading zeros and the decimal exponent of the first one.
    let (mantissa, exponent) = match text.iter().position(|&c| c == b'e') {
        Some(e) => (&text[..e], parse_exponent(&text[e + 1..])),
        None => (text, 0),
    };
    let point = mantissa
        .iter()
        .position(|&c| c == b'.')
        .unwrap_or(mantissa.len());
    let mut digits: Vec<u8> = mantissa
        .iter()
        .copied()
        .filter(u8::is_ascii_digit)
        .collect();
    // The decimal exponent of digits[0] as written: `point - 1` plus ryu's own exponent.
    let mut exp10 = point as i32 - 1 + exponent;
    while digits.len() > 1 && digits[0] == b'0' {
        digits.remove(0);
        exp10 -= 1;
    }
    while digits.len() > 1 && digits.last() == Some(&b'0') {
        digits.pop();
    }
    if a == 0.0 {
        out.extend_from_slice(b"0.0");
        return;
    }
    if (1e-4..1e6).contains(&f64::from(a)) {
        let n = digits.len() as i32;
        if exp10 < 0 {
            out.extend_from_slice(b"0.");
            out.extend(std::iter::repeat_n(b'0', (-exp10 - 1) as usize));
            out.extend_from_slice(&digits);
        } else if exp10 + 1 < n {
            let split = (exp10 + 1) as usize;
            out.extend_from_slice(&digits[..split]);
            out.push(b'.');
            out.extend_from_slice(&digits[split..]);
        } else {
            out.extend_from_slice(&digits);
            out.extend(std::iter::repeat_n(b'0', (exp10 + 1 - n) as usize));
            out.extend_from_slice(b".0");
        }
    } else {
        out.push(digits[0]);
        if digits.len() > 1 {
            out.push(b'.');
            out.extend_from_slice(&digits[1..]);
        }
        out.push(b'e');
        out.push(if exp10 < 0 { b'-' } else { b'+' });
        let e = exp10.unsigned_abs();
        if e < 10 {
            out.push(b'0');
        }
        out.extend_from_slice(e.to_string().as_bytes());
    }
}

/// The exponent after ryu's `e` (`-7`, `30`).
fn parse_exponent(text: &[u8]) -> i32 {
    std::str::from_utf8(text)
        .ok()
        .and_then(|t| t.parse().ok())
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    #[test]
    fn float32_is_written_as_numpy_writes_it() {
        // Pairs printed by numpy 2.4 `str(np.float32(x))`.
        let cases: [(f32, &str); 22] = [
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (1.0, "1.0"),
            (2.5, "2.5"),
            (0.1, "0.1"),
            (1e16, "1e+16"),
            (1e15, "1e+15"),
            (1e-4, "1e-04"),
            (0.00012, "0.00012"),
            (1.0001e-4, "0.00010001"),
            (1e-5, "1e-05"),
            (1.5e-7, "1.5e-07"),
            (3.4e38, "3.4e+38"),
            (123456789.0, "1.2345679e+08"),
            (1.175_494_4e-38, "1.1754944e-38"),
            (1e-45, "1e-45"),
            (16777216.0, "1.6777216e+07"),
            (999999.94, "999999.94"),
            (1e6, "1e+06"),
            (65536.0, "65536.0"),
            (f32::INFINITY, "inf"),
            (-12345.5, "-12345.5"),
        ];
        for (x, text) in cases {
            let mut out = Vec::new();
            super::push_numpy_float32(&mut out, x);
            assert_eq!(String::from_utf8(out).unwrap(), text, "{x:e}");
        }
    }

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

    /// The former implementation, from Rust's own shortest formatter (`{:e}`, independent of
    /// ryu): the oracle for the fast one.
    fn python_repr_from_core(x: f64) -> String {
        use std::fmt::Write as _;
        if x.is_nan() {
            return "nan".into();
        }
        if x.is_infinite() {
            return if x > 0.0 { "inf" } else { "-inf" }.into();
        }
        let sign = if x.is_sign_negative() { "-" } else { "" };
        let shortest = format!("{:e}", x.abs());
        let (mantissa, exponent) = shortest.split_once('e').unwrap();
        let exponent: i32 = exponent.parse().unwrap();
        let digits: String = mantissa.chars().filter(|c| *c != '.').collect();
        let n = digits.len() as i32;
        let mut out = String::from(sign);
        if (-4..16).contains(&exponent) {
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

    #[test]
    fn python_repr_equals_the_core_formatter_on_random_doubles() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut values = Vec::new();
        for _ in 0..300_000 {
            values.push(f64::from_bits(rng.random::<u64>()));
            values.push(f64::from_bits(rng.random::<u64>() & 0x800f_ffff_ffff_ffff));
            values.push(rng.random_range(-1e6..1e6));
            values.push(rng.random_range(-1e-3..1e-3));
            values.push(rng.random_range(-100_000i64..100_000) as f64);
        }
        // Every decade's edges, where the notation changes.
        for e in -330..310 {
            let p = 10f64.powi(e);
            for v in [
                p,
                -p,
                p * 1.5,
                p * 0.999_999_999,
                f64::from_bits(p.to_bits() + 1),
            ] {
                values.push(v);
            }
        }
        let mut ties = 0;
        for v in values {
            let (ours, core) = (python_repr(v), python_repr_from_core(v));
            if ours == core {
                continue;
            }
            // Where two shortest texts are equally close, Python and ryu take the even last
            // digit and Rust's formatter the odd one (755400863784801.25 is "...801.2" in
            // Python); tests/fmpy checks such values against Python itself.
            let (a, b) = (ours.as_bytes(), core.as_bytes());
            let end = a.iter().position(|&c| c == b'e').unwrap_or(a.len());
            let last = a[..end].iter().rposition(|c| c.is_ascii_digit()).unwrap();
            let tie = a.len() == b.len()
                && a[..last] == b[..last]
                && a[last + 1..] == b[last + 1..]
                && a[last].abs_diff(b[last]) == 1
                && (a[last] - b'0').is_multiple_of(2)
                && ours.parse::<f64>().unwrap().to_bits() == v.to_bits()
                && core.parse::<f64>().unwrap().to_bits() == v.to_bits();
            assert!(tie, "{v:e}: {ours} vs {core}");
            ties += 1;
        }
        assert!(ties < 100, "{ties} ties");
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
        let e = parse_signals("time,u\n0,1\n1,x\n").unwrap_err().to_string();
        assert!(
            e.contains("line 3") && e.contains("\"u\"") && e.contains("\"x\""),
            "{e}"
        );
        assert!(parse_signals("time,u\n0,1,2\n")
            .unwrap_err()
            .to_string()
            .contains("3 values for 2 columns"));
        assert!(parse_signals("time,u\n1,1\n0,2\n")
            .unwrap_err()
            .to_string()
            .contains("before the previous"));
        assert!(parse_signals("time,u\n")
            .unwrap_err()
            .to_string()
            .contains("no rows"));
        assert!(parse_signals("").unwrap_err().to_string().contains("empty"));
        assert!(parse_signals("time,u,u\n0,1,2\n")
            .unwrap_err()
            .to_string()
            .contains("twice"));
        assert!(parse_signals("time,u\nnan,1\n")
            .unwrap_err()
            .to_string()
            .contains("NaN"));
    }
}
