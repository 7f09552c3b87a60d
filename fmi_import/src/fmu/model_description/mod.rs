//! `modelDescription.xml` of FMI 2.0 and FMI 3.0 as typed structs, parsed with roxmltree
//! ([`parse`] reads `fmiVersion` and hands the document to the schema module of that
//! version: `parse.rs` for 2.0, `fmi3.rs` for 3.0).
//!
//! Defaults are resolved as fmpy resolves them: a missing `causality` is `local`, a missing
//! `variability` is `continuous` (FMI 3.0: `fixed` for parameters, `continuous` for floats,
//! `discrete` for the rest), a missing `initial` comes from the table of the standard, and a
//! combination of causality and variability without an entry there is an error.
//!
//! One struct serves both versions. An FMI 3.0 `Float64` is a [`VariableType::Real`], an
//! `Int32` an [`VariableType::Integer`] (the same C types as FMI 2.0's); the other FMI 3.0
//! scalar types have variants of their own (an FMI 3.0 `Enumeration` is
//! [`VariableType::Enumeration64`]: fmpy gets and sets it with `fmi3GetInt64`/`fmi3SetInt64`).
//! Arrays are read and listed (`type_name` keeps the element's name) but are
//! [`VariableType::Unsupported`]: simulating with one as an input, output or start value is an
//! error naming it.

mod aliases;
mod error;
mod fmi3;
mod parse;

pub use error::{ModelDescriptionError, UnsupportedType, ValueError};

use std::collections::HashMap;
use std::fmt;

/// Parse the text of a `modelDescription.xml` of FMI 2.0 or 3.0 for simulation: a
/// Model-Exchange-only FMU is an error. The error says where and what (the caller adds the
/// file name).
pub fn parse(xml: &str) -> Result<ModelDescription, ModelDescriptionError> {
    let md = parse_any(xml)?;
    if !md.has_co_simulation {
        return Err(ModelDescriptionError::ModelExchangeOnly);
    }
    Ok(md)
}

/// [`parse`], accepting a Model-Exchange-only FMU too (`has_co_simulation` false, the
/// co-simulation capabilities all off): what `harness info` describes.
pub fn parse_any(xml: &str) -> Result<ModelDescription, ModelDescriptionError> {
    let doc =
        roxmltree::Document::parse(xml).map_err(|e| ModelDescriptionError::Xml(e.to_string()))?;
    let root = doc.root_element();
    match root.attribute("fmiVersion") {
        Some(v) if v.starts_with("3.") => fmi3::parse(&doc),
        _ => parse::parse(&doc),
    }
}

/// The major version of the standard a model description follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FmiVersion {
    #[default]
    /// FMI 2.0 (`fmi2*` functions, `binaries/linux64`).
    Fmi2,
    /// FMI 3.0 (`fmi3*` functions, `binaries/x86_64-linux`).
    Fmi3,
}

/// The text of a `modelDescription.xml` file. FMI 2.0 requires UTF-8: anything else is an
/// error saying where the first bad byte is. A UTF-8 byte order mark is dropped.
pub fn decode(bytes: &[u8]) -> Result<String, ModelDescriptionError> {
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err(ModelDescriptionError::Utf16);
    }
    let bytes = bytes.strip_prefix(&[0xEF, 0xBB, 0xBF]).unwrap_or(bytes);
    match std::str::from_utf8(bytes) {
        Ok(text) => Ok(text.to_owned()),
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
            let line_start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            // Complete characters before the bad byte on its line, counting from 1.
            let column =
                std::str::from_utf8(&good[line_start..]).map_or(0, |t| t.chars().count()) + 1;
            let declared = declared_encoding(good).filter(|enc| !enc.eq_ignore_ascii_case("UTF-8"));
            Err(ModelDescriptionError::NotUtf8 {
                declared,
                byte: bytes[e.valid_up_to()],
                line,
                column,
            })
        }
    }
}

/// The `encoding` of an XML declaration at the start of `text`, if any.
fn declared_encoding(text: &[u8]) -> Option<String> {
    let text = std::str::from_utf8(text).ok()?;
    let declaration = text.strip_prefix("<?xml")?;
    let declaration = &declaration[..declaration.find("?>")?];
    let after = &declaration[declaration.find("encoding")? + "encoding".len()..];
    let after = after.trim_start().strip_prefix('=')?.trim_start();
    let quote = after.chars().next().filter(|c| *c == '"' || *c == '\'')?;
    let value = &after[1..];
    Some(value[..value.find(quote)?].to_owned())
}

