//! Parsing `modelDescription.xml` (FMI 2.0) with roxmltree. Errors name the line and the
//! element or attribute at fault.

use std::collections::HashMap;

use roxmltree::{Document, Node};

use super::{
    default_initial, parse_real, Causality, CoSimulation, DefaultExperiment, Initial,
    ModelDescription, ModelDescriptionError, ScalarVariable, Value, Variability, VariableType,
};

/// Parse an FMI 2.0 `modelDescription.xml`. The error says where and what (the caller
/// adds the file name).
pub(super) fn parse(doc: &Document) -> Result<ModelDescription, ModelDescriptionError> {
    Parser::new(doc).model_description()
}

/// The helpers both versions' parsers use: line numbers, errors naming the element, typed
/// attributes.
pub(super) struct Parser<'a, 'input> {
    pub(super) doc: &'a Document<'input>,
    /// The byte offset of every `\n` of the text, for [`Self::line`]: roxmltree's
    /// `text_pos_at` counts them from the start on every call, which made reading a
    /// description with thousands of variables quadratic.
    newlines: Vec<usize>,
}

impl<'a, 'input> Parser<'a, 'input> {
    pub(super) fn new(doc: &'a Document<'input>) -> Self {
        let newlines = doc
            .input_text()
            .bytes()
            .enumerate()
            .filter_map(|(i, b)| (b == b'\n').then_some(i))
            .collect();
        Parser { doc, newlines }
    }

    /// The line (from 1) where `node` starts, as roxmltree's `text_pos_at` counts it.
    pub(super) fn line(&self, node: Node) -> u32 {
        let start = node.range().start;
        let before = self.newlines.partition_point(|&offset| offset < start);
        u32::try_from(before + 1).unwrap_or(u32::MAX)
    }

    /// An error at `node` breaking the rule `message`.
    pub(super) fn err(&self, node: Node, message: impl std::fmt::Display) -> ModelDescriptionError {
        ModelDescriptionError::Element {
            line: self.line(node),
            element: node.tag_name().name().to_owned(),
            message: message.to_string(),
        }
    }

    /// An error at the element `node` of the variable `variable`.
    pub(super) fn variable_err(
        &self,
        node: Node,
        variable: &str,
        message: String,
    ) -> ModelDescriptionError {
        ModelDescriptionError::Variable {
            line: self.line(node),
            element: node.tag_name().name().to_owned(),
            variable: variable.to_owned(),
            message,
        }
    }

    /// The keyword attribute `attribute` of the variable `variable` (causality,
    /// variability, initial): `None` when absent, an error naming the variable when its text
    /// is not one of `all`.
    pub(super) fn keyword<T>(
        &self,
        node: Node,
        variable: &str,
        attribute: &str,
        parse: fn(&str) -> Option<T>,
        all: &[&str],
    ) -> Result<Option<T>, ModelDescriptionError> {
        let Some(text) = node.attribute(attribute) else {
            return Ok(None);
        };
        parse(text).map(Some).ok_or_else(|| {
            self.variable_err(
                node,
                variable,
                format!("{attribute} {text:?} is not one of {all:?}"),
            )
        })
    }

    /// The attribute `name` of `node` is missing.
    /// The co-simulation capabilities and whether the FMU has them: a Model-Exchange-only
    /// FMU gets the defaults (read for `harness info`; `parse` refuses it); an FMU with
    /// neither interface is an error on `root`.
    pub(super) fn interfaces(
        &self,
        root: Node,
        co_simulation: Option<CoSimulation>,
        has_model_exchange: bool,
    ) -> Result<(CoSimulation, bool), ModelDescriptionError> {
        match co_simulation {
            Some(c) => Ok((c, true)),
            None if has_model_exchange => Ok((CoSimulation::default(), false)),
            None => Err(self.err(
                root,
                "there is no <CoSimulation> element (nor <ModelExchange>): this FMU does not support co-simulation",
            )),
        }
    }

