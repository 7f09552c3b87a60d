//! Parsing an FMI 3.0 `modelDescription.xml` (the schema of `fmi3ModelDescription.xsd` as
//! far as a co-simulation master needs it), into the same [`ModelDescription`] as FMI 2.0.
//!
//! What differs from FMI 2.0, and how it is read (as fmpy 0.3.32 reads it):
//! - `instantiationToken` instead of `guid`; `fixedInternalStepSize`, `hasEventMode`, ... on
//!   `<CoSimulation>`; `canGetAndSetFMUState` with a capital S.
//! - Variables are elements named by their type (`<Float64 name=... valueReference=...>`), with
//!   `start` on the element itself, and `<Start value=...>` children for String and Binary.
//! - A missing `variability` is `fixed` for parameters, `continuous` for Float32/Float64 and
//!   `discrete` for every other type.
//! - Value references are unique (FMI 3.0 has no aliases by value reference); `<Alias>`
//!   children add variables of the same value reference after all the others, as fmpy does.
//! - `derivative`, `<Output>`, `<ContinuousStateDerivative>`, `<InitialUnknown>` and
//!   `dependencies` name value references, not indices.
//! - Arrays (`<Dimension>` children) are read but their variables are `Unsupported`.

use std::collections::HashMap;

use roxmltree::{Document, Node};

use super::parse::{parse_boolean, Parser};
use super::{
    parse_number, Causality, CoSimulation, FmiVersion, Initial, ModelDescription,
    ModelDescriptionError, ScalarVariable, Value, Variability, VariableType,
};

/// The element names of FMI 3.0 variables (and, with `Type` appended, of type definitions).
const TYPES: &[&str] = &[
    "Float32",
    "Float64",
    "Int8",
    "UInt8",
    "Int16",
    "UInt16",
    "Int32",
    "UInt32",
    "Int64",
    "UInt64",
    "Boolean",
    "String",
    "Binary",
    "Enumeration",
    "Clock",
];

/// What an FMI 3.0 type is to this importer.
fn value_kind(type_name: &str) -> VariableType {
    match type_name {
        "Float64" => VariableType::Real,
        "Int32" => VariableType::Integer,
        "Enumeration" => VariableType::Enumeration64,
        // The other names are those of their variants.
        other => VariableType::from_attribute(other).unwrap_or(VariableType::Unsupported),
    }
}

/// Parse an FMI 3.0 `modelDescription.xml`.
pub(super) fn parse(doc: &Document) -> Result<ModelDescription, ModelDescriptionError> {
    Parser::new(doc).model_description3()
}

/// fmpy's default `initial` for FMI 3.0 (its `initial_defaults` table): `Err` for a
/// combination the standard forbids, `Ok(None)` for the independent variable.
fn default_initial(variability: Variability, causality: Causality) -> Result<Option<Initial>, ()> {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    Ok(Some(match (variability, causality) {
        (V::Constant, C::Output | C::Local) => I::Exact,
        (V::Fixed | V::Tunable, C::StructuralParameter | C::Parameter) => I::Exact,
        (V::Fixed | V::Tunable, C::CalculatedParameter | C::Local) => I::Calculated,
        (V::Discrete | V::Continuous, C::Input) => I::Exact,
        (V::Discrete | V::Continuous, C::Output | C::Local) => I::Calculated,
        (V::Continuous, C::Independent) => return Ok(None),
        _ => return Err(()),
    }))
}

impl<'a, 'input> Parser<'a, 'input> {
    fn model_description3(&self) -> Result<ModelDescription, ModelDescriptionError> {
        let root = self.doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(self.err(root, "the root element must be <fmiModelDescription>"));
        }
        let fmi_version = self.required(root, "fmiVersion")?;
        if !fmi_version.starts_with("3.0") {
            return Err(self.err(
                root,
                format!("fmiVersion is {fmi_version:?}; only FMI 2.0 (\"2.0\") and FMI 3.0 (\"3.0\") are supported"),
            ));
        }
        let child = |name: &str| root.children().find(|n| n.has_tag_name(name));
        let model_exchange = child("ModelExchange")
            .map(|n| self.required(n, "modelIdentifier").map(str::to_owned))
            .transpose()?;
        let co_simulation = child("CoSimulation")
            .map(|n| self.co_simulation3(n))
            .transpose()?;
        let (co_simulation, has_co_simulation) =
            self.interfaces(root, co_simulation, model_exchange.is_some())?;
        let default_experiment = self.default_experiment(child("DefaultExperiment"))?;
        let declared_types = self.type_definitions3(child("TypeDefinitions"))?;