/// The parts of the model description an FMI 2.0 co-simulation master needs.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelDescription {
    /// The `fmiVersion` attribute as written.
    pub fmi_version: String,
    /// Which standard: it decides the functions called and the binaries' directory.
    pub version: FmiVersion,
    /// `modelName`.
    pub model_name: String,
    /// FMI 2.0's `guid`, FMI 3.0's `instantiationToken`: passed to the instantiate call.
    pub guid: String,
    /// `description` of the model.
    pub description: Option<String>,
    /// `generationTool`: what wrote the FMU.
    pub generation_tool: Option<String>,
    /// `flat` or `structured`.
    pub variable_naming_convention: String,
    /// `numberOfEventIndicators` (FMI 2.0; 0 when absent).
    pub number_of_event_indicators: u32,
    /// The CoSimulation element (all defaults without one).
    pub co_simulation: CoSimulation,
    /// Whether there is a CoSimulation element (only [`parse_any`] gives false: a Model
    /// Exchange FMU, `co_simulation` then all defaults).
    pub has_co_simulation: bool,
    /// The model identifier of the ModelExchange element, when there is one.
    pub model_exchange: Option<String>,
    /// The DefaultExperiment element, when there is one.
    pub default_experiment: Option<DefaultExperiment>,
    /// The variables in document order (FMI 3.0: aliases after the others).
    pub variables: Vec<ScalarVariable>,
    /// ModelStructure/Outputs (FMI 3.0: the Output elements), as 0-based indices into
    /// `variables`.
    pub outputs: Vec<usize>,
    /// ModelStructure/Derivatives, 0-based.
    pub derivatives: Vec<usize>,
    /// ModelStructure/InitialUnknowns, 0-based.
    pub initial_unknowns: Vec<usize>,
    by_name: HashMap<String, usize>,
}

impl ModelDescription {
    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variable_index(name).map(|i| &self.variables[i])
    }

    /// The 0-based index of the variable called `name`.
    pub fn variable_index(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// The variables with `causality="output"`, in model order.
    pub fn output_variables(&self) -> impl Iterator<Item = &ScalarVariable> {
        self.variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
    }
}

/// The CoSimulation element: the model identifier and the capability flags.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct CoSimulation {
    /// `modelIdentifier`: the name of the binary without its suffix.
    pub model_identifier: String,
    /// `needsExecutionTool`.
    pub needs_execution_tool: bool,
    /// `canHandleVariableCommunicationStepSize`: steps of any length are allowed.
    pub can_handle_variable_communication_step_size: bool,
    /// `canInterpolateInputs`.
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder` (0 when absent).
    pub max_output_derivative_order: u32,
    /// `canRunAsynchronuously` (the standard's spelling).
    pub can_run_asynchronuously: bool,
    /// `canBeInstantiatedOnlyOncePerProcess`.
    pub can_be_instantiated_only_once_per_process: bool,
    /// `canNotUseMemoryManagementFunctions`.
    pub can_not_use_memory_management_functions: bool,
    /// `canGetAndSetFMUstate`.
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate`.
    pub can_serialize_fmu_state: bool,
    /// `providesDirectionalDerivative`.
    pub provides_directional_derivative: bool,
    /// FMI 3.0: `fixedInternalStepSize` (fmpy's default output interval when given).
    pub fixed_internal_step_size: Option<f64>,
    /// FMI 3.0: `hasEventMode`.
    pub has_event_mode: bool,
    /// FMI 3.0: `providesIntermediateUpdate`.
    pub provides_intermediate_update: bool,
    /// FMI 3.0: `mightReturnEarlyFromDoStep`.
    pub might_return_early_from_do_step: bool,
}

/// The DefaultExperiment element; each attribute is optional.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct DefaultExperiment {
    /// `startTime`, s.
    pub start_time: Option<f64>,
    /// `stopTime`, s.
    pub stop_time: Option<f64>,
    /// `tolerance`: the relative tolerance.
    pub tolerance: Option<f64>,
    /// `stepSize`, s.
    pub step_size: Option<f64>,
}

