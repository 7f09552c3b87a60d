//! The run's logs, long format, numbers in the shortest text that reads back to the same
//! `f64` (ryu's text, written by the faster `zmij`; `NaN`, `inf`, `-inf` for the non-finite
//! ones). A cell that does not
//! apply (a particle's actuators, a virtual vehicle's commands, an estimate without a valid
//! measurement) is empty.
//!
//! `timeseries.csv`: one row per vehicle per log tick (`rates.log_hz`), so it grows as N.
//! Columns, in order:
//! - `time` (s), `vehicle` (0-based; controlled vehicles first, then the virtual ones),
//!   `virtual` (0 or 1);
//! - true state: `x`, `y`, `depth` (m), `roll`, `pitch`, `yaw`, `course` (rad), `speed` (m/s),
//!   `turn_rate` (rad/s);
//! - measurement given to the controller: `meas_valid`, `meas_x`, `meas_y`, `meas_depth`,
//!   `meas_course`, `meas_speed`, `meas_turn_rate`;
//! - commands in force: `turn_rate_cmd`, `steer_cmd`, `elevator_cmd`, `thrust_cmd`, and the
//!   controller's `order_estimate` and `K_effective` at this sample;
//! - actuator positions: `act_thrust`, `act_rudder`, `act_elevator`.
//!
//! `neighbours.csv`, only when asked (`[log] neighbours = true` or `--log-neighbours`), at
//! `[log] neighbours_hz`: one row per controlled vehicle and neighbour slot in use (it grows
//! as N^2). Columns: `time`, `vehicle`, `neighbour` (the neighbour's `vehicle` index), the
//! controller's estimates `est_x`, `est_y`, `est_s`, `est_v`, `est_rel_course` and the truth
//! in B_k `x`, `y`, `s`, `v`, `rel_course` (see [`crate::metrics::relative_truth`]).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::run::record::{Relative, Sample};

/// The header of `timeseries.csv`.
pub const TIMESERIES_HEADER: &str =
    "time,vehicle,virtual,x,y,depth,roll,pitch,yaw,course,speed,turn_rate,\
     meas_valid,meas_x,meas_y,meas_depth,meas_course,meas_speed,meas_turn_rate,\
     turn_rate_cmd,steer_cmd,elevator_cmd,thrust_cmd,order_estimate,K_effective,\
     act_thrust,act_rudder,act_elevator";

/// The header of `neighbours.csv`.
pub const NEIGHBOURS_HEADER: &str =
    "time,vehicle,neighbour,est_x,est_y,est_s,est_v,est_rel_course,x,y,s,v,rel_course";

/// Append `v` in its shortest round-trip text.
pub fn push_number(out: &mut Vec<u8>, v: f64) {
    let mut text = [0; NUMBER_LEN];
    let len = format_number(&mut text, v);
    out.extend_from_slice(&text[..len]);
}

/// The longest text of a number ("-2.2250738585072014e-308").
const NUMBER_LEN: usize = 24;

/// Write the shortest round-trip text of `v` into `text`, returning its length: the `zmij`
/// crate's digits (about half ryu's instructions), with a positive exponent written `e17`
/// as ryu writes it (zmij writes `e+17`), so the text is ryu's byte for byte (tested).
fn format_number(text: &mut [u8; NUMBER_LEN], v: f64) -> usize {
    let mut buffer = zmij::Buffer::new();
    let formatted = buffer.format(v).as_bytes();
    let n = formatted.len();
    // The exponent has one to three digits: a `+` can only be 2 to 4 bytes from the end.
    let plus = (2..=4.min(n))
        .map(|k| n - k)
        .find(|&i| formatted[i] == b'+');
    match plus {
        Some(i) => {
            text[..i].copy_from_slice(&formatted[..i]);
            text[i..n - 1].copy_from_slice(&formatted[i + 1..]);
            n - 1
        }
        None => {
            text[..n].copy_from_slice(formatted);
            n
        }
    }
}

