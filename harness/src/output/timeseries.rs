//! `timeseries.csv`: one row per vehicle per log tick (long format), first columns `time` and
//! `vehicle`. Numbers are written in Rust's shortest round-trip form, so a reader gets back
//! the exact `f64`; a cell that does not apply (a particle's actuators, a virtual vehicle's
//! commands) is empty.
//!
//! Columns, in order:
//! - `time` (s), `vehicle` (0-based; controlled vehicles first, then the virtual ones),
//!   `virtual` (0 or 1);
//! - true state: `x`, `y`, `depth` (m), `roll`, `pitch`, `yaw`, `course` (rad), `speed` (m/s),
//!   `turn_rate` (rad/s);
//! - measurement given to the controller: `meas_valid`, `meas_x`, `meas_y`, `meas_depth`,
//!   `meas_course`, `meas_speed`, `meas_turn_rate`;
//! - commands in force: `turn_rate_cmd`, `steer_cmd`, `elevator_cmd`, `thrust_cmd`, and the
//!   controller's `order_estimate` and `K_effective` at this sample;
//! - actuator positions: `act_thrust`, `act_rudder`, `act_elevator`;
//! - for every neighbour slot j = 1..M (the other vehicles in index order, virtual ones
//!   last): `nbr{j}_vehicle`, the estimates `nbr{j}_est_x`, `_est_y`, `_est_s`, `_est_v`,
//!   `_est_rel_course` and the truth in B_k `nbr{j}_x`, `_y`, `_s`, `_v`, `_rel_course`.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::run::record::{Relative, Sample};

/// Streams samples to `timeseries.csv`.
pub struct TimeseriesWriter {
    path: PathBuf,
    out: BufWriter<File>,
    neighbour_slots: usize,
}

fn cell(out: &mut String, value: Option<f64>) {
    out.push(',');
    if let Some(v) = value {
        // Formatted in place: a `format!` per cell allocated a String per number.
        let _ = write!(out, "{v:?}");
    }
}

impl TimeseriesWriter {
    /// Create `path` and write the header for rows with `neighbour_slots` neighbour slots.
    pub fn create(path: &Path, neighbour_slots: usize) -> std::io::Result<Self> {
        let mut out = BufWriter::new(File::create(path)?);
        let mut header = String::from(
            "time,vehicle,virtual,x,y,depth,roll,pitch,yaw,course,speed,turn_rate,\
             meas_valid,meas_x,meas_y,meas_depth,meas_course,meas_speed,meas_turn_rate,\
             turn_rate_cmd,steer_cmd,elevator_cmd,thrust_cmd,order_estimate,K_effective,\
             act_thrust,act_rudder,act_elevator",
        );
        for j in 1..=neighbour_slots {
            header.push_str(&format!(",nbr{j}_vehicle"));
            for part in [
                "est_x",
                "est_y",
                "est_s",
                "est_v",
                "est_rel_course",
                "x",
                "y",
                "s",
                "v",
                "rel_course",
            ] {
                header.push_str(&format!(",nbr{j}_{part}"));
            }
        }
        header.push('\n');
        out.write_all(header.as_bytes())?;
        Ok(Self {
            path: path.to_path_buf(),
            out,
            neighbour_slots,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Append one sample's rows and hand them to the operating system, so that a process
    /// that dies later (an FMU crash ends it through the crash handler's `_exit`) keeps every
    /// sample logged so far. One `write(2)` per log tick.
    pub fn write(&mut self, sample: &Sample) -> std::io::Result<()> {
        let mut line = String::with_capacity(256 + 128 * self.neighbour_slots);
        for (k, row) in sample.rows.iter().enumerate() {
            line.clear();
            let _ = write!(line, "{:?},{k},{}", sample.time, u8::from(row.is_virtual));
            let t = &row.truth;
            for v in [
                t.x,
                t.y,
                t.depth,
                t.roll,
                t.pitch,
                t.yaw,
                t.course,
                t.speed,
                t.turn_rate,
            ] {
                cell(&mut line, Some(v));
            }
            match &row.measured {
                Some(m) => {
                    line.push_str(if m.valid { ",1" } else { ",0" });
                    for v in [m.x, m.y, m.depth, m.course, m.speed, m.turn_rate] {
                        cell(&mut line, Some(v));
                    }
                }
                None => line.push_str(",,,,,,,"),
            }
            match &row.commands {
                Some(c) => {
                    for v in [
                        c.turn_rate_cmd,
                        c.steer_cmd,
                        c.elevator_cmd,
                        c.thrust_cmd,
                        c.order_estimate,
                        c.k_effective,
                    ] {
                        cell(&mut line, Some(v));
                    }
                }
                None => line.push_str(",,,,,,"),
            }
            match &row.actuators {
                Some(a) => {
                    for v in [a.thrust, a.rudder, a.elevator] {
                        cell(&mut line, Some(v));
                    }
                }
                None => line.push_str(",,,"),
            }
            for j in 0..self.neighbour_slots {
                match row.neighbours.get(j) {
                    Some(n) => {
                        let _ = write!(line, ",{}", n.vehicle);
                        let rel = |r: Option<&Relative>| -> [Option<f64>; 5] {
                            match r {
                                Some(r) => [
                                    Some(r.x),
                                    Some(r.y),
                                    Some(r.s),
                                    Some(r.v),
                                    Some(r.rel_course),
                                ],
                                None => [None; 5],
                            }
                        };
                        for v in rel(n.estimate.as_ref())
                            .into_iter()
                            .chain(rel(Some(&n.truth)))
                        {
                            cell(&mut line, v);
                        }
                    }
                    None => line.push_str(",,,,,,,,,,,"),
                }
            }
            line.push('\n');
            self.out.write_all(line.as_bytes())?;
        }
        self.out.flush()
    }

    /// Flush everything written so far to the file.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}