/// One ScalarVariable.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarVariable {
    /// `name`, unique in the model.
    pub name: String,
    /// `valueReference`: the handle the get and set calls take.
    pub value_reference: u32,
    /// `causality` (default `local`).
    pub causality: Causality,
    /// `variability` (defaulted as the module documentation says).
    pub variability: Variability,
    /// As declared, or the standard's default for the causality and variability; `None`
    /// only where the standard has none (the independent variable).
    pub initial: Option<Initial>,
    /// The type element, as this importer reads it.
    pub ty: VariableType,
    /// The type as the model description names it (`Real`, `Float64`, `UInt8`, ...).
    pub type_name: String,
    /// The `start` attribute, of the variable's type.
    pub start: Option<StartValue>,
    /// `description` of the variable.
    pub description: Option<String>,
    /// `declaredType`: a type of TypeDefinitions.
    pub declared_type: Option<String>,
    /// `unit`.
    pub unit: Option<String>,
    /// For a derivative `der(x)`: the 0-based index of the state `x` (the `derivative` attribute).
    pub derivative: Option<usize>,
    /// Line of the element in `modelDescription.xml`, for messages.
    pub line: u32,
}

impl ScalarVariable {
    /// Parse `text` as a value of this variable's type, as fmpy converts a start value given as
    /// text: Real by `float()`, Integer and Enumeration as integers, Boolean as `true`/`false`
    /// (any case) or `1`/`0`.
    pub fn parse_value(&self, text: &str) -> Result<Value, ValueError> {
        let t = text.trim();
        let bad = |expected: &'static str| ValueError::Parse {
            text: text.to_owned(),
            expected,
            variable: self.name.clone(),
            ty: self.ty,
        };
        if let Some(number) = parse_number(self.ty, t) {
            return number.map_err(bad);
        }
        Ok(match self.ty {
            VariableType::Boolean => Value::Boolean(match t.to_ascii_lowercase().as_str() {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => return Err(bad("true or false")),
            }),
            VariableType::String => Value::String(text.to_owned()),
            _ => return Err(self.unsupported().into()),
        })
    }

    /// The error for a variable of a type this importer does not read or write.
    pub fn unsupported(&self) -> UnsupportedType {
        UnsupportedType {
            name: self.name.clone(),
            line: self.line,
            type_name: self.type_name.clone(),
        }
    }
}

/// `text` (trimmed) as a value of the numeric type `ty`, or what it should have been; `None`
/// for the types that are not numbers. Reals as Python's `float()` reads them (Float32 then
/// rounded to nearest, as ctypes converts to C float), integers as Python's `int()` of the
/// text, in the C type's range (fmpy's ctypes would wrap a value out of range silently; here
/// it is an error).
pub(crate) fn parse_number(ty: VariableType, t: &str) -> Option<Result<Value, &'static str>> {
    let signed = |min: i64, max: i64, expected| {
        t.parse::<i64>()
            .ok()
            .filter(|i| (min..=max).contains(i))
            .map(Value::Int64)
            .ok_or(expected)
    };
    let unsigned = |max: u64, expected| {
        t.parse::<u64>()
            .ok()
            .filter(|&u| u <= max)
            .map(Value::UInt64)
            .ok_or(expected)
    };
    use VariableType as T;
    Some(match ty {
        T::Real => parse_real(t).map(Value::Real).ok_or("a number"),
        T::Float32 => parse_real(t)
            .map(|x| Value::Float32(x as f32))
            .ok_or("a number"),
        T::Integer | T::Enumeration => t
            .parse::<i32>()
            .map(Value::Integer)
            .map_err(|_| "a 32-bit integer"),
        T::Int8 => signed(i8::MIN.into(), i8::MAX.into(), "an 8-bit integer"),
        T::Int16 => signed(i16::MIN.into(), i16::MAX.into(), "a 16-bit integer"),
        T::Int64 | T::Enumeration64 => signed(i64::MIN, i64::MAX, "a 64-bit integer"),
        T::UInt8 => unsigned(u8::MAX.into(), "an unsigned 8-bit integer"),
        T::UInt16 => unsigned(u16::MAX.into(), "an unsigned 16-bit integer"),
        T::UInt32 => unsigned(u32::MAX.into(), "an unsigned 32-bit integer"),
        T::UInt64 => unsigned(u64::MAX, "an unsigned 64-bit integer"),
        T::Boolean | T::String | T::Binary | T::Clock | T::Unsupported => return None,
    })
}

/// A number as Python's `float()` reads it (and `inf`, `nan` in any case).
pub(crate) fn parse_real(text: &str) -> Option<f64> {
    let t = text.trim();
    match t.to_ascii_lowercase().as_str() {
        "inf" | "+inf" | "infinity" | "+infinity" => Some(f64::INFINITY),
        "-inf" | "-infinity" => Some(f64::NEG_INFINITY),
        "nan" | "+nan" | "-nan" => Some(f64::NAN),
        _ => t.parse::<f64>().ok(),
    }
}

