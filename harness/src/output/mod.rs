//! What a run leaves in its output directory: `timeseries.csv`, `summary.json` and SVG plots.

pub mod decimate;
pub mod plots;
pub mod summary;
pub mod timeseries;

pub use summary::{RunFailure, Summary};
pub use timeseries::TimeseriesWriter;
