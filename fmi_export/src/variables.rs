//! The variable table: the one source of truth for names, value references, types,
//! causality, variability, start values, units and descriptions (the Reference FMUs'
//! `config.h`). `modelDescription.xml` is generated from it, the instance resolves value
//! references through it, and the GUID is (by default) a hash of it.
//!
//! A model builds its table with [`TableBuilder`]: value references are handed out in
//! order from the first one, so they are dense and unique by construction.
use crate::model::{Value, VarType};
use sha2::{Digest, Sha256};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
/// A variable's causality (FMI 2.0, 2.2.7).
pub enum Causality {
    /// A parameter: set before or during initialization, tunable ones between steps too.
    Parameter,
    /// An input, set by the master.
    Input,
    /// An output, computed by the model.
    Output,
}

impl Causality {
    /// The attribute's value in the model description.
    pub fn name(self) -> &'static str {
        match self {
            Self::Parameter => "parameter",
            Self::Input => "input",
            Self::Output => "output",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
/// A variable's variability (FMI 2.0, 2.2.7).
pub enum Variability {
    /// Fixed after initialization.
    Fixed,
    /// Changed between steps only when the master sets it.
    Tunable,
    /// Changes only at discrete times.
    Discrete,
    /// May change at any time.
    Continuous,
}

impl Variability {
    /// The attribute's value in the model description.
    pub fn name(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Tunable => "tunable",
            Self::Discrete => "discrete",
            Self::Continuous => "continuous",
        }
    }
}

/// One row of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable<S> {
    /// The variable's name, as the model description writes it.
    pub name: String,
    /// Its value reference.
    pub value_reference: u32,
    /// Where its value lives in the model.
    pub slot: S,
    ty: VarType,
    causality: Causality,
    variability: Variability,
    /// Parameters and inputs carry a start value; outputs (initial="calculated") none.
    /// Always `None` for a String variable, whose start is [`Variable::string_start`].
    pub start: Option<Value>,
    string_start: Option<String>,
    unit: Option<&'static str>,
    /// Its description attribute.
    pub description: String,
}

impl<S> Variable<S> {
    /// Its type.
    pub fn ty(&self) -> VarType {
        self.ty
    }
    /// Its causality.
    pub fn causality(&self) -> Causality {
        self.causality
    }
    /// Its variability.
    pub fn variability(&self) -> Variability {
        self.variability
    }
    /// `initial`: parameters exact, outputs calculated, inputs none (fmpy requires that).
    pub fn initial(&self) -> Option<&'static str> {
        match self.causality {
            Causality::Parameter => Some("exact"),
            Causality::Input => None,
            Causality::Output => Some("calculated"),
        }
    }
    /// Its unit, if any (Reals only).
    pub fn unit(&self) -> Option<&'static str> {
        self.unit
    }
    /// The start text of a String parameter or input.
    pub fn string_start(&self) -> Option<&str> {
        self.string_start.as_deref()
    }
    /// The start attribute as written in the XML (unescaped), of any type.
    pub fn start_literal(&self) -> Option<String> {
        match self.ty {
            VarType::String => self.string_start.clone(),
            _ => self.start.map(Value::xml_literal),
        }
    }
}

/// Where the GUID comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Guid {
    /// SHA-256 over one line per variable with everything the model description says about
    /// it, so that any change of the table changes the GUID.
    Hash,
    /// A fixed GUID (a model whose table never changes).
    Fixed(String),
}

/// Builds a [`VariableTable`] row by row.
#[must_use = "a builder does nothing until `build` is called"]
pub struct TableBuilder<S> {
    identifier: &'static str,
    next_vr: u32,
    variables: Vec<Variable<S>>,
}

impl<S: Copy> TableBuilder<S> {
    /// A table for the model `identifier` whose first value reference is `first_vr`.
    pub fn new(identifier: &'static str, first_vr: u32) -> Self {
        Self {
            identifier,
            next_vr: first_vr,
            variables: Vec::new(),
        }
    }