/// A value of one variable.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A Real (FMI 3.0 Float64).
    Real(f64),
    /// An FMI 3.0 Float32.
    Float32(f32),
    /// Integer and Enumeration (FMI 3.0: Int32).
    Integer(i32),
    /// An FMI 3.0 Int8, Int16, Int64 or Enumeration.
    Int64(i64),
    /// An FMI 3.0 UInt8, UInt16, UInt32 or UInt64.
    UInt64(u64),
    /// A Boolean.
    Boolean(bool),
    /// A String.
    String(String),
}

/// A start value of the model description.
pub type StartValue = Value;

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x}"),
            Value::Float32(x) => write!(f, "{x}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Int64(i) => write!(f, "{i}"),
            Value::UInt64(u) => write!(f, "{u}"),
            Value::Boolean(b) => write!(f, "{b}"),
            Value::String(s) => write!(f, "{s:?}"),
        }
    }
}

macro_rules! attribute_enum {
    ($(#[$doc:meta])* $name:ident { $($variant:ident = $text:literal),* $(,)? }) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum $name { $(#[doc = concat!("`", $text, "` in the model description.")] $variant),* }

        impl $name {
            /// The attribute's text in the model description.
            pub fn as_str(self) -> &'static str {
                match self { $($name::$variant => $text),* }
            }

            /// Parse the attribute's text.
            pub fn from_attribute(text: &str) -> Option<Self> {
                match text { $($text => Some($name::$variant),)* _ => None }
            }

            /// Every value, in the order of the standard.
            pub const ALL: &'static [&'static str] = &[$($text),*];
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}

attribute_enum!(
    /// `causality`.
    Causality {
        Parameter = "parameter",
        CalculatedParameter = "calculatedParameter",
        Input = "input",
        Output = "output",
        Local = "local",
        Independent = "independent",
        StructuralParameter = "structuralParameter",
    }
);

attribute_enum!(
    /// `variability`.
    Variability {
        Constant = "constant",
        Fixed = "fixed",
        Tunable = "tunable",
        Discrete = "discrete",
        Continuous = "continuous",
    }
);

attribute_enum!(
    /// `initial`.
    Initial {
        Exact = "exact",
        Approx = "approx",
        Calculated = "calculated",
    }
);

attribute_enum!(
    /// The type element of a ScalarVariable (FMI 2.0: the first five), or the value kind of
    /// an FMI 3.0 variable (Float64 is `Real`, Int32 `Integer`; `Unsupported` for arrays).
    VariableType {
        Real = "Real",
        Integer = "Integer",
        Boolean = "Boolean",
        String = "String",
        Enumeration = "Enumeration",
        Float32 = "Float32",
        Int8 = "Int8",
        UInt8 = "UInt8",
        Int16 = "Int16",
        UInt16 = "UInt16",
        UInt32 = "UInt32",
        Int64 = "Int64",
        UInt64 = "UInt64",
        Enumeration64 = "Enumeration (FMI 3.0, as Int64)",
        Binary = "Binary",
        Clock = "Clock",
        Unsupported = "(unsupported)",
    }
);

impl VariableType {
    /// An FMI 3.0 integer type other than Int32 (Int8 ... UInt64), or an FMI 3.0
    /// Enumeration: the types whose values are [`Value::Int64`] or [`Value::UInt64`].
    pub fn is_fmi3_integer(self) -> bool {
        use VariableType as T;
        matches!(
            self,
            T::Int8
                | T::UInt8
                | T::Int16
                | T::UInt16
                | T::UInt32
                | T::Int64
                | T::UInt64
                | T::Enumeration64
        )
    }
}

/// A combination of causality and variability that FMI 2.0 forbids.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IllegalCombination;

/// The default `initial` for a causality and variability (FMI 2.0, section 2.2.7, as fmpy
/// tabulates it): `Ok(None)` where the standard defines no `initial` (the independent
/// variable).
pub fn default_initial(
    variability: Variability,
    causality: Causality,
) -> Result<Option<Initial>, IllegalCombination> {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    Ok(Some(match (variability, causality) {
        (V::Constant, C::Output | C::Local) => I::Exact,
        (V::Fixed | V::Tunable, C::Parameter) => I::Exact,
        (V::Fixed | V::Tunable, C::CalculatedParameter | C::Local) => I::Calculated,
        (V::Discrete | V::Continuous, C::Input) => I::Exact,
        (V::Discrete | V::Continuous, C::Output | C::Local) => I::Calculated,
        (V::Continuous, C::Independent) => return Ok(None),
        _ => return Err(IllegalCombination),
    }))
}