/// Append the decimal digits of `n`.
pub fn push_index(out: &mut Vec<u8>, mut n: usize) {
    let mut digits = [0u8; 20];
    let mut i = digits.len();
    loop {
        i -= 1;
        digits[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[i..]);
}

/// The text of the numbers written last, by their bits: a log repeats many numbers (the
/// tick's time on every row, a measurement equal to the truth, a constant command), and a
/// copy costs a fraction of formatting one. Direct-mapped, so a lookup is one probe; the
/// text is the formatter's, so the bytes are the same with or without it.
struct Numbers {
    slots: Vec<CachedNumber>,
}

/// One formatted number; `len == 0` marks an empty slot (no number formats to nothing).
#[derive(Clone, Copy)]
struct CachedNumber {
    bits: u64,
    len: u8,
    text: [u8; NUMBER_LEN],
}

impl Numbers {
    const SLOTS: usize = 256;

    fn new() -> Self {
        Self {
            slots: vec![
                CachedNumber {
                    bits: 0,
                    len: 0,
                    text: [0; NUMBER_LEN],
                };
                Self::SLOTS
            ],
        }
    }

    /// The slot of a number's bits. Fibonacci hashing: the top byte of the product mixes
    /// every bit of the number.
    fn index(bits: u64) -> usize {
        (bits.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 56) as usize
    }

    /// Append `v` as [`push_number`] does.
    fn push(&mut self, out: &mut Vec<u8>, v: f64) {
        let bits = v.to_bits();
        let slot = &mut self.slots[Self::index(bits)];
        if slot.len == 0 || slot.bits != bits {
            slot.len = format_number(&mut slot.text, v) as u8;
            slot.bits = bits;
        }
        out.extend_from_slice(&slot.text[..usize::from(slot.len)]);
    }
}

fn cells(out: &mut Vec<u8>, numbers: &mut Numbers, values: &[f64]) {
    for &v in values {
        out.push(b',');
        numbers.push(out, v);
    }
}

/// One CSV file of a run, written a tick at a time: each tick's rows go to the operating
/// system in one `write(2)`, so that a process that dies later (an FMU crash ends it
/// through the crash handler's `_exit`) keeps every tick logged so far.
struct TickFile {
    path: PathBuf,
    out: BufWriter<File>,
    line: Vec<u8>,
    numbers: Numbers,
}

impl TickFile {
    fn create(path: &Path, header: &str) -> std::io::Result<Self> {
        let mut out = BufWriter::with_capacity(1 << 16, File::create(path)?);
        out.write_all(header.as_bytes())?;
        out.write_all(b"\n")?;
        Ok(Self {
            path: path.to_path_buf(),
            out,
            line: Vec::with_capacity(1024),
            numbers: Numbers::new(),
        })
    }

    /// Hand `self.line` (whole rows) to the buffer, emptying it.
    fn put_line(&mut self) -> std::io::Result<()> {
        self.out.write_all(&self.line)?;
        self.line.clear();
        Ok(())
    }
}

/// Streams samples to `timeseries.csv` (and `neighbours.csv` when asked).
pub struct TimeseriesWriter {
    series: TickFile,
    neighbours: Option<TickFile>,
}

impl TimeseriesWriter {
    /// Create `path` (`timeseries.csv`) and write its header; with `neighbours`, also
    /// create that file (`neighbours.csv`).
    pub fn create(path: &Path, neighbours: Option<&Path>) -> std::io::Result<Self> {
        Ok(Self {
            series: TickFile::create(path, TIMESERIES_HEADER)?,
            neighbours: neighbours
                .map(|p| TickFile::create(p, NEIGHBOURS_HEADER))
                .transpose()?,
        })
    }

    /// `timeseries.csv`.
    pub fn path(&self) -> &Path {
        &self.series.path
    }

    /// `neighbours.csv`, when it is written.
    pub fn neighbours_path(&self) -> Option<&Path> {
        self.neighbours.as_ref().map(|n| n.path.as_path())
    }

    /// Append the sample's rows to the files whose tick it is ([`Sample::log`],
    /// [`Sample::neighbour_log`]) and hand them to the operating system.
    pub fn write(&mut self, sample: &Sample) -> std::io::Result<()> {
        if sample.log {
            write_series(&mut self.series, sample)?;
            self.series.out.flush()?;
        }
        if let Some(file) = self.neighbours.as_mut().filter(|_| sample.neighbour_log) {
            write_neighbours(file, sample)?;
            file.out.flush()?;
        }
        Ok(())
    }

    /// Flush everything written so far to the files.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.series.out.flush()?;
        if let Some(n) = &mut self.neighbours {
            n.out.flush()?;
        }
        Ok(())
    }
}

