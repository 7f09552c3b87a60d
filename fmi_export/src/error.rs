//! Why the frame refused something outside a call's own checks: a variable table, the bytes
//! of a saved state, a resource location, a log category, a C argument, the instantiation's
//! configuration, a model description or an archive. Each variant's text is the message the
//! log or the pack tool shows.
use crate::model::Value;
use std::path::PathBuf;
use std::str::Utf8Error;

/// What the export frame refused, and why.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    // ---- The variable table ----
    /// Two variables of a table have the same name.
    #[error("variable name {0} appears twice")]
    DuplicateName(String),
    /// A String variable with a numeric start value.
    #[error("{0} is a String: its start is a text")]
    StringStart(String),
    /// An output with a start value.
    #[error("output {0} must not have a start value")]
    OutputStart(String),
    /// A parameter or input without a start value.
    #[error("{0} needs a start value")]
    MissingStart(String),
    /// A start value of another type than its variable.
    #[error("start value {start:?} of {name} is not of its type")]
    StartType {
        /// The variable.
        name: String,
        /// Its start value.
        start: Value,
    },
    /// A unit on a variable that is not a Real.
    #[error("{name} is {ty}: only Real variables carry a unit")]
    UnitOfNonReal {
        /// The variable.
        name: String,
        /// Its type's FMI 2.0 name.
        ty: &'static str,
    },
    /// A continuous Integer or Boolean.
    #[error("{name} is {ty} and cannot be continuous")]
    ContinuousNonReal {
        /// The variable.
        name: String,
        /// Its type's FMI 2.0 name.
        ty: &'static str,
    },
    /// A unit the model description cannot define.
    #[error("unit {unit} of {name} has no base-unit definition")]
    UnknownUnit {
        /// The unit.
        unit: &'static str,
        /// The first variable that carries it.
        name: String,
    },

    // ---- The bytes of a saved state ----
    /// The bytes end before the value being read.
    #[error("truncated at byte {at} (wanted {wanted} more)")]
    Truncated {
        /// Where the value starts.
        at: usize,
        /// Its length.
        wanted: usize,
    },
    /// A float that must be finite is not.
    #[error("{what} = {value} is not finite")]
    NotFinite {
        /// What the float is.
        what: String,
        /// The value read.
        value: f64,
    },
    /// A flag byte other than 0 or 1.
    #[error("{what} flag = {byte}, not 0 or 1")]
    BadFlag {
        /// What the flag is.
        what: String,
        /// The byte read.
        byte: u8,
    },
    /// A String read as a value.
    #[error("{0} is a String: read it with str")]
    StringAsValue(String),
    /// Text that is not UTF-8.
    #[error("{what}: not UTF-8 ({error})")]
    TextNotUtf8 {
        /// What the text is.
        what: String,
        /// Where the decoding failed.
        error: Utf8Error,
    },
    /// Text with a NUL byte, which no FMI string can hold.
    #[error("{0}: contains a NUL byte")]
    TextWithNul(String),
    /// Bytes left over after the last value.
    #[error("{0} trailing bytes")]
    TrailingBytes(usize),
    /// Fewer bytes than an FMU state's header and checksum.
    #[error("{0} bytes are too short for an FMU state")]
    StateTooShort(usize),
    /// The checksum does not match.
    #[error("checksum mismatch: not an FMU state of this FMU, or damaged")]
    Checksum,
    /// The state starts with another model's magic.
    #[error("not a serialized FMU state of {0} (bad magic)")]
    BadMagic(&'static str),
    /// A format version this binary does not read.
    #[error("format version {found}, this binary reads version {supported}")]
    FormatVersion {
        /// The state's version.
        found: u32,
        /// The one this binary reads.
        supported: u32,
    },
    /// A state of an FMU with another variable table.
    #[error("the state belongs to an FMU with GUID {state}, this instance has {instance}")]
    ForeignState {
        /// The state's GUID.
        state: String,
        /// The instance's GUID.
        instance: String,
    },
    /// A machine state code no state has.
    #[error("machine state code {0} is unknown")]
    MachineStateCode(u8),

    // ---- Resources and configuration ----
    /// A `file:` URI naming another host.
    #[error("resource location {0}: a host other than localhost is not supported")]
    ForeignHost(String),
    /// A resource location that is not a `file:` URI.
    #[error("resource location {0} is not a file: URI")]
    NotFileUri(String),
    /// A resource location whose path does not decode.
    #[error("resource location {uri}: {reason}")]
    ResourceLocation {
        /// The URI.
        uri: String,
        /// Why its path does not decode.
        reason: Box<Error>,
    },
    /// A `%` not followed by two hex digits.
    #[error("bad percent escape at byte {0}")]
    PercentEscape(usize),
    /// A percent-decoded path that is not UTF-8.
    #[error("the decoded path is not UTF-8")]
    DecodedNotUtf8,
    /// A line of a `key = value` file without `=`.
    #[error("{origin}:{line}: expected `key = value`, got `{text}`")]
    KeyValueLine {
        /// The file.
        origin: String,
        /// The 1-based line number.
        line: usize,
        /// The line without its comment.
        text: String,
    },
    /// The model's own refusal of its configuration, table or saved state.
    #[error("{0}")]
    Model(String),
    /// The importer's GUID (or instantiation token) is not this binary's.
    #[error(
        "{what} {given} does not match {ours} of this binary {describe}; the \
         modelDescription.xml and the binary or its resources do not belong together"
    )]
    GuidMismatch {
        /// `GUID` or `instantiationToken`.
        what: &'static str,
        /// The importer's.
        given: String,
        /// This binary's.
        ours: String,
        /// The model's configuration in words.
        describe: String,
    },

    // ---- Arguments of a call ----
    /// A log category the FMU does not have.
    #[error("unknown log category \"{name}\" (known: {known})")]
    UnknownCategory {
        /// The category asked for.
        name: String,
        /// The FMU's categories, comma-separated.
        known: String,
    },
    /// A NULL array with elements.
    #[error("{what} is NULL with {n} elements")]
    NullArray {
        /// The argument.
        what: String,
        /// Its element count.
        n: usize,
    },
    /// A NULL string or pointer argument.
    #[error("{0} is NULL")]
    Null(String),
    /// A string argument that is not UTF-8.
    #[error("{what} is not UTF-8 ({error})")]
    ArgumentNotUtf8 {
        /// The argument.
        what: String,
        /// Where the decoding failed.
        error: Utf8Error,
    },
    /// An fmuType other than co-simulation.
    #[error(
        "fmuType = {0} refused: this FMU implements co-simulation only (fmi2CoSimulation = 1)"
    )]
    FmuType(i32),
    /// An FMI 3.0 instantiation argument this FMU cannot honour.
    #[error("{0}")]
    Unsupported(&'static str),
    /// Intermediate variables asked of an FMU without intermediate update.
    #[error(
        "{0} required intermediate variables refused: this FMU provides no intermediate update"
    )]
    IntermediateVariables(usize),
    /// An unknown value reference.
    #[error("unknown value reference {vr} (this FMU has value references {lo} to {hi})")]
    UnknownReference {
        /// The value reference.
        vr: u32,
        /// The lowest one of the table.
        lo: u32,
        /// The highest one.
        hi: u32,
    },
    /// A value reference of another type than the call's.
    #[error(
        "{}value reference {vr} is {name}, {} {is} variable, not {} {not}; use \
         {prefix}Get{is}/{prefix}Set{is}",
        if *.none { format!("this FMU has no {not} variables; ") } else { String::new() },
        article(.is),
        article(.not)
    )]
    WrongType {
        /// The table has no variable of the call's type.
        none: bool,
        /// The value reference.
        vr: u32,
        /// Its variable.
        name: String,
        /// The variable's type.
        is: &'static str,
        /// The call's type.
        not: &'static str,
        /// `fmi2` or `fmi3`.
        prefix: &'static str,
    },
    /// An output set.
    #[error("{0} is an output and cannot be set")]
    OutputSet(String),
    /// A fixed parameter set after initialization.
    #[error(
        "{0} is a fixed parameter: set it before fmi2ExitInitializationMode (or after fmi2Reset)"
    )]
    FixedParameter(String),
    /// A value the model refused.
    #[error("{name} refused: {reason}")]
    Refused {
        /// The variable.
        name: String,
        /// The model's reason.
        reason: String,
    },

    // ---- Packing ----
    /// A file or directory that cannot be written or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// What failed.
        source: std::io::Error,
    },
    /// An entry of the archive that cannot be written.
    #[error("{}: {entry}: {source}", path.display())]
    ZipEntry {
        /// The archive.
        path: PathBuf,
        /// The entry.
        entry: String,
        /// What failed.
        source: zip::result::ZipError,
    },
    /// The archive cannot be finished.
    #[error("{}: {source}", path.display())]
    Zip {
        /// The archive.
        path: PathBuf,
        /// What failed.
        source: zip::result::ZipError,
    },
    /// An output path without a file name.
    #[error("{}: not a file name", .0.display())]
    NotAFileName(PathBuf),
    /// Cargo cannot be started.
    #[error("cannot run {program}: {source}")]
    CannotRun {
        /// The cargo command.
        program: String,
        /// What failed.
        source: std::io::Error,
    },
    /// The cdylib's build failed.
    #[error("cargo build of the {package} library failed ({status})")]
    BuildFailed {
        /// The package.
        package: String,
        /// Cargo's exit status.
        status: std::process::ExitStatus,
    },
    /// The build succeeded without making the library.
    #[error("{} was not built", .0.display())]
    NotBuilt(PathBuf),
    /// The licence documentation could not be added.
    #[error("{}: adding the licence documentation failed ({status})", fmu.display())]
    Documentation {
        /// The FMU.
        fmu: PathBuf,
        /// The documenting tool's exit status.
        status: std::process::ExitStatus,
    },
}

/// The indefinite article of a type's name (`a Real`, `an Int32`).
fn article(name: &str) -> &'static str {
    if name.starts_with(['A', 'E', 'I', 'O', 'U']) {
        "an"
    } else {
        "a"
    }
}

/// The message, for callers that keep messages as text (pack binaries, the importer's log).
impl From<Error> for String {
    fn from(e: Error) -> String {
        e.to_string()
    }
}

impl From<Error> for crate::model::Failure {
    /// A frame refusal: nothing changed.
    fn from(e: Error) -> Self {
        crate::model::Failure::Refused(e.to_string())
    }
}

/// A result of the frame.
pub type Result<T, E = Error> = std::result::Result<T, E>;