    pub(super) fn missing(&self, node: Node, name: &str) -> ModelDescriptionError {
        ModelDescriptionError::MissingAttribute {
            line: self.line(node),
            element: node.tag_name().name().to_owned(),
            attribute: name.to_owned(),
        }
    }

    fn bad_attribute(
        &self,
        node: Node,
        name: &str,
        text: &str,
        expected: &'static str,
    ) -> ModelDescriptionError {
        ModelDescriptionError::BadAttribute {
            line: self.line(node),
            element: node.tag_name().name().to_owned(),
            attribute: name.to_owned(),
            value: text.to_owned(),
            expected,
        }
    }

    pub(super) fn required<'n>(
        &self,
        node: Node<'n, 'input>,
        name: &str,
    ) -> Result<&'n str, ModelDescriptionError> {
        node.attribute(name).ok_or_else(|| self.missing(node, name))
    }

    pub(super) fn boolean(&self, node: Node, name: &str) -> Result<bool, ModelDescriptionError> {
        match node.attribute(name) {
            None => Ok(false),
            Some(text) => {
                parse_boolean(text).ok_or_else(|| self.bad_attribute(node, name, text, "a boolean"))
            }
        }
    }

    pub(super) fn real(
        &self,
        node: Node,
        name: &str,
    ) -> Result<Option<f64>, ModelDescriptionError> {
        node.attribute(name)
            .map(|text| {
                parse_real(text).ok_or_else(|| self.bad_attribute(node, name, text, "a number"))
            })
            .transpose()
    }

    pub(super) fn unsigned(
        &self,
        node: Node,
        name: &str,
    ) -> Result<Option<u32>, ModelDescriptionError> {
        node.attribute(name)
            .map(|text| {
                text.trim()
                    .parse::<u32>()
                    .map_err(|_| self.bad_attribute(node, name, text, "an unsigned integer"))
            })
            .transpose()
    }

    fn model_description(&self) -> Result<ModelDescription, ModelDescriptionError> {
        let root = self.doc.root_element();
        if root.tag_name().name() != "fmiModelDescription" {
            return Err(self.err(root, "the root element must be <fmiModelDescription>"));
        }
        let fmi_version = self.required(root, "fmiVersion")?;
        if fmi_version != "2.0" {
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
            .map(|n| self.co_simulation(n))
            .transpose()?;
        let (co_simulation, has_co_simulation) =
            self.interfaces(root, co_simulation, model_exchange.is_some())?;
        let default_experiment = self.default_experiment(child("DefaultExperiment"))?;

        let declared_types = self.type_definitions(child("TypeDefinitions"))?;
        let model_variables = child("ModelVariables")
            .ok_or_else(|| self.err(root, "there is no <ModelVariables> element"))?;
        let mut variables = Vec::new();
        let mut by_name = HashMap::new();
        let mut derivative_indices = Vec::new();
        for node in model_variables
            .children()
            .filter(|n| n.has_tag_name("ScalarVariable"))
        {
            let (variable, derivative) = self.scalar_variable(node, &declared_types)?;
            if let Some(first) = by_name.insert(variable.name.clone(), variables.len()) {
                let first: &ScalarVariable = &variables[first];
                return Err(self.err(
                    node,
                    format!(
                        "the name {:?} is already used on line {}",
                        variable.name, first.line
                    ),
                ));
            }
            derivative_indices.push((node, derivative));
            variables.push(variable);
        }
        // `derivative` attributes refer to 1-based indices: resolve after reading them all.
        for (i, (node, derivative)) in derivative_indices.into_iter().enumerate() {
            if let Some(index) = derivative {
                variables[i].derivative = Some(self.index(node, index, variables.len())?);
            }
        }
        super::aliases::check(&variables)?;

        let structure = child("ModelStructure")
            .ok_or_else(|| self.err(root, "there is no <ModelStructure> element"))?;
        let unknowns = |name: &str| -> Result<Vec<(Node, usize)>, ModelDescriptionError> {
            let Some(list) = structure.children().find(|n| n.has_tag_name(name)) else {
                return Ok(Vec::new());
            };
            list.children()
                .filter(|n| n.has_tag_name("Unknown"))
                .map(|n| {
                    let index = self
                        .unsigned(n, "index")?
                        .ok_or_else(|| self.missing(n, "index"))?;
                    let index = self.index(n, index, variables.len())?;
                    self.dependencies(n, variables.len())?;
                    Ok((n, index))
                })
                .collect::<Result<Vec<_>, ModelDescriptionError>>()
        };
        let outputs = unknowns("Outputs")?;
        for (node, index) in &outputs {
            let v = &variables[*index];
            if v.causality != Causality::Output {
                return Err(self.err(
                    *node,
                    format!(
                        "Outputs lists index {} (variable {:?} on line {}), which is not an output (causality=\"{}\")",
                        index + 1,
                        v.name,
                        v.line,
                        v.causality
                    ),
                ));
            }
        }
        let derivatives = unknowns("Derivatives")?;
        for (node, index) in &derivatives {
            let v = &variables[*index];
            if v.derivative.is_none() {
                return Err(self.err(
                    *node,
                    format!(
                        "Derivatives lists index {} (variable {:?} on line {}), which has no derivative attribute",
                        index + 1,
                        v.name,
                        v.line
                    ),
                ));
            }
        }
        let initial_unknowns = unknowns("InitialUnknowns")?;
        let indices =
            |list: Vec<(Node, usize)>| -> Vec<usize> { list.into_iter().map(|(_, i)| i).collect() };
        let (outputs, derivatives, initial_unknowns) = (
            indices(outputs),
            indices(derivatives),
            indices(initial_unknowns),
        );

        Ok(ModelDescription {
            fmi_version: fmi_version.to_owned(),
            version: super::FmiVersion::Fmi2,
            model_name: self.required(root, "modelName")?.to_owned(),
            guid: self.required(root, "guid")?.to_owned(),
            description: root.attribute("description").map(str::to_owned),
            generation_tool: root.attribute("generationTool").map(str::to_owned),
            variable_naming_convention: root
                .attribute("variableNamingConvention")
                .unwrap_or("flat")
                .to_owned(),
            number_of_event_indicators: self
                .unsigned(root, "numberOfEventIndicators")?
                .unwrap_or(0),
            co_simulation,
            has_co_simulation,
            model_exchange,
            default_experiment,
            variables,
            outputs,
            derivatives,
            initial_unknowns,
            by_name,
        })
    }

    /// Check the `dependencies` of an Unknown: 1-based indices of existing ScalarVariables.
    fn dependencies(&self, node: Node, count: usize) -> Result<(), ModelDescriptionError> {
        let Some(text) = node.attribute("dependencies") else {
            return Ok(());
        };
        for token in text.split_whitespace() {
            let index = token.parse::<u32>().map_err(|_| {
                self.err(
                    node,
                    format!("dependencies {text:?}: {token:?} is not an unsigned integer"),
                )
            })?;
            self.index(node, index, count)
                .map_err(|e| ModelDescriptionError::InDependencies {
                    index: Box::new(e),
                    list: text.to_owned(),
                })?;
        }
        Ok(())
    }

    /// A 1-based index of a ScalarVariable as a 0-based one.
    fn index(&self, node: Node, index: u32, count: usize) -> Result<usize, ModelDescriptionError> {
        if index == 0 || index as usize > count {
            return Err(self.err(
                node,
                format!(
                    "index {index} is not one of the {count} ScalarVariables (they count from 1)"
                ),
            ));
        }
        Ok(index as usize - 1)
    }

    /// The DefaultExperiment element, each attribute optional (both versions).
    pub(super) fn default_experiment(
        &self,
        node: Option<Node>,
    ) -> Result<Option<DefaultExperiment>, ModelDescriptionError> {
        node.map(|n| -> Result<_, ModelDescriptionError> {
            Ok(DefaultExperiment {
                start_time: self.real(n, "startTime")?,
                stop_time: self.real(n, "stopTime")?,
                tolerance: self.real(n, "tolerance")?,
                step_size: self.real(n, "stepSize")?,
            })
        })
        .transpose()
    }

    /// The `modelIdentifier` of an interface element: it names the binary
    /// (`binaries/<platform>/<modelIdentifier>.so`), so paths are refused.
    pub(super) fn model_identifier<'n>(
        &self,
        node: Node<'n, 'input>,
    ) -> Result<&'n str, ModelDescriptionError> {
        let model_identifier = self.required(node, "modelIdentifier")?;
        if model_identifier.is_empty()
            || model_identifier.contains(['/', '\\', '\0'])
            || model_identifier.starts_with('.')
        {
            return Err(self.err(
                node,
                format!("modelIdentifier {model_identifier:?} is not a valid file name"),
            ));
        }
        Ok(model_identifier)
    }

    fn co_simulation(&self, node: Node) -> Result<CoSimulation, ModelDescriptionError> {
        let model_identifier = self.model_identifier(node)?;
        Ok(CoSimulation {
            model_identifier: model_identifier.to_owned(),
            needs_execution_tool: self.boolean(node, "needsExecutionTool")?,
            can_handle_variable_communication_step_size: self
                .boolean(node, "canHandleVariableCommunicationStepSize")?,
            can_interpolate_inputs: self.boolean(node, "canInterpolateInputs")?,
            max_output_derivative_order: self
                .unsigned(node, "maxOutputDerivativeOrder")?
                .unwrap_or(0),
            can_run_asynchronuously: self.boolean(node, "canRunAsynchronuously")?,
            can_be_instantiated_only_once_per_process: self
                .boolean(node, "canBeInstantiatedOnlyOncePerProcess")?,
            can_not_use_memory_management_functions: self
                .boolean(node, "canNotUseMemoryManagementFunctions")?,
            can_get_and_set_fmu_state: self.boolean(node, "canGetAndSetFMUstate")?,
            can_serialize_fmu_state: self.boolean(node, "canSerializeFMUstate")?,
            provides_directional_derivative: self.boolean(node, "providesDirectionalDerivative")?,
            ..CoSimulation::default()
        })
    }

    /// SimpleType names and their type element.
    fn type_definitions(
        &self,
        node: Option<Node>,
    ) -> Result<HashMap<String, VariableType>, ModelDescriptionError> {
        let mut types = HashMap::new();
        let Some(node) = node else { return Ok(types) };
        for simple in node.children().filter(|n| n.has_tag_name("SimpleType")) {
            let name = self.required(simple, "name")?;
            let ty = simple
                .children()
                .find_map(|n| n.is_element().then(|| fmi2_type(n.tag_name().name())).flatten())
                .ok_or_else(|| self.err(simple, format!("SimpleType {name:?} has no Real, Integer, Boolean, String or Enumeration element")))?;
            types.insert(name.to_owned(), ty);
        }
        Ok(types)
    }

    /// One ScalarVariable, and its `derivative` attribute (1-based) still unresolved.
    fn scalar_variable(
        &self,
        node: Node,
        declared_types: &HashMap<String, VariableType>,
    ) -> Result<(ScalarVariable, Option<u32>), ModelDescriptionError> {
        let name = self.required(node, "name")?.to_owned();
        let fail = |message: String| Err(self.variable_err(node, &name, message));
        let value_reference = match self.unsigned(node, "valueReference")? {
            Some(vr) => vr,
            None => return fail("the attribute valueReference is missing".into()),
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
        let variability = self
            .keyword(
                node,
                &name,
                "variability",
                Variability::from_attribute,
                Variability::ALL,
            )?
            .unwrap_or(Variability::Continuous);
        let declared_initial = self.keyword(
            node,
            &name,
            "initial",
            Initial::from_attribute,
            Initial::ALL,
        )?;
        let initial = match default_initial(variability, causality) {
            Ok(default) => declared_initial.or(default),
            Err(_) => {
                return fail(format!(
                    "causality={causality:?} with variability={variability:?} is not allowed by FMI 2.0",
                    causality = causality.as_str(),
                    variability = variability.as_str()
                ))
            }
        };

        let mut type_elements = node
            .children()
            .filter(|n| n.is_element())
            .filter_map(|n| fmi2_type(n.tag_name().name()).map(|t| (n, t)));
        let Some((type_node, ty)) = type_elements.next() else {
            return fail(
                "there is no Real, Integer, Boolean, String or Enumeration element".into(),
            );
        };
        if type_elements.next().is_some() {
            return fail("there is more than one type element".into());
        }
        let declared_type = type_node.attribute("declaredType").map(str::to_owned);
        if let Some(declared) = &declared_type {
            match declared_types.get(declared) {
                None => {
                    return fail(format!(
                        "declaredType {declared:?} is not defined in TypeDefinitions"
                    ))
                }
                Some(t) if *t != ty => {
                    return fail(format!(
                        "declaredType {declared:?} is a {t}, the variable a {ty}"
                    ))
                }
                Some(_) => {}
            }
        }
        if ty == VariableType::Enumeration && declared_type.is_none() {
            return fail("an Enumeration needs a declaredType".into());
        }
        let start = match type_node.attribute("start") {
            None => None,
            Some(text) => Some(match ty {
                VariableType::Real => match parse_real(text) {
                    Some(x) => Value::Real(x),
                    None => return fail(format!("start {text:?} is not a number")),
                },
                VariableType::Integer | VariableType::Enumeration => {
                    match text.trim().parse::<i32>() {
                        Ok(i) => Value::Integer(i),
                        Err(_) => return fail(format!("start {text:?} is not a 32-bit integer")),
                    }
                }
                VariableType::Boolean => match parse_boolean(text) {
                    Some(b) => Value::Boolean(b),
                    None => {
                        return fail(format!(
                            "start {text:?} is not a boolean (true, false, 1, 0)"
                        ))
                    }
                },
                VariableType::String => Value::String(text.to_owned()),
                _ => unreachable!("fmi2_type gives only the five FMI 2.0 types"),
            }),
        };
        let derivative = match (ty, type_node.attribute("derivative")) {
            (_, None) => None,
            (VariableType::Real, Some(_)) => self.unsigned(type_node, "derivative")?,
            (_, Some(_)) => return fail("only a Real can have a derivative attribute".into()),
        };
        let variable = ScalarVariable {
            name: name.clone(),
            value_reference,
            causality,
            variability,
            initial,
            ty,
            type_name: ty.as_str().to_owned(),
            start,
            description: node.attribute("description").map(str::to_owned),
            declared_type,
            unit: type_node.attribute("unit").map(str::to_owned),
            derivative: None,
            line: self.line(node),
        };
        Ok((variable, derivative))
    }
}

/// `xs:boolean`: `true`, `false`, `1`, `0`.
pub(super) fn parse_boolean(text: &str) -> Option<bool> {
    match text.trim() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// The FMI 2.0 type element called `name`.
fn fmi2_type(name: &str) -> Option<VariableType> {
    use VariableType as T;
    VariableType::from_attribute(name).filter(|t| {
        matches!(
            t,
            T::Real | T::Integer | T::Boolean | T::String | T::Enumeration
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_numbers_are_roxmltree_s() {
        let xml =
            "<?xml version=\"1.0\"?>\r\n<a>\n\n  <b/><c>\n<d\n x=\"1\"/>\n</c>\r\n\r\n<e/></a>\n";
        let doc = Document::parse(xml).unwrap();
        let parser = Parser::new(&doc);
        let mut seen = 0;
        for node in doc.descendants().filter(Node::is_element) {
            assert_eq!(
                parser.line(node),
                doc.text_pos_at(node.range().start).row,
                "<{}>",
                node.tag_name().name()
            );
            seen += 1;
        }
        assert_eq!(seen, 5);
    }
}
