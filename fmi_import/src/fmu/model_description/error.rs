//! Why a `modelDescription.xml` was refused. Each error says where (the line and the element,
//! the attribute or the variable) and what; the caller adds the file name.

/// A `modelDescription.xml` that is not UTF-8, not well-formed, or breaks a rule of the
/// standard. The text names the line, the element and the attribute or variable at fault.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelDescriptionError {
    /// The file starts with a UTF-16 byte order mark.
    #[error("it is UTF-16 (it starts with a UTF-16 byte order mark); FMI 2.0 requires UTF-8")]
    Utf16,

    /// A byte that is not UTF-8.
    #[error(
        "it is not UTF-8{}: byte 0x{byte:02X} at line {line}, column {column} is not valid UTF-8; FMI 2.0 requires UTF-8",
        declared_suffix(declared)
    )]
    NotUtf8 {
        /// The encoding the XML declaration names, when it is not UTF-8.
        declared: Option<String>,
        /// The first byte that is not UTF-8.
        byte: u8,
        /// Its line, counting from 1.
        line: usize,
        /// Its column in characters, counting from 1.
        column: usize,
    },

    /// The file cannot be read from the unpacked directory (the I/O error's message).
    #[error("cannot read it: {0}")]
    Read(String),

    /// The entry cannot be read from the archive (the zip error's message).
    #[error("cannot read it from the archive: {0}")]
    ReadArchive(String),

    /// The entry is larger than a model description may be.
    #[error("it is {size} or more, larger than the {limit} a model description may have")]
    TooLarge {
        /// Its size, as text with a unit.
        size: String,
        /// The largest allowed, as text with a unit.
        limit: String,
    },

    /// The guid cannot be passed to C.
    #[error("the guid contains NUL")]
    NulInGuid,

    /// roxmltree cannot parse the text (its message).
    #[error("not well-formed XML: {0}")]
    Xml(String),

    /// A Model-Exchange-only FMU given to [`parse`](super::parse), which needs co-simulation.
    #[error("there is no <CoSimulation> element: this FMU is Model Exchange only, and the harness simulates co-simulation FMUs")]
    ModelExchangeOnly,

    /// A required attribute is missing.
    #[error("line {line}: <{element}>: the attribute {attribute} is missing")]
    MissingAttribute {
        /// The element's line.
        line: u32,
        /// The element's tag name.
        element: String,
        /// The attribute's name.
        attribute: String,
    },

    /// An attribute whose text is not of its type.
    #[error("line {line}: <{element}>: {attribute}={value:?} is not {expected}")]
    BadAttribute {
        /// The element's line.
        line: u32,
        /// The element's tag name.
        element: String,
        /// The attribute's name.
        attribute: String,
        /// The attribute's text.
        value: String,
        /// What it should be ("a number", "a boolean", "an unsigned integer").
        expected: &'static str,
    },

    /// A variable's element breaks a rule (its causality, type, start value, alias set, ...).
    #[error("line {line}: <{element}>: variable {variable:?}: {message}")]
    Variable {
        /// The element's line.
        line: u32,
        /// The element's tag name.
        element: String,
        /// The variable's name.
        variable: String,
        /// The rule it breaks.
        message: String,
    },

    /// Two variables of one name (FMI 3.0, found once all are read).
    #[error("line {line}: variable {variable:?}: the name is already used on line {first}")]
    DuplicateName {
        /// The second variable's line.
        line: u32,
        /// The name.
        variable: String,
        /// The first variable's line.
        first: u32,
    },

    /// Another element breaks a rule of the standard.
    #[error("line {line}: <{element}>: {message}")]
    Element {
        /// The element's line.
        line: u32,
        /// The element's tag name.
        element: String,
        /// The rule it breaks.
        message: String,
    },

    /// A bad index in an Unknown's `dependencies` list.
    #[error("{index} (in dependencies {list:?})")]
    InDependencies {
        /// What is wrong with the index.
        index: Box<ModelDescriptionError>,
        /// The `dependencies` attribute's text.
        list: String,
    },
}

fn declared_suffix(declared: &Option<String>) -> String {
    declared
        .as_ref()
        .map(|enc| format!(" (its XML declaration says encoding=\"{enc}\")"))
        .unwrap_or_default()
}

/// A variable of a type this importer does not read or write (an FMI 3.0 array, a Binary or
/// Clock start value, ...).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "variable {name:?} (line {line}) is a{} {type_name}; this importer reads and writes FMI 3.0 scalars of the types Float32, Float64, Int8 to UInt64, Boolean, String and Enumeration only (Binary and Clock variables are listed and left out of results, as fmpy does)",
    if type_name.starts_with(['A', 'E', 'I', 'O', 'U']) { "n" } else { "" }
)]
pub struct UnsupportedType {
    /// The variable's name.
    pub name: String,
    /// Its line in `modelDescription.xml`.
    pub line: u32,
    /// Its element's name (`UInt8`, `Float64 array`).
    pub type_name: String,
}

/// A value given as text that is not of its variable's type
/// ([`ScalarVariable::parse_value`](super::ScalarVariable::parse_value)).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ValueError {
    /// The text does not parse as the variable's type.
    #[error("{text:?} is not {expected} (variable {variable:?} is {ty})")]
    Parse {
        /// The text given.
        text: String,
        /// What it should be ("a number", "a 32-bit integer", "true or false").
        expected: &'static str,
        /// The variable's name.
        variable: String,
        /// The variable's type.
        ty: super::VariableType,
    },
    /// The variable has a type this importer does not write.
    #[error(transparent)]
    Unsupported(#[from] UnsupportedType),
}