        let model_variables = child("ModelVariables")
            .ok_or_else(|| self.err(root, "there is no <ModelVariables> element"))?;
        let mut variables: Vec<ScalarVariable> = Vec::new();
        let mut aliases: Vec<ScalarVariable> = Vec::new();
        let mut by_vr: HashMap<u32, usize> = HashMap::new();
        let mut derivative_of: Vec<(Node, usize, u32)> = Vec::new();
        for node in model_variables.children().filter(|n| n.is_element()) {
            let (variable, derivative) = self.variable3(node, &declared_types)?;
            if let Some(&first) = by_vr.get(&variable.value_reference) {
                let other = &variables[first];
                return Err(self.err(
                    node,
                    format!(
                        "variable {:?}: valueReference {} is also that of {:?} on line {}; FMI 3.0 value references are unique",
                        variable.name, variable.value_reference, other.name, other.line
                    ),
                ));
            }
            by_vr.insert(variable.value_reference, variables.len());
            if let Some(vr) = derivative {
                derivative_of.push((node, variables.len(), vr));
            }
            for alias in node.children().filter(|n| n.has_tag_name("Alias")) {
                let mut a = variable.clone();
                a.name = self.required(alias, "name")?.to_owned();
                if let Some(d) = alias.attribute("description") {
                    a.description = Some(d.to_owned());
                }
                a.line = self.line(alias);
                aliases.push(a);
            }
            variables.push(variable);
        }
        variables.extend(aliases);
        let mut by_name = HashMap::new();
        for (i, v) in variables.iter().enumerate() {
            if let Some(first) = by_name.insert(v.name.clone(), i) {
                return Err(ModelDescriptionError::DuplicateName {
                    line: v.line,
                    variable: v.name.clone(),
                    first: variables[first].line,
                });
            }
        }
        let resolve = |node: Node, what: &str, vr: u32| -> Result<usize, ModelDescriptionError> {
            by_vr.get(&vr).copied().ok_or_else(|| {
                self.err(
                    node,
                    format!("{what} {vr} is not the valueReference of any variable"),
                )
            })
        };
        for (node, i, vr) in derivative_of {
            variables[i].derivative = Some(resolve(node, "derivative", vr)?);
        }

        let structure = child("ModelStructure")
            .ok_or_else(|| self.err(root, "there is no <ModelStructure> element"))?;
        let unknowns = |name: &str| -> Result<Vec<(Node, usize)>, ModelDescriptionError> {
            structure
                .children()
                .filter(|n| n.has_tag_name(name))
                .map(|n| {
                    let vr = self
                        .unsigned(n, "valueReference")?
                        .ok_or_else(|| self.missing(n, "valueReference"))?;
                    let index = resolve(n, "valueReference", vr)?;
                    if let Some(text) = n.attribute("dependencies") {
                        for token in text.split_whitespace() {
                            let vr = token.parse::<u32>().map_err(|_| {
                                self.err(
                                    n,
                                    format!("dependencies {text:?}: {token:?} is not an unsigned integer"),
                                )
                            })?;
                            resolve(n, &format!("dependencies {text:?}: the value reference"), vr)?;
                        }
                    }
                    Ok((n, index))
                })
                .collect()
        };
        let outputs = unknowns("Output")?;
        for (node, index) in &outputs {
            let v = &variables[*index];
            if v.causality != Causality::Output {
                return Err(self.err(
                    *node,
                    format!(
                        "valueReference {} (variable {:?} on line {}) is not an output (causality=\"{}\")",
                        v.value_reference, v.name, v.line, v.causality
                    ),
                ));
            }
        }
        let derivatives = unknowns("ContinuousStateDerivative")?;
        for (node, index) in &derivatives {
            let v = &variables[*index];
            if v.derivative.is_none() {
                return Err(self.err(
                    *node,
                    format!(
                        "valueReference {} (variable {:?} on line {}) has no derivative attribute",
                        v.value_reference, v.name, v.line
                    ),
                ));
            }
        }
        let initial_unknowns = unknowns("InitialUnknown")?;
        let event_indicators = unknowns("EventIndicator")?;
        let indices = |list: Vec<(Node, usize)>| list.into_iter().map(|(_, i)| i).collect();

