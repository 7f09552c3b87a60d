//! What a run leaves in its output directory: `timeseries.csv`, `summary.json`, SVG plots and
//! `replay.html`.

pub mod palette;
pub mod plots;
pub mod replay;
pub mod summary;
pub mod timeseries;

pub use summary::{RunFailure, Summary};
pub use timeseries::TimeseriesWriter;