fn write_series(file: &mut TickFile, sample: &Sample) -> std::io::Result<()> {
    for (k, row) in sample.rows.iter().enumerate() {
        let TickFile { line, numbers, .. } = &mut *file;
        numbers.push(line, sample.time);
        line.push(b',');
        push_index(line, k);
        line.extend_from_slice(if row.is_virtual { b",1" } else { b",0" });
        let t = &row.truth;
        cells(
            line,
            numbers,
            &[
                t.x,
                t.y,
                t.depth,
                t.roll,
                t.pitch,
                t.yaw,
                t.course,
                t.speed,
                t.turn_rate,
            ],
        );
        match &row.measured {
            Some(m) => {
                line.extend_from_slice(if m.valid { b",1" } else { b",0" });
                cells(
                    line,
                    numbers,
                    &[m.x, m.y, m.depth, m.course, m.speed, m.turn_rate],
                );
            }
            None => line.extend_from_slice(b",,,,,,,"),
        }
        match &row.commands {
            Some(c) => cells(
                line,
                numbers,
                &[
                    c.turn_rate_cmd,
                    c.steer_cmd,
                    c.elevator_cmd,
                    c.thrust_cmd,
                    c.order_estimate,
                    c.k_effective,
                ],
            ),
            None => line.extend_from_slice(b",,,,,,"),
        }
        match &row.actuators {
            Some(a) => cells(line, numbers, &[a.thrust, a.rudder, a.elevator]),
            None => line.extend_from_slice(b",,,"),
        }
        line.push(b'\n');
        if line.len() > 1 << 15 {
            file.put_line()?;
        }
    }
    file.put_line()
}

fn relative(r: &Relative) -> [f64; 5] {
    [r.x, r.y, r.s, r.v, r.rel_course]
}

