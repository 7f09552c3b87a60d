//! Why a sweep cannot be planned or its parts merged: one enum for the module. A leaf says
//! what is wrong; the context variants ([`SweepError::InFile`], [`SweepError::Key`],
//! [`SweepError::Set`], [`SweepError::Axis`]) say where, so the message reads
//! `FILE: key `seeds`: --seeds 4..4: the range is empty ...`. The message of each variant
//! holds those of the errors inside it, and none is reported as a `source`, so a chain printed
//! by anyhow or clap says everything once.

use std::path::PathBuf;

use super::settings::BOX_SIZE;
use crate::scenario::params::PARAMETERS;
use crate::scenario::ScenarioError;

/// An error of a sweep's definition, settings, seeds, shard or base scenario.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// In this file (a sweep definition or a scenario).
    #[error("{}: {error}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// What is wrong in it.
        error: Box<SweepError>,
    },
    /// At this key of a sweep definition.
    #[error("key `{key}`: {error}")]
    Key {
        /// The dotted key.
        key: String,
        /// What is wrong with its value.
        error: Box<SweepError>,
    },
    /// In this `--set NAME=VALUES` (or one value of it, `NAME=VALUE`).
    #[error("--set {arg}: {error}")]
    Set {
        /// The setting as given.
        arg: String,
        /// What is wrong with it.
        error: Box<SweepError>,
    },
    /// In this axis of a sweep definition.
    #[error("axis[{index}]: {error}")]
    Axis {
        /// The axis, from 0.
        index: usize,
        /// What is wrong with it.
        error: Box<SweepError>,
    },
    /// A `--set` without `=`.
    #[error("expected NAME=V1,V2,...")]
    SetSyntax,
    /// A `--set` with an empty value.
    #[error("an empty value")]
    EmptyValue,
    /// An axis without values.
    #[error("`{}` has no values", .0.join("`, `"))]
    NoValues(Vec<String>),
    /// Names set together with different numbers of values.
    #[error("`{name}` has {count} values but `{first}` has {steps}: values set together need as many each")]
    UnevenAxis {
        /// The name with the odd count.
        name: String,
        /// Its number of values.
        count: usize,
        /// The axis's first name.
        first: String,
        /// Its number of values.
        steps: usize,
    },
    /// A seed that is not an integer from 0 to 2^63 - 1.
    #[error("--seeds {text}: `{seed}` is not a seed (an integer from 0 to 2^63 - 1)")]
    NotASeed {
        /// The seeds as given.
        text: String,
        /// The part that is not a seed.
        seed: String,
    },
    /// A seed range without seeds.
    #[error("--seeds {0}: the range is empty (A..B runs A to B - 1; A..=B includes B)")]
    EmptySeeds(String),
    /// A `--shard` that is not `I/M` with 1 <= I <= M.
    #[error("--shard {0}: expected I/M with 1 <= I <= M, e.g. 2/8")]
    Shard(String),
    /// `--jobs 0`.
    #[error("give at least one worker")]
    NoWorkers,
    /// `--jobs` that is not a whole number.
    #[error("expected a number of worker threads (1, 2, ...)")]
    NotAJobCount,
    /// A name given to two axes.
    #[error("`{0}` is set twice: give each setting once")]
    SetTwice(String),
    /// `seed` (or a seed key) given as a setting.
    #[error("`{0}` is not a setting: give the seeds with --seeds A..B")]
    SeedSetting(String),
    /// A name that is no setting.
    #[error(
        "unknown setting `{0}`: expected a controller parameter ({names}), `{BOX_SIZE}`, `duration`, or a dotted scenario key such as mocap.position_noise_std",
        names = parameter_names()
    )]
    UnknownSetting(String),
    /// The box size given as something else than a number.
    #[error("`{BOX_SIZE}` must be a number of metres, got {0}")]
    BoxSizeType(&'static str),
    /// The box size not positive and finite.
    #[error("`{BOX_SIZE}` must be a positive length in m, got {0}")]
    BoxSizeValue(f64),
    /// The box size set on a scenario that lists its initial conditions.
    #[error("`{BOX_SIZE}` needs random initial conditions ([vehicles.random]); this scenario lists them")]
    BoxSizeNeedsRandom,
    /// A setting below a key that holds a value, not a table.
    #[error("`{key}` is not a table but a value of type {ty}")]
    NotATable {
        /// The dotted key.
        key: String,
        /// The TOML type it holds.
        ty: &'static str,
    },
    /// The base scenario is refused.
    #[error("{0}")]
    Scenario(ScenarioError),
    /// A scenario with a setting applied is refused: the key (its line numbers would be
    /// those of the rewritten text) and the message.
    #[error("{}{message}", key.as_ref().map(|k| format!("key `{k}`: ")).unwrap_or_default())]
    SetScenario {
        /// The key at fault, when known.
        key: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// A file that cannot be read.
    #[error("cannot read {}: {error}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// A sweep definition that cannot be read.
    #[error("cannot read the sweep definition: {0}")]
    ReadDefinition(std::io::Error),
    /// A base scenario that is not TOML (the parser's message, without its excerpt).
    #[error("{0}")]
    ScenarioToml(String),
    /// A sweep definition that is not TOML or has unknown keys.
    #[error("{0}")]
    DefinitionToml(toml::de::Error),
    /// A definition `name` that is not a usable file name.
    #[error("`{0}` is not a usable file name: use letters, digits, `_`, `-`")]
    BadName(String),
    /// An axis entry that is not a list.
    #[error("expected a list of values")]
    NotAList,
    /// `compare` names no axis.
    #[error("`{0}` is not the name of any axis")]
    NoSuchAxis(String),
    /// A scenario document that cannot be written back as TOML.
    #[error("cannot write the scenario: {0}")]
    WriteScenario(toml::ser::Error),
    /// The table cannot be written.
    #[error("cannot write the CSV: {0}")]
    WriteCsv(std::io::Error),
    /// The default controller FMU cannot be packed before the runs.
    #[error("{0}")]
    PrepareFmu(Box<crate::run::RunError>),
}

impl SweepError {
    /// This error, in `path`.
    pub(crate) fn in_file(self, path: impl Into<PathBuf>) -> SweepError {
        SweepError::InFile {
            path: path.into(),
            error: Box::new(self),
        }
    }

    /// This error, at `key` of a definition.
    pub(crate) fn at_key(self, key: impl Into<String>) -> SweepError {
        SweepError::Key {
            key: key.into(),
            error: Box::new(self),
        }
    }

    /// This error, in `--set arg`.
    pub(crate) fn in_set(self, arg: impl Into<String>) -> SweepError {
        SweepError::Set {
            arg: arg.into(),
            error: Box::new(self),
        }
    }
}

/// The controller parameters [`SweepError::UnknownSetting`] lists.
fn parameter_names() -> String {
    let names: Vec<&str> = PARAMETERS.iter().map(|(n, _)| *n).collect();
    names.join(", ")
}