    /// Add a variable; the start value must be of type `ty` (parameters and inputs have one,
    /// outputs none).
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &mut self,
        name: impl Into<String>,
        slot: S,
        ty: VarType,
        causality: Causality,
        variability: Variability,
        start: Option<Value>,
        unit: Option<&'static str>,
        description: impl Into<String>,
    ) -> &mut Self {
        let vr = self.next_vr;
        self.next_vr += 1;
        self.variables.push(Variable {
            name: name.into(),
            value_reference: vr,
            slot,
            ty,
            causality,
            variability,
            start,
            string_start: None,
            unit,
            description: description.into(),
        });
        self
    }

    /// Add a String variable (parameters and inputs have a start text, outputs none).
    pub fn add_string(
        &mut self,
        name: impl Into<String>,
        slot: S,
        causality: Causality,
        variability: Variability,
        start: Option<&str>,
        description: impl Into<String>,
    ) -> &mut Self {
        self.add(
            name,
            slot,
            VarType::String,
            causality,
            variability,
            None,
            None,
            description,
        );
        if let Some(v) = self.variables.last_mut() {
            v.string_start = start.map(str::to_string);
        }
        self
    }

    /// Check the rows (unique names, start values present where required and of the right
    /// type, no continuous Integer or Boolean) and compute the GUID.
    pub fn build(self, guid: Guid) -> crate::Result<VariableTable<S>> {
        use crate::Error;
        let mut names = std::collections::HashSet::new();
        for v in &self.variables {
            if !names.insert(v.name.as_str()) {
                return Err(Error::DuplicateName(v.name.clone()));
            }
            let has_start = v.start.is_some() || v.string_start.is_some();
            if v.ty == VarType::String && v.start.is_some() {
                return Err(Error::StringStart(v.name.clone()));
            }
            match (v.causality, has_start) {
                (Causality::Output, true) => return Err(Error::OutputStart(v.name.clone())),
                (Causality::Parameter | Causality::Input, false) => {
                    return Err(Error::MissingStart(v.name.clone()))
                }
                _ => {}
            }
            if let Some(s) = v.start.filter(|s| s.ty() != v.ty) {
                return Err(Error::StartType {
                    name: v.name.clone(),
                    start: s,
                });
            }
            if v.ty != VarType::Float64 && v.unit.is_some() {
                return Err(Error::UnitOfNonReal {
                    name: v.name.clone(),
                    ty: v.ty.fmi2_name(),
                });
            }
            if v.ty != VarType::Float64 && v.variability == Variability::Continuous {
                return Err(Error::ContinuousNonReal {
                    name: v.name.clone(),
                    ty: v.ty.fmi2_name(),
                });
            }
        }
        let first_vr = self.variables.first().map_or(0, |v| v.value_reference);
        let guid = match guid {
            Guid::Hash => guid_of(self.identifier, &self.variables),
            Guid::Fixed(g) => g,
        };
        Ok(VariableTable {
            identifier: self.identifier,
            first_vr,
            variables: self.variables,
            guid,
        })
    }
}

/// The variables of one FMU.
#[derive(Clone, Debug)]
pub struct VariableTable<S> {
    identifier: &'static str,
    first_vr: u32,
    variables: Vec<Variable<S>>,
    guid: String,
}

impl<S> VariableTable<S> {
    /// The model identifier the table was built for.
    pub fn identifier(&self) -> &'static str {
        self.identifier
    }

    /// Every variable, in value-reference order.
    pub fn variables(&self) -> &[Variable<S>] {
        &self.variables
    }

    /// The variable with value reference `vr`, if any.
    #[inline]
    pub fn get(&self, vr: u32) -> Option<&Variable<S>> {
        self.variables.get(vr.checked_sub(self.first_vr)? as usize)
    }

    /// The variable called `name`, if any.
    pub fn by_name(&self, name: &str) -> Option<&Variable<S>> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The lowest and highest value reference.
    pub fn vr_range(&self) -> (u32, u32) {
        (
            self.first_vr,
            self.first_vr + self.variables.len().saturating_sub(1) as u32,
        )
    }

    /// `{8-4-4-4-12}` hex digits.
    pub fn guid(&self) -> &str {
        &self.guid
    }
}

/// The GUID: SHA-256 over one line per variable with everything the model description says
/// about it, so that any change of the table (a name, a reference, a start value, a group
/// size) changes the GUID.
fn guid_of<S>(identifier: &str, variables: &[Variable<S>]) -> String {
    let mut hasher = Sha256::new();
    // The FMI 2.0 names of the types: GUIDs made before the FMI 3.0 layer stay as they were.
    hasher.update(format!("{identifier} fmi 2.0 variable table v1\n"));
    for v in variables {
        hasher.update(format!(
            "{}|{}|{}|{}|{}|{:?}|{:?}|{:?}|{}\n",
            v.value_reference,
            v.name,
            v.ty().fmi2_name(),
            v.causality().name(),
            v.variability().name(),
            v.initial(),
            v.start_literal(),
            v.unit(),
            v.description,
        ));
    }
    let digest = hasher.finalize();
    let hex: String = digest[..16].iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}