fn write_neighbours(file: &mut TickFile, sample: &Sample) -> std::io::Result<()> {
    for (k, row) in sample.rows.iter().enumerate() {
        for n in &row.neighbours {
            let TickFile { line, numbers, .. } = &mut *file;
            numbers.push(line, sample.time);
            line.push(b',');
            push_index(line, k);
            line.push(b',');
            push_index(line, n.vehicle);
            match &n.estimate {
                Some(e) => cells(line, numbers, &relative(e)),
                None => line.extend_from_slice(b",,,,,"),
            }
            cells(line, numbers, &relative(&n.truth));
            line.push(b'\n');
            if line.len() > 1 << 15 {
                file.put_line()?;
            }
        }
    }
    file.put_line()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn text(v: f64) -> String {
        let mut out = Vec::new();
        push_number(&mut out, v);
        String::from_utf8(out).unwrap()
    }

    /// The written text reads back (Rust's parser, an implementation independent of ryu) to
    /// the same bits: random bit patterns (every exponent, subnormals, both signs), integers,
    /// huge and tiny values, and the edges.
    #[test]
    fn numbers_read_back_to_the_same_f64() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut values: Vec<f64> = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-5,
            1e16,
            1e15,
            123456789012345680.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::EPSILON,
            2f64.powi(53),
            2f64.powi(53) + 2.0,
        ];
        for _ in 0..200_000 {
            values.push(f64::from_bits(rng.random::<u64>()));
        }
        for _ in 0..20_000 {
            // Subnormals: exponent bits zero.
            values.push(f64::from_bits(rng.random::<u64>() & 0x800f_ffff_ffff_ffff));
            values.push(rng.random_range(-1_000_000i64..1_000_000) as f64);
            values.push(rng.random_range(-1e300..1e300));
            values.push(rng.random_range(-1e-300..1e-300));
            values.push(rng.random_range(-10.0..10.0));
        }
        let mut subnormals = 0;
        for v in values.into_iter().filter(|v| v.is_finite()) {
            let t = text(v);
            let back: f64 = t.parse().unwrap_or_else(|e| panic!("{t:?}: {e}"));
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e} written as {t}");
            subnormals += usize::from(v != 0.0 && v.abs() < f64::MIN_POSITIVE);
        }
        assert!(subnormals > 10_000, "{subnormals}");
    }

    /// The text is ryu's (which the logs were written with before) to the byte: random bit
    /// patterns (every exponent, both signs, subnormals), the ranges a run logs, the edges.
    #[test]
    fn numbers_are_ryu_text() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut values: Vec<f64> = vec![
            0.0,
            -0.0,
            1.0,
            0.1,
            1e15,
            1e16,
            1e21,
            1e22,
            1e-5,
            1e-7,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for _ in 0..300_000 {
            values.push(f64::from_bits(rng.random::<u64>()));
            values.push(rng.random_range(-100.0..100.0));
            values.push(rng.random_range(-1e-3..1e-3));
            values.push(f64::from(rng.random_range(-1_000_000i32..1_000_000)) / 1000.0);
        }
        let mut ours = Vec::new();
        for v in values {
            ours.clear();
            push_number(&mut ours, v);
            let mut reference = ryu::Buffer::new();
            assert_eq!(
                std::str::from_utf8(&ours).unwrap(),
                reference.format(v),
                "{v:e}"
            );
        }
    }

    #[test]
    fn non_finite_numbers_keep_their_text() {
        // As Rust's `{:?}` wrote them before, and as Rust's and Python's parsers read them.
        assert_eq!(text(f64::NAN), "NaN");
        assert_eq!(text(f64::INFINITY), "inf");
        assert_eq!(text(f64::NEG_INFINITY), "-inf");
        assert!(text(f64::NAN).parse::<f64>().unwrap().is_nan());
        assert_eq!(
            text(f64::NEG_INFINITY).parse::<f64>(),
            Ok(f64::NEG_INFINITY)
        );
    }

    /// The cache writes the formatter's text: a stream of numbers with many repeats (each
    /// cached slot hit), values that share a slot (collisions overwrite it), both zeros and
    /// the non-finite ones, against [`push_number`] number by number.
    #[test]
    fn cached_numbers_are_the_formatter_text() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut pool: Vec<f64> = vec![0.0, -0.0, f64::NAN, f64::INFINITY, -f64::INFINITY, 0.1];
        for _ in 0..2000 {
            pool.push(rng.random_range(-100.0..100.0));
            pool.push(f64::from_bits(rng.random::<u64>()));
        }
        let mut numbers = Numbers::new();
        let (mut cached, mut direct) = (Vec::new(), Vec::new());
        let mut hits = 0;
        for _ in 0..100_000 {
            let v = pool[rng.random_range(0..pool.len())];
            let slot = numbers.slots[Numbers::index(v.to_bits())];
            hits += usize::from(slot.len > 0 && slot.bits == v.to_bits());
            cached.clear();
            direct.clear();
            numbers.push(&mut cached, v);
            push_number(&mut direct, v);
            assert_eq!(cached, direct, "{v:e}");
        }
        // 4006 values in 256 slots: both hits and overwritten slots happened often.
        assert!((1_000..90_000).contains(&hits), "{hits}");
    }

    #[test]
    fn indices_are_decimal() {
        for n in [0usize, 7, 10, 99, 100, 12345, usize::MAX] {
            let mut out = Vec::new();
            push_index(&mut out, n);
            assert_eq!(String::from_utf8(out).unwrap(), n.to_string());
        }
    }
}