        Ok(ModelDescription {
            fmi_version: fmi_version.to_owned(),
            version: FmiVersion::Fmi3,
            model_name: self.required(root, "modelName")?.to_owned(),
            guid: self.required(root, "instantiationToken")?.to_owned(),
            description: root.attribute("description").map(str::to_owned),
            generation_tool: root.attribute("generationTool").map(str::to_owned),
            variable_naming_convention: root
                .attribute("variableNamingConvention")
                .unwrap_or("flat")
                .to_owned(),
            number_of_event_indicators: event_indicators.len() as u32,
            co_simulation,
            has_co_simulation,
            model_exchange,
            default_experiment,
            variables,
            outputs: indices(outputs),
            derivatives: indices(derivatives),
            initial_unknowns: indices(initial_unknowns),
            by_name,
        })
    }

    fn co_simulation3(&self, node: Node) -> Result<CoSimulation, ModelDescriptionError> {
        let model_identifier = self.model_identifier(node)?;
        let fixed_internal_step_size = self.real(node, "fixedInternalStepSize")?;
        if let Some(h) = fixed_internal_step_size {
            if !(h > 0.0 && h.is_finite()) {
                return Err(self.err(
                    node,
                    format!("fixedInternalStepSize={h} must be positive and finite"),
                ));
            }
        }
        Ok(CoSimulation {
            model_identifier: model_identifier.to_owned(),
            needs_execution_tool: self.boolean(node, "needsExecutionTool")?,
            can_handle_variable_communication_step_size: self
                .boolean(node, "canHandleVariableCommunicationStepSize")?,
            can_interpolate_inputs: false,
            max_output_derivative_order: self
                .unsigned(node, "maxOutputDerivativeOrder")?
                .unwrap_or(0),
            can_run_asynchronuously: false,
            can_be_instantiated_only_once_per_process: self
                .boolean(node, "canBeInstantiatedOnlyOncePerProcess")?,
            can_not_use_memory_management_functions: false,
            can_get_and_set_fmu_state: self.boolean(node, "canGetAndSetFMUState")?,
            can_serialize_fmu_state: self.boolean(node, "canSerializeFMUState")?,
            provides_directional_derivative: self
                .boolean(node, "providesDirectionalDerivatives")?,
            fixed_internal_step_size,
            has_event_mode: self.boolean(node, "hasEventMode")?,
            provides_intermediate_update: self.boolean(node, "providesIntermediateUpdate")?,
            might_return_early_from_do_step: self.boolean(node, "mightReturnEarlyFromDoStep")?,
        })
    }

    /// Type definition names and the variable type they are for (`Float64Type` -> `Float64`).
    fn type_definitions3(
        &self,
        node: Option<Node>,
    ) -> Result<HashMap<String, String>, ModelDescriptionError> {
        let mut types = HashMap::new();
        let Some(node) = node else { return Ok(types) };
        for def in node.children().filter(|n| n.is_element()) {
            let tag = def.tag_name().name();
            let Some(ty) = tag.strip_suffix("Type").filter(|t| TYPES.contains(t)) else {
                return Err(self.err(
                    def,
                    format!("<{tag}> is not an FMI 3.0 type definition (Float64Type, Int32Type, BooleanType, ...)"),
                ));
            };
            let name = self.required(def, "name")?;
            types.insert(name.to_owned(), ty.to_owned());
        }
        Ok(types)
    }

    /// One variable element, and its `derivative` (a value reference) still unresolved.
    fn variable3(
        &self,
        node: Node,
        declared_types: &HashMap<String, String>,
    ) -> Result<(ScalarVariable, Option<u32>), ModelDescriptionError> {
        let tag = node.tag_name().name();
        if tag == "ScalarVariable" {
            return Err(self.err(
                node,
                "<ScalarVariable> is FMI 2.0; an FMI 3.0 description declares each variable by its type (<Float64 ...>, <Int32 ...>, ...)",
            ));
        }
        if !TYPES.contains(&tag) {
            return Err(self.err(
                node,
                format!("<{tag}> is not an FMI 3.0 variable type (one of {TYPES:?})"),
            ));
        }
        let name = self.required(node, "name")?.to_owned();
        let fail = |message: String| Err(self.variable_err(node, &name, message));
        let Some(value_reference) = self.unsigned(node, "valueReference")? else {
            return fail("the attribute valueReference is missing".into());
        };
        let causality = self
            .keyword(
                node,
                &name,
                "causality",
                Causality::from_attribute,
                Causality::ALL,
            )?
            .unwrap_or(Causality::Local);
        let is_parameter = matches!(
            causality,
            Causality::Parameter | Causality::CalculatedParameter | Causality::StructuralParameter
        );
        let variability = self
            .keyword(
                node,
                &name,
                "variability",
                Variability::from_attribute,
                Variability::ALL,
            )?
            .unwrap_or(if is_parameter {
                Variability::Fixed
            } else if tag.starts_with("Float") {
                Variability::Continuous
            } else {
                Variability::Discrete
            });
        if variability == Variability::Continuous && !tag.starts_with("Float") {
            return fail(format!(
                "variability=\"continuous\" is only for Float32 and Float64, not for {tag}"
            ));
        }
        let declared_initial = self.keyword(
            node,
            &name,
            "initial",
            Initial::from_attribute,
            Initial::ALL,
        )?;
        let initial = match default_initial(variability, causality) {
            Ok(default) => declared_initial.or(default),
            Err(()) => {
                return fail(format!(
                    "causality={:?} with variability={:?} is not allowed by FMI 3.0",
                    causality.as_str(),
                    variability.as_str()
                ))
            }
        };
        let declared_type = node.attribute("declaredType").map(str::to_owned);
        if let Some(declared) = &declared_type {
            match declared_types.get(declared) {
                None => {
                    return fail(format!(
                        "declaredType {declared:?} is not defined in TypeDefinitions"
                    ))
                }
                Some(t) if t != tag => {
                    return fail(format!(
                        "declaredType {declared:?} is a {t}Type, the variable a {tag}"
                    ))
                }
                Some(_) => {}
            }
        }
        if tag == "Enumeration" && declared_type.is_none() {
            return fail("an Enumeration needs a declaredType".into());
        }
        let is_array = node.children().any(|n| n.has_tag_name("Dimension"));
        let ty = if is_array {
            VariableType::Unsupported
        } else {
            value_kind(tag)
        };
        let start_text: Option<String> = if matches!(tag, "String" | "Binary") {
            let starts: Vec<Node> = node
                .children()
                .filter(|n| n.has_tag_name("Start"))
                .collect();
            match starts.first() {
                None => None,
                Some(s) => Some(self.required(*s, "value")?.to_owned()),
            }
        } else {
            node.attribute("start").map(str::to_owned)
        };
        let start = match (&start_text, ty) {
            (None, _) => None,
            (Some(text), VariableType::Boolean) => match parse_boolean(text) {
                Some(b) => Some(Value::Boolean(b)),
                None => {
                    return fail(format!(
                        "start {text:?} is not a boolean (true, false, 1, 0)"
                    ))
                }
            },
            (Some(text), ty) => match parse_number(ty, text.trim()) {
                Some(Ok(value)) => Some(value),
                Some(Err(expected)) => return fail(format!("start {text:?} is not {expected}")),
                None => Some(Value::String(text.clone())),
            },
        };
        let derivative = match node.attribute("derivative") {
            None => None,
            Some(_) if !tag.starts_with("Float") => {
                return fail("only a Float32 or Float64 can have a derivative attribute".into())
            }
            Some(_) => self.unsigned(node, "derivative")?,
        };
        let type_name = if is_array {
            format!("{tag} array")
        } else {
            tag.to_owned()
        };
        let variable = ScalarVariable {
            name: name.clone(),
            value_reference,
            causality,
            variability,
            initial,
            ty,
            type_name,
            start,
            description: node.attribute("description").map(str::to_owned),
            declared_type,
            unit: node.attribute("unit").map(str::to_owned),
            derivative: None,
            line: self.line(node),
        };
        Ok((variable, derivative))
    }
}
