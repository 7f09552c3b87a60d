//! The sweep's CSV: one row per run.
//!
//! Columns: `run` (the run index), `seed`, one column per setting (the value as given), then
//! every metric of `summary.json` in its order (empty where one does not apply), then the
//! sweep's own figures over the second half of the run ([`super::fly::LastHalf`]):
//! `order_min_last_half` and `order_max_last_half` (the range of |p_theta|),
//! `velocity_error_mean_last_half` and `position_error_mean_last_half` (estimate errors
//! averaged over the observing pairs and the samples), then `error` (empty when the run
//! finished). No wall-clock time: the same sweep gives the same bytes.

use std::io::Write;

use csv::StringRecord;

use super::fly::Flight;
use super::plan::{Plan, RunSpec};
use crate::metrics::MetricsSummary;

/// A finished run as the report reads it: settings by name and the flight.
#[derive(Clone, Debug)]
pub struct Row {
    /// The run.
    pub run: RunSpec,
    /// `(name, value text)` per setting.
    pub settings: Vec<(String, String)>,
    /// How it flew.
    pub flight: Flight,
}

impl Row {
    /// The row of `run` of `plan`.
    pub fn new(plan: &Plan, run: RunSpec, flight: Flight) -> Self {
        let settings = plan
            .setting_names()
            .into_iter()
            .zip(plan.values(&run))
            .map(|(n, v)| (n.to_owned(), v.text.clone()))
            .collect();
        Self {
            run,
            settings,
            flight,
        }
    }

    /// The value text of setting `name`.
    pub fn setting(&self, name: &str) -> Option<&str> {
        self.settings
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// The names and values of the metrics, in `summary.json`'s order (serde's field order).
#[expect(
    clippy::expect_used,
    reason = "serializing plain numbers into memory cannot fail"
)]
fn metric_record(m: &MetricsSummary) -> (StringRecord, StringRecord) {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.serialize(m).expect("metrics serialize to CSV");
    let bytes = w.into_inner().expect("writing to memory does not fail");
    let mut r = csv::Reader::from_reader(bytes.as_slice());
    let header = r.headers().expect("a header was written").clone();
    let values = r
        .records()
        .next()
        .expect("a row was written")
        .expect("the row reads back");
    (header, values)
}

/// Writes the rows of a sweep as CSV, one flushed line per row.
pub struct TableWriter<W: Write> {
    csv: csv::Writer<W>,
}

impl<W: Write> TableWriter<W> {
    /// A writer on `out`; writes the header when `header` is true.
    pub fn new(out: W, plan: &Plan, header: bool) -> std::io::Result<Self> {
        let mut csv = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(out);
        if header {
            let mut names: Vec<String> = vec!["run".into(), "seed".into()];
            names.extend(plan.setting_names().iter().map(|s| (*s).to_owned()));
            names.extend(
                metric_record(&MetricsSummary::default())
                    .0
                    .iter()
                    .map(str::to_owned),
            );
            names.extend(
                [
                    "order_min_last_half",
                    "order_max_last_half",
                    "velocity_error_mean_last_half",
                    "position_error_mean_last_half",
                    "error",
                ]
                .map(String::from),
            );
            csv.write_record(&names)?;
            csv.flush()?;
        }
        Ok(Self { csv })
    }

    /// Write one row (the header first, if it is due).
    pub fn write(&mut self, row: &Row) -> std::io::Result<()> {
        let mut fields: Vec<String> = vec![row.run.index.to_string(), row.run.seed.to_string()];
        fields.extend(row.settings.iter().map(|(_, v)| v.clone()));
        fields.extend(
            metric_record(&row.flight.metrics)
                .1
                .iter()
                .map(str::to_owned),
        );
        let late = &row.flight.last_half;
        for value in [
            late.order_min,
            late.order_max,
            late.velocity_error_mean,
            late.position_error_mean,
        ] {
            fields.push(value.map_or(String::new(), |v| v.to_string()));
        }
        fields.push(row.flight.error.clone().unwrap_or_default());
        self.csv.write_record(&fields)?;
        self.csv.flush()
    }

    /// Flush and hand back the writer.
    pub fn into_inner(self) -> std::io::Result<W> {
        self.csv
            .into_inner()
            .map_err(|e| std::io::Error::other(e.to_string()))
    }
}
